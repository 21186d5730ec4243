/* The PIC cycle (Sec. 3 of the paper), one time step as data flows:
 *   momentum solve on the grid -> G2P -> advect and migrate -> density (Eq. 16)
 *   -> smoothing length, concentration, thickness (Eqs. 17-18) -> P2G (Eqs. 8-9) -> pressure (Eq. 5) */
#if !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* sigaction */
#endif
#include "icepic_impl.h"
#include <signal.h>
#include <time.h>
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
  ip->comm    = comm;
  ip->status  = "not run";
  ip->lock_fd = -1;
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
  if (ip->grid->geographic) ip->forcing->f = 2.0 * GRID_EARTH_OMEGA * PetscSinReal(ip->grid->phi0 * PETSC_PI / 180.0);
  PetscCall(ForcingSetFromOptions(ip->forcing));
  PetscCall(ParticlesSetFromOptions(ip->particles, ip->grid));
  PetscCall(InterpSetFromOptions(ip->interp, ip->grid));
  PetscCall(MomentumSetFromOptions(ip->momentum));
  PetscCall(OutputSetFromOptions(ip->output));
  PetscCall(DiagnosticsSetFromOptions(ip->diag));
  PetscCall(RidgingSetFromOptions(ip->ridging));
  if (!ip->ridging->enabled) PetscCall(RidgingDestroy(&ip->ridging)); /* a scene without the test holds none */
  PetscCall(TideCreate(ip->comm, ip->grid, ip->forcing->f, ip->rheo.g, &ip->tide));
  PetscCall(ProbesCreate(ip->comm, ip->grid, (PetscBool) !!ip->tide, &ip->probes));
  PetscCall(CheckpointCreate(ip->comm, ip->output->prefix, &ip->checkpoint));
  PetscCall(PetscPopErrorHandler());
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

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

/* The ice mass the grid must hold: the particles', or under upwind transport the initial mass less
 * what left through open sides. */
static PetscReal ExpectedMass(IcePIC ip)
{
  return ip->transport == TRANSPORT_PIC ? ip->particles->mass : ip->diag->mass_initial - ip->upwind_lost;
}

static PetscReal MassLost(IcePIC ip)
{
  return ip->transport == TRANSPORT_PIC ? ip->particles->mass_lost : ip->upwind_lost;
}

static PetscErrorCode ParticlesToGrid(IcePIC ip)
{
  PetscFunctionBeginUser;
  PetscCall(InterpP2G(ip->interp, ip->grid, ip->particles, PETSC_FALSE, ip->cell));
  PetscCall(ComputePressure(ip));
  PetscCall(DiagnosticsCheckMass(ip->diag, ip->grid, ExpectedMass(ip), ip->cell, ip->rheo.rho_i));
  PetscFunctionReturn(0);
}

/* Eq. 15 over one step, in sub-steps of at most courant_max cells, each followed by migration so
 * that no particle is ever farther from its rank than the ghost region reaches. */
static PetscErrorCode AdvanceParticles(IcePIC ip, PetscReal dt)
{
  Particles p = ip->particles;
  Grid      g = ip->grid;
  Vec       U = ip->momentum->U;
  PetscReal umax, h;
  PetscInt  nsub;

  PetscFunctionBeginUser;
  PetscCall(VecNorm(U, NORM_INFINITY, &umax));
  nsub = PetscMax(1, (PetscInt)PetscCeilReal(umax * dt / (p->courant_max * PetscMin(g->dx, g->dy)) - 1e-12));
  h    = dt / nsub;
  for (PetscInt s = 0; s < nsub; s++) {
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_G2P]));
    PetscCall(InterpG2P(ip->interp, g, U, p));
    PetscCall(PetscLogStagePop());
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_ADVECT]));
    if (p->scheme == ADVECTION_RK2) {
      PetscCall(ParticlesSaveStart(p));
      PetscCall(ParticlesMove(p, g, 0.5 * h, PETSC_FALSE, PETSC_FALSE));
      PetscCall(InterpG2P(ip->interp, g, U, p)); /* the midpoint lies within half a cell of the rank: its ghosts cover it */
      PetscCall(ParticlesMove(p, g, h, PETSC_TRUE, PETSC_TRUE));
    } else
      PetscCall(ParticlesMove(p, g, h, PETSC_FALSE, PETSC_TRUE));
    PetscCall(ParticlesMigrate(p, g));
    PetscCall(PetscLogStagePop());
  }
  if (p->sort_interval && (ip->steps + 1) % p->sort_interval == 0) PetscCall(ParticlesSortByCell(p, g, NULL));
  PetscFunctionReturn(0);
}

