/* The Picard, Newton and primal-dual matrices (the TS IJacobian), a node's u and v rows at a time. */
#include "momentum_impl.h"

/* Coefficients of the corner shear rate exy(i, j) = sum cf[k] x[col[k]], from the rules CornerShear() reads. */
static PetscInt CornerShearCoeffs(Grid g, PetscInt i, PetscInt j, MatStencil col[], PetscReal cf[])
{
  PetscInt n = 0;
  for (PetscInt comp = 0; comp < 2; comp++) {
    CornerJump      J  = CornerJumpOf(g, i, j, comp);
    const PetscReal ds = comp ? g->dx : g->dy;
    for (PetscInt k = 0; k < J.n; k++, n++) {
      col[n].i = J.i[k], col[n].j = J.j[k], col[n].k = 0, col[n].c = comp;
      cf[n] = 0.5 * J.w[k] / ds;
    }
  }
  return n;
}

/* Add v times the face one step s along the tangent of component comp from node (i, j), ghosts included. */
static inline void RowAddTangent(RowBuilder *rb, Grid g, PetscInt i, PetscInt j, PetscInt comp, PetscInt s, PetscReal v)
{
  FaceRef r = TangentFace(g, i, j, comp, s);
  RowAdd(rb, r.i, r.j, comp, r.sign * v);
}

/* The Picard linearisation of the residual: viscosities and drag magnitudes frozen at the iterate.
 * It is the exact Jacobian where the ice is viscous and the drag linear, and the default
 * preconditioning matrix (with -snes_mf_operator, the operator is the true Jacobian's action). */
#define NZETA 20 /* unknowns a cell's viscosity depends on: 4 normal-rate terms, 4 corners x 4 */
typedef struct {
  PetscInt  n;
  PetscInt  off[NZETA]; /* each unknown's place in a row box centred on the cell's node (RowAdd()): within 1 node */
  uint32_t  blocks;     /* the box nodes those unknowns touch, bit 5 (dj + 2) + di + 2 */
  PetscReal d[NZETA];   /* d Delta / d unknown */
  PetscReal dz, dp;     /* d zeta / d Delta, and d(Ps/2) / d Delta of the replacement pressure (0 without it) */
  PetscReal axx, ayy;   /* h [(1 + 1/e^2) exx + (1 - 1/e^2) eyy] and its y twin: d(S)/d(zeta) */
  PetscReal lg[4];      /* the shear rate at the cell's corners that multiplies d zeta in the corner stresses */
  PetscReal h;
} CellDZeta;

/* The derivative of zeta (Eq. 3) of cell (i, j) with respect to the velocities it depends on.
 * In Newton's matrix d zeta multiplies the strain rates (the flow direction times Delta); with a
 * dual variable (dual != NULL, the direction divided by floored Delta) that factor is Delta times the dual. */
