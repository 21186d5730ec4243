/* One step of the momentum solve: the tolerance and bounds from its forces, the TS step, its retries and its figures. */
#include "momentum_impl.h"

/* The prescribed field at the faces; shut faces (walls, coasts) carry none. */
static PetscErrorCode PrescribedVelocity(Momentum m)
{
  Grid          g = m->grid;
  FaceField   **u;
  DMDALocalInfo info;

  PetscFunctionBeginUser;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMDAVecGetArray(g->dau, m->U, &u));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      PetscReal yu = (j + 0.5) * g->dy, xv = (i + 0.5) * g->dx; /* U at (i dx, yu), V at (xv, j dy) */
      if (m->opt.prescribed == PRESCRIBED_UNIFORM) {
        u[j][i].u = m->opt.pu;
        u[j][i].v = m->opt.pv;
      } else {
        u[j][i].u = -m->opt.omega * (yu - m->opt.rot_center[1]);
        u[j][i].v = m->opt.omega * (xv - m->opt.rot_center[0]);
      }
      if (FaceKindOf(g, i, j, 0) == FACE_SHUT) u[j][i].u = 0.0;
      if (FaceKindOf(g, i, j, 1) == FACE_SHUT) u[j][i].v = 0.0;
    }
  PetscCall(DMDAVecRestoreArray(g->dau, m->U, &u));
  PetscFunctionReturn(0);
}

/* A theta method (TSTHETA, TSCN) whose step leaves the fastest decay rate unresolved would flip that mode's sign
 * every step: refused, with the largest step that resolves it (docs/momentum.md, "Time integrators and step sizes"). */
static PetscErrorCode RingingCheck(Momentum m, PetscReal dt, PetscReal t0)
{
  PetscBool theta;

  PetscFunctionBeginUser;
  PetscCall(PetscObjectTypeCompareAny((PetscObject)m->ts, &theta, TSTHETA, TSCN, ""));
  if (theta) { /* TSCN is TSTHETA's type with theta 1/2 and the end point */
    PetscReal th;
    PetscCall(TSThetaGetTheta(m->ts, &th));
    /* the state decides it, so it is a failed check of the run (exit 77), not bad input */
    PetscCheck(th >= 1 || m->scale.decay_rate * dt <= 1.0 / (1.0 - th), m->comm, PETSC_ERR_PLIB,
               "The theta method with theta = %g does not damp this scene's stiffest mode at t = %g s: it decays at %g 1/s "
               "(water drag and viscosity over a face's mass), and at dt = %g s it would change sign every step (rate dt = %g, "
               "more than "
               "1/(1 - theta) = %g). Only theta = 1 (-ts_type beuler) is L-stable; theta < 1 rings on the VP equations "
               "(docs/momentum.md). Use -ts_type beuler, a step of at most %g s, or -check_ringing false",
               (double)th, (double)t0, (double)m->scale.decay_rate, (double)dt, (double)(m->scale.decay_rate * dt),
               (double)(1.0 / (1.0 - th)), (double)(1.0 / ((1.0 - th) * m->scale.decay_rate)));
  }
  PetscFunctionReturn(0);
}

/* Whether the stage solve the SNES just ended passes the residual test, and its reduction. A SNES may end a solve on
 * another test: the step length (-snes_stol), a trust region too small (newtontr), or a fixed count (ksponly's
 * CONVERGED_ITS); its own norm may then be stale or never computed, so the residual at the solution is evaluated. Only
 * while the stage is the TS's current one: the TS's residual takes the rate against its solution vector, which holds
 * the step's start until the step ends and the new velocity after. */
static PetscErrorCode StageResidualTest(Momentum m, SNES snes, PetscBool *solved, PetscReal *fnorm, PetscReal *reduction)
{
  SNESConvergedReason sreason;
  PetscReal          *hist, atol, rtol, stol, f0;
  PetscInt            nh, maxit, maxf;

  PetscFunctionBeginUser;
  PetscCall(SNESGetConvergedReason(snes, &sreason));
  PetscCall(SNESGetConvergenceHistory(snes, &hist, NULL, &nh));
  PetscCall(SNESGetTolerances(snes, &atol, &rtol, &stol, &maxit, &maxf));
  f0 = nh > 0 ? hist[0] : -1;
  if (sreason == SNES_CONVERGED_FNORM_ABS || sreason == SNES_CONVERGED_FNORM_RELATIVE)
    PetscCall(SNESGetFunctionNorm(snes, fnorm));
  else {
    Vec X, F;
    PetscCall(SNESGetSolution(snes, &X));
    PetscCall(VecDuplicate(X, &F));
    PetscCall(SNESComputeFunction(snes, X, F));
    PetscCall(VecNorm(F, NORM_2, fnorm));
    if (f0 < 0 && m->guess.f0 >= 0) f0 = m->guess.f0; /* no history (ksponly): auto's residual at the first iterate */
    if (f0 < 0) { /* a solver that records no history (ksponly): the residual at the stage's first iterate */
      PetscCall(SNESComputeFunction(snes, m->stage.first, F));
      PetscCall(VecNorm(F, NORM_2, &f0));
    }
    PetscCall(VecDestroy(&F));
  }
  *reduction = f0 > 0 ? *fnorm / f0 : -1;
  *solved    = (PetscBool)(*fnorm <= atol || (f0 > 0 && *fnorm <= rtol * f0));
  PetscFunctionReturn(0);
}