PetscErrorCode IcePICSetUp(IcePIC ip)
{
  PetscFunctionBeginUser;
  PetscCall(PetscLogStagePush(IcePICStages[STAGE_SETUP]));
  PetscCall(PetscPushErrorHandler(OptionsErrorHandler, NULL)); /* the solvers read their options here */
  PetscCall(RheologySetUp(ip->comm, &ip->rheo, ip->forcing->rho_w));
  PetscCall(GridSetUp(ip->grid, InterpStencilWidth(ip->interp)));
  PetscCall(InterpSetUp(ip->interp, ip->grid));
  PetscCall(ParticlesSetUp(ip->particles, ip->grid, ip->rheo.rho_i, ip->interp->h0));
  PetscCall(InterpFitInitial(ip->interp, ip->grid, ip->particles));
  PetscCall(InterpDensityStart(ip->interp, ip->grid, ip->particles));
  ip->momentum->opt.speed_factor  = ip->diag->speed_factor;
  ip->momentum->opt.ringing_check = ip->diag->ringing;
  ip->momentum->opt.its_max       = ip->diag->its_max;
  PetscCall(MomentumSetUp(ip->momentum, ip->grid, &ip->rheo, ip->forcing));
  PetscCall(OutputSetUp(ip->output, ip->grid));
  PetscCall(DMCreateGlobalVector(ip->grid->dac, &ip->cell));
  ip->diag->mass_initial = ip->particles->mass;
  PetscCall(ParticlesToGrid(ip));
  if (ip->momentum->mms) {
    PetscCheck(ip->transport == TRANSPORT_NONE, ip->comm, PETSC_ERR_ARG_INCOMP,
               "-momentum_mms needs -transport none: the exact ice must stay put");
    PetscCall(MMSSetUp(ip->momentum->mms, ip->grid, &ip->rheo, ip->forcing, ip->momentum->opt.advection, ip->cell));
  }
  PetscCall(DiagnosticsSaveStart(ip->diag, ip->grid, ip->cell,
                                 ip->particles->init_field ? ip->particles->init_field + ip->grid->nx * ip->grid->ny : NULL));
  PetscCall(RidgingSetUp(ip->ridging, ip->grid, &ip->rheo, ip->forcing, ip->particles->hi0));
  if (ip->tide) {
    PetscCheck(ip->forcing->current_speed == 0, ip->comm, PETSC_ERR_ARG_INCOMP,
               "The tide model drives the water drag: -current_speed must be 0 with -tide_constituents");
    PetscCall(TideSetUp(ip->tide));
    PetscCall(DMCreateGlobalVector(ip->grid->dau, &ip->water));
    PetscCall(TideAdvance(ip->tide, 0.0, ip->water));
    PetscCall(MomentumSetWater(ip->momentum, ip->water));
  }
  if (ip->forcing->field) {
    PetscCheck(!ip->tide, ip->comm, PETSC_ERR_ARG_INCOMP,
               "Options -forcing_field and -tide_constituents are incompatible: both set the current");
    PetscCall(DMCreateGlobalVector(ip->grid->dau, &ip->water));
    PetscCall(DMCreateGlobalVector(ip->grid->dau, &ip->air));
    PetscCall(ForcingFieldEvaluate(ip->forcing, ip->grid, 0.0, ip->air, ip->water));
    PetscCall(MomentumSetWater(ip->momentum, ip->water));
    PetscCall(MomentumSetAir(ip->momentum, ip->air));
  }
  OptionsRecordFreeze(); /* the values a checkpoint keeps, and a restart compares, are those of the set-up */
  if (ip->checkpoint && ip->checkpoint->restart[0]) { /* the state of the checkpoint replaces the initial one */
    PetscCall(CheckpointRead(ip));
    if (ip->transport == TRANSPORT_PIC) PetscCall(ParticlesToGrid(ip));
    if (ip->tide) {
      PetscCall(TideAdvance(ip->tide, ip->time, ip->water));
      PetscCall(MomentumSetWater(ip->momentum, ip->water));
    }
  }
  /* every option has been read by now: anything left is a mistake */
  PetscCall(OptionsCheckUsed(ip->comm, PETSC_FALSE));
  PetscCall(PetscPopErrorHandler());
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteOutput(IcePIC ip)
{
  PetscFunctionBeginUser;
  PetscCall(PetscLogStagePush(IcePICStages[STAGE_OUTPUT]));
  PetscCall(RidgingProfile(ip->ridging, ip->grid, ip->cell, ip->rheo.rho_i, ip->time, PETSC_TRUE));
  PetscCall(OutputWrite(ip->output, ip->grid, ip->particles, ip->cell, ip->momentum->U, ip->rheo.rho_i, ip->time));
  if (ip->ridging) {
    /* the cross-wind profile of this step (made above), and once the analytic one */
    PetscCall(OutputWriteProfile(ip->output, "/ridging", "profile", ip->ridging->n, ip->ridging->profile, PETSC_FALSE));
    if (ip->output->count == 0)
      PetscCall(
          OutputWriteProfile(ip->output, "/ridging", "profile_analytic", ip->ridging->n, ip->ridging->analytic, PETSC_TRUE));
  }
  PetscCall(OutputEndStep(ip->output, ip->grid, ip->time));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

/* SIGTERM or SIGINT (a batch queue's time limit, a user's Ctrl-C): the run finishes its step, writes a checkpoint and
 * its summary with status "interrupted", and exits with PETSC_ERR_SIG. */
static volatile sig_atomic_t stop_signal = 0;
static void                  StopHandler(int sig)
{
  stop_signal = sig;
}

static PetscErrorCode WriteSummaryJSON(IcePIC ip)
{
  JSONWriter  w;
  PetscMPIInt size;
  Momentum    m = ip->momentum;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(ip->comm, &size));
  PetscCall(OutputJSONOpen(ip->output, &w));
  PetscCall(OutputJSONString(&w, "status", ip->status));
  if (ip->error_code) {
    PetscCall(OutputJSONInt(&w, "error_code", ip->error_code));
    PetscCall(OutputJSONString(&w, "error", ip->error));
  }
  PetscCall(OutputJSONInt(&w, "steps", ip->steps));
  PetscCall(OutputJSONReal(&w, "simulated_time_s", ip->time));
  PetscCall(OutputJSONReal(&w, "wall_time_s", ip->wall));
  PetscCall(OutputJSONInt(&w, "ranks", size));
  PetscCall(OutputJSONInt(&w, "grid_nx", ip->grid->nx));
  PetscCall(OutputJSONInt(&w, "grid_ny", ip->grid->ny));
  PetscCall(OutputJSONInt(&w, "particles", ip->particles->n_global));
  PetscCall(OutputJSONString(&w, "transport", TransportTypes[ip->transport]));
  PetscCall(OutputJSONReal(&w, "mass_final_kg", ExpectedMass(ip)));
  PetscCall(OutputJSONReal(&w, "mass_lost_open_boundary_kg", MassLost(ip)));
  PetscCall(OutputJSONInt(&w, "particles_lost_open_boundary", ip->particles->n_lost));
  PetscCall(OutputJSONReal(&w, "ice_density_kg_m3", ip->rheo.rho_i));
  PetscCall(OutputJSONInt(&w, "output_steps", ip->output->count));
  if (ip->interp->density == DENSITY_SPH && (ip->interp->sph_check_factor > 0 || ip->interp->sph_check_mean > 0)) {
    PetscCall(OutputJSONReal(&w, "sph_grid_density_factor_max", ip->interp->sph_factor_peak));
    PetscCall(OutputJSONReal(&w, "sph_grid_density_mean_log_max", ip->interp->sph_mean_peak));
  }
  if (ip->interp->fit_status != INIT_FIT_NONE) {
    PetscCall(OutputJSONString(&w, "init_fit", ip->interp->fit_status == INIT_FIT_FITTED ? "fitted" : "rejected"));
    PetscCall(OutputJSONReal(&w, "init_fit_misfit_cell_values", ip->interp->fit_misfit0));
    PetscCall(OutputJSONReal(&w, "init_fit_misfit", ip->interp->fit_misfit));
    PetscCall(OutputJSONReal(&w, "init_fit_min", ip->interp->fit_min));
    PetscCall(OutputJSONReal(&w, "init_fit_max", ip->interp->fit_max));
    PetscCall(OutputJSONInt(&w, "init_fit_iterations", ip->interp->fit_its));
    PetscCall(OutputJSONString(&w, "init_fit_solve", ip->interp->fit_converged ? "converged" : "not converged"));
  }
  /* each module's own figures */
  PetscCall(DiagnosticsWriteSummary(ip->diag, &w));
  PetscCall(RidgingWriteSummary(ip->ridging, &w));
  PetscCall(MomentumWriteSummary(m, &w));
  PetscCall(OutputJSONClose(&w));
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteSummary(IcePIC ip)
{
  PetscMPIInt size;
  Momentum    m = ip->momentum;

  PetscFunctionBeginUser;
  PetscCall(WriteSummaryJSON(ip));
  PetscCallMPI(MPI_Comm_size(ip->comm, &size));
  PetscCall(PetscPrintf(ip->comm, "IcePIC run summary\n"));
  PetscCall(PetscPrintf(ip->comm, "  status: %s\n", ip->status));
  PetscCall(PetscPrintf(ip->comm, "  ranks: %d\n", size));
  PetscCall(PetscPrintf(ip->comm, "  grid: %" PetscInt_FMT " x %" PetscInt_FMT " cells\n", ip->grid->nx, ip->grid->ny));
  PetscCall(PetscPrintf(ip->comm, "  particles: %" PetscInt_FMT "\n", ip->particles->n_global));
  PetscCall(PetscPrintf(ip->comm, "  steps: %" PetscInt_FMT ", simulated time %g s, wall time %g s\n", ip->steps,
                        (double)ip->time, (double)ip->wall));
  PetscCall(PetscPrintf(ip->comm,
                        "  nonlinear iterations: %" PetscInt_FMT ", linear iterations: %" PetscInt_FMT
                        ", solver failures: %" PetscInt_FMT "\n",
                        ip->snes_its, ip->ksp_its, m->stats.snes_failures));
  if (m->stats.ninner)
    PetscCall(PetscPrintf(ip->comm,
                          "  of which in the %" PetscInt_FMT " solver(s) inside the momentum SNES: %" PetscInt_FMT
                          " nonlinear (besides the outer ones) and %" PetscInt_FMT " linear iterations\n",
                          m->stats.ninner, m->stats.inner_snes_its, m->stats.inner_ksp_its));
  if (m->ts) {
    char reduced[64] = "no step converged on -snes_rtol"; /* every step was below its absolute tolerance */
    if (m->stats.snes_abs_stops < ip->steps)
      PetscCall(PetscSNPrintf(reduced, sizeof(reduced), "residual reduced to at worst %.2e", (double)m->stats.rel_res_max));
    PetscCall(
        PetscPrintf(ip->comm,
                    "  per accepted step: at most %" PetscInt_FMT " nonlinear iterations, %s; kinetic energy %.4e J, rms ice "
                    "speed %.4g m/s\n",
                    m->stats.snes_its_step_max, reduced, (double)ip->diag->kinetic_energy, (double)ip->diag->rms_ice_speed));
  }
  if (m->ts && m->stats.snes_other_stops)
    PetscCall(PetscPrintf(ip->comm,
                          "  %" PetscInt_FMT
                          " accepted steps ended on another test than the residual's (the step length -snes_stol, a trust "
                          "region, a fixed count); their residuals were measured, and %" PetscInt_FMT
                          " of them are above the residual test, kept by -momentum_accept_other_tests\n",
                          m->stats.snes_other_stops, m->stats.snes_unsolved));
  if (m->ts && m->stats.snes_abs_stops)
    PetscCall(
        PetscPrintf(ip->comm,
                    "  %" PetscInt_FMT " accepted steps converged on the absolute test (%s), not counted in the worst "
                    "reduction\n",
                    m->stats.snes_abs_stops,
                    m->opt.atol_user ? "-snes_atol" : "-snes_rtol times the force on ice at rest, or the residual's rounding"));
  if (m->ts && m->stats.speed_cuts)
    PetscCall(PetscPrintf(ip->comm, "  %" PetscInt_FMT " steps cut for a face speed above the bound (-check_speed_factor)\n",
                          m->stats.speed_cuts));
  PetscCall(PetscPrintf(ip->comm, "  transport: %s\n", TransportTypes[ip->transport]));
  if (ip->interp->fit_status == INIT_FIT_FITTED)
    PetscCall(PetscPrintf(ip->comm,
                          "  initial concentration: fitted (-ice_init_fit), its first deposit within %.1e of the given field "
                          "(the cell values' %.1e)\n",
                          (double)ip->interp->fit_misfit, (double)ip->interp->fit_misfit0));
  else if (ip->interp->fit_status == INIT_FIT_REJECTED && !ip->interp->fit_converged)
    PetscCall(PetscPrintf(ip->comm,
                          "  initial concentration: the given cell values, deposited within %.1e of them; the fit "
                          "(-ice_init_fit) did not converge in %" PetscInt_FMT " iterations (-ice_init_fit_ksp_*)\n",
                          (double)ip->interp->fit_misfit0, ip->interp->fit_its));
  else if (ip->interp->fit_status == INIT_FIT_REJECTED)
    PetscCall(PetscPrintf(ip->comm,
                          "  initial concentration: the given cell values, deposited within %.1e of them; the fit "
                          "(-ice_init_fit) would need values in [%.3f, %.3f], outside (0, 1]\n",
                          (double)ip->interp->fit_misfit0, (double)ip->interp->fit_min, (double)ip->interp->fit_max));
  PetscCall(PetscPrintf(ip->comm, "  ice mass: initial %.6e kg, final %.6e kg; grid against ice within %.1e (relative)\n",
                        (double)ip->diag->mass_initial, (double)ExpectedMass(ip), (double)ip->diag->mass_err_max));
  if (ip->grid->any_open)
    PetscCall(PetscPrintf(ip->comm, "  left through open boundaries: %.6e kg (%" PetscInt_FMT " particles)\n",
                          (double)MassLost(ip), ip->particles->n_lost));
  if (ip->diag->return_check)
    PetscCall(PetscPrintf(
        ip->comm,
        "  back at the start: N error L1 %.4f, L2 %.4f, Linf %.4f; edge displacement %.1f m; area ratio %.6f, mass ratio %.15f; "
        "N in [%.4f, %.4f]\n",
        (double)ip->diag->ret_l1, (double)ip->diag->ret_l2, (double)ip->diag->ret_linf, (double)ip->diag->ret_edge,
        (double)ip->diag->ret_area_ratio, (double)ip->diag->ret_mass_ratio, (double)ip->diag->ret_nmin,
        (double)ip->diag->ret_nmax));
  PetscCall(PetscPrintf(ip->comm,
                        "  max mean thickness %g m, max ice speed %g m/s (max face speed %g m/s, open water included)\n",
                        (double)ip->diag->max_h, (double)ip->diag->max_ice_speed, (double)ip->diag->max_speed));
  if (ip->output->enabled)
    PetscCall(
        PetscPrintf(ip->comm, "  output: %s.h5, %s.xmf, %s.json\n", ip->output->prefix, ip->output->prefix, ip->output->prefix));
  else
    PetscCall(PetscPrintf(ip->comm, "  output: %s.json\n", ip->output->prefix));
  PetscFunctionReturn(0);
}

/* One implicit momentum step of at most dt from t0 with the forcing at its end (backward Euler), and the ice carried by
 * the velocity it gives: the particles moved, their density, thickness and concentration (Eqs. 15-18), and the grid
 * fields they deposit (Eqs. 8-9). The coupled scheme takes one a step, the split scheme two. */
static PetscErrorCode AdvanceStep(IcePIC ip, PetscReal t0, PetscReal dt, PetscReal *dt_taken, PetscBool *ok)
{
  Momentum m = ip->momentum;

  PetscFunctionBeginUser;
  PetscCall(PetscLogStagePush(IcePICStages[STAGE_MOMENTUM]));
  PetscCall(ForcingSetTime(ip->forcing, t0 + dt)); /* backward Euler: the wind at the end of the step */
  if (ip->air) {                                   /* and the wind field */
    PetscCall(ForcingFieldEvaluate(ip->forcing, ip->grid, t0 + dt, ip->air, NULL));
    PetscCall(MomentumSetAir(m, ip->air));
  }
  if (ip->tide) { /* and the tidal current at the end of the step */
    PetscCall(TideAdvance(ip->tide, t0 + dt, ip->water));
    PetscCall(MomentumSetWater(m, ip->water));
  }
  PetscCall(MomentumSetCellFields(m, ip->cell));
  PetscCall(MomentumStep(m, dt, dt_taken, ok));
  PetscCall(PetscLogStagePop());
  if (!*ok) PetscFunctionReturn(0);

  if (ip->transport == TRANSPORT_PIC) {
    PetscCall(AdvanceParticles(ip, *dt_taken));
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_DENSITY]));
    if (ip->interp->density == DENSITY_GRID) PetscCall(InterpP2G(ip->interp, ip->grid, ip->particles, PETSC_TRUE, ip->cell));
    PetscCall(InterpDensity(ip->interp, ip->grid, ip->particles, ip->cell));
    PetscCall(ParticlesUpdateThickness(ip->particles, ip->rheo.nmax));
    PetscCall(PetscLogStagePop());
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_P2G]));
    PetscCall(ParticlesToGrid(ip));
    PetscCall(PetscLogStagePop());
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_DENSITY]));
    PetscCall(InterpCheckSPH(ip->interp, ip->grid, ip->particles, ip->cell, t0 + *dt_taken));
    PetscCall(PetscLogStagePop());
  } else if (ip->transport == TRANSPORT_UPWIND) {
    PetscCall(PetscLogStagePush(IcePICStages[STAGE_ADVECT]));
    PetscCall(EulerianAdvect(ip->grid, ip->cell, m->U, *dt_taken, ip->rheo.rho_i, ip->rheo.nmax, &ip->upwind_lost));
    PetscCall(ComputePressure(ip));
    PetscCall(DiagnosticsCheckMass(ip->diag, ip->grid, ExpectedMass(ip), ip->cell, ip->rheo.rho_i));
    PetscCall(PetscLogStagePop());
  }
  PetscFunctionReturn(0);
}

