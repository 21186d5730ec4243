/* Geometric multigrid on the staggered grid (-pc_type mg): the transfers between levels of the C-grid, which PCMG
 * then uses with Galerkin coarse operators (R A P, R = P^T).
 *
 * Why not the DMDA's own interpolation: it treats (u, v) as two fields at the nodes (Q1), while u lives on the west
 * faces and v on the south faces of the cells, half a cell off; and it knows neither the land mask nor the unused
 * slots of the last node row and column. Here each level is the cells of the level below taken in 2 x 2 blocks, and
 *  - a coarse face is sea (or open) where one of the two fine faces it covers is: land is coarsened with the sea
 *    winning, so a strait one cell wide stays open on every level;
 *  - a fine sea face takes its value from the nearest coarse faces, linear across its normal (the coarse face it
 *    lies on, or halfway between two) and 3/4, 1/4 along it (coarse faces lie at 1 and 3 fine half-cells), using only
 *    coarse sea faces and renormalised, so that a uniform drift is interpolated exactly up to a coast;
 *  - a fine shut face (coast, wall, unused slot: an identity row of the matrix) takes nothing, so that no correction
 *    leaks onto land; a coarse shut face maps onto the shut fine face at its own position, so that its Galerkin row
 *    is that identity row (no empty rows or zero pivots on the coarse levels).
 * The open-water mass floor, the drag and the open sides' zero-gradient rows reach the coarse levels through the
 * Galerkin product, with nothing written twice. */
#include "momentum_impl.h"

/* One level: its cells, how the ranks share its nodes (the velocity DMDA's layout: starts of the node ranges, the
 * last rank owning the extra node) and which face slots are sea or open. */
typedef struct {
  PetscInt   nx, ny, px, py;
  PetscInt  *xs, *ys; /* px + 1 and py + 1 starts of the ranks' node ranges */
  PetscInt  *ox, *oy; /* the rank column (row) that owns node column (row) i */
  PetscInt  *offset;  /* px py + 1: the first global index of each rank */
  PetscBool *sea[2];  /* (nx + 1)(ny + 1) per component: the slot is an unknown (sea or open side) */
} MGLevel;

static inline PetscInt LevelIndex(const MGLevel *L, PetscInt i, PetscInt j, PetscInt c)
{
  const PetscInt p = L->ox[i], q = L->oy[j], r = q * L->px + p, xm = L->xs[p + 1] - L->xs[p];
  return L->offset[r] + ((j - L->ys[q]) * xm + (i - L->xs[p])) * 2 + c;
}

static PetscErrorCode LevelLayout(MGLevel *L)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMalloc3(L->nx + 1, &L->ox, L->ny + 1, &L->oy, L->px * L->py + 1, &L->offset));
  for (PetscInt p = 0; p < L->px; p++)
    for (PetscInt i = L->xs[p]; i < L->xs[p + 1]; i++) L->ox[i] = p;
  for (PetscInt q = 0; q < L->py; q++)
    for (PetscInt j = L->ys[q]; j < L->ys[q + 1]; j++) L->oy[j] = q;
  L->offset[0] = 0;
  for (PetscInt q = 0; q < L->py; q++)
    for (PetscInt p = 0; p < L->px; p++)
      L->offset[q * L->px + p + 1] = L->offset[q * L->px + p] + 2 * (L->xs[p + 1] - L->xs[p]) * (L->ys[q + 1] - L->ys[q]);
  PetscFunctionReturn(0);
}

static PetscErrorCode LevelDestroy(MGLevel *L)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree2(L->xs, L->ys));
  PetscCall(PetscFree3(L->ox, L->oy, L->offset));
  PetscCall(PetscFree2(L->sea[0], L->sea[1]));
  PetscFunctionReturn(0);
}

