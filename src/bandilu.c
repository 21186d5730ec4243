#include "bandilu.h"
#include "log.h"
#include "options.h"
#include <petsc/private/pcimpl.h> /* a PC type of IcePIC's own fills in pc->ops, as PETSc's own types do */

#if defined(PETSC_USE_REAL_DOUBLE) && !defined(PETSC_USE_COMPLEX)

/* The factors L U of the matrix with L unit lower triangular, in 2 x 2 blocks stored row-major (a00, a01, a10,
 * a11). Row r of L holds the blocks lj[li[r]..li[r+1]) left of the diagonal, row r of U those uj[ui[r]..ui[r+1])
 * right of it, and dv[r] is the inverse of U's diagonal block, so that the triangular solves only multiply. */
typedef struct {
  PetscInt   n;        /* block rows; 0 until the levels are given or the set-up takes -pc_bandilu_level */
  PetscInt  *level;    /* fill level of each block row */
  PetscInt   uniform;  /* the level of every row when none were given (-pc_bandilu_level), or the cap of auto_tol's */
  PetscReal  auto_tol; /* -pc_bandilu_auto_tol: each row's level from its coupling (LevelsFromCoupling()); 0 off */
  PetscInt  *ai, *aj;  /* the block pattern of the matrix the symbolic factorisation saw */
  PetscInt  *li, *lj, *ui, *uj;
  void      *lv, *uv; /* the blocks of L and U: float, or double with -pc_bandilu_single false */
  PetscBool  single;  /* -pc_bandilu_single: L and U in single precision, the pivots' inverses dv in double */
  MatScalar *dv;
  MatScalar *w; /* one dense block row of work */
  PetscBool  symbolic;
  PetscInt   level_changes; /* set-ups at which auto_tol's levels changed */
} BandILU;

/* Two doubles that the compiler keeps in one SSE register: a row of a 2 x 2 block. */
typedef double Pair __attribute__((vector_size(16), aligned(8)));

/* A growing array of block columns (and, for U, their fill levels). */
typedef struct {
  PetscInt *col, *lev, n, size;
} Pattern;

static PetscErrorCode PatternPush(Pattern *p, PetscInt col, PetscInt lev)
{
  PetscFunctionBeginUser;
  if (p->n == p->size) {
    p->size = PetscMax(2 * p->size, 1024);
    PetscCall(PetscRealloc(p->size * sizeof(PetscInt), &p->col));
    PetscCall(PetscRealloc(p->size * sizeof(PetscInt), &p->lev));
  }
  p->col[p->n] = col;
  p->lev[p->n] = lev;
  p->n++;
  PetscFunctionReturn(0);
}

/* Appends column c at level 0 to row i's list, which ends at tail (-1: empty, first then set). */
static inline void ListAppend(PetscInt *next, PetscInt *mark, PetscInt *lev, PetscInt i, PetscInt c, PetscInt *first,
                              PetscInt *tail)
{
  mark[c] = i, lev[c] = 0;
  if (*tail < 0)
    *first = c;
  else
    next[*tail] = c;
  *tail = c;
}

/* The level-of-fill rule of ILU(k), row by row: a fill block (i, j) reached through row k of U has level
 * lev(i, k) + lev(k, j) + 1, and row i keeps the blocks whose level is at most its own cap. Row i's blocks sit in
 * a sorted linked list over the columns (next[], ending at n); blocks inserted while row i is eliminated all lie
 * right of the pivot column that reaches them, so each walk starts there. */