/* The steps from the start (or the restart) to the end time, a stop signal or a failed step; then the last output, the
 * checkpoint and the final figures. */
static PetscErrorCode RunSteps(IcePIC ip, PetscBool *ok_out, PetscBool *interrupted_out, int *signal_out)
{
  Momentum  m = ip->momentum;
  PetscReal next_out, eps;
  PetscInt  every, nsteps_est;
  PetscBool ok = PETSC_TRUE, written = PETSC_FALSE, interrupted = PETSC_FALSE;
  int       signal_got = 0; /* the largest signal number any rank received */
  PetscReal wall_start = MPI_Wtime(), time_start = ip->time;

  PetscFunctionBeginUser;
  eps        = 1e-9 * m->opt.dt;
  nsteps_est = (PetscInt)PetscCeilReal(m->opt.max_time / m->opt.dt - 1e-9);
  nsteps_est = PetscMin(nsteps_est, m->opt.max_steps);
  every      = ip->progress_every ? ip->progress_every : PetscMax(1, nsteps_est / 10);
  PetscCall(DiagnosticsVelocity(ip->diag, ip->grid, m->U, ip->cell, m->opt.snow_load));
  PetscCall(ProbesRecord(ip->probes, ip->grid, ip->time, ip->cell, m->U, ip->rheo.rho_i, ip->tide ? ip->tide->da : NULL,
                         ip->tide ? ip->tide->X : NULL));
  PetscCall(WriteOutput(ip));
  next_out = ip->output->interval > 0 ? NextMultiple(ip->time, ip->output->interval) : PETSC_MAX_REAL;
  if (!ip->quiet)
    PetscCall(PetscPrintf(
        ip->comm, "IcePIC: %" PetscInt_FMT " particles on %" PetscInt_FMT " x %" PetscInt_FMT " cells, dt %g s, to t = %g s\n",
        ip->particles->n_global, ip->grid->nx, ip->grid->ny, (double)m->opt.dt, (double)m->opt.max_time));
  while (ip->time < m->opt.max_time - eps && ip->steps < m->opt.max_steps) {
    PetscReal dt = PetscMin(m->opt.dt, m->opt.max_time - ip->time), dt_taken, dt_courant;

    if (m->opt.scheme == SCHEME_SPLIT) { /* the paper's half steps (Sec. 3.2): U implicit, then V implicit */
      PetscReal first = 0, second = 0;
      PetscCall(MomentumSetExplicit(m, 1));
      PetscCall(AdvanceStep(ip, ip->time, 0.5 * dt, &first, &ok));
      if (ok) {
        PetscCall(MomentumSetExplicit(m, 0));
        PetscCall(AdvanceStep(ip, ip->time + first, first, &second, &ok)); /* as long as the first: the pair stays even */
      }
      if (!ok) {
        ip->time += first; /* the first half's state is the run's last */
        break;
      }
      dt_taken   = first + second;
      dt_courant = PetscMax(first, second); /* each half starts from the pressure of its own particles */
    } else {
      PetscCall(AdvanceStep(ip, ip->time, dt, &dt_taken, &ok));
      if (!ok) break;
      dt_courant = dt_taken;
    }

    ip->time += dt_taken;
    ip->steps++;
    if (ip->steps == 1) PetscCall(OptionsCheckInnerSolversUsed(ip->comm)); /* read at the first set-up of the solver */
    if (m->ts) PetscCall(TSMonitor(m->ts, ip->steps, ip->time, m->U));
    PetscCall(DiagnosticsVelocity(ip->diag, ip->grid, m->U, ip->cell, m->opt.snow_load));
    if (m->ts && ip->transport != TRANSPORT_NONE) /* a prescribed flow has no pressure to lag */
      PetscCall(DiagnosticsCheckCourant(ip->diag, ip->grid, dt_courant, ip->time));
    PetscCall(ProbesRecord(ip->probes, ip->grid, ip->time, ip->cell, m->U, ip->rheo.rho_i, ip->tide ? ip->tide->da : NULL,
                           ip->tide ? ip->tide->X : NULL));
    if (ip->ridging) {
      PetscCall(RidgingProfile(ip->ridging, ip->grid, ip->cell, ip->rheo.rho_i, ip->time, PETSC_FALSE));
      PetscCall(RidgingHistory(ip->ridging, ip->time, ip->diag->kinetic_energy));
    }
    written = PETSC_FALSE;
    if (ip->time >= next_out - eps) {
      PetscCall(WriteOutput(ip));
      written = PETSC_TRUE;
      while (next_out <= ip->time + eps) next_out += ip->output->interval;
    }
    if (ip->checkpoint && ip->time >= ip->checkpoint->next - eps) {
      PetscCall(CheckpointWrite(ip));
      while (ip->checkpoint->next <= ip->time + eps) ip->checkpoint->next += ip->checkpoint->interval;
    }
    {
      int local = (int)stop_signal;
      PetscCallMPI(MPI_Allreduce(&local, &signal_got, 1, MPI_INT, MPI_MAX, ip->comm));
      if (signal_got) {
        interrupted = PETSC_TRUE;
        PetscCall(
            PetscPrintf(ip->comm, "  signal %d at t = %g s: writing a checkpoint and stopping\n", signal_got, (double)ip->time));
        break;
      }
    }
    if (!ip->quiet && ip->steps % every == 0) { /* the time left at the pace of the run so far */
      PetscReal wall = MPI_Wtime() - wall_start, done = ip->time - time_start;
      PetscReal left = done > 0 ? wall * (m->opt.max_time - ip->time) / done : 0;
      PetscCall(PetscPrintf(ip->comm,
                            "  step %6" PetscInt_FMT "  t = %10.1f s  max h = %.4f m  max ice speed = %.4f m/s  wall %.1f s, "
                            "about %.1f s left\n",
                            ip->steps, (double)ip->time, (double)ip->diag->max_h, (double)ip->diag->max_ice_speed, (double)wall,
                            (double)left));
    }
  }
  if (!written && ip->steps > 0) PetscCall(WriteOutput(ip));
  PetscCall(ProbesWriteHDF5(ip->probes, ip->output));
  PetscCall(MomentumIterations(m, PETSC_TRUE, &ip->snes_its, &ip->ksp_its));
  if (interrupted && !ip->checkpoint) PetscCall(CheckpointCreateForced(ip->comm, ip->output->prefix, &ip->checkpoint));
  if (ip->checkpoint) { /* a completed or interrupted run ends on a checkpoint */
    if (ok && (interrupted || ip->checkpoint->interval > 0) && ip->checkpoint->time_last < ip->time)
      PetscCall(CheckpointWrite(ip));
  }
  PetscCall(DiagnosticsReturnToStart(ip->diag, ip->grid, ip->cell));
  PetscCall(RidgingFinal(ip->ridging, ip->grid, ip->cell, ip->rheo.rho_i));
  *ok_out          = ok;
  *interrupted_out = interrupted;
  *signal_out      = signal_got;
  PetscFunctionReturn(0);
}