static void CellZetaDerivative(Momentum m, const CellField **c, FaceField **x, const PetscReal *exyc, PetscInt i, PetscInt j,
                               const PetscReal *dual, CellDZeta *z)
{
  Grid            g  = m->grid;
  const Rheology *r  = m->rheo;
  PetscReal       e2 = r->ecc * r->ecc, exx, eyy, zeta, eta, Ps, h, exy[4], s2 = 0, gxx, gyy, D, P = c[j][i].P;
  MatStencil      col[4];
  PetscReal       cf[4];

  z->n      = 0;
  z->blocks = 0;
  CellRheology(m, c, x, exyc, i, j, &exx, &eyy, &zeta, &eta, &Ps, &h);
  z->h = h;
  if (h <= 0 && !m->patch.pattern) return;
  for (PetscInt q = 0; q < 4; q++) {
    exy[q] = exyc[WIDX(m, i + (q & 1), j + (q >> 1))];
    s2 += 0.25 * exy[q] * exy[q];
  }
  D = RheologyDelta(r, exx, eyy, s2);
  {
    PetscReal Df = RheologyDeltaFloor(r, D), lxx = dual ? Df * dual[0] : exx, lyy = dual ? Df * dual[1] : eyy;
    z->axx = h * ((1 + 1 / e2) * lxx + (1 - 1 / e2) * lyy);
    z->ayy = h * ((1 + 1 / e2) * lyy + (1 - 1 / e2) * lxx);
    for (PetscInt q = 0; q < 4; q++) z->lg[q] = dual ? Df * dual[2 + q] : exy[q];
  }
  if (m->patch.pattern) D = 1.0;             /* every entry a cell could ever give */
  if (RheologyDeltaFloorHolds(r, D)) return; /* the floor holds Delta: zeta does not move */
  if (D == 0.0) return;                      /* the smooth floor is flat at rest */
  /* from here D is the floored rate, by which RheologyDeltaGradient() is divided (rheology.h) */
  D     = RheologyDeltaFloor(r, D);
  z->dz = RheologyZetaDerivative(r, P, D);
  z->dp = RheologyStressPressureDerivative(r, zeta, D, z->dz);
  if (z->dz == 0.0 && z->dp == 0.0 && !m->patch.pattern) return;
  /* dD = [gxx dexx + gyy deyy + sum_q exy_q dexy_q / e^2] / D (rheology.h); an unknown that several terms share
   * (the corners share their faces) gets one entry, so that each row that adds the cell's derivative adds it once */
  {
    signed char place[ROW_BOX];
    memset(place, -1, sizeof(place));
#define ZADD(ii, jj, cc, v)                                                                                                      \
  do {                                                                                                                           \
    PetscInt o_ = 2 * (5 * ((jj)-j + 2) + (ii)-i + 2) + (cc);                                                                    \
    if (place[o_] < 0) {                                                                                                         \
      place[o_] = (signed char)z->n, z->off[z->n] = o_, z->d[z->n++] = 0;                                                        \
      z->blocks |= (uint32_t)1 << (o_ >> 1);                                                                                     \
    }                                                                                                                            \
    z->d[place[o_]] += (v) / D;                                                                                                  \
  } while (0)
    RheologyDeltaGradient(r, exx, eyy, &gxx, &gyy);
    ZADD(i + 1, j, 0, gxx / g->dx);
    ZADD(i, j, 0, -gxx / g->dx);
    ZADD(i, j + 1, 1, gyy / g->dy);
    ZADD(i, j, 1, -gyy / g->dy);
    for (PetscInt q = 0; q < 4; q++) {
      PetscInt n = CornerShearCoeffs(g, i + (q & 1), j + (q >> 1), col, cf);
      for (PetscInt k = 0; k < n; k++) ZADD(col[k].i, col[k].j, col[k].c, exy[q] * cf[k] / e2);
    }
  }
#undef ZADD
}

/* The terms the Picard matrix leaves out: the derivatives of the viscosities and of the drag and
 * advection magnitudes. Added to its rows, they make it the Newton Jacobian (-momentum_jacobian newton).
 * z holds each patch cell's viscosity derivative (CellZetaDerivative()); the rows are interior faces. */
typedef struct {
  const CellDZeta  *z;
  FaceField       **x;
  const CellField **c;
  const FaceField **W, **Aw; /* prescribed current and wind, or NULL */
} NewtonTerms;

/* Adds (fz d zeta + fp d(Ps/2)) of cell (ci, cj) to the row. The cell's unknowns lie within 1 node
 * of its own, so for a cell within 1 node of the row's they stay in the row's box, shifted by s
 * nodes from the cell's. */
