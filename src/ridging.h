/* Diagnostics of the ridging test (Sec. 4 of the paper): the thickness profile averaged across
 * the wind, against the analytic steady profile derived from Eq. 2 (docs/ridging.md). Kept only
 * with -ridging_check, a NULL handle otherwise (every call takes NULL and does nothing); the wind must blow along a grid
 * axis, from either side: the profile runs along the wind, averaged across it. */
#ifndef ICEPIC_RIDGING_H
#define ICEPIC_RIDGING_H

#include "grid.h"
#include "rheology.h"
#include "forcing.h"
#include "output.h"
#include "checkpoint.h"

typedef struct _n_Ridging *Ridging;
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

PETSC_INTERN PetscErrorCode RidgingCreate(MPI_Comm, Ridging *);
PETSC_INTERN PetscErrorCode RidgingSetFromOptions(Ridging);
PETSC_INTERN PetscErrorCode RidgingSetUp(Ridging, Grid, const Rheology *, Forcing, PetscReal t0);
/* Creates P_profile.csv and P_history.csv (at the start of the run, once the options are known to be valid). */
PETSC_INTERN PetscErrorCode RidgingOpen(Ridging, const char prefix[]);
/* Closes them, checked. */
PETSC_INTERN PetscErrorCode RidgingClose(Ridging);
/* At every output: the profile into P_profile.csv; every step: kinetic energy and ridge height history. */
PETSC_INTERN PetscErrorCode RidgingProfile(Ridging, Grid, Vec cell, PetscReal rho_i, PetscReal t, PetscBool write);
PETSC_INTERN PetscErrorCode RidgingHistory(Ridging, PetscReal t, PetscReal ke);
/* At the end: errors against the analytic profile, ridge height and length, checked against the tolerances. */
PETSC_INTERN PetscErrorCode RidgingFinal(Ridging, Grid, Vec cell, PetscReal rho_i);
/* Why the final figures miss the tolerances given, or an empty string when they meet them (or there is no check). */
PETSC_INTERN PetscErrorCode RidgingVerdict(Ridging, char why[], size_t len);
/* Its figures in the run's JSON summary. */
PETSC_INTERN PetscErrorCode RidgingWriteSummary(Ridging, JSONWriter *);
PETSC_INTERN PetscErrorCode RidgingDestroy(Ridging *);
/* The scalars a checkpoint carries: the peak kinetic energy and the steady time so far; nothing without the test. */
PETSC_INTERN PetscErrorCode RidgingStateItems(Ridging, StateItem s[], PetscInt *n);

#endif
