/* The momentum matrix: its storage, preallocation from a pattern pass, and the 2 x 2 blocks written in place. */
#include "momentum_impl.h"

/* The SeqBAIJ matrices that hold a BAIJ matrix's values: itself on one rank; on more, its owned columns
 * and its others, with the global block column of each of the others (colmap, may be NULL). */
PetscErrorCode MomentumBAIJParts(Mat P, Mat part[2], const PetscInt **colmap)
{
  PetscBool seq;

  PetscFunctionBeginUser;
  PetscCall(PetscObjectTypeCompare((PetscObject)P, MATSEQBAIJ, &seq));
  part[0] = part[1] = NULL;
  if (colmap) *colmap = NULL;
  if (seq)
    part[0] = P;
  else
    PetscCall(MatMPIBAIJGetSeqBAIJ(P, &part[0], &part[1], colmap));
  PetscFunctionReturn(0);
}

/* Adds the two rows of a node (u and v, one builder each) to P. Given the BAIJ value arrays a (of the
 * owned columns, and on more than one rank of the others), every block of the row's pattern is written
 * in place, untouched ones as zeros. Otherwise the rows go in as one block row of 2 x 2 blocks: every
 * block either row touched, zero or not, so that the pattern stays the one preallocated; one blocked
 * insertion a node costs a fraction of two point insertions a row. */
PetscErrorCode MomentumNodeInsert(Momentum m, const RowBuilder *ru, const RowBuilder *rv, Mat P, PetscScalar *const a[2])
{
  PetscInt  row = LIDX(m, ru->i, ru->j, 0) / 2, cols[ROW_BOX / 2], n = 0;
  PetscReal vals[2 * ROW_BOX];

  PetscFunctionBeginUser;
  PetscCheck(!ru->out && !rv->out, PETSC_COMM_SELF, PETSC_ERR_PLIB,
             "Matrix row (%" PetscInt_FMT ", %" PetscInt_FMT ") reaches beyond its stencil", ru->i, ru->j);
  if (a[0]) { /* every block of the row's pattern, in the column-major 2 x 2 blocks of SeqBAIJ */
    const PetscInt *slot = &m->patch.slot[row * (ROW_BOX / 2)];
    for (PetscInt b = 0; b < ROW_BOX / 2; b++) {
      PetscScalar *v;
      PetscCheck(slot[b] != -1 || !((ru->blocks | rv->blocks) >> b & 1), PETSC_COMM_SELF, PETSC_ERR_PLIB,
                 "Matrix row (%" PetscInt_FMT ", %" PetscInt_FMT ") touches a block outside its pattern", ru->i, ru->j);
      if (slot[b] == -1) continue;
      v    = slot[b] >= 0 ? a[0] + 4 * slot[b] : a[1] + 4 * (-2 - slot[b]);
      v[0] = ru->val[2 * b], v[1] = rv->val[2 * b], v[2] = ru->val[2 * b + 1], v[3] = rv->val[2 * b + 1];
    }
    PetscFunctionReturn(0);
  }
  for (PetscInt b = 0; b < ROW_BOX / 2; b++)
    if ((ru->blocks | rv->blocks) >> b & 1) cols[n++] = b;
  for (PetscInt k = 0; k < n; k++) { /* row-major: (row r, block k, component c) at r 2n + 2k + c */
    PetscInt b              = cols[k];
    vals[2 * k]             = ru->val[2 * b];
    vals[2 * k + 1]         = ru->val[2 * b + 1];
    vals[2 * n + 2 * k]     = rv->val[2 * b];
    vals[2 * n + 2 * k + 1] = rv->val[2 * b + 1];
    cols[k]                 = LIDX(m, ru->i + b % 5 - 2, ru->j + b / 5 - 2, 0) / 2;
  }
  PetscCall(MatSetValuesBlockedLocal(P, 1, &row, n, cols, vals, ADD_VALUES));
  PetscFunctionReturn(0);
}

/* With BAIJ storage the assembly writes the blocks straight into the value arrays, which saves the
 * search of each block's column in MatSetValuesBlocked (about a third of an assembly): the place of
 * every block of each owned node's row box, found once in the fixed pattern. On more than one rank the
 * owned columns and the others are two SeqBAIJ matrices, the others' columns numbered by their place in
 * the sorted list of their global columns. A place p >= 0 is in the first, -2 - p in the second; -1: none. */
static PetscInt BlockPlace(const PetscInt *ia, const PetscInt *ja, const PetscInt *colmap, PetscInt row, PetscInt col)
{
  PetscInt lo = ia[row], hi = ia[row + 1];
  while (lo < hi) { /* the block columns of a row are sorted, and so is colmap */
    PetscInt mid = (lo + hi) / 2, c = colmap ? colmap[ja[mid]] : ja[mid];
    if (c < col)
      lo = mid + 1;
    else
      hi = mid;
  }
  return (lo < ia[row + 1] && (colmap ? colmap[ja[lo]] : ja[lo]) == col) ? lo : -1;
}

