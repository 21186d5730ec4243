/* The pointwise pieces of the momentum equation on the C-grid, shared by the residual, the matrices and the dual update:
 * the patch index, the corner shear rates with the wall and coast rules, the velocities and fields at a face, the drag
 * coefficients and mass of a face, and a cell's rheology. */
#ifndef ICEPIC_MOMENTUM_STENCIL_H
#define ICEPIC_MOMENTUM_STENCIL_H

#include "../momentum.h"

/* Index of the work arrays: cells and corners of the patch [wxs, wxs+wxm) x [wys, wys+wym). */
#define WIDX(m, i, j) (((j) - (m)->patch.wys) * (m)->patch.wxm + ((i) - (m)->patch.wxs))

/* The cells whose stresses the owned faces of info need: the owned cells and one ring of ghosts, within the grid. */
typedef struct {
  PetscInt xs, xe, ys, ye;
} PatchRange;
static inline PatchRange PatchCells(const DMDALocalInfo *info, Grid g)
{
  PatchRange r = {PetscMax(info->xs - 1, 0), PetscMin(info->xs + info->xm + 1, g->nx), PetscMax(info->ys - 1, 0),
                  PetscMin(info->ys + info->ym + 1, g->ny)};
  return r;
}

/* The boundary rules, written once: the value forms below (CornerShear(), TangentValue()) and the matrix coefficients
 * (jacobian.c) both read them. At an open side the ghost face beyond it copies the inside one (free slip, zero
 * gradient); at a wall, or at a coast (a face inside the land), it is the mirror image of the sea side's (no slip). */

/* What the rules make of the face of component comp (0: U, 1: V) at node (i, j): a sea face; shut (an unused slot of the
 * staggered array, a coast, or a closed wall: no flow through it); or on an open side, low or high along its normal. */
typedef enum { FACE_SEA, FACE_SHUT, FACE_OPEN_LOW, FACE_OPEN_HIGH } FaceKind;
static inline FaceKind FaceKindOf(Grid g, PetscInt i, PetscInt j, PetscInt comp)
{
  const PetscInt k = comp ? j : i, kn = comp ? g->ny : g->nx;
  if ((comp ? i >= g->nx : j >= g->ny) || (comp ? GridVFaceLand(g, i, j) : GridUFaceLand(g, i, j))) return FACE_SHUT;
  if (k == 0) return g->side[comp ? SIDE_SOUTH : SIDE_WEST] ? FACE_OPEN_LOW : FACE_SHUT;
  if (k == kn) return g->side[comp ? SIDE_NORTH : SIDE_EAST] ? FACE_OPEN_HIGH : FACE_SHUT;
  return FACE_SEA;
}

/* The row a face that is not sea takes in place of the momentum equation: a shut face its own value (no flow), a face on
 * an open side its value less the next one inwards (zero gradient across the side). Returns its terms, coefficient
 * cf[k] on face (ci[k], cj[k]) of the same component; 0 for a sea face. The residual sums them (FaceResidual()), the
 * matrix takes them as its row (PicardRow()): one rule for both. */
static inline PetscInt BoundaryRow(Grid g, PetscInt i, PetscInt j, PetscInt comp, PetscInt ci[2], PetscInt cj[2], PetscReal cf[2])
{
  const PetscInt ni = 1 - comp, nj = comp;
  FaceKind       kind = FaceKindOf(g, i, j, comp);

  if (kind == FACE_SEA) return 0;
  ci[0] = i, cj[0] = j, cf[0] = 1.0;
  if (kind == FACE_SHUT) return 1;
  ci[1] = kind == FACE_OPEN_LOW ? i + ni : i - ni;
  cj[1] = kind == FACE_OPEN_LOW ? j + nj : j - nj;
  cf[1] = -1.0;
  return 2;
}

/* The jump of component comp across corner (i, j) along its faces' tangent (U in y, V in x), as terms w[k] x[face k]
 * of the faces (i[k], j[k]): none at an open side, twice the sea face at a wall or a coast, the difference inside. */
