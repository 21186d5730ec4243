/* The diagnostics' private header: its body, for diagnostics.c alone. */
#ifndef ICEPIC_DIAGNOSTICS_IMPL_H
#define ICEPIC_DIAGNOSTICS_IMPL_H

#include "diagnostics.h"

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
  PetscReal max_h_run, max_h_at; /* its largest over the run's recorded states (m), and when (s); restarts included */
  PetscReal min_M, min_N, max_N; /* latest extremes of the grid mass per area and concentration */
  PetscReal max_speed;           /* latest maximum face speed (m/s) */
  PetscReal kinetic_energy;      /* J */
  PetscReal rms_ice_speed;       /* m/s, cell-centred, over cells with N > 0.01 */
  PetscReal max_ice_speed;       /* m/s, cell-centred, where N > 0.01 */
  PetscReal mean_u, mean_v;      /* m/s, the ice's: mass-weighted over cells with N > 0.01 */
  /* -check_return_to_start: compare the final concentration with the initial one (a full turn of a
   * prescribed rotation, say) */
  PetscBool return_check;
  PetscBool return_exact; /* measured against the initial data (a file), not the start's grid field */
  Vec       cell0;
  PetscReal ret_l1, ret_l2, ret_linf, ret_edge, ret_area_ratio, ret_mass_ratio, ret_nmin, ret_nmax;
};

#endif
