/* The IcePIC object: one instance of each subsystem, created in the order data flows. */
#ifndef ICEPIC_IMPL_H
#define ICEPIC_IMPL_H

#include <icepic.h>
#include "grid.h"
#include "particles.h"
#include "interp.h"
#include "rheology.h"
#include "forcing.h"
#include "momentum.h"
#include "output.h"
#include "diagnostics.h"
#include "eulerian.h"
#include "ridging.h"
#include "probes.h"
#include "tide.h"
#include "checkpoint.h"

struct _p_IcePIC {
  MPI_Comm      comm;
  MPI_Comm      comm_stop; /* a duplicate, where the ranks agree on a stop without meeting the run's own messages */
  Grid          grid;
  Particles     particles;
  Interp        interp;
  Rheology      rheo;
  Forcing       forcing;
  Momentum      momentum;
  Output        output;
  Diagnostics   diag;
  Ridging       ridging;     /* scene figures of the ridging test, only with -ridging_check */
  Probes        probes;      /* time series at named points; NULL unless the scene names some */
  Tide          tide;        /* the tide model; NULL unless the scene names constituents */
  Checkpoint    checkpoint;  /* NULL unless the run writes (-checkpoint_interval) or reads (-restart_file) one */
  Vec           water;       /* the water velocity at the faces (tide model or field), which drives the water drag */
  Vec           air;         /* the wind at the faces, with a prescribed field */
  Vec           cell;        /* cell fields (M, h_i, N, P), a global vector of grid->dac */
  TransportType transport;   /* PIC, or the upwind Eulerian baseline */
  PetscReal     upwind_lost; /* mass that left through open sides under upwind transport (kg) */
  PetscBool     quiet;       /* no progress lines */
  PetscInt      progress_every;
  /* run figures */
  PetscInt       steps, snes_its, ksp_its;
  PetscReal      time, wall;
  const char    *status;
  PetscErrorCode error_code;                   /* of the error a failed run stopped on, 0 otherwise */
  char           error[512];                   /* its message */
  char           lock[PETSC_MAX_PATH_LEN + 8]; /* <prefix>.lock, held (rank 0: lock_fd) while the run writes its files */
  int            lock_fd;
  PetscBool      files_open; /* the lock is taken and the run's files are its own: a failure is recorded in them */
};

/* The first of interval, 2 interval, ... after t: the next output or checkpoint of a run (re)started at t. */
static inline PetscReal NextMultiple(PetscReal t, PetscReal interval)
{
  return interval * (PetscFloorReal(t / interval + 1e-9) + 1);
}

/* checkpoint.c: the state of the run at the current step, and back */
PETSC_INTERN PetscErrorCode CheckpointWrite(IcePIC);
PETSC_INTERN PetscErrorCode CheckpointRead(IcePIC);

#endif
