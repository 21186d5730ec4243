/* The particles' mass density of Eq. 16: the SPH sum over neighbouring particles (-kernel_density sph), or the
 * grid-mediated density (the deposit gathered back); and the check that the two agree. */
#include "interp_impl.h"

typedef struct {
  PetscReal x, y, m, h;
} SPHPoint;

/* Bins of a cell side: finer ones (half a side) measured slower in bench_pic, their rows too short to vectorise */
#define SPH_BIN_SUB 1

/* The points the local particles' sums read: the local particles, then the particles of other ranks within reach
 * of this rank's patch (ghosts, one all-to-all: each particle goes to every rank whose patch lies within H cells of
 * its cell), then a mirror image beyond each closed wall of every point within reach of it. */
static PetscErrorCode SPHGatherPoints(Interp in, Grid g, PetscInt nloc, const PetscReal *x, const PetscReal *m,
                                      const PetscReal *h0, PetscInt H, PetscReal reach, SPHPoint **points, PetscInt *npoints)
{
  PetscMPIInt size, rank, *scount, *rcount, *sdisp, *rdisp;
  PetscInt    nghost, npts;
  SPHPoint   *send, *pts;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(in->comm, &size));
  PetscCallMPI(MPI_Comm_rank(in->comm, &rank));
  PetscCall(PetscCalloc4(size, &scount, size, &rcount, size + 1, &sdisp, size + 1, &rdisp));
  for (PetscInt pass = 0; pass < 2; pass++) { /* count, then fill */
    if (pass == 1) {
      sdisp[0] = 0;
      for (PetscMPIInt r = 0; r < size; r++) sdisp[r + 1] = sdisp[r] + scount[r];
      PetscCall(PetscMalloc1(sdisp[size], &send));
      PetscCall(PetscArrayzero(scount, size));
    }
    for (PetscInt k = 0; k < nloc; k++) {
      PetscInt ci, cj;
      GridCellOf(g, x[2 * k], x[2 * k + 1], &ci, &cj);
      PetscMPIInt qx0 = g->colx[PetscMax(ci - H, 0)], qx1 = g->colx[PetscMin(ci + H, g->nx - 1)];
      PetscMPIInt qy0 = g->rowy[PetscMax(cj - H, 0)], qy1 = g->rowy[PetscMin(cj + H, g->ny - 1)];
      for (PetscMPIInt qy = qy0; qy <= qy1; qy++)
        for (PetscMPIInt qx = qx0; qx <= qx1; qx++) {
          PetscMPIInt r = qx + g->px * qy;
          if (r == rank) continue;
          if (pass == 1) send[sdisp[r] + scount[r]] = (SPHPoint){x[2 * k], x[2 * k + 1], m[k], h0[k]};
          scount[r]++;
        }
    }
  }
  PetscCallMPI(MPI_Alltoall(scount, 1, MPI_INT, rcount, 1, MPI_INT, in->comm));
  rdisp[0] = 0;
  for (PetscMPIInt r = 0; r < size; r++) rdisp[r + 1] = rdisp[r] + rcount[r];
  nghost = rdisp[size];
  /* room for the local points, the ghosts and up to three mirror images of each */
  PetscCall(PetscMalloc1(4 * (nloc + nghost), &pts));
  for (PetscInt k = 0; k < nloc; k++) pts[k] = (SPHPoint){x[2 * k], x[2 * k + 1], m[k], h0[k]};
  {
    MPI_Datatype pt;
    PetscCallMPI(MPI_Type_contiguous(4, MPIU_REAL, &pt));
    PetscCallMPI(MPI_Type_commit(&pt));
    PetscCallMPI(MPI_Alltoallv(send, scount, sdisp, pt, pts + nloc, rcount, rdisp, pt, in->comm));
    PetscCallMPI(MPI_Type_free(&pt));
  }
  npts = nloc + nghost;
  for (PetscInt k = 0, n0 = npts; k < n0; k++) {
    PetscReal mx = PETSC_MAX_REAL, my = PETSC_MAX_REAL;
    if (!g->side[SIDE_WEST] && pts[k].x < reach) mx = -pts[k].x;
    if (!g->side[SIDE_EAST] && g->lx - pts[k].x < reach) mx = 2 * g->lx - pts[k].x;
    if (!g->side[SIDE_SOUTH] && pts[k].y < reach) my = -pts[k].y;
    if (!g->side[SIDE_NORTH] && g->ly - pts[k].y < reach) my = 2 * g->ly - pts[k].y;
    if (mx != PETSC_MAX_REAL) pts[npts++] = (SPHPoint){mx, pts[k].y, pts[k].m, pts[k].h};
    if (my != PETSC_MAX_REAL) pts[npts++] = (SPHPoint){pts[k].x, my, pts[k].m, pts[k].h};
    if (mx != PETSC_MAX_REAL && my != PETSC_MAX_REAL) pts[npts++] = (SPHPoint){mx, my, pts[k].m, pts[k].h};
  }
  PetscCall(PetscFree(send));
  PetscCall(PetscFree4(scount, rcount, sdisp, rdisp));
  *points  = pts;
  *npoints = npts;
  PetscFunctionReturn(0);
}

