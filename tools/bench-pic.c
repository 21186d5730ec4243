static const char help[] = "Benchmark of the PIC kernels: P2G, G2P and both density estimates, in ns per particle.\n"
                           "Run: build/bench_pic [-grid_nx 512 -grid_ny 512 -particles_per_cell 2 -bench_reps 5]\n";

/* Times each kernel of the PIC cycle on a uniform ice cover with jittered particles, in cell order
 * and in a random order, and prints the median of -bench_reps repetitions. */
#include "icepic_impl.h"

static int CompareReal(const void *a, const void *b)
{
  PetscReal x = *(const PetscReal *)a, y = *(const PetscReal *)b;
  return (x > y) - (x < y);
}

typedef enum { K_P2G, K_P2G_MASS, K_G2P, K_DENS_GRID, K_DENS_SPH, K_COUNT } Kernel;
static const char *KernelNames[] = {"P2G (M, h_i, N)", "P2G (M only)", "G2P (U, V)", "density, grid-mediated",
                                    "density, SPH sum"};

static PetscErrorCode TimeKernel(IcePIC ip, Kernel k, PetscInt reps, PetscReal *median)
{
  PetscReal t[64];

  PetscFunctionBeginUser;
  for (PetscInt r = 0; r < reps; r++) {
    PetscReal t0;
    PetscCallMPI(MPI_Barrier(ip->comm));
    t0 = MPI_Wtime();
    switch (k) {
    case K_P2G:
      PetscCall(InterpP2G(ip->interp, ip->grid, ip->particles, PETSC_FALSE, ip->cell, ip->snow));
      break;
    case K_P2G_MASS:
      PetscCall(InterpP2G(ip->interp, ip->grid, ip->particles, PETSC_TRUE, ip->cell, NULL));
      break;
    case K_G2P: {
      Vec U;
      PetscCall(MomentumGetVelocity(ip->momentum, &U));
      PetscCall(InterpG2P(ip->interp, ip->grid, U, ip->cell, ip->particles));
    } break;
    case K_DENS_GRID:
      PetscCall(InterpSetDensityMethod(ip->interp, DENSITY_GRID));
      PetscCall(InterpDensity(ip->interp, ip->grid, ip->particles, ip->cell));
      break;
    case K_DENS_SPH:
      PetscCall(InterpSetDensityMethod(ip->interp, DENSITY_SPH));
      PetscCall(InterpDensity(ip->interp, ip->grid, ip->particles, ip->cell));
      break;
    default:
      break;
    }
    PetscCallMPI(MPI_Barrier(ip->comm));
    t[r] = MPI_Wtime() - t0;
  }
  qsort(t, reps, sizeof(PetscReal), CompareReal);
  *median = t[reps / 2];
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  IcePIC      ip;
  PetscInt    reps = 5, nloc, snx, sny, ng, ppc;
  PetscMPIInt size;
  PetscReal   res[2][K_COUNT];

  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
  PetscCall(IcePICInitialize());
  /* defaults of the benchmark: 512 x 512 cells of 400 m, 2 x 2 particles per cell, no solve */
  PetscCall(PetscOptionsInsertString(NULL, "-momentum_type prescribed -prescribed_velocity rotation -prescribed_omega 1e-5 "
                                           "-prescribed_center 102400,102400 -output_fields 0 -particles_jitter 0.8"));
  PetscCall(PetscOptionsInsertString(NULL, "-grid_nx 512 -grid_ny 512 -grid_lx 204800 -grid_ly 204800"));
  PetscCall(PetscOptionsInsertArgs(NULL, argc, argv)); /* the command line wins */
  PetscOptionsBegin(PETSC_COMM_WORLD, "bench_", "Benchmark", NULL);
  PetscCall(
      PetscOptionsInt("-reps", "Repetitions of each kernel (1), in [1, 64]; the median is reported", NULL, reps, &reps, NULL));
  PetscOptionsEnd();
  reps = PetscMin(PetscMax(reps, 1), 64);
  PetscCall(IcePICCreate(PETSC_COMM_WORLD, &ip));
  PetscCall(IcePICSetFromOptions(ip));
  PetscCall(IcePICSetUp(ip));
  PetscCall(MomentumStep(ip->momentum, 1.0, &(PetscReal){0}, &(PetscBool){PETSC_TRUE})); /* fills the prescribed U */
  PetscCallMPI(MPI_Comm_size(ip->comm, &size));
  PetscCall(ParticlesGetLocalSize(ip->particles, &nloc));
  PetscCall(ParticlesGetCounts(ip->particles, &ng, NULL));
  PetscCall(ParticlesGetPerCell(ip->particles, &ppc));
  PetscCall(InterpGetStencilSize(ip->interp, &snx, &sny));
  PetscCall(PetscPrintf(ip->comm,
                        "bench_pic: %" PetscInt_FMT " particles (%" PetscInt_FMT " x %" PetscInt_FMT
                        " per cell) on %" PetscInt_FMT " x %" PetscInt_FMT " cells, %d rank(s), kernel stencil %" PetscInt_FMT
                        " x %" PetscInt_FMT ", median of %" PetscInt_FMT "\n",
                        ng, ppc, ppc, ip->grid->nx, ip->grid->ny, size, snx, sny, reps));
  for (PetscInt order = 0; order < 2; order++) {
    if (order == 1) {
      /* a random order: what the kernels meet if particles are never sorted */
      PetscInt *perm;
      PetscCall(PetscMalloc1(nloc, &perm));
      for (PetscInt k = 0; k < nloc; k++) perm[k] = k;
      srand(12345);
      for (PetscInt k = nloc - 1; k > 0; k--) {
        PetscInt j = rand() % (k + 1), t = perm[k];
        perm[k] = perm[j];
        perm[j] = t;
      }
      PetscCall(ParticlesSortByCell(ip->particles, ip->grid, perm));
      PetscCall(PetscFree(perm));
    }
    for (PetscInt k = 0; k < K_COUNT; k++) PetscCall(TimeKernel(ip, (Kernel)k, reps, &res[order][k]));
  }
  {
    PetscReal t0, tsort;
    t0 = MPI_Wtime();
    PetscCall(ParticlesSortByCell(ip->particles, ip->grid, NULL));
    tsort = MPI_Wtime() - t0;
    PetscCall(
        PetscPrintf(ip->comm, "  %-24s %10s %12s %10s %12s\n", "kernel", "sorted s", "ns/particle", "random s", "ns/particle"));
    for (PetscInt k = 0; k < K_COUNT; k++)
      PetscCall(PetscPrintf(ip->comm, "  %-24s %10.4f %12.1f %10.4f %12.1f\n", KernelNames[k], (double)res[0][k],
                            (double)(1e9 * res[0][k] / ng), (double)res[1][k], (double)(1e9 * res[1][k] / ng)));
    PetscCall(
        PetscPrintf(ip->comm, "  %-24s %10.4f %12.1f\n", "sort by cell (one pass)", (double)tsort, (double)(1e9 * tsort / ng)));
  }
  PetscCall(IcePICDestroy(&ip));
  PetscCall(PetscFinalize());
  return 0;
}