/* The finest level: the momentum grid, its velocity DMDA's layout and FaceKindOf()'s unknowns. */
static PetscErrorCode LevelFine(Grid g, MGLevel *L)
{
  const PetscInt *lx, *ly;
  PetscInt        m, n, nn = (g->nx + 1) * (g->ny + 1);

  PetscFunctionBeginUser;
  PetscCall(DMDAGetInfo(g->dau, NULL, NULL, NULL, NULL, &m, &n, NULL, NULL, NULL, NULL, NULL, NULL, NULL));
  PetscCall(DMDAGetOwnershipRanges(g->dau, &lx, &ly, NULL));
  L->nx = g->nx, L->ny = g->ny, L->px = m, L->py = n;
  PetscCall(PetscMalloc2(m + 1, &L->xs, n + 1, &L->ys));
  L->xs[0] = L->ys[0] = 0;
  for (PetscInt p = 0; p < m; p++) L->xs[p + 1] = L->xs[p] + lx[p];
  for (PetscInt q = 0; q < n; q++) L->ys[q + 1] = L->ys[q] + ly[q];
  PetscCall(LevelLayout(L));
  PetscCall(PetscMalloc2(nn, &L->sea[0], nn, &L->sea[1]));
  for (PetscInt j = 0; j <= g->ny; j++)
    for (PetscInt i = 0; i <= g->nx; i++)
      for (PetscInt c = 0; c < 2; c++) L->sea[c][j * (g->nx + 1) + i] = (PetscBool)(FaceKindOf(g, i, j, c) != FACE_SHUT);
  PetscFunctionReturn(0);
}

/* The level above F: cells in 2 x 2 blocks; node ic goes to the rank that owns fine node 2 ic. */
static PetscErrorCode LevelCoarsen(const MGLevel *F, MGLevel *C)
{
  PetscInt nn;

  PetscFunctionBeginUser;
  C->nx = F->nx / 2, C->ny = F->ny / 2, C->px = F->px, C->py = F->py;
  nn = (C->nx + 1) * (C->ny + 1);
  PetscCall(PetscMalloc2(C->px + 1, &C->xs, C->py + 1, &C->ys));
  for (PetscInt p = 0; p < C->px; p++) C->xs[p] = (F->xs[p] + 1) / 2;
  for (PetscInt q = 0; q < C->py; q++) C->ys[q] = (F->ys[q] + 1) / 2;
  C->xs[C->px] = C->nx + 1, C->ys[C->py] = C->ny + 1;
  PetscCall(LevelLayout(C));
  PetscCall(PetscMalloc2(nn, &C->sea[0], nn, &C->sea[1]));
  for (PetscInt jc = 0; jc <= C->ny; jc++)
    for (PetscInt ic = 0; ic <= C->nx; ic++) {
      const PetscInt f = 2 * jc * (F->nx + 1) + 2 * ic, k = jc * (C->nx + 1) + ic;
      C->sea[0][k] = (PetscBool)(jc < C->ny && (F->sea[0][f] || F->sea[0][f + F->nx + 1]));
      C->sea[1][k] = (PetscBool)(ic < C->nx && (F->sea[1][f] || F->sea[1][f + 1]));
    }
  PetscFunctionReturn(0);
}

/* The coarse positions a fine index takes weights from, along the normal (faces on fine node lines) or along the
 * tangent (faces at fine half-cells, coarse ones at 1 and 3 of them), and their weights. */
static PetscInt Normal1D(PetscInt i, PetscInt ic[2], PetscReal w[2])
{
  if (i % 2 == 0) {
    ic[0] = i / 2, w[0] = 1;
    return 1;
  }
  ic[0] = (i - 1) / 2, ic[1] = (i + 1) / 2, w[0] = w[1] = 0.5;
  return 2;
}
static PetscInt Tangent1D(PetscInt j, PetscInt nc, PetscInt jc[2], PetscReal w[2])
{
  PetscInt n = 0;
  jc[n] = j / 2, w[n++] = 0.75;
  jc[n] = j % 2 ? j / 2 + 1 : j / 2 - 1, w[n] = 0.25;
  if (jc[n] >= 0 && jc[n] < nc) n++; /* beyond the last coarse face: constant, by the renormalisation */
  return n;
}