/* exp(-t) for t in [0, 40] to about an ulp, in arithmetic the compiler can vectorise (libm's exp is a call it cannot):
 * t = n ln 2 - r with |r| <= ln(2)/2, e^-r by its Taylor series to r^13 (remainder below 1e-17), and 2^n put into the
 * exponent bits. The sums of Eq. 16 take one a pair, most of their cost. */
static inline PetscReal ExpNeg(PetscReal t)
{
  const PetscReal shift = 6755399441055744.0; /* 1.5 2^52: adding it rounds to an integer held in the low bits */
  const PetscReal ln2hi = 6.93147180369123816490e-01, ln2lo = 1.90821492927058770002e-10;
  PetscReal       kd = -t * 1.4426950408889634 + shift, n, r, p, scale;
  int64_t         bits;

  memcpy(&bits, &kd, sizeof(bits));
  n    = kd - shift;
  r    = (-t - n * ln2hi) - n * ln2lo;
  p    = 1.0 / 6227020800.0;
  p    = p * r + 1.0 / 479001600.0;
  p    = p * r + 1.0 / 39916800.0;
  p    = p * r + 1.0 / 3628800.0;
  p    = p * r + 1.0 / 362880.0;
  p    = p * r + 1.0 / 40320.0;
  p    = p * r + 1.0 / 5040.0;
  p    = p * r + 1.0 / 720.0;
  p    = p * r + 1.0 / 120.0;
  p    = p * r + 1.0 / 24.0;
  p    = p * r + 1.0 / 6.0;
  p    = p * r + 0.5;
  p    = p * r + 1.0;
  p    = p * r + 1.0;
  bits = (bits - INT64_C(0x4338000000000000) + 1023) << 52; /* the integer n, as the exponent of 2^n */
  memcpy(&scale, &bits, sizeof(scale));
  return p * scale;
}

/* The points of Eq. 16's sums in a cell list over the rank's patch and H cells around it, sorted by cell (bin), in
 * columns of coordinates, masses and smoothing lengths, so that the points of a row of bins lie side by side: two
 * lists, the local particles (perm: each one's index among them) and the others (ghosts and mirror images). */
typedef struct {
  PetscInt   nbx, nby;
  PetscReal  x0, y0, bdx, bdy; /* the list's corner and its bins' sides (m) */
  PetscInt  *start[2];         /* bin b of list l holds its points [start[l][b], start[l][b + 1]) */
  PetscReal *x[2], *y[2], *m[2], *h[2];
  PetscInt  *perm; /* sorted local point k is local particle perm[k] */
} SPHBins;

static inline PetscInt SPHBinX(const SPHBins *bins, Grid g, PetscReal x)
{
  return (PetscInt)PetscFloorReal((x - bins->x0) / bins->bdx);
}

static inline PetscInt SPHBinY(const SPHBins *bins, Grid g, PetscReal y)
{
  return (PetscInt)PetscFloorReal((y - bins->y0) / bins->bdy);
}

