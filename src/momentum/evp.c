/* The modified elastic-viscous-plastic iteration (-momentum_solver mevp; Bouillon et al. 2013, Kimmritz, Danilov and
 * Losch 2015), and its adaptive form (aevp; Kimmritz, Danilov and Losch 2016: alpha = beta in each cell and at each
 * corner and face from the local stability bound at the current iterate, AEVPCellAlpha()), on the implicit step's own residual R(U) = M (U - U^n)/dt - forces - div sigma(U) (residual.c). Each
 * subcycle relaxes the stress toward the iterate's, sigma <- sigma + (sigma(U) - sigma)/alpha, which the residual then
 * uses in place of sigma(U), and the velocity toward the step, (beta + 1) M/dt (U' - U) = -R(U) with the water drag's
 * magnitude at U added to the left side (CICE's semi-implicit drag). Its fixed point is R(U) = 0 with sigma = sigma(U):
 * the implicit VP step, which the step's summary measures against. */
#include "momentum_impl.h"

PetscErrorCode MomentumEVPSetUp(Momentum m)
{
  const size_t n = (size_t)m->patch.wxm * m->patch.wym;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc3(n, &m->evp.sxx, n, &m->evp.syy, n, &m->evp.sxy)); /* the ice starts unstressed */
  if (m->opt.solver == SOLVER_AEVP) PetscCall(PetscCalloc3(n, &m->evp.alpha, n, &m->evp.ralpha, n, &m->evp.ralphaz));
  PetscCall(VecDuplicate(m->U, &m->evp.Un));
  PetscCall(VecDuplicate(m->U, &m->evp.Udot));
  PetscCall(VecDuplicate(m->U, &m->evp.R));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumEVPDestroy(Momentum m)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&m->evp.gcells));
  PetscCall(VecDestroy(&m->evp.gcorners));
  PetscCall(DMDestroy(&m->evp.dacs));
  PetscCall(DMDestroy(&m->evp.dauc));
  PetscCall(PetscFree3(m->evp.sxx, m->evp.syy, m->evp.sxy));
  PetscCall(PetscFree3(m->evp.alpha, m->evp.ralpha, m->evp.ralphaz));
  PetscCall(PetscFree(m->evp.faces));
  PetscCall(PetscFree(m->evp.seanode));
  PetscCall(PetscFree(m->evp.series));
  PetscCall(VecDestroy(&m->evp.Un));
  PetscCall(VecDestroy(&m->evp.Udot));
  PetscCall(VecDestroy(&m->evp.R));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumEVPStep(Momentum m, PetscReal t0, PetscReal dt)
{
  const PetscReal t1 = t0 + dt;
  PetscReal       rnorm;

  PetscFunctionBeginUser;
  PetscCall(VecCopy(m->U, m->evp.Un));
  m->evp.dt = dt;
  PetscCall(MomentumEVPFaces(m)); /* residual.c: the forcing, mass and drag of each face, which the subcycles keep */
  for (PetscInt p = 0; p < m->opt.evp_n; p++) PetscCall(MomentumEVPSubcycle(m, m->U)); /* residual.c */
  /* how far the step ended from the implicit VP step: its residual with sigma(U), over the step's drive */
  PetscCall(VecWAXPY(m->evp.Udot, -1.0, m->evp.Un, m->U));
  PetscCall(VecScale(m->evp.Udot, 1.0 / dt));
  m->evp.faces_ok = PETSC_FALSE; /* the fields may change before the next step */
  PetscCall(TSComputeIFunction(m->ts, t1, m->U, m->evp.Udot, m->evp.R, PETSC_FALSE));
  PetscCall(VecNorm(m->evp.R, NORM_2, &rnorm));
  PetscCall(VecNorm(m->U, NORM_INFINITY, &m->evp.vp_res_last)); /* a finite velocity first */
  if (m->opt.solver == SOLVER_MEVP)
    PetscCheck(!PetscIsInfOrNanReal(m->evp.vp_res_last), m->comm, PETSC_ERR_FP,
               "-momentum_solver mevp at t = %g s gave a non-finite velocity: alpha %g and beta %g are below the iteration's "
               "stability bound (-momentum_evp_alpha, -momentum_evp_beta)",
               (double)t0, (double)m->opt.evp_alpha, (double)m->opt.evp_beta);
  else
    PetscCheck(!PetscIsInfOrNanReal(m->evp.vp_res_last), m->comm, PETSC_ERR_FP,
               "-momentum_solver aevp at t = %g s gave a non-finite velocity: its local alpha = beta (-momentum_aevp_c %g, "
               "-momentum_aevp_ctilde %g, -momentum_aevp_alpha_min %g) is below the iteration's stability bound",
               (double)t0, (double)m->opt.aevp_c, (double)m->opt.aevp_ctilde, (double)m->opt.aevp_alpha_min);
  m->evp.vp_res_last = m->scale.force_drive > 0 ? rnorm / m->scale.force_drive : rnorm;
  m->evp.vp_res_max  = PetscMax(m->evp.vp_res_max, m->evp.vp_res_last);
  if (m->evp.vp_res_last > 1.0) m->evp.steps_far++; /* the same on every rank: the norm is global */
  if (m->evp.nseries == m->evp.series_cap) {
    m->evp.series_cap = PetscMax(64, 2 * m->evp.series_cap);
    PetscCall(PetscRealloc(2 * sizeof(PetscReal) * m->evp.series_cap, &m->evp.series));
  }
  m->evp.series[2 * m->evp.nseries]     = t1;
  m->evp.series[2 * m->evp.nseries + 1] = m->evp.vp_res_last;
  m->evp.nseries++;
  if (m->opt.solver == SOLVER_AEVP) {
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &m->evp.alpha_max, 1, MPIU_REAL, MPIU_MAX, m->comm));
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &m->evp.beta_max, 1, MPIU_REAL, MPIU_MAX, m->comm));
  }
  PetscCall(TSSetTime(m->ts, t1));
  PetscFunctionReturn(0);
}