typedef struct {
  PetscInt  n, i[2], j[2];
  PetscReal w[2];
} CornerJump;
static inline CornerJump CornerJumpOf(Grid g, PetscInt i, PetscInt j, PetscInt comp)
{
  const PetscInt k = comp ? i : j, kn = comp ? g->nx : g->ny;
  CornerJump     J = {0, {0, 0}, {0, 0}, {0, 0}};
#define INLAND(a) (comp ? GridVFaceInLand(g, (a), j) : GridUFaceInLand(g, i, (a)))
#define TERM(a, v) (J.i[J.n] = comp ? (a) : i, J.j[J.n] = comp ? j : (a), J.w[J.n++] = (v))
  if (k == 0) {
    if (!g->side[comp ? SIDE_WEST : SIDE_SOUTH]) TERM(0, 2.0);
  } else if (k == kn) {
    if (!g->side[comp ? SIDE_EAST : SIDE_NORTH]) TERM(kn - 1, -2.0);
  } else if (g->land && INLAND(k - 1)) {
    if (!INLAND(k)) TERM(k, 2.0);
  } else if (g->land && INLAND(k)) {
    TERM(k - 1, -2.0);
  } else {
    TERM(k, 1.0);
    TERM(k - 1, -1.0);
  }
#undef TERM
#undef INLAND
  return J;
}
static inline PetscReal CornerJumpValue(FaceField **x, const CornerJump *J, PetscInt comp)
{
#define X(k) (comp ? x[J->j[k]][J->i[k]].v : x[J->j[k]][J->i[k]].u)
  if (J->n == 0) return 0.0;
  if (J->n == 1) return J->w[0] * X(0);
  return J->w[0] * X(0) + J->w[1] * X(1);
#undef X
}

/* Shear strain rate at corner (i, j). */
static inline PetscReal CornerShear(FaceField **x, PetscInt i, PetscInt j, Grid g)
{
  CornerJump Ju = CornerJumpOf(g, i, j, 0), Jv = CornerJumpOf(g, i, j, 1);
  return 0.5 * (CornerJumpValue(x, &Ju, 0) * g->rdy + CornerJumpValue(x, &Jv, 1) * g->rdx);
}

/* The shear rate at the corners of the cells [cxs, cxe) x [cys, cye), into the patch array exy: each corner once,
 * where its 4 cells would each compute it again. */
static inline void CornerShearRates(Momentum m, FaceField **x, PetscInt cxs, PetscInt cxe, PetscInt cys, PetscInt cye,
                                    PetscReal *exy)
{
  const PetscReal      rdx = m->grid->rdx, rdy = m->grid->rdy; /* copies: the stores into exy could alias the solver's */
  const PetscInt       wxs = m->patch.wxs, wys = m->patch.wys, wxm = m->patch.wxm;
  const unsigned char *plain = m->patch.plain;
  Grid                 g     = m->grid;

  for (PetscInt j = cys; j <= cye; j++)
    for (PetscInt i = cxs; i <= cxe; i++) {
      const PetscInt k = (j - wys) * wxm + (i - wxs);
      exy[k]           = plain[k] /* CornerShear() of CornerJumpOf()'s plain case, as it sums */
                             ? 0.5 * ((x[j][i].u - x[j - 1][i].u) * rdy + (x[j][i].v - x[j][i - 1].v) * rdx)
                             : CornerShear(x, i, j, g);
    }
}

/* The cells inside the domain that touch corner (i, j): up to four, in a fixed order. */
static inline PetscInt CornerCells(Grid g, PetscInt i, PetscInt j, PetscInt ci[4], PetscInt cj[4])
{
  PetscInt n = 0;
  for (PetscInt q = 0; q < 4; q++) {
    PetscInt a = i - 1 + (q & 1), b = j - 1 + (q >> 1);
    if (a < 0 || a >= g->nx || b < 0 || b >= g->ny) continue;
    ci[n]   = a;
    cj[n++] = b;
  }
  return n;
}

/* The corners [*i0, *i1) of the owned corners [xs, xe) of row j that have four cells (the others are on the grid's
 * edge), so that a loop can take those apart from the general CornerCells() list. */
static inline void CornerRowInner(Grid g, PetscInt j, PetscInt xs, PetscInt xe, PetscInt *i0, PetscInt *i1)
{
  const PetscBool inner = (PetscBool)(j > 0 && j < g->ny);
  *i0                   = inner ? PetscMax(xs, 1) : xe;
  *i1                   = inner ? PetscMax(PetscMin(xe, g->nx), *i0) : xe;
}

