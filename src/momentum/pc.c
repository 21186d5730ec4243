/* The preconditioner policy: IcePIC's additive Schwarz blocks, the bands of ILU fill, the default fill, and the
 * operator of the iterations that keep their factors. */
#include "momentum_impl.h"
#include <petsc/private/snesimpl.h> /* KSPPreSolve_SNESEW, PETSc 3.18's Eisenstat-Walker pre-solve */

/* -momentum_mf_kept: the operator of the linear solves, the assembled matrix or the residual's differences. */
PetscErrorCode MomentumOperatorMult(Mat A, Vec x, Vec y)
{
  Momentum m;

  PetscFunctionBeginUser;
  PetscCall(MatShellGetContext(A, &m));
  PetscCall(MatMult(m->pcs.use_mf ? m->pcs.mf : m->pcs.P, x, y));
  PetscFunctionReturn(0);
}

/* The u and v unknowns of the nodes [xs, xe) x [ys, ye) in PETSc's numbering, listed row by row. */
static PetscErrorCode NodeBoxIS(AO ao, PetscInt mx, PetscInt xs, PetscInt xe, PetscInt ys, PetscInt ye, IS *is)
{
  PetscInt n = 2 * (xe - xs) * (ye - ys), *idx, k = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(n, &idx));
  for (PetscInt j = ys; j < ye; j++)
    for (PetscInt i = xs; i < xe; i++)
      for (PetscInt c = 0; c < 2; c++) idx[k++] = 2 * (j * mx + i) + c;
  PetscCall(AOApplicationToPetsc(ao, n, idx)); /* the grid's row-by-row numbering to PETSc's, order kept */
  PetscCall(ISCreateGeneral(PETSC_COMM_SELF, n, idx, PETSC_OWN_POINTER, is));
  PetscCall(ISSetBlockSize(*is, 2));
  PetscFunctionReturn(0);
}

/* The ILU fill level of node column i: that of the band holding it. */
static PetscInt BandLevel(Momentum m, PetscInt i)
{
  PetscInt k = 0;
  while (k < m->opt.asm_nbands - 1 && i >= m->opt.asm_band_edge[k]) k++;
  return m->opt.asm_band_level[k];
}

/* -momentum_asm_band_levels: ASM (or block Jacobi) makes its blocks' solvers at its set-up, all from the -sub_
 * options, and factorises them only at the first solve; in between, each band's block gets its own fill level, or
 * (-momentum_asm_band_split rows) the rank's one block gets IcePIC's ILU with a level a row. */
static PetscErrorCode ASMBandLevels(Momentum m, KSP ksp)
{
  PC        pc, sub_pc;
  KSP      *sub;
  PetscInt  n;
  PetscBool bjacobi;

  PetscFunctionBeginUser;
  if (m->pcs.asm_levels_set) PetscFunctionReturn(0);
  PetscCall(KSPSetUp(ksp));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCBJACOBI, &bjacobi));
  if (bjacobi)
    PetscCall(PCBJacobiGetSubKSP(pc, &n, NULL, &sub));
  else
    PetscCall(PCASMGetSubKSP(pc, &n, NULL, &sub));
  PetscCheck(n == m->pcs.asm_nsub, PETSC_COMM_SELF, PETSC_ERR_PLIB,
             "ASM has %" PetscInt_FMT " blocks here, not the %" PetscInt_FMT " expected", n, m->pcs.asm_nsub);
  for (PetscInt k = 0; k < n; k++) {
    PetscBool ilu;
    PCType    type;
    PetscCall(KSPGetPC(sub[k], &sub_pc));
    PetscCall(PetscObjectTypeCompare((PetscObject)sub_pc, PCILU, &ilu));
    PetscCall(PCGetType(sub_pc, &type));
    PetscCheck(ilu, m->comm, PETSC_ERR_ARG_INCOMP, "Option -momentum_asm_band_levels needs -sub_pc_type ilu, not %s", type);
    if (m->opt.asm_band_split == BAND_SPLIT_BLOCKS)
      PetscCall(PCFactorSetLevels(sub_pc, m->pcs.asm_sub_level[k]));
    else { /* the block's nodes lie row by row in the columns [box[0], box[1]) */
      Mat      Pk;
      PetscInt nr, w = m->pcs.asm_box[1] - m->pcs.asm_box[0], *level;
      PetscCall(KSPGetOperators(sub[k], NULL, &Pk));
      PetscCall(MatGetLocalSize(Pk, &nr, NULL));
      nr /= 2;
      PetscCheck(nr % w == 0, PETSC_COMM_SELF, PETSC_ERR_PLIB,
                 "The block's %" PetscInt_FMT " nodes do not fill rows of %" PetscInt_FMT, nr, w);
      PetscCall(PetscMalloc1(nr, &level));
      for (PetscInt r = 0; r < nr; r++) level[r] = BandLevel(m, m->pcs.asm_box[0] + r % w);
      PetscCall(PCSetBandILU(sub_pc, nr, level));
      PetscCall(PetscFree(level));
    }
  }
  m->pcs.asm_levels_set = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* Whether a block solver under this prefix is left to IcePIC: neither -sub_pc_type nor -sub_pc_factor_levels given. */
