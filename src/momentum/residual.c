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

/* The left side of an EVP subcycle's velocity relaxation at a sea face, ((beta + 1) M/dt + c_w), from a = M/dt and c_w
 * the water drag's magnitude at the iterate. aEVP's beta is the larger of its two cells' alpha, which the stresses just
 * set, and of the drag's bound c_w dt / M: with c_w on the left side alone, a face whose mass is small beside c_w dt (open
 * water's light skin, floored at -momentum_mass_min) would swing between two speeds about the free drift, never
 * settling (the relaxation's factor tends to -1); from that beta on, the factor lies in [0, 1). */
static inline PetscReal AEVPFaceDiagonal(EVPFace *e, PetscReal alpha, PetscReal a, PetscReal cw)
{
  const PetscReal beta = PetscMax(alpha, cw / a); /* alpha: the larger of the face's cells' and -momentum_aevp_alpha_min */

  e->alpha = alpha, e->beta = beta;
  return a * (beta + 1) + cw;
}
static inline void EVPFaceDiagonal(Momentum m, EVPFace *e, PetscReal a, PetscReal cw, PetscInt comp, PetscInt i, PetscInt j)
{
  Grid           g  = m->grid;
  const PetscInt ni = 1 - comp, nj = comp;

  if (e->adaptive) {
    PetscReal alpha = m->opt.aevp_alpha_min;
    if (i - ni >= 0 && j - nj >= 0) alpha = PetscMax(alpha, m->evp.alpha[WIDX(m, i - ni, j - nj)]);
    if (i < g->nx && j < g->ny) alpha = PetscMax(alpha, m->evp.alpha[WIDX(m, i, j)]);
    e->d = AEVPFaceDiagonal(e, alpha, a, cw);
  } else
    e->d = a * (m->opt.evp_beta + 1) + cw;
}

/* A face's terms that do not move with the iterate: its mass, the water's drag coefficient and velocity there, the
 * wind's stress (where it does not see the ice: -wind_relative false) and the tilt force. FaceResidual() forms them at
 * each call; an EVP step forms them once and keeps them for its subcycles (MomentumEVPFaces()). */
typedef struct {
  PetscReal M, rCw, uw, vw, ta, tilt;
} FaceConst;
typedef struct { /* and what a wind stress relative to the ice needs: the air's drag coefficient and velocity */
  PetscReal rCa, ua, va;
} FaceWind;

static inline void FaceConstAt(Momentum m, const CellField **c, const FaceField **W, const FaceField **Aw, const FaceField **T,
                               PetscInt comp, PetscInt i, PetscInt j, FaceConst *k, FaceWind *w)
{
  const ForcingTerms *fo = m->fterms;
  const PetscInt      ai = i - (1 - comp), aj = j - comp;
  PetscReal           ta[2];

  k->M = FaceMass(m, c, ai, aj, i, j);
  FaceDrag(m, c[aj][ai].N, c[j][i].N, &w->rCa, &k->rCw);
  FieldAt(comp, Aw, fo->ua, fo->va, i, j, &w->ua, &w->va);
  k->ta = 0.0;
  if (!fo->wind_relative) {
    ForcingDrag(w->rCa, w->ua, w->va, &ta[0], &ta[1]);
    k->ta = ta[comp];
  }
  FieldAt(comp, W, fo->uw, fo->vw, i, j, &k->uw, &k->vw);
  k->tilt = 0.0;
  if (fo->tilt) /* -g grad(xi_w) of a sea-surface height field, M f k x V_w, or the uniform slope's */
    k->tilt = k->M * (T                                   ? FaceComp((FaceField **)T, i, j, comp)
                      : W && fo->tilt == TILT_GEOSTROPHIC ? (comp ? fo->f * k->uw : -fo->f * k->vw)
                                                          : (comp ? fo->tilt_ay : fo->tilt_ax));
}

/* The terms a scene has, as FaceForces() reads them: a loop copies them once (FaceSwitchesOf()), so that they stay in
 * registers across its stores, which could otherwise alias the solver's and make the compiler load them at every face. */
typedef struct {
  PetscBool wind_relative, advection, coriolis, tilt;
  PetscReal f; /* the Coriolis parameter */
} FaceSwitches;
static inline FaceSwitches FaceSwitchesOf(Momentum m)
{
  FaceSwitches s = {m->fterms->wind_relative, m->opt.advection, m->fterms->coriolis, (PetscBool)(m->fterms->tilt != 0),
                    m->fterms->f};
  return s;
}

