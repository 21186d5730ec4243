/* The PIC cycle (Sec. 3 of the paper), one time step as data flows:
 *   momentum solve on the grid -> G2P -> advect and migrate -> density (Eq. 16)
 *   -> smoothing length, concentration, thickness (Eqs. 17-18) -> P2G (Eqs. 8-9) -> pressure (Eq. 5) */
#if !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* sigaction */
#endif
#include "icepic_impl.h"
#include <signal.h>
#include <string.h>
#include "options.h"
#include "log.h"

/* Eq. 5 at every owned cell, from the deposited h_i and N. The deposited N of a disordered particle
 * set can exceed N_max by interpolation noise (1.7e-5 after a full turn of the rotation scene);
 * it is capped, which changes neither the deposited mass M nor h_i. */
static PetscErrorCode ComputePressure(IcePIC ip)
{
  CellField   **c;
  DMDALocalInfo info;

  PetscFunctionBeginUser;
  PetscCall(DMDAGetLocalInfo(ip->grid->dac, &info));
  PetscCall(DMDAVecGetArray(ip->grid->dac, ip->cell, &c));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      c[j][i].N = PetscMin(c[j][i].N, ip->rheo.nmax);
      c[j][i].P = RheologyPressure(&ip->rheo, c[j][i].hi, c[j][i].N);
    }
  PetscCall(DMDAVecRestoreArray(ip->grid->dac, ip->cell, &c));
  PetscFunctionReturn(0);
}

PetscErrorCode IcePICParticlesToGrid(IcePIC ip)
{
  PetscReal mass;

  PetscFunctionBeginUser;
  PetscCall(InterpP2G(ip->interp, ip->grid, ip->particles, PETSC_FALSE, ip->cell, ip->snow));
  PetscCall(ComputePressure(ip));
  PetscCall(IcePICExpectedMass(ip, &mass));
  PetscCall(DiagnosticsCheckMass(ip->diag, ip->grid, mass, ip->cell, ip->rheo.rho_i));
  PetscFunctionReturn(0);
}

/* Eq. 15 over one step, in sub-steps of at most courant_max cells, each followed by migration so
 * that no particle is ever farther from its rank than the ghost region reaches. */