static PetscErrorCode BlockSolverUnchosen(const char prefix[], PetscBool *unchosen)
{
  PetscBool type, levels;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsHasName(NULL, prefix, "-pc_type", &type));
  PetscCall(PetscOptionsHasName(NULL, prefix, "-pc_factor_levels", &levels));
  *unchosen = (PetscBool)(!type && !levels);
  PetscFunctionReturn(0);
}

#if defined(PETSC_USE_REAL_DOUBLE) && !defined(PETSC_USE_COMPLEX) /* PCBANDILU exists */
/* The default's block solver: IcePIC's block ILU with its level as the default of -sub_pc_bandilu_level, which then
 * replaces it, as its other options do. */
static PetscErrorCode BlockBandILU(PC sub_pc)
{
  PetscFunctionBeginUser;
  PetscCall(PCBandILURegister());
  PetscCall(PCSetType(sub_pc, PCBANDILU));
  PetscCall(PCBandILUSetUniformLevel(sub_pc, MOMENTUM_ILU_LEVELS));
  PetscCall(PCSetFromOptions(sub_pc));
  PetscFunctionReturn(0);
}
#endif

/* The default fill of the momentum's ILU (MOMENTUM_ILU_LEVELS, where PETSc's is 0) for the blocks of block Jacobi or
 * additive Schwarz, whose solvers exist only after the outer set-up and are factorised at the first solve: given in
 * between, like the bands' levels. A block in 2 x 2 blocks (SeqBAIJ) whose solver nobody chose is factored by IcePIC's
 * ILU at that level on every row, PETSc's ILU(k) to rounding in less than half its time (docs/momentum.md, "The
 * default solver"). A -sub_pc_type, or a -sub_pc_factor_levels, is left alone. */