static PetscErrorCode SPHBinsCreate(Grid g, const DMDALocalInfo *info, PetscInt H, PetscInt sub, const SPHPoint *pts,
                                    PetscInt nloc, PetscInt npts, SPHBins *bins)
{
  PetscInt nb, *binof, *fill;

  PetscFunctionBeginUser;
  bins->x0  = (info->xs - H) * g->dx;
  bins->y0  = (info->ys - H) * g->dy;
  bins->bdx = g->dx / sub;
  bins->bdy = g->dy / sub;
  bins->nbx = (info->xm + 2 * H) * sub;
  bins->nby = (info->ym + 2 * H) * sub;
  nb        = bins->nbx * bins->nby;
  PetscCall(PetscMalloc2(npts, &binof, nb, &fill));
  for (PetscInt l = 0; l < 2; l++) {
    PetscInt k0 = l ? nloc : 0, k1 = l ? npts : nloc, n = 0;
    PetscCall(PetscCalloc1(nb + 1, &bins->start[l]));
    for (PetscInt k = k0; k < k1; k++) {
      PetscInt bx = SPHBinX(bins, g, pts[k].x), by = SPHBinY(bins, g, pts[k].y);
      binof[k] = (bx >= 0 && bx < bins->nbx && by >= 0 && by < bins->nby) ? by * bins->nbx + bx : -1;
      if (binof[k] >= 0) {
        bins->start[l][binof[k] + 1]++;
        n++;
      }
    }
    for (PetscInt b = 0; b < nb; b++) bins->start[l][b + 1] += bins->start[l][b];
    PetscCall(PetscMalloc4(n, &bins->x[l], n, &bins->y[l], n, &bins->m[l], n, &bins->h[l]));
    if (!l) PetscCall(PetscMalloc1(n, &bins->perm));
    PetscCall(PetscArraycpy(fill, bins->start[l], nb));
    for (PetscInt k = k0; k < k1; k++) {
      PetscInt q;
      if (binof[k] < 0) continue;
      q             = fill[binof[k]]++;
      bins->x[l][q] = pts[k].x, bins->y[l][q] = pts[k].y, bins->m[l][q] = pts[k].m, bins->h[l][q] = pts[k].h;
      if (!l) bins->perm[q] = k;
    }
  }
  PetscCall(PetscFree2(binof, fill));
  PetscFunctionReturn(0);
}

static PetscErrorCode SPHBinsDestroy(SPHBins *bins)
{
  PetscFunctionBeginUser;
  for (PetscInt l = 0; l < 2; l++) {
    PetscCall(PetscFree(bins->start[l]));
    PetscCall(PetscFree4(bins->x[l], bins->y[l], bins->m[l], bins->h[l]));
  }
  PetscCall(PetscFree(bins->perm));
  PetscFunctionReturn(0);
}

/* Eq. 16's terms of point (px, py) of mass pm and smoothing length ph against the points [q0, q1) of list l: their
 * sum, and with add (sym) each term's share pm W added to the other point's sum too. Branch-free, so that it vectorises:
 * a term beyond the support is computed and then dropped. */
#define SPH_TERM                                                                                                                 \
  PetscReal ddx = x[q] - px, ddy = y[q] - py, r2 = ddx * ddx + ddy * ddy, hq = 0.5 * (ph + h[q]), hh = hq * hq;                  \
  PetscReal inv = 1.0 / hh, t = r2 * inv, e = ExpNeg(t < 40.0 ? t : 40.0) * inv * (1.0 / PETSC_PI);                              \
  PetscReal w = r2 <= s2 * hh ? e : 0.0

static inline PetscReal SPHRange(const SPHBins *bins, PetscInt l, PetscInt q0, PetscInt q1, PetscReal px, PetscReal py,
                                 PetscReal ph, PetscReal s2)
{
  const PetscReal *restrict x = bins->x[l], *restrict y = bins->y[l], *restrict m = bins->m[l], *restrict h = bins->h[l];
  PetscReal s = 0;

  for (PetscInt q = q0; q < q1; q++) {
    SPH_TERM;
    s += m[q] * w;
  }
  return s;
}