/* What TSSolve() shows at its end, for the options that ask: IcePIC steps the TS itself (TSStep, between the PIC
 * phases), so -ts_view, -ts_view_solution and -ts_converged_reason are honoured here, with the reason the run ended. */
static PetscErrorCode TSEndViewers(IcePIC ip, PetscBool ok, PetscBool interrupted)
{
  Momentum          m = ip->momentum;
  PetscViewer       viewer;
  PetscViewerFormat format;
  PetscBool         flg;
  TSConvergedReason reason;

  PetscFunctionBeginUser;
  if (!m->ts) PetscFunctionReturn(0);
  reason = !ok                                              ? TS_DIVERGED_NONLINEAR_SOLVE
           : interrupted                                    ? TS_CONVERGED_USER
           : ip->time >= m->opt.max_time - 1e-9 * m->opt.dt ? TS_CONVERGED_TIME
                                                            : TS_CONVERGED_ITS;
  PetscCall(TSSetConvergedReason(m->ts, reason));
  PetscCall(PetscOptionsGetViewer(ip->comm, NULL, NULL, "-ts_converged_reason", &viewer, &format, &flg));
  if (flg) {
    PetscCall(PetscViewerPushFormat(viewer, format));
    PetscCall(PetscViewerASCIIPrintf(viewer, "TS %s due to %s at step %" PetscInt_FMT ", t = %g s\n",
                                     reason > 0 ? "converged" : "diverged", TSConvergedReasons[reason], ip->steps,
                                     (double)ip->time));
    PetscCall(PetscViewerPopFormat(viewer));
    PetscCall(PetscViewerDestroy(&viewer));
  }
  PetscCall(TSViewFromOptions(m->ts, NULL, "-ts_view"));
  PetscCall(VecViewFromOptions(m->U, (PetscObject)m->ts, "-ts_view_solution"));
  PetscFunctionReturn(0);
}