static PetscErrorCode DefaultSubLevels(Momentum m, KSP ksp)
{
  PC          pc;
  KSP        *sub;
  PetscInt    n = 0;
  PetscBool   bjacobi, isasm;
  const char *prefix;

  PetscFunctionBeginUser;
  if (m->pcs.asm_levels_set) PetscFunctionReturn(0);
  m->pcs.asm_levels_set = PETSC_TRUE;
  PetscCall(KSPSetUp(ksp));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCBJACOBI, &bjacobi));
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCASM, &isasm));
  if (bjacobi)
    PetscCall(PCBJacobiGetSubKSP(pc, &n, NULL, &sub));
  else if (isasm)
    PetscCall(PCASMGetSubKSP(pc, &n, NULL, &sub));
  for (PetscInt k = 0; k < n; k++) {
    PC        sub_pc;
    PetscBool ilu, levels;
    PetscCall(KSPGetPC(sub[k], &sub_pc));
    PetscCall(PCGetOptionsPrefix(sub_pc, &prefix));
    PetscCall(PetscOptionsHasName(NULL, prefix, "-pc_factor_levels", &levels));
    PetscCall(PetscObjectTypeCompare((PetscObject)sub_pc, PCILU, &ilu));
    if (!ilu || levels) continue;
#if defined(PETSC_USE_REAL_DOUBLE) && !defined(PETSC_USE_COMPLEX)
    PetscBool unchosen;
    PetscCall(BlockSolverUnchosen(prefix, &unchosen));
    if (unchosen) {
      Mat       Pk;
      PetscBool seqbaij;
      PetscInt  bs;
      PetscCall(KSPGetOperators(sub[k], NULL, &Pk));
      PetscCall(PetscObjectTypeCompare((PetscObject)Pk, MATSEQBAIJ, &seqbaij));
      PetscCall(MatGetBlockSize(Pk, &bs));
      if (seqbaij && bs == 2) {
        PetscCall(BlockBandILU(sub_pc));
        continue;
      }
    }
#endif
    PetscCall(PCFactorSetLevels(sub_pc, MOMENTUM_ILU_LEVELS));
  }
  PetscFunctionReturn(0);
}

/* The pre-solve of the momentum's KSP: the blocks' levels before their first factorisation, then Eisenstat-Walker's
 * tolerance. -snes_ksp_ew is PETSc's own pre-solve on the SNES's KSP, which KSPSetPreSolve() replaces: without the call
 * on, the option was read and did nothing (the same iterations to the last one). */
static PetscErrorCode MomentumPreSolve(KSP ksp, Vec b, Vec x, void *ctx)
{
  Momentum  m = (Momentum)ctx;
  SNES      snes;
  PetscBool ew;

  PetscFunctionBeginUser;
  PetscCall(m->opt.asm_nbands ? ASMBandLevels(m, ksp) : DefaultSubLevels(m, ksp));
  PetscCall(TSGetSNES(m->ts, &snes));
  PetscCall(SNESKSPGetUseEW(snes, &ew));
  if (ew) PetscCall(KSPPreSolve_SNESEW(ksp, b, x, snes));
  PetscFunctionReturn(0);
}

/* What the bands need beside them, checked where the blocks are made. */
static PetscErrorCode BandOptionsCheck(Momentum m, const char *prefix)
{
  PetscBool set;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsHasName(NULL, prefix, "-sub_pc_factor_levels", &set)); /* which the bands' levels would replace */
  PetscCheck(!set, m->comm, PETSC_ERR_ARG_INCOMP,
             "Options -momentum_asm_band_levels and -sub_pc_factor_levels both set: give one");
  PetscCall(PetscOptionsHasName(NULL, prefix, "-sub_pc_bandilu_level", &set)); /* the same for the rows' levels */
  PetscCheck(!set, m->comm, PETSC_ERR_ARG_INCOMP,
             "Options -momentum_asm_band_levels and -sub_pc_bandilu_level both set: give one");
  for (PetscInt k = 0; k < m->opt.asm_nbands - 1; k++)
    PetscCheck(m->opt.asm_band_edge[k] > 0 && m->opt.asm_band_edge[k] < m->grid->nx, m->comm, PETSC_ERR_ARG_OUTOFRANGE,
               "Option -momentum_asm_band_edges: %" PetscInt_FMT " is not in (0, %" PetscInt_FMT "), the grid's cell columns",
               m->opt.asm_band_edge[k], m->grid->nx);
  PetscFunctionReturn(0);
}

/* -momentum_asm_overlap n: each rank's additive Schwarz block is its box of nodes grown by n on every side, listed
 * row by row across the whole grid. PETSc's own blocks (-pc_asm_overlap) list the rows in its global order, all the
 * rank's own nodes first and the overlap's after them, far from the nodes they couple to; ILU(k) of such a block fills
 * in between (on box2001 with 2 ranks, one graph layer of overlap raised the factorisation's work by a third). */
