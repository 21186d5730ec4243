/* The IcePIC object's life cycle: Create, SetFromOptions, SetUp, Run, Destroy; the PIC cycle itself is cycle.c. */
#include "icepic_impl.h"
#include "options.h"
#include "log.h"
#include "bandilu.h"

PetscErrorCode IcePICInitialize(void)
{
  PetscFunctionBeginUser;
  PetscCall(LogRegister());
  PetscCall(PCBandILURegister());
  PetscFunctionReturn(0);
}

/* Nothing to release yet: the log stages and events live until PetscFinalize(). Kept so that
 * callers pair it with IcePICInitialize() and need not change when something is added. */
PetscErrorCode IcePICFinalize(void)
{
  PetscFunctionBeginUser;
  PetscFunctionReturn(0);
}

PetscErrorCode IcePICCreate(MPI_Comm comm, IcePIC *icepic)
{
  IcePIC ip;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&ip));
  ip->comm         = comm;
  ip->status       = "not run";
  ip->lock_fd      = -1;
  ip->restart_time = -1;
  PetscCallMPI(MPI_Comm_dup(comm, &ip->comm_stop));
  PetscCall(GridCreate(comm, &ip->grid));
  PetscCall(ParticlesCreate(comm, &ip->particles));
  PetscCall(InterpCreate(comm, &ip->interp));
  PetscCall(RheologyDefaults(&ip->rheo));
  PetscCall(ForcingCreate(comm, &ip->forcing));
  PetscCall(MomentumCreate(comm, &ip->momentum));
  PetscCall(OutputCreate(comm, &ip->output));
  PetscCall(DiagnosticsCreate(comm, &ip->diag));
  PetscCall(RidgingCreate(comm, &ip->ridging));
  *icepic = ip;
  PetscFunctionReturn(0);
}