static inline void RowAddDZeta(RowBuilder *rb, const CellDZeta *z, PetscInt ci, PetscInt cj, PetscReal fz, PetscReal fp)
{
  PetscInt  s = 5 * (cj - rb->j) + (ci - rb->i);
  PetscReal f = fz * z->dz + fp * z->dp;
  if (PetscAbsInt(ci - rb->i) > 1 || PetscAbsInt(cj - rb->j) > 1) {
    rb->out = PETSC_TRUE;
    return;
  }
  rb->blocks |= s >= 0 ? z->blocks << s : z->blocks >> -s;
  for (PetscInt q = 0; q < z->n; q++) rb->val[z->off[q] + 2 * s] += f * z->d[q];
}
#define ADDZ(ci, cj, fz, fp) RowAddDZeta(rb, &z[WIDX(m, ci, cj)], ci, cj, fz, fp)

/* The Newton terms of the row of component comp (0: u, 1: v) at the interior face of node (i, j).
 * One form serves both rows: the face's normal n is x for u and y for v, and the other component
 * sits at the 4 nodes OtherNodes[comp] about the face (stencil.h), listed in the order the rows sum them. */

static void NewtonRow(Momentum m, const NewtonTerms *nt, PetscInt comp, PetscInt i, PetscInt j, RowBuilder *rb)
{
  Grid                g  = m->grid;
  const ForcingTerms *fo = m->fterms;
  const PetscInt      ni = 1 - comp, nj = comp, oc = 1 - comp;              /* the normal, and the other component */
  const PetscReal     dn = comp ? g->dy : g->dx, ds = comp ? g->dx : g->dy; /* spacing along and across n */
  const PetscReal     e2 = m->rheo->ecc * m->rheo->ecc;
  const CellDZeta    *z = nt->z, *za = &z[WIDX(m, i, j)], *zb = &z[WIDX(m, i - ni, j - nj)];
  FaceField         **x  = nt->x;
  const CellField   **c  = nt->c;
  FieldAtFn           at = comp ? FieldAtV : FieldAtU;
  PetscReal           M = FaceMass(m, c, i - ni, j - nj, i, j), self = comp ? x[j][i].v : x[j][i].u, cross = 0;
  PetscReal           other = OtherMean((const FaceField **)x, i, j, comp);
  PetscReal           rCaf, rCwf, r[2], rr;

  FaceDrag(m, c[j - nj][i - ni].N, c[j][i].N, &rCaf, &rCwf);
  /* the normal stress of the cells on either side of the face */
  ADDZ(i, j, -(comp ? za->ayy : za->axx) / dn, za->h / dn);
  ADDZ(i - ni, j - nj, (comp ? zb->ayy : zb->axx) / dn, -zb->h / dn);
  for (PetscInt side = 0; side < 2; side++) { /* the shear at the face's corners: (i, j) + t with -1/ds, (i, j) with +1/ds */
    PetscInt  ki = i + (1 - side) * comp, kj = j + (1 - side) * (1 - comp), ci[4], cj[4], n = CornerCells(g, ki, kj, ci, cj);
    PetscReal sgn = side ? 1.0 / ds : -1.0 / ds;
    for (PetscInt t = 0; t < n; t++) {
      const CellDZeta *zt = &z[WIDX(m, ci[t], cj[t])];
      ADDZ(ci[t], cj[t], sgn * 2 * zt->lg[(ki - ci[t]) + 2 * (kj - cj[t])] * zt->h / (n * e2), 0.0);
    }
  }
  /* the drag magnitudes, of the water and (-wind_relative) of the wind: d(|r| r)/dr = |r| I + r r^T / |r|,
   * the first term is in the Picard matrix */
  for (PetscInt k = 0; k < (fo->wind_relative ? 2 : 1); k++) {
    at(k ? nt->Aw : nt->W, k ? fo->ua : fo->uw, k ? fo->va : fo->vw, i, j, &r[0], &r[1]);
    r[comp] -= self, r[oc] -= other, rr = PetscSqrtReal(r[0] * r[0] + r[1] * r[1]);
    if (rr > 0 || m->patch.pattern) {
      PetscReal q = rr > 0 ? (k ? rCaf : rCwf) / rr : 0.0;
      RowAdd(rb, i, j, comp, q * r[comp] * r[comp]);
      cross += q * r[0] * r[1];
    }
  }
  if (m->opt.advection) {
    PetscReal up = comp ? x[j + 1][i].v : x[j][i + 1].u, um = comp ? x[j - 1][i].v : x[j][i - 1].u;
    RowAdd(rb, i, j, comp, M * (up - um) / (2 * dn));
    cross += M * TangentJump(x, g, i, j, comp) / (2 * ds);
  }
  if (cross != 0.0 || m->patch.pattern)
    for (PetscInt q = 0; q < 4; q++) RowAdd(rb, i + OtherNodes[comp][q][0], j + OtherNodes[comp][q][1], oc, 0.25 * cross);
}
#undef ADDZ