static PetscErrorCode AdvanceParticles(IcePIC ip, PetscReal dt)
{
  Particles       p = ip->particles;
  Grid            g = ip->grid;
  Vec             U;
  PetscReal       umax, h, courant_max;
  PetscInt        nsub;
  AdvectionScheme scheme;
  PetscBool       sort;

  PetscFunctionBeginUser;
  PetscCall(MomentumGetVelocity(ip->momentum, &U));
  PetscCall(ParticlesGetAdvection(p, &scheme, &courant_max));
  PetscCall(VecNorm(U, NORM_INFINITY, &umax));
  nsub = PetscMax(1, (PetscInt)PetscCeilReal(umax * dt / (courant_max * PetscMin(g->dx, g->dy)) - 1e-12));
  h    = dt / nsub;
  for (PetscInt s = 0; s < nsub; s++) {
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_G2P]));
    PetscCall(InterpG2P(ip->interp, g, U, ip->cell, p));
    PetscCall(PetscLogStagePop());
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_ADVECT]));
    if (scheme == ADVECTION_RK2) {
      PetscCall(ParticlesSaveStart(p));
      PetscCall(ParticlesMove(p, g, 0.5 * h, PETSC_FALSE, PETSC_FALSE));
      /* the midpoint lies within half a cell of the rank: its ghosts cover it */
      PetscCall(InterpG2P(ip->interp, g, U, ip->cell, p));
      PetscCall(ParticlesMove(p, g, h, PETSC_TRUE, PETSC_TRUE));
    } else
      PetscCall(ParticlesMove(p, g, h, PETSC_FALSE, PETSC_TRUE));
    PetscCall(ParticlesMigrate(p, g));
    PetscCall(PetscLogStagePop());
  }
  PetscCall(ParticlesSortDue(p, ip->steps + 1, &sort));
  if (sort) PetscCall(ParticlesSortByCell(p, g, NULL));
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteOutput(IcePIC ip)
{
  Vec      U;
  PetscInt count;

  PetscFunctionBeginUser;
  PetscCall(MomentumGetVelocity(ip->momentum, &U));
  PetscCall(PetscLogStagePush(IcePICStages[STAGE_OUTPUT]));
  PetscCall(RidgingProfile(ip->ridging, ip->grid, ip->cell, ip->rheo.rho_i, ip->time, PETSC_TRUE));
  PetscCall(OutputWrite(ip->output, ip->grid, ip->particles, ip->cell, U, ip->rheo.rho_i, ip->time));
  PetscCall(OutputGetCount(ip->output, &count));
  PetscCall(RidgingWriteOutput(ip->ridging, ip->output, (PetscBool)(count == 0))); /* the profile made above */
  PetscCall(OutputEndStep(ip->output, ip->grid, ip->time));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

/* SIGTERM or SIGINT (a batch queue's time limit, a user's Ctrl-C): the run finishes its step, writes a checkpoint and
 * its summary with status "interrupted", and exits with ICEPIC_EXIT_INTERRUPTED (100). */
static volatile sig_atomic_t stop_signal = 0;
static void                  StopHandler(int sig)
{
  stop_signal = sig;
}

PetscErrorCode IcePICInstallStopHandler(IcePIC ip)
{
  struct sigaction sa;

  PetscFunctionBeginUser;
  memset(&sa, 0, sizeof(sa));
  sa.sa_handler = StopHandler;
  sigemptyset(&sa.sa_mask);
  PetscCheck(!sigaction(SIGTERM, &sa, NULL) && !sigaction(SIGINT, &sa, NULL), ip->comm, PETSC_ERR_SYS,
             "Cannot install the SIGTERM/SIGINT handler");
  PetscFunctionReturn(0);
}

/* One implicit momentum step of at most dt from t0 with the forcing at its end (backward Euler), and the ice carried by
 * the velocity it gives: the particles moved, their density, thickness and concentration (Eqs. 15-18), and the grid
 * fields they deposit (Eqs. 8-9). The coupled scheme takes one a step, the split scheme two. */
static PetscErrorCode AdvanceStep(IcePIC ip, PetscReal t0, PetscReal dt, PetscReal *dt_taken, PetscBool *ok)
{
  Momentum  m = ip->momentum;
  Vec       U;
  PetscReal mass;

  PetscFunctionBeginUser;
  if (ip->air || ip->tilt || (ip->water && !ip->tide)) { /* the prescribed fields at the end of the step */
    Vec water = ip->tide ? NULL : ip->water;
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_FORCING]));
    PetscCall(ForcingFieldEvaluate(ip->forcing, ip->grid, t0 + dt, ip->air, water, ip->tilt));
    if (ip->air) PetscCall(MomentumSetAir(m, ip->air));
    if (water) PetscCall(MomentumSetWater(m, water));
    if (ip->tilt) PetscCall(MomentumSetTilt(m, ip->tilt));
    PetscCall(PetscLogStagePop());
  }
  PetscCall(PetscLogStagePush(IcePICStages[STAGE_MOMENTUM]));
  PetscCall(ForcingSetTime(ip->forcing, t0 + dt)); /* backward Euler: the wind at the end of the step */
  if (ip->tide) {                                  /* and the tidal current at the end of the step */
    PetscCall(TideAdvance(ip->tide, t0 + dt, ip->water));
    PetscCall(MomentumSetWater(m, ip->water));
  }
  PetscCall(MomentumSetCellFields(m, ip->cell));
  if (ip->snow) PetscCall(MomentumSetSnow(m, ip->snow));
  PetscCall(MomentumStep(m, dt, dt_taken, ok));
  PetscCall(PetscLogStagePop());
  if (!*ok) PetscFunctionReturn(0);

  if (ip->transport == TRANSPORT_PIC) {
    PetscCall(AdvanceParticles(ip, *dt_taken));
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_DENSITY]));
    PetscCall(InterpDensity(ip->interp, ip->grid, ip->particles, ip->cell));
    PetscCall(ParticlesUpdateThickness(ip->particles, ip->rheo.nmax));
    PetscCall(PetscLogStagePop());
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_P2G]));
    PetscCall(IcePICParticlesToGrid(ip));
    PetscCall(PetscLogStagePop());
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_DENSITY]));
    PetscCall(InterpCheckSPH(ip->interp, ip->grid, ip->particles, ip->cell, t0 + *dt_taken));
    PetscCall(PetscLogStagePop());
  } else if (ip->transport == TRANSPORT_UPWIND) {
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_ADVECT]));
    PetscCall(MomentumGetVelocity(m, &U));
    PetscCall(EulerianAdvect(ip->grid, ip->cell, U, *dt_taken, ip->rheo.rho_i, ip->rheo.nmax, &ip->upwind_lost));
    PetscCall(ComputePressure(ip));
    PetscCall(IcePICExpectedMass(ip, &mass));
    PetscCall(DiagnosticsCheckMass(ip->diag, ip->grid, mass, ip->cell, ip->rheo.rho_i));
    PetscCall(PetscLogStagePop());
  }
  PetscFunctionReturn(0);
}

