/* Conservation and sanity checks, and the figures a run reports. */
#ifndef ICEPIC_DIAGNOSTICS_H
#define ICEPIC_DIAGNOSTICS_H

#include "grid.h"
#include "particles.h"

typedef struct _n_Diagnostics *Diagnostics;
struct _n_Diagnostics {
  MPI_Comm  comm;
  PetscReal mass_tol;     /* allowed relative difference between grid and particle mass */
  PetscReal mass_initial; /* particle mass at start (kg) */
  PetscReal mass_grid;    /* latest grid mass (kg) */
  PetscReal mass_err_max; /* largest relative grid-particle mass difference seen */
  PetscReal max_h;        /* latest maximum mean thickness (m) */
  PetscReal max_speed;    /* latest maximum face speed (m/s) */
};

PETSC_INTERN PetscErrorCode DiagnosticsCreate(MPI_Comm, Diagnostics *);
PETSC_INTERN PetscErrorCode DiagnosticsSetFromOptions(Diagnostics);
PETSC_INTERN PetscErrorCode DiagnosticsDestroy(Diagnostics *);
/* After each P2G: grid mass against particle mass, within mass_tol, or an error. */
PETSC_INTERN PetscErrorCode DiagnosticsCheckMass(Diagnostics, Grid, Particles, Vec cell, PetscReal rho_i);
PETSC_INTERN PetscErrorCode DiagnosticsVelocity(Diagnostics, Vec U);

#endif
