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

typedef struct _n_Tide *Tide;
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

/* Reads the tide_ options; *tide stays NULL when the scene names no constituent. */
PETSC_INTERN PetscErrorCode TideCreate(MPI_Comm, Grid, PetscReal f, PetscReal g, Tide *);
/* Reads the depth, builds the solver and runs the spin-up to t = 0. */
PETSC_INTERN PetscErrorCode TideSetUp(Tide);
/* Advances the tide to time t (s) and writes its velocities into W (a global vector of grid->dau). */
PETSC_INTERN PetscErrorCode TideAdvance(Tide, PetscReal t, Vec W);
/* The boundary elevation (m) at time t (s). */
PETSC_INTERN PetscReal      TideBoundaryElevation(Tide, PetscReal t);
PETSC_INTERN PetscErrorCode TideDestroy(Tide *);
/* The scalars a checkpoint carries: the tide model's time; nothing without the model. */
PETSC_INTERN PetscErrorCode TideStateItems(Tide, StateItem s[], PetscInt *n);

#endif