/* One step of the PIC cycle under the momentum scheme: the coupled step, or the paper's two half steps (Sec. 3.2), U
 * implicit with V explicit and then V implicit with U explicit, each moving the ice. *dt_courant is the longest single
 * advance of the ice, for the Courant check. A failed split step keeps its first half's state as the run's last. */
static PetscErrorCode StepUnderScheme(IcePIC ip, PetscReal dt, PetscReal *dt_taken, PetscReal *dt_courant, PetscBool *ok)
{
  MomentumScheme scheme;
  PetscReal      first = 0, second = 0;

  PetscFunctionBeginUser;
  PetscCall(MomentumGetScheme(ip->momentum, &scheme));
  if (scheme == SCHEME_COUPLED) {
    PetscCall(AdvanceStep(ip, ip->time, dt, dt_taken, ok));
    *dt_courant = *dt_taken;
    PetscFunctionReturn(0);
  }
  PetscCall(MomentumSetExplicit(ip->momentum, 1));
  PetscCall(AdvanceStep(ip, ip->time, 0.5 * dt, &first, ok));
  if (*ok) {
    PetscCall(MomentumSetExplicit(ip->momentum, 0));
    PetscCall(AdvanceStep(ip, ip->time + first, first, &second, ok)); /* as long as the first: the pair stays even */
  }
  if (!*ok) ip->time += first;
  *dt_taken   = first + second;
  *dt_courant = PetscMax(first, second); /* each half starts from the pressure of its own particles */
  PetscFunctionReturn(0);
}

/* The figures of the state at the current time: the velocity's diagnostics, the probes, and the ridging test's. */
static PetscErrorCode RecordState(IcePIC ip)
{
  Vec       U, tX;
  DM        tda;
  PetscReal snow, rho_s;

  PetscFunctionBeginUser;
  PetscCall(MomentumGetVelocity(ip->momentum, &U));
  PetscCall(MomentumGetSnow(ip->momentum, &snow, &rho_s));
  PetscCall(DiagnosticsVelocity(ip->diag, ip->grid, U, ip->cell, snow, rho_s, ip->snow));
  PetscCall(DiagnosticsRecordPeaks(ip->diag, ip->time));
  PetscCall(TideGetState(ip->tide, &tda, &tX));
  PetscCall(ProbesRecord(ip->probes, ip->grid, ip->time, ip->cell, U, ip->rheo.rho_i, tda, tX));
  PetscFunctionReturn(0);
}

/* After an accepted step: the solver's monitors, the figures of the new state, its Courant check, and the ridging test's
 * profile and history. */