/* The mean of a cell quantity over the four cells of a corner inside the grid, at patch index q (WIDX(): cells and
 * corners share it), in CornerCells()' order and sum. */
static inline PetscReal CornerMean4(const PetscReal *cell, PetscInt q, PetscInt wxm)
{
  PetscReal s = cell[q - wxm - 1]; /* cells (i-1, j-1), (i, j-1), (i-1, j), (i, j) */
  s += cell[q - wxm];
  s += cell[q - 1];
  s += cell[q];
  return s / 4;
}

/* The mean of a cell quantity over the cells that touch corner (i, j), 0 where none does: the viscosity of the
 * corner's shear stress. The patch index (WIDX()) comes as copies, which stay in registers across a loop's stores. */
static inline PetscReal CornerMeanAt(Grid g, PetscInt wxs, PetscInt wys, PetscInt wxm, const PetscReal *cell, PetscInt i,
                                     PetscInt j)
{
#define CW(i, j) (((j)-wys) * wxm + ((i)-wxs))
  PetscReal s = 0;
  if (i > 0 && i < g->nx && j > 0 && j < g->ny) return CornerMean4(cell, CW(i, j), wxm);
  PetscInt ci[4], cj[4], n = CornerCells(g, i, j, ci, cj);
  for (PetscInt q = 0; q < n; q++) s += cell[CW(ci[q], cj[q])];
  return n ? s / n : 0.0;
#undef CW
}

/* CornerMeanAt() at each owned corner. */
static inline void CornerMean(Momentum m, const DMDALocalInfo *info, const PetscReal *cell, PetscReal *corner)
{
  Grid           g  = m->grid;
  const PetscInt nx = g->nx, ny = g->ny, wxs = m->patch.wxs, wys = m->patch.wys, wxm = m->patch.wxm;

  for (PetscInt j = info->ys; j < PetscMin(info->ys + info->ym + 1, ny + 1); j++)
    for (PetscInt i = info->xs; i < PetscMin(info->xs + info->xm + 1, nx + 1); i++)
      corner[(j - wys) * wxm + (i - wxs)] = CornerMeanAt(g, wxs, wys, wxm, cell, i, j);
}

/* The face of component comp one step (s = +1 or -1) along its tangent from node (i, j), by the boundary rules: beyond
 * the domain or inside land, the ghost, read as sign times the face (i, j) it copies or mirrors. */
typedef struct {
  PetscInt  i, j;
  PetscReal sign;
} FaceRef;
static inline FaceRef TangentFace(Grid g, PetscInt i, PetscInt j, PetscInt comp, PetscInt s)
{
  const PetscInt a = (comp ? i : j) + s, an = comp ? g->nx : g->ny;
  FaceRef        r = {comp ? a : i, comp ? j : a, 1.0};
  if (a < 0) {
    r.i = comp ? 0 : i, r.j = comp ? j : 0;
    r.sign = g->side[comp ? SIDE_WEST : SIDE_SOUTH] ? 1.0 : -1.0;
  } else if (a >= an) {
    r.i = comp ? an - 1 : i, r.j = comp ? j : an - 1;
    r.sign = g->side[comp ? SIDE_EAST : SIDE_NORTH] ? 1.0 : -1.0;
  } else if (g->land && (comp ? GridVFaceInLand(g, a, j) : GridUFaceInLand(g, i, a))) {
    r.i = i, r.j = j, r.sign = -1.0;
  }
  return r;
}

/* The difference of component comp across node (i, j) along its tangent, ghosts included: x(+1) - x(-1). */
static inline PetscReal TangentJump(FaceField **x, Grid g, PetscInt i, PetscInt j, PetscInt comp)
{
  FaceRef p = TangentFace(g, i, j, comp, 1), q = TangentFace(g, i, j, comp, -1);
  return p.sign * (comp ? x[p.j][p.i].v : x[p.j][p.i].u) - q.sign * (comp ? x[q.j][q.i].v : x[q.j][q.i].u);
}

/* The four faces of the other component about the face of component comp (0: U, 1: V) at node (i, j), as node offsets,
 * in the order every mean of them and every matrix row of them (jacobian.c) sums them. */