/* Creates the run's files. They are created here, when the run starts, and not at set-up: a mistyped option, a refused
 * restart or -help leaves an earlier run's files as they were. The summary comes first and says "running" until the
 * end, and the HDF5 file says so too, so that a killed run is never taken for a completed one. */
static PetscErrorCode OpenOutputs(IcePIC ip)
{
  PetscFunctionBeginUser;
  /* before anything of an earlier run is removed or written: a prefix another run writes now is refused */
  PetscCall(PetscSNPrintf(ip->lock, sizeof(ip->lock), "%s.lock", ip->output->prefix));
  PetscCall(FilesLock(ip->comm, ip->lock, &ip->lock_fd));
  ip->files_open = PETSC_TRUE;
  ip->status     = "running";
  PetscCall(WriteSummaryJSON(ip));
  PetscCall(OutputOpen(ip->output, ip->grid));
  PetscCall(ProbesOpen(ip->probes, ip->output->prefix));
  PetscCall(RidgingOpen(ip->ridging, ip->output->prefix));
  PetscFunctionReturn(0);
}

/* A run stopped by an error (a non-finite or vanished mass, a full disk, a solver library's failure) records it in its
 * summary and its HDF5 file before it exits. That takes every rank: they first agree, within a grace period, that all
 * of them stopped. An error seen by one rank only leaves the others inside a collective call; the files then keep
 * "running", and main's MPI_Abort ends the job, so nothing waits for ever. */
