/* Conservation and sanity checks, and the figures a run reports. */
#ifndef ICEPIC_DIAGNOSTICS_H
#define ICEPIC_DIAGNOSTICS_H

#include "grid.h"
#include "particles.h"
#include "output.h"
#include "checkpoint.h"

typedef struct _n_Diagnostics *Diagnostics;
struct _n_Diagnostics {
  MPI_Comm  comm;
  PetscReal mass_tol;            /* allowed relative difference between grid and particle mass */
  PetscReal speed_max;           /* -check_speed_max: largest ice speed allowed (m/s); 0: unchecked */
  PetscReal courant_max;         /* -check_courant_max: most cells the ice may cross in one step; 0: unchecked */
  PetscReal courant_peak;        /* the largest ice Courant number of the run's steps */
  PetscInt  its_max;             /* -check_snes_its_max: most nonlinear iterations an accepted step may take; -1: any */
  PetscBool ringing;             /* -check_ringing: refuse a theta method that would ring on the stiffest mode */
  PetscReal speed_factor;        /* -check_speed_factor: a step's face speed stays below this many free drifts; 0: off */
  PetscReal mass_initial;        /* particle mass at start (kg) */
  PetscReal mass_grid;           /* latest grid mass (kg) */
  PetscReal mass_err_max;        /* largest relative grid-particle mass difference seen */
  PetscReal max_h;               /* latest maximum mean thickness (m) */
  PetscReal min_M, min_N, max_N; /* latest extremes of the grid mass per area and concentration */
  PetscReal max_speed;           /* latest maximum face speed (m/s) */
  PetscReal kinetic_energy;      /* J */
  PetscReal rms_ice_speed;       /* m/s, cell-centred, over cells with N > 0.01 */
  PetscReal max_ice_speed;       /* m/s, cell-centred, where N > 0.01 */
  PetscReal mean_u, mean_v;      /* m/s, over cell centres */
  /* -check_return_to_start: compare the final concentration with the initial one (a full turn of a
   * prescribed rotation, say) */
  PetscBool return_check;
  PetscBool return_exact; /* measured against the initial data (a file), not the start's grid field */
  Vec       cell0;
  PetscReal ret_l1, ret_l2, ret_linf, ret_edge, ret_area_ratio, ret_mass_ratio, ret_nmin, ret_nmax;
};

PETSC_INTERN PetscErrorCode DiagnosticsCreate(MPI_Comm, Diagnostics *);
PETSC_INTERN PetscErrorCode DiagnosticsSetFromOptions(Diagnostics);
PETSC_INTERN PetscErrorCode DiagnosticsDestroy(Diagnostics *);
/* The scalars a checkpoint carries: the initial mass and the largest grid mass error so far. */
PETSC_INTERN PetscErrorCode DiagnosticsStateItems(Diagnostics, StateItem s[], PetscInt *n);
/* After each P2G: grid mass against the ice mass the run should hold, within mass_tol, or an error. */
PETSC_INTERN PetscErrorCode DiagnosticsCheckMass(Diagnostics, Grid, PetscReal expected, Vec cell, PetscReal rho_i);
/* Keeps the start for -check_return_to_start; exact_N (nx ny cell values, or NULL) replaces its
 * concentration when the ice came from a file. */
PETSC_INTERN PetscErrorCode DiagnosticsSaveStart(Diagnostics, Grid, Vec cell, const PetscReal *exact_N);
/* Concentration errors against the start (relative L1, L2, Linf), the mean displacement of the
 * N = 1/2 edge (area of the symmetric difference over the initial edge length, m), area and mass ratios. */
PETSC_INTERN PetscErrorCode DiagnosticsReturnToStart(Diagnostics, Grid, Vec cell);
/* Maximum face speed, kinetic energy and mean velocity (cell-centred averages). */
/* Kinetic energy (with the snow load rho_s h_s per unit concentration), mean, max and rms speeds. */
PETSC_INTERN PetscErrorCode DiagnosticsVelocity(Diagnostics, Grid, Vec U, Vec cell, PetscReal snow_load);
/* With -check_return_to_start: its figures in the run's JSON summary. */
PETSC_INTERN PetscErrorCode DiagnosticsWriteSummary(Diagnostics, JSONWriter *);

/* After a step of dt at time t: the ice Courant number max |u_ice| dt / min(dx, dy) against -check_courant_max. */
PETSC_INTERN PetscErrorCode DiagnosticsCheckCourant(Diagnostics, Grid, PetscReal dt, PetscReal t);

#endif
