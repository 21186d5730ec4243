/* The interpolation's private header: what its files share (interp.c: the kernel's stencil, P2G and G2P; density.c:
 * Eq. 16's densities and their check; fit.c: the initial concentration's fit). */
#ifndef ICEPIC_INTERP_IMPL_H
#define ICEPIC_INTERP_IMPL_H

#include "interp.h"
#include "options.h"
#include "log.h"

struct _n_Interp {
  MPI_Comm       comm;
  PetscReal      h0;      /* smoothing length of the grid operations (m); the paper's (dx + dy)/2 */
  PetscReal      support; /* truncation radius, in units of h0 */
  G2PWeights     g2p;     /* -kernel_g2p */
  PetscInt       rx, ry;  /* stencil half-widths (cells) */
  DensityMethod  density;
  PetscReal      sph_check_factor; /* -kernel_sph_check_factor: largest factor between the SPH and grid densities; 0 off */
  PetscReal      sph_check_mean;   /* -kernel_sph_check_mean: largest mass-weighted mean |ln(SPH / grid)|; 0 off */
  PetscReal      sph_factor_peak;  /* the largest factor between them seen in the run (1 without the check) */
  PetscReal      sph_mean_peak;    /* the largest mean |ln(SPH / grid)| seen in the run (0 without the check) */
  InitFitStatus  fit_status;       /* -ice_init_fit: not tried (no cell-wise field), fitted, or rejected */
  PetscReal      fit_misfit0;      /* largest |deposit - given N| of the particles carrying the cell values */
  PetscReal      fit_misfit;       /* the same for the particles' concentrations as used */
  PetscReal      fit_min, fit_max; /* range of the fitted concentrations */
  PetscInt       fit_its;          /* its linear iterations */
  PetscBool      fit_converged;    /* whether its linear solve converged */
  Vec            lcell;            /* ghosted work vector of the cell DMDA */
  char          *coastal;          /* nx*ny flags, the same on every rank: the cell's stencil (and its faces) meets land; NULL
                            without land */
  PetscInt      *reach_at;         /* the coastal cells of the rank's ghosted patch: the offset of each one's reachable set
                                     in reach_sets (-1 for a cell that is not coastal), by cell of [rxs, rxs + rxm) x
                                     [rys, rys + rym); NULL without land */
  unsigned char *reach_sets;       /* StencilReach() of each, made once: it depends on the mask alone */
  PetscInt       rxs, rys, rxm, rym;
};

#define MAXW 64 /* longest 1D stencil */

/* Mirror a cell index beyond a closed wall back inside: -1 -> 0, -2 -> 1, n -> n-1, ... */
static inline PetscInt Fold(PetscInt i, PetscInt n)
{
  if (i < 0) return -1 - i;
  if (i >= n) return 2 * n - 1 - i;
  return i;
}

/* Land of the grid seen through the walls' mirrors: the stencil beyond a closed wall is the mirror image inside it. */
static inline PetscBool LandFolded(Grid g, PetscInt i, PetscInt j)
{
  return GridLand(g, Fold(i, g->nx), Fold(j, g->ny));
}

/* The first cell (i0, j0) of the kernel stencil of the particle at (px, py): its cell less the half-widths. */
static inline void StencilOrigin(Interp in, Grid g, PetscReal px, PetscReal py, PetscInt *i0, PetscInt *j0)
{
  PetscInt ci, cj;
  GridCellOf(g, px, py, &ci, &cj);
  *i0 = ci - in->rx;
  *j0 = cj - in->ry;
}

/* The kernel weights of the cell centres of that stencil, wx by column and wy by row, and their sums. */
static inline void CellStencilWeights(Interp in, Grid g, PetscReal px, PetscReal py, PetscInt *i0, PetscInt *j0, PetscReal wx[],
                                      PetscReal wy[], PetscReal *sx, PetscReal *sy)
{
  StencilOrigin(in, g, px, py, i0, j0);
  *sx = KernelWeights1D((*i0 + 0.5) * g->dx, g->dx, 2 * in->rx + 1, px, in->h0, in->support, wx);
  *sy = KernelWeights1D((*j0 + 0.5) * g->dy, g->dy, 2 * in->ry + 1, py, in->h0, in->support, wy);
}

/* The cells of the stencil of cell (ci, cj) that its particles reach: reach[b * nwx + a] for cell (ci - rx + a,
 * cj - ry + b), 1 where a monotone path of sea cells, edge to edge, joins it to (ci, cj). A path that only steps away
 * from the centre is the same path read backwards from the other end, so the relation is symmetric, which the
 * uniformity of the deposit at coasts rests on. The centre always counts, so that a particle's mass is never lost. */
PETSC_INTERN void StencilReach(Interp, Grid, PetscInt ci, PetscInt cj, unsigned char reach[]);

#endif