/* The water's stress on the ice at a face, component comp, rho_w C_w |V_w - V| (V_w - V) (ForcingDrag()'s form) from the
 * coefficient rCw, the water's velocity (uw, vw) and the ice's (u, v); cw gets its magnitude rho_w C_w |V_w - V|, which
 * an EVP subcycle's left side takes too. */
static inline PetscReal FaceWaterStress(PetscReal rCw, PetscReal uw, PetscReal vw, PetscReal u, PetscReal v, PetscInt comp,
                                        PetscReal *cw)
{
  const PetscReal du = uw - u, dv = vw - v;
  *cw = rCw * PetscSqrtReal(du * du + dv * dv);
  return *cw * (comp ? dv : du);
}

/* The forces on the ice at the face of component comp of node (i, j) at the iterate (xc the face's velocity, ob the
 * other component's four-face mean, F the stress divergence): wind, water, the advection terms, Coriolis and tilt.
 * cw gets the water drag's magnitude, which an EVP subcycle's left side takes too. */
static inline PetscReal FaceForces(Momentum m, const FaceSwitches *s, const FaceConst *k, const FaceWind *w, FaceField **x,
                                   PetscReal xc, PetscReal ob, PetscReal F, PetscInt comp, PetscInt i, PetscInt j, PetscReal *cw)
{
  PetscReal ta = k->ta, rhs, tx[2];

  if (s->wind_relative) {
    ForcingDrag(w->rCa, w->ua - (comp ? ob : xc), w->va - (comp ? xc : ob), &tx[0], &tx[1]);
    ta = tx[comp];
  }
  rhs = ta + FaceWaterStress(k->rCw, k->uw, k->vw, comp ? ob : xc, comp ? xc : ob, comp, cw) + F;
  if (s->advection) { /* M (U dV/dx + V dV/dy) of Eq. 10 for the component, centred */
    Grid      g = m->grid;
    PetscReal u = comp ? ob : xc, v = comp ? xc : ob;
    PetscReal ddx = comp ? TangentJump(x, g, i, j, comp) : x[j][i + 1].u - x[j][i - 1].u;
    PetscReal ddy = comp ? x[j + 1][i].v - x[j - 1][i].v : TangentJump(x, g, i, j, comp);
    rhs -= k->M * (u * ddx / (2 * g->dx) + v * ddy / (2 * g->dy));
  }
  if (s->coriolis) { /* M f k x V */
    if (comp)
      rhs -= k->M * s->f * ob;
    else
      rhs += k->M * s->f * ob;
  }
  if (s->tilt) rhs += k->tilt;
  return rhs;
}

static inline PetscReal FaceResidual(Momentum m, const CellField **c, FaceField **x, FaceField **xdot, const FaceField **W,
                                     const FaceField **Aw, const FaceField **T, const FaceField **S, const FaceField **F0,
                                     const PetscReal *sn, const PetscReal *sxy, PetscInt comp, PetscInt i, PetscInt j, EVPFace *e)
{
  Grid            g  = m->grid;
  const PetscInt  ni = 1 - comp, nj = comp, ai = i - ni, aj = j - nj;       /* the normal step, and the cell before the face */
  const PetscReal rn = comp ? g->rdy : g->rdx, rt = comp ? g->rdx : g->rdy; /* 1 / the normal and tangent spacings */
  const PetscReal xc = FaceComp(x, i, j, comp);
  PetscReal       cf[2];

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
    FaceConst k;
    FaceWind  w;
    PetscReal cw, rhs;
    if (comp == m->expl.comp) /* split: the explicit component's rows */
      return FaceMass(m, c, ai, aj, i, j) * FaceComp(xdot, i, j, comp) + FaceComp((FaceField **)F0, i, j, comp);
    FaceConstAt(m, c, W, Aw, T, comp, i, j, &k, &w);
    PetscReal    ob = FaceOther(x, i, j, comp);
    PetscReal    F  = (sn[WIDX(m, i, j)] - sn[WIDX(m, ai, aj)]) * rn + (sxy[WIDX(m, i + nj, j + ni)] - sxy[WIDX(m, i, j)]) * rt;
    FaceSwitches sw = FaceSwitchesOf(m);
    rhs             = FaceForces(m, &sw, &k, &w, x, xc, ob, F, comp, i, j, &cw);
    if (S) return -(rhs + FaceComp((FaceField **)S, i, j, comp)); /* the manufactured problem is steady */
    if (e) { /* an EVP subcycle: the rate from the step's start, and the relaxation's left side */
      const PetscReal a = k.M * e->rdt;
      EVPFaceDiagonal(m, e, a, cw, comp, i, j);
      return a * (xc - FaceComp((FaceField **)e->un, i, j, comp)) - rhs;
    }
    return k.M * FaceComp(xdot, i, j, comp) - rhs;
  }
}