static PetscErrorCode MomentumSlotsCreate(Momentum m, const DMDALocalInfo *info, Mat J)
{
  const PetscInt        *ia[2], *ja[2], *colmap;
  PetscInt               nrows, gym, rstart, cstart, cend;
  PetscBool              done;
  Mat                    Jb[2];
  ISLocalToGlobalMapping rmap, cmap;

  PetscFunctionBeginUser;
  PetscCall(DMDAGetGhostCorners(m->grid->dau, NULL, NULL, NULL, NULL, &gym, NULL));
  PetscCall(MatGetLocalToGlobalMapping(J, &rmap, &cmap));
  PetscCall(MomentumBAIJParts(J, Jb, &colmap));
  PetscCall(MatGetOwnershipRange(J, &rstart, NULL));
  PetscCall(MatGetOwnershipRangeColumn(J, &cstart, &cend));
  rstart /= 2, cstart /= 2, cend /= 2;
  for (PetscInt k = 0; k < 2; k++) {
    ia[k] = ja[k] = NULL;
    if (!Jb[k]) continue;
    PetscCall(MatGetRowIJ(Jb[k], 0, PETSC_FALSE, PETSC_TRUE, &nrows, &ia[k], &ja[k], &done));
    PetscCheck(done, PETSC_COMM_SELF, PETSC_ERR_SUP, "The momentum matrix gave no block row structure");
  }
  PetscCall(PetscMalloc1(m->patch.gxm * gym * (ROW_BOX / 2),
                         &m->patch.slot)); /* by local block row, as MomentumNodeInsert() reads it */
  m->patch.slot_mat = J;
  for (PetscInt j = info->ys; j < info->ys + info->ym; j++)
    for (PetscInt i = info->xs; i < info->xs + info->xm; i++) {
      PetscInt lrow = LIDX(m, i, j, 0) / 2, row, *slot = &m->patch.slot[lrow * (ROW_BOX / 2)];
      PetscCall(ISLocalToGlobalMappingApplyBlock(rmap, 1, &lrow, &row));
      row -= rstart;
      for (PetscInt b = 0; b < ROW_BOX / 2; b++) {
        PetscInt ci = i + b % 5 - 2, cj = j + b / 5 - 2, lcol, col, p;
        slot[b] = -1;
        if (ci < m->patch.gxs || ci >= m->patch.gxs + m->patch.gxm || cj < m->patch.gys || cj >= m->patch.gys + gym) continue;
        lcol = LIDX(m, ci, cj, 0) / 2;
        PetscCall(ISLocalToGlobalMappingApplyBlock(cmap, 1, &lcol, &col));
        if (col >= cstart && col < cend)
          slot[b] = BlockPlace(ia[0], ja[0], NULL, row, col - cstart);
        else if (Jb[1] && (p = BlockPlace(ia[1], ja[1], colmap, row, col)) >= 0)
          slot[b] = -2 - p;
      }
    }
  for (PetscInt k = 0; k < 2; k++)
    if (Jb[k]) PetscCall(MatRestoreRowIJ(Jb[k], 0, PETSC_FALSE, PETSC_TRUE, &nrows, &ia[k], &ja[k], &done));
  PetscFunctionReturn(0);
}

/* The Jacobian's matrix, preallocated with just the entries the assembly can touch in any state
 * (the DMDA's box stencil would store 50 a row, about twice as many, and every matrix product and
 * multigrid level would carry the zeros). */
PetscErrorCode MomentumCreateMatrix(Momentum m, Mat *J)
{
  Grid                   g = m->grid;
  Mat                    pre;
  Vec                    lx;
  ISLocalToGlobalMapping ltog;
  PetscInt               n, N;
  DMDALocalInfo          info;
  FaceField            **x;

  PetscFunctionBeginUser;
  PetscCall(DMGetLocalToGlobalMapping(g->dau, &ltog));
  PetscCall(VecGetLocalSize(m->U, &n));
  PetscCall(VecGetSize(m->U, &N));
  PetscCall(MatCreate(m->comm, &pre));
  PetscCall(MatSetType(pre, MATPREALLOCATOR));
  PetscCall(MatSetSizes(pre, n, n, N, N));
  PetscCall(MatSetBlockSize(pre, 2));
  PetscCall(MatSetLocalToGlobalMapping(pre, ltog, ltog));
  PetscCall(MatSetUp(pre));
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMGetLocalVector(g->dau, &lx));
  PetscCall(DMGlobalToLocal(g->dau, m->U, INSERT_VALUES, lx));
  PetscCall(DMDAVecGetArray(g->dau, lx, &x));
  m->patch.pattern = PETSC_TRUE;
  PetscCall(MomentumFormIJacobianLocal(&info, 0.0, x, x, 1.0, pre, pre, m));
  m->patch.pattern = PETSC_FALSE;
  PetscCall(DMDAVecRestoreArray(g->dau, lx, &x));
  PetscCall(DMRestoreLocalVector(g->dau, &lx));
  PetscCall(MatCreate(m->comm, J));
  PetscCall(MatSetType(*J, m->opt.mat_type));
  PetscCall(MatSetSizes(*J, n, n, N, N));
  PetscCall(MatSetBlockSize(*J, 2));
  PetscCall(MatSetLocalToGlobalMapping(*J, ltog, ltog));
  PetscCall(MatPreallocatorPreallocate(pre, PETSC_TRUE, *J));
  PetscCall(MatDestroy(&pre));
  PetscCall(MatSetOption(*J, MAT_NEW_NONZERO_LOCATION_ERR, PETSC_TRUE));
  {
    PetscBool baij;
    PetscCall(PetscObjectTypeCompareAny((PetscObject)*J, &baij, MATSEQBAIJ, MATMPIBAIJ, ""));
    if (baij) PetscCall(MomentumSlotsCreate(m, &info, *J));
  }
  PetscFunctionReturn(0);
}