/* The run's steps as the checkpoint keeps them, on rank 0: each step's end time and VP residual over its drive. Filled
 * from the steps recorded; or, on a restart (where the count is the checkpoint's and nothing is recorded yet), of that
 * length to load into, MomentumEVPSeriesLoaded() then taking it. NULL without EVP or steps; the caller destroys it. */
PetscErrorCode MomentumEVPSeriesVector(Momentum m, Vec *v)
{
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  *v = NULL;
  if (!MomentumIsEVP(m) || !m->evp.nseries) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_rank(m->comm, &rank));
  PetscCall(VecCreateMPI(m->comm, rank ? 0 : 2 * m->evp.nseries, PETSC_DETERMINE, v));
  PetscCall(PetscObjectSetName((PetscObject)*v, "evp_steps"));
  if (m->evp.series_cap >= m->evp.nseries && !rank) {
    PetscScalar *a;
    PetscCall(VecGetArray(*v, &a));
    for (PetscInt k = 0; k < 2 * m->evp.nseries; k++) a[k] = m->evp.series[k];
    PetscCall(VecRestoreArray(*v, &a));
  }
  PetscFunctionReturn(0);
}

/* The loaded steps to every rank, which each record the next steps alike. */
PetscErrorCode MomentumEVPSeriesLoaded(Momentum m, Vec v)
{
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(m->comm, &rank));
  m->evp.series_cap = PetscMax(64, m->evp.nseries);
  PetscCall(PetscRealloc(2 * sizeof(PetscReal) * m->evp.series_cap, &m->evp.series));
  if (!rank) {
    const PetscScalar *a;
    PetscCall(VecGetArrayRead(v, &a));
    for (PetscInt k = 0; k < 2 * m->evp.nseries; k++) m->evp.series[k] = PetscRealPart(a[k]);
    PetscCall(VecRestoreArrayRead(v, &a));
  }
  PetscCallMPI(MPI_Bcast(m->evp.series, (PetscMPIInt)(2 * m->evp.nseries), MPIU_REAL, 0, m->comm));
  PetscFunctionReturn(0);
}

/* The relaxed stresses of the rank's own cells (sxx, syy) and corners (sxy): every rank that holds a cell or corner of
 * its patch holds the same value (each computes it from the same ghosted velocities), so the owners' suffice. */
