/* The force and speed scales of a step: its absolute tolerance, its speed bound and its fastest decay rate. */
#include "momentum_impl.h"

/* The speed at which water drag rho_w C_w |V| V balances a force f (N/m^2): without water drag nothing bounds it. */
static inline PetscReal FreeDrift(PetscReal f, PetscReal rCw)
{
  if (rCw > 0) return PetscSqrtReal(f / rCw);
  return f > 0 ? PETSC_INFINITY : 0.0;
}

/* The force scales of a step (docs/momentum.md, "When a step is solved"), from the cell fields it is solved with:
 *   drive: the 2-norm over the faces of the net force on ice at rest: wind and water stress on V = 0, the tilt, the
 *          divergence of the stress of ice at rest (its pressure) and a manufactured source. A step is solved once its
 *          residual is below -snes_rtol times this, or times its own initial residual;
 *   terms: the 2-norm of the sum of those terms' magnitudes at each face, the stress's bounded by the strength's
 *          P h/2 over a cell: the scale of the residual's rounding. Ice at rest under a balanced pressure has a
 *          residual of a few eps times it, which no iteration reduces;
 *   drift: the free-drift speed sqrt(|f| / (rho_w C_w)) of the largest force f on ice at rest at one face, plus the
 *          fastest water: [0] of the wind and tilt, [1] of those and the pressure: the references of the speed bound;
 *   rate:  the fastest decay rate of a face's velocity (1/s): the water drag linearised at the face's free drift,
 *          2 rho_w C_w |V - V_w|, and the viscous coupling of ice at rest, 2 (zeta + 2 eta) h (1/dx^2 + 1/dy^2), over
 *          the face's mass. A step of a theta method resolves it only if rate dt <= 1/(1 - theta). */
PetscErrorCode MomentumForceScales(Momentum m, PetscReal *drive, PetscReal *terms, PetscReal drift[2], PetscReal *rate)
{
  Grid                g  = m->grid;
  const ForcingTerms *fo = m->fterms;
  const CellField   **c;
  const FaceField   **W = NULL, **Aw = NULL, **S = NULL, **T = NULL;
  DMDALocalInfo       info;
  PetscReal           loc[2] = {0, 0}, glob[2], vmax[3] = {0, 0, 0}, rCw0 = fo->rho_w * fo->Cw;
  const PetscReal     lap = 1.0 / (g->dx * g->dx) + 1.0 / (g->dy * g->dy);

  PetscFunctionBeginUser;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMDAVecGetArrayRead(g->dac, m->lcell, &c));
  if (m->lwater) PetscCall(DMDAVecGetArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecGetArrayRead(g->dau, m->lair, &Aw));
  if (m->ltilt) PetscCall(DMDAVecGetArrayRead(g->dau, m->ltilt, &T));
  if (m->mms && m->mms->S) PetscCall(DMDAVecGetArrayRead(g->dau, m->mms->S, &S));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++)
      for (PetscInt comp = 0; comp < 2; comp++) {
        /* the face between cells a (west or south) and b; shut and open-side rows carry no force */
        PetscInt ia = comp ? i : i - 1, ja = comp ? j - 1 : j;
        if (FaceKindOf(g, i, j, comp) != FACE_SEA) continue;
        const CellField *a = &c[ja][ia], *b = &c[j][i];
        PetscReal        M = FaceMass(m, c, ia, ja, i, j), rCa, rCw, ua, va, uw, vw, tax, tay, twx, twy, sa = 0, sb = 0;
        PetscReal        d = comp ? g->dy : g->dx, tilt = 0, src = 0, strength = 0, visc = 0;
        FaceDrag(m, a->N, b->N, &rCa, &rCw);
        (comp ? FieldAtV : FieldAtU)(Aw, fo->ua, fo->va, i, j, &ua, &va);
        (comp ? FieldAtV : FieldAtU)(W, fo->uw, fo->vw, i, j, &uw, &vw);
        ForcingDrag(rCa, ua, va, &tax, &tay);
        ForcingDrag(rCw, uw, vw, &twx, &twy);
        /* the normal stress of ice at rest times its thickness, -P/2 (or the replacement pressure's), and the
         * strength's P h/2, which bounds every stress of the cell (viscous ones included) */
        for (PetscInt k = 0; k < 2; k++) {
          const CellField *e = k ? b : a;
          PetscReal        h = e->M * m->rheo->rrho_i, zeta, eta, Ps, sxx, syy;
          if (h <= 0) continue;
          RheologyViscosity(m->rheo, e->P, 0, 0, 0, &zeta, &eta, &Ps);
          RheologyNormalStress(zeta, eta, Ps, 0, 0, &sxx, &syy);
          if (k)
            sb = sxx * h;
          else
            sa = sxx * h;
          strength += 0.5 * e->P * h;
          visc = PetscMax(visc, 2.0 * (zeta + 2.0 * eta) * h * lap);
        }
        if (fo->tilt)
          tilt = M * (T      ? (comp ? T[j][i].v : T[j][i].u)
                      : comp ? (W && fo->tilt == TILT_GEOSTROPHIC ? fo->f * uw : fo->tilt_ay)
                             : (W && fo->tilt == TILT_GEOSTROPHIC ? -fo->f * vw : fo->tilt_ax));
        if (S) src = comp ? S[j][i].v : S[j][i].u;
        {
          PetscReal ta = comp ? tay : tax, tw = comp ? twy : twx, fp = (sb - sa) / d;
          PetscReal net = ta + tw + fp + tilt + src;
          PetscReal mag = PetscAbsReal(ta) + PetscAbsReal(tw) + PetscMax(PetscAbsReal(sa) + PetscAbsReal(sb), strength) / d +
                          PetscAbsReal(tilt) + PetscAbsReal(src);
          PetscReal wind = PetscSqrtReal(tax * tax + tay * tay), water = PetscSqrtReal(uw * uw + vw * vw);
          PetscReal push = wind + PetscAbsReal(tilt) + PetscAbsReal(src);
          loc[0] += net * net;
          loc[1] += mag * mag;
          vmax[0] = PetscMax(vmax[0], FreeDrift(push, rCw0) + water);
          vmax[1] = PetscMax(vmax[1], FreeDrift(push + PetscAbsReal(fp), rCw0) + water);
          vmax[2] = PetscMax(vmax[2], ((rCw0 > 0 ? 2.0 * rCw * FreeDrift(wind, rCw0) : 0.0) + visc) / M);
        }
      }
  if (m->mms && m->mms->S) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->mms->S, &S));
  if (m->lair) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lair, &Aw));
  if (m->ltilt) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->ltilt, &T));
  if (m->lwater) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lwater, &W));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, m->lcell, &c));
  PetscCall(MPIU_Allreduce(loc, glob, 2, MPIU_REAL, MPIU_SUM, m->comm));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, vmax, 3, MPIU_REAL, MPIU_MAX, m->comm));
  drift[0] = vmax[0];
  drift[1] = vmax[1];
  *rate    = vmax[2];
  *drive   = PetscSqrtReal(glob[0]);
  *terms   = PetscSqrtReal(glob[1]);
  PetscFunctionReturn(0);
}
