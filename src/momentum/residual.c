/* The residual of the momentum equation (the TS IFunction). */
#include "momentum_impl.h"

/* The residual at the face of component comp of node (i, j): U at the x-face (comp 0) or V at the y-face (comp 1), the
 * other component averaged from the four faces about it. sn is the normal stress of that component times thickness
 * at the cell centres, sxy the shear stress times thickness at the corners. The two components are one form: n is the
 * face's normal direction, t its tangent, and the cell "below" (a) lies one step back along n. */
typedef struct {
  const FaceField **un;  /* the step's start, owned faces: the rate is (x - un) / dt */
  PetscReal         rdt; /* 1 / dt */
  PetscBool         adaptive;
  PetscReal         d;     /* out: the left side of the velocity's relaxation at the face (1 on a boundary row) */
  PetscReal         alpha; /* out, aevp: the viscous bound's beta at a sea face (0 on a boundary row), */
  PetscReal         beta;  /* and beta with the drag's bound */
} EVPFace;

/* The left side of an EVP subcycle's velocity relaxation at a sea face, ((beta + 1) M/dt + c_w), c_w the water drag's
 * magnitude at the iterate. aEVP's beta is the larger of its two cells' alpha, which the stresses just set, and of
 * the drag's bound c_w dt / M: with c_w on the left side alone, a face whose mass is small beside c_w dt (open
 * water's light skin, floored at -momentum_mass_min) would swing between two speeds about the free drift, never
 * settling (the relaxation's factor tends to -1); from that beta on, the factor lies in [0, 1). */
static inline void EVPFaceDiagonal(Momentum m, EVPFace *e, PetscReal M, PetscReal cw, PetscInt comp, PetscInt i, PetscInt j)
{
  Grid            g  = m->grid;
  const PetscInt  ni = 1 - comp, nj = comp;
  const PetscReal dt   = m->evp.dt;
  PetscReal       beta = m->opt.evp_beta;

  if (e->adaptive) {
    beta = m->opt.aevp_alpha_min;
    if (i - ni >= 0 && j - nj >= 0) beta = PetscMax(beta, m->evp.alpha[WIDX(m, i - ni, j - nj)]);
    if (i < g->nx && j < g->ny) beta = PetscMax(beta, m->evp.alpha[WIDX(m, i, j)]);
    e->alpha = beta;
    beta     = PetscMax(beta, cw * dt / M);
    e->beta  = beta;
  }
  e->d = (beta + 1) * M / dt + cw;
}