static inline PetscReal SPHRangeSym(const SPHBins *bins, PetscInt q0, PetscInt q1, PetscReal px, PetscReal py, PetscReal pm,
                                    PetscReal ph, PetscReal s2, PetscReal *restrict add)
{
  const PetscReal *restrict x = bins->x[0], *restrict y = bins->y[0], *restrict m = bins->m[0], *restrict h = bins->h[0];
  PetscReal s = 0;

  for (PetscInt q = q0; q < q1; q++) {
    SPH_TERM;
    s += m[q] * w;
    add[q] += pm * w;
  }
  return s;
}

/* The sums of Eq. 16 at the local points, into dens (the local particles' order). Each pair of local particles is
 * evaluated once, from the one earlier in the cell list, and added to both: the later points of its own row of bins
 * and the rows above; the other points, from every row. A row's bins are those the disc of the reach meets. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target_clones("avx2", "default")))
#endif
static PetscErrorCode
SPHSum(Interp in, Grid g, const SPHBins *bins, PetscReal reach, PetscReal *dens)
{
  const PetscReal s2  = in->support * in->support;
  const PetscInt  nbx = bins->nbx, nby = bins->nby, ry = (PetscInt)PetscCeilReal(reach / bins->bdy);
  const PetscInt  nl = bins->start[0][nbx * nby];
  PetscReal      *sum;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(nl, &sum));
  for (PetscInt a = 0; a < nl; a++) sum[a] = bins->m[0][a] / (PETSC_PI * bins->h[0][a] * bins->h[0][a]);
  for (PetscInt a = 0; a < nl; a++) {
    const PetscReal px = bins->x[0][a], py = bins->y[0][a], pm = bins->m[0][a], ph = bins->h[0][a];
    const PetscInt  by = SPHBinY(bins, g, py);
    const PetscReal oy = py - (bins->y0 + by * bins->bdy); /* the point's place in its bin row */
    PetscReal       s  = 0;
    for (PetscInt jy = PetscMax(by - ry, 0); jy <= PetscMin(by + ry, nby - 1); jy++) {
      PetscReal ey = jy < by ? oy + (by - jy - 1) * bins->bdy : (jy > by ? (jy - by) * bins->bdy - oy : 0.0), ext;
      PetscInt  lo, hi;
      if (ey > reach) continue;
      ext = PetscSqrtReal(reach * reach - ey * ey);
      lo  = jy * nbx + PetscMax(SPHBinX(bins, g, px - ext), 0);
      hi  = jy * nbx + PetscMin(SPHBinX(bins, g, px + ext), nbx - 1) + 1;
      s += SPHRange(bins, 1, bins->start[1][lo], bins->start[1][hi], px, py, ph, s2);
      if (jy == by)
        s += SPHRangeSym(bins, a + 1, bins->start[0][hi], px, py, pm, ph, s2, sum);
      else if (jy > by)
        s += SPHRangeSym(bins, bins->start[0][lo], bins->start[0][hi], px, py, pm, ph, s2, sum);
    }
    sum[a] += s;
  }
  for (PetscInt a = 0; a < nl; a++) dens[bins->perm[a]] = sum[a];
  PetscCall(PetscFree(sum));
  PetscFunctionReturn(0);
}

/* Eq. 16 as the particle-particle sum M_k = sum_j m_j W(r_k - r_j, h_kj), circular support
 * |r| <= support h_kj, with the usual symmetric smoothing length h_kj = (h0_k + h0_j)/2 (exactly
 * Eq. 16 while all h0 are equal), so that each pair costs one exponential for both particles. Particles of other
 * ranks within reach come as ghosts, and every particle near a closed wall gets a mirror image beyond it, so that the
 * sum does not fall to half at a wall (the same choice as the grid kernel's fold). Neighbours are found through a
 * cell list over the rank's patch and its halo, sorted by cell. */