/* A stage begins: no solve of it yet (an explicit stage has none), and the primal-dual's dual restarts. */
PetscErrorCode MomentumPreStage(TS ts, PetscReal t)
{
  Momentum m;

  PetscFunctionBeginUser;
  (void)t;
  PetscCall(TSGetApplicationContext(ts, &m));
  m->stage.started = PETSC_FALSE;
  if (m->opt.jacobian == JACOBIAN_PRIMALDUAL) PetscCall(MomentumDualPreStage(m));
  PetscFunctionReturn(0);
}

/* A stage's solve has ended: its residual test, while the TS's state is still the stage's. */
PetscErrorCode MomentumPostStage(TS ts, PetscReal t, PetscInt i, Vec *Y)
{
  Momentum  m;
  SNES      snes;
  PetscBool solved = PETSC_FALSE;
  PetscReal fnorm = 0.0, reduction = -1.0;

  PetscFunctionBeginUser;
  (void)t, (void)i, (void)Y;
  PetscCall(TSGetApplicationContext(ts, &m));
  if (!m->stage.started) PetscFunctionReturn(0);
  m->stage.started = PETSC_FALSE;
  PetscCall(TSGetSNES(ts, &snes));
  PetscCall(StageResidualTest(m, snes, &solved, &fnorm, &reduction));
  m->stage.count++;
  m->stage.solved    = (PetscBool)(m->stage.solved && solved);
  m->stage.fnorm     = PetscMax(m->stage.fnorm, fnorm);
  m->stage.reduction = PetscMax(m->stage.reduction, reduction);
  PetscFunctionReturn(0);
}

