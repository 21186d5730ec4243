/* The dual variable of the primal-dual Newton method: reset from the iterate, and its own linearised step. */
#include "momentum_impl.h"

/* The dual variable of the primal-dual Newton method starts as the flow direction of the iterate,
 * strain rates over the floored Delta, over the owned cells and one ring of ghosts. */
void MomentumDualReset(Momentum m, DMDALocalInfo *info, FaceField **x)
{
  PetscReal        e2 = m->rheo->ecc * m->rheo->ecc, *exy = MomentumWork(m, WORK_SHEAR);
  const PatchRange pr = PatchCells(info, m->grid);

  CornerShearRates(m, x, pr.xs, pr.xe, pr.ys, pr.ye, exy);
  for (PetscInt j = pr.ys; j < pr.ye; j++)
    for (PetscInt i = pr.xs; i < pr.xe; i++) {
      PetscReal *l = &m->patch.dual[6 * WIDX(m, i, j)], e[6], Df;
      CellStrain(m, x, exy, i, j, e);
      Df = RheologyDeltaFloor(m->rheo, PetscSqrtReal(RheologyDeltaDot(e2, e, e)));
      for (PetscInt k = 0; k < 6; k++) l[k] = e[k] / Df;
    }
}

/* After each Newton step W = X - alpha Y, the dual variable takes the same step along the
 * linearisation of Df(e) l = e at X: l_new = (e + de - chi l (C e / Df)^T de) / Df, with de the full
 * Newton step's strain rates and chi = 0 where the max floor holds Delta, then it is projected back
 * into |l| <= 1. Newton's own matrix is this one with l equal to e / Df. */
PetscErrorCode MomentumDualUpdate(SNESLineSearch ls, Vec X, Vec Y, Vec W, PetscBool *changed_y, PetscBool *changed_w, void *ctx)
{
  Momentum          m   = (Momentum)ctx;
  Grid              g   = m->grid;
  const Rheology   *r   = m->rheo;
  PetscReal         e2  = r->ecc * r->ecc, xy, wy, yy, alpha;
  PetscReal        *exy = MomentumWork(m, WORK_SHEAR), *dexy = MomentumWork(m, WORK_STEP_SHEAR); /* of X and of Y */
  PatchRange        pr;
  Vec               lx, ly;
  DMDALocalInfo     info;
  const FaceField **x, **y;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_DUAL, 0, 0, 0, 0));
  *changed_y = *changed_w = PETSC_FALSE;
  PetscCall(VecDot(X, Y, &xy));
  PetscCall(VecDot(W, Y, &wy));
  PetscCall(VecDot(Y, Y, &yy));
  alpha = yy > 0 ? (xy - wy) / yy : 0.0;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMGetLocalVector(g->dau, &lx));
  PetscCall(DMGetLocalVector(g->dau, &ly));
  PetscCall(DMGlobalToLocal(g->dau, X, INSERT_VALUES, lx));
  PetscCall(DMGlobalToLocal(g->dau, Y, INSERT_VALUES, ly));
  PetscCall(DMDAVecGetArrayRead(g->dau, lx, &x));
  PetscCall(DMDAVecGetArrayRead(g->dau, ly, &y));
  pr = PatchCells(&info, g);
  CornerShearRates(m, (FaceField **)x, pr.xs, pr.xe, pr.ys, pr.ye, exy);
  CornerShearRates(m, (FaceField **)y, pr.xs, pr.xe, pr.ys, pr.ye, dexy);
  for (PetscInt j = pr.ys; j < pr.ye; j++)
    for (PetscInt i = pr.xs; i < pr.xe; i++) {
      PetscReal *l = &m->patch.dual[6 * WIDX(m, i, j)], e[6], de[6], D, Df, s = 0, nrm;
      CellStrain(m, (FaceField **)x, exy, i, j, e);
      CellStrain(m, (FaceField **)y, dexy, i, j, de);
      for (PetscInt k = 0; k < 6; k++) de[k] = -de[k]; /* the full step is -Y */
      D  = PetscSqrtReal(RheologyDeltaDot(e2, e, e));
      Df = RheologyDeltaFloor(r, D);
      if (!RheologyDeltaFloorHolds(r, D)) s = RheologyDeltaDot(e2, e, de) / Df;
      for (PetscInt k = 0; k < 6; k++) l[k] += alpha * ((e[k] + de[k] - s * l[k]) / Df - l[k]);
      nrm = PetscSqrtReal(RheologyDeltaDot(e2, l, l));
      if (nrm > 1)
        for (PetscInt k = 0; k < 6; k++) l[k] /= nrm;
    }
  PetscCall(DMDAVecRestoreArrayRead(g->dau, lx, &x));
  PetscCall(DMDAVecRestoreArrayRead(g->dau, ly, &y));
  PetscCall(DMRestoreLocalVector(g->dau, &lx));
  PetscCall(DMRestoreLocalVector(g->dau, &ly));
  m->patch.dual_updated = PETSC_TRUE;
  PetscCall(PetscLogEventEnd(EV_DUAL, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* A stage's nonlinear solve starts from its first iterate: the dual restarts from it at the first Jacobian (called by
 * MomentumPreStage(), so that the Jacobian need not ask the SNES which iteration it is in). */
PetscErrorCode MomentumDualPreStage(Momentum m)
{
  PetscFunctionBeginUser;
  m->patch.dual_updated = PETSC_FALSE;
  PetscFunctionReturn(0);
}