/* aEVP's 1/alpha at a corner: that of the largest of its cells' alphas (the stable side of their bounds), taken as the
 * least of their 1/alpha, which is the same number (1/x rounds monotonically), without a division a corner. */
static void AEVPCornerAlpha(Momentum m, const DMDALocalInfo *info)
{
  Grid            g   = m->grid;
  const PetscInt  wxs = m->patch.wxs, wys = m->patch.wys, wxm = m->patch.wxm, nx = g->nx, ny = g->ny;
  const PetscReal r0 = 1.0 / m->opt.aevp_alpha_min, *ral = m->evp.ralpha;
  PetscReal      *rz = m->evp.ralphaz;

  const PetscInt xs = info->xs, xe = PetscMin(info->xs + info->xm + 1, nx + 1);

  for (PetscInt j = info->ys; j < PetscMin(info->ys + info->ym + 1, ny + 1); j++) {
    PetscInt i0, i1; /* the row's corners with four cells */
    CornerRowInner(g, j, xs, xe, &i0, &i1);
    for (PetscInt i = i0; i < i1; i++) {
      const PetscInt q = (j - wys) * wxm + (i - wxs);
      PetscReal      r = r0;
      r = PetscMin(r, ral[q - wxm - 1]), r = PetscMin(r, ral[q - wxm]);
      r = PetscMin(r, ral[q - 1]), r = PetscMin(r, ral[q]);
      rz[q] = r;
    }
    for (PetscInt e = 0; e < 2; e++) /* the edge corners, [xs, i0) and [i1, xe) */
      for (PetscInt i = e ? i1 : xs; i < (e ? xe : i0); i++) {
        PetscReal r = r0;
        PetscInt  ci[4], cj[4], n = CornerCells(g, i, j, ci, cj);
        for (PetscInt c = 0; c < n; c++) r = PetscMin(r, ral[(cj[c] - wys) * wxm + (ci[c] - wxs)]);
        rz[(j - wys) * wxm + (i - wxs)] = r;
      }
  }
}

/* A corner's shear stress times thickness, 2 (eta h) exy from the corner's mean eta h; in an EVP subcycle it relaxes the
 * kept stress rxy by the factor r (1/alpha), otherwise it is written to sxy. */