static PetscErrorCode BandILUSymbolic(BandILU *f, const PetscInt *ai, const PetscInt *aj)
{
  const PetscInt n = f->n, END = n;
  PetscInt      *next, *lev, *mark;
  Pattern        L = {NULL, NULL, 0, 0}, U = {NULL, NULL, 0, 0};

  PetscFunctionBeginUser;
  PetscCall(PetscFree4(f->li, f->ui, f->ai, f->aj));
  PetscCall(PetscFree4(f->lj, f->uj, f->lv, f->uv));
  PetscCall(PetscFree(f->dv));
  PetscCall(PetscMalloc4(n + 1, &f->li, n + 1, &f->ui, n + 1, &f->ai, ai[n], &f->aj));
  PetscCall(PetscArraycpy(f->ai, ai, n + 1));
  PetscCall(PetscArraycpy(f->aj, aj, ai[n]));
  PetscCall(PetscMalloc3(n + 1, &next, n, &lev, n, &mark));
  for (PetscInt c = 0; c < n; c++) mark[c] = -1;
  f->li[0] = f->ui[0] = 0;
  for (PetscInt i = 0; i < n; i++) {
    const PetscInt cap   = f->level[i];
    PetscInt       first = END, tail = -1;
    PetscBool      diag = PETSC_FALSE;

    for (PetscInt p = ai[i]; p < ai[i + 1]; p++) { /* the matrix's own blocks, level 0; the diagonal always */
      PetscInt c = aj[p];
      PetscCheck(c >= 0 && c < n && (p == ai[i] || c > aj[p - 1]), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
                 "Block row %" PetscInt_FMT " of the matrix is not sorted", i);
      if (!diag && c > i) ListAppend(next, mark, lev, i, i, &first, &tail), diag = PETSC_TRUE; /* a missing diagonal block */
      if (c == i) diag = PETSC_TRUE;
      ListAppend(next, mark, lev, i, c, &first, &tail);
    }
    if (!diag) ListAppend(next, mark, lev, i, i, &first, &tail);
    next[tail] = END;
    for (PetscInt k = first; k < i; k = next[k]) { /* the pivots, in order */
      PetscInt p = k;
      if (lev[k] + 1 > cap) continue; /* any fill through k would exceed the cap */
      for (PetscInt q = f->ui[k]; q < f->ui[k + 1]; q++) {
        PetscInt j = U.col[q], nl = lev[k] + U.lev[q] + 1;
        if (nl > cap) continue;
        if (mark[j] == i) {
          if (nl < lev[j]) lev[j] = nl;
          continue;
        }
        while (next[p] < j) p = next[p];
        next[j] = next[p], next[p] = j, mark[j] = i, lev[j] = nl;
        p = j;
      }
    }
    for (PetscInt c = first; c != END; c = next[c]) {
      if (c < i)
        PetscCall(PatternPush(&L, c, 0));
      else if (c > i)
        PetscCall(PatternPush(&U, c, lev[c]));
    }
    f->li[i + 1] = L.n, f->ui[i + 1] = U.n;
  }
  PetscCall(PetscFree3(next, lev, mark));
  PetscCall(PetscFree(L.lev));
  PetscCall(PetscFree(U.lev));
  {
    const size_t bytes = f->single ? sizeof(float) : sizeof(double);
    PetscCall(PetscMalloc4(L.n, &f->lj, U.n, &f->uj, 4 * L.n * bytes, (char **)&f->lv, 4 * U.n * bytes, (char **)&f->uv));
  }
  PetscCall(PetscArraycpy(f->lj, L.col, L.n));
  PetscCall(PetscArraycpy(f->uj, U.col, U.n));
  PetscCall(PetscFree(L.col));
  PetscCall(PetscFree(U.col));
  PetscCall(PetscMalloc1(4 * n, &f->dv));
  if (!f->w) PetscCall(PetscMalloc1(4 * n, &f->w));
  f->symbolic = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* Row-oriented (IKJ) elimination into a dense block row: the row's pattern is zeroed and loaded, each pivot
 * block becomes L's block and subtracts its multiple of U's row. Updates that land outside the pattern go to
 * places no later step of this row reads, and the next row that holds such a place zeroes it first. */
/* Single-precision factors halve the bytes that every triangular solve reads from memory: on box2001 the solves,
 * bandwidth-bound from about 10^5 cells, ran 2.2 to 2.3 times faster at 320^2 and 640^2 with the same Krylov
 * iterations to within 3 % (docs/momentum.md). The elimination's work row, the pivots and every sum stay double. */
#define FACTOR double
#define KERNEL(name) BandILU##name##Double
#include "bandilu_kernels.h"
#undef FACTOR
#undef KERNEL
#define FACTOR float
#define KERNEL(name) BandILU##name##Single
#include "bandilu_kernels.h"
#undef FACTOR
#undef KERNEL

/* Each block row's level from the matrix: with D the row's diagonal block and q = |D^-1| sum |A_rc| over its other
 * blocks (infinity norms), the entries of the factors decay like q^k at k nodes from the diagonal, so the first
 * entries that level k drops are about q^(k+1) of the kept ones. The level is the least k that makes that at most
 * tol, capped at cap: 0 where the row is strongly diagonal (weak ice, open water: drag and inertia outweigh the
 * viscous coupling), the cap where it is barely or not diagonally dominant (strong ice). */
static void LevelsFromCoupling(PetscInt nb, const PetscInt *ai, const PetscInt *aj, const MatScalar *aa, PetscReal tol,
                               PetscInt cap, PetscInt *level)
{
  for (PetscInt r = 0; r < nb; r++) {
    PetscReal off = 0, dinv = PETSC_MAX_REAL, q;
    for (PetscInt p = ai[r]; p < ai[r + 1]; p++) { /* SeqBAIJ's blocks are column-major: v0 = a00, v1 = a10, ... */
      const MatScalar *v    = &aa[4 * p];
      PetscReal        norm = PetscMax(PetscAbsScalar(v[0]) + PetscAbsScalar(v[2]), PetscAbsScalar(v[1]) + PetscAbsScalar(v[3]));
      if (aj[p] != r)
        off += norm;
      else {
        PetscReal det = PetscAbsScalar(v[0] * v[3] - v[1] * v[2]);
        if (det > 0)
          dinv = PetscMax(PetscAbsScalar(v[3]) + PetscAbsScalar(v[2]), PetscAbsScalar(v[1]) + PetscAbsScalar(v[0])) / det;
      }
    }
    q = dinv * off;
    if (q <= tol)
      level[r] = 0;
    else if (q >= 1 || dinv == PETSC_MAX_REAL)
      level[r] = cap;
    else
      level[r] = PetscMin(cap, (PetscInt)PetscCeilReal(PetscLogReal(tol) / PetscLogReal(q)) - 1);
  }
}

static PetscErrorCode PCSetUp_BandILU(PC pc)
{
  BandILU        *f;
  Mat             P;
  PetscBool       seqbaij, done, same;
  PetscInt        bs, nb;
  MatType         type;
  const PetscInt *ai, *aj;
  MatScalar      *aa;

  PetscFunctionBeginUser;
  f = (BandILU *)pc->data;
  PetscCall(PCSetFailedReason(pc, PC_NOERROR));
  PetscCall(PCGetOperators(pc, NULL, &P));
  PetscCall(PetscObjectTypeCompare((PetscObject)P, MATSEQBAIJ, &seqbaij));
  PetscCall(MatGetBlockSize(P, &bs));
  PetscCall(MatGetType(P, &type));
  PetscCheck(
      seqbaij && bs == 2, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
      "The banded ILU needs a SeqBAIJ matrix of block size 2 (-momentum_mat_type baij), not %s of block size %" PetscInt_FMT,
      type, bs);
  PetscCall(MatGetRowIJ(P, 0, PETSC_FALSE, PETSC_TRUE, &nb, &ai, &aj, &done));
  PetscCheck(done, PETSC_COMM_SELF, PETSC_ERR_SUP, "The matrix gave no block row structure");
  if (!f->level) { /* no levels given: one level, -pc_bandilu_level, on every row */
    PetscCall(PetscMalloc1(nb, &f->level));
    for (PetscInt r = 0; r < nb; r++) f->level[r] = f->uniform;
    f->n = nb;
  }
  PetscCheck(nb == f->n, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "The matrix has %" PetscInt_FMT " block rows, the levels %" PetscInt_FMT, nb, f->n);
  same = (PetscBool)(f->symbolic && f->ai[nb] == ai[nb]);
  if (same) PetscCall(PetscArraycmp(f->ai, ai, nb + 1, &same));
  if (same) PetscCall(PetscArraycmp(f->aj, aj, ai[nb], &same));
  if (f->auto_tol > 0) { /* the levels follow the matrix: a changed level means a new symbolic factorisation */
    PetscInt *lev;
    PetscBool unchanged;
    PetscCall(PetscMalloc1(nb, &lev));
    PetscCall(MatSeqBAIJGetArray(P, &aa));
    LevelsFromCoupling(nb, ai, aj, aa, f->auto_tol, f->uniform, lev);
    PetscCall(MatSeqBAIJRestoreArray(P, &aa));
    PetscCall(PetscArraycmp(f->level, lev, nb, &unchanged));
    if (!unchanged) {
      PetscCall(PetscArraycpy(f->level, lev, nb));
      same = PETSC_FALSE;
      f->level_changes++;
    }
    PetscCall(PetscFree(lev));
  }
  if (!same) {
    PetscCall(PetscLogEventBegin(EV_BANDILU_SYMBOLIC, pc, P, 0, 0));
    PetscCall(BandILUSymbolic(f, ai, aj));
    PetscCall(PetscLogEventEnd(EV_BANDILU_SYMBOLIC, pc, P, 0, 0));
  }
  PetscCall(MatRestoreRowIJ(P, 0, PETSC_FALSE, PETSC_TRUE, &nb, &ai, &aj, &done));
  PetscCall(PetscLogEventBegin(EV_BANDILU_NUMERIC, pc, P, 0, 0));
  PetscCall(MatSeqBAIJGetArray(P, &aa));
  PetscCall(f->single ? BandILUNumericSingle(pc, f, aa) : BandILUNumericDouble(pc, f, aa));
  PetscCall(MatSeqBAIJRestoreArray(P, &aa));
  PetscCall(PetscLogEventEnd(EV_BANDILU_NUMERIC, pc, P, 0, 0));
  PetscFunctionReturn(0);
}

static PetscErrorCode PCApply_BandILU(PC pc, Vec x, Vec y)
{
  BandILU           *f;
  const PetscScalar *b;
  PetscScalar       *t;
  PetscInt           n;

  PetscFunctionBeginUser;
  f = (BandILU *)pc->data;
  n = f->n;
  PetscCall(PetscLogEventBegin(EV_BANDILU_SOLVE, pc, x, y, 0));
  PetscCall(VecGetArrayRead(x, &b));
  PetscCall(VecGetArray(y, &t));
  if (f->single)
    BandILUSolveSingle(f, b, t);
  else
    BandILUSolveDouble(f, b, t);
  PetscCall(VecRestoreArray(y, &t));
  PetscCall(VecRestoreArrayRead(x, &b));
  PetscCall(PetscLogFlops(8.0 * (f->li[n] + f->ui[n]) + 6.0 * n));
  PetscCall(PetscLogEventEnd(EV_BANDILU_SOLVE, pc, x, y, 0));
  PetscFunctionReturn(0);
}

static PetscErrorCode PCView_BandILU(PC pc, PetscViewer viewer)
{
  BandILU  *f;
  PetscBool ascii;
  PetscInt  lo = BANDILU_LEVEL_MAX, hi = 0;

  PetscFunctionBeginUser;
  f = (BandILU *)pc->data;
  PetscCall(PetscObjectTypeCompare((PetscObject)viewer, PETSCVIEWERASCII, &ascii));
  if (!ascii) PetscFunctionReturn(0);
  if (!f->level) {
    PetscCall(PetscViewerASCIIPrintf(viewer, "  fill level %" PetscInt_FMT " on every row (not yet set up)\n", f->uniform));
    PetscFunctionReturn(0);
  }
  for (PetscInt i = 0; i < f->n; i++) lo = PetscMin(lo, f->level[i]), hi = PetscMax(hi, f->level[i]);
  PetscCall(PetscViewerASCIIPrintf(
      viewer, "  %" PetscInt_FMT " block rows of 2 x 2, fill levels %" PetscInt_FMT " to %" PetscInt_FMT "\n", f->n, lo, hi));
  if (f->auto_tol > 0) {
    PetscInt count[BANDILU_LEVEL_MAX + 1] = {0};
    for (PetscInt i = 0; i < f->n; i++) count[f->level[i]]++;
    PetscCall(PetscViewerASCIIPrintf(viewer,
                                     "  levels from the coupling (-pc_bandilu_auto_tol %g), changed at %" PetscInt_FMT
                                     " set-ups; block rows by level:",
                                     (double)f->auto_tol, f->level_changes));
    for (PetscInt l = lo; l <= hi; l++)
      PetscCall(PetscViewerASCIIPrintf(viewer, " %" PetscInt_FMT ": %" PetscInt_FMT, l, count[l]));
    PetscCall(PetscViewerASCIIPrintf(viewer, "\n"));
  }
  if (f->symbolic)
    PetscCall(PetscViewerASCIIPrintf(viewer,
                                     "  factor blocks %" PetscInt_FMT " (L) + %" PetscInt_FMT
                                     " (U, both in %s precision) + %" PetscInt_FMT
                                     " (diagonal), %.3g times the matrix's %" PetscInt_FMT "\n",
                                     f->li[f->n], f->ui[f->n], f->single ? "single" : "double", f->n,
                                     (double)(f->li[f->n] + f->ui[f->n] + f->n) / f->ai[f->n], f->ai[f->n]));
  PetscFunctionReturn(0);
}

/* The levels are the factorisation's parameters, not its state: a reset keeps them and drops the factors. */
static PetscErrorCode PCReset_BandILU(PC pc)
{
  BandILU *f = (BandILU *)pc->data;

  PetscFunctionBeginUser;
  PetscCall(PetscFree4(f->li, f->ui, f->ai, f->aj));
  PetscCall(PetscFree4(f->lj, f->uj, f->lv, f->uv));
  PetscCall(PetscFree(f->dv));
  PetscCall(PetscFree(f->w));
  f->symbolic = PETSC_FALSE;
  PetscFunctionReturn(0);
}

static PetscErrorCode PCDestroy_BandILU(PC pc)
{
  BandILU *f = (BandILU *)pc->data;

  PetscFunctionBeginUser;
  PetscCall(PCReset_BandILU(pc));
  PetscCall(PetscFree(f->level));
  PetscCall(PetscFree(pc->data));
  PetscCall(PetscObjectComposeFunction((PetscObject)pc, "PCBandILUSetLevels_C", NULL));
  PetscCall(PetscObjectComposeFunction((PetscObject)pc, "PCBandILUSetSingle_C", NULL));
  PetscCall(PetscObjectComposeFunction((PetscObject)pc, "PCBandILUSetUniformLevel_C", NULL));
  PetscFunctionReturn(0);
}

static PetscErrorCode PCBandILUSetSingle_BandILU(PC, PetscBool);

static PetscErrorCode PCSetFromOptions_BandILU(PC pc, PetscOptionItems *PetscOptionsObject)
{
  BandILU *f = (BandILU *)pc->data;

  PetscFunctionBeginUser;
  PetscOptionsHeadBegin(PetscOptionsObject, "IcePIC's ILU in 2 x 2 blocks with a fill level a row");
  PetscCall(PetscOptionsBoundedInt("-pc_bandilu_level",
                                   "Fill level of every block row where the program gives no level a row, or the largest "
                                   "with -pc_bandilu_auto_tol, in [0, 20]",
                                   "PCBandILUSetLevels", f->uniform, &f->uniform, NULL, 0));
  PetscCall(PetscOptionsReal("-pc_bandilu_auto_tol",
                             "Each row's level from its coupling: the least that drops fill of at most this size relative "
                             "to what it keeps (1), in [0, 1); 0: -pc_bandilu_level on every row",
                             "PCBandILUSetLevels", f->auto_tol, &f->auto_tol, NULL));
  {
    PetscBool single = f->single;
    PetscCall(OptionsCheckBoolValue(PetscObjectComm((PetscObject)pc), PetscOptionsObject->options, PetscOptionsObject->prefix,
                                    "-pc_bandilu_single"));
    PetscCall(PetscOptionsBool("-pc_bandilu_single",
                               "Keep the factors L and U in single precision (the pivots' inverses and all sums in double), "
                               "which halves the memory traffic of the triangular solves; false: double",
                               "PCBandILUSetSingle", single, &single, NULL));
    PetscCall(PCBandILUSetSingle_BandILU(pc, single));
  }
  PetscCheck(f->auto_tol >= 0 && f->auto_tol < 1, PetscObjectComm((PetscObject)pc), PETSC_ERR_ARG_OUTOFRANGE,
             "Option -%spc_bandilu_auto_tol %g is not in [0, 1)", PetscOptionsObject->prefix ? PetscOptionsObject->prefix : "",
             (double)f->auto_tol);
  PetscCheck(f->uniform <= BANDILU_LEVEL_MAX, PetscObjectComm((PetscObject)pc), PETSC_ERR_ARG_OUTOFRANGE,
             "Option -%spc_bandilu_level %" PetscInt_FMT " is not in [0, %d]",
             PetscOptionsObject->prefix ? PetscOptionsObject->prefix : "", f->uniform, BANDILU_LEVEL_MAX);
  PetscOptionsHeadEnd();
  PetscFunctionReturn(0);
}

static PetscErrorCode PCBandILUSetLevels_BandILU(PC pc, PetscInt nrows, const PetscInt level[])
{
  BandILU *f = (BandILU *)pc->data;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < nrows; i++)
    PetscCheck(level[i] >= 0 && level[i] <= BANDILU_LEVEL_MAX, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
               "Fill level %" PetscInt_FMT " of block row %" PetscInt_FMT " is not in [0, %d]", level[i], i, BANDILU_LEVEL_MAX);
  PetscCall(PCReset_BandILU(pc));
  PetscCall(PetscFree(f->level));
  f->n = nrows;
  PetscCall(PetscMalloc1(nrows, &f->level));
  PetscCall(PetscArraycpy(f->level, level, nrows));
  PetscFunctionReturn(0);
}

