/* The residual of the momentum equation (the TS IFunction). */
#include "momentum_impl.h"

/* The residual of M dV/dt = tau_a + tau_w + F (+ Coriolis) at every face.
 * Normal stresses sit at cell centres, shear stress at corners (the usual C-grid VP layout);
 * the viscosities of a cell use the mean of the squared shear rates at its four corners. */
PetscErrorCode MomentumFormIFunctionLocal(DMDALocalInfo *info, PetscReal t, FaceField **x, FaceField **xdot, FaceField **f,
                                          void *ctx)
{
  Momentum          m  = (Momentum)ctx;
  Grid              g  = m->grid;
  Forcing           fo = m->forcing;
  const PetscInt    nx = g->nx, ny = g->ny;
  const PetscReal   dx = g->dx, dy = g->dy;
  const PetscInt    cxs = PetscMax(info->xs - 1, 0), cxe = PetscMin(info->xs + info->xm + 1, nx);
  const PetscInt    cys = PetscMax(info->ys - 1, 0), cye = PetscMin(info->ys + info->ym + 1, ny);
  const CellField **c;
  PetscReal        *sxx = m->work, *syy = sxx + m->wxm * m->wym, *etah = syy + m->wxm * m->wym, *sxy = etah + m->wxm * m->wym;
  PetscReal        *exy = m->work + 4 * m->wxm * m->wym;
  const FaceField **S   = NULL;            /* the manufactured source, when verifying */
  const FaceField **W = NULL, **Aw = NULL; /* the water velocity (tide model or field) and the wind field, when there are */

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_RESIDUAL, 0, 0, 0, 0));
  PetscCall(DMDAVecGetArrayRead(g->dac, m->lcell, &c));
  if (m->lwater) PetscCall(DMDAVecGetArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecGetArrayRead(g->dau, m->lair, &Aw));
  if (m->mms.S) PetscCall(DMDAVecGetArrayRead(g->dau, m->mms.S, &S));
  CornerShearRates(m, x, cxs, cxe, cys, cye, exy);
  /* cell-centred stresses times mean thickness, over the owned cells and one ring of ghosts */
  for (PetscInt j = cys; j < cye; j++)
    for (PetscInt i = cxs; i < cxe; i++) {
      PetscReal h, zeta, eta, Ps, exx, eyy, a, b;
      CellRheology(m, c, x, exy, i, j, &exx, &eyy, &zeta, &eta, &Ps, &h);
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

  for (PetscInt j = info->ys; j < info->ys + info->ym; j++)
    for (PetscInt i = info->xs; i < info->xs + info->xm; i++) {
      /* U at the x-face (i, j) */
      if (j >= ny || GridUFaceLand(g, i, j))
        f[j][i].u = x[j][i].u; /* unused slot, or a coast: no flow through it */
      else if (i == 0)
        f[j][i].u = g->side[SIDE_WEST] ? x[j][0].u - x[j][1].u : x[j][0].u; /* open: zero gradient; wall: no flow */
      else if (i == nx)
        f[j][i].u = g->side[SIDE_EAST] ? x[j][nx].u - x[j][nx - 1].u : x[j][nx].u;
      else {
        PetscReal M = FaceMass(m, &c[j][i - 1], &c[j][i]);
        PetscReal rCaf, rCwf;
        FaceDrag(m, c[j][i - 1].N, c[j][i].N, &rCaf, &rCwf);
        PetscReal ua, va;
        FieldAtU(Aw, fo->ua, fo->va, i, j, &ua, &va);
        PetscReal vb = 0.25 * (x[j][i - 1].v + x[j][i].v + x[j + 1][i - 1].v + x[j + 1][i].v);
        PetscReal Fx = (sxx[WIDX(m, i, j)] - sxx[WIDX(m, i - 1, j)]) / dx + (sxy[WIDX(m, i, j + 1)] - sxy[WIDX(m, i, j)]) / dy;
        PetscReal tax, tay, twx, twy, rhs;
        if (fo->wind_relative)
          ForcingDrag(rCaf, ua - x[j][i].u, va - vb, &tax, &tay);
        else
          ForcingDrag(rCaf, ua, va, &tax, &tay);
        PetscReal uw, vw;
        FieldAtU(W, fo->uw, fo->vw, i, j, &uw, &vw);
        ForcingDrag(rCwf, uw - x[j][i].u, vw - vb, &twx, &twy);
        rhs = tax + twx + Fx;
        if (m->advection) /* M (U dU/dx + V dU/dy) of Eq. 10, centred */
          rhs -= M * (x[j][i].u * (x[j][i + 1].u - x[j][i - 1].u) / (2 * dx) +
                      vb * (UAt(x, g, i, j + 1, j) - UAt(x, g, i, j - 1, j)) / (2 * dy));
        if (fo->coriolis) rhs += M * fo->f * vb;
        if (fo->tilt) rhs += M * (W && fo->tilt == TILT_GEOSTROPHIC ? -fo->f * vw : fo->tilt_ax); /* M f k x V_w */
        if (S)
          f[j][i].u = -(rhs + S[j][i].u); /* the manufactured problem is steady */
        else
          f[j][i].u = M * xdot[j][i].u - rhs;
      }
      /* V at the y-face (i, j) */
      if (i >= nx || GridVFaceLand(g, i, j))
        f[j][i].v = x[j][i].v;
      else if (j == 0)
        f[j][i].v = g->side[SIDE_SOUTH] ? x[0][i].v - x[1][i].v : x[0][i].v;
      else if (j == ny)
        f[j][i].v = g->side[SIDE_NORTH] ? x[ny][i].v - x[ny - 1][i].v : x[ny][i].v;
      else {
        PetscReal M = FaceMass(m, &c[j - 1][i], &c[j][i]);
        PetscReal rCaf, rCwf;
        FaceDrag(m, c[j - 1][i].N, c[j][i].N, &rCaf, &rCwf);
        PetscReal ua, va;
        FieldAtV(Aw, fo->ua, fo->va, i, j, &ua, &va);
        PetscReal ub = 0.25 * (x[j - 1][i].u + x[j - 1][i + 1].u + x[j][i].u + x[j][i + 1].u);
        PetscReal Fy = (syy[WIDX(m, i, j)] - syy[WIDX(m, i, j - 1)]) / dy + (sxy[WIDX(m, i + 1, j)] - sxy[WIDX(m, i, j)]) / dx;
        PetscReal tax, tay, twx, twy, rhs;
        if (fo->wind_relative)
          ForcingDrag(rCaf, ua - ub, va - x[j][i].v, &tax, &tay);
        else
          ForcingDrag(rCaf, ua, va, &tax, &tay);
        PetscReal uw, vw;
        FieldAtV(W, fo->uw, fo->vw, i, j, &uw, &vw);
        ForcingDrag(rCwf, uw - ub, vw - x[j][i].v, &twx, &twy);
        rhs = tay + twy + Fy;
        if (m->advection)
          rhs -= M * (ub * (VAt(x, g, i + 1, j, i) - VAt(x, g, i - 1, j, i)) / (2 * dx) +
                      x[j][i].v * (x[j + 1][i].v - x[j - 1][i].v) / (2 * dy));
        if (fo->coriolis) rhs -= M * fo->f * ub;
        if (fo->tilt) rhs += M * (W && fo->tilt == TILT_GEOSTROPHIC ? fo->f * uw : fo->tilt_ay);
        if (S)
          f[j][i].v = -(rhs + S[j][i].v);
        else
          f[j][i].v = M * xdot[j][i].v - rhs;
      }
    }
  if (m->mms.S) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->mms.S, &S));
  if (m->lwater) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lair, &Aw));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, m->lcell, &c));
  PetscCall(PetscLogEventEnd(EV_RESIDUAL, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}
