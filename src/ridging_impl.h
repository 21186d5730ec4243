/* The ridging test's private header: its body, for ridging.c alone. */
#ifndef ICEPIC_RIDGING_IMPL_H
#define ICEPIC_RIDGING_IMPL_H

#include "ridging.h"

struct _n_Ridging {
  MPI_Comm   comm;
  PetscBool  enabled;      /* -ridging_check: without it the PIC cycle destroys the object and holds NULL */
  PetscInt   side_cells;   /* cells next to the side walls left out of the cross-wind average */
  PetscReal  t0;           /* level ice thickness t_i0 (m) */
  PetscReal  tau_a;        /* wind stress on ice at rest (N/m^2) */
  PetscReal  kp;           /* K_p of Eq. 5 (N/m^3) */
  PetscReal  length_an;    /* analytic ridge length (m) */
  PetscReal  height_an;    /* analytic ridge height at the wall (m) */
  PetscBool  free_edge;    /* -ridging_free_edge: the steady state of a free up-wind edge, level ice before the ridge */
  PetscReal  apron;        /* the length of that level ice, K_p t0^2 / (4 tau_a) (m); 0 for the paper's profile */
  PetscReal  steady_ratio; /* steady when the kinetic energy falls below this fraction of its peak */
  PetscReal  ke_peak, t_steady;
  PetscReal  height_tol, l2_tol, cross_tol; /* the run fails when the final figures are worse (0: not checked) */
  PetscInt   axis, sign;         /* the wind blows along x (0) or y (1), toward +1 or -1: the ridge lies against that wall */
  PetscInt   n, m;               /* cells along and across the wind */
  PetscReal  d, L;               /* cell side and basin length along the wind (m) */
  PetscReal *profile, *analytic; /* n values along the wind, on every rank */
  TextFile   csv, hist;          /* P_profile.csv and P_history.csv, opened when the run starts */
  /* final figures */
  PetscReal l2_err, max_err, height, length, cross_var;
};

#endif
