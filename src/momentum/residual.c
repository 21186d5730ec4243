/* The residual of the momentum equation (the TS IFunction). */
#include "momentum_impl.h"

/* The residual at the face of component comp of node (i, j): U at the x-face (comp 0) or V at the y-face (comp 1), the
 * other component averaged from the four faces about it. sn is the normal stress of that component times thickness
 * at the cell centres, sxy the shear stress times thickness at the corners. The two components are one form: n is the
 * face's normal direction, t its tangent, and the cell "below" (a) lies one step back along n. */
static inline PetscReal FaceResidual(Momentum m, const CellField **c, FaceField **x, FaceField **xdot, const FaceField **W,
                                     const FaceField **Aw, const FaceField **S, const FaceField **F0, const PetscReal *sn,
                                     const PetscReal *sxy, PetscInt comp, PetscInt i, PetscInt j)
{
  Grid                g  = m->grid;
  const ForcingTerms *fo = m->fterms;
  const PetscInt      ni = 1 - comp, nj = comp, ai = i - ni, aj = j - nj; /* the normal step, and the cell before the face */
  const PetscReal     dn = comp ? g->dy : g->dx, dt = comp ? g->dx : g->dy;
  const PetscReal     xc = FaceComp(x, i, j, comp);
  PetscReal           cf[2];

  {
    PetscInt  ci[2], cj[2], nb = BoundaryRow(g, i, j, comp, ci, cj, cf);
    PetscReal r = 0;
    for (PetscInt k = 0; k < nb; k++)
      r = k ? r + cf[k] * FaceComp(x, ci[k], cj[k], comp) : cf[k] * FaceComp(x, ci[k], cj[k], comp);
    if (nb) return r; /* shut: no flow; open: zero gradient across the side */
  }
  {
    PetscReal M = FaceMass(m, &c[aj][ai], &c[j][i]);
    if (comp == m->expl.comp) return M * FaceComp(xdot, i, j, comp) + FaceComp((FaceField **)F0, i, j, comp); /* split */
    PetscReal ob = FaceOther(x, i, j, comp);
    PetscReal F  = (sn[WIDX(m, i, j)] - sn[WIDX(m, ai, aj)]) / dn + (sxy[WIDX(m, i + nj, j + ni)] - sxy[WIDX(m, i, j)]) / dt;
    PetscReal rCaf, rCwf, ua, va, uw, vw, ta[2], tw[2], rhs;
    FaceDrag(m, c[aj][ai].N, c[j][i].N, &rCaf, &rCwf);
    FieldAt(comp, Aw, fo->ua, fo->va, i, j, &ua, &va);
    if (fo->wind_relative)
      ForcingDrag(rCaf, ua - (comp ? ob : xc), va - (comp ? xc : ob), &ta[0], &ta[1]);
    else
      ForcingDrag(rCaf, ua, va, &ta[0], &ta[1]);
    FieldAt(comp, W, fo->uw, fo->vw, i, j, &uw, &vw);
    ForcingDrag(rCwf, uw - (comp ? ob : xc), vw - (comp ? xc : ob), &tw[0], &tw[1]);
    rhs = ta[comp] + tw[comp] + F;
    if (m->opt.advection) { /* M (U dV/dx + V dV/dy) of Eq. 10 for the component, centred */
      PetscReal u = comp ? ob : xc, v = comp ? xc : ob;
      PetscReal ddx = comp ? TangentJump(x, g, i, j, comp) : x[j][i + 1].u - x[j][i - 1].u;
      PetscReal ddy = comp ? x[j + 1][i].v - x[j - 1][i].v : TangentJump(x, g, i, j, comp);
      rhs -= M * (u * ddx / (2 * g->dx) + v * ddy / (2 * g->dy));
    }
    if (fo->coriolis) { /* M f k x V */
      if (comp)
        rhs -= M * fo->f * ob;
      else
        rhs += M * fo->f * ob;
    }
    if (fo->tilt) /* M f k x V_w, or the uniform slope's */
      rhs += M * (W && fo->tilt == TILT_GEOSTROPHIC ? (comp ? fo->f * uw : -fo->f * vw) : (comp ? fo->tilt_ay : fo->tilt_ax));
    if (S) return -(rhs + FaceComp((FaceField **)S, i, j, comp)); /* the manufactured problem is steady */
    return M * FaceComp(xdot, i, j, comp) - rhs;
  }
}

/* aEVP's alpha at a corner: the largest of its cells' (the stable side of their bounds). */
static void AEVPCornerAlpha(Momentum m, const DMDALocalInfo *info)
{
  Grid g = m->grid;

  for (PetscInt j = info->ys; j < PetscMin(info->ys + info->ym + 1, g->ny + 1); j++)
    for (PetscInt i = info->xs; i < PetscMin(info->xs + info->xm + 1, g->nx + 1); i++) {
      PetscReal a = m->opt.aevp_alpha_min;
      PetscInt  ci[4], cj[4], n = CornerCells(g, i, j, ci, cj);
      for (PetscInt q = 0; q < n; q++) a = PetscMax(a, m->evp.alpha[WIDX(m, ci[q], cj[q])]);
      m->evp.alphaz[WIDX(m, i, j)] = a;
    }
}

/* The residual of M dV/dt = tau_a + tau_w + F (+ Coriolis) at every face.
 * Normal stresses sit at cell centres, shear stress at corners (the usual C-grid VP layout);
 * the viscosities of a cell use the mean of the squared shear rates at its four corners. */
