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

/* Shear strain rate at corner (i, j), with no slip at the walls (a mirrored ghost velocity). */
static inline PetscReal CornerShear(FaceField **x, PetscInt i, PetscInt j, Grid g)
{
  const PetscInt nx = g->nx, ny = g->ny;
  PetscReal      dudy, dvdx;
  /* at an open side the ghost velocity equals the inside one (free slip, zero gradient); at a wall
   * or a coast (a face inside the land) it is the mirror image of the sea side's (no slip) */
  if (j == 0)
    dudy = g->side[SIDE_SOUTH] ? 0.0 : 2.0 * x[0][i].u;
  else if (j == ny)
    dudy = g->side[SIDE_NORTH] ? 0.0 : -2.0 * x[ny - 1][i].u;
  else if (g->land && GridUFaceInLand(g, i, j - 1))
    dudy = GridUFaceInLand(g, i, j) ? 0.0 : 2.0 * x[j][i].u;
  else if (g->land && GridUFaceInLand(g, i, j))
    dudy = -2.0 * x[j - 1][i].u;
  else
    dudy = x[j][i].u - x[j - 1][i].u;
  if (i == 0)
    dvdx = g->side[SIDE_WEST] ? 0.0 : 2.0 * x[j][0].v;
  else if (i == nx)
    dvdx = g->side[SIDE_EAST] ? 0.0 : -2.0 * x[j][nx - 1].v;
  else if (g->land && GridVFaceInLand(g, i - 1, j))
    dvdx = GridVFaceInLand(g, i, j) ? 0.0 : 2.0 * x[j][i].v;
  else if (g->land && GridVFaceInLand(g, i, j))
    dvdx = -2.0 * x[j][i - 1].v;
  else
    dvdx = x[j][i].v - x[j][i - 1].v;
  return 0.5 * (dudy / g->dy + dvdx / g->dx);
}

/* The shear rate at the corners of the cells [cxs, cxe) x [cys, cye), into the patch array exy: each corner once,
 * where its 4 cells would each compute it again. */
