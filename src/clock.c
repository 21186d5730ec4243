#include "clock.h"
#include "options.h"

/* The step and end time under the TS's names, with IcePIC's units and ranges in -help (PETSc's text has neither); the
 * momentum's TS reads them too, to the same values. With a prescribed velocity there is no TS, and this is the only
 * reading. */
PetscErrorCode ClockSetFromOptions(MPI_Comm comm, RunClock *c)
{
  PetscBool   init;
  char        cal[32] = "standard";
  const char *why     = NULL;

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
  c->start_date[0] = 0;
  PetscOptionsBegin(comm, NULL, "The run's dates", NULL);
  PetscCall(PetscOptionsString("-start_date",
                               "Date and time of t = 0 (YYYY-MM-DD[Thh:mm:ss], UTC): places the records of forcing files on the "
                               "run's clock and dates the output's times; default: none (an undated run)",
                               NULL, c->start_date, c->start_date, sizeof(c->start_date), &c->dated));
  PetscCall(PetscOptionsString("-calendar",
                               "Calendar of -start_date and of every dated file (CF names): standard (= gregorian, from "
                               "1582-10-15), proleptic_gregorian, noleap (= 365_day), all_leap (= 366_day), 360_day",
                               NULL, cal, cal, sizeof(cal), NULL));
  PetscOptionsEnd();
  PetscCheck(CalendarFromName(cal, &c->calendar), comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Option -calendar %s: not one of standard, gregorian, proleptic_gregorian, noleap, 365_day, all_leap, 366_day, "
             "360_day",
             cal);
  PetscCheck(!c->dated || CalendarParseDate(c->start_date, c->calendar, &c->start_s, &why), comm, PETSC_ERR_ARG_WRONG,
             "Option -start_date '%s': %s (YYYY-MM-DD[Thh:mm:ss] in the %s calendar)", c->start_date, why,
             CalendarTypes[c->calendar]);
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

PetscErrorCode ClockCFDate(const RunClock *c, char date[], size_t len)
{
  size_t n;

  PetscFunctionBeginUser;
  PetscCall(PetscStrncpy(date, c->start_date, len));
  for (char *p = date; *p; p++)
    if (*p == 'T') *p = ' ';
  PetscCall(PetscStrlen(date, &n));
  if (n && (date[n - 1] == 'Z' || date[n - 1] == 'z')) date[n - 1] = 0;
  PetscFunctionReturn(0);
}