static inline PetscReal FaceResidual(Momentum m, const CellField **c, FaceField **x, FaceField **xdot, const FaceField **W,
                                     const FaceField **Aw, const FaceField **T, const FaceField **S, const FaceField **F0,
                                     const PetscReal *sn, const PetscReal *sxy, PetscInt comp, PetscInt i, PetscInt j, EVPFace *e)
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
    if (nb) { /* shut: no flow; open: zero gradient across the side */
      if (e) e->d = 1.0, e->alpha = e->beta = 0.0;
      return r;
    }
  }
  {
    PetscReal M = FaceMass(m, c, ai, aj, i, j);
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
    const PetscReal dwu = uw - (comp ? ob : xc), dwv = vw - (comp ? xc : ob), cw = rCwf * PetscSqrtReal(dwu * dwu + dwv * dwv);
    tw[0] = cw * dwu, tw[1] = cw * dwv; /* ForcingDrag(), whose magnitude an EVP subcycle takes too */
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
    if (fo->tilt) /* -g grad(xi_w) of a sea-surface height field, M f k x V_w, or the uniform slope's */
      rhs += M * (T                                   ? FaceComp((FaceField **)T, i, j, comp)
                  : W && fo->tilt == TILT_GEOSTROPHIC ? (comp ? fo->f * uw : -fo->f * vw)
                                                      : (comp ? fo->tilt_ay : fo->tilt_ax));
    if (S) return -(rhs + FaceComp((FaceField **)S, i, j, comp)); /* the manufactured problem is steady */
    if (e) { /* an EVP subcycle: the rate from the step's start, and the relaxation's left side */
      EVPFaceDiagonal(m, e, M, cw, comp, i, j);
      return M * ((xc - FaceComp((FaceField **)e->un, i, j, comp)) * e->rdt) - rhs;
    }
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

/* The stresses times thickness the residual of the faces of info takes: the normal stresses at the cell centres of
 * the patch (the owned cells and one ring of ghosts), the shear stress at the corners, the viscosities of a cell from
 * the mean of the squared shear rates at its four corners. In an EVP subcycle (m->evp.relax) they relax toward these
 * (evp.c), and aEVP sets each cell's and corner's alpha first; the returned stresses are then the relaxed ones. */
static void FaceStresses(Momentum m, const DMDALocalInfo *info, const CellField **c, FaceField **x, PetscReal **sxx_out,
                         PetscReal **syy_out, PetscReal **sxy_out)
{
  Grid             g  = m->grid;
  const PetscInt   nx = g->nx, ny = g->ny;
  const PatchRange pr  = PatchCells(info, g);
  const PetscInt   cxs = pr.xs, cxe = pr.xe, cys = pr.ys, cye = pr.ye;
  PetscReal       *sxx = MomentumWork(m, WORK_STRESS_XX), *syy = MomentumWork(m, WORK_STRESS_YY);
  PetscReal       *etah = MomentumWork(m, WORK_ETA_H), *sxy = MomentumWork(m, WORK_STRESS_XY), *exy = MomentumWork(m, WORK_SHEAR);
  const PetscBool  adaptive = (PetscBool)(m->evp.relax && m->opt.solver == SOLVER_AEVP);

  CornerShearRates(m, x, cxs, cxe, cys, cye, exy);
  for (PetscInt j = cys; j < cye; j++)
    for (PetscInt i = cxs; i < cxe; i++) {
      PetscReal h, zeta, eta, Ps, exx, eyy, a, b;
      CellRheology(m, c, x, exy, i, j, &exx, &eyy, &zeta, &eta, &Ps, &h);
      if (adaptive) m->evp.alpha[WIDX(m, i, j)] = h > 0.0 ? AEVPCellAlpha(m, c, i, j, zeta * h) : m->opt.aevp_alpha_min;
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
  *sxx_out = sxx, *syy_out = syy, *sxy_out = sxy;
}

/* The residual of M dV/dt = tau_a + tau_w + F (+ Coriolis) at every face (FaceStresses(), FaceResidual()). */
PetscErrorCode MomentumFormIFunctionLocal(DMDALocalInfo *info, PetscReal t, FaceField **x, FaceField **xdot, FaceField **f,
                                          void *ctx)
{
  Momentum          m = (Momentum)ctx;
  Grid              g = m->grid;
  const CellField **c;
  PetscReal        *sxx, *syy, *sxy;
  const FaceField **S = NULL;              /* the manufactured source, when verifying */
  const FaceField **W = NULL, **Aw = NULL; /* the water velocity (tide model or field) and the wind field, when there are */
  const FaceField **T  = NULL;             /* the tilt force of a sea-surface height field, when there is one */
  const FaceField **F0 = NULL;             /* a split half step: the residual at its start, with no rate (-forces) */

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_RESIDUAL, 0, 0, 0, 0));
  PetscCall(DMDAVecGetArrayRead(g->dac, m->lcell, &c));
  if (m->lwater) PetscCall(DMDAVecGetArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecGetArrayRead(g->dau, m->lair, &Aw));
  if (m->ltilt) PetscCall(DMDAVecGetArrayRead(g->dau, m->ltilt, &T));
  if (m->mms && m->mms->S) PetscCall(DMDAVecGetArrayRead(g->dau, m->mms->S, &S));
  if (m->expl.comp >= 0) PetscCall(DMDAVecGetArrayRead(g->dau, m->expl.F0, &F0));
  FaceStresses(m, info, c, x, &sxx, &syy, &sxy);
  for (PetscInt j = info->ys; j < info->ys + info->ym; j++)
    for (PetscInt i = info->xs; i < info->xs + info->xm; i++) {
      f[j][i].u = FaceResidual(m, c, x, xdot, W, Aw, T, S, F0, sxx, sxy, 0, i, j, NULL);
      f[j][i].v = FaceResidual(m, c, x, xdot, W, Aw, T, S, F0, syy, sxy, 1, i, j, NULL);
    }
  if (F0) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->expl.F0, &F0));
  if (m->mms && m->mms->S) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->mms->S, &S));
  if (m->lwater) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lair, &Aw));
  if (m->ltilt) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->ltilt, &T));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, m->lcell, &c));
  PetscCall(PetscLogEventEnd(EV_RESIDUAL, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* One EVP subcycle in one sweep: the relaxed stresses from the ghosted iterate, then at each owned face the residual
 * R and the relaxation's left side D together, U <- U - R / D (evp.c). The same arithmetic as the implicit residual
 * with the rate (U - U^n)/dt, so the subcycle's fixed point is the implicit step. */
PetscErrorCode MomentumEVPSubcycle(Momentum m, Vec U)
{
  Grid              g = m->grid;
  DMDALocalInfo     info;
  const CellField **c;
  PetscReal        *sxx, *syy, *sxy, alpha_max = m->evp.alpha_max, beta_max = m->evp.beta_max;
  const FaceField **W = NULL, **Aw = NULL, **T = NULL;
  FaceField       **x, **u;
  Vec               lu;
  EVPFace           e = {NULL, 1.0 / m->evp.dt, (PetscBool)(m->opt.solver == SOLVER_AEVP), 0, 0, 0};

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_EVP, 0, 0, 0, 0));
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMGetLocalVector(g->dau, &lu));
  PetscCall(DMGlobalToLocal(g->dau, U, INSERT_VALUES, lu));
  PetscCall(DMDAVecGetArrayRead(g->dau, lu, &x));
  PetscCall(DMDAVecGetArray(g->dau, U, &u));
  PetscCall(DMDAVecGetArrayRead(g->dau, m->evp.Un, &e.un));
  PetscCall(DMDAVecGetArrayRead(g->dac, m->lcell, &c));
  if (m->lwater) PetscCall(DMDAVecGetArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecGetArrayRead(g->dau, m->lair, &Aw));
  if (m->ltilt) PetscCall(DMDAVecGetArrayRead(g->dau, m->ltilt, &T));
  m->evp.relax = PETSC_TRUE;
  FaceStresses(m, &info, c, x, &sxx, &syy, &sxy);
  m->evp.relax = PETSC_FALSE;
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      PetscReal r = FaceResidual(m, c, x, NULL, W, Aw, T, NULL, NULL, sxx, sxy, 0, i, j, &e);
      u[j][i].u   = x[j][i].u - r / e.d;
      alpha_max = PetscMax(alpha_max, e.alpha), beta_max = PetscMax(beta_max, e.beta);
      r         = FaceResidual(m, c, x, NULL, W, Aw, T, NULL, NULL, syy, sxy, 1, i, j, &e);
      u[j][i].v = x[j][i].v - r / e.d;
      alpha_max = PetscMax(alpha_max, e.alpha), beta_max = PetscMax(beta_max, e.beta);
    }
  m->evp.alpha_max = alpha_max; /* this rank's, reduced at the step's end */
  m->evp.beta_max  = beta_max;
  if (m->lwater) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lair, &Aw));
  if (m->ltilt) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->ltilt, &T));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, m->lcell, &c));
  PetscCall(DMDAVecRestoreArrayRead(g->dau, m->evp.Un, &e.un));
  PetscCall(DMDAVecRestoreArray(g->dau, U, &u));
  PetscCall(DMDAVecRestoreArrayRead(g->dau, lu, &x));
  PetscCall(DMRestoreLocalVector(g->dau, &lu));
  PetscCall(PetscLogEventEnd(EV_EVP, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}