static PetscErrorCode PCBandILUSetUniformLevel_BandILU(PC pc, PetscInt level)
{
  BandILU *f = (BandILU *)pc->data;

  PetscFunctionBeginUser;
  PetscCheck(level >= 0 && level <= BANDILU_LEVEL_MAX, PetscObjectComm((PetscObject)pc), PETSC_ERR_ARG_OUTOFRANGE,
             "Fill level %" PetscInt_FMT " is not in [0, %d]", level, BANDILU_LEVEL_MAX);
  if (level != f->uniform && !f->level) f->symbolic = PETSC_FALSE;
  f->uniform = level;
  PetscFunctionReturn(0);
}

static PetscErrorCode PCBandILUSetSingle_BandILU(PC pc, PetscBool single)
{
  BandILU *f = (BandILU *)pc->data;

  PetscFunctionBeginUser;
  if (single != f->single) f->symbolic = PETSC_FALSE; /* the next set-up allocates the factors anew */
  f->single = single;
  PetscFunctionReturn(0);
}

static PetscErrorCode PCCreate_BandILU(PC pc)
{
  BandILU *f;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&f));
  f->single               = PETSC_TRUE;
  pc->data                = f;
  pc->ops->setup          = PCSetUp_BandILU;
  pc->ops->apply          = PCApply_BandILU;
  pc->ops->view           = PCView_BandILU;
  pc->ops->reset          = PCReset_BandILU;
  pc->ops->destroy        = PCDestroy_BandILU;
  pc->ops->setfromoptions = PCSetFromOptions_BandILU;
  PetscCall(PetscObjectComposeFunction((PetscObject)pc, "PCBandILUSetLevels_C", PCBandILUSetLevels_BandILU));
  PetscCall(PetscObjectComposeFunction((PetscObject)pc, "PCBandILUSetSingle_C", PCBandILUSetSingle_BandILU));
  PetscCall(PetscObjectComposeFunction((PetscObject)pc, "PCBandILUSetUniformLevel_C", PCBandILUSetUniformLevel_BandILU));
  PetscFunctionReturn(0);
}

