#include "interp_impl.h"

const char *const DensityMethods[]  = {"grid", "sph", "DensityMethod", "DENSITY_", NULL};
const char *const G2PWeightsNames[] = {"paper", "mass", "G2PWeights", "G2P_", NULL};

static void StencilReachCompute(Interp, Grid, PetscInt ci, PetscInt cj, unsigned char reach[]);

PetscErrorCode InterpCreate(MPI_Comm comm, Interp *interp)
{
  Interp in;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&in));
  in->comm             = comm;
  in->support          = 3.0;
  in->density          = DENSITY_GRID;
  in->sph_check_factor = 2.0;
  in->sph_check_mean   = 0.05;
  in->sph_factor_peak  = 1.0;
  *interp              = in;
  PetscFunctionReturn(0);
}

PetscErrorCode InterpSetFromOptions(Interp in, Grid g)
{
  PetscFunctionBeginUser;
  in->h0 = 0.5 * (g->dx + g->dy);
  PetscOptionsBegin(in->comm, "kernel_", "Kernel: Gaussian interpolation between particles and grid (Eqs. 6-9, 13-14)", NULL);
  PetscCall(PetscOptionsReal("-h0", "Smoothing length h0 of the grid operations (m), in (0, 10 max(dx,dy)]; default (dx+dy)/2",
                             NULL, in->h0, &in->h0, NULL));
  PetscCall(PetscOptionsReal("-support", "Truncation radius of the kernel, in units of h0 (1), in [1, 6]", NULL, in->support,
                             &in->support, NULL));
  PetscCall(OptionsEnum("-density", "Particle mass density (Eq. 16): grid (deposit then gather) or sph (particle sum)", NULL,
                        DensityMethods, (PetscEnum)in->density, (PetscEnum *)&in->density, NULL));
  PetscCall(PetscOptionsReal("-sph_check_factor",
                             "With -kernel_density sph: stop the run when the SPH and the grid-mediated densities of a particle "
                             "part by more than this factor (1), in {0} or (1, 1e6]; 0: unchecked",
                             NULL, in->sph_check_factor, &in->sph_check_factor, NULL));
  PetscCall(PetscOptionsReal("-sph_check_mean",
                             "With -kernel_density sph: stop the run when the mass-weighted mean of |ln(SPH / grid-mediated "
                             "density)| over the compact ice passes this (1), in {0} or (0, 1]; 0: unchecked",
                             NULL, in->sph_check_mean, &in->sph_check_mean, NULL));
  /* the SPH sum reads the particles' spacing, so a pile of them at an ice edge is a compression to it; the grid density
   * smooths it over its deposit and gather (docs/ridging.md) */
  in->g2p = in->density == DENSITY_SPH ? G2P_MASS : G2P_PAPER;
  PetscCall(OptionsEnum("-g2p",
                        "Weights of the velocity gathered to a particle (Eq. 14): paper (the kernel's) or mass (the kernel's "
                        "times each face's ice mass, so that open water's velocity does not reach an ice edge); default paper, "
                        "mass with -kernel_density sph",
                        NULL, G2PWeightsNames, (PetscEnum)in->g2p, (PetscEnum *)&in->g2p, NULL));
  PetscOptionsEnd();
  PetscCall(OptionsCheckReal(in->comm, "kernel_h0", "m", in->h0, 0.0, 10.0 * PetscMax(g->dx, g->dy), RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(in->comm, "kernel_support", "(units of h0)", in->support, 1.0, 6.0, RANGE_CLOSED));
  if (in->sph_check_factor != 0)
    PetscCall(OptionsCheckReal(in->comm, "kernel_sph_check_factor", "(dimensionless; or 0)", in->sph_check_factor, 1.0, 1e6,
                               RANGE_LO_OPEN));
  if (in->sph_check_mean != 0)
    PetscCall(OptionsCheckReal(in->comm, "kernel_sph_check_mean", "(dimensionless; or 0)", in->sph_check_mean, 0.0, 1.0,
                               RANGE_LO_OPEN));
  /* A particle midway between two cell centres (or two faces) is d/2 from the nearest: a support shorter than that
   * leaves it no node to deposit on or gather from, and its weights would sum to 0. */
  {
    PetscReal reach = in->support * in->h0, half = 0.5 * PetscMax(g->dx, g->dy);
    PetscCheck(reach > half, in->comm, PETSC_ERR_ARG_OUTOFRANGE,
               "Options -kernel_h0 %g m and -kernel_support %g reach %g m, which must exceed half the larger cell side, %g m: "
               "a particle between two cell centres would find no grid node within the kernel. Raise -kernel_h0 above %g m "
               "or -kernel_support above %g (a scene's fixed -kernel_h0 may not suit a coarser grid)",
               (double)in->h0, (double)in->support, (double)reach, (double)half, (double)(half / in->support),
               (double)(half / in->h0));
  }
  /* Nodes within support h0 of any point of a cell lie at most floor(support h0 / d + 1/2) cells away. */
  in->rx = (PetscInt)PetscFloorReal(in->support * in->h0 / g->dx + 0.5);
  in->ry = (PetscInt)PetscFloorReal(in->support * in->h0 / g->dy + 0.5);
  PetscCheck(2 * in->rx + 2 <= MAXW && 2 * in->ry + 2 <= MAXW, in->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Kernel stencil of %" PetscInt_FMT " x %" PetscInt_FMT " cells is too wide: reduce -kernel_h0 or -kernel_support",
             2 * in->rx + 1, 2 * in->ry + 1);
  PetscCheck(in->rx < g->nx && in->ry < g->ny, in->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Kernel half-width %" PetscInt_FMT " x %" PetscInt_FMT " cells must be smaller than the grid %" PetscInt_FMT
             " x %" PetscInt_FMT ": reduce -kernel_h0 or -kernel_support",
             in->rx, in->ry, g->nx, g->ny);
  PetscFunctionReturn(0);
}

PetscErrorCode InterpCheckPatch(Interp in, Grid g, PetscInt thinnest)
{
  PetscMPIInt size;
  PetscInt    w = PetscMax(in->rx, in->ry) + 1; /* the kernel's nodes reach one more than its cells; the residual 2 */

  PetscFunctionBeginUser;
  if (w <= thinnest) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_size(in->comm, &size));
  PetscCheck(thinnest >= 2, in->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "The %" PetscInt_FMT " x %" PetscInt_FMT " cells split over %d ranks leave a rank %" PetscInt_FMT
             " cells across, fewer than the 2 the momentum stencil reaches: use fewer ranks or a larger grid",
             g->nx, g->ny, size, thinnest);
  /* rx + 1 = floor(support h0 / dx + 1/2) + 1 stays within thinnest for h0 below (thinnest - 1/2) d / support */
  SETERRQ(in->comm, PETSC_ERR_ARG_OUTOFRANGE,
          "Options -kernel_h0 %g m and -kernel_support %g: the kernel's nodes reach %" PetscInt_FMT
          " cells, more than the %" PetscInt_FMT " cells across the thinnest rank's patch on %d ranks (%" PetscInt_FMT
          " x %" PetscInt_FMT " cells). On %d ranks -kernel_h0 must be below %g m; or use fewer ranks, or -grid_partition x or y",
          (double)in->h0, (double)in->support, w, thinnest, size, g->nx, g->ny, size,
          (double)((thinnest - 0.5) * PetscMin(g->dx, g->dy) / in->support));
}

