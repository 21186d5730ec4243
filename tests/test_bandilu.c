static const char help[] =
    "Unit tests of IcePIC's ILU in 2 x 2 blocks with a fill level a block row: PETSc's ILU(k) where the "
    "levels agree, the exact LU where they allow all fill, a zero pivot reported as a failed solve; the factors in\n"
    "double to 1e-12, in single precision (the default) to 1e-6.\n";

#include <petsc.h>
#include "unit.h"
#include "bandilu.h"
#include "log.h"

/* A non-symmetric matrix in 2 x 2 blocks on an m x m grid of nodes, coupled to the 3 x 3 nodes about each, as the
 * momentum rows are; diagonally dominant unless zero_row >= 0, whose diagonal block is then zero. */
static PetscErrorCode GridMatrix(PetscInt m, PetscInt zero_row, Mat *A)
{
  PetscRandom rnd;

  PetscFunctionBeginUser;
  PetscCall(MatCreateSeqBAIJ(PETSC_COMM_SELF, 2, 2 * m * m, 2 * m * m, 9, NULL, A));
  PetscCall(PetscRandomCreate(PETSC_COMM_SELF, &rnd));
  PetscCall(PetscRandomSetInterval(rnd, -1.0, 1.0));
  for (PetscInt j = 0; j < m; j++)
    for (PetscInt i = 0; i < m; i++) {
      PetscInt row = j * m + i;
      for (PetscInt dj = -1; dj <= 1; dj++)
        for (PetscInt di = -1; di <= 1; di++) {
          PetscInt    col = (j + dj) * m + i + di;
          PetscScalar v[4];
          if (i + di < 0 || i + di >= m || j + dj < 0 || j + dj >= m) continue;
          for (PetscInt k = 0; k < 4; k++) PetscCall(PetscRandomGetValue(rnd, &v[k]));
          if (col == row) {
            if (row == zero_row)
              v[0] = v[1] = v[2] = v[3] = 0;
            else
              v[0] += 12, v[3] -= 12;
          }
          PetscCall(MatSetValuesBlocked(*A, 1, &row, 1, &col, v, INSERT_VALUES));
        }
    }
  PetscCall(MatAssemblyBegin(*A, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(*A, MAT_FINAL_ASSEMBLY));
  PetscCall(PetscRandomDestroy(&rnd));
  PetscFunctionReturn(0);
}

/* y = M^-1 x for the banded ILU with the given levels, its factors in single or double precision. */
static PetscErrorCode ApplyBandILU(Mat A, const PetscInt *level, PetscBool single, Vec x, Vec y, PCFailedReason *reason)
{
  PC       pc;
  PetscInt n;

  PetscFunctionBeginUser;
  PetscCall(MatGetLocalSize(A, &n, NULL));
  PetscCall(PCCreate(PETSC_COMM_SELF, &pc));
  PetscCall(PCSetOperators(pc, A, A));
  PetscCall(PCSetBandILU(pc, n / 2, level));
  PetscCall(PCBandILUSetSingle(pc, single));
  PetscCall(PCSetUp(pc));
  PetscCall(PCGetFailedReason(pc, reason));
  if (*reason == PC_NOERROR) PetscCall(PCApply(pc, x, y));
  PetscCall(PCDestroy(&pc));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  const PetscInt m = 7, n = m * m;
  Mat            A;
  Vec            x, y, z, r;
  PetscInt       failures = 0, level[49];
  PetscReal      err, nx;
  PCFailedReason reason;
  char           what[128];

  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
  PetscCall(LogRegister());
  PetscCall(GridMatrix(m, -1, &A));
  PetscCall(MatCreateVecs(A, &x, &y));
  PetscCall(VecDuplicate(x, &z));
  PetscCall(VecDuplicate(x, &r));
  PetscCall(VecSetRandom(x, NULL));
  PetscCall(VecNorm(x, NORM_2, &nx));
  /* the same level in every row: PETSc's own ILU(k) of the same blocks, to the rounding of the factors' precision
   * (single's unit roundoff is 6e-8) */
  for (PetscInt prec = 0; prec < 2; prec++) {
    const PetscBool single = (PetscBool)(prec == 1);
    const PetscReal tol    = single ? 1e-6 : 1e-12;
    const char     *name   = single ? "single" : "double";
    for (PetscInt k = 0; k <= 4; k++) {
      PC pc;
      for (PetscInt i = 0; i < n; i++) level[i] = k;
      PetscCall(ApplyBandILU(A, level, single, x, y, &reason));
      PetscCall(PCCreate(PETSC_COMM_SELF, &pc));
      PetscCall(PCSetOperators(pc, A, A));
      PetscCall(PCSetType(pc, PCILU));
      PetscCall(PCFactorSetLevels(pc, k));
      PetscCall(PCApply(pc, x, z));
      PetscCall(PCDestroy(&pc));
      PetscCall(VecAXPY(z, -1.0, y));
      PetscCall(VecNorm(z, NORM_2, &err));
      PetscCall(VecNorm(y, NORM_2, &nx));
      PetscCall(PetscSNPrintf(what, sizeof(what),
                              "every row at level %" PetscInt_FMT ", factors in %s: PETSc's ILU(%" PetscInt_FMT ") (within %g)",
                              k, name, k, (double)tol));
      PetscCall(Report((PetscBool)(reason == PC_NOERROR && err < tol * nx), what, err / nx, tol, &failures));
    }
    /* levels that allow all the fill: the exact LU, so A y = x */
    for (PetscInt i = 0; i < n; i++) level[i] = BANDILU_LEVEL_MAX;
    PetscCall(ApplyBandILU(A, level, single, x, y, &reason));
    PetscCall(MatMult(A, y, r));
    PetscCall(VecAXPY(r, -1.0, x));
    PetscCall(VecNorm(r, NORM_2, &err));
    PetscCall(VecNorm(x, NORM_2, &nx));
    PetscCall(PetscSNPrintf(what, sizeof(what), "level 20 on a 7 x 7 grid, factors in %s: the exact LU (residual within %g)",
                            name, (double)tol));
    PetscCall(Report((PetscBool)(reason == PC_NOERROR && err < tol * nx), what, err / nx, tol, &failures));
  }
  /* levels by column band, 0 on the west and 4 on the east: between ILU(0) and ILU(4) of the whole matrix */
  {
    PetscReal res[3];
    for (PetscInt q = 0; q < 3; q++) {
      for (PetscInt i = 0; i < n; i++) level[i] = q == 0 ? 0 : q == 2 ? 4 : ((i % m) < m / 2 ? 0 : 4);
      PetscCall(ApplyBandILU(A, level, PETSC_TRUE, x, y, &reason));
      PetscCall(MatMult(A, y, r));
      PetscCall(VecAXPY(r, -1.0, x));
      PetscCall(VecNorm(r, NORM_2, &res[q]));
    }
    PetscCall(Report((PetscBool)(res[2] < res[1] && res[1] < res[0]),
                     "levels 0 and 4 by column band: residual of one application between ILU(0)'s and ILU(4)'s", res[1] / nx, 0,
                     &failures));
  }
  PetscCall(MatDestroy(&A));
  /* a zero pivot fails the factorisation, as PETSc's ILU does, instead of dividing by zero */
  PetscCall(GridMatrix(m, 0, &A));
  for (PetscInt i = 0; i < n; i++) level[i] = 0;
  PetscCall(ApplyBandILU(A, level, PETSC_TRUE, x, y, &reason));
  PetscCall(Report((PetscBool)(reason == PC_FACTOR_NUMERIC_ZEROPIVOT),
                   "a zero diagonal block: the factorisation fails (zero pivot)", (PetscReal)reason, 0, &failures));
  PetscCall(MatDestroy(&A));
  PetscCall(VecDestroy(&x));
  PetscCall(VecDestroy(&y));
  PetscCall(VecDestroy(&z));
  PetscCall(VecDestroy(&r));
  PetscCheck(!failures, PETSC_COMM_WORLD, PETSC_ERR_PLIB, "%" PetscInt_FMT " banded ILU check(s) failed", failures);
  PetscCall(PetscFinalize());
  return 0;
}

/*TEST

  test:
    suffix: 1

TEST*/