/* The row of component comp (0: U at the x-face, 1: V at the y-face) of node (i, j): the Picard matrix (viscosities
 * and drag magnitudes frozen), and with nt Newton's terms too. zh and eh are each cell's zeta h and eta h, ehc the corner
 * means of eta h. One form for both components, as in FaceResidual(): n is the face's normal, t its tangent. The
 * terms go in in the same order for both, so that each column sums its parts in the same order. */
static void PicardRow(Momentum m, const CellField **c, FaceField **x, const FaceField **W, const FaceField **Aw,
                      const PetscReal *zh, const PetscReal *eh, const PetscReal *ehc, PetscReal shift, const NewtonTerms *nt,
                      PetscInt comp, PetscInt i, PetscInt j, RowBuilder *rb)
{
  Grid                g  = m->grid;
  const ForcingTerms *fo = m->fterms;
  const PetscInt      ni = 1 - comp, nj = comp, ti = comp, tj = 1 - comp, oc = 1 - comp;
  const PetscReal     dn = comp ? g->dy : g->dx, dt = comp ? g->dx : g->dy, dxdy = g->dx * g->dy;
  MatStencil          ccol[4];
  PetscReal           ccf[4];

  RowBegin(rb, i, j);
  {
    PetscInt bi[2], bj[2], nb = BoundaryRow(g, i, j, comp, bi, bj, ccf); /* the rows of FaceResidual()'s boundary rules */
    for (PetscInt k = 0; k < nb; k++) RowAdd(rb, bi[k], bj[k], comp, ccf[k]);
    if (nb) return;
  }
  {
    PetscInt  ai = i - ni, aj = j - nj, nc;
    PetscReal M  = FaceMass(m, c, ai, aj, i, j), rCaf, rCwf, ua, va, uw, vw;
    PetscReal xc = FaceComp(x, i, j, comp), ob = FaceOther(x, i, j, comp), ux = comp ? ob : xc, vy = comp ? xc : ob;
    PetscReal d, a, b, a1, b1, fc = (comp ? 0.25 : -0.25) * M * fo->f;
    if (comp == m->expl.comp && !m->patch.pattern) { /* a split half step's explicit row: M xdot + its start's -forces */
      RowAdd(rb, i, j, comp, M * shift);
      return;
    }
    FaceDrag(m, c[aj][ai].N, c[j][i].N, &rCaf, &rCwf);
    FieldAt(comp, Aw, fo->ua, fo->va, i, j, &ua, &va);
    FieldAt(comp, W, fo->uw, fo->vw, i, j, &uw, &vw);
    d = (m->mms && m->mms->S ? 0.0 : M * shift) + rCwf * PetscSqrtReal(PetscSqr(uw - ux) + PetscSqr(vw - vy));
    a = zh[WIDX(m, i, j)] + eh[WIDX(m, i, j)], b = zh[WIDX(m, i, j)] - eh[WIDX(m, i, j)];
    a1 = zh[WIDX(m, ai, aj)] + eh[WIDX(m, ai, aj)], b1 = zh[WIDX(m, ai, aj)] - eh[WIDX(m, ai, aj)];
    if (fo->wind_relative) d += rCaf * PetscSqrtReal(PetscSqr(ua - ux) + PetscSqr(va - vy));
    RowAdd(rb, i, j, comp, d);
    if (m->opt.advection) { /* Picard: the advecting velocity frozen */
      RowAdd(rb, i + ni, j + nj, comp, M * xc / (2 * dn));
      RowAdd(rb, i - ni, j - nj, comp, -M * xc / (2 * dn));
      RowAddTangent(rb, g, i, j, comp, 1, M * ob / (2 * dt));
      RowAddTangent(rb, g, i, j, comp, -1, -M * ob / (2 * dt));
    }
    if (fo->coriolis) { /* at the four faces of the other component about this one */
      RowAdd(rb, ai, aj, oc, fc);
      RowAdd(rb, ai + ti, aj + tj, oc, fc);
      RowAdd(rb, i, j, oc, fc);
      RowAdd(rb, i + ti, j + tj, oc, fc);
    }
    /* -(S(s) - S(a))/dn, S = (zeta+eta) h e_nn + (zeta-eta) h e_tt */
    RowAdd(rb, i + ni, j + nj, comp, -a / (dn * dn));
    RowAdd(rb, i, j, comp, (a + a1) / (dn * dn));
    RowAdd(rb, ai, aj, comp, -a1 / (dn * dn));
    RowAdd(rb, i + ti, j + tj, oc, -b / dxdy);
    RowAdd(rb, i, j, oc, b / dxdy);
    RowAdd(rb, ai + ti, aj + tj, oc, b1 / dxdy);
    RowAdd(rb, ai, aj, oc, -b1 / dxdy);
    /* -(T(s + t) - T(s))/dt, T = 2 ehc exy at the corners */
    nc = CornerShearCoeffs(g, i + ti, j + tj, ccol, ccf);
    for (PetscInt q = 0; q < nc; q++)
      RowAdd(rb, ccol[q].i, ccol[q].j, ccol[q].c, -2.0 * ehc[WIDX(m, i + ti, j + tj)] * ccf[q] / dt);
    nc = CornerShearCoeffs(g, i, j, ccol, ccf);
    for (PetscInt q = 0; q < nc; q++) RowAdd(rb, ccol[q].i, ccol[q].j, ccol[q].c, 2.0 * ehc[WIDX(m, i, j)] * ccf[q] / dt);
    if (nt) NewtonRow(m, nt, comp, i, j, rb);
  }
}