static inline void CornerStress(PetscReal etah, PetscReal exy, PetscBool relax, PetscReal r, PetscReal *rxy, PetscReal *sxy)
{
  const PetscReal v = 2.0 * etah * exy;
  if (relax)
    *rxy += (v - *rxy) * r;
  else
    *sxy = v;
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
  const CellConsts k        = CellConstsOf(m); /* in registers across the stores below */
  const PetscBool  adaptive = (PetscBool)(m->evp.relax && m->opt.solver == SOLVER_AEVP);

#define KW(i, j) (((j)-k.wys) * k.wxm + ((i)-k.wxs)) /* WIDX() from the copies */
  const PetscBool  relax = m->evp.relax;
  const PetscReal  ra    = relax ? 1.0 / m->opt.evp_alpha : 0.0;
  PetscReal       *rxx = m->evp.sxx, *ryy = m->evp.syy, *rxy = m->evp.sxy, *al = m->evp.alpha, *ral = m->evp.ralpha;
  const PetscReal *ralz = m->evp.ralphaz;

  CornerShearRates(m, x, cxs, cxe, cys, cye, exy);
  for (PetscInt j = cys; j < cye; j++)
    for (PetscInt i = cxs; i < cxe; i++) {
      const PetscInt q = KW(i, j);
      PetscReal      h, zeta, eta, Ps, exx, eyy, a = 0.0, b = 0.0;
      CellRheologyK(&k, c, x, exy, i, j, &exx, &eyy, &zeta, &eta, &Ps, &h);
      if (adaptive) al[q] = h > 0.0 ? AEVPCellAlpha(m, c, i, j, zeta * h) : m->opt.aevp_alpha_min;
      if (h > 0.0) {
        RheologyNormalStress(zeta, eta, Ps, exx, eyy, &a, &b);
        a *= h, b *= h;
        etah[q] = eta * h;
      } else
        etah[q] = 0.0;
      if (relax) { /* an EVP subcycle (evp.c): the stresses relax toward these, and the residual takes the relaxed */
        const PetscReal r = adaptive ? (ral[q] = 1.0 / al[q]) : ra;
        rxx[q] += (a - rxx[q]) * r;
        ryy[q] += (b - ryy[q]) * r;
      } else
        sxx[q] = a, syy[q] = b;
    }
  if (adaptive) AEVPCornerAlpha(m, info);
  /* corner shear stress times thickness, 2 (eta h) exy with eta h the mean of the cells at the corner: a row's corners
   * with four cells, [i0, i1), in a loop apart from its edge corners, which take CornerMeanAt()'s cell list */
  const PetscInt xs = info->xs, xe = PetscMin(info->xs + info->xm + 1, nx + 1);
  for (PetscInt j = info->ys; j < PetscMin(info->ys + info->ym + 1, ny + 1); j++) {
    PetscInt i0, i1;
    CornerRowInner(g, j, xs, xe, &i0, &i1);
    for (PetscInt i = xs; i < i0; i++) {
      const PetscInt q = KW(i, j);
      CornerStress(CornerMeanAt(g, k.wxs, k.wys, k.wxm, etah, i, j), exy[q], relax, adaptive ? ralz[q] : ra, &rxy[q], &sxy[q]);
    }
    for (PetscInt i = i0; i < i1; i++) {
      const PetscInt q = KW(i, j);
      CornerStress(CornerMean4(etah, q, k.wxm), exy[q], relax, adaptive ? ralz[q] : ra, &rxy[q], &sxy[q]);
    }
    for (PetscInt i = i1; i < xe; i++) {
      const PetscInt q = KW(i, j);
      CornerStress(CornerMeanAt(g, k.wxs, k.wys, k.wxm, etah, i, j), exy[q], relax, adaptive ? ralz[q] : ra, &rxy[q], &sxy[q]);
    }
  }
#undef KW
  if (relax) /* the relaxed stresses themselves, in the same patch index, with no copy to write and read again */
    *sxx_out = rxx, *syy_out = ryy, *sxy_out = rxy;
  else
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

/* What an EVP subcycle's sea face keeps of a step: FaceResidual()'s terms regrouped by how they meet the iterate, so
 * that R = a (U + fdt V_other) - c0 - tau_w(U) - F with a = M/dt, c0 = a U^n + the wind's stress + the tilt force, and
 * the Coriolis term's a fdt V_other, fdt = -f dt at a U face and f dt at a V face (0 without Coriolis; EVPConst). A face
 * that is not sea holds a < 0 and takes FaceResidual() itself. */
typedef struct {
  PetscReal a, c0, rCw, uw, vw;
} EVPFaceConst;

/* An EVP step's EVPFaceConst at each owned face (u, then v, a node), from FaceConstAt() and the step's start, which its
 * hundreds of subcycles would otherwise form again from the fields at every face. Only where the wind's stress does not
 * depend on the ice (-wind_relative false) and with no advection terms: elsewhere the subcycles take FaceResidual() at
 * every face. */
PetscErrorCode MomentumEVPFaces(Momentum m)
{
  Grid                g  = m->grid;
  const ForcingTerms *fo = m->fterms;
  DMDALocalInfo       info;
  const CellField   **c;
  const FaceField   **W = NULL, **Aw = NULL, **T = NULL, **un;
  EVPFaceConst       *k;
  const PetscReal     rdt = 1.0 / m->evp.dt;

  PetscFunctionBeginUser;
  m->evp.faces_ok = (PetscBool)(!fo->wind_relative && !m->opt.advection && m->expl.comp < 0 && !(m->mms && m->mms->S));
  if (!m->evp.faces_ok) PetscFunctionReturn(0);
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  if (!m->evp.faces) { /* two a node: u, then v */
    PetscCall(PetscMalloc1((size_t)2 * info.xm * info.ym, &k));
    m->evp.faces = k;
    PetscCall(PetscMalloc1((size_t)info.xm * info.ym, &m->evp.seanode));
  }
  k = (EVPFaceConst *)m->evp.faces;
  PetscCall(DMDAVecGetArrayRead(g->dac, m->lcell, &c));
  PetscCall(DMDAVecGetArrayRead(g->dau, m->evp.Un, &un));
  if (m->lwater) PetscCall(DMDAVecGetArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecGetArrayRead(g->dau, m->lair, &Aw));
  if (m->ltilt) PetscCall(DMDAVecGetArrayRead(g->dau, m->ltilt, &T));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++)
      for (PetscInt comp = 0; comp < 2; comp++) {
        EVPFaceConst *e = &k[2 * ((j - info.ys) * info.xm + (i - info.xs)) + comp];
        FaceConst     f;
        FaceWind      w;
        PetscInt      ci[2], cj[2];
        PetscReal     cf[2];
        if (BoundaryRow(g, i, j, comp, ci, cj, cf)) {
          e->a = -1.0; /* FaceResidual()'s boundary rows */
          continue;
        }
        FaceConstAt(m, c, W, Aw, T, comp, i, j, &f, &w);
        e->a   = f.M * rdt;
        e->c0  = e->a * FaceComp((FaceField **)un, i, j, comp) + (f.ta + f.tilt);
        e->rCw = f.rCw, e->uw = f.uw, e->vw = f.vw;
      }
  for (PetscInt q = 0; q < info.xm * info.ym; q++)
    m->evp.seanode[q] = (unsigned char)(k[2 * q].a >= 0.0 && k[2 * q + 1].a >= 0.0);
  if (m->lwater) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lair, &Aw));
  if (m->ltilt) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->ltilt, &T));
  PetscCall(DMDAVecRestoreArrayRead(g->dau, m->evp.Un, &un));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, m->lcell, &c));
  PetscFunctionReturn(0);
}

