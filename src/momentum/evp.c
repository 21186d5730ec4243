/* The modified elastic-viscous-plastic iteration (-momentum_solver mevp; Bouillon et al. 2013, Kimmritz, Danilov and
 * Losch 2015) on the implicit step's own residual R(U) = M (U - U^n)/dt - forces - div sigma(U) (residual.c). Each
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
  PetscCall(VecDuplicate(m->U, &m->evp.Un));
  PetscCall(VecDuplicate(m->U, &m->evp.Udot));
  PetscCall(VecDuplicate(m->U, &m->evp.R));
  PetscCall(VecDuplicate(m->U, &m->evp.D));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumEVPDestroy(Momentum m)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree3(m->evp.sxx, m->evp.syy, m->evp.sxy));
  PetscCall(VecDestroy(&m->evp.Un));
  PetscCall(VecDestroy(&m->evp.Udot));
  PetscCall(VecDestroy(&m->evp.R));
  PetscCall(VecDestroy(&m->evp.D));
  PetscFunctionReturn(0);
}

/* The left side of the velocity's relaxation at every owned face: (beta + 1) M/dt plus the water drag's magnitude at
 * the iterate on a sea face; 1 on a face that takes a boundary row (BoundaryRow()), whose residual is its constraint. */
static PetscErrorCode RelaxationDiagonal(Momentum m, Vec X, PetscReal dt, Vec D)
{
  Grid                g  = m->grid;
  const ForcingTerms *fo = m->fterms;
  DMDALocalInfo       info;
  const CellField   **c;
  const FaceField   **W = NULL;
  FaceField         **x, **d;
  Vec                 lx;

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
          value = (m->opt.evp_beta + 1) * M / dt +
                  rCwf * PetscSqrtReal(PetscSqr(uw - (comp ? ob : xc)) + PetscSqr(vw - (comp ? xc : ob)));
        }
        if (comp)
          d[j][i].v = value;
        else
          d[j][i].u = value;
      }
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
  PetscCheck(!PetscIsInfOrNanReal(m->evp.vp_res_last), m->comm, PETSC_ERR_FP,
             "-momentum_solver mevp at t = %g s gave a non-finite velocity: alpha %g and beta %g are below the iteration's "
             "stability bound (-momentum_evp_alpha, -momentum_evp_beta)",
             (double)t0, (double)m->opt.evp_alpha, (double)m->opt.evp_beta);
  m->evp.vp_res_last = m->scale.force_drive > 0 ? rnorm / m->scale.force_drive : rnorm;
  m->evp.vp_res_max  = PetscMax(m->evp.vp_res_max, m->evp.vp_res_last);
  PetscCall(TSSetTime(m->ts, t1));
  PetscFunctionReturn(0);
}