PetscErrorCode MomentumEVPStressVectors(Momentum m, Vec *cells, Vec *corners)
{
  Grid           g = m->grid;
  DMDALocalInfo  ic, iu;
  PetscScalar ***a, **b;

  PetscFunctionBeginUser;
  *cells = *corners = NULL;
  if (!MomentumIsEVP(m)) PetscFunctionReturn(0);
  if (!m->evp.gcells) {
    PetscCall(DMDACreateCompatibleDMDA(g->dac, 2, &m->evp.dacs));
    PetscCall(DMDACreateCompatibleDMDA(g->dau, 1, &m->evp.dauc));
    PetscCall(DMCreateGlobalVector(m->evp.dacs, &m->evp.gcells));
    PetscCall(DMCreateGlobalVector(m->evp.dauc, &m->evp.gcorners));
    PetscCall(PetscObjectSetName((PetscObject)m->evp.gcells, "evp_stress_cells"));
    PetscCall(PetscObjectSetName((PetscObject)m->evp.gcorners, "evp_stress_corners"));
  }
  PetscCall(DMDAGetLocalInfo(m->evp.dacs, &ic));
  PetscCall(DMDAGetLocalInfo(m->evp.dauc, &iu));
  PetscCall(DMDAVecGetArrayDOF(m->evp.dacs, m->evp.gcells, &a));
  for (PetscInt j = ic.ys; j < ic.ys + ic.ym; j++)
    for (PetscInt i = ic.xs; i < ic.xs + ic.xm; i++)
      a[j][i][0] = m->evp.sxx[WIDX(m, i, j)], a[j][i][1] = m->evp.syy[WIDX(m, i, j)];
  PetscCall(DMDAVecRestoreArrayDOF(m->evp.dacs, m->evp.gcells, &a));
  PetscCall(DMDAVecGetArray(m->evp.dauc, m->evp.gcorners, &b));
  for (PetscInt j = iu.ys; j < iu.ys + iu.ym; j++)
    for (PetscInt i = iu.xs; i < iu.xs + iu.xm; i++) b[j][i] = m->evp.sxy[WIDX(m, i, j)];
  PetscCall(DMDAVecRestoreArray(m->evp.dauc, m->evp.gcorners, &b));
  *cells   = m->evp.gcells;
  *corners = m->evp.gcorners;
  PetscFunctionReturn(0);
}

/* Back into the patch: the cells of the residual's patch and the corners it computes, from the ghosted vectors. */
PetscErrorCode MomentumEVPStressLoaded(Momentum m)
{
  Grid                 g = m->grid;
  DMDALocalInfo        iu;
  Vec                  lc, lu;
  const PetscScalar ***a, **b;

  PetscFunctionBeginUser;
  if (!MomentumIsEVP(m)) PetscFunctionReturn(0);
  PetscCall(DMDAGetLocalInfo(g->dau, &iu));
  PetscCall(DMGetLocalVector(m->evp.dacs, &lc));
  PetscCall(DMGetLocalVector(m->evp.dauc, &lu));
  PetscCall(DMGlobalToLocal(m->evp.dacs, m->evp.gcells, INSERT_VALUES, lc));
  PetscCall(DMGlobalToLocal(m->evp.dauc, m->evp.gcorners, INSERT_VALUES, lu));
  PetscCall(DMDAVecGetArrayDOFRead(m->evp.dacs, lc, &a));
  PetscCall(DMDAVecGetArrayRead(m->evp.dauc, lu, &b));
  {
    const PatchRange pr = PatchCells(&iu, g);
    for (PetscInt j = pr.ys; j < pr.ye; j++)
      for (PetscInt i = pr.xs; i < pr.xe; i++) m->evp.sxx[WIDX(m, i, j)] = a[j][i][0], m->evp.syy[WIDX(m, i, j)] = a[j][i][1];
  }
  for (PetscInt j = iu.ys; j < PetscMin(iu.ys + iu.ym + 1, g->ny + 1); j++)
    for (PetscInt i = iu.xs; i < PetscMin(iu.xs + iu.xm + 1, g->nx + 1); i++) m->evp.sxy[WIDX(m, i, j)] = b[j][i];
  PetscCall(DMDAVecRestoreArrayDOFRead(m->evp.dacs, lc, &a));
  PetscCall(DMDAVecRestoreArrayRead(m->evp.dauc, lu, &b));
  PetscCall(DMRestoreLocalVector(m->evp.dacs, &lc));
  PetscCall(DMRestoreLocalVector(m->evp.dauc, &lu));
  PetscFunctionReturn(0);
}