PetscErrorCode IcePICSetFromOptions(IcePIC ip)
{
  PetscFunctionBeginUser;
  PetscCall(PetscLogStagePush(IcePICStages[STAGE_SETUP]));
  PetscCall(PetscPushErrorHandler(OptionsErrorHandler, NULL));
  PetscOptionsBegin(ip->comm, "icepic_", "IcePIC run control", NULL);
  {
    PetscBool verbose = PETSC_FALSE;
    PetscCall(OptionsBool("-error_verbose",
                          "On a user's error (a bad option, value or file, a refused combination, a failed solve) print "
                          "PETSc's full report with its trace and the options, not IcePIC's message alone",
                          NULL, verbose, &verbose, NULL));
    OptionsSetErrorVerbose(verbose);
  }
  PetscCall(PetscOptionsInt("-progress", "Steps between progress lines (steps), in [0, 1e9]; 0 chooses about 10 lines a run",
                            NULL, ip->progress_every, &ip->progress_every, NULL));
  PetscCall(OptionsBool("-quiet", "Print no progress lines, only the summary", NULL, ip->quiet, &ip->quiet, NULL));
  PetscOptionsEnd();
  PetscCall(OptionsCheckInt(ip->comm, "icepic_progress", ip->progress_every, 0, 1000000000));
  PetscCall(OptionsUnusedFromOptions(ip->comm));
  PetscOptionsBegin(ip->comm, NULL, "Transport of the ice", NULL);
  PetscCall(OptionsEnum("-transport",
                        "How ice moves: pic (particles, the paper's method), upwind (first-order Eulerian baseline) or none "
                        "(ice held fixed while the momentum equation is solved)",
                        NULL, TransportTypes, (PetscEnum)ip->transport, (PetscEnum *)&ip->transport, NULL));
  PetscOptionsEnd();
  PetscCall(GridSetFromOptions(ip->grid));
  PetscCall(RheologySetFromOptions(ip->comm, &ip->rheo));
  /* on a geographic grid the Coriolis parameter comes from the middle latitude (an f-plane: over
   * Liaodong Bay f varies by 5 %); -coriolis_f still overrides it */
  if (ip->grid->geographic)
    PetscCall(ForcingSetCoriolisDefault(ip->forcing, 2.0 * GRID_EARTH_OMEGA * PetscSinReal(ip->grid->phi0 * PETSC_PI / 180.0)));
  PetscCall(ForcingSetFromOptions(ip->forcing));
  PetscCall(ClockSetFromOptions(ip->comm, &ip->clock)); /* the start date first: the initial ice file may be dated */
  PetscCall(ParticlesSetFromOptions(ip->particles, ip->grid, &ip->clock));
  PetscCall(InterpSetFromOptions(ip->interp, ip->grid));
  PetscCall(MomentumSetFromOptions(ip->momentum));
  {
    char date[sizeof(ip->clock.start_date)];
    PetscCall(ClockCFDate(&ip->clock, date, sizeof(date)));
    PetscCall(OutputSetDates(ip->output, ip->clock.dated ? date : NULL, CalendarTypes[ip->clock.calendar]));
  }
  PetscCall(OutputSetFromOptions(ip->output));
  PetscCall(DiagnosticsSetFromOptions(ip->diag));
  PetscCall(RidgingSetFromOptions(ip->ridging));
  {
    PetscBool ridging;
    PetscCall(RidgingIsEnabled(ip->ridging, &ridging));
    if (!ridging) PetscCall(RidgingDestroy(&ip->ridging)); /* a scene without the test holds none */
  }
  {
    const ForcingTerms *ft;
    PetscCall(ForcingGetTerms(ip->forcing, &ft));
    PetscCall(TideCreate(ip->comm, ip->grid, ft->f, ip->rheo.g, &ip->tide));
  }
  PetscCall(ProbesCreate(ip->comm, ip->grid, (PetscBool) !!ip->tide, &ip->probes));
  {
    const char *prefix;
    PetscCall(OutputGetPrefix(ip->output, &prefix));
    PetscCall(CheckpointCreate(ip->comm, prefix, &ip->checkpoint));
  }
  PetscCall(PetscPopErrorHandler());
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

PetscErrorCode IcePICSetUp(IcePIC ip)
{
  const ForcingTerms *ft;
  PetscBool           restart, air, water, tilt;
  PetscReal           mass0, hi0;
  const PetscReal    *init;

  PetscFunctionBeginUser;
  PetscCall(PetscLogStagePush(IcePICStages[STAGE_SETUP]));
  PetscCall(PetscPushErrorHandler(OptionsErrorHandler, NULL)); /* the solvers read their options here */
  PetscCall(ForcingGetTerms(ip->forcing, &ft));
  PetscCall(RheologySetUp(ip->comm, &ip->rheo, ft->rho_w));
  {
    PetscInt thinnest;
    PetscCall(GridThinnestPatch(ip->grid, &thinnest));
    PetscCall(InterpCheckPatch(ip->interp, ip->grid, thinnest));
  }
  PetscCall(GridSetUp(ip->grid, InterpStencilWidth(ip->interp)));
  PetscCall(InterpSetUp(ip->interp, ip->grid));
  {
    PetscReal h0;
    PetscCall(InterpGetSmoothingLength(ip->interp, &h0));
    PetscCall(ParticlesSetUp(ip->particles, ip->grid, ip->rheo.rho_i, h0));
  }
  PetscCall(InterpFitInitial(ip->interp, ip->grid, ip->particles));
  {
    PetscBool snow;
    PetscCall(ParticlesHasSnow(ip->particles, &snow));
    if (snow) { /* after the fit: each particle's snow covers the ice the fit gave it */
      PetscReal load;
      DM        das;
      PetscCall(MomentumGetSnow(ip->momentum, &load, NULL));
      PetscCheck(load == 0, ip->comm, PETSC_ERR_ARG_INCOMP,
                 "The snow field of -ice_init_file replaces the uniform -snow_thickness (%g kg/m^2 of snow here): give one "
                 "of them, or -ice_init_snow_var of a variable the file has not to read it",
                 (double)load);
      PetscCheck(ip->transport == TRANSPORT_PIC, ip->comm, PETSC_ERR_ARG_INCOMP,
                 "The snow field of -ice_init_file is carried by the particles: it needs -transport pic, not %s",
                 TransportTypes[ip->transport]);
      PetscCall(ParticlesSetUpSnow(ip->particles, ip->grid));
      PetscCall(DMDACreateCompatibleDMDA(ip->grid->dac, 1, &das));
      PetscCall(DMCreateGlobalVector(das, &ip->snow));
      PetscCall(PetscObjectSetName((PetscObject)ip->snow, "Vs"));
      PetscCall(DMDestroy(&das));
    }
  }
  PetscCall(InterpDensityStart(ip->interp, ip->grid, ip->particles));
  {
    MomentumType type;
    PetscCall(MomentumGetType(ip->momentum, &type));
    if (type == MOMENTUM_VP) PetscCall(ClockCreateTS(&ip->clock, ip->grid->dau)); /* a prescribed velocity needs none */
    PetscCall(MomentumSetClock(ip->momentum, ip->clock.ts));
  }
  {
    PetscReal speed_factor;
    PetscBool ringing;
    PetscInt  its_max;
    PetscCall(DiagnosticsGetChecks(ip->diag, &speed_factor, &ringing, &its_max));
    PetscCall(MomentumSetChecks(ip->momentum, speed_factor, ringing, its_max));
  }
  PetscCall(MomentumSetUp(ip->momentum, ip->grid, &ip->rheo, ip->forcing));
  PetscCall(OutputSetUp(ip->output, ip->grid));
  PetscCall(DMCreateGlobalVector(ip->grid->dac, &ip->cell));
  PetscCall(ParticlesGetMass(ip->particles, &mass0, NULL));
  PetscCall(DiagnosticsSetInitialMass(ip->diag, mass0));
  PetscCall(IcePICParticlesToGrid(ip));
  PetscCall(MomentumSetUpManufactured(ip->momentum, (PetscBool)(ip->transport == TRANSPORT_NONE), ip->cell));
  PetscCall(ParticlesGetInitialField(ip->particles, &init, NULL));
  PetscCall(ParticlesGetInitialThickness(ip->particles, &hi0));
  PetscCall(DiagnosticsSaveStart(ip->diag, ip->grid, ip->cell, init ? init + ip->grid->nx * ip->grid->ny : NULL));
  PetscCall(RidgingSetUp(ip->ridging, ip->grid, &ip->rheo, ip->forcing, hi0));
  if (ip->tide) {
    PetscCheck(ft->current_speed == 0, ip->comm, PETSC_ERR_ARG_INCOMP,
               "The tide model drives the water drag: -current_speed must be 0 with -tide_constituents");
    PetscCall(TideSetUp(ip->tide));
    PetscCall(DMCreateGlobalVector(ip->grid->dau, &ip->water));
    PetscCall(TideAdvance(ip->tide, 0.0, ip->water));
    PetscCall(MomentumSetWater(ip->momentum, ip->water));
  }
  PetscCall(ForcingSetUp(ip->forcing, ip->grid, &ip->clock));
  PetscCall(ForcingGetFields(ip->forcing, &air, &water, &tilt));
  PetscCheck(!ip->tide || !water, ip->comm, PETSC_ERR_ARG_INCOMP,
             "The tide model sets the current: -tide_constituents is incompatible with -forcing_field and -forcing_current_file");
  if (air) PetscCall(DMCreateGlobalVector(ip->grid->dau, &ip->air));
  if (water) PetscCall(DMCreateGlobalVector(ip->grid->dau, &ip->water));
  if (tilt) PetscCall(DMCreateGlobalVector(ip->grid->dau, &ip->tilt));
  PetscCall(OutputSetForcing(ip->output, ip->air, ip->water, ip->tilt));
  if (ip->snow) PetscCall(OutputSetSnow(ip->output, ip->snow));
  OptionsRecordFreeze(); /* the values a checkpoint keeps, and a restart compares, are those of the set-up */
  PetscCall(CheckpointIsRestart(ip->checkpoint, &restart));
  if (restart) { /* the state of the checkpoint replaces the initial one */
    PetscCall(CheckpointRead(ip));
    if (ip->transport == TRANSPORT_PIC) PetscCall(IcePICParticlesToGrid(ip));
    if (ip->tide) {
      PetscCall(TideAdvance(ip->tide, ip->time, ip->water));
      PetscCall(MomentumSetWater(ip->momentum, ip->water));
    }
  }
  /* the prescribed fields at the (re)start: files must cover the run from here to its end */
  PetscCall(ForcingCheckTimes(ip->forcing, ip->time, ip->clock.max_time));
  if (!ip->quiet) { /* what the run will do that its options do not say */
    PetscReal interval, w0, w1;
    PetscCall(OutputGetInterval(ip->output, &interval));
    if (interval > 0 &&
        PetscAbsReal(interval / ip->clock.dt - PetscFloorReal(interval / ip->clock.dt + 0.5)) > 1e-9 * interval / ip->clock.dt)
      PetscCall(PetscPrintf(ip->comm,
                            "IcePIC: note: -output_interval %g s is not a multiple of -ts_dt %g s: each output is written at the "
                            "first step's end at or after a multiple of %g s\n",
                            (double)interval, (double)ip->clock.dt, (double)interval));
    PetscCall(ForcingGetSeriesSpan(ip->forcing, &w0, &w1));
    if (w0 <= w1 && (w0 > ip->time || w1 < ip->clock.max_time))
      PetscCall(
          PetscPrintf(ip->comm,
                      "IcePIC: note: -wind_file covers %g to %g s and the run %g to %g s: outside its times the wind is held "
                      "at its first or last row\n",
                      (double)w0, (double)w1, (double)ip->time, (double)ip->clock.max_time));
  }
  if (ip->air || (ip->water && !ip->tide) || ip->tilt) {
    PetscCall(ForcingFieldEvaluate(ip->forcing, ip->grid, ip->time, ip->air, ip->tide ? NULL : ip->water, ip->tilt));
    if (ip->air) PetscCall(MomentumSetAir(ip->momentum, ip->air));
    if (ip->water && !ip->tide) PetscCall(MomentumSetWater(ip->momentum, ip->water));
    if (ip->tilt) PetscCall(MomentumSetTilt(ip->momentum, ip->tilt));
  }
  /* every option has been read by now: anything left is a mistake */
  PetscCall(OptionsCheckUsed(ip->comm, PETSC_FALSE));
  PetscCall(PetscPopErrorHandler());
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

PetscErrorCode IcePICGetExitCode(IcePIC ip, int *code)
{
  PetscFunctionBeginUser;
  *code = ip->exit_code;
  PetscFunctionReturn(0);
}

PetscErrorCode IcePICRun(IcePIC ip)
{
  PetscReal      wall0;
  PetscBool      ok = PETSC_TRUE, interrupted = PETSC_FALSE;
  int            signal_got = 0;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  wall0 = ip->wall0 = MPI_Wtime();
  PetscCall(IcePICInstallStopHandler(ip));
  PetscCall(PetscPushErrorHandler(IcePICRunErrorHandler, NULL));
  ierr = IcePICOpenOutputs(ip);
  if (!ierr) ierr = IcePICRunSteps(ip, &ok, &interrupted, &signal_got);
  if (ierr) { /* the handler stays pushed: a rank whose error the first rank prints stays quiet in main as well */
    PetscCall(IcePICRecordFailure(ip, ierr, wall0));
    PetscCall(ierr);
  }
  PetscCall(PetscPopErrorHandler());
  ip->wall   = MPI_Wtime() - wall0;
  ip->status = !ok ? MomentumFailureStatus(ip->momentum) : interrupted ? "interrupted" : "completed";
  if (ok && !interrupted) { /* a completed run whose ridge misses its tolerances has failed its check */
    PetscCall(RidgingVerdict(ip->ridging, ip->error, sizeof(ip->error)));
    if (ip->error[0]) {
      ip->status     = "failed";
      ip->error_code = PETSC_ERR_PLIB;
    }
  }
  PetscCall(OutputSetStatus(ip->output, ip->status));
  PetscCall(ProbesClose(ip->probes));
  PetscCall(RidgingClose(ip->ridging));
  PetscCall(IcePICWriteSummary(ip));
  FilesUnlock(ip->lock, &ip->lock_fd);
  PetscCall(MomentumEndView(ip->momentum,
                            !ok                                                           ? TS_DIVERGED_NONLINEAR_SOLVE
                            : interrupted                                                 ? TS_CONVERGED_USER
                            : ip->time >= ip->clock.max_time - ClockTolerance(&ip->clock) ? TS_CONVERGED_TIME
                                                                                          : TS_CONVERGED_ITS,
                            ip->steps, ip->time));
  PetscCall(OptionsCheckUsed(ip->comm, PETSC_TRUE));
  if (interrupted) { /* a clean end with a code of its own: PETSc's PETSC_ERR_SIG (59) is a crash's */
    const char *path;
    PetscCall(CheckpointGetPath(ip->checkpoint, &path));
    PetscCall(PetscPrintf(ip->comm,
                          "IcePIC: interrupted by signal %d at t = %g s; the checkpoint %s continues it (-restart_file)\n",
                          signal_got, (double)ip->time, path));
    ip->exit_code = ICEPIC_EXIT_INTERRUPTED;
    PetscFunctionReturn(0);
  }
  PetscCheck(!ip->error[0], ip->comm, PETSC_ERR_PLIB, "%s", ip->error);
  if (!ok) {
    const char *prefix;
    PetscCall(OutputGetPrefix(ip->output, &prefix));
    PetscCall(MomentumFailed(ip->momentum, ip->time, prefix));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode IcePICDestroy(IcePIC *icepic)
{
  IcePIC ip = *icepic;

  PetscFunctionBeginUser;
  if (!ip) PetscFunctionReturn(0);
  FilesUnlock(ip->lock, &ip->lock_fd); /* a run that stopped on an error */
  PetscCall(VecDestroy(&ip->cell));
  PetscCall(VecDestroy(&ip->snow));
  PetscCall(DiagnosticsDestroy(&ip->diag));
  PetscCall(ProbesDestroy(&ip->probes));
  PetscCall(TideDestroy(&ip->tide));
  PetscCall(CheckpointDestroy(&ip->checkpoint));
  PetscCall(VecDestroy(&ip->water));
  PetscCall(VecDestroy(&ip->air));
  PetscCall(VecDestroy(&ip->tilt));
  PetscCall(RidgingDestroy(&ip->ridging));
  PetscCall(OutputDestroy(&ip->output));
  PetscCall(MomentumDestroy(&ip->momentum));
  PetscCall(ClockDestroy(&ip->clock));
  PetscCall(ForcingDestroy(&ip->forcing));
  PetscCall(InterpDestroy(&ip->interp));
  PetscCall(ParticlesDestroy(&ip->particles));
  PetscCall(GridDestroy(&ip->grid));
  PetscCallMPI(MPI_Comm_free(&ip->comm_stop));
  PetscCall(PetscFree(ip));
  *icepic = NULL;
  PetscFunctionReturn(0);
}