PetscErrorCode MomentumASMSubdomains(Momentum m, KSP ksp)
{
  Grid          g = m->grid;
  PC            pc;
  PetscBool     isasm, set;
  const char   *prefix;
  PCType        type;
  AO            ao;
  DMDALocalInfo info;
  IS            outers[MOMENTUM_BANDS_MAX], inners[MOMENTUM_BANDS_MAX];
  PetscInt      ys, ye, nb;
  PetscBool     split;
  PetscMPIInt   size;

  PetscFunctionBeginUser;
  if (m->opt.asm_overlap < 0) PetscFunctionReturn(0);
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCASM, &isasm));
  PetscCall(PCGetType(pc, &type));
  PetscCheck(isasm || !m->opt.asm_nbands, m->comm, PETSC_ERR_ARG_INCOMP,
             "Option -momentum_asm_band_levels needs -pc_type asm (the bands are its blocks), not %s", type);
  if (!isasm && !m->opt.asm_overlap_set) { /* the default overlap, of a preconditioner the user replaced */
    m->opt.asm_overlap = -1;
    PetscFunctionReturn(0);
  }
  PetscCheck(isasm, m->comm, PETSC_ERR_ARG_INCOMP, "Option -momentum_asm_overlap %" PetscInt_FMT " needs -pc_type asm, not %s",
             m->opt.asm_overlap, type);
  PetscCall(PCGetOptionsPrefix(pc, &prefix));
  for (PetscInt q = 0; q < 4; q++) { /* PETSc's own ways to choose the blocks */
    const char *other[] = {"-pc_asm_overlap", "-pc_asm_blocks", "-pc_asm_local_blocks", "-pc_asm_dm_subdomains"};
    PetscCall(PetscOptionsHasName(NULL, prefix, other[q], &set));
    PetscCheck(!set || !m->opt.asm_overlap_set, m->comm, PETSC_ERR_ARG_INCOMP,
               "Options -momentum_asm_overlap and %s both set: give one", other[q]);
    if (set) { /* PETSc's blocks, as asked */
      PetscCheck(!m->opt.asm_nbands, m->comm, PETSC_ERR_ARG_INCOMP,
                 "Options -momentum_asm_band_levels and %s both set: the bands are IcePIC's blocks", other[q]);
      m->opt.asm_overlap = -1;
      PetscFunctionReturn(0);
    }
  }
  PetscCallMPI(MPI_Comm_size(m->comm, &size));
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  split = m->opt.asm_nbands && m->opt.asm_band_split == BAND_SPLIT_BLOCKS;
  if (m->opt.asm_nbands && !split) { /* the rank's one block, its nodes row by row */
    m->pcs.asm_box[0] = PetscMax(info.xs - m->opt.asm_overlap, 0);
    m->pcs.asm_box[1] = PetscMin(info.xs + info.xm + m->opt.asm_overlap, info.mx);
    m->pcs.asm_nsub   = 1;
  }
  if (m->opt.asm_nbands) {
    PetscCall(BandOptionsCheck(m, prefix));
    PetscCall(KSPSetPreSolve(ksp, MomentumPreSolve, m)); /* gives the blocks their levels before they are factored */
  } else
    PetscCall(KSPSetPreSolve(ksp, MomentumPreSolve, m));
  /* one block on one rank is the whole matrix: block Jacobi factors it in place, where ASM would copy it first */
  if (size == 1 && !split) {
    PetscBool asm_type, local_type;
    PetscCall(PetscOptionsHasName(NULL, prefix, "-pc_asm_type", &asm_type));
    PetscCall(PetscOptionsHasName(NULL, prefix, "-pc_asm_local_type", &local_type));
    if (!asm_type && !local_type) {        /* both read by ASM alone, and harmless on one block */
      PetscCall(PCSetType(pc, PCBJACOBI)); /* its block solver has ASM's prefix, sub_ */
      PetscFunctionReturn(0);
    }
  }
  PetscCall(DMDAGetAO(g->dau, &ao));
  ys = PetscMax(info.ys - m->opt.asm_overlap, 0), ye = PetscMin(info.ys + info.ym + m->opt.asm_overlap, info.my);
  /* a block for each band this rank meets (without bands or with a level a row, one: the rank's box), grown by the
   * overlap on every side */
  nb              = split ? m->opt.asm_nbands : 1;
  m->pcs.asm_nsub = 0;
  for (PetscInt k = 0; k < nb; k++) {
    PetscInt b0 = k ? m->opt.asm_band_edge[k - 1] : 0, b1 = k < nb - 1 ? m->opt.asm_band_edge[k] : info.mx;
    PetscInt x0 = PetscMax(b0, info.xs), x1 = PetscMin(b1, info.xs + info.xm), n = m->pcs.asm_nsub;

    if (x0 >= x1) continue;
    PetscCall(NodeBoxIS(ao, info.mx, PetscMax(x0 - m->opt.asm_overlap, 0), PetscMin(x1 + m->opt.asm_overlap, info.mx), ys, ye,
                        &outers[n]));
    PetscCall(NodeBoxIS(ao, info.mx, x0, x1, info.ys, info.ys + info.ym, &inners[n]));
    if (split) m->pcs.asm_sub_level[n] = m->opt.asm_band_level[k];
    m->pcs.asm_nsub++;
  }
  PetscCall(PCASMSetLocalSubdomains(pc, m->pcs.asm_nsub, outers, inners));
  PetscCall(PCASMSetOverlap(pc, 0));               /* the blocks hold their overlap already */
  PetscCall(PCASMSetSortIndices(pc, PETSC_FALSE)); /* keep the row-by-row order for the factorisation */
  for (PetscInt k = 0; k < m->pcs.asm_nsub; k++) {
    PetscCall(ISDestroy(&outers[k]));
    PetscCall(ISDestroy(&inners[k]));
  }
  PetscFunctionReturn(0);
}