PetscErrorCode MomentumFormIFunctionLocal(DMDALocalInfo *info, PetscReal t, FaceField **x, FaceField **xdot, FaceField **f,
                                          void *ctx)
{
  Momentum          m  = (Momentum)ctx;
  Grid              g  = m->grid;
  const PetscInt    nx = g->nx, ny = g->ny;
  const PatchRange  pr  = PatchCells(info, g);
  const PetscInt    cxs = pr.xs, cxe = pr.xe, cys = pr.ys, cye = pr.ye;
  const CellField **c;
  PetscReal        *sxx = MomentumWork(m, WORK_STRESS_XX), *syy = MomentumWork(m, WORK_STRESS_YY);
  PetscReal *etah = MomentumWork(m, WORK_ETA_H), *sxy = MomentumWork(m, WORK_STRESS_XY), *exy = MomentumWork(m, WORK_SHEAR);
  const FaceField **S = NULL;              /* the manufactured source, when verifying */
  const FaceField **W = NULL, **Aw = NULL; /* the water velocity (tide model or field) and the wind field, when there are */
  const FaceField **F0       = NULL;       /* a split half step: the residual at its start, with no rate (-forces) */
  const PetscBool   adaptive = (PetscBool)(m->evp.relax && m->opt.solver == SOLVER_AEVP);

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_RESIDUAL, 0, 0, 0, 0));
  PetscCall(DMDAVecGetArrayRead(g->dac, m->lcell, &c));
  if (m->lwater) PetscCall(DMDAVecGetArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecGetArrayRead(g->dau, m->lair, &Aw));
  if (m->mms && m->mms->S) PetscCall(DMDAVecGetArrayRead(g->dau, m->mms->S, &S));
  if (m->expl.comp >= 0) PetscCall(DMDAVecGetArrayRead(g->dau, m->expl.F0, &F0));
  CornerShearRates(m, x, cxs, cxe, cys, cye, exy);
  /* cell-centred stresses times mean thickness, over the owned cells and one ring of ghosts */
  for (PetscInt j = cys; j < cye; j++)
    for (PetscInt i = cxs; i < cxe; i++) {
      PetscReal h, zeta, eta, Ps, exx, eyy, a, b;
      CellRheology(m, c, x, exy, i, j, &exx, &eyy, &zeta, &eta, &Ps, &h);
      if (adaptive) m->evp.alpha[WIDX(m, i, j)] = h > 0.0 ? AEVPCellAlpha(m, &c[j][i], zeta * h) : m->opt.aevp_alpha_min;
      if (h <= 0.0) {
        sxx[WIDX(m, i, j)] = syy[WIDX(m, i, j)] = etah[WIDX(m, i, j)] = 0.0;
        continue;
      }
      RheologyNormalStress(zeta, eta, Ps, exx, eyy, &a, &b);
      sxx[WIDX(m, i, j)]  = a * h;
      syy[WIDX(m, i, j)]  = b * h;
      etah[WIDX(m, i, j)] = eta * h;
    }
  /* corner shear stress times thickness, 2 (eta h) exy with eta h the mean of the cells at the corner */
  CornerMean(m, info, etah, sxy);
  for (PetscInt j = info->ys; j < PetscMin(info->ys + info->ym + 1, ny + 1); j++)
    for (PetscInt i = info->xs; i < PetscMin(info->xs + info->xm + 1, nx + 1); i++)
      sxy[WIDX(m, i, j)] = 2.0 * sxy[WIDX(m, i, j)] * exy[WIDX(m, i, j)];
  if (m->evp.relax) { /* an EVP subcycle (evp.c): the stresses relax toward these, and the residual takes the relaxed */
    const PetscReal ra = 1.0 / m->opt.evp_alpha;
    for (PetscInt j = cys; j < cye; j++)
      for (PetscInt i = cxs; i < cxe; i++) {
        const PetscInt  k = WIDX(m, i, j);
        const PetscReal r = adaptive ? 1.0 / m->evp.alpha[k] : ra;
        sxx[k]            = m->evp.sxx[k] += (sxx[k] - m->evp.sxx[k]) * r;
        syy[k]            = m->evp.syy[k] += (syy[k] - m->evp.syy[k]) * r;
      }
    if (adaptive) AEVPCornerAlpha(m, info);
    for (PetscInt j = info->ys; j < PetscMin(info->ys + info->ym + 1, ny + 1); j++)
      for (PetscInt i = info->xs; i < PetscMin(info->xs + info->xm + 1, nx + 1); i++) {
        const PetscInt  k = WIDX(m, i, j);
        const PetscReal r = adaptive ? 1.0 / m->evp.alphaz[k] : ra;
        sxy[k]            = m->evp.sxy[k] += (sxy[k] - m->evp.sxy[k]) * r;
      }
  }

  for (PetscInt j = info->ys; j < info->ys + info->ym; j++)
    for (PetscInt i = info->xs; i < info->xs + info->xm; i++) {
      f[j][i].u = FaceResidual(m, c, x, xdot, W, Aw, S, F0, sxx, sxy, 0, i, j);
      f[j][i].v = FaceResidual(m, c, x, xdot, W, Aw, S, F0, syy, sxy, 1, i, j);
    }
  if (F0) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->expl.F0, &F0));
  if (m->mms && m->mms->S) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->mms->S, &S));
  if (m->lwater) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lair, &Aw));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, m->lcell, &c));
  PetscCall(PetscLogEventEnd(EV_RESIDUAL, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}