static PetscErrorCode DensitySPH(Interp in, Grid g, Particles p, PetscBool start)
{
  DMDALocalInfo info;
  PetscInt      nloc, H, npts = 0;
  PetscReal    *x, *m, *h0, *dens, *den0, *sum, h0max = 0, gh0max, reach, spacing0, inv_area0;
  SPHPoint     *pts = NULL;
  SPHBins       bins;

  PetscFunctionBeginUser;
  PetscCall(ParticlesGetSpacing(p, &spacing0));
  inv_area0 = 1.0 / (spacing0 * spacing0);
  PetscCall(DMDAGetLocalInfo(g->dac, &info));
  PetscCall(ParticlesGetLocalSize(p, &nloc));
  PetscCall(ParticlesGetField(p, PARTICLE_COOR, NULL, &x));
  PetscCall(ParticlesGetField(p, PARTICLE_MASS, NULL, &m));
  PetscCall(ParticlesGetField(p, PARTICLE_H0, NULL, &h0));
  PetscCall(ParticlesGetField(p, PARTICLE_DENS, NULL, &dens));
  for (PetscInt k = 0; k < nloc; k++) h0max = PetscMax(h0max, h0[k]);
  PetscCall(MPIU_Allreduce(&h0max, &gh0max, 1, MPIU_REAL, MPIU_MAX, in->comm));
  reach = in->support * gh0max;
  H     = (PetscInt)PetscCeilReal(reach / PetscMin(g->dx, g->dy));
  PetscCall(SPHGatherPoints(in, g, nloc, x, m, h0, H, reach, &pts, &npts));
  PetscCall(SPHBinsCreate(g, &info, H, SPH_BIN_SUB, pts, nloc, npts, &bins));
  PetscCheck(bins.start[0][bins.nbx * bins.nby] == nloc, PETSC_COMM_SELF, PETSC_ERR_PLIB,
             "%" PetscInt_FMT " of this rank's %" PetscInt_FMT " particles lie outside its patch",
             nloc - bins.start[0][bins.nbx * bins.nby], nloc);
  PetscCall(PetscFree(pts));
  PetscCall(ParticlesGetField(p, PARTICLE_DEN0, NULL, &den0));
  sum = start ? den0 : dens;
  PetscCall(SPHSum(in, g, &bins, reach, sum));
  PetscCall(SPHBinsDestroy(&bins));
  /* The sum measures the density relative to its value at the start, when the particle's density was its mass over its
   * area: on a regular lattice the sum differs from that by a factor of the lattice and of h0 (1.37 for h0 half the
   * spacing, 2e-4 for h0 the spacing), which Eq. 18 would otherwise read as a compression at rest. */
  if (!start)
    for (PetscInt k = 0; k < nloc; k++) dens[k] = m[k] * inv_area0 * (sum[k] / den0[k]);
  PetscCall(ParticlesRestoreField(p, PARTICLE_DEN0, &den0));
  PetscCall(ParticlesRestoreField(p, PARTICLE_DENS, &dens));
  PetscCall(ParticlesRestoreField(p, PARTICLE_H0, &h0));
  PetscCall(ParticlesRestoreField(p, PARTICLE_MASS, &m));
  PetscCall(ParticlesRestoreField(p, PARTICLE_COOR, &x));
  PetscFunctionReturn(0);
}

/* The grid-mediated density: the deposited M (the M slot of cell, current) gathered back to each particle with the same
 * kernel, over the cells it reaches, into out (the local particles' order). */
static PetscErrorCode GatherDensity(Interp in, Grid g, Particles p, Vec cell, PetscReal *out)
{
  CellField   **c;
  PetscInt      nloc, nwx = 2 * in->rx + 1, nwy = 2 * in->ry + 1;
  PetscReal    *x, wx[MAXW], wy[MAXW];
  unsigned char reach[MAXW * MAXW];

  PetscFunctionBeginUser;
  PetscCall(DMGlobalToLocal(g->dac, cell, INSERT_VALUES, in->lcell));
  PetscCall(DMDAVecGetArrayRead(g->dac, in->lcell, &c));
  PetscCall(ParticlesGetLocalSize(p, &nloc));
  PetscCall(ParticlesGetField(p, PARTICLE_COOR, NULL, &x));
  for (PetscInt k = 0; k < nloc; k++) {
    PetscReal px = x[2 * k], py = x[2 * k + 1], s = 0, ws = 0, sx, sy;
    PetscInt  i0, j0;
    PetscBool coast;
    CellStencilWeights(in, g, px, py, &i0, &j0, wx, wy, &sx, &sy);
    coast = (PetscBool)(in->coastal && in->coastal[(j0 + in->ry) * g->nx + i0 + in->rx]);
    if (coast) StencilReach(in, g, i0 + in->rx, j0 + in->ry, reach);
    for (PetscInt b = 0; b < nwy; b++) {
      PetscInt jj = j0 + b;
      if (jj < 0 || jj >= g->ny || wy[b] == 0.0) continue;
      for (PetscInt a = 0; a < nwx; a++) {
        PetscInt  ii = i0 + a;
        PetscReal w;
        if (ii < 0 || ii >= g->nx || (coast && !reach[b * nwx + a])) continue;
        w = wx[a] * wy[b];
        s += w * c[jj][ii].M;
        ws += w;
      }
    }
    out[k] = s / ws;
  }
  PetscCall(ParticlesRestoreField(p, PARTICLE_COOR, &x));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, in->lcell, &c));
  PetscFunctionReturn(0);
}