static const PetscInt   OtherNodes[2][4][2] = {{{-1, 0}, {0, 0}, {-1, 1}, {0, 1}}, {{0, -1}, {1, -1}, {0, 0}, {1, 0}}};
static inline PetscReal OtherMean(const FaceField **F, PetscInt i, PetscInt j, PetscInt comp)
{
  PetscReal s;
  for (PetscInt q = 0; q < 4; q++) { /* from the first term, not from 0 (which would turn a sum of -0s into +0) */
    const FaceField *o = &F[j + OtherNodes[comp][q][1]][i + OtherNodes[comp][q][0]];
    s                  = q ? s + (comp ? o->u : o->v) : (comp ? o->u : o->v);
  }
  return 0.25 * s;
}

/* A face field (the water velocity of the tide model or a prescribed field, or a wind field) at the
 * x-face (i, j), with its other component averaged from the four faces around; without a field,
 * the uniform value (u0, v0). FieldAtV is the same at the y-face (i, j). */
typedef void (*FieldAtFn)(const FaceField **, PetscReal, PetscReal, PetscInt, PetscInt, PetscReal *, PetscReal *);
static inline void FieldAtU(const FaceField **F, PetscReal u0, PetscReal v0, PetscInt i, PetscInt j, PetscReal *u, PetscReal *v)
{
  if (!F) {
    *u = u0, *v = v0;
    return;
  }
  *u = F[j][i].u;
  *v = OtherMean(F, i, j, 0);
}
static inline void FieldAtV(const FaceField **F, PetscReal u0, PetscReal v0, PetscInt i, PetscInt j, PetscReal *u, PetscReal *v)
{
  if (!F) {
    *u = u0, *v = v0;
    return;
  }
  *u = OtherMean(F, i, j, 1);
  *v = F[j][i].v;
}

/* Component comp (0: u, 1: v) of node (i, j). */
static inline PetscReal FaceComp(FaceField **x, PetscInt i, PetscInt j, PetscInt comp)
{
  return comp ? x[j][i].v : x[j][i].u;
}

/* The other component at the face of component comp of node (i, j): the mean of the four faces about it. */
static inline PetscReal FaceOther(FaceField **x, PetscInt i, PetscInt j, PetscInt comp)
{
  return OtherMean((const FaceField **)x, i, j, comp);
}

/* A face field at the face of component comp of node (i, j) (FieldAtU, FieldAtV). */
static inline void FieldAt(PetscInt comp, const FaceField **F, PetscReal u0, PetscReal v0, PetscInt i, PetscInt j, PetscReal *u,
                           PetscReal *v)
{
  /* a branch, not a call through a pointer, so that both inline into the residual's face loop */
  if (comp)
    FieldAtV(F, u0, v0, i, j, u, v);
  else
    FieldAtU(F, u0, v0, i, j, u, v);
}

/* The drag coefficients rho C of the air and the water at a face between cells of concentrations
 * Na and Nb: as in Eq. 1, or scaled by the face's concentration (the CICE convention, with
 * -air_drag_concentration and -water_drag_concentration). */
static inline void FaceDrag(Momentum m, PetscReal Na, PetscReal Nb, PetscReal *rCa, PetscReal *rCw)
{
  const ForcingTerms *fo = m->fterms;
  PetscReal           A  = 0.5 * (Na + Nb);
  *rCa                   = fo->rho_a * fo->Ca * (fo->air_scaled ? A : 1.0);
  *rCw                   = fo->rho_w * fo->Cw * (fo->water_scaled ? A : 1.0);
}

/* What a cell's rheology reads besides the fields, for a loop to copy once: the patch's index (WIDX()), the spacings and
 * the rheology. A local copy stays in registers across the loop's stores, which could otherwise alias the solver's. */
typedef struct {
  PetscInt  wxs, wys, wxm;
  PetscReal rdx, rdy; /* 1/dx, 1/dy */
  Rheology  rh;
} CellConsts;
static inline CellConsts CellConstsOf(Momentum m)
{
  CellConsts k = {m->patch.wxs, m->patch.wys, m->patch.wxm, m->grid->rdx, m->grid->rdy, *m->rheo};
  return k;
}