static PetscErrorCode RecordFailure(IcePIC ip, PetscErrorCode code, PetscReal wall0)
{
  MPI_Request    req;
  int            done     = 0;
  double         t0       = MPI_Wtime();
  const char    *text     = NULL;
  char          *specific = NULL;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  if (!ip->files_open) PetscFunctionReturn(0); /* refused before its files were its own: they are another run's */
  PetscCallMPI(MPI_Ibarrier(ip->comm_stop, &req));
  while (!done && MPI_Wtime() - t0 < 10.0) {
    PetscCallMPI(MPI_Test(&req, &done, MPI_STATUS_IGNORE));
    if (!done) {
      struct timespec ms = {0, 1000000};
      nanosleep(&ms, NULL);
    }
  }
  if (!done) {
    PetscCall(PetscFPrintf(PETSC_COMM_SELF, stderr,
                           "IcePIC: the other ranks did not stop within 10 s; the summary and the HDF5 file still say "
                           "\"running\"\n"));
    PetscFunctionReturn(0);
  }
  PetscCall(PetscErrorMessage(code, &text, &specific));
  ip->status     = "failed";
  ip->error_code = code;
  PetscCall(PetscSNPrintf(ip->error, sizeof(ip->error), "%s%s%s", text ? text : "", specific && specific[0] ? ": " : "",
                          specific ? specific : ""));
  ip->wall = MPI_Wtime() - wall0;
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = OutputSetStatus(ip->output, ip->status);
  if (!ierr) ierr = WriteSummaryJSON(ip);
  PetscCall(PetscPopErrorHandler());
  if (ierr)
    PetscCall(PetscPrintf(ip->comm, "IcePIC: could not record the failure in the output files either (error %d)\n", (int)ierr));
  FilesUnlock(ip->lock, &ip->lock_fd);
  PetscFunctionReturn(0);
}

