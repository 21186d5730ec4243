/* Gaussian kernel interpolation between particles and the grid (Eqs. 6-9, 13, 14, 16).
 *
 * W(r) = exp(-|r|^2 / h0^2) / (pi h0^2) is separable, so a particle's stencil weights cost
 * 2 (2R+1) exponentials instead of (2R+1)^2. Weights are truncated at |dx|, |dy| <= support h0
 * (a square support). A particle's deposit weights are normalised to sum to exactly 1 / (dx dy)
 * over the stencil, which makes P2G conserve mass to round-off; in the interior the discrete sum
 * differs from the continuous normalisation 1/(pi h0^2) by about 2e-4.
 * At a closed wall the kernel's tail beyond the wall is folded back onto the mirror-image cell
 * inside (cell -1-i for cell i beyond the wall), so nothing is lost and a uniform cover stays
 * uniform up to the wall. G2P normalises by the sum of the weights of the faces actually used.
 *
 * At a coast (land cells of the mask) a particle's kernel reaches only the sea cells it can reach: those joined to its
 * own cell by a monotone (staircase) path of sea cells, edge to edge, inside the stencil. The relation is symmetric,
 * so no weight crosses a wall of land or a diagonal gap. The weight the kernel would have put on land or on sea it
 * cannot reach stays in the particle's own cell: the deposit still sums to the particle's mass, and, since the
 * particles of a uniform cover sit symmetrically in their cells, what a cell keeps of its own particles equals what it
 * misses of the particles it cannot reach, so a uniform cover deposits a uniform field up to every coast
 * (docs/pic-core.md). G2P and the grid-mediated density read only the faces and cells the particle reaches. */
#ifndef ICEPIC_INTERP_H
#define ICEPIC_INTERP_H

#include "grid.h"
#include "particles.h"
#include "output.h"

typedef enum { DENSITY_GRID, DENSITY_SPH } DensityMethod;
PETSC_INTERN const char *const DensityMethods[];
typedef enum { G2P_PAPER, G2P_MASS } G2PWeights;
PETSC_INTERN const char *const G2PWeightsNames[];

typedef enum { INIT_FIT_NONE, INIT_FIT_FITTED, INIT_FIT_REJECTED } InitFitStatus;

typedef struct _n_Interp *Interp; /* the body: src/interp_impl.h */

PETSC_INTERN PetscErrorCode InterpCreate(MPI_Comm, Interp *);
PETSC_INTERN PetscErrorCode InterpSetFromOptions(Interp, Grid);
/* Call after GridSetUp(grid, interp->rx > ry ? ...); see InterpStencilWidth(). */
PETSC_INTERN PetscErrorCode InterpSetUp(Interp, Grid);
PETSC_INTERN PetscErrorCode InterpDestroy(Interp *);
PETSC_INTERN PetscInt       InterpStencilWidth(Interp);
/* Refuses a kernel wider than the thinnest rank's patch (GridThinnestPatch()), naming the largest -kernel_h0 that fits. */
PETSC_INTERN PetscErrorCode InterpCheckPatch(Interp, Grid, PetscInt thinnest);

/* 1D truncated Gaussian weights at nodes x0 + a*h for a = 0..n-1; returns their sum.
 * Along equally spaced nodes the Gaussian obeys w(a+1) = w(a) r(a), r(a+1) = r(a) exp(-2 h^2/h0^2),
 * so a stencil costs three exponentials however wide it is. */
static inline PetscReal KernelWeights1D(PetscReal x0, PetscReal h, PetscInt n, PetscReal x, PetscReal h0, PetscReal support,
                                        PetscReal w[])
{
  const PetscReal inv = 1.0 / (h0 * h0), cut = support * h0, d0 = x0 - x;
  const PetscReal G  = PetscExpReal(-2.0 * h * h * inv);
  PetscReal       wa = PetscExpReal(-d0 * d0 * inv), r = PetscExpReal(-(2.0 * d0 * h + h * h) * inv), s = 0;
  for (PetscInt a = 0; a < n; a++) {
    PetscReal d = d0 + a * h;
    w[a]        = PetscAbsReal(d) <= cut ? wa : 0.0;
    s += w[a];
    wa *= r;
    r *= G;
  }
  return s;
}

/* P2G: deposit M = sum m_k W, h_i (Eq. 8) and N (Eq. 9) into the cell field (a global vector of
 * grid->dac), then P (Eq. 5) is left for the caller. With mass_only, only M is deposited. With snow (a global vector of
 * a one-dof DMDA of grid->dac's layout; NULL where the particles carry none), also the snow volume per area of cell,
 * sum V_s,k W (m), with the same weights as the ice's mass, so that each deposits exactly what its particles carry. */
PETSC_INTERN PetscErrorCode InterpP2G(Interp, Grid, Particles, PetscBool mass_only, Vec cell, Vec snow);
/* G2P (Eqs. 13, 14): particle velocities from the face velocities (a global vector of grid->dau). */
PETSC_INTERN PetscErrorCode InterpG2P(Interp, Grid, Vec U, Vec cell, Particles);
/* Particle mass density M_k (Eq. 16). The grid-mediated estimate deposits the particles' mass on the M slot of cell
 * and gathers it back with the same kernel; the SPH sum needs only the particles. */
PETSC_INTERN PetscErrorCode InterpDensity(Interp, Grid, Particles, Vec cell);
/* The smoothing length h0 of the grid operations (m), the stencil's extent (cells a side), and the density method (which
 * a benchmark switches). */
PETSC_INTERN PetscErrorCode InterpGetSmoothingLength(Interp, PetscReal *h0);
PETSC_INTERN PetscErrorCode InterpGetStencilSize(Interp, PetscInt *nx, PetscInt *ny);
PETSC_INTERN PetscErrorCode InterpSetDensityMethod(Interp, DensityMethod);
/* Its part of the run summary: with a JSONWriter the SPH check's figures and the initial fit's, otherwise the fit's line
 * of the text summary. */
PETSC_INTERN PetscErrorCode InterpView(Interp, JSONWriter *);
/* With the SPH density and -kernel_sph_check_factor: the SPH density of each particle against the grid-mediated one
 * gathered from cell (a P2G of the same positions); stops the run at time t past the factor. Nothing otherwise. */
PETSC_INTERN PetscErrorCode InterpCheckSPH(Interp, Grid, Particles, Vec cell, PetscReal t);
/* The particles' density0 as the density method measures it at the start: for the SPH sum, the sum itself with the
 * initial smoothing lengths (the SPH density is m_k / A_k(0) times the sum over its value then); for the grid-mediated
 * density, m_k / A_k(0) as set by the particles. Call once, on the initial particles (a restart reads it back). */
PETSC_INTERN PetscErrorCode InterpDensityStart(Interp, Grid, Particles);

/* With -ice_init_fit and a concentration given cell by cell: the particles' concentrations (and with them their mass
 * and density) such that the first deposit of N is the given field on every cell that holds particles, to the
 * solver's rounding; rejected (the cell values kept) where the solution leaves (0, 1]. Call on the initial particles
 * before InterpDensityStart(). */
PETSC_INTERN PetscErrorCode InterpFitInitial(Interp, Grid, Particles);

#endif