static inline void CornerShearRates(Momentum m, FaceField **x, PetscInt cxs, PetscInt cxe, PetscInt cys, PetscInt cye,
                                    PetscReal *exy)
{
  for (PetscInt j = cys; j <= cye; j++)
    for (PetscInt i = cxs; i <= cxe; i++) exy[WIDX(m, i, j)] = CornerShear(x, i, j, m->grid);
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

/* The mean of a cell quantity over the cells that touch each owned corner, 0 where none does: the
 * viscosity of the corner's shear stress. */
static inline void CornerMean(Momentum m, const DMDALocalInfo *info, const PetscReal *cell, PetscReal *corner)
{
  Grid g = m->grid;

  for (PetscInt j = info->ys; j < PetscMin(info->ys + info->ym + 1, g->ny + 1); j++)
    for (PetscInt i = info->xs; i < PetscMin(info->xs + info->xm + 1, g->nx + 1); i++) {
      PetscReal s = 0;
      PetscInt  ci[4], cj[4], n = CornerCells(g, i, j, ci, cj);
      for (PetscInt q = 0; q < n; q++) s += cell[WIDX(m, ci[q], cj[q])];
      corner[WIDX(m, i, j)] = n ? s / n : 0.0;
    }
}

/* U at face (i, jj) and V at face (ii, j), with the ghosts of the boundary rules beyond the
 * domain or inside land: mirrored at walls and coasts, copied at open sides. */
static inline PetscReal UAt(FaceField **x, Grid g, PetscInt i, PetscInt jj, PetscInt j)
{
  if (jj < 0) return g->side[SIDE_SOUTH] ? x[0][i].u : -x[0][i].u;
  if (jj >= g->ny) return g->side[SIDE_NORTH] ? x[g->ny - 1][i].u : -x[g->ny - 1][i].u;
  if (g->land && GridUFaceInLand(g, i, jj)) return -x[j][i].u;
  return x[jj][i].u;
}
static inline PetscReal VAt(FaceField **x, Grid g, PetscInt ii, PetscInt j, PetscInt i)
{
  if (ii < 0) return g->side[SIDE_WEST] ? x[j][0].v : -x[j][0].v;
  if (ii >= g->nx) return g->side[SIDE_EAST] ? x[j][g->nx - 1].v : -x[j][g->nx - 1].v;
  if (g->land && GridVFaceInLand(g, ii, j)) return -x[j][i].v;
  return x[j][ii].v;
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
  *v = 0.25 * (F[j][i - 1].v + F[j][i].v + F[j + 1][i - 1].v + F[j + 1][i].v);
}
static inline void FieldAtV(const FaceField **F, PetscReal u0, PetscReal v0, PetscInt i, PetscInt j, PetscReal *u, PetscReal *v)
{
  if (!F) {
    *u = u0, *v = v0;
    return;
  }
  *u = 0.25 * (F[j - 1][i].u + F[j - 1][i + 1].u + F[j][i].u + F[j][i + 1].u);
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
  if (comp) return 0.25 * (x[j - 1][i].u + x[j - 1][i + 1].u + x[j][i].u + x[j][i + 1].u);
  return 0.25 * (x[j][i - 1].v + x[j][i].v + x[j + 1][i - 1].v + x[j + 1][i].v);
}

/* A face with land on either side carries no flow. */
static inline PetscBool FaceLand(Grid g, PetscInt i, PetscInt j, PetscInt comp)
{
  return comp ? GridVFaceLand(g, i, j) : GridUFaceLand(g, i, j);
}

/* A face field at the face of component comp of node (i, j) (FieldAtU, FieldAtV). */
static inline void FieldAt(PetscInt comp, const FaceField **F, PetscReal u0, PetscReal v0, PetscInt i, PetscInt j, PetscReal *u,
                           PetscReal *v)
{
  (comp ? FieldAtV : FieldAtU)(F, u0, v0, i, j, u, v);
}

/* The drag coefficients rho C of the air and the water at a face between cells of concentrations
 * Na and Nb: as in Eq. 1, or scaled by the face's concentration (the CICE convention, with
 * -air_drag_concentration and -water_drag_concentration). */
static inline void FaceDrag(Momentum m, PetscReal Na, PetscReal Nb, PetscReal *rCa, PetscReal *rCw)
{
  Forcing   fo = m->forcing;
  PetscReal A  = 0.5 * (Na + Nb);
  *rCa         = fo->rho_a * fo->Ca * (fo->air_scaled ? A : 1.0);
  *rCw         = fo->rho_w * fo->Cw * (fo->water_scaled ? A : 1.0);
}

/* Strain rates, viscosities (Eqs. 3-4) and mean thickness of cell (i, j) at the iterate x, whose corner shear rates
 * are exy (CornerShearRates()). */
static inline void CellRheology(Momentum m, const CellField **c, FaceField **x, const PetscReal *exy, PetscInt i, PetscInt j,
                                PetscReal *exx, PetscReal *eyy, PetscReal *zeta, PetscReal *eta, PetscReal *Ps, PetscReal *h)
{
  Grid      g  = m->grid;
  PetscReal s2 = 0;
  *h           = c[j][i].M / m->rheo->rho_i;
  *exx         = (x[j][i + 1].u - x[j][i].u) / g->dx;
  *eyy         = (x[j + 1][i].v - x[j][i].v) / g->dy;
  if (*h <= 0.0) {
    *zeta = *eta = *Ps = 0.0;
    return;
  }
  for (PetscInt q = 0; q < 4; q++) {
    PetscReal e = exy[WIDX(m, i + (q & 1), j + (q >> 1))];
    s2 += 0.25 * e * e;
  }
  RheologyViscosity(m->rheo, c[j][i].P, *exx, *eyy, s2, zeta, eta, Ps);
}

/* Mass per area at a face between two cells: the ice, plus the snow it carries, floored at
 * -momentum_mass_min so that open water is a light skin in free drift. */
static inline PetscReal FaceMass(Momentum m, const CellField *a, const CellField *b)
{
  return PetscMax(0.5 * (a->M + b->M + m->opt.snow_load * (a->N + b->N)), m->opt.mass_min);
}

/* The strain rates a cell's Delta depends on: exx, eyy and the shear at its corners
 * (i, j), (i+1, j), (i, j+1), (i+1, j+1). */
static inline void CellStrain(Momentum m, FaceField **x, const PetscReal *exy, PetscInt i, PetscInt j, PetscReal e[6])
{
  e[0] = (x[j][i + 1].u - x[j][i].u) / m->grid->dx;
  e[1] = (x[j + 1][i].v - x[j][i].v) / m->grid->dy;
  for (PetscInt q = 0; q < 4; q++) e[2 + q] = exy[WIDX(m, i + (q & 1), j + (q >> 1))];
}

/* The Delta inner product of two strain vectors, a^T C b with Delta^2 = e^T C e (Eq. 4, the shear
 * squared as the mean over the corners). */
static inline PetscReal DeltaDot(PetscReal e2, const PetscReal a[6], const PetscReal b[6])
{
  return (a[0] + a[1]) * (b[0] + b[1]) +
         ((a[0] - a[1]) * (b[0] - b[1]) + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]) / e2;
}

#endif
