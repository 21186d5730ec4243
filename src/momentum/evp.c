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
  if (m->opt.solver == SOLVER_AEVP) PetscCall(PetscCalloc2(n, &m->evp.alpha, n, &m->evp.alphaz));
  PetscCall(VecDuplicate(m->U, &m->evp.Un));
  PetscCall(VecDuplicate(m->U, &m->evp.Udot));
  PetscCall(VecDuplicate(m->U, &m->evp.R));
  PetscCall(VecDuplicate(m->U, &m->evp.D));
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
  PetscCall(PetscFree2(m->evp.alpha, m->evp.alphaz));
  PetscCall(VecDestroy(&m->evp.Un));
  PetscCall(VecDestroy(&m->evp.Udot));
  PetscCall(VecDestroy(&m->evp.R));
  PetscCall(VecDestroy(&m->evp.D));
  PetscFunctionReturn(0);
}

/* The left side of the velocity's relaxation at every owned face: (beta + 1) M/dt plus the water drag's magnitude at
 * the iterate on a sea face; 1 on a face that takes a boundary row (BoundaryRow()), whose residual is its constraint.
 * aEVP's beta at a face is the larger of its two cells' alpha, which the residual just set, and of the drag's bound
 * c_w dt / M: with the drag's magnitude c_w on the left side alone, a face whose mass is small beside c_w dt (open
 * water's light skin, floored at -momentum_mass_min) would swing between two speeds about the free drift, never
 * settling (the relaxation's factor tends to -1); from that beta on, the factor lies in [0, 1). */
static PetscErrorCode RelaxationDiagonal(Momentum m, Vec X, PetscReal dt, Vec D)
{
  Grid                g  = m->grid;
  const ForcingTerms *fo = m->fterms;
  DMDALocalInfo       info;
  const CellField   **c;
  const FaceField   **W = NULL;
  FaceField         **x, **d;
  Vec                 lx;
  const PetscBool     adaptive  = (PetscBool)(m->opt.solver == SOLVER_AEVP);
  PetscReal           beta      = m->opt.evp_beta;
  PetscReal           alpha_max = m->evp.alpha_max, beta_max = m->evp.beta_max;

  PetscFunctionBeginUser;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMGetLocalVector(g->dau, &lx));
  PetscCall(DMGlobalToLocal(g->dau, X, INSERT_VALUES, lx));
  PetscCall(DMDAVecGetArrayRead(g->dau, lx, &x));
  PetscCall(DMDAVecGetArray(g->dau, D, &d));
  PetscCall(DMDAVecGetArrayRead(g->dac, m->lcell, &c));
  if (m->lwater) PetscCall(DMDAVecGetArrayRead(g->dau, m->lwater, &W));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++)
      for (PetscInt comp = 0; comp < 2; comp++) {
        PetscInt  ci[2], cj[2], ni = 1 - comp, nj = comp;
        PetscReal cf[2], value = 1.0;
        if (!BoundaryRow(g, i, j, comp, ci, cj, cf)) {
          PetscReal M = FaceMass(m, &c[j - nj][i - ni], &c[j][i]), rCaf, rCwf, uw, vw, xc = FaceComp(x, i, j, comp);
          PetscReal ob = FaceOther(x, i, j, comp);
          FaceDrag(m, c[j - nj][i - ni].N, c[j][i].N, &rCaf, &rCwf);
          FieldAt(comp, W, fo->uw, fo->vw, i, j, &uw, &vw);
          const PetscReal cw = rCwf * PetscSqrtReal(PetscSqr(uw - (comp ? ob : xc)) + PetscSqr(vw - (comp ? xc : ob)));
          if (adaptive) {
            beta = m->opt.aevp_alpha_min;
            if (i - ni >= 0 && j - nj >= 0) beta = PetscMax(beta, m->evp.alpha[WIDX(m, i - ni, j - nj)]);
            if (i < g->nx && j < g->ny) beta = PetscMax(beta, m->evp.alpha[WIDX(m, i, j)]);
            alpha_max = PetscMax(alpha_max, beta);
            beta      = PetscMax(beta, cw * dt / M);
            beta_max  = PetscMax(beta_max, beta);
          }
          value = (beta + 1) * M / dt + cw;
        }
        if (comp)
          d[j][i].v = value;
        else
          d[j][i].u = value;
      }
  m->evp.alpha_max = alpha_max; /* this rank's, reduced at the step's end */
  m->evp.beta_max  = beta_max;
  if (W) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lwater, &W));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, m->lcell, &c));
  PetscCall(DMDAVecRestoreArray(g->dau, D, &d));
  PetscCall(DMDAVecRestoreArrayRead(g->dau, lx, &x));
  PetscCall(DMRestoreLocalVector(g->dau, &lx));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumEVPStep(Momentum m, PetscReal t0, PetscReal dt)
{
  const PetscReal t1 = t0 + dt;
  PetscReal       rnorm;

  PetscFunctionBeginUser;
  PetscCall(VecCopy(m->U, m->evp.Un));
  m->evp.dt = dt;
  for (PetscInt p = 0; p < m->opt.evp_n; p++) {
    /* R(U) with the stress relaxed toward sigma(U); U' = U - R / D */
    PetscCall(VecWAXPY(m->evp.Udot, -1.0, m->evp.Un, m->U));
    PetscCall(VecScale(m->evp.Udot, 1.0 / dt));
    m->evp.relax = PETSC_TRUE;
    PetscCall(TSComputeIFunction(m->ts, t1, m->U, m->evp.Udot, m->evp.R, PETSC_FALSE));
    m->evp.relax = PETSC_FALSE;
    PetscCall(RelaxationDiagonal(m, m->U, dt, m->evp.D));
    PetscCall(VecPointwiseDivide(m->evp.R, m->evp.R, m->evp.D));
    PetscCall(VecAXPY(m->U, -1.0, m->evp.R));
  }
  /* how far the step ended from the implicit VP step: its residual with sigma(U), over the step's drive */
  PetscCall(VecWAXPY(m->evp.Udot, -1.0, m->evp.Un, m->U));
  PetscCall(VecScale(m->evp.Udot, 1.0 / dt));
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
  if (m->opt.solver == SOLVER_AEVP) {
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &m->evp.alpha_max, 1, MPIU_REAL, MPIU_MAX, m->comm));
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &m->evp.beta_max, 1, MPIU_REAL, MPIU_MAX, m->comm));
  }
  PetscCall(TSSetTime(m->ts, t1));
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