/* The SPH density against the grid-mediated one, particle by particle: the largest factor between them, over the
 * particles whose grid density is at least SPH_CHECK_FLOOR of the density they started with. That leaves out ice edges
 * and opening water, where each kernel sees the empty side its own way (a rotating square patch, jittered: a factor 3.0
 * at its corners with a floor of 0.1, 1.11 with 0.9), and keeps the compressed ice where the SPH sum runs away (Eq. 17
 * as printed on the coarse ridge: past 2 at 2.1 h, growing without bound; with the h0 floor 1.35 at most). Past
 * -kernel_sph_check_factor the run stops. The largest factor misses a sum that is off everywhere by a little: on a ridge
 * only a few smoothing lengths long the SPH density is off by 8-19 % on average (ridges 9 % low to 35 % high), while its
 * largest factor (1.45-1.68) stays below that of a good run at an ice edge (2.2). So the mass-weighted mean of
 * |ln(SPH / grid)| over the same particles is checked too, against -kernel_sph_check_mean: 0.014-0.025 where the SPH
 * ridge holds, 0.078-0.185 where it does not (docs/ridging.md, the SPH ridge family). The grid density is gathered from
 * the step's own deposit, which holds the same mass field the particles' density was summed from (the particles have
 * not moved since). */
#define SPH_CHECK_FLOOR 0.9
PetscErrorCode InterpCheckSPH(Interp in, Grid g, Particles p, Vec cell, PetscReal t)
{
  PetscInt   nloc;
  PetscReal *dens, *m, *grid, spacing0, inv_area0, worst = 1.0, acc[2] = {0, 0}, mean = 0;

  PetscFunctionBeginUser;
  if (in->density != DENSITY_SPH || (in->sph_check_factor <= 0 && in->sph_check_mean <= 0)) PetscFunctionReturn(0);
  PetscCall(ParticlesGetSpacing(p, &spacing0));
  inv_area0 = 1.0 / (spacing0 * spacing0);
  PetscCall(PetscLogEventBegin(EV_DENSITY, 0, 0, 0, 0));
  PetscCall(ParticlesGetLocalSize(p, &nloc));
  PetscCall(PetscMalloc1(nloc, &grid));
  PetscCall(GatherDensity(in, g, p, cell, grid));
  PetscCall(ParticlesGetField(p, PARTICLE_DENS, NULL, &dens));
  PetscCall(ParticlesGetField(p, PARTICLE_MASS, NULL, &m));
  for (PetscInt k = 0; k < nloc; k++) {
    PetscReal r;
    if (grid[k] < SPH_CHECK_FLOOR * m[k] * inv_area0) continue;
    r = dens[k] > grid[k] ? dens[k] / grid[k] : grid[k] / dens[k];
    if (!(r <= worst)) worst = r; /* a NaN counts as the worst */
    acc[0] += m[k] * PetscLogReal(r);
    acc[1] += m[k];
  }
  PetscCall(ParticlesRestoreField(p, PARTICLE_MASS, &m));
  PetscCall(ParticlesRestoreField(p, PARTICLE_DENS, &dens));
  PetscCall(PetscFree(grid));
  PetscCall(PetscLogEventEnd(EV_DENSITY, 0, 0, 0, 0));
  if (PetscIsNanReal(worst)) worst = PETSC_MAX_REAL;
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &worst, 1, MPIU_REAL, MPIU_MAX, in->comm));
  in->sph_factor_peak = PetscMax(in->sph_factor_peak, worst);
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, acc, 2, MPIU_REAL, MPIU_SUM, in->comm));
  if (acc[1] > 0) mean = PetscIsNanReal(acc[0]) ? PETSC_MAX_REAL : acc[0] / acc[1];
  in->sph_mean_peak = PetscMax(in->sph_mean_peak, mean);
  PetscCheck(!(in->sph_check_factor > 0 && worst > in->sph_check_factor), in->comm, PETSC_ERR_PLIB,
             "The SPH density (-kernel_density sph) and the grid-mediated density part by a factor of %g at t = %g s, "
             "past -kernel_sph_check_factor %g: the particle sum of Eq. 16 no longer measures the ice's density (a "
             "smoothing length far below the particle spacing, or Eq. 17 shrinking it under a one-sided compression: "
             "-particles_h0_floor); -kernel_density grid holds",
             (double)worst, (double)t, (double)in->sph_check_factor);
  PetscCheck(!(in->sph_check_mean > 0 && mean > in->sph_check_mean), in->comm, PETSC_ERR_PLIB,
             "The SPH density (-kernel_density sph) and the grid-mediated density differ by %.3g on average over the compact "
             "ice (the mass-weighted mean of |ln(SPH/grid)|) at t = %g s, past -kernel_sph_check_mean %g: the particle sum "
             "no longer measures the ice's compression (a ridge only a few smoothing lengths long, or Eq. 17 shrinking "
             "h0: -particles_h0_floor); a finer grid, or -kernel_density grid",
             (double)mean, (double)t, (double)in->sph_check_mean);
  PetscFunctionReturn(0);
}