/* ILU's default fill: one level, where PETSc's is none. With the primal-dual matrix of stiff ice (zeta_0 = 1e12)
 * ILU(0) leaves GMRES stalling; one level completes the stability suite (docs/stability.md). A -pc_factor_levels
 * keeps its own; the blocks of block Jacobi or ASM get theirs at the first solve (DefaultSubLevels). */
PetscErrorCode MomentumILUDefaults(Momentum m, KSP ksp)
{
  PC          pc;
  PetscBool   ilu, set;
  const char *prefix;

  PetscFunctionBeginUser;
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PCGetOptionsPrefix(pc, &prefix));
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCILU, &ilu));
  PetscCall(PetscOptionsHasName(NULL, prefix, "-pc_factor_levels", &set));
  if (ilu && !set) PetscCall(PCFactorSetLevels(pc, MOMENTUM_ILU_LEVELS));
  if (m->opt.asm_overlap < 0) PetscCall(KSPSetPreSolve(ksp, MomentumPreSolve, m));
  PetscFunctionReturn(0);
}

/* -momentum_pc_carry's account, opened afresh at each rebuild. A kept factorisation is a stale one: each solve with it
 * takes more linear iterations than the rebuild's own solve did, and once those extra iterations add up to what a
 * rebuild costs, the next step's first iteration rebuilds (the rule that pays at most twice the better of the two
 * choices made in hindsight). A rebuild's cost in linear iterations is the flops of its set-up (its solve's flops less
 * its iterations at a kept solve's flops an iteration) over a kept solve's flops an iteration, as PETSc counts them
 * on all ranks, so every rank takes the same decision; without flop counts (-1: not known) the factors are kept. Where a
 * step takes several Newton iterations the later ones rebuild anyway, and the carried factors are those of the last
 * velocity's neighbourhood: box2001's first iterations take the iterations of fresh factors to the one. There each
 * account holds one kept solve, which the sum cannot stop: where that one solve alone costs more than a rebuild (ice
 * that moves, the basin), the next steps rebuild without a try, one step after the first such solve, doubling at each
 * one in a row, so that a scene where keeping never pays tries it in ever rarer steps and one where it pays again
 * finds that out within twice the time since it last paid. */
