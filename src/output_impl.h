/* The output's private header: its body, for output.c alone. */
#ifndef ICEPIC_OUTPUT_IMPL_H
#define ICEPIC_OUTPUT_IMPL_H

#include "output.h"

struct _n_Output {
  MPI_Comm    comm;
  char        prefix[PETSC_MAX_PATH_LEN];
  PetscReal   interval;  /* simulated seconds between outputs; 0: start and end only */
  PetscBool   particles; /* write particle fields too */
  PetscBool   enabled;   /* -output_fields false: summary only */
  PetscViewer h5;        /* open only while an output step is written: a kill between outputs finds the file closed */
  PetscBool   created;   /* the HDF5 file exists */
  char        h5path[PETSC_MAX_PATH_LEN + 16]; /* its name: a temporary one until it is whole and marked, then P.h5 */
  DM          dascalar, daU, daV;              /* one-dof views of the cell and face layouts */
  Vec         s, su, sv, uc, vc;
  PetscInt    count; /* whole output steps in the file */
  PetscReal   next_time;
  int         xmf_fd;         /* rank 0: the XDMF index, appended in place */
  long        xmf_end;        /* rank 0: where the closing tags begin, overwritten by the next step */
  PetscBool   geographic;     /* the grid's longitudes and latitudes are written beside x and y */
  char        time_units[96]; /* CF units of the time axis: "seconds since" the start date, or "s" for an undated run */
  char        calendar[32];   /* CF calendar of a dated run; empty for an undated one */
  PetscBool   write_forcing;  /* -output_forcing */
  Vec         forcing[3];     /* borrowed: the wind, current and tilt face fields written with each step; NULL: none */
  Vec         snow;           /* borrowed: the snow volume per area of cell the particles carry; NULL: no snow field */
};

#endif