PetscErrorCode InterpDensity(Interp in, Grid g, Particles p, Vec cell)
{
  PetscReal *dens;

  PetscFunctionBeginUser;
  if (in->density == DENSITY_GRID) PetscCall(InterpP2G(in, g, p, PETSC_TRUE, cell, NULL)); /* the mass, with its own event */
  PetscCall(PetscLogEventBegin(EV_DENSITY, 0, 0, 0, 0));
  if (in->density == DENSITY_SPH) {
    PetscCall(DensitySPH(in, g, p, PETSC_FALSE));
  } else {
    PetscCall(ParticlesGetField(p, PARTICLE_DENS, NULL, &dens));
    PetscCall(GatherDensity(in, g, p, cell, dens));
    PetscCall(ParticlesRestoreField(p, PARTICLE_DENS, &dens));
  }
  PetscCall(PetscLogEventEnd(EV_DENSITY, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode InterpDensityStart(Interp in, Grid g, Particles p)
{
  PetscFunctionBeginUser;
  if (in->density == DENSITY_SPH) {
    PetscInt ppc;
    /* One particle a cell leaves the SPH sum no kernel that is both smooth and narrow: the kernels of a one-spacing
     * lattice sum to a constant only from h0 of about a spacing, which is then a cell, and four of six ridges with one
     * particle a cell miss by 5.6-8 % there with neither check able to tell (docs/ridging.md, "One particle a cell") */
    PetscCall(ParticlesGetPerCell(p, &ppc));
    PetscCheck(ppc >= 2, in->comm, PETSC_ERR_ARG_INCOMP,
               "Option -kernel_density sph needs -particles_per_cell 2 or more, got %" PetscInt_FMT
               ": with one particle a cell the SPH sum is smooth only with a kernel a cell wide (h0 >= dx), at which it "
               "misses ridges by up to 8 %% where no check can tell (docs/ridging.md). Use -particles_per_cell 2 or more, "
               "or -kernel_density grid",
               ppc);
    PetscCall(PetscLogEventBegin(EV_DENSITY, 0, 0, 0, 0));
    PetscCall(DensitySPH(in, g, p, PETSC_TRUE));
    PetscCall(PetscLogEventEnd(EV_DENSITY, 0, 0, 0, 0));
  }
  PetscFunctionReturn(0);
}