/* PETSc's traceback handler, except on the ranks other than the first of a communicator that fails together: they
 * return the error (instead of sleeping and exiting, the default), so that every rank reaches RecordFailure(). */
static PetscErrorCode RunErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n,
                                      PetscErrorType p, const char *mess, void *ctx)
{
  static PetscBool quiet = PETSC_FALSE; /* this rank's error is printed by the first rank */
  PetscMPIInt      rank  = 0;

  if (comm != PETSC_COMM_SELF && comm != MPI_COMM_NULL) MPI_Comm_rank(comm, &rank);
  if (p == PETSC_ERROR_INITIAL) quiet = (PetscBool)(rank != 0);
  if (rank == 0 && !quiet) return PetscTraceBackErrorHandler(comm, line, fun, file, n, p, mess, ctx);
  return n;
}

PetscErrorCode IcePICRun(IcePIC ip)
{
  Momentum       m = ip->momentum;
  PetscReal      wall0;
  PetscBool      ok = PETSC_TRUE, interrupted = PETSC_FALSE;
  int            signal_got = 0;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  wall0 = MPI_Wtime();
  {
    struct sigaction sa;
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = StopHandler;
    sigemptyset(&sa.sa_mask);
    PetscCheck(!sigaction(SIGTERM, &sa, NULL) && !sigaction(SIGINT, &sa, NULL), ip->comm, PETSC_ERR_SYS,
               "Cannot install the SIGTERM/SIGINT handler");
  }
  PetscCall(PetscPushErrorHandler(RunErrorHandler, NULL));
  ierr = OpenOutputs(ip);
  if (!ierr) ierr = RunSteps(ip, &ok, &interrupted, &signal_got);
  if (ierr) { /* the handler stays pushed: a rank whose error the first rank prints stays quiet in main as well */
    PetscCall(RecordFailure(ip, ierr, wall0));
    PetscCall(ierr);
  }
  PetscCall(PetscPopErrorHandler());
  ip->wall   = MPI_Wtime() - wall0;
  ip->status = !ok           ? (m->stats.speed_failed ? "speed_bound_exceeded" : "solver_failure")
               : interrupted ? "interrupted"
                             : "completed";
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
  PetscCall(WriteSummary(ip));
  FilesUnlock(ip->lock, &ip->lock_fd);
  PetscCall(TSEndViewers(ip, ok, interrupted));
  PetscCall(OptionsCheckUsed(ip->comm, PETSC_TRUE));
  PetscCheck(!interrupted, ip->comm, PETSC_ERR_SIG,
             "Interrupted by signal %d at t = %g s; the checkpoint %s continues it (-restart_file)", signal_got, (double)ip->time,
             ip->checkpoint->path);
  PetscCheck(!ip->error[0], ip->comm, PETSC_ERR_PLIB, "%s", ip->error);
  PetscCheck(ok || !m->stats.speed_failed, ip->comm, PETSC_ERR_PLIB,
             "At t = %g s every step of the momentum solve, down to %" PetscInt_FMT
             " retries (-momentum_retry_max), moved the ice faster than %g m/s, -check_speed_factor %g times the free drift "
             "%g m/s of its forcing: a stiff mode is ringing or growing. The theta method needs theta > 1/2 to damp the VP "
             "equations' stiff modes (docs/momentum.md); or the step is too long. The last state is in %s.h5",
             (double)ip->time, m->opt.retry_max, (double)m->scale.speed_bound, (double)m->opt.speed_factor,
             (double)m->scale.speed_drift, ip->output->prefix);
  PetscCheck(ok, ip->comm, PETSC_ERR_NOT_CONVERGED,
             "The momentum solve failed at t = %g s after %" PetscInt_FMT
             " retries (-momentum_retry_max); the last state is in %s.h5",
             (double)ip->time, m->opt.retry_max, ip->output->prefix);
  PetscFunctionReturn(0);
}