static PetscErrorCode AfterStep(IcePIC ip, PetscReal dt_courant)
{
  MomentumType type;
  Vec          U, tX;
  DM           tda;
  PetscReal    snow, rho_s;

  PetscFunctionBeginUser;
  PetscCall(MomentumGetType(ip->momentum, &type));
  PetscCall(MomentumGetVelocity(ip->momentum, &U));
  PetscCall(MomentumGetSnow(ip->momentum, &snow, &rho_s));
  if (ip->steps == 1) PetscCall(OptionsCheckInnerSolversUsed(ip->comm)); /* read at the first set-up of the solver */
  PetscCall(MomentumMonitor(ip->momentum, ip->steps, ip->time));
  PetscCall(DiagnosticsVelocity(ip->diag, ip->grid, U, ip->cell, snow, rho_s, ip->snow));
  PetscCall(DiagnosticsRecordPeaks(ip->diag, ip->time));
  if (type == MOMENTUM_VP && ip->transport != TRANSPORT_NONE) /* a prescribed flow has no pressure to lag */
    PetscCall(DiagnosticsCheckCourant(ip->diag, ip->grid, dt_courant, ip->time));
  PetscCall(TideGetState(ip->tide, &tda, &tX));
  PetscCall(ProbesRecord(ip->probes, ip->grid, ip->time, ip->cell, U, ip->rheo.rho_i, tda, tX));
  if (ip->ridging) {
    PetscReal ke;
    PetscCall(DiagnosticsGetEnergy(ip->diag, &ke, NULL));
    PetscCall(RidgingProfile(ip->ridging, ip->grid, ip->cell, ip->rheo.rho_i, ip->time, PETSC_FALSE));
    PetscCall(RidgingHistory(ip->ridging, ip->time, ke));
  }
  PetscFunctionReturn(0);
}

/* The output and the checkpoint that are due at the current time; *written says whether this step was written. */
static PetscErrorCode WriteDue(IcePIC ip, PetscReal *next_out, PetscBool *written)
{
  const PetscReal eps = ClockTolerance(&ip->clock);
  PetscReal       interval;

  PetscFunctionBeginUser;
  PetscCall(OutputGetInterval(ip->output, &interval));
  *written = PETSC_FALSE;
  if (ip->time >= *next_out - eps) {
    PetscCall(WriteOutput(ip));
    *written = PETSC_TRUE;
    while (*next_out <= ip->time + eps) *next_out += interval;
  }
  PetscCall(CheckpointWriteDue(ip, eps));
  PetscFunctionReturn(0);
}

/* The ranks agree whether any of them received a stop signal (the largest signal number), after a whole step. */
static PetscErrorCode AgreeOnStop(IcePIC ip, int *signal_got)
{
  int local = (int)stop_signal;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Allreduce(&local, signal_got, 1, MPI_INT, MPI_MAX, ip->comm));
  if (*signal_got)
    PetscCall(
        PetscPrintf(ip->comm, "  signal %d at t = %g s: writing a checkpoint and stopping\n", *signal_got, (double)ip->time));
  PetscFunctionReturn(0);
}

/* A progress line every `every` steps, with the time left at the pace of the run so far. */
static PetscErrorCode Progress(IcePIC ip, PetscInt every, PetscReal wall_start, PetscReal time_start)
{
  PetscReal wall = MPI_Wtime() - wall_start, done = ip->time - time_start;
  PetscReal left = done > 0 ? wall * (ip->clock.max_time - ip->time) / done : 0, max_h, max_speed;

  PetscFunctionBeginUser;
  if (ip->quiet || ip->steps % every) PetscFunctionReturn(0);
  PetscCall(DiagnosticsGetMaxima(ip->diag, &max_h, &max_speed));
  PetscCall(PetscPrintf(ip->comm,
                        "  step %6" PetscInt_FMT "  t = %10.1f s  max h = %.4f m  max ice speed = %.4f m/s  wall %.1f s, "
                        "about %.1f s left\n",
                        ip->steps, (double)ip->time, (double)max_h, (double)max_speed, (double)wall, (double)left));
  PetscFunctionReturn(0);
}

/* The start of the run's steps: the figures and the output of the initial (or restarted) state, the first output time,
 * and the steps between progress lines (about 10 a run unless -icepic_progress says). */