static void CarryOpen(Momentum m)
{
  m->pcs.carry.fresh_its = -1, m->pcs.carry.fresh_flops = 0, m->pcs.carry.excess = 0, m->pcs.carry.cost = -1;
}

void MomentumCarryReset(Momentum m)
{
  CarryOpen(m);
  m->pcs.carry.skip = 0, m->pcs.carry.backoff = 1;
}

/* The linear solve's post-solve: its iterations and flops into the account. */
static PetscErrorCode MomentumCarryPostSolve(KSP ksp, Vec b, Vec x, void *ctx)
{
  Momentum       m = (Momentum)ctx;
  PetscLogDouble local, flops;
  PetscInt       its;
  SNES           snes;
  PetscInt       lag;

  PetscFunctionBeginUser;
  PetscCall(PetscGetFlops(&local));
  local -= m->pcs.carry.flops0;
  PetscCallMPI(MPI_Allreduce(&local, &flops, 1, MPI_DOUBLE, MPI_SUM, m->comm)); /* the Newton iteration's, all ranks */
  PetscCall(KSPGetIterationNumber(ksp, &its));
  PetscCall(TSGetSNES(m->ts, &snes));
  PetscCall(SNESGetLagPreconditioner(snes, &lag));
  if (lag != -1) { /* rebuilt: the account opens with this solve */
    CarryOpen(m);
    m->pcs.carry.fresh_its = its, m->pcs.carry.fresh_flops = flops;
  } else if (m->pcs.carry.kept && m->pcs.carry.fresh_its >= 0) {
    PetscInt extra = PetscMax(its - m->pcs.carry.fresh_its, 0);
    m->pcs.carry.excess += extra;
    if (m->opt.pc_carry_cost >= 0)
      m->pcs.carry.cost = m->opt.pc_carry_cost;
    else if (its > 0 && flops > 0 && !m->pcs.use_mf) { /* a matrix-free operator's iterations are not the rebuilt one's */
      PetscLogDouble per_it = flops / its;
      m->pcs.carry.cost     = PetscMax((m->pcs.carry.fresh_flops - m->pcs.carry.fresh_its * per_it) / per_it, 0);
    }
    if (m->pcs.carry.cost >= 0 && extra >= m->pcs.carry.cost) { /* this one try lost: skip the next, doubling */
      m->pcs.carry.skip = m->pcs.carry.backoff;
      m->pcs.carry.backoff *= 2;
    } else
      m->pcs.carry.backoff = 1;
  }
  PetscFunctionReturn(0);
}

/* -momentum_pc_carry, -momentum_pc_keep_rtol: at the start of each Newton iteration (SNESSetUpdate), before the
 * matrix is formed, whether this iteration keeps the preconditioner: a step's first iteration keeps the last step's
 * if the step is the same and it was solved and the account above allows; a later one keeps it once its residual is
 * below -momentum_pc_keep_rtol times the step's initial residual. The SNES lag then keeps it (-1) or rebuilds it (1),
 * and with -momentum_mf_kept the kept iterations take the matrix's action from differences of the residual. */