/* The interpolation from C to F: rows are F's unknowns owned here, columns C's. */
static PetscErrorCode InterpolationCreate(MPI_Comm comm, const MGLevel *F, const MGLevel *C, PetscMPIInt rank, Mat *P)
{
  const PetscInt p = rank % F->px, q = rank / F->px, r = q * F->px + p;
  const PetscInt rc   = q * C->px + p;
  PetscInt       nloc = F->offset[r + 1] - F->offset[r], cloc = C->offset[rc + 1] - C->offset[rc];

  PetscFunctionBeginUser;
  PetscCall(MatCreateAIJ(comm, nloc, cloc, PETSC_DETERMINE, PETSC_DETERMINE, 4, NULL, 4, NULL, P));
  PetscCall(MatSetOption(*P, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  for (PetscInt j = F->ys[q]; j < F->ys[q + 1]; j++)
    for (PetscInt i = F->xs[p]; i < F->xs[p + 1]; i++)
      for (PetscInt c = 0; c < 2; c++) {
        const PetscInt k = j * (F->nx + 1) + i, row = LevelIndex(F, i, j, c);
        PetscInt       cols[4], n                   = 0;
        PetscScalar    vals[4];
        if (!F->sea[c][k]) { /* a shut face: the coarse shut face on top of it keeps an identity row */
          if (i % 2 == 0 && j % 2 == 0 && !C->sea[c][(j / 2) * (C->nx + 1) + i / 2]) {
            cols[0] = LevelIndex(C, i / 2, j / 2, c), vals[0] = 1;
            PetscCall(MatSetValues(*P, 1, &row, 1, cols, vals, INSERT_VALUES));
          }
          continue;
        }
        {
          PetscInt  a[2], b[2], na, nb, nct = c ? C->nx : C->ny;
          PetscReal wa[2], wb[2], sum = 0;
          na = Normal1D(c ? j : i, a, wa); /* u: normal x; v: normal y */
          nb = Tangent1D(c ? i : j, nct, b, wb);
          for (PetscInt s = 0; s < na; s++)
            for (PetscInt t = 0; t < nb; t++) {
              const PetscInt ic = c ? b[t] : a[s], jc = c ? a[s] : b[t];
              if (!C->sea[c][jc * (C->nx + 1) + ic]) continue;
              cols[n] = LevelIndex(C, ic, jc, c), vals[n] = wa[s] * wb[t], sum += vals[n++];
            }
          for (PetscInt s = 0; s < n; s++) vals[s] /= sum;
          if (n) PetscCall(MatSetValues(*P, 1, &row, n, cols, vals, INSERT_VALUES));
        }
      }
  PetscCall(MatAssemblyBegin(*P, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(*P, MAT_FINAL_ASSEMBLY));
  PetscFunctionReturn(0);
}

/* The most levels the grid allows: every level's cells split in 2 x 2 down to at least 4 a side. */
static PetscInt LevelsMax(Grid g)
{
  PetscInt l = 1, nx = g->nx, ny = g->ny;
  while (nx % 2 == 0 && ny % 2 == 0 && nx / 2 >= 4 && ny / 2 >= 4) nx /= 2, ny /= 2, l++;
  return l;
}

/* With -pc_type mg: the levels (-pc_mg_levels, by default as many as the grid allows), the C-grid's transfers
 * (-momentum_mg_transfer cgrid) and Galerkin coarse operators (unless -pc_mg_galerkin says otherwise). */
PetscErrorCode MomentumMGSetUp(Momentum m, KSP ksp)
{
  Grid        g = m->grid;
  PC          pc;
  PetscBool   ismg, given;
  PetscInt    levels;
  const char *prefix;
  PetscMPIInt rank;
  MGLevel    *L;

  PetscFunctionBeginUser;
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCMG, &ismg));
  PetscCall(PCGetOptionsPrefix(pc, &prefix));
  if (!ismg) {
    PetscCheck(m->opt.mg_transfer == MG_TRANSFER_CGRID || !m->opt.mg_transfer_set, m->comm, PETSC_ERR_ARG_INCOMP,
               "Option -momentum_mg_transfer needs -pc_type mg");
    PetscFunctionReturn(0);
  }
  { /* PETSc 3.18's PCMG, under a matrix-free operator, restricts the theta method's state to coarse DMs it makes for
     * that operator, which have no vectors: it stops inside PCSetUp_MG with "Must call DMShellSetGlobalVector()" (cgrid
     * transfers) or an index out of range (dmda). Refused here, before the run, instead. */
    PetscBool mfop;
    PetscCall(PetscOptionsHasName(NULL, prefix, "-snes_mf_operator", &mfop));
    PetscCheck(m->opt.jacobian != JACOBIAN_JFNK && !mfop, m->comm, PETSC_ERR_ARG_INCOMP,
               "Option -pc_type mg with a matrix-free operator (%s): PETSc 3.18's multigrid cannot set up its coarse "
               "levels under it. Use -pc_type mg with -momentum_jacobian newton or primaldual (options/solvers/mg.opts), "
               "or the matrix-free operator with -pc_type asm or gamg (options/solvers/jfnk.opts)",
               mfop ? "-snes_mf_operator" : "-momentum_jacobian jfnk");
  }
  PetscCall(PetscOptionsHasName(NULL, prefix, "-pc_mg_levels", &given));
  PetscCall(PCMGGetLevels(pc, &levels));
  if (!given) {
    if (LevelsMax(g) == 1)
      PetscCall(PetscPrintf(m->comm,
                            "IcePIC: note: -pc_type mg on %" PetscInt_FMT " x %" PetscInt_FMT
                            " cells: the grid does not halve (a side odd, or under 8 cells), so the multigrid has one level, "
                            "its smoother alone; sides of 2^k times 4 to 7 cells give k + 1 levels\n",
                            g->nx, g->ny));
    PetscCall(PCMGSetLevels(pc, LevelsMax(g), NULL));
    PetscCall(PCSetFromOptions(pc)); /* the new levels' smoothers read their -mg_levels_ options */
    PetscCall(PCMGGetLevels(pc, &levels));
  }
  PetscCall(PetscOptionsHasName(NULL, prefix, "-pc_mg_galerkin", &given));
  if (!given) PetscCall(PCMGSetGalerkin(pc, PC_MG_GALERKIN_PMAT));
  PetscCheck(!MomentumStorageBlocked(m), m->comm, PETSC_ERR_ARG_INCOMP,
             "Option -pc_type mg: the Galerkin coarse operators need -momentum_mat_type aij (or auto), not %s", m->opt.mat_type);
  { /* smoothers by measurement (docs/momentum.md): Richardson with block Jacobi/ILU(0), unless given; PETSc's
     * Chebyshev/SOR needs twice the iterations on the basin and its eigenvalue estimates at every set-up */
    char      opt[64];
    PetscBool kgiven, pgiven;
    PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%smg_levels_ksp_type", prefix ? prefix : ""));
    PetscCall(PetscOptionsHasName(NULL, NULL, opt, &kgiven));
    PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%smg_levels_pc_type", prefix ? prefix : ""));
    PetscCall(PetscOptionsHasName(NULL, NULL, opt, &pgiven));
    for (PetscInt l = 1; l < levels; l++) {
      KSP smoother;
      PC  spc;
      PetscCall(PCMGGetSmoother(pc, l, &smoother));
      PetscCall(KSPGetPC(smoother, &spc));
      if (!kgiven) PetscCall(KSPSetType(smoother, KSPRICHARDSON));
      if (!pgiven) PetscCall(PCSetType(spc, PCBJACOBI));
    }
  }
  if (m->opt.mg_transfer == MG_TRANSFER_DMDA || levels < 2) PetscFunctionReturn(0);
  PetscCheck(levels <= LevelsMax(g), m->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Option -pc_mg_levels %" PetscInt_FMT " with -momentum_mg_transfer cgrid: the %" PetscInt_FMT " x %" PetscInt_FMT
             " cells split in 2 x 2 down to at least 4 a side allow at most %" PetscInt_FMT " levels",
             levels, g->nx, g->ny, LevelsMax(g));
  PetscCallMPI(MPI_Comm_rank(m->comm, &rank));
  PetscCall(PetscCalloc1(levels, &L));
  PetscCall(LevelFine(g, &L[levels - 1]));
  for (PetscInt l = levels - 1; l > 0; l--) {
    Mat P;
    PetscCall(LevelCoarsen(&L[l], &L[l - 1]));
    PetscCall(InterpolationCreate(m->comm, &L[l], &L[l - 1], rank, &P));
    PetscCall(PCMGSetInterpolation(pc, l, P));
    PetscCall(MatDestroy(&P));
  }
  for (PetscInt l = 0; l < levels; l++) PetscCall(LevelDestroy(&L[l]));
  PetscCall(PetscFree(L));
  PetscFunctionReturn(0);
}
