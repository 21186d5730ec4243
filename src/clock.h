/* The run clock, which the driver owns: the step of the PIC cycle, the end time and the step limit, read under the
 * TS's names (-ts_dt, -ts_max_time, -ts_max_steps) with IcePIC's units and ranges, and handed to the modules that need
 * them; the momentum equation's TS on that clock (ClockCreateTS(), MomentumSetClock()); and when the next output or checkpoint falls due. */
#ifndef ICEPIC_CLOCK_H
#define ICEPIC_CLOCK_H

#include <petscsys.h>

#include <petscts.h>
#include "calendar.h"

typedef struct {
  PetscReal dt;        /* the step (s) */
  PetscReal max_time;  /* the end time (s); a restarted run ends there too */
  PetscInt  max_steps; /* the most steps a run takes */
  TS        ts;        /* the momentum equation's integrator on this clock; NULL while the velocity is prescribed */
  /* -start_date: the date of t = 0 in -calendar, which places forcing files' records on the clock and dates the output's
   * times; without it the run is undated and refuses dated input */
  PetscBool    dated;
  char         start_date[64];
  CalendarType calendar;
  PetscReal    start_s; /* the start date in seconds of its calendar's count (CalendarParseDate()) */
} RunClock;

PETSC_INTERN PetscErrorCode ClockSetFromOptions(MPI_Comm, RunClock *);
/* The TS on the velocity grid dm, backward Euler unless -ts_type says otherwise, with the clock's step, end time and
 * step limit; the momentum module gives it its equations and solvers (MomentumSetClock()). */
PETSC_INTERN PetscErrorCode ClockCreateTS(RunClock *, DM dm);
PETSC_INTERN PetscErrorCode ClockDestroy(RunClock *);
/* The start date as CF's units write it ("YYYY-MM-DD hh:mm:ss": the ISO 'T' and a final 'Z' dropped). */
PETSC_INTERN PetscErrorCode ClockCFDate(const RunClock *, char date[], size_t len);

/* The first of interval, 2 interval, ... after t: the next output or checkpoint of a run (re)started at t. */
static inline PetscReal NextMultiple(PetscReal t, PetscReal interval)
{
  return interval * (PetscFloorReal(t / interval + 1e-9) + 1);
}

/* A time within this of the end time or of an output time is at it: the rounding of a sum of steps. */
static inline PetscReal ClockTolerance(const RunClock *c)
{
  return 1e-9 * c->dt;
}

#endif