PetscErrorCode MomentumFormIJacobianLocal(DMDALocalInfo *info, PetscReal t, FaceField **x, FaceField **xdot, PetscReal shift,
                                          Mat J, Mat P, void *ctx)
{
  Momentum          m   = (Momentum)ctx;
  Grid              g   = m->grid;
  const PatchRange  pr  = PatchCells(info, g);
  const PetscInt    cxs = pr.xs, cxe = pr.xe, cys = pr.ys, cye = pr.ye;
  const CellField **c;
  PetscReal *zh = MomentumWork(m, WORK_ZETA_HC), *eh = MomentumWork(m, WORK_ETA_HC), *ehc = MomentumWork(m, WORK_ETA_H_CORNER),
            *exy      = MomentumWork(m, WORK_SHEAR);
  const FaceField **W = NULL, **Aw = NULL;
  RowBuilder        ru, rv;
  NewtonTerms       nts, *nt = NULL;
  CellDZeta        *z     = NULL;
  PetscScalar      *a[2]  = {NULL, NULL}; /* BAIJ value arrays, written in place: owned columns, others */
  Mat               Pb[2] = {NULL, NULL}; /* and their matrices */

  PetscFunctionBeginUser;
  if (!m->patch.pattern) {
    if (m->opt.jacobian == JACOBIAN_PRIMALDUAL) { /* a stage's first Jacobian, or a step the line search did not take */
      if (!m->patch.dual_updated) MomentumDualReset(m, info, x);
      m->patch.dual_updated = PETSC_FALSE;
    }
    if (m->pcs.use_mf) { /* the kept factors stay, the matrix is not assembled: the differences take its place */
      PetscCall(MatAssemblyBegin(m->pcs.mf, MAT_FINAL_ASSEMBLY)); /* at the SNES's current iterate and residual */
      PetscCall(MatAssemblyEnd(m->pcs.mf, MAT_FINAL_ASSEMBLY));
      PetscFunctionReturn(0);
    }
  }
  PetscCall(DMDAVecGetArrayRead(g->dac, m->lcell, &c));
  if (m->lwater) PetscCall(DMDAVecGetArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecGetArrayRead(g->dau, m->lair, &Aw));
  CornerShearRates(m, x, cxs, cxe, cys, cye, exy);
  for (PetscInt j = cys; j < cye; j++)
    for (PetscInt i = cxs; i < cxe; i++) {
      PetscReal h, zeta, eta, Ps, exx, eyy; /* the stress pressure is a source here: frozen, as the viscosities */
      CellRheology(m, c, x, exy, i, j, &exx, &eyy, &zeta, &eta, &Ps, &h);
      zh[WIDX(m, i, j)] = zeta * h;
      eh[WIDX(m, i, j)] = eta * h;
    }
  CornerMean(m, info, eh, ehc); /* d(sigma_xy h)/d(exy) = 2 ehc */
  if (m->opt.jacobian == JACOBIAN_NEWTON || m->opt.jacobian == JACOBIAN_PRIMALDUAL) {
    if (!m->patch.dzeta) PetscCall(PetscMalloc1(m->patch.wxm * m->patch.wym, (CellDZeta **)&m->patch.dzeta));
    z = (CellDZeta *)m->patch.dzeta;
    for (PetscInt j = cys; j < cye; j++)
      for (PetscInt i = cxs; i < cxe; i++)
        CellZetaDerivative(m, c, x, exy, i, j, m->opt.jacobian == JACOBIAN_PRIMALDUAL ? &m->patch.dual[6 * WIDX(m, i, j)] : NULL,
                           &z[WIDX(m, i, j)]);
    nts.z = z, nts.x = x, nts.c = c, nts.W = W, nts.Aw = Aw;
    nt = &nts;
  }
  /* the matrix the operator was built with is written in place; another, such as one that an inner solver (FAS's
   * smoother) made itself from the DM, through MatSetValuesBlockedLocal() */
  if (m->patch.slot && P == m->patch.slot_mat) { /* every entry is written below */
    PetscCall(MomentumBAIJParts(P, Pb, NULL));
    for (PetscInt k = 0; k < 2; k++)
      if (Pb[k]) PetscCall(MatSeqBAIJGetArray(Pb[k], &a[k]));
  } else if (!m->patch.pattern)
    PetscCall(MatZeroEntries(P));
  for (PetscInt j = info->ys; j < info->ys + info->ym; j++)
    for (PetscInt i = info->xs; i < info->xs + info->xm; i++) {
      PicardRow(m, c, x, W, Aw, zh, eh, ehc, shift, nt, 0, i, j, &ru);
      PicardRow(m, c, x, W, Aw, zh, eh, ehc, shift, nt, 1, i, j, &rv);
      PetscCall(MomentumNodeInsert(m, &ru, &rv, P, a));
    }
  if (m->lwater) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lair, &Aw));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, m->lcell, &c));
  for (PetscInt k = 0; k < 2; k++) /* the assembly below marks the new values for the preconditioner */
    if (a[k]) PetscCall(MatSeqBAIJRestoreArray(Pb[k], &a[k]));
  PetscCall(MatAssemblyBegin(P, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(P, MAT_FINAL_ASSEMBLY));
  if (J != P) {
    PetscCall(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY));
  }
  PetscFunctionReturn(0);
}
