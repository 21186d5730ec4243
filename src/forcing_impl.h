/* The forcing's private header: its body, for forcing.c alone. */
#ifndef ICEPIC_FORCING_IMPL_H
#define ICEPIC_FORCING_IMPL_H

#include "forcing.h"
#include "gridded.h"

struct _n_Forcing {
  ForcingTerms     t; /* what the stencil reads */
  MPI_Comm         comm;
  ForcingFieldType field;        /* prescribed wind and current fields instead of the uniform ones */
  PetscReal        field_period; /* s, of the box2001 wind */
  /* -wind_file: a time series of the uniform wind; NULL without one */
  char       wind_file[PETSC_MAX_PATH_LEN];
  PetscInt   wind_n;
  PetscReal *wind_t, *wind_u, *wind_v; /* s, m/s, m/s */
  /* gridded forcing files (-forcing_wind_file, -forcing_current_file, -forcing_ssh_file): NULL without */
  char       file[3][PETSC_MAX_PATH_LEN];
  char      *vars[3][2];
  PetscInt   nvars[3];
  Gridded    gd[3];
  PetscInt   nface, ncell; /* this rank's face nodes (x- and y-faces), and the cells about them (the height's points) */
  PetscReal *val;          /* the values at those points */
};
enum { FILE_WIND, FILE_CURRENT, FILE_SSH };

#endif