PetscInt InterpStencilWidth(Interp in)
{
  /* a face the kernel reaches may be the first of the ghost region (a particle at its RK2 midpoint lies up to half a
   * cell outside its rank), and the mass-weighted gather reads the cell before it too */
  return PetscMax(in->rx, in->ry) + (in->g2p == G2P_MASS ? 1 : 0);
}

PetscErrorCode InterpSetUp(Interp in, Grid g)
{
  PetscFunctionBeginUser;
  PetscCall(DMCreateLocalVector(g->dac, &in->lcell));
  if (g->land) {
    /* A cell is coastal when land lies within its stencil or one cell beyond (the faces of G2P): a separable dilation
     * of the mask, rows then columns. Only the particles of coastal cells pay for the reachable set. */
    PetscInt nx = g->nx, ny = g->ny, wx = in->rx + 1, wy = in->ry + 1;
    char    *row;
    PetscCall(PetscMalloc1(nx * ny, &row));
    PetscCall(PetscCalloc1(nx * ny, &in->coastal));
    for (PetscInt j = 0; j < ny; j++)
      for (PetscInt i = 0; i < nx; i++) {
        row[j * nx + i] = 0;
        for (PetscInt a = -wx; a <= wx && !row[j * nx + i]; a++) row[j * nx + i] = (char)LandFolded(g, i + a, j);
      }
    for (PetscInt j = 0; j < ny; j++)
      for (PetscInt i = 0; i < nx; i++)
        for (PetscInt b = -wy; b <= wy && !in->coastal[j * nx + i]; b++) in->coastal[j * nx + i] = row[Fold(j + b, ny) * nx + i];
    PetscCall(PetscFree(row));
    /* the reachable set of every coastal cell a local particle can be in (the ghosted patch: a particle at its RK2
     * midpoint lies up to half a cell outside the rank), made once instead of for each particle at each P2G and G2P */
    {
      PetscInt xs, ys, xm, ym, n = 0, nw = (2 * in->rx + 1) * (2 * in->ry + 1);
      PetscCall(DMDAGetGhostCorners(g->dac, &xs, &ys, NULL, &xm, &ym, NULL));
      in->rxs = PetscMax(xs, 0), in->rys = PetscMax(ys, 0);
      in->rxm = PetscMin(xs + xm, nx) - in->rxs, in->rym = PetscMin(ys + ym, ny) - in->rys;
      PetscCall(PetscMalloc1(in->rxm * in->rym, &in->reach_at));
      for (PetscInt j = 0; j < in->rym; j++)
        for (PetscInt i = 0; i < in->rxm; i++)
          in->reach_at[j * in->rxm + i] = in->coastal[(j + in->rys) * nx + i + in->rxs] ? nw * n++ : -1;
      PetscCall(PetscMalloc1(nw * n + 1, &in->reach_sets));
      for (PetscInt j = 0; j < in->rym; j++)
        for (PetscInt i = 0; i < in->rxm; i++)
          if (in->reach_at[j * in->rxm + i] >= 0)
            StencilReachCompute(in, g, i + in->rxs, j + in->rys, in->reach_sets + in->reach_at[j * in->rxm + i]);
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode InterpDestroy(Interp *interp)
{
  PetscFunctionBeginUser;
  if (!*interp) PetscFunctionReturn(0);
  PetscCall(VecDestroy(&(*interp)->lcell));
  PetscCall(PetscFree((*interp)->coastal));
  PetscCall(PetscFree((*interp)->reach_at));
  PetscCall(PetscFree((*interp)->reach_sets));
  PetscCall(PetscFree(*interp));
  PetscFunctionReturn(0);
}

PetscErrorCode InterpP2G(Interp in, Grid g, Particles p, PetscBool mass_only, Vec cell, Vec snow)
{
  CellField   **c;
  PetscScalar **sn = NULL;
  PetscInt      nloc, nwx = 2 * in->rx + 1, nwy = 2 * in->ry + 1;
  PetscReal    *x, *m, *dens, *hi, *conc, *vs = NULL, wx[MAXW], wy[MAXW], inv_area = 1.0 / (g->dx * g->dy);
  unsigned char reach[MAXW * MAXW];
  DM            das   = NULL;
  Vec           lsnow = NULL;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_P2G, 0, 0, 0, 0));
  PetscCall(VecZeroEntries(in->lcell));
  PetscCall(DMDAVecGetArray(g->dac, in->lcell, &c));
  if (snow) { /* the snow the particles carry, deposited with their ice's weights */
    PetscCall(VecGetDM(snow, &das));
    PetscCall(DMGetLocalVector(das, &lsnow));
    PetscCall(VecZeroEntries(lsnow));
    PetscCall(DMDAVecGetArray(das, lsnow, &sn));
    PetscCall(ParticlesGetField(p, PARTICLE_SNOW, NULL, &vs));
  }
  PetscCall(ParticlesGetLocalSize(p, &nloc));
  PetscCall(ParticlesGetField(p, PARTICLE_COOR, NULL, &x));
  PetscCall(ParticlesGetField(p, PARTICLE_MASS, NULL, &m));
  PetscCall(ParticlesGetField(p, PARTICLE_DENS, NULL, &dens));
  PetscCall(ParticlesGetField(p, PARTICLE_HI, NULL, &hi));
  PetscCall(ParticlesGetField(p, PARTICLE_CONC, NULL, &conc));
  for (PetscInt k = 0; k < nloc; k++) {
    PetscReal px = x[2 * k], py = x[2 * k + 1];
    PetscInt  i0, j0;
    PetscReal sx, sy, s, fm, area, fh, fn, fs;

    CellStencilWeights(in, g, px, py, &i0, &j0, wx, wy, &sx, &sy);
    s    = inv_area / (sx * sy);
    fm   = m[k] * s;
    area = m[k] / dens[k];
    fh   = area * s * hi[k];
    fn   = area * s * conc[k];
    fs   = vs ? vs[k] * s : 0.0;
    if (in->coastal && in->coastal[(j0 + in->ry) * g->nx + i0 + in->rx]) {
      /* only the cells the particle reaches take weight; the rest stays in its own cell */
      PetscReal kept = sx * sy;
      PetscInt  ci = i0 + in->rx, cj = j0 + in->ry;
      StencilReach(in, g, ci, cj, reach);
      for (PetscInt b = 0; b < nwy; b++) {
        PetscInt jj = Fold(j0 + b, g->ny);
        for (PetscInt a = 0; a < nwx; a++) {
          PetscInt  ii = Fold(i0 + a, g->nx);
          PetscReal w  = reach[b * nwx + a] ? wx[a] * wy[b] : 0.0;
          if (a == in->rx && b == in->ry) continue;
          kept -= w;
          c[jj][ii].M += fm * w;
          if (!mass_only) {
            c[jj][ii].hi += fh * w;
            c[jj][ii].N += fn * w;
          }
          if (sn) sn[jj][ii] += fs * w;
        }
      }
      c[cj][ci].M += fm * kept;
      if (!mass_only) {
        c[cj][ci].hi += fh * kept;
        c[cj][ci].N += fn * kept;
      }
      if (sn) sn[cj][ci] += fs * kept;
      continue;
    }
    for (PetscInt b = 0; b < nwy; b++) {
      PetscInt jj = Fold(j0 + b, g->ny);
      if (wy[b] == 0.0) continue;
      for (PetscInt a = 0; a < nwx; a++) {
        PetscInt  ii = Fold(i0 + a, g->nx);
        PetscReal w  = wx[a] * wy[b];
        c[jj][ii].M += fm * w;
        if (!mass_only) {
          c[jj][ii].hi += fh * w;
          c[jj][ii].N += fn * w;
        }
        if (sn) sn[jj][ii] += fs * w;
      }
    }
  }
  PetscCall(ParticlesRestoreField(p, PARTICLE_CONC, &conc));
  PetscCall(ParticlesRestoreField(p, PARTICLE_HI, &hi));
  PetscCall(ParticlesRestoreField(p, PARTICLE_DENS, &dens));
  PetscCall(ParticlesRestoreField(p, PARTICLE_MASS, &m));
  PetscCall(ParticlesRestoreField(p, PARTICLE_COOR, &x));
  PetscCall(DMDAVecRestoreArray(g->dac, in->lcell, &c));
  if (snow) {
    PetscCall(ParticlesRestoreField(p, PARTICLE_SNOW, &vs));
    PetscCall(DMDAVecRestoreArray(das, lsnow, &sn));
    PetscCall(VecZeroEntries(snow));
    PetscCall(DMLocalToGlobal(das, lsnow, ADD_VALUES, snow));
    PetscCall(DMRestoreLocalVector(das, &lsnow));
  }
  if (mass_only) {
    /* keep h_i, N and P of the cell field: zero only the M slot before adding */
    PetscCall(VecStrideSet(cell, 0, 0.0));
    PetscCall(DMLocalToGlobal(g->dac, in->lcell, ADD_VALUES, cell));
  } else {
    PetscCall(VecZeroEntries(cell));
    PetscCall(DMLocalToGlobal(g->dac, in->lcell, ADD_VALUES, cell));
  }
  PetscCall(PetscLogEventEnd(EV_P2G, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* Gather one staggered component at nodes (i0 + a, j0 + b), a < ni, b < nj, of which only those with
 * 0 <= i <= imax and 0 <= j <= jmax exist; the weights are normalised by the sum of those used. */
static inline PetscReal Gather(FaceField **u, PetscInt comp, PetscInt i0, PetscInt j0, PetscInt ni, PetscInt nj, PetscInt imax,
                               PetscInt jmax, const PetscReal wx[], const PetscReal wy[])
{
  PetscInt  a0 = PetscMax(0, -i0), a1 = PetscMin(ni, imax - i0 + 1), b0 = PetscMax(0, -j0), b1 = PetscMin(nj, jmax - j0 + 1);
  PetscReal s = 0, sx = 0, sy = 0;
  /* nodes outside the support are never touched: they may lie beyond the ghost region */
  while (a0 < a1 && wx[a0] == 0.0) a0++;
  while (a1 > a0 && wx[a1 - 1] == 0.0) a1--;
  while (b0 < b1 && wy[b0] == 0.0) b0++;
  while (b1 > b0 && wy[b1 - 1] == 0.0) b1--;
  for (PetscInt a = a0; a < a1; a++) sx += wx[a];
  for (PetscInt b = b0; b < b1; b++) {
    const FaceField *row = u[j0 + b] + i0;
    PetscReal        t   = 0;
    if (comp)
      for (PetscInt a = a0; a < a1; a++) t += wx[a] * row[a].v;
    else
      for (PetscInt a = a0; a < a1; a++) t += wx[a] * row[a].u;
    s += wy[b] * t;
    sy += wy[b];
  }
  return sx * sy > 0 ? s / (sx * sy) : 0.0;
}

/* Whether face (a, b) of component comp lies beside a cell the particle reaches (reach, of nwx x nwy cells): along
 * comp's own direction face a lies between stencil cells a - 1 and a. */
static inline PetscBool FaceReached(const unsigned char reach[], PetscInt comp, PetscInt a, PetscInt b, PetscInt nwx,
                                    PetscInt nwy)
{
  if (comp) return (PetscBool)((b < nwy && reach[b * nwx + a]) || (b > 0 && reach[(b - 1) * nwx + a]));
  return (PetscBool)((a < nwx && reach[b * nwx + a]) || (a > 0 && reach[b * nwx + a - 1]));
}

/* Gather as above near a coast: only the faces beside a cell the particle reaches (FaceReached()) are used. */
static inline PetscReal GatherReached(FaceField **u, PetscInt comp, PetscInt i0, PetscInt j0, PetscInt ni, PetscInt nj,
                                      PetscInt imax, PetscInt jmax, const PetscReal wx[], const PetscReal wy[],
                                      const unsigned char reach[], PetscInt nwx, PetscInt nwy)
{
  PetscReal s = 0, sw = 0;
  for (PetscInt b = PetscMax(0, -j0); b < PetscMin(nj, jmax - j0 + 1); b++) {
    if (wy[b] == 0.0) continue;
    for (PetscInt a = PetscMax(0, -i0); a < PetscMin(ni, imax - i0 + 1); a++) {
      PetscReal w = wx[a] * wy[b];
      if (w == 0.0 || !FaceReached(reach, comp, a, b, nwx, nwy)) continue;
      s += w * (comp ? u[j0 + b][i0 + a].v : u[j0 + b][i0 + a].u);
      sw += w;
    }
  }
  return sw > 0 ? s / sw : 0.0;
}

/* Gather as GatherReached (reach NULL: every node), each face weighted by its ice mass as well (-kernel_g2p mass): the
 * mean M of the cells beside it, of which the stencil's outermost faces take their inner cell alone, whatever the rank's
 * ghost region holds, so that the weights are those of any rank count. Open water's faces then carry no weight, and an
 * ice edge moves with its ice: with the kernel's weights alone it takes part of the free drift of the water beside it,
 * and its particles pile into the pack (docs/ridging.md, "The edge's particles"). Where no face of the stencil has ice,
 * the kernel's weights. */
static inline PetscReal GatherMassWeighted(FaceField **u, CellField **c, PetscInt comp, PetscInt i0, PetscInt j0, PetscInt ni,
                                           PetscInt nj, PetscInt imax, PetscInt jmax, const PetscReal wx[], const PetscReal wy[],
                                           const unsigned char *reach, PetscInt nwx, PetscInt nwy, PetscInt ncx, PetscInt ncy)
{
  PetscReal s = 0, sw = 0, s0 = 0, sw0 = 0;
  for (PetscInt b = PetscMax(0, -j0); b < PetscMin(nj, jmax - j0 + 1); b++) {
    if (wy[b] == 0.0) continue;
    for (PetscInt a = PetscMax(0, -i0); a < PetscMin(ni, imax - i0 + 1); a++) {
      PetscInt  i = i0 + a, j = j0 + b, n = 0, along = comp ? b : a, nalong = comp ? nj : ni;
      PetscReal w = wx[a] * wy[b], mf = 0, val;
      if (w == 0.0 || (reach && !FaceReached(reach, comp, a, b, nwx, nwy))) continue;
      /* the cells before and after the face along comp's direction: (i - 1, j) and (i, j) for U, (i, j - 1) and (i, j) for V */
      if (along > 0 && (comp ? j > 0 : i > 0)) mf += comp ? c[j - 1][i].M : c[j][i - 1].M, n++;
      if (along < nalong - 1 && (comp ? j < ncy : i < ncx)) mf += c[j][i].M, n++;
      if (n) mf /= n;
      val = comp ? u[j][i].v : u[j][i].u;
      s += w * mf * val;
      sw += w * mf;
      s0 += w * val;
      sw0 += w;
    }
  }
  if (sw > 0) return s / sw;
  return sw0 > 0 ? s0 / sw0 : 0.0;
}

PetscErrorCode InterpG2P(Interp in, Grid g, Vec U, Vec cell, Particles p)
{
  Vec           lu;
  FaceField   **u;
  CellField   **cc = NULL;
  PetscInt      nloc, nc = 2 * in->rx + 1, nf = 2 * in->rx + 2, mc = 2 * in->ry + 1, mf = 2 * in->ry + 2;
  PetscReal    *x, *v, wxc[MAXW], wxf[MAXW], wyc[MAXW], wyf[MAXW], wh[2 * MAXW];
  unsigned char reach[MAXW * MAXW];

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_G2P, 0, 0, 0, 0));
  PetscCall(DMGetLocalVector(g->dak, &lu));
  PetscCall(DMGlobalToLocal(g->dak, U, INSERT_VALUES, lu));
  PetscCall(DMDAVecGetArrayRead(g->dak, lu, &u));
  if (in->g2p == G2P_MASS) {
    PetscCall(DMGlobalToLocal(g->dac, cell, INSERT_VALUES, in->lcell));
    PetscCall(DMDAVecGetArrayRead(g->dac, in->lcell, &cc));
  }
  PetscCall(ParticlesGetLocalSize(p, &nloc));
  PetscCall(ParticlesGetField(p, PARTICLE_COOR, NULL, &x));
  PetscCall(ParticlesGetField(p, PARTICLE_VEL, NULL, &v));
  for (PetscInt k = 0; k < nloc; k++) {
    PetscReal px = x[2 * k], py = x[2 * k + 1];
    PetscInt  i0, j0;
    StencilOrigin(in, g, px, py, &i0, &j0);
    /* U lives at (i dx, (j+1/2) dy), V at ((i+1/2) dx, j dy) */
    /* faces and centres interleave at half spacing: one recurrence gives both sets */
    KernelWeights1D(i0 * g->dx, 0.5 * g->dx, nf + nc, px, in->h0, in->support, wh);
    for (PetscInt a = 0; a < nf; a++) wxf[a] = wh[2 * a];
    for (PetscInt a = 0; a < nc; a++) wxc[a] = wh[2 * a + 1];
    KernelWeights1D(j0 * g->dy, 0.5 * g->dy, mf + mc, py, in->h0, in->support, wh);
    for (PetscInt b = 0; b < mf; b++) wyf[b] = wh[2 * b];
    for (PetscInt b = 0; b < mc; b++) wyc[b] = wh[2 * b + 1];
    if (in->g2p == G2P_MASS) {
      PetscBool coast = (PetscBool)(in->coastal && in->coastal[(j0 + in->ry) * g->nx + i0 + in->rx]);
      if (coast) StencilReach(in, g, i0 + in->rx, j0 + in->ry, reach);
      v[2 * k] =
          GatherMassWeighted(u, cc, 0, i0, j0, nf, mc, g->nx, g->ny - 1, wxf, wyc, coast ? reach : NULL, nc, mc, g->nx, g->ny);
      v[2 * k + 1] =
          GatherMassWeighted(u, cc, 1, i0, j0, nc, mf, g->nx - 1, g->ny, wxc, wyf, coast ? reach : NULL, nc, mc, g->nx, g->ny);
    } else if (in->coastal && in->coastal[(j0 + in->ry) * g->nx + i0 + in->rx]) {
      StencilReach(in, g, i0 + in->rx, j0 + in->ry, reach);
      v[2 * k]     = GatherReached(u, 0, i0, j0, nf, mc, g->nx, g->ny - 1, wxf, wyc, reach, nc, mc);
      v[2 * k + 1] = GatherReached(u, 1, i0, j0, nc, mf, g->nx - 1, g->ny, wxc, wyf, reach, nc, mc);
    } else {
      v[2 * k]     = Gather(u, 0, i0, j0, nf, mc, g->nx, g->ny - 1, wxf, wyc);
      v[2 * k + 1] = Gather(u, 1, i0, j0, nc, mf, g->nx - 1, g->ny, wxc, wyf);
    }
  }
  PetscCall(ParticlesRestoreField(p, PARTICLE_VEL, &v));
  PetscCall(ParticlesRestoreField(p, PARTICLE_COOR, &x));
  if (in->g2p == G2P_MASS) PetscCall(DMDAVecRestoreArrayRead(g->dac, in->lcell, &cc));
  PetscCall(DMDAVecRestoreArrayRead(g->dak, lu, &u));
  PetscCall(DMRestoreLocalVector(g->dak, &lu));
  PetscCall(PetscLogEventEnd(EV_G2P, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

void StencilReach(Interp in, Grid g, PetscInt ci, PetscInt cj, unsigned char reach[])
{
  const PetscInt i = ci - in->rxs, j = cj - in->rys;
  if (in->reach_at && i >= 0 && i < in->rxm && j >= 0 && j < in->rym && in->reach_at[j * in->rxm + i] >= 0) {
    memcpy(reach, in->reach_sets + in->reach_at[j * in->rxm + i], (size_t)(2 * in->rx + 1) * (2 * in->ry + 1));
    return;
  }
  StencilReachCompute(in, g, ci, cj, reach);
}

static void StencilReachCompute(Interp in, Grid g, PetscInt ci, PetscInt cj, unsigned char reach[])
{
  const PetscInt nwx = 2 * in->rx + 1, nwy = 2 * in->ry + 1, rx = in->rx, ry = in->ry;
  for (PetscInt d = 0; d <= PetscMax(rx, ry) * 2; d++) /* by distance from the centre, so both predecessors are known */
    for (PetscInt b = 0; b < nwy; b++) {
      PetscInt db = PetscAbsInt(b - ry), da = d - db, sb = b > ry ? -1 : 1;
      if (da < 0 || da > rx) continue;
      for (PetscInt s = -1; s <= 1; s += 2) {
        PetscInt a = rx + s * da;
        if (s > 0 && da == 0) continue; /* the column of the centre once */
        if (!d)
          reach[b * nwx + a] = 1;
        else {
          PetscBool from     = (PetscBool)((da && reach[b * nwx + a - s]) || (db && reach[(b + sb) * nwx + a]));
          reach[b * nwx + a] = (unsigned char)(from && !LandFolded(g, ci - rx + a, cj - ry + b));
        }
      }
    }
}

PetscErrorCode InterpGetSmoothingLength(Interp in, PetscReal *h0)
{
  PetscFunctionBeginUser;
  *h0 = in->h0;
  PetscFunctionReturn(0);
}

PetscErrorCode InterpGetStencilSize(Interp in, PetscInt *nx, PetscInt *ny)
{
  PetscFunctionBeginUser;
  *nx = 2 * in->rx + 1;
  *ny = 2 * in->ry + 1;
  PetscFunctionReturn(0);
}

PetscErrorCode InterpSetDensityMethod(Interp in, DensityMethod d)
{
  PetscFunctionBeginUser;
  in->density = d;
  PetscFunctionReturn(0);
}

PetscErrorCode InterpView(Interp in, JSONWriter *w)
{
  PetscFunctionBeginUser;
  if (w) {
    if (in->g2p != G2P_PAPER) PetscCall(OutputJSONString(w, "g2p_weights", G2PWeightsNames[in->g2p]));
    if (in->density == DENSITY_SPH && (in->sph_check_factor > 0 || in->sph_check_mean > 0)) {
      PetscCall(OutputJSONReal(w, "sph_grid_density_factor_max", in->sph_factor_peak));
      PetscCall(OutputJSONReal(w, "sph_grid_density_mean_log_max", in->sph_mean_peak));
    }
    if (in->fit_status != INIT_FIT_NONE) {
      PetscCall(OutputJSONString(w, "init_fit", in->fit_status == INIT_FIT_FITTED ? "fitted" : "rejected"));
      PetscCall(OutputJSONReal(w, "init_fit_misfit_cell_values", in->fit_misfit0));
      PetscCall(OutputJSONReal(w, "init_fit_misfit", in->fit_misfit));
      PetscCall(OutputJSONReal(w, "init_fit_min", in->fit_min));
      PetscCall(OutputJSONReal(w, "init_fit_max", in->fit_max));
      PetscCall(OutputJSONInt(w, "init_fit_iterations", in->fit_its));
      PetscCall(OutputJSONString(w, "init_fit_solve", in->fit_converged ? "converged" : "not converged"));
    }
    PetscFunctionReturn(0);
  }
  if (in->fit_status == INIT_FIT_FITTED)
    PetscCall(PetscPrintf(in->comm,
                          "  initial concentration: fitted (-ice_init_fit), its first deposit within %.1e of the given field "
                          "(the cell values' %.1e)\n",
                          (double)in->fit_misfit, (double)in->fit_misfit0));
  else if (in->fit_status == INIT_FIT_REJECTED && !in->fit_converged)
    PetscCall(PetscPrintf(in->comm,
                          "  initial concentration: the given cell values, deposited within %.1e of them; the fit "
                          "(-ice_init_fit) did not converge in %" PetscInt_FMT " iterations (-ice_init_fit_ksp_*)\n",
                          (double)in->fit_misfit0, in->fit_its));
  else if (in->fit_status == INIT_FIT_REJECTED)
    PetscCall(PetscPrintf(in->comm,
                          "  initial concentration: the given cell values, deposited within %.1e of them; the fit "
                          "(-ice_init_fit) would need values in [%.3f, %.3f], outside (0, 1]\n",
                          (double)in->fit_misfit0, (double)in->fit_min, (double)in->fit_max));
  PetscFunctionReturn(0);
}