PetscErrorCode PCBandILURegister(void)
{
  static PetscBool registered = PETSC_FALSE;

  PetscFunctionBeginUser;
  if (registered) PetscFunctionReturn(0);
  PetscCall(PCRegister(PCBANDILU, PCCreate_BandILU));
  registered = PETSC_TRUE;
  PetscFunctionReturn(0);
}

#else /* the factorisation computes in SSE pairs of doubles: other builds have no PCBANDILU */

PetscErrorCode PCBandILURegister(void)
{
  PetscFunctionBeginUser;
  PetscFunctionReturn(0);
}

#endif

PetscErrorCode PCBandILUSetLevels(PC pc, PetscInt nrows, const PetscInt level[])
{
  PetscFunctionBeginUser;
  PetscValidHeaderSpecific(pc, PC_CLASSID, 1);
  PetscUseMethod(pc, "PCBandILUSetLevels_C", (PC, PetscInt, const PetscInt[]), (pc, nrows, level));
  PetscFunctionReturn(0);
}

PetscErrorCode PCBandILUSetUniformLevel(PC pc, PetscInt level)
{
  PetscFunctionBeginUser;
  PetscValidHeaderSpecific(pc, PC_CLASSID, 1);
  PetscUseMethod(pc, "PCBandILUSetUniformLevel_C", (PC, PetscInt), (pc, level));
  PetscFunctionReturn(0);
}

PetscErrorCode PCBandILUSetSingle(PC pc, PetscBool single)
{
  PetscFunctionBeginUser;
  PetscValidHeaderSpecific(pc, PC_CLASSID, 1);
  PetscUseMethod(pc, "PCBandILUSetSingle_C", (PC, PetscBool), (pc, single));
  PetscFunctionReturn(0);
}

PetscErrorCode PCSetBandILU(PC pc, PetscInt nrows, const PetscInt level[])
{
  PetscFunctionBeginUser;
#if !defined(PETSC_USE_REAL_DOUBLE) || defined(PETSC_USE_COMPLEX)
  SETERRQ(PetscObjectComm((PetscObject)pc), PETSC_ERR_SUP,
          "IcePIC's banded ILU (-momentum_asm_band_split rows) needs a PETSc built with real double precision; use "
          "-momentum_asm_band_split blocks");
#endif
  PetscCall(PCBandILURegister());
  PetscCall(PCSetType(pc, PCBANDILU));
  PetscCall(PCBandILUSetLevels(pc, nrows, level));
  PetscFunctionReturn(0);
}