/* What an EVP subcycle's faces read besides the fields, copied out of the solver so that they stay in registers: the
 * stores into the velocity could otherwise alias them, and the compiler would load them again at every face. */
typedef struct {
  PetscReal rdx, rdy, beta1; /* 1 / the spacings, mEVP's beta + 1 */
  PetscReal amin;            /* aEVP's -momentum_aevp_alpha_min */
  PetscReal fdt[2];          /* the Coriolis term's f dt at a U and a V face (EVPFaceConst) */
  PetscInt  wxs, wys, wxm;   /* WIDX() */
} EVPConst;

/* The new velocity at a sea face from the step's constants f, given the face's velocity xc, the other component's
 * four-face mean ob and the stress divergence F: FaceResidual()'s EVP form, regrouped (EVPFaceConst). */
static inline PetscReal EVPFaceVelocity(const EVPConst *k, PetscReal xc, PetscReal ob, PetscReal F, const EVPFaceConst *f,
                                        PetscInt comp, PetscReal alpha, EVPFace *e)
{
  PetscReal       cw, d;
  const PetscReal tw = FaceWaterStress(f->rCw, f->uw, f->vw, comp ? ob : xc, comp ? xc : ob, comp, &cw);

  if (e->adaptive) /* alpha: the larger of the face's two cells' */
    d = AEVPFaceDiagonal(e, alpha, f->a, cw);
  else
    d = f->a * k->beta1 + cw; /* EVPFaceDiagonal()'s form */
  return xc - (f->a * (xc + k->fdt[comp] * ob) - f->c0 - tw - F) / d;
}

/* A node's two faces of an EVP subcycle by FaceResidual() itself: a face that is not sea, or a step whose constants do
 * not hold. Apart from the sea faces' loop, so that its registers stay the loop's. */