static PetscErrorCode KeepFactors(Momentum m, SNES snes, PetscInt its)
{
  PetscBool keep = PETSC_FALSE;
  PetscReal dt;

  PetscFunctionBeginUser;
  PetscCall(TSGetTimeStep(m->ts, &dt));
  m->pcs.carry.kept = PETSC_FALSE;
  if (its == 0) {
    keep = m->opt.pc_carry && m->pcs.pc_dt == dt && m->pcs.carry.fresh_its >= 0;
    if (keep && m->pcs.carry.cost >= 0) keep = (PetscBool)(m->pcs.carry.excess < m->pcs.carry.cost);
    if (keep && m->pcs.carry.skip > 0) {
      m->pcs.carry.skip--;
      keep = PETSC_FALSE;
    }
    m->pcs.carry.kept = keep;
  } else if (m->opt.pc_keep_rtol > 0) {
    PetscReal *hist, fnorm;
    PetscInt   nh;
    PetscCall(SNESGetConvergenceHistory(snes, &hist, NULL, &nh));
    PetscCall(SNESGetFunctionNorm(snes, &fnorm));
    keep = nh > 0 && fnorm < m->opt.pc_keep_rtol * hist[0];
  }
  PetscCall(SNESSetLagPreconditioner(snes, keep ? -1 : 1));
  m->pcs.use_mf = m->opt.mf_kept && keep;
  if (m->opt.pc_carry) PetscCall(PetscGetFlops(&m->pcs.carry.flops0));
  PetscFunctionReturn(0);
}

/* The iterations of the solvers inside the momentum SNES (a nonlinear preconditioner, FAS's smoothers and coarse
 * solve): the TS counts only the outer SNES's, so each inner one gets a monitor that adds its iterations and their
 * linear iterations to the run's figures. They are looked for before each step and at the start of each outer
 * iteration: FAS makes its smoothers when it is set up, inside the step's first solve. */
typedef struct {
  Momentum m;
  PetscInt lin; /* the solve's linear iterations so far */
} InnerCount;

static PetscErrorCode InnerMonitor(SNES s, PetscInt it, PetscReal fnorm, void *ctx)
{
  InnerCount *c = (InnerCount *)ctx;
  PetscInt    lin;

  PetscFunctionBeginUser;
  (void)fnorm;
  PetscCall(SNESGetLinearSolveIterations(s, &lin));
  if (it == 0)
    c->lin = 0; /* a new solve: SNESSolve resets the count */
  else
    c->m->stats.inner_snes_its++;
  c->m->stats.inner_ksp_its += lin - c->lin;
  c->lin = lin;
  PetscFunctionReturn(0);
}

static PetscErrorCode InnerCountDestroy(void **ctx)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(*ctx));
  PetscFunctionReturn(0);
}