/* Strain rates, viscosities (Eqs. 3-4) and mean thickness of cell (i, j) at the iterate x, whose corner shear rates
 * are exy (CornerShearRates()). */
static inline void CellRheologyK(const CellConsts *k, const CellField **c, FaceField **x, const PetscReal *exy, PetscInt i,
                                 PetscInt j, PetscReal *exx, PetscReal *eyy, PetscReal *zeta, PetscReal *eta, PetscReal *Ps,
                                 PetscReal *h)
{
  PetscReal s2 = 0;
  *h           = c[j][i].M * k->rh.rrho_i;
  *exx         = (x[j][i + 1].u - x[j][i].u) * k->rdx;
  *eyy         = (x[j + 1][i].v - x[j][i].v) * k->rdy;
  if (*h <= 0.0) {
    *zeta = *eta = *Ps = 0.0;
    return;
  }
  for (PetscInt q = 0; q < 4; q++) {
    PetscReal e = exy[(j + (q >> 1) - k->wys) * k->wxm + (i + (q & 1) - k->wxs)];
    s2 += 0.25 * e * e;
  }
  RheologyViscosity(&k->rh, c[j][i].P, *exx, *eyy, s2, zeta, eta, Ps);
}
static inline void CellRheology(Momentum m, const CellField **c, FaceField **x, const PetscReal *exy, PetscInt i, PetscInt j,
                                PetscReal *exx, PetscReal *eyy, PetscReal *zeta, PetscReal *eta, PetscReal *Ps, PetscReal *h)
{
  const CellConsts k = CellConstsOf(m);
  CellRheologyK(&k, c, x, exy, i, j, exx, eyy, zeta, eta, Ps, h);
}

/* The snow's mass per area of cell (i, j): the field the particles carry, or the uniform load on the ice there. */
static inline PetscReal CellSnowMass(Momentum m, const CellField **c, PetscInt i, PetscInt j)
{
  return m->snow ? m->opt.snow_density * m->snow[j][i] : m->opt.snow_load * c[j][i].N;
}

/* Mass per area at a face between cells (ai, aj) and (i, j): the ice, plus the snow it carries, floored at
 * -momentum_mass_min so that open water is a light skin in free drift. */
static inline PetscReal FaceMass(Momentum m, const CellField **c, PetscInt ai, PetscInt aj, PetscInt i, PetscInt j)
{
  const PetscReal snow =
      m->snow ? m->opt.snow_density * (m->snow[aj][ai] + m->snow[j][i]) : m->opt.snow_load * (c[aj][ai].N + c[j][i].N);
  return PetscMax(0.5 * (c[aj][ai].M + c[j][i].M + snow), m->opt.mass_min);
}

/* aEVP's alpha = beta in a cell (Kimmritz, Danilov and Losch 2016): max(ctilde pi sqrt(c gamma), alpha_min) with
 * gamma = zeta h dt / (A M), the iteration's stability bound for the cell's 2-D viscosity zeta h, its area A and its
 * mass per area M (with its snow, floored as at a face). */
static inline PetscReal AEVPCellAlpha(Momentum m, const CellField **c, PetscInt i, PetscInt j, PetscReal zetah)
{
  const PetscReal M     = PetscMax(c[j][i].M + CellSnowMass(m, c, i, j), m->opt.mass_min);
  const PetscReal gamma = zetah * m->evp.dt / (m->grid->dx * m->grid->dy * M);
  return PetscMax(m->opt.aevp_ctilde * PETSC_PI * PetscSqrtReal(m->opt.aevp_c * gamma), m->opt.aevp_alpha_min);
}

/* The strain rates a cell's Delta depends on: exx, eyy and the shear at its corners
 * (i, j), (i+1, j), (i, j+1), (i+1, j+1). */
static inline void CellStrain(Momentum m, FaceField **x, const PetscReal *exy, PetscInt i, PetscInt j, PetscReal e[6])
{
  e[0] = (x[j][i + 1].u - x[j][i].u) * m->grid->rdx;
  e[1] = (x[j + 1][i].v - x[j][i].v) * m->grid->rdy;
  for (PetscInt q = 0; q < 4; q++) e[2 + q] = exy[WIDX(m, i + (q & 1), j + (q >> 1))];
}

#endif