static void EVPNode(Momentum m, const CellField **c, FaceField **x, FaceField **u, const FaceField **W, const FaceField **Aw,
                    const FaceField **T, const PetscReal *sxx, const PetscReal *syy, const PetscReal *sxy, PetscInt i, PetscInt j,
                    EVPFace *e, PetscReal *alpha_max, PetscReal *beta_max)
{
  PetscReal r = FaceResidual(m, c, x, NULL, W, Aw, T, NULL, NULL, sxx, sxy, 0, i, j, e);

  u[j][i].u  = x[j][i].u - r / e->d;
  *alpha_max = PetscMax(*alpha_max, e->alpha), *beta_max = PetscMax(*beta_max, e->beta);
  r          = FaceResidual(m, c, x, NULL, W, Aw, T, NULL, NULL, syy, sxy, 1, i, j, e);
  u[j][i].v  = x[j][i].v - r / e->d;
  *alpha_max = PetscMax(*alpha_max, e->alpha), *beta_max = PetscMax(*beta_max, e->beta);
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
  m->evp.relax        = PETSC_FALSE;
  const PetscReal fdt = m->fterms->coriolis ? m->fterms->f * m->evp.dt : 0.0;
  const EVPConst  k   = {g->rdx,      g->rdy,       m->opt.evp_beta + 1, m->opt.aevp_alpha_min,
                         {-fdt, fdt}, m->patch.wxs, m->patch.wys,        m->patch.wxm};
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++) {
    /* the row's pointers and index, which the stores into the new velocity could otherwise make the compiler load again
     * at every face */
    const FaceField    *xs_ = x[j - 1], *x0 = x[j], *xn = x[j + 1];
    FaceField          *out  = u[j];
    const PetscInt      kr   = (j - k.wys) * k.wxm - k.wxs; /* WIDX(m, i, j) = kr + i */
    const PetscReal    *sxx0 = sxx + kr, *syy0 = syy + kr, *syym = syy + kr - k.wxm, *sxy0 = sxy + kr, *sxyn = sxy + kr + k.wxm;
    const EVPFaceConst *fr =
        m->evp.faces_ok ? (const EVPFaceConst *)m->evp.faces + 2 * (j - info.ys) * info.xm - 2 * info.xs : NULL;
    const unsigned char *sea = m->evp.faces_ok ? m->evp.seanode + (j - info.ys) * info.xm - info.xs : NULL;
    const PetscReal     *al0 = e.adaptive ? m->evp.alpha + kr : NULL, *alm = e.adaptive ? al0 - k.wxm : NULL; /* cells */
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      if (sea && sea[i]) { /* both sea faces, from the step's constants */
        const EVPFaceConst *f   = fr + 2 * i;
        const PetscReal     obu = 0.25 * (x0[i - 1].v + x0[i].v + xn[i - 1].v + xn[i].v); /* OtherNodes' order */
        const PetscReal     obv = 0.25 * (xs_[i].u + xs_[i + 1].u + x0[i].u + x0[i + 1].u);
        const PetscReal     Fu  = (sxx0[i] - sxx0[i - 1]) * k.rdx + (sxyn[i] - sxy0[i]) * k.rdy;
        const PetscReal     Fv  = (syy0[i] - syym[i]) * k.rdy + (sxy0[i + 1] - sxy0[i]) * k.rdx;
        const PetscReal     xu = x0[i].u, xv = x0[i].v;
        if (e.adaptive) { /* the faces' cells' alpha as EVPFaceDiagonal() takes them: U (i-1, j), (i, j); V (i, j-1), (i, j) */
          const PetscReal au = PetscMax(PetscMax(k.amin, al0[i - 1]), al0[i]), av = PetscMax(PetscMax(k.amin, alm[i]), al0[i]);
          out[i].u  = EVPFaceVelocity(&k, xu, obu, Fu, f, 0, au, &e);
          alpha_max = PetscMax(alpha_max, e.alpha), beta_max = PetscMax(beta_max, e.beta);
          out[i].v  = EVPFaceVelocity(&k, xv, obv, Fv, f + 1, 1, av, &e);
          alpha_max = PetscMax(alpha_max, e.alpha), beta_max = PetscMax(beta_max, e.beta);
        } else {
          out[i].u = EVPFaceVelocity(&k, xu, obu, Fu, f, 0, 0.0, &e);
          out[i].v = EVPFaceVelocity(&k, xv, obv, Fv, f + 1, 1, 0.0, &e);
        }
        continue;
      }
      EVPNode(m, c, x, u, W, Aw, T, sxx, syy, sxy, i, j, &e, &alpha_max, &beta_max);
    }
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
