static const char help[] =
    "Benchmark of IcePIC's ILU with a fill level a row (-momentum_asm_band_split rows) against PETSc's ILU(k), on one\n"
    "momentum matrix saved by a run with -ksp_view_pmat binary:FILE. Prints the median time of a factorisation and of\n"
    "a triangular solve (ms) and the residual reduction of one application.\n"
    "Run: build/bench_ilu -f FILE [-matrix_index 0 -mx 81 -band_edges 48,66 -band_levels 0,2,5 -petsc_levels 5\n"
    "     -bench_reps 21]\n";

#include <petsc.h>
#include "bandilu.h"
#include "log.h"

static int CompareReal(const void *a, const void *b)
{
  PetscReal x = *(const PetscReal *)a, y = *(const PetscReal *)b;
  return (x > y) - (x < y);
}

/* Median factorisation and solve times (s) of pc over reps, with the residual reduction |b - A M^-1 b| / |b|. */
static PetscErrorCode TimePC(PC pc, Mat A, Vec b, PetscInt reps, PetscReal *tf, PetscReal *ts, PetscReal *red)
{
  PetscReal f[101], s[101], nb, nr;
  Vec       x, r;

  PetscFunctionBeginUser;
  PetscCall(VecDuplicate(b, &x));
  PetscCall(VecDuplicate(b, &r));
  PetscCall(PCSetUp(pc)); /* the symbolic factorisation, once */
  for (PetscInt k = 0; k < reps; k++) {
    PetscReal t0;
    PetscCall(MatScale(A, -1.0)); /* a new state of the matrix, the same work: the PC factors it again */
    t0 = MPI_Wtime();
    PetscCall(PCSetUp(pc));
    f[k] = MPI_Wtime() - t0;
    t0   = MPI_Wtime();
    PetscCall(PCApply(pc, b, x));
    s[k] = MPI_Wtime() - t0;
  }
  qsort(f, reps, sizeof(PetscReal), CompareReal);
  qsort(s, reps, sizeof(PetscReal), CompareReal);
  *tf = f[reps / 2], *ts = s[reps / 2];
  PetscCall(PetscInfo(pc, "fastest factorisation %g ms, solve %g ms\n", 1e3 * f[0], 1e3 * s[0]));
  PetscCall(MatMult(A, x, r));
  PetscCall(VecAYPX(r, -1.0, b));
  PetscCall(VecNorm(r, NORM_2, &nr));
  PetscCall(VecNorm(b, NORM_2, &nb));
  *red = nr / nb;
  PetscCall(VecDestroy(&x));
  PetscCall(VecDestroy(&r));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  char        file[PETSC_MAX_PATH_LEN] = "";
  PetscInt    index = 0, mx = 81, edges[16], levels[17], ne = 16, nl = 17, plevels = 5, reps = 21, n, *level;
  PetscViewer viewer;
  Mat         A;
  Vec         b;
  PC          pc;
  PetscReal   tf, ts, red;
  PetscMPIInt size;
  PetscBool   set;

  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
  PetscCall(LogRegister());
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  PetscCheck(size == 1, PETSC_COMM_WORLD, PETSC_ERR_SUP, "The ILU benchmark runs on one rank");
  edges[0] = 48, edges[1] = 66, levels[0] = 0, levels[1] = 2, levels[2] = 5;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "ILU benchmark", NULL);
  PetscCall(PetscOptionsString("-f", "Matrices saved with -ksp_view_pmat binary:FILE", NULL, file, file, sizeof(file), NULL));
  PetscCall(PetscOptionsInt("-matrix_index", "Which matrix of the file (from 0)", NULL, index, &index, NULL));
  PetscCall(PetscOptionsInt("-mx", "Nodes in a grid row (cell columns + 1)", NULL, mx, &mx, NULL));
  PetscCall(PetscOptionsIntArray("-band_edges", "Node columns where the bands meet", NULL, edges, &ne, &set));
  if (!set) ne = 2;
  PetscCall(PetscOptionsIntArray("-band_levels", "Fill level of each band, west to east", NULL, levels, &nl, &set));
  if (!set) nl = 3;
  PetscCall(PetscOptionsInt("-petsc_levels", "Level of PETSc's ILU(k) of the whole matrix, for comparison", NULL, plevels,
                            &plevels, NULL));
  PetscCall(PetscOptionsInt("-bench_reps", "Repetitions, in [1, 101]", NULL, reps, &reps, NULL));
  PetscOptionsEnd();
  PetscCheck(file[0], PETSC_COMM_WORLD, PETSC_ERR_USER_INPUT,
             "Option -f: give the file of matrices (-ksp_view_pmat binary:FILE)");
  PetscCheck(nl == ne + 1, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG,
             "Option -band_levels has %" PetscInt_FMT " values; it needs one more than the %" PetscInt_FMT " of -band_edges", nl,
             ne);
  PetscCheck(reps >= 1 && reps <= 101, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
             "Option -bench_reps %" PetscInt_FMT " is not in [1, 101]", reps);
  PetscCall(PetscViewerBinaryOpen(PETSC_COMM_WORLD, file, FILE_MODE_READ, &viewer));
  PetscCall(MatCreate(PETSC_COMM_WORLD, &A));
  PetscCall(MatSetType(A, MATSEQBAIJ));
  PetscCall(MatSetBlockSize(A, 2));
  for (PetscInt k = 0; k <= index; k++) PetscCall(MatLoad(A, viewer));
  PetscCall(PetscViewerDestroy(&viewer));
  PetscCall(MatCreateVecs(A, &b, NULL));
  PetscCall(VecSetRandom(b, NULL));
  PetscCall(MatGetLocalSize(A, &n, NULL));
  n /= 2;
  PetscCheck(n % mx == 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_SIZ,
             "Option -mx %" PetscInt_FMT " does not divide the %" PetscInt_FMT " nodes", mx, n);
  PetscCall(PetscMalloc1(n, &level));
  for (PetscInt r = 0; r < n; r++) {
    PetscInt k = 0;
    while (k < ne && r % mx >= edges[k]) k++;
    level[r] = levels[k];
  }
  PetscCall(PCCreate(PETSC_COMM_WORLD, &pc));
  PetscCall(PCSetOperators(pc, A, A));
  PetscCall(PCSetBandILU(pc, n, level));
  PetscCall(TimePC(pc, A, b, reps, &tf, &ts, &red));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "IcePIC's ILU, levels by band: factorisation %.3f ms, solve %.3f ms, residual %.3e\n",
                        1e3 * tf, 1e3 * ts, red));
  PetscCall(PCDestroy(&pc));
  PetscCall(PCCreate(PETSC_COMM_WORLD, &pc));
  PetscCall(PCSetOperators(pc, A, A));
  PetscCall(PCSetType(pc, PCILU));
  PetscCall(PCFactorSetLevels(pc, plevels));
  PetscCall(TimePC(pc, A, b, reps, &tf, &ts, &red));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "PETSc's ILU(%" PetscInt_FMT ") everywhere: factorisation %.3f ms, solve %.3f ms, residual %.3e\n",
                        plevels, 1e3 * tf, 1e3 * ts, red));
  for (PetscInt r = 0; r < n; r++) level[r] = plevels;
  PetscCall(PCDestroy(&pc));
  PetscCall(PCCreate(PETSC_COMM_WORLD, &pc));
  PetscCall(PCSetOperators(pc, A, A));
  PetscCall(PCSetBandILU(pc, n, level));
  PetscCall(TimePC(pc, A, b, reps, &tf, &ts, &red));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "IcePIC's ILU(%" PetscInt_FMT ") everywhere: factorisation %.3f ms, solve %.3f ms, residual %.3e\n",
                        plevels, 1e3 * tf, 1e3 * ts, red));
  PetscCall(PCDestroy(&pc));
  PetscCall(PetscFree(level));
  PetscCall(VecDestroy(&b));
  PetscCall(MatDestroy(&A));
  PetscCall(PetscFinalize());
  return 0;
}