PetscErrorCode IcePICDestroy(IcePIC *icepic)
{
  IcePIC ip = *icepic;

  PetscFunctionBeginUser;
  if (!ip) PetscFunctionReturn(0);
  FilesUnlock(ip->lock, &ip->lock_fd); /* a run that stopped on an error */
  PetscCall(VecDestroy(&ip->cell));
  PetscCall(DiagnosticsDestroy(&ip->diag));
  PetscCall(ProbesDestroy(&ip->probes));
  PetscCall(TideDestroy(&ip->tide));
  PetscCall(CheckpointDestroy(&ip->checkpoint));
  PetscCall(VecDestroy(&ip->water));
  PetscCall(VecDestroy(&ip->air));
  PetscCall(RidgingDestroy(&ip->ridging));
  PetscCall(OutputDestroy(&ip->output));
  PetscCall(MomentumDestroy(&ip->momentum));
  PetscCall(ForcingDestroy(&ip->forcing));
  PetscCall(InterpDestroy(&ip->interp));
  PetscCall(ParticlesDestroy(&ip->particles));
  PetscCall(GridDestroy(&ip->grid));
  PetscCallMPI(MPI_Comm_free(&ip->comm_stop));
  PetscCall(PetscFree(ip));
  *icepic = NULL;
  PetscFunctionReturn(0);
}
