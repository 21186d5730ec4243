/* The tide model's private header: its body, for tide.c alone. */
#ifndef ICEPIC_TIDE_IMPL_H
#define ICEPIC_TIDE_IMPL_H

#include "tide.h"

struct _n_Tide {
  MPI_Comm   comm;
  Grid       grid;
  DM         da; /* nodes, dof 3, the ice grid's layout */
  TS         ts;
  Vec        X;
  PetscInt   ncons;
  PetscReal  amp[TIDE_MAX], phase[TIDE_MAX], omega[TIDE_MAX]; /* m, rad, rad/s */
  char       names[TIDE_MAX][8];
  char       depth_file[PETSC_MAX_PATH_LEN];
  PetscReal  depth_const; /* m, without a depth file */
  PetscReal  h_min;       /* m, floor of the depth of sea cells */
  PetscReal  cd;          /* bottom drag coefficient */
  PetscReal  f, g;
  PetscReal  spinup, ramp; /* s */
  PetscReal  dt;           /* s, the tide model's own step */
  PetscReal  t;            /* s, model time; 0 when the ice starts */
  PetscReal *H;            /* nx ny depths of the cells (m), 0 on land */
  PetscReal  hmax;
};

#endif