/* An accepted step's solver figures for the summary, and the -check_snes_its_max check. */
static PetscErrorCode StepStatistics(Momentum m, SNES snes, PetscReal t0, PetscBool solved, PetscReal reduction)
{
  SNESConvergedReason sreason;
  PetscInt            its;

  PetscFunctionBeginUser;
  PetscCall(SNESGetIterationNumber(snes, &its));
  m->stats.snes_its_step_max = PetscMax(m->stats.snes_its_step_max, its);
  PetscCheck(m->opt.its_max < 0 || its <= m->opt.its_max, m->comm, PETSC_ERR_PLIB,
             "The momentum solve of the step from t = %g s took %" PetscInt_FMT
             " nonlinear iterations, more than -check_snes_its_max %" PetscInt_FMT,
             (double)t0, its, m->opt.its_max);
  PetscCall(SNESGetConvergedReason(snes, &sreason));
  /* a step solved below the absolute tolerance (ice at rest, or a residual already small against the force that
   * drives the ice) has reduced its own residual by less: counted apart, not taken for the worst reduction */
  if (sreason == SNES_CONVERGED_FNORM_ABS)
    m->stats.snes_abs_stops++;
  else {
    if (reduction >= 0) m->stats.rel_res_max = PetscMax(m->stats.rel_res_max, reduction);
    /* a step ended on another test, accepted by -momentum_accept_other_tests or passing the residual test anyway */
    if (sreason != SNES_CONVERGED_FNORM_RELATIVE) m->stats.snes_other_stops++;
    if (!solved) m->stats.snes_unsolved++;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetExplicit(Momentum m, PetscInt comp)
{
  PetscFunctionBeginUser;
  PetscCheck(comp >= -1 && comp <= 1, m->comm, PETSC_ERR_ARG_OUTOFRANGE, "Explicit component %" PetscInt_FMT " is not -1, 0 or 1",
             comp);
  PetscCheck(comp < 0 || m->expl.F0, m->comm, PETSC_ERR_ORDER, "An explicit component needs -momentum_scheme split");
  if (comp != m->expl.comp) m->pcs.pc_dt = 0.0; /* the other half's matrix: its preconditioner is not this one's */
  m->expl.comp = comp;
  PetscFunctionReturn(0);
}

/* The SNES's initial guess (-momentum_initial_guess): x holds the last velocity, the TS's own first iterate. Carried
 * on at the last step's rate, it is the better start where the ice changes smoothly from step to step (the first
 * Newton step's error is quadratic in the first iterate's); where the state switches (ice that starts or stops,
 * plates that break) it may be the worse, and auto takes it only where it clearly has the smaller residual. */
#define GUESS_DECREASE 0.5 /* auto takes the extrapolation where it at least halves the residual */
PetscErrorCode MomentumInitialGuess(SNES snes, Vec x, void *ctx)
{
  Momentum  m = (Momentum)ctx;
  PetscReal dt, f_last, f_ext;
  Vec       F;
  PetscBool reuse;

  PetscFunctionBeginUser;
  m->guess.f0      = -1;
  m->stage.started = PETSC_TRUE;
  if (!m->stage.first) PetscCall(VecDuplicate(x, &m->stage.first));
  PetscCall(VecCopy(x, m->stage.first)); /* the TS's own first iterate; kept for a solver with no residual history */
  if (m->opt.guess == GUESS_LAST || m->guess.dt_last <= 0) PetscFunctionReturn(0);
  PetscCall(TSGetTimeStep(m->ts, &dt));
  if (m->opt.guess == GUESS_EXTRAPOLATE) {
    PetscCall(VecAXPBY(x, -dt / m->guess.dt_last, 1.0 + dt / m->guess.dt_last, m->guess.last));
    m->guess.extrapolated++;
    PetscCall(VecCopy(x, m->stage.first));
    PetscFunctionReturn(0); /* the SNES evaluates its residual next */
  }
  if (!m->guess.work) PetscCall(VecDuplicate(x, &m->guess.work));
  if (!m->guess.work_ext) PetscCall(VecDuplicate(x, &m->guess.work_ext));
  PetscCall(SNESComputeFunction(snes, x, m->guess.work));
  PetscCall(VecNorm(m->guess.work, NORM_2, &f_last));
  PetscCall(VecAXPBY(x, -dt / m->guess.dt_last, 1.0 + dt / m->guess.dt_last, m->guess.last));
  PetscCall(SNESComputeFunction(snes, x, m->guess.work_ext));
  PetscCall(VecNorm(m->guess.work_ext, NORM_2, &f_ext));
  /* The residual measures the distance to the solution only up to the Jacobian's conditioning, so a start whose
   * residual is not clearly smaller is not clearly closer: on the stiff case zeta_0 = 1e12 a step that extrapolated at
   * 0.9 times the last velocity's residual took 26 Newton iterations against 14 (docs/momentum.md) */
  if (f_ext <= GUESS_DECREASE * f_last) {
    m->guess.extrapolated++;
    m->guess.f0 = f_ext, F = m->guess.work_ext;
    PetscCall(VecCopy(x, m->stage.first));
  } else { /* back to the TS's own first iterate */
    PetscCall(VecCopy(m->stage.first, x));
    m->guess.f0 = f_last, F = m->guess.work;
  }
  /* the solvers that take a given first residual (the others evaluate it again) */
  PetscCall(PetscObjectTypeCompareAny((PetscObject)snes, &reuse, SNESNEWTONLS, SNESKSPONLY, SNESNEWTONTR, ""));
  if (reuse) PetscCall(SNESSetInitialFunction(snes, F));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumGuessVector(Momentum m, Vec *v)
{
  PetscFunctionBeginUser;
  *v = NULL;
  if (m->opt.guess == GUESS_LAST || m->guess.dt_last <= 0) PetscFunctionReturn(0);
  if (!m->guess.last) PetscCall(VecDuplicate(m->U, &m->guess.last));
  PetscCall(PetscObjectSetName((PetscObject)m->guess.last, "guess_last"));
  *v = m->guess.last;
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumStep(Momentum m, PetscReal dt, PetscReal *dt_taken, PetscBool *ok)
{
  PetscReal           t0, bound = 0, drift[2];
  TSConvergedReason   reason;
  SNESConvergedReason sreason;
  SNES                snes;

  PetscFunctionBeginUser;
  if (m->opt.type == MOMENTUM_PRESCRIBED) {
    PetscCall(PrescribedVelocity(m));
    *dt_taken = dt;
    *ok       = PETSC_TRUE;
    PetscFunctionReturn(0);
  }
  *ok                   = PETSC_FALSE;
  m->stats.speed_failed = PETSC_FALSE;
  PetscCall(TSGetTime(m->ts, &t0));
  PetscCall(TSGetSNES(m->ts, &snes));
  PetscCall(VecCopy(m->U, m->Uprev));
  if (m->expl.comp >= 0) { /* the explicit component's forces at the start: the residual with no rate, all implicit */
    PetscInt comp = m->expl.comp;
    m->expl.comp  = -1;
    PetscCall(TSComputeIFunction(m->ts, t0, m->U, m->expl.zero, m->expl.F0, PETSC_FALSE));
    m->expl.comp = comp;
  }
  PetscCall(MomentumForceScales(m, &m->scale.force_drive, &m->scale.force_terms, drift, &m->scale.decay_rate));
  if (m->opt.ringing_check) PetscCall(RingingCheck(m, dt, t0));
  {
    PetscReal atol, rtol, stol;
    PetscInt  maxit, maxf;
    PetscCall(SNESGetTolerances(snes, &atol, &rtol, &stol, &maxit, &maxf));
    if (!m->opt.atol_user) {
      atol = PetscMax(rtol * m->scale.force_drive, MOMENTUM_ROUNDING * PETSC_MACHINE_EPSILON * m->scale.force_terms);
      PetscCall(SNESSetTolerances(snes, atol, rtol, stol, maxit, maxf));
    }
    m->scale.atol = atol;
  }
  if (m->opt.speed_factor > 0) {
    /* Inertia and the stress the ice has built up may carry it as fast as any earlier forcing drove it, so the
     * reference is the largest free drift of the run so far: of the wind, current and tilt at every step, and of the
     * pressure of the initial ice, whose edges spread under it. Later pressure is not a reference: it is built by the
     * forcing and balances it, and a ringing step would pile up a false ridge whose pressure widened its own bound. */
    if (m->scale.speed_start < 0) {
      PetscCall(GridFaceSpeedMax(m->grid, m->U, &m->scale.speed_start));
      m->scale.speed_drift = drift[1];
    }
    m->scale.speed_drift = PetscMax(m->scale.speed_drift, drift[0]);
    bound                = PetscMax(m->opt.speed_factor * m->scale.speed_drift, m->scale.speed_start);
    if (PetscIsInfOrNanReal(bound)) bound = 0; /* no water drag: nothing bounds the drift, so nothing is checked */
  }
  m->scale.speed_bound = bound;
  if (MomentumIsEVP(m)) { /* a fixed number of subcycles: no tolerance to fail, no retry */
    PetscCall(MomentumEVPStep(m, t0, dt));
    *dt_taken = dt;
    *ok       = PETSC_TRUE;
    PetscFunctionReturn(0);
  }
  for (PetscInt attempt = 0; attempt <= m->opt.retry_max; attempt++) {
    PetscBool more = (PetscBool)(attempt < m->opt.retry_max);
    PetscCall(TSSetTimeStep(m->ts, dt));
    if (attempt > 0) m->guess.dt_last = 0;         /* a retry starts from the last velocity */
    PetscCall(MomentumInnerSolversCount(m, snes)); /* a nonlinear preconditioner exists from set-up */
    m->stage.count = 0, m->stage.solved = PETSC_TRUE, m->stage.fnorm = 0.0, m->stage.reduction = -1.0;
    PetscCall(TSStep(m->ts));
    PetscCall(TSGetConvergedReason(m->ts, &reason));
    m->pcs.pc_dt = reason >= 0 ? dt : 0.0; /* after a failed solve the preconditioner is rebuilt */
    if (reason >= 0) {
      PetscReal t1, nrm, speed = 0, fnorm = 0, reduction = -1;
      PetscBool solved = PETSC_FALSE;
      TSType    type;
      PetscCall(TSGetTime(m->ts, &t1));
      PetscCall(TSGetType(m->ts, &type));
      /* an adaptive or pseudo-transient TS (-ts_type pseudo) chooses its own step: IcePIC's loop, the particles and the
       * end time rest on the step it asked for */
      PetscCheck(PetscAbsReal((t1 - t0) - dt) <= 1e-9 * dt, m->comm, PETSC_ERR_ARG_INCOMP,
                 "The time integrator (-ts_type %s) took a step of %g s from t = %g s where %g s was asked: IcePIC's time "
                 "loop needs the step it asks for (use -ts_type beuler or theta, or bdf with -ts_adapt_type none; any "
                 "type with -ts_adapt_type none if its adaptor chose the step)",
                 type, (double)(t1 - t0), (double)t0, (double)dt);
      PetscCheck(m->stage.count > 0, m->comm, PETSC_ERR_PLIB,
                 "The time integrator's step from t = %g s ended no stage "
                 "solve that IcePIC saw (no initial-guess call between its pre-stage and post-stage calls)",
                 (double)t0);
      solved = m->stage.solved, fnorm = m->stage.fnorm, reduction = m->stage.reduction;
      if (!solved && !m->opt.accept_other) {
        SNESConvergedReason sr;
        PetscCall(SNESGetConvergedReason(snes, &sr));
        m->stats.snes_failures++;
        m->pcs.pc_dt = 0.0;
        PetscCall(PetscPrintf(m->comm,
                              "  momentum solve at t = %g s with dt = %g s ended on %s with its residual reduced to %.3g only "
                              "(%.3g N/m^2), not below -snes_rtol or the absolute tolerance: a failed solve%s\n",
                              (double)t0, (double)dt, SNESConvergedReasons[sr], (double)reduction, (double)fnorm,
                              more ? "; retrying with a smaller step" : ""));
        PetscCall(VecCopy(m->Uprev, m->U));
        PetscCall(TSSetTime(m->ts, t0));
        PetscCall(TSSetConvergedReason(m->ts, TS_CONVERGED_ITERATING));
        dt *= m->opt.retry_factor;
        continue;
      }
      PetscCall(VecNorm(m->U, NORM_INFINITY, &nrm));
      PetscCheck(!PetscIsInfOrNanReal(nrm), m->comm, PETSC_ERR_FP, "The momentum solve at t = %g s gave a non-finite velocity",
                 (double)t0);
      if (bound > 0) PetscCall(GridFaceSpeedMax(m->grid, m->U, &speed));
      if (speed <= bound * (1 + 1e-12)) {
        *dt_taken = t1 - t0;
        *ok       = PETSC_TRUE;
        if (m->opt.guess != GUESS_LAST && m->expl.comp < 0) { /* the next step may carry this one's change on */
          if (!m->guess.last) PetscCall(VecDuplicate(m->U, &m->guess.last));
          PetscCall(VecCopy(m->Uprev, m->guess.last));
          m->guess.dt_last = t1 - t0;
        } else
          m->guess.dt_last = 0;
        PetscCall(StepStatistics(m, snes, t0, solved, reduction));
        PetscFunctionReturn(0);
      }
      /* a solved step faster than the forcing can drive the ice: a stiff mode rings (theta < 1 not damping it) or the
       * step is too long; cut it like a failed solve */
      m->stats.speed_cuts++;
      m->pcs.pc_dt = 0.0;
      PetscCall(PetscPrintf(m->comm,
                            "  momentum step at t = %g s with dt = %g s: face speed %g m/s above the bound %g m/s "
                            "(-check_speed_factor %g times the free drift %g m/s, or the initial %g m/s)%s\n",
                            (double)t0, (double)dt, (double)speed, (double)bound, (double)m->opt.speed_factor,
                            (double)m->scale.speed_drift, (double)m->scale.speed_start,
                            more ? "; retrying with a smaller step" : ""));
      if (!more) m->stats.speed_failed = PETSC_TRUE;
    } else {
      PetscCall(SNESGetConvergedReason(snes, &sreason));
      m->stats.snes_failures++;
      PetscCall(PetscPrintf(m->comm, "  momentum solve failed at t = %g s with dt = %g s (%s)%s\n", (double)t0, (double)dt,
                            SNESConvergedReasons[sreason], more ? "; retrying with a smaller step" : ""));
    }
    PetscCall(VecCopy(m->Uprev, m->U));
    PetscCall(TSSetTime(m->ts, t0));
    PetscCall(TSSetConvergedReason(m->ts, TS_CONVERGED_ITERATING));
    dt *= m->opt.retry_factor;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumIterations(Momentum m, PetscBool inner, PetscInt *snes_its, PetscInt *ksp_its)
{
  PetscFunctionBeginUser;
  *snes_its = *ksp_its = 0;
  if (m->ts) { /* the TS counts its own steps' iterations, from 0 */
    PetscCall(TSGetSNESIterations(m->ts, snes_its));
    PetscCall(TSGetKSPIterations(m->ts, ksp_its));
  }
  *snes_its += m->stats.snes_its0;
  *ksp_its += m->stats.ksp_its0 + (inner ? m->stats.inner_ksp_its : 0);
  PetscFunctionReturn(0);
}
