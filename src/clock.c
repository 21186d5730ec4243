#include "clock.h"
#include "options.h"

/* The step and end time under the TS's names, with IcePIC's units and ranges in -help (PETSc's text has neither); the
 * momentum's TS reads them too, to the same values. With a prescribed velocity there is no TS, and this is the only
 * reading. */
PetscErrorCode ClockSetFromOptions(MPI_Comm comm, RunClock *c)
{
  PetscBool init;

  PetscFunctionBeginUser;
  c->dt        = 9.0;
  c->max_time  = 3600.0;
  c->max_steps = PETSC_MAX_INT;
  PetscOptionsBegin(comm, "ts_", "Time stepping of the PIC cycle (IcePIC's units and ranges)", NULL);
  PetscCall(PetscOptionsReal("-dt",
                             "Time step of the PIC cycle (s), in (0, 1e7]; -momentum_scheme split takes it in two halves. A "
                             "step the solver fails is retried shorter (-momentum_retry_max)",
                             NULL, c->dt, &c->dt, NULL));
  PetscCall(PetscOptionsReal("-max_time", "End time of the run (s), in (0, 1e10]; a restarted run ends there too", NULL,
                             c->max_time, &c->max_time, NULL));
  PetscCall(
      PetscOptionsInt("-max_steps", "Maximum number of steps (steps), in [1, 2^31)", NULL, c->max_steps, &c->max_steps, NULL));
  PetscOptionsEnd();
  /* the run's clock, its forcing series, tide and outputs start at 0 (or at a checkpoint's time): a TS start time
   * would shift the TS alone */
  PetscCall(PetscOptionsHasName(NULL, NULL, "-ts_init_time", &init));
  PetscCheck(!init, comm, PETSC_ERR_ARG_WRONG,
             "Option -ts_init_time is not supported: a run starts at t = 0 s, or at its -restart_file's time; give the end "
             "time with -ts_max_time (s)");
  PetscCall(OptionsCheckReal(comm, "ts_dt", "s", c->dt, 0.0, 1e7, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(comm, "ts_max_time", "s", c->max_time, 0.0, 1e10, RANGE_LO_OPEN));
  PetscCall(OptionsCheckInt(comm, "ts_max_steps", c->max_steps, 1, PETSC_MAX_INT));
  PetscFunctionReturn(0);
}

PetscErrorCode ClockCreateTS(RunClock *c, DM dm)
{
  PetscFunctionBeginUser;
  PetscCall(TSCreate(PetscObjectComm((PetscObject)dm), &c->ts));
  PetscCall(TSSetDM(c->ts, dm));
  PetscCall(TSSetProblemType(c->ts, TS_NONLINEAR));
  PetscCall(TSSetType(c->ts, TSBEULER));
  /* the TS reads -ts_dt, -ts_max_time and -ts_max_steps again in TSSetFromOptions(), to these same values */
  PetscCall(TSSetTimeStep(c->ts, c->dt));
  PetscCall(TSSetMaxTime(c->ts, c->max_time));
  PetscCall(TSSetMaxSteps(c->ts, c->max_steps));
  PetscCall(TSSetExactFinalTime(c->ts, TS_EXACTFINALTIME_MATCHSTEP));
  PetscFunctionReturn(0);
}

PetscErrorCode ClockDestroy(RunClock *c)
{
  PetscFunctionBeginUser;
  PetscCall(TSDestroy(&c->ts));
  PetscFunctionReturn(0);
}
