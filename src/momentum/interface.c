/* What the driver and the checkpoint ask of the momentum module: the settings they hand over, the state they read, its
 * part of the run summary (text and JSON), the end-of-run viewers of its TS, and the state a checkpoint carries. */
#include "momentum_impl.h"

PetscErrorCode MomentumSetClock(Momentum m, TS ts)
{
  PetscFunctionBeginUser;
  if (ts) PetscCall(PetscObjectReference((PetscObject)ts));
  PetscCall(TSDestroy(&m->ts));
  m->ts = ts;
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetChecks(Momentum m, PetscReal speed_factor, PetscBool ringing, PetscInt its_max)
{
  PetscFunctionBeginUser;
  m->opt.speed_factor  = speed_factor;
  m->opt.ringing_check = ringing;
  m->opt.its_max       = its_max;
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetUpManufactured(Momentum m, PetscBool transport_none, Vec cell)
{
  PetscFunctionBeginUser;
  if (!m->mms) PetscFunctionReturn(0);
  PetscCheck(transport_none, m->comm, PETSC_ERR_ARG_INCOMP, "-momentum_mms needs -transport none: the exact ice must stay put");
  PetscCall(MMSSetUp(m->mms, m->grid, m->rheo, m->forcing, m->opt.advection, cell));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumGetVelocity(Momentum m, Vec *U)
{
  PetscFunctionBeginUser;
  *U = m->U;
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumGetType(Momentum m, MomentumType *type)
{
  PetscFunctionBeginUser;
  *type = m->opt.type;
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumGetScheme(Momentum m, MomentumScheme *scheme)
{
  PetscFunctionBeginUser;
  *scheme = m->opt.scheme;
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumGetSnow(Momentum m, PetscReal *snow_load, PetscReal *rho_s)
{
  PetscFunctionBeginUser;
  if (snow_load) *snow_load = m->opt.snow_load;
  if (rho_s) *rho_s = m->opt.snow_density;
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumMonitor(Momentum m, PetscInt step, PetscReal time)
{
  PetscFunctionBeginUser;
  if (m->ts) PetscCall(TSMonitor(m->ts, step, time, m->U));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumEndView(Momentum m, TSConvergedReason reason, PetscInt steps, PetscReal time)
{
  PetscViewer       viewer;
  PetscViewerFormat format;
  PetscBool         flg;

  PetscFunctionBeginUser;
  if (!m->ts) PetscFunctionReturn(0);
  PetscCall(TSSetConvergedReason(m->ts, reason));
  PetscCall(PetscOptionsGetViewer(m->comm, NULL, NULL, "-ts_converged_reason", &viewer, &format, &flg));
  if (flg) {
    PetscCall(PetscViewerPushFormat(viewer, format));
    PetscCall(PetscViewerASCIIPrintf(viewer, "TS %s due to %s at step %" PetscInt_FMT ", t = %g s\n",
                                     reason > 0 ? "converged" : "diverged", TSConvergedReasons[reason], steps, (double)time));
    PetscCall(PetscViewerPopFormat(viewer));
    PetscCall(PetscViewerDestroy(&viewer));
  }
  PetscCall(TSViewFromOptions(m->ts, NULL, "-ts_view"));
  PetscCall(VecViewFromOptions(m->U, (PetscObject)m->ts, "-ts_view_solution"));
  PetscFunctionReturn(0);
}

const char *MomentumFailureStatus(Momentum m)
{
  return m->stats.speed_failed ? "speed_bound_exceeded" : "solver_failure";
}

PetscErrorCode MomentumFailed(Momentum m, PetscReal t, const char prefix[])
{
  PetscBool theta = PETSC_FALSE;

  PetscFunctionBeginUser;
  if (m->ts) PetscCall(PetscObjectTypeCompareAny((PetscObject)m->ts, &theta, TSTHETA, TSCN, ""));
  PetscCheck(!m->stats.speed_failed, m->comm, PETSC_ERR_PLIB,
             "At t = %g s every step of the momentum solve, down to %" PetscInt_FMT
             " retries (-momentum_retry_max), moved the ice faster than %g m/s, -check_speed_factor %g times the free drift "
             "%g m/s of its forcing: a stiff mode is ringing or growing. %s The last state is in %s.h5",
             (double)t, m->opt.retry_max, (double)m->scale.speed_bound, (double)m->opt.speed_factor, (double)m->scale.speed_drift,
             theta
                 ? "The theta method needs theta > 1/2 to damp the VP equations' stiff modes (docs/momentum.md); or the step is "
                   "too long."
                 : "Under backward Euler that is a step too long for the state, or a rheology that leaves the ice no strength "
                   "(-ice_nmax, -ice_zeta_max, -ice_strength: docs/momentum.md).",
             prefix);
  SETERRQ(m->comm, PETSC_ERR_NOT_CONVERGED,
          "The momentum solve failed at t = %g s after %" PetscInt_FMT
          " retries (-momentum_retry_max); the last state is in %s.h5",
          (double)t, m->opt.retry_max, prefix);
}

/* Text: the iterations, the inner solvers', the per-step figures, and the steps that ended on another test, on the
 * absolute one, or were cut by the speed bound. JSON: the same figures and the tolerances. */
PetscErrorCode MomentumView(Momentum m, PetscInt steps, PetscReal kinetic_energy, PetscReal rms_ice_speed, JSONWriter *w)
{
  PetscInt snes_its, ksp_its;

  PetscFunctionBeginUser;
  PetscCall(MomentumIterations(m, PETSC_TRUE, &snes_its, &ksp_its));
  if (w) {
    PetscCall(OutputJSONInt(w, "snes_iterations", snes_its));
    PetscCall(OutputJSONInt(w, "ksp_iterations", ksp_its));
    PetscCall(OutputJSONInt(w, "snes_inner_iterations", m->stats.inner_snes_its));
    PetscCall(OutputJSONInt(w, "ksp_inner_iterations", m->stats.inner_ksp_its));
    PetscCall(OutputJSONInt(w, "snes_failures", m->stats.snes_failures));
    PetscCall(OutputJSONInt(w, "snes_iterations_step_max", m->stats.snes_its_step_max));
    PetscCall(OutputJSONReal(w, "snes_residual_reduction_max", m->stats.rel_res_max));
    PetscCall(OutputJSONInt(w, "snes_steps_stopped_other_test", m->stats.snes_other_stops));
    PetscCall(OutputJSONInt(w, "snes_steps_accepted_unsolved", m->stats.snes_unsolved));
    PetscCall(OutputJSONInt(w, "snes_steps_converged_absolute", m->stats.snes_abs_stops));
    if (!MomentumIsEVP(m)) {
      PetscCall(OutputJSONString(w, "momentum_initial_guess", MomentumGuesses[m->opt.guess]));
      PetscCall(OutputJSONInt(w, "snes_steps_extrapolated", m->guess.extrapolated));
    }
    PetscCall(OutputJSONReal(w, "snes_atol_last", m->scale.atol));
    PetscCall(OutputJSONReal(w, "speed_bound_m_s", m->scale.speed_bound));
    PetscCall(OutputJSONInt(w, "speed_bound_cuts", m->stats.speed_cuts));
    PetscCall(OutputJSONReal(w, "snow_load_kg_m2", m->opt.snow_load));
    if (MomentumIsEVP(m)) {
      PetscCall(OutputJSONString(w, "momentum_solver", MomentumSolvers[m->opt.solver]));
      PetscCall(OutputJSONInt(w, "evp_subcycles", m->opt.evp_n));
      PetscCall(OutputJSONInt(w, "evp_steps_residual_above_drive", m->evp.steps_far));
      if (m->opt.solver == SOLVER_AEVP) {
        PetscCall(OutputJSONReal(w, "aevp_alpha_max", m->evp.alpha_max));
        PetscCall(OutputJSONReal(w, "aevp_beta_max", m->evp.beta_max));
      }
      PetscCall(OutputJSONReal(w, "evp_vp_residual_rel_max", m->evp.vp_res_max));
      PetscCall(OutputJSONReal(w, "evp_vp_residual_rel_last", m->evp.vp_res_last));
      PetscCall(OutputJSONRealArray(w, "evp_step_end_time_s", m->evp.nseries, 2, m->evp.series));
      PetscCall(OutputJSONRealArray(w, "evp_vp_residual_rel_steps", m->evp.nseries, 2, m->evp.series + 1));
    }
    if (m->mms) PetscCall(MMSWriteSummary(m->mms, m->grid, m->U, w));
    PetscFunctionReturn(0);
  }
  PetscCall(PetscPrintf(m->comm,
                        "  nonlinear iterations: %" PetscInt_FMT ", linear iterations: %" PetscInt_FMT
                        ", solver failures: %" PetscInt_FMT "\n",
                        snes_its, ksp_its, m->stats.snes_failures));
  if (m->stats.ninner)
    PetscCall(PetscPrintf(m->comm,
                          "  of which in the %" PetscInt_FMT " solver(s) inside the momentum SNES: %" PetscInt_FMT
                          " nonlinear (besides the outer ones) and %" PetscInt_FMT " linear iterations\n",
                          m->stats.ninner, m->stats.inner_snes_its, m->stats.inner_ksp_its));
  if (!m->ts) PetscFunctionReturn(0);
  if (MomentumIsEVP(m) && m->evp.steps_far)
    PetscCall(
        PetscPrintf(m->comm,
                    "  WARNING: %" PetscInt_FMT " of %" PetscInt_FMT " %s steps ended with a VP residual above the step's "
                    "drive: those steps are far from the viscous-plastic solution. More subcycles (-momentum_evp_subcycles)%s "
                    "bring them closer (docs/momentum.md, \"Convergence on box2001\")\n",
                    m->evp.steps_far, steps, m->opt.solver == SOLVER_MEVP ? "mEVP" : "aEVP",
                    m->opt.solver == SOLVER_MEVP ? ", or alpha = beta above the local stability bound (-momentum_evp_alpha, "
                                                   "-momentum_evp_beta; -momentum_solver aevp sets them from it),"
                                                 : ""));
  if (MomentumIsEVP(m)) {
    char relax[128]; /* how alpha and beta were set */
    if (m->opt.solver == SOLVER_AEVP)
      PetscCall(PetscSNPrintf(relax, sizeof(relax),
                              "alpha from each cell's bound, at most %g; beta at most %g, the drag's bound included",
                              (double)m->evp.alpha_max, (double)m->evp.beta_max));
    else
      PetscCall(PetscSNPrintf(relax, sizeof(relax), "alpha %g, beta %g", (double)m->opt.evp_alpha, (double)m->opt.evp_beta));
    PetscCall(PetscPrintf(m->comm,
                          "  %s: %" PetscInt_FMT " subcycles a step (%s); the implicit VP residual of a step's final iterate at "
                          "most %.3e of the step's drive (the last step's %.3e; each step's in the JSON summary, "
                          "evp_vp_residual_rel_steps); kinetic energy %.4e J, rms ice speed %.4g m/s\n",
                          m->opt.solver == SOLVER_AEVP ? "aEVP" : "mEVP", m->opt.evp_n, relax, (double)m->evp.vp_res_max,
                          (double)m->evp.vp_res_last, (double)kinetic_energy, (double)rms_ice_speed));
    PetscFunctionReturn(0);
  }
  {
    char reduced[64] = "no step converged on -snes_rtol"; /* every step was below its absolute tolerance */
    if (m->stats.snes_abs_stops < steps)
      PetscCall(PetscSNPrintf(reduced, sizeof(reduced), "residual reduced to at worst %.2e", (double)m->stats.rel_res_max));
    PetscCall(PetscPrintf(m->comm,
                          "  per accepted step: at most %" PetscInt_FMT " nonlinear iterations, %s; kinetic energy %.4e J, rms "
                          "ice speed %.4g m/s\n",
                          m->stats.snes_its_step_max, reduced, (double)kinetic_energy, (double)rms_ice_speed));
  }
  if (m->stats.snes_other_stops)
    PetscCall(PetscPrintf(m->comm,
                          "  %" PetscInt_FMT
                          " accepted steps ended on another test than the residual's (the step length -snes_stol, a trust "
                          "region, a fixed count); their residuals were measured, and %" PetscInt_FMT
                          " of them are above the residual test, kept by -momentum_accept_other_tests\n",
                          m->stats.snes_other_stops, m->stats.snes_unsolved));
  if (m->stats.snes_abs_stops)
    PetscCall(
        PetscPrintf(m->comm,
                    "  %" PetscInt_FMT " accepted steps converged on the absolute test (%s), not counted in the worst "
                    "reduction\n",
                    m->stats.snes_abs_stops,
                    m->opt.atol_user ? "-snes_atol" : "-snes_rtol times the force on ice at rest, or the residual's rounding"));
  if (m->stats.speed_cuts)
    PetscCall(PetscPrintf(m->comm, "  %" PetscInt_FMT " steps cut for a face speed above the bound (-check_speed_factor)\n",
                          m->stats.speed_cuts));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumStateItems(Momentum m, StateItem s[], PetscInt *n)
{
  PetscFunctionBeginUser;
  PetscCall(StateItemAdd(s, n, "snes_failures", PETSC_INT, &m->stats.snes_failures));
  PetscCall(StateItemAdd(s, n, "snes_residual_reduction_max", PETSC_REAL, &m->stats.rel_res_max));
  PetscCall(StateItemAdd(s, n, "snes_iterations_step_max", PETSC_INT, &m->stats.snes_its_step_max));
  PetscCall(StateItemAdd(s, n, "snes_inner_iterations", PETSC_INT, &m->stats.inner_snes_its));
  PetscCall(StateItemAdd(s, n, "ksp_inner_iterations", PETSC_INT, &m->stats.inner_ksp_its));
  PetscCall(StateItemAdd(s, n, "snes_steps_stopped_other_test", PETSC_INT, &m->stats.snes_other_stops));
  PetscCall(StateItemAdd(s, n, "snes_steps_accepted_unsolved", PETSC_INT, &m->stats.snes_unsolved));
  PetscCall(StateItemAdd(s, n, "snes_steps_converged_absolute", PETSC_INT, &m->stats.snes_abs_stops));
  PetscCall(StateItemAdd(s, n, "speed_bound_cuts", PETSC_INT, &m->stats.speed_cuts));
  PetscCall(StateItemAdd(s, n, "speed_start", PETSC_REAL, &m->scale.speed_start));
  PetscCall(StateItemAdd(s, n, "speed_drift", PETSC_REAL, &m->scale.speed_drift));
  PetscCall(StateItemAdd(s, n, "guess_dt_last", PETSC_REAL, &m->guess.dt_last)); /* MomentumGuessVector() */
  PetscCall(StateItemAdd(s, n, "snes_steps_extrapolated", PETSC_INT, &m->guess.extrapolated));
  if (MomentumIsEVP(m)) { /* the summary's figures over the whole run, not the restarted part */
    PetscCall(StateItemAdd(s, n, "evp_vp_residual_rel_max", PETSC_REAL, &m->evp.vp_res_max));
    PetscCall(StateItemAdd(s, n, "evp_steps_residual_above_drive", PETSC_INT, &m->evp.steps_far));
    PetscCall(StateItemAdd(s, n, "evp_steps_recorded", PETSC_INT, &m->evp.nseries)); /* MomentumEVPSeriesVector() */
    PetscCall(StateItemAdd(s, n, "aevp_alpha_max", PETSC_REAL, &m->evp.alpha_max));
    PetscCall(StateItemAdd(s, n, "aevp_beta_max", PETSC_REAL, &m->evp.beta_max));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumGetTSTime(Momentum m, PetscReal *t)
{
  PetscFunctionBeginUser;
  if (m->ts) PetscCall(TSGetTime(m->ts, t));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumDropKept(Momentum m)
{
  PetscFunctionBeginUser;
  m->pcs.pc_dt = 0.0;
  MomentumCarryReset(m); /* and the account with them: the restarted run opens its own at its first rebuild */
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumRestart(Momentum m, PetscInt snes_its, PetscInt ksp_its, PetscReal ts_time, PetscInt step)
{
  PetscFunctionBeginUser;
  m->stats.snes_its0 = snes_its;
  m->stats.ksp_its0  = ksp_its;
  if (m->ts) {
    PetscCall(TSSetTime(m->ts, ts_time));
    PetscCall(TSSetStepNumber(m->ts, step));
  }
  PetscFunctionReturn(0);
}