static PetscErrorCode StartSteps(IcePIC ip, PetscReal *next_out, PetscInt *every)
{
  PetscInt  nsteps_est = (PetscInt)PetscCeilReal(ip->clock.max_time / ip->clock.dt - 1e-9);
  PetscReal interval;
  PetscInt  n_global;

  PetscFunctionBeginUser;
  nsteps_est = PetscMin(nsteps_est, ip->clock.max_steps);
  *every     = ip->progress_every ? ip->progress_every : PetscMax(1, nsteps_est / 10);
  PetscCall(RecordState(ip));
  PetscCall(WriteOutput(ip));
  PetscCall(OutputGetInterval(ip->output, &interval));
  *next_out = interval > 0 ? NextMultiple(ip->time, interval) : PETSC_MAX_REAL;
  PetscCall(ParticlesGetCounts(ip->particles, &n_global, NULL));
  if (!ip->quiet)
    PetscCall(PetscPrintf(
        ip->comm, "IcePIC: %" PetscInt_FMT " particles on %" PetscInt_FMT " x %" PetscInt_FMT " cells, dt %g s, to t = %g s\n",
        n_global, ip->grid->nx, ip->grid->ny, (double)ip->clock.dt, (double)ip->clock.max_time));
  PetscFunctionReturn(0);
}

/* The end of the run's steps: the last state's output (unless its step was written), the probes' series, the
 * checkpoint a completed or interrupted run ends on, and the final figures. */
static PetscErrorCode FinishSteps(IcePIC ip, PetscBool ok, PetscBool interrupted, PetscBool written)
{
  PetscFunctionBeginUser;
  if (!written && ip->steps > 0) PetscCall(WriteOutput(ip));
  PetscCall(ProbesWriteHDF5(ip->probes, ip->output));
  if (interrupted && !ip->checkpoint) {
    const char *prefix;
    PetscCall(OutputGetPrefix(ip->output, &prefix));
    PetscCall(CheckpointCreateForced(ip->comm, prefix, &ip->checkpoint));
  }
  PetscCall(CheckpointWriteFinal(ip, ok, interrupted));
  PetscCall(DiagnosticsReturnToStart(ip->diag, ip->grid, ip->cell));
  PetscCall(RidgingFinal(ip->ridging, ip->grid, ip->cell, ip->rheo.rho_i));
  PetscFunctionReturn(0);
}

/* The PIC cycle from the start (or the restart) to the end time, a stop signal or a failed step: each step a momentum
 * solve and the ice it moves (StepUnderScheme()), the new state's figures, the outputs that are due, and the ranks'
 * agreement on a stop. */
PetscErrorCode IcePICRunSteps(IcePIC ip, PetscBool *ok, PetscBool *interrupted, int *signal_got)
{
  const PetscReal eps = ClockTolerance(&ip->clock), wall_start = MPI_Wtime(), time_start = ip->time;
  PetscReal       next_out = PETSC_MAX_REAL;
  PetscInt        every;
  PetscBool       written = PETSC_FALSE;

  PetscFunctionBeginUser;
  *ok = PETSC_TRUE, *interrupted = PETSC_FALSE, *signal_got = 0;
  PetscCall(StartSteps(ip, &next_out, &every));
  while (ip->time < ip->clock.max_time - eps && ip->steps < ip->clock.max_steps) {
    PetscReal dt_taken = 0, dt_courant = 0;

    PetscCall(StepUnderScheme(ip, PetscMin(ip->clock.dt, ip->clock.max_time - ip->time), &dt_taken, &dt_courant, ok));
    if (!*ok) break;
    ip->time += dt_taken;
    ip->steps++;
    PetscCall(AfterStep(ip, dt_courant));
    PetscCall(WriteDue(ip, &next_out, &written));
    PetscCall(AgreeOnStop(ip, signal_got));
    if ((*interrupted = (PetscBool)(*signal_got != 0))) break;
    PetscCall(Progress(ip, every, wall_start, time_start));
  }
  PetscCall(FinishSteps(ip, *ok, *interrupted, written));
  PetscFunctionReturn(0);
}
