/* Tides: the 2D shallow-water equations on the ice grid's C-grid and the sea's bathymetry,
 *   d eta/dt + div(H V) = 0,   dV/dt + f k x V = -g grad(eta) - C_d |V| V / H,
 * forced at the open sides by tidal elevations sum_k A_k cos(omega_k t - phi_k), with their own
 * TS (options prefix tide_), spun up before the ice starts. Its currents drive the water drag.
 * Created only when a scene names tidal constituents (-tide_constituents). */
#ifndef ICEPIC_TIDE_H
#define ICEPIC_TIDE_H

#include "grid.h"
#include "checkpoint.h"

typedef struct {
  PetscScalar eta; /* elevation of cell (i, j) (m) */
  PetscScalar u;   /* velocity at the x-face (i, j) (m/s) */
  PetscScalar v;   /* velocity at the y-face (i, j) (m/s) */
} TideField;

#define TIDE_MAX 4

typedef struct _n_Tide *Tide; /* the body: src/tide_impl.h */

/* Reads the tide_ options; *tide stays NULL when the scene names no constituent. */
PETSC_INTERN PetscErrorCode TideCreate(MPI_Comm, Grid, PetscReal f, PetscReal g, Tide *);
/* Reads the depth, builds the solver and runs the spin-up to t = 0. */
PETSC_INTERN PetscErrorCode TideSetUp(Tide);
/* Advances the tide to time t (s) and writes its velocities into W (a global vector of grid->dau). */
PETSC_INTERN PetscErrorCode TideAdvance(Tide, PetscReal t, Vec W);
/* The boundary elevation (m) at time t (s). */
PETSC_INTERN PetscReal      TideBoundaryElevation(Tide, PetscReal t);
PETSC_INTERN PetscErrorCode TideDestroy(Tide *);
/* The model's state, its DMDA (nodes, dof 3) and vector (borrowed; both NULL without a tide model), which the probes
 * sample and the checkpoint writes and reads back. */
PETSC_INTERN PetscErrorCode TideGetState(Tide, DM *da, Vec *X);
/* The integrator's restart after a checkpoint (a first-same-as-last Runge-Kutta step would reuse the last stage's
 * derivative, which the file does not hold); and after a restart's state is read, with its time set from the model's. */
PETSC_INTERN PetscErrorCode TideRestartStep(Tide);
PETSC_INTERN PetscErrorCode TideRestart(Tide);
/* The scalars a checkpoint carries: the tide model's time; nothing without the model. */
PETSC_INTERN PetscErrorCode TideStateItems(Tide, StateItem s[], PetscInt *n);

#endif
