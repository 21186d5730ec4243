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
#include "clock.h"

struct _p_IcePIC {
  MPI_Comm      comm;
  MPI_Comm      comm_stop; /* a duplicate, where the ranks agree on a stop without meeting the run's own messages */
  Grid          grid;
  Particles     particles;
  Interp        interp;
  Rheology      rheo;
  Forcing       forcing;
  Momentum      momentum;
  RunClock      clock; /* the step, the end time and the step limit (clock.h) */
  Output        output;
  Diagnostics   diag;
  Ridging       ridging;     /* scene figures of the ridging test, only with -ridging_check */
  Probes        probes;      /* time series at named points; NULL unless the scene names some */
  Tide          tide;        /* the tide model; NULL unless the scene names constituents */
  Checkpoint    checkpoint;  /* NULL unless the run writes (-checkpoint_interval) or reads (-restart_file) one */
  Vec           water;       /* the water velocity at the faces (tide model or field), which drives the water drag */
  Vec           air;         /* the wind at the faces, with a prescribed field */
  Vec           tilt;        /* the tilt force per mass at the faces, of a sea-surface height field */
  Vec           cell;        /* cell fields (M, h_i, N, P), a global vector of grid->dac */
  Vec           snow;        /* the snow volume per area of cell (m) the particles carry; NULL without a snow field */
  TransportType transport;   /* PIC, or the upwind Eulerian baseline */
  PetscReal     upwind_lost; /* mass that left through open sides under upwind transport (kg) */
  PetscBool     quiet;       /* no progress lines */
  int           exit_code;   /* what main returns after a run that did not fail: 0, or ICEPIC_EXIT_INTERRUPTED */
  PetscInt      progress_every;
  /* run figures */
  PetscInt       steps;
  PetscReal      time, wall;
  PetscReal      wall0;        /* MPI_Wtime() at this run's start */
  PetscReal      wall_prior;   /* wall time of the runs before a restart (s), from the checkpoint; 0 for a fresh run */
  PetscReal      wall_ckpt;    /* the whole run's wall time as a checkpoint keeps it (s) */
  PetscReal      restart_time; /* the simulated time this run restarted from (s); -1: a fresh run */
  const char    *status;
  PetscErrorCode error_code;                   /* of the error a failed run stopped on, 0 otherwise */
  char           error[512];                   /* its message */
  char           lock[PETSC_MAX_PATH_LEN + 8]; /* <prefix>.lock, held (rank 0: lock_fd) while the run writes its files */
  int            lock_fd;
  PetscBool      files_open; /* the lock is taken and the run's files are its own: a failure is recorded in them */
};

/* The ice mass the grid must hold: the particles', or under upwind transport the initial mass less what left through
 * open sides; and what left. */
static inline PetscErrorCode IcePICExpectedMass(IcePIC ip, PetscReal *mass)
{
  PetscReal mass0 = 0;

  PetscFunctionBeginUser;
  *mass = 0;
  PetscCall(DiagnosticsGetMass(ip->diag, &mass0, NULL));
  if (ip->transport == TRANSPORT_PIC)
    PetscCall(ParticlesGetMass(ip->particles, mass, NULL));
  else
    *mass = mass0 - ip->upwind_lost;
  PetscFunctionReturn(0);
}
static inline PetscErrorCode IcePICMassLost(IcePIC ip, PetscReal *lost)
{
  PetscFunctionBeginUser;
  *lost = ip->upwind_lost;
  if (ip->transport == TRANSPORT_PIC) PetscCall(ParticlesGetMass(ip->particles, NULL, lost));
  PetscFunctionReturn(0);
}

/* cycle.c: the PIC cycle. The deposit of the particles on the grid with the pressure of Eq. 5 and the mass check; the
 * run's steps from the start (or the restart) to the end, a stop signal or a failed step; the SIGTERM/SIGINT handler
 * whose signal the ranks agree on after each step (the run then writes a checkpoint and stops). */
PETSC_INTERN PetscErrorCode IcePICParticlesToGrid(IcePIC);
PETSC_INTERN PetscErrorCode IcePICRunSteps(IcePIC, PetscBool *ok, PetscBool *interrupted, int *signal_got);
PETSC_INTERN PetscErrorCode IcePICInstallStopHandler(IcePIC);

/* report.c: the run's files and summary, and a failure recorded in them */
PETSC_INTERN PetscErrorCode IcePICOpenOutputs(IcePIC);
PETSC_INTERN PetscErrorCode IcePICWriteSummaryJSON(IcePIC);
PETSC_INTERN PetscErrorCode IcePICWriteSummary(IcePIC);
PETSC_INTERN PetscErrorCode IcePICRecordFailure(IcePIC, PetscErrorCode, PetscReal wall0);
PETSC_INTERN PetscErrorCode IcePICRunErrorHandler(MPI_Comm, int, const char *, const char *, PetscErrorCode, PetscErrorType,
                                                  const char *, void *);

/* checkpoint.c: the state of the run at the current step, and back */
PETSC_INTERN PetscErrorCode CheckpointWrite(IcePIC);
/* The checkpoint due at the run's time (within eps), written and the next one scheduled; and the one a completed or
 * interrupted run ends on (when checkpoints were asked for, or the run was interrupted), unless this step's is written. */
PETSC_INTERN PetscErrorCode CheckpointWriteDue(IcePIC, PetscReal eps);
PETSC_INTERN PetscErrorCode CheckpointWriteFinal(IcePIC, PetscBool ok, PetscBool interrupted);
PETSC_INTERN PetscErrorCode CheckpointRead(IcePIC);

#endif