static PetscErrorCode InnerSolversCount(Momentum m, SNES s, PetscBool outer)
{
  PetscBool fas, has;
  PetscInt  levels;
  SNES      inner;

  PetscFunctionBeginUser;
  if (!s) PetscFunctionReturn(0);
  if (!outer) {
    PetscBool seen = PETSC_FALSE;
    for (PetscInt k = 0; k < m->stats.ninner; k++) seen = (PetscBool)(seen || m->stats.inner[k] == s);
    if (!seen) {
      InnerCount *c;
      PetscCheck(m->stats.ninner < (PetscInt)PETSC_STATIC_ARRAY_LENGTH(m->stats.inner), m->comm, PETSC_ERR_SUP,
                 "More than %d solvers inside the momentum SNES", (int)PETSC_STATIC_ARRAY_LENGTH(m->stats.inner));
      PetscCall(PetscNew(&c));
      c->m = m;
      PetscCall(SNESMonitorSet(s, InnerMonitor, c, InnerCountDestroy));
      m->stats.inner[m->stats.ninner++] = s;
    }
  }
  PetscCall(SNESHasNPC(s, &has));
  if (has) {
    PetscCall(SNESGetNPC(s, &inner));
    PetscCall(InnerSolversCount(m, inner, PETSC_FALSE));
  }
  PetscCall(PetscObjectTypeCompare((PetscObject)s, SNESFAS, &fas));
  if (!fas) PetscFunctionReturn(0);
  PetscCall(SNESFASGetLevels(s, &levels));
  for (PetscInt l = 0; l < levels; l++) {
    SNES cycle, sm;
    PetscCall(SNESFASGetCycleSNES(s, l, &cycle));
    if (l == 0) {
      PetscCall(SNESFASCycleGetCorrection(cycle, &sm)); /* the coarse solve */
      PetscCall(InnerSolversCount(m, sm, PETSC_FALSE));
    }
    PetscCall(SNESFASCycleGetSmootherDown(cycle, &sm));
    PetscCall(InnerSolversCount(m, sm, PETSC_FALSE));
    PetscCall(SNESFASCycleGetSmootherUp(cycle, &sm));
    PetscCall(InnerSolversCount(m, sm, PETSC_FALSE));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumInnerSolversCount(Momentum m, SNES snes)
{
  PetscFunctionBeginUser;
  PetscCall(InnerSolversCount(m, snes, PETSC_TRUE));
  PetscFunctionReturn(0);
}

/* The SNES's update: the inner solvers counted (FAS makes its smoothers in its set-up), and the factors kept or not. */
static PetscErrorCode MomentumIterationStart(SNES snes, PetscInt its)
{
  Momentum       m;
  PetscContainer c;

  PetscFunctionBeginUser;
  PetscCall(PetscObjectQuery((PetscObject)snes, "IcePIC_Momentum", (PetscObject *)&c));
  PetscCheck(c, PetscObjectComm((PetscObject)snes), PETSC_ERR_PLIB, "The momentum SNES has lost its solver");
  PetscCall(PetscContainerGetPointer(c, (void **)&m));
  PetscCall(InnerSolversCount(m, snes, PETSC_TRUE));
  if (m->opt.pc_carry || m->opt.pc_keep_rtol > 0) PetscCall(KeepFactors(m, snes, its));
  PetscFunctionReturn(0);
}

/* Installs MomentumIterationStart() as the SNES's update, with the solver it reads composed on the SNES. */
PetscErrorCode MomentumIterationStartSetUp(Momentum m, SNES snes)
{
  PetscContainer c;

  PetscFunctionBeginUser;
  PetscCall(PetscContainerCreate(m->comm, &c));
  PetscCall(PetscContainerSetPointer(c, m));
  PetscCall(PetscObjectCompose((PetscObject)snes, "IcePIC_Momentum", (PetscObject)c));
  MomentumCarryReset(m);
  if (m->opt.pc_carry) {
    KSP ksp;
    PetscCall(SNESGetKSP(snes, &ksp));
    PetscCall(KSPSetPostSolve(ksp, MomentumCarryPostSolve, m));
  }
  PetscCall(PetscContainerDestroy(&c));
  PetscCall(SNESSetUpdate(snes, MomentumIterationStart));
  PetscFunctionReturn(0);
}

/* -help: the default's blocks get their solvers at the first solve, after -help has printed, so their options (the
 * block ILU's -sub_pc_bandilu_*) would never show; listed here from a solver made as DefaultSubLevels() makes them,
 * for nothing else. Only where the blocks will be IcePIC's block ILU. */
PetscErrorCode MomentumHelpBlocks(Momentum m, KSP ksp)
{
  PC          pc;
  PetscBool   help, blocks, unchosen;
  const char *prefix;
  char        sub_prefix[256];

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsHasHelp(NULL, &help));
  if (!help || !MomentumStorageBlocked(m)) PetscFunctionReturn(0);
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PetscObjectTypeCompareAny((PetscObject)pc, &blocks, PCASM, PCBJACOBI, ""));
  PetscCall(PCGetOptionsPrefix(pc, &prefix));
  PetscCall(PetscSNPrintf(sub_prefix, sizeof(sub_prefix), "%ssub_", prefix ? prefix : ""));
  PetscCall(BlockSolverUnchosen(sub_prefix, &unchosen));
  if (!blocks || !unchosen) PetscFunctionReturn(0);
#if defined(PETSC_USE_REAL_DOUBLE) && !defined(PETSC_USE_COMPLEX)
  {
    PC sub;
    PetscCall(PCCreate(m->comm, &sub));
    PetscCall(PCSetOptionsPrefix(sub, sub_prefix));
    PetscCall(BlockBandILU(sub));
    PetscCall(PCDestroy(&sub));
  }
#endif
  PetscFunctionReturn(0);
}
