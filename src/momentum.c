#include "momentum.h"
#include "options.h"
#include "log.h"
#include "bandilu.h"
#include <stdint.h>

const char *const MomentumTypes[]   = {"vp", "prescribed", "MomentumType", "MOMENTUM_", NULL};
const char *const BandSplits[]      = {"blocks", "rows", "BandSplit", "BAND_SPLIT_", NULL};
const char *const JacobianTypes[]   = {"jfnk", "picard", "newton", "colored", "primaldual", "JacobianType", "JACOBIAN_", NULL};
const char *const PrescribedTypes[] = {"uniform", "rotation", "PrescribedType", "PRESCRIBED_", NULL};

PetscErrorCode MomentumCreate(MPI_Comm comm, Momentum *momentum)
{
  Momentum m;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&m));
  m->comm         = comm;
  m->mass_min     = 1.0;
  m->retry_max    = 4;
  m->retry_factor = 0.5;
  m->dt           = 9.0;
  m->max_time     = 3600.0;
  m->max_steps    = PETSC_MAX_INT;
  m->asm_overlap  = 4;  /* two reaches of the stencil (2 nodes): the default preconditioner's blocks (docs/stability.md) */
  m->speed_last   = -1; /* not known before the first step */
  m->its_max      = -1;
  m->jacobian     = JACOBIAN_PRIMALDUAL; /* the one default that completes the stiff cases (docs/stability.md) */
  PetscCall(PetscStrncpy(m->mat_type, "auto", sizeof(m->mat_type)));
  *momentum = m;
  PetscFunctionReturn(0);
}

/* Stands for -momentum_mat_type auto in the check of the type's name; never called. */
static PetscErrorCode MatCreate_Auto(Mat A)
{
  PetscFunctionBeginUser;
  SETERRQ(PetscObjectComm((PetscObject)A), PETSC_ERR_PLIB, "-momentum_mat_type auto is resolved at set-up");
}

PetscErrorCode MomentumSetFromOptions(Momentum m)
{
  PetscInt  nc = 2;
  PetscBool set;

  PetscFunctionBeginUser;
  PetscCall(MatInitializePackage()); /* the list of matrix types, for -momentum_mat_type */
  PetscOptionsBegin(m->comm, "momentum_",
                    "Momentum: the implicit VP solve (TS, SNES and KSP take their own -ts_, -snes_, -ksp_, -pc_ options)", NULL);
  PetscCall(PetscOptionsReal("-u0", "Initial x-velocity of the ice, uniform (m/s), in [-100, 100]", NULL, m->u0, &m->u0, NULL));
  PetscCall(PetscOptionsReal("-v0", "Initial y-velocity of the ice, uniform (m/s), in [-100, 100]", NULL, m->v0, &m->v0, NULL));
  PetscCall(PetscOptionsBool("-advection", "Keep the momentum advection terms U dU/dx + V dU/dy of Eq. 10 (centred)", NULL,
                             m->advection, &m->advection, NULL));
  PetscCall(PetscOptionsEnum(
      "-mms", "Manufactured solution for verification: none, viscous or plastic (with -transport none; solved steady)", NULL,
      MMSTypes, (PetscEnum)m->mms.type, (PetscEnum *)&m->mms.type, NULL));
  m->mms.U0 = 0.1;
  m->mms.h0 = 0.5;
  PetscCall(PetscOptionsReal("-mms_speed", "Velocity scale of the manufactured solution (m/s), in (0, 10]", NULL, m->mms.U0,
                             &m->mms.U0, NULL));
  PetscCall(PetscOptionsEnum(
      "-jacobian",
      "The nonlinear solve: jfnk (Newton-Krylov with the true Jacobian's action, preconditioned by the Picard matrix), "
      "picard (the hand-written Picard matrix: viscosities and drag frozen), newton (the hand-written Newton Jacobian), "
      "colored (Newton with a Jacobian by coloured finite differences) or primaldual (Newton's matrix with the plastic "
      "flow direction carried as a dual variable that takes its own linearised step, as in the primal-dual Newton method "
      "of Shih et al. 2023; full steps unless -snes_linesearch_type says otherwise)",
      NULL, JacobianTypes, (PetscEnum)m->jacobian, (PetscEnum *)&m->jacobian, NULL));
  PetscCall(PetscOptionsEnum(
      "-type", "vp: solve the viscous-plastic momentum equation; prescribed: a velocity field given by -prescribed_*", NULL,
      MomentumTypes, (PetscEnum)m->type, (PetscEnum *)&m->type, NULL));
  PetscCall(PetscOptionsReal(
      "-mass_min",
      "Minimum ice mass per area at a face (kg/m^2), in (0, 1e4]; below it the face is free drift of this mass (open water)",
      NULL, m->mass_min, &m->mass_min, NULL));
  PetscCall(PetscOptionsInt("-retry_max", "Retries of a step whose nonlinear solve failed (1), in [0, 30]", NULL, m->retry_max,
                            &m->retry_max, NULL));
  PetscCall(PetscOptionsReal("-retry_factor", "Time-step factor of each retry (1), in (0, 1)", NULL, m->retry_factor,
                             &m->retry_factor, NULL));
  PetscCall(PetscOptionsBool("-pc_carry",
                             "Keep the preconditioner of a step's last Newton iteration for the next step's first one (whose "
                             "matrix is at nearly the same velocity); off by default, and not with -snes_lag_preconditioner",
                             NULL, m->pc_carry, &m->pc_carry, NULL));
  PetscCall(PetscOptionsReal(
      "-pc_keep_rtol",
      "Keep the preconditioner for a Newton iteration whose residual is already below this fraction of the step's initial "
      "residual (1), in [0, 1); 0: rebuild it at every iteration. Near convergence the matrix changes little. Not with "
      "-snes_lag_preconditioner",
      NULL, m->pc_keep_rtol, &m->pc_keep_rtol, NULL));
  PetscCall(PetscOptionsBool("-mf_kept",
                             "Newton iterations that keep the preconditioner (-momentum_pc_carry, -momentum_pc_keep_rtol) take "
                             "the matrix's action from differences of the residual instead of assembling it (with newton or "
                             "primaldual: the primal-dual matrix is Newton's at a step's first iteration)",
                             NULL, m->mf_kept, &m->mf_kept, NULL));
  PetscCall(PetscOptionsInt(
      "-asm_overlap",
      "With -pc_type asm (the default): each rank's block is its own nodes and this many more on every side (nodes), listed "
      "row by row across the grid, so that its ILU sees a banded matrix, in [0, 1000]; -1: PETSc's blocks (-pc_asm_overlap, "
      "also taken when one of PETSc's ASM options is given). On one rank the one block (without -momentum_asm_band_levels) "
      "is the whole matrix, factored in place as block Jacobi's",
      NULL, m->asm_overlap, &m->asm_overlap, &m->asm_overlap_set));
  {
    PetscInt  ne = MOMENTUM_BANDS_MAX - 1, nl = MOMENTUM_BANDS_MAX;
    PetscBool se, sl;
    PetscCall(PetscOptionsIntArray(
        "-asm_band_edges",
        "With -momentum_asm_band_levels: where bands of the grid meet (cell columns, counted from 0 at the west edge), "
        "increasing, each in (0, columns)",
        NULL, m->asm_band_edge, &ne, &se));
    PetscCall(PetscOptionsIntArray(
        "-asm_band_levels",
        "With -momentum_asm_overlap and ILU blocks: the ILU fill level of each band (1), west to east (one more than "
        "-momentum_asm_band_edges), each in [0, 20], in place of "
        "-sub_pc_factor_levels. Each rank's part of a band is its own additive Schwarz block, grown by -momentum_asm_overlap: "
        "where the ice is weak its rows are nearly diagonal, and little fill does. The bands stay where they are for the run",
        NULL, m->asm_band_level, &nl, &sl));
    PetscCheck(se == sl, m->comm, PETSC_ERR_ARG_WRONG,
               "Options -momentum_asm_band_edges and -momentum_asm_band_levels go together: %s given alone",
               se ? "-momentum_asm_band_edges" : "-momentum_asm_band_levels");
    if (se) {
      PetscCheck(nl == ne + 1, m->comm, PETSC_ERR_ARG_WRONG,
                 "Option -momentum_asm_band_levels has %" PetscInt_FMT " values; it needs one more than the %" PetscInt_FMT
                 " of -momentum_asm_band_edges",
                 nl, ne);
      for (PetscInt k = 0; k < nl; k++)
        PetscCall(OptionsCheckInt(m->comm, "momentum_asm_band_levels", m->asm_band_level[k], 0, 20));
      for (PetscInt k = 1; k < ne; k++)
        PetscCheck(m->asm_band_edge[k] > m->asm_band_edge[k - 1], m->comm, PETSC_ERR_ARG_OUTOFRANGE,
                   "Option -momentum_asm_band_edges must increase: %" PetscInt_FMT " follows %" PetscInt_FMT, m->asm_band_edge[k],
                   m->asm_band_edge[k - 1]);
      m->asm_nbands = nl;
    }
    PetscCall(PetscOptionsEnum(
        "-asm_band_split",
        "With -momentum_asm_band_levels: blocks (each rank's part of each band is its own additive Schwarz block, with "
        "PETSc's ILU) or rows (each rank has one block, factored by IcePIC's ILU with each node's fill level from its band: "
        "no copies of the blocks, no overlaps between the bands; needs -momentum_mat_type baij)",
        NULL, BandSplits, (PetscEnum)m->asm_band_split, (PetscEnum *)&m->asm_band_split, NULL));
  }
  PetscCall(PetscOptionsFList("-mat_type",
                              "Storage of the momentum matrix: auto (baij under ILU, block Jacobi or additive Schwarz, whose "
                              "incomplete factors it makes stronger and faster; aij under any other preconditioner), aij "
                              "(points), baij (2 x 2 blocks, the u and v of a node), or another PETSc matrix type",
                              "MatSetType", MatList, m->mat_type, m->mat_type, sizeof(m->mat_type), NULL));
  PetscOptionsEnd();
  PetscCall(OptionsCheckReal(m->comm, "momentum_pc_keep_rtol", "(dimensionless)", m->pc_keep_rtol, 0.0, 1.0, RANGE_HI_OPEN));
  PetscCall(OptionsCheckInt(m->comm, "momentum_asm_overlap", m->asm_overlap, -1, 1000));
  {
    PetscBool baij;
    baij = (PetscBool)(!strcmp(m->mat_type, MATBAIJ) || !strcmp(m->mat_type, MATSEQBAIJ) || !strcmp(m->mat_type, MATMPIBAIJ) ||
                       !strcmp(m->mat_type, "auto")); /* the bands' additive Schwarz takes baij */
    PetscCheck(!m->asm_nbands || m->asm_band_split == BAND_SPLIT_BLOCKS || baij, m->comm, PETSC_ERR_ARG_INCOMP,
               "Option -momentum_asm_band_split rows needs -momentum_mat_type baij (2 x 2 blocks), not %s", m->mat_type);
  }
  PetscCheck(!m->asm_nbands || m->asm_overlap >= 0, m->comm, PETSC_ERR_ARG_INCOMP,
             "Option -momentum_asm_band_levels needs -momentum_asm_overlap >= 0 (the bands are its blocks), not %" PetscInt_FMT,
             m->asm_overlap);
  PetscCheck(
      !m->mf_kept || m->pc_carry || m->pc_keep_rtol > 0, m->comm, PETSC_ERR_ARG_INCOMP,
      "Option -momentum_mf_kept needs -momentum_pc_carry or -momentum_pc_keep_rtol: no iteration keeps the preconditioner");
  PetscCheck(!m->mf_kept || m->jacobian == JACOBIAN_NEWTON || m->jacobian == JACOBIAN_PRIMALDUAL, m->comm, PETSC_ERR_ARG_INCOMP,
             "Option -momentum_mf_kept needs -momentum_jacobian newton or primaldual, not %s: the differences give Newton's "
             "direction",
             JacobianTypes[m->jacobian]);
  if (m->pc_carry || m->pc_keep_rtol > 0) {
    PetscBool lag;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-snes_lag_preconditioner", &lag));
    PetscCheck(!lag, m->comm, PETSC_ERR_ARG_INCOMP,
               "Options %s and -snes_lag_preconditioner both set when the preconditioner is rebuilt: give one",
               m->pc_carry ? "-momentum_pc_carry" : "-momentum_pc_keep_rtol");
  }
  {
    PetscErrorCode (*create)(Mat);
    char seq[sizeof(m->mat_type) + 3]; /* aij, baij...: root names of the seq and mpi types */
    if (!strcmp(m->mat_type, "auto"))
      create = MatCreate_Auto;
    else
      PetscCall(PetscFunctionListFind(MatList, m->mat_type, &create));
    PetscCall(PetscSNPrintf(seq, sizeof(seq), "seq%s", m->mat_type));
    if (!create) PetscCall(PetscFunctionListFind(MatList, seq, &create));
    PetscCheck(create, m->comm, PETSC_ERR_ARG_UNKNOWN_TYPE,
               "Option -momentum_mat_type: unknown matrix type %s (aij, baij, or another PETSc matrix type)", m->mat_type);
  }
  if (m->type == MOMENTUM_VP) {
    PetscReal hs = 0.0, rho_s = 330.0;
    PetscOptionsBegin(m->comm, "snow_", "Snow on the ice: mass only (inertia, Coriolis, tilt), no strength", NULL);
    PetscCall(PetscOptionsReal("-thickness", "Snow depth on the ice, uniform (m), in [0, 10]; 0: no snow", NULL, hs, &hs, NULL));
    PetscCall(PetscOptionsReal("-density", "Snow density (kg/m^3), in (0, 1000]", NULL, rho_s, &rho_s, NULL));
    PetscOptionsEnd();
    PetscCall(OptionsCheckReal(m->comm, "snow_thickness", "m", hs, 0.0, 10.0, RANGE_CLOSED));
    PetscCall(OptionsCheckReal(m->comm, "snow_density", "kg/m^3", rho_s, 0.0, 1000.0, RANGE_LO_OPEN));
    m->snow_load = rho_s * hs;
  }
  if (m->type == MOMENTUM_PRESCRIBED) {
    PetscOptionsBegin(m->comm, "prescribed_", "Prescribed velocity (with -momentum_type prescribed; no momentum solve)", NULL);
    PetscCall(PetscOptionsEnum(
        "-velocity", "The field: uniform (-prescribed_u, -prescribed_v) or rotation (-prescribed_omega about -prescribed_center)",
        NULL, PrescribedTypes, (PetscEnum)m->prescribed, (PetscEnum *)&m->prescribed, NULL));
    PetscCall(PetscOptionsReal("-u", "Uniform x-velocity (m/s), in [-100, 100]", NULL, m->pu, &m->pu, NULL));
    PetscCall(PetscOptionsReal("-v", "Uniform y-velocity (m/s), in [-100, 100]", NULL, m->pv, &m->pv, NULL));
    PetscCall(
        PetscOptionsReal("-omega", "Rotation rate, counter-clockwise (rad/s), in [-1, 1]", NULL, m->omega, &m->omega, NULL));
    PetscCall(PetscOptionsRealArray("-center", "Centre of the rotation x,y (m)", NULL, m->pc, &nc, &set));
    PetscOptionsEnd();
    PetscCheck(!set || nc == 2, m->comm, PETSC_ERR_ARG_SIZ,
               "Option -prescribed_center needs 2 values x,y (m); got %" PetscInt_FMT, nc);
    PetscCall(OptionsCheckReal(m->comm, "prescribed_u", "m/s", m->pu, -100, 100, RANGE_CLOSED));
    PetscCall(OptionsCheckReal(m->comm, "prescribed_v", "m/s", m->pv, -100, 100, RANGE_CLOSED));
    PetscCall(OptionsCheckReal(m->comm, "prescribed_omega", "rad/s", m->omega, -1, 1, RANGE_CLOSED));
    PetscCall(OptionsCheckReal(m->comm, "prescribed_center", "m", m->pc[0], -1e8, 1e8, RANGE_CLOSED));
    PetscCall(OptionsCheckReal(m->comm, "prescribed_center", "m", m->pc[1], -1e8, 1e8, RANGE_CLOSED));
    /* no TS is created: the time step and end time keep their TS names */
    PetscOptionsBegin(m->comm, "ts_", "Time stepping of a prescribed-velocity run", NULL);
    PetscCall(PetscOptionsReal("-dt", "Time step (s), in (0, 1e7]", NULL, m->dt, &m->dt, NULL));
    PetscCall(PetscOptionsReal("-max_time", "End time (s), in (0, 1e10]", NULL, m->max_time, &m->max_time, NULL));
    PetscCall(PetscOptionsInt("-max_steps", "Maximum number of steps, in [1, 2^31)", NULL, m->max_steps, &m->max_steps, NULL));
    PetscOptionsEnd();
    PetscCall(OptionsCheckReal(m->comm, "ts_dt", "s", m->dt, 0.0, 1e7, RANGE_LO_OPEN));
    PetscCall(OptionsCheckReal(m->comm, "ts_max_time", "s", m->max_time, 0.0, 1e10, RANGE_LO_OPEN));
    PetscCall(OptionsCheckInt(m->comm, "ts_max_steps", m->max_steps, 1, PETSC_MAX_INT));
  }
  PetscCall(OptionsCheckReal(m->comm, "momentum_u0", "m/s", m->u0, -100, 100, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(m->comm, "momentum_mms_speed", "m/s", m->mms.U0, 0.0, 10.0, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(m->comm, "momentum_v0", "m/s", m->v0, -100, 100, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(m->comm, "momentum_mass_min", "kg/m^2", m->mass_min, 0.0, 1e4, RANGE_LO_OPEN));
  PetscCall(OptionsCheckInt(m->comm, "momentum_retry_max", m->retry_max, 0, 30));
  PetscCall(OptionsCheckReal(m->comm, "momentum_retry_factor", "(dimensionless)", m->retry_factor, 0.0, 1.0, RANGE_OPEN));
  PetscFunctionReturn(0);
}

/* Index of the work arrays: cells and corners of the patch [wxs, wxs+wxm) x [wys, wys+wym). */
#define WIDX(m, i, j) (((j) - (m)->wys) * (m)->wxm + ((i) - (m)->wxs))

/* Shear strain rate at corner (i, j), with no slip at the walls (a mirrored ghost velocity). */
static inline PetscReal CornerShear(FaceField **x, PetscInt i, PetscInt j, Grid g)
{
  const PetscInt nx = g->nx, ny = g->ny;
  PetscReal      dudy, dvdx;
  /* at an open side the ghost velocity equals the inside one (free slip, zero gradient); at a wall
   * or a coast (a face inside the land) it is the mirror image of the sea side's (no slip) */
  if (j == 0)
    dudy = g->side[SIDE_SOUTH] ? 0.0 : 2.0 * x[0][i].u;
  else if (j == ny)
    dudy = g->side[SIDE_NORTH] ? 0.0 : -2.0 * x[ny - 1][i].u;
  else if (g->land && GridUFaceInLand(g, i, j - 1))
    dudy = GridUFaceInLand(g, i, j) ? 0.0 : 2.0 * x[j][i].u;
  else if (g->land && GridUFaceInLand(g, i, j))
    dudy = -2.0 * x[j - 1][i].u;
  else
    dudy = x[j][i].u - x[j - 1][i].u;
  if (i == 0)
    dvdx = g->side[SIDE_WEST] ? 0.0 : 2.0 * x[j][0].v;
  else if (i == nx)
    dvdx = g->side[SIDE_EAST] ? 0.0 : -2.0 * x[j][nx - 1].v;
  else if (g->land && GridVFaceInLand(g, i - 1, j))
    dvdx = GridVFaceInLand(g, i, j) ? 0.0 : 2.0 * x[j][i].v;
  else if (g->land && GridVFaceInLand(g, i, j))
    dvdx = -2.0 * x[j][i - 1].v;
  else
    dvdx = x[j][i].v - x[j][i - 1].v;
  return 0.5 * (dudy / g->dy + dvdx / g->dx);
}

/* The shear rate at the corners of the cells [cxs, cxe) x [cys, cye), into the patch array exy: each corner once,
 * where its 4 cells would each compute it again. */
static void CornerShearRates(Momentum m, FaceField **x, PetscInt cxs, PetscInt cxe, PetscInt cys, PetscInt cye, PetscReal *exy)
{
  for (PetscInt j = cys; j <= cye; j++)
    for (PetscInt i = cxs; i <= cxe; i++) exy[WIDX(m, i, j)] = CornerShear(x, i, j, m->grid);
}

/* The cells inside the domain that touch corner (i, j): up to four, in a fixed order. */
static inline PetscInt CornerCells(Grid g, PetscInt i, PetscInt j, PetscInt ci[4], PetscInt cj[4])
{
  PetscInt n = 0;
  for (PetscInt q = 0; q < 4; q++) {
    PetscInt a = i - 1 + (q & 1), b = j - 1 + (q >> 1);
    if (a < 0 || a >= g->nx || b < 0 || b >= g->ny) continue;
    ci[n]   = a;
    cj[n++] = b;
  }
  return n;
}

/* The mean of a cell quantity over the cells that touch each owned corner, 0 where none does: the
 * viscosity of the corner's shear stress. */
static void CornerMean(Momentum m, const DMDALocalInfo *info, const PetscReal *cell, PetscReal *corner)
{
  Grid g = m->grid;

  for (PetscInt j = info->ys; j < PetscMin(info->ys + info->ym + 1, g->ny + 1); j++)
    for (PetscInt i = info->xs; i < PetscMin(info->xs + info->xm + 1, g->nx + 1); i++) {
      PetscReal s = 0;
      PetscInt  ci[4], cj[4], n = CornerCells(g, i, j, ci, cj);
      for (PetscInt q = 0; q < n; q++) s += cell[WIDX(m, ci[q], cj[q])];
      corner[WIDX(m, i, j)] = n ? s / n : 0.0;
    }
}

/* U at face (i, jj) and V at face (ii, j), with the ghosts of the boundary rules beyond the
 * domain or inside land: mirrored at walls and coasts, copied at open sides. */
static inline PetscReal UAt(FaceField **x, Grid g, PetscInt i, PetscInt jj, PetscInt j)
{
  if (jj < 0) return g->side[SIDE_SOUTH] ? x[0][i].u : -x[0][i].u;
  if (jj >= g->ny) return g->side[SIDE_NORTH] ? x[g->ny - 1][i].u : -x[g->ny - 1][i].u;
  if (g->land && GridUFaceInLand(g, i, jj)) return -x[j][i].u;
  return x[jj][i].u;
}
static inline PetscReal VAt(FaceField **x, Grid g, PetscInt ii, PetscInt j, PetscInt i)
{
  if (ii < 0) return g->side[SIDE_WEST] ? x[j][0].v : -x[j][0].v;
  if (ii >= g->nx) return g->side[SIDE_EAST] ? x[j][g->nx - 1].v : -x[j][g->nx - 1].v;
  if (g->land && GridVFaceInLand(g, ii, j)) return -x[j][i].v;
  return x[j][ii].v;
}

/* A face field (the water velocity of the tide model or a prescribed field, or a wind field) at the
 * x-face (i, j), with its other component averaged from the four faces around; without a field,
 * the uniform value (u0, v0). FieldAtV is the same at the y-face (i, j). */
typedef void (*FieldAtFn)(const FaceField **, PetscReal, PetscReal, PetscInt, PetscInt, PetscReal *, PetscReal *);
static inline void FieldAtU(const FaceField **F, PetscReal u0, PetscReal v0, PetscInt i, PetscInt j, PetscReal *u, PetscReal *v)
{
  if (!F) {
    *u = u0, *v = v0;
    return;
  }
  *u = F[j][i].u;
  *v = 0.25 * (F[j][i - 1].v + F[j][i].v + F[j + 1][i - 1].v + F[j + 1][i].v);
}
static inline void FieldAtV(const FaceField **F, PetscReal u0, PetscReal v0, PetscInt i, PetscInt j, PetscReal *u, PetscReal *v)
{
  if (!F) {
    *u = u0, *v = v0;
    return;
  }
  *u = 0.25 * (F[j - 1][i].u + F[j - 1][i + 1].u + F[j][i].u + F[j][i + 1].u);
  *v = F[j][i].v;
}

/* The drag coefficients rho C of the air and the water at a face between cells of concentrations
 * Na and Nb: as in Eq. 1, or scaled by the face's concentration (the CICE convention, with
 * -air_drag_concentration and -water_drag_concentration). */
static inline void FaceDrag(Momentum m, PetscReal Na, PetscReal Nb, PetscReal *rCa, PetscReal *rCw)
{
  Forcing   fo = m->forcing;
  PetscReal A  = 0.5 * (Na + Nb);
  *rCa         = fo->rho_a * fo->Ca * (fo->air_scaled ? A : 1.0);
  *rCw         = fo->rho_w * fo->Cw * (fo->water_scaled ? A : 1.0);
}

/* Strain rates, viscosities (Eqs. 3-4) and mean thickness of cell (i, j) at the iterate x, whose corner shear rates
 * are exy (CornerShearRates()). */
static inline void CellRheology(Momentum m, const CellField **c, FaceField **x, const PetscReal *exy, PetscInt i, PetscInt j,
                                PetscReal *exx, PetscReal *eyy, PetscReal *zeta, PetscReal *eta, PetscReal *Ps, PetscReal *h)
{
  Grid      g  = m->grid;
  PetscReal s2 = 0;
  *h           = c[j][i].M / m->rheo->rho_i;
  *exx         = (x[j][i + 1].u - x[j][i].u) / g->dx;
  *eyy         = (x[j + 1][i].v - x[j][i].v) / g->dy;
  if (*h <= 0.0) {
    *zeta = *eta = *Ps = 0.0;
    return;
  }
  for (PetscInt q = 0; q < 4; q++) {
    PetscReal e = exy[WIDX(m, i + (q & 1), j + (q >> 1))];
    s2 += 0.25 * e * e;
  }
  RheologyViscosity(m->rheo, c[j][i].P, *exx, *eyy, s2, zeta, eta, Ps);
}

/* Mass per area at a face between two cells: the ice, plus the snow it carries, floored at
 * -momentum_mass_min so that open water is a light skin in free drift. */
static inline PetscReal FaceMass(Momentum m, const CellField *a, const CellField *b)
{
  return PetscMax(0.5 * (a->M + b->M + m->snow_load * (a->N + b->N)), m->mass_min);
}

/* The residual of M dV/dt = tau_a + tau_w + F (+ Coriolis) at every face.
 * Normal stresses sit at cell centres, shear stress at corners (the usual C-grid VP layout);
 * the viscosities of a cell use the mean of the squared shear rates at its four corners. */
static PetscErrorCode FormIFunctionLocal(DMDALocalInfo *info, PetscReal t, FaceField **x, FaceField **xdot, FaceField **f,
                                         void *ctx)
{
  Momentum          m  = (Momentum)ctx;
  Grid              g  = m->grid;
  Forcing           fo = m->forcing;
  const PetscInt    nx = g->nx, ny = g->ny;
  const PetscReal   dx = g->dx, dy = g->dy;
  const PetscInt    cxs = PetscMax(info->xs - 1, 0), cxe = PetscMin(info->xs + info->xm + 1, nx);
  const PetscInt    cys = PetscMax(info->ys - 1, 0), cye = PetscMin(info->ys + info->ym + 1, ny);
  const CellField **c;
  PetscReal        *sxx = m->work, *syy = sxx + m->wxm * m->wym, *etah = syy + m->wxm * m->wym, *sxy = etah + m->wxm * m->wym;
  PetscReal        *exy = m->work + 4 * m->wxm * m->wym;
  const FaceField **S   = NULL;            /* the manufactured source, when verifying */
  const FaceField **W = NULL, **Aw = NULL; /* the water velocity (tide model or field) and the wind field, when there are */

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_RESIDUAL, 0, 0, 0, 0));
  PetscCall(DMDAVecGetArrayRead(g->dac, m->lcell, &c));
  if (m->lwater) PetscCall(DMDAVecGetArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecGetArrayRead(g->dau, m->lair, &Aw));
  if (m->mms.S) PetscCall(DMDAVecGetArrayRead(g->dau, m->mms.S, &S));
  CornerShearRates(m, x, cxs, cxe, cys, cye, exy);
  /* cell-centred stresses times mean thickness, over the owned cells and one ring of ghosts */
  for (PetscInt j = cys; j < cye; j++)
    for (PetscInt i = cxs; i < cxe; i++) {
      PetscReal h, zeta, eta, Ps, exx, eyy, a, b;
      CellRheology(m, c, x, exy, i, j, &exx, &eyy, &zeta, &eta, &Ps, &h);
      if (h <= 0.0) {
        sxx[WIDX(m, i, j)] = syy[WIDX(m, i, j)] = etah[WIDX(m, i, j)] = 0.0;
        continue;
      }
      RheologyNormalStress(zeta, eta, Ps, exx, eyy, &a, &b);
      sxx[WIDX(m, i, j)]  = a * h;
      syy[WIDX(m, i, j)]  = b * h;
      etah[WIDX(m, i, j)] = eta * h;
    }
  /* corner shear stress times thickness, 2 (eta h) exy with eta h the mean of the cells at the corner */
  CornerMean(m, info, etah, sxy);
  for (PetscInt j = info->ys; j < PetscMin(info->ys + info->ym + 1, ny + 1); j++)
    for (PetscInt i = info->xs; i < PetscMin(info->xs + info->xm + 1, nx + 1); i++)
      sxy[WIDX(m, i, j)] = 2.0 * sxy[WIDX(m, i, j)] * exy[WIDX(m, i, j)];

  for (PetscInt j = info->ys; j < info->ys + info->ym; j++)
    for (PetscInt i = info->xs; i < info->xs + info->xm; i++) {
      /* U at the x-face (i, j) */
      if (j >= ny || GridUFaceLand(g, i, j))
        f[j][i].u = x[j][i].u; /* unused slot, or a coast: no flow through it */
      else if (i == 0)
        f[j][i].u = g->side[SIDE_WEST] ? x[j][0].u - x[j][1].u : x[j][0].u; /* open: zero gradient; wall: no flow */
      else if (i == nx)
        f[j][i].u = g->side[SIDE_EAST] ? x[j][nx].u - x[j][nx - 1].u : x[j][nx].u;
      else {
        PetscReal M = FaceMass(m, &c[j][i - 1], &c[j][i]);
        PetscReal rCaf, rCwf;
        FaceDrag(m, c[j][i - 1].N, c[j][i].N, &rCaf, &rCwf);
        PetscReal ua, va;
        FieldAtU(Aw, fo->ua, fo->va, i, j, &ua, &va);
        PetscReal vb = 0.25 * (x[j][i - 1].v + x[j][i].v + x[j + 1][i - 1].v + x[j + 1][i].v);
        PetscReal Fx = (sxx[WIDX(m, i, j)] - sxx[WIDX(m, i - 1, j)]) / dx + (sxy[WIDX(m, i, j + 1)] - sxy[WIDX(m, i, j)]) / dy;
        PetscReal tax, tay, twx, twy, rhs;
        if (fo->wind_relative)
          ForcingDrag(rCaf, ua - x[j][i].u, va - vb, &tax, &tay);
        else
          ForcingDrag(rCaf, ua, va, &tax, &tay);
        PetscReal uw, vw;
        FieldAtU(W, fo->uw, fo->vw, i, j, &uw, &vw);
        ForcingDrag(rCwf, uw - x[j][i].u, vw - vb, &twx, &twy);
        rhs = tax + twx + Fx;
        if (m->advection) /* M (U dU/dx + V dU/dy) of Eq. 10, centred */
          rhs -= M * (x[j][i].u * (x[j][i + 1].u - x[j][i - 1].u) / (2 * dx) +
                      vb * (UAt(x, g, i, j + 1, j) - UAt(x, g, i, j - 1, j)) / (2 * dy));
        if (fo->coriolis) rhs += M * fo->f * vb;
        if (fo->tilt) rhs += M * (W && fo->tilt == TILT_GEOSTROPHIC ? -fo->f * vw : fo->tilt_ax); /* M f k x V_w */
        if (S)
          f[j][i].u = -(rhs + S[j][i].u); /* the manufactured problem is steady */
        else
          f[j][i].u = M * xdot[j][i].u - rhs;
      }
      /* V at the y-face (i, j) */
      if (i >= nx || GridVFaceLand(g, i, j))
        f[j][i].v = x[j][i].v;
      else if (j == 0)
        f[j][i].v = g->side[SIDE_SOUTH] ? x[0][i].v - x[1][i].v : x[0][i].v;
      else if (j == ny)
        f[j][i].v = g->side[SIDE_NORTH] ? x[ny][i].v - x[ny - 1][i].v : x[ny][i].v;
      else {
        PetscReal M = FaceMass(m, &c[j - 1][i], &c[j][i]);
        PetscReal rCaf, rCwf;
        FaceDrag(m, c[j - 1][i].N, c[j][i].N, &rCaf, &rCwf);
        PetscReal ua, va;
        FieldAtV(Aw, fo->ua, fo->va, i, j, &ua, &va);
        PetscReal ub = 0.25 * (x[j - 1][i].u + x[j - 1][i + 1].u + x[j][i].u + x[j][i + 1].u);
        PetscReal Fy = (syy[WIDX(m, i, j)] - syy[WIDX(m, i, j - 1)]) / dy + (sxy[WIDX(m, i + 1, j)] - sxy[WIDX(m, i, j)]) / dx;
        PetscReal tax, tay, twx, twy, rhs;
        if (fo->wind_relative)
          ForcingDrag(rCaf, ua - ub, va - x[j][i].v, &tax, &tay);
        else
          ForcingDrag(rCaf, ua, va, &tax, &tay);
        PetscReal uw, vw;
        FieldAtV(W, fo->uw, fo->vw, i, j, &uw, &vw);
        ForcingDrag(rCwf, uw - ub, vw - x[j][i].v, &twx, &twy);
        rhs = tay + twy + Fy;
        if (m->advection)
          rhs -= M * (ub * (VAt(x, g, i + 1, j, i) - VAt(x, g, i - 1, j, i)) / (2 * dx) +
                      x[j][i].v * (x[j + 1][i].v - x[j - 1][i].v) / (2 * dy));
        if (fo->coriolis) rhs -= M * fo->f * ub;
        if (fo->tilt) rhs += M * (W && fo->tilt == TILT_GEOSTROPHIC ? fo->f * uw : fo->tilt_ay);
        if (S)
          f[j][i].v = -(rhs + S[j][i].v);
        else
          f[j][i].v = M * xdot[j][i].v - rhs;
      }
    }
  if (m->mms.S) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->mms.S, &S));
  if (m->lwater) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lair, &Aw));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, m->lcell, &c));
  PetscCall(PetscLogEventEnd(EV_RESIDUAL, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* The force scales of a step (docs/momentum.md, "When a step is solved"), from the cell fields it is solved with:
 *   drive: the 2-norm over the faces of the net force on ice at rest: wind and water stress on V = 0, the tilt, the
 *          divergence of the stress of ice at rest (its pressure) and a manufactured source. A step is solved once its
 *          residual is below -snes_rtol times this, or times its own initial residual;
 *   terms: the 2-norm of the sum of those terms' magnitudes at each face, the stress's bounded by the strength's
 *          P h/2 over a cell: the scale of the residual's rounding. Ice at rest under a balanced pressure has a
 *          residual of a few eps times it, which no iteration reduces;
 *   drift: the free-drift speed sqrt(|f| / (rho_w C_w)) of the largest force f on ice at rest at one face, plus the
 *          fastest water: [0] of the wind and tilt, [1] of those and the pressure: the references of the speed bound;
 *   rate:  the fastest decay rate of a face's velocity (1/s): the water drag linearised at the face's free drift,
 *          2 rho_w C_w |V - V_w|, and the viscous coupling of ice at rest, 2 (zeta + 2 eta) h (1/dx^2 + 1/dy^2), over
 *          the face's mass. A step of a theta method resolves it only if rate dt <= 1/(1 - theta). */
static PetscErrorCode MomentumForceScales(Momentum m, PetscReal *drive, PetscReal *terms, PetscReal drift[2], PetscReal *rate)
{
  Grid              g  = m->grid;
  Forcing           fo = m->forcing;
  const PetscInt    nx = g->nx, ny = g->ny;
  const CellField **c;
  const FaceField **W = NULL, **Aw = NULL, **S = NULL;
  DMDALocalInfo     info;
  PetscReal         loc[2] = {0, 0}, glob[2], vmax[3] = {0, 0, 0}, rCw0 = fo->rho_w * fo->Cw;
  const PetscReal   lap = 1.0 / (g->dx * g->dx) + 1.0 / (g->dy * g->dy);

  PetscFunctionBeginUser;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMDAVecGetArrayRead(g->dac, m->lcell, &c));
  if (m->lwater) PetscCall(DMDAVecGetArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecGetArrayRead(g->dau, m->lair, &Aw));
  if (m->mms.S) PetscCall(DMDAVecGetArrayRead(g->dau, m->mms.S, &S));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++)
      for (PetscInt comp = 0; comp < 2; comp++) {
        /* the face between cells a (west or south) and b; wall, coast and unused rows carry no force */
        PetscInt ia = comp ? i : i - 1, ja = comp ? j - 1 : j;
        if (comp == 0 && (j >= ny || i == 0 || i == nx || GridUFaceLand(g, i, j))) continue;
        if (comp == 1 && (i >= nx || j == 0 || j == ny || GridVFaceLand(g, i, j))) continue;
        const CellField *a = &c[ja][ia], *b = &c[j][i];
        PetscReal        M = FaceMass(m, a, b), rCa, rCw, ua, va, uw, vw, tax, tay, twx, twy, sa = 0, sb = 0;
        PetscReal        d = comp ? g->dy : g->dx, tilt = 0, src = 0, strength = 0, visc = 0;
        FaceDrag(m, a->N, b->N, &rCa, &rCw);
        (comp ? FieldAtV : FieldAtU)(Aw, fo->ua, fo->va, i, j, &ua, &va);
        (comp ? FieldAtV : FieldAtU)(W, fo->uw, fo->vw, i, j, &uw, &vw);
        ForcingDrag(rCa, ua, va, &tax, &tay);
        ForcingDrag(rCw, uw, vw, &twx, &twy);
        /* the normal stress of ice at rest times its thickness, -P/2 (or the replacement pressure's), and the
         * strength's P h/2, which bounds every stress of the cell (viscous ones included) */
        for (PetscInt k = 0; k < 2; k++) {
          const CellField *e = k ? b : a;
          PetscReal        h = e->M / m->rheo->rho_i, zeta, eta, Ps, sxx, syy;
          if (h <= 0) continue;
          RheologyViscosity(m->rheo, e->P, 0, 0, 0, &zeta, &eta, &Ps);
          RheologyNormalStress(zeta, eta, Ps, 0, 0, &sxx, &syy);
          if (k)
            sb = sxx * h;
          else
            sa = sxx * h;
          strength += 0.5 * e->P * h;
          visc = PetscMax(visc, 2.0 * (zeta + 2.0 * eta) * h * lap);
        }
        if (fo->tilt)
          tilt = M * (comp ? (W && fo->tilt == TILT_GEOSTROPHIC ? fo->f * uw : fo->tilt_ay)
                           : (W && fo->tilt == TILT_GEOSTROPHIC ? -fo->f * vw : fo->tilt_ax));
        if (S) src = comp ? S[j][i].v : S[j][i].u;
        {
          PetscReal ta = comp ? tay : tax, tw = comp ? twy : twx, fp = (sb - sa) / d;
          PetscReal net = ta + tw + fp + tilt + src;
          PetscReal mag = PetscAbsReal(ta) + PetscAbsReal(tw) + PetscMax(PetscAbsReal(sa) + PetscAbsReal(sb), strength) / d +
                          PetscAbsReal(tilt) + PetscAbsReal(src);
          PetscReal push  = PetscSqrtReal(tax * tax + tay * tay) + PetscAbsReal(tilt) + PetscAbsReal(src),
                    water = PetscSqrtReal(uw * uw + vw * vw);
          loc[0] += net * net;
          loc[1] += mag * mag;
          /* without water drag nothing bounds the drift */
          vmax[0] = PetscMax(vmax[0], rCw0 > 0 ? PetscSqrtReal(push / rCw0) + water : (push > 0 ? PETSC_INFINITY : water));
          vmax[1] = PetscMax(vmax[1], rCw0 > 0 ? PetscSqrtReal((push + PetscAbsReal(fp)) / rCw0) + water
                                               : (push + PetscAbsReal(fp) > 0 ? PETSC_INFINITY : water));
          vmax[2] = PetscMax(
              vmax[2], ((rCw0 > 0 ? 2.0 * rCw * PetscSqrtReal(PetscSqrtReal(tax * tax + tay * tay) / rCw0) : 0) + visc) / M);
        }
      }
  if (m->mms.S) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->mms.S, &S));
  if (m->lair) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lair, &Aw));
  if (m->lwater) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lwater, &W));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, m->lcell, &c));
  PetscCall(MPIU_Allreduce(loc, glob, 2, MPIU_REAL, MPIU_SUM, m->comm));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, vmax, 3, MPIU_REAL, MPIU_MAX, m->comm));
  drift[0] = vmax[0];
  drift[1] = vmax[1];
  *rate    = vmax[2];
  *drive   = PetscSqrtReal(glob[0]);
  *terms   = PetscSqrtReal(glob[1]);
  PetscFunctionReturn(0);
}

/* The largest speed at a face of U, each component with the other averaged from the four faces about it (the
 * residual's own average); unused slots and coasts hold zero. */
static PetscErrorCode MomentumFaceSpeedMax(Momentum m, Vec U, PetscReal *smax)
{
  Grid              g  = m->grid;
  const PetscInt    nx = g->nx, ny = g->ny;
  const FaceField **x;
  DMDALocalInfo     info;
  Vec               lu;
  PetscReal         s2 = 0;

  PetscFunctionBeginUser;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMGetLocalVector(g->dau, &lu));
  PetscCall(DMGlobalToLocal(g->dau, U, INSERT_VALUES, lu));
  PetscCall(DMDAVecGetArrayRead(g->dau, lu, &x));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      if (j < ny) {
        PetscReal u = x[j][i].u, v = 0;
        if (i > 0 && i < nx) v = 0.25 * (x[j][i - 1].v + x[j][i].v + x[j + 1][i - 1].v + x[j + 1][i].v);
        s2 = PetscMax(s2, u * u + v * v);
      }
      if (i < nx) {
        PetscReal v = x[j][i].v, u = 0;
        if (j > 0 && j < ny) u = 0.25 * (x[j - 1][i].u + x[j - 1][i + 1].u + x[j][i].u + x[j][i + 1].u);
        s2 = PetscMax(s2, u * u + v * v);
      }
    }
  PetscCall(DMDAVecRestoreArrayRead(g->dau, lu, &x));
  PetscCall(DMRestoreLocalVector(g->dau, &lu));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &s2, 1, MPIU_REAL, MPIU_MAX, m->comm));
  *smax = PetscSqrtReal(s2);
  PetscFunctionReturn(0);
}

/* Coefficients of the corner shear rate exy(i, j) = sum cf[k] x[col[k]], with the wall rules of CornerShear(). */
static PetscInt CornerShearCoeffs(Grid g, PetscInt i, PetscInt j, MatStencil col[], PetscReal cf[])
{
  PetscInt n = 0;
#define ADD(ii, jj, cc, v) (col[n].i = (ii), col[n].j = (jj), col[n].k = 0, col[n].c = (cc), cf[n++] = (v))
  if (j == 0) {
    if (!g->side[SIDE_SOUTH]) ADD(i, 0, 0, 1.0 / g->dy);
  } else if (j == g->ny) {
    if (!g->side[SIDE_NORTH]) ADD(i, g->ny - 1, 0, -1.0 / g->dy);
  } else if (g->land && GridUFaceInLand(g, i, j - 1)) {
    if (!GridUFaceInLand(g, i, j)) ADD(i, j, 0, 1.0 / g->dy);
  } else if (g->land && GridUFaceInLand(g, i, j)) {
    ADD(i, j - 1, 0, -1.0 / g->dy);
  } else {
    ADD(i, j, 0, 0.5 / g->dy);
    ADD(i, j - 1, 0, -0.5 / g->dy);
  }
  if (i == 0) {
    if (!g->side[SIDE_WEST]) ADD(0, j, 1, 1.0 / g->dx);
  } else if (i == g->nx) {
    if (!g->side[SIDE_EAST]) ADD(g->nx - 1, j, 1, -1.0 / g->dx);
  } else if (g->land && GridVFaceInLand(g, i - 1, j)) {
    if (!GridVFaceInLand(g, i, j)) ADD(i, j, 1, 1.0 / g->dx);
  } else if (g->land && GridVFaceInLand(g, i, j)) {
    ADD(i - 1, j, 1, -1.0 / g->dx);
  } else {
    ADD(i, j, 1, 0.5 / g->dx);
    ADD(i - 1, j, 1, -0.5 / g->dx);
  }
#undef ADD
  return n;
}

/* One matrix row gathered over its stencil box (5 x 5 nodes, 2 components, about the row's node),
 * so that each entry goes into the matrix once, in the order of the local indices. */
#define ROW_BOX 50
typedef struct {
  PetscInt  i, j;   /* the row's node */
  PetscBool out;    /* a column fell outside the box: an assembly bug, reported by NodeInsert() */
  uint32_t  blocks; /* bit b: the row touched a column of box node b (5 dj + di, offsets + 2 from the row's) */
  PetscReal val[ROW_BOX];
} RowBuilder;

static inline void RowBegin(RowBuilder *rb, PetscInt i, PetscInt j)
{
  rb->i      = i;
  rb->j      = j;
  rb->out    = PETSC_FALSE;
  rb->blocks = 0;
  memset(rb->val, 0, sizeof(rb->val));
}

static inline void RowAdd(RowBuilder *rb, PetscInt i, PetscInt j, PetscInt c, PetscReal v)
{
  PetscInt di = i - rb->i + 2, dj = j - rb->j + 2, k = 2 * (5 * dj + di) + c;
  if (di < 0 || di > 4 || dj < 0 || dj > 4) {
    rb->out = PETSC_TRUE;
    return;
  }
  rb->blocks |= (uint32_t)1 << (k >> 1);
  rb->val[k] += v;
}

/* Index of component c at node (i, j) in the ghosted local vector of the velocity DMDA. */
#define LIDX(m, i, j, c) ((((j) - (m)->gys) * (m)->gxm + ((i) - (m)->gxs)) * 2 + (c))

/* The SeqBAIJ matrices that hold a BAIJ matrix's values: itself on one rank; on more, its owned columns
 * and its others, with the global block column of each of the others (colmap, may be NULL). */
static PetscErrorCode BAIJParts(Mat P, Mat part[2], const PetscInt **colmap)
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
static PetscErrorCode NodeInsert(Momentum m, const RowBuilder *ru, const RowBuilder *rv, Mat P, PetscScalar *const a[2])
{
  PetscInt  row = LIDX(m, ru->i, ru->j, 0) / 2, cols[ROW_BOX / 2], n = 0;
  PetscReal vals[2 * ROW_BOX];

  PetscFunctionBeginUser;
  PetscCheck(!ru->out && !rv->out, PETSC_COMM_SELF, PETSC_ERR_PLIB,
             "Matrix row (%" PetscInt_FMT ", %" PetscInt_FMT ") reaches beyond its stencil", ru->i, ru->j);
  if (a[0]) { /* every block of the row's pattern, in the column-major 2 x 2 blocks of SeqBAIJ */
    const PetscInt *slot = &m->slot[row * (ROW_BOX / 2)];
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

/* Add v times the column of U(i, jj) (or V(ii, j)) with the ghost rules of UAt() and VAt(). */
static inline void RowAddUAt(RowBuilder *rb, Grid g, PetscInt i, PetscInt jj, PetscInt j, PetscReal v)
{
  if (jj < 0)
    RowAdd(rb, i, 0, 0, g->side[SIDE_SOUTH] ? v : -v);
  else if (jj >= g->ny)
    RowAdd(rb, i, g->ny - 1, 0, g->side[SIDE_NORTH] ? v : -v);
  else if (g->land && GridUFaceInLand(g, i, jj))
    RowAdd(rb, i, j, 0, -v);
  else
    RowAdd(rb, i, jj, 0, v);
}
static inline void RowAddVAt(RowBuilder *rb, Grid g, PetscInt ii, PetscInt j, PetscInt i, PetscReal v)
{
  if (ii < 0)
    RowAdd(rb, 0, j, 1, g->side[SIDE_WEST] ? v : -v);
  else if (ii >= g->nx)
    RowAdd(rb, g->nx - 1, j, 1, g->side[SIDE_EAST] ? v : -v);
  else if (g->land && GridVFaceInLand(g, ii, j))
    RowAdd(rb, i, j, 1, -v);
  else
    RowAdd(rb, ii, j, 1, v);
}

/* The Picard linearisation of the residual: viscosities and drag magnitudes frozen at the iterate.
 * It is the exact Jacobian where the ice is viscous and the drag linear, and the default
 * preconditioning matrix (with -snes_mf_operator, the operator is the true Jacobian's action). */
#define NZETA 20 /* unknowns a cell's viscosity depends on: 4 normal-rate terms, 4 corners x 4 */
typedef struct {
  PetscInt  n;
  PetscInt  off[NZETA]; /* each unknown's place in a row box centred on the cell's node (RowAdd()): within 1 node */
  uint32_t  blocks;     /* the box nodes those unknowns touch, bit 5 (dj + 2) + di + 2 */
  PetscReal d[NZETA];   /* d Delta / d unknown */
  PetscReal dz, dp;     /* d zeta / d Delta, and d(Ps/2) / d Delta of the replacement pressure (0 without it) */
  PetscReal axx, ayy;   /* h [(1 + 1/e^2) exx + (1 - 1/e^2) eyy] and its y twin: d(S)/d(zeta) */
  PetscReal lg[4];      /* the shear rate at the cell's corners that multiplies d zeta in the corner stresses */
  PetscReal h;
} CellDZeta;

/* The strain rates a cell's Delta depends on: exx, eyy and the shear at its corners
 * (i, j), (i+1, j), (i, j+1), (i+1, j+1). */
static inline void CellStrain(Momentum m, FaceField **x, const PetscReal *exy, PetscInt i, PetscInt j, PetscReal e[6])
{
  e[0] = (x[j][i + 1].u - x[j][i].u) / m->grid->dx;
  e[1] = (x[j + 1][i].v - x[j][i].v) / m->grid->dy;
  for (PetscInt q = 0; q < 4; q++) e[2 + q] = exy[WIDX(m, i + (q & 1), j + (q >> 1))];
}

/* The Delta inner product of two strain vectors, a^T C b with Delta^2 = e^T C e (Eq. 4, the shear
 * squared as the mean over the corners). */
static inline PetscReal DeltaDot(PetscReal e2, const PetscReal a[6], const PetscReal b[6])
{
  return (a[0] + a[1]) * (b[0] + b[1]) +
         ((a[0] - a[1]) * (b[0] - b[1]) + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]) / e2;
}

/* The derivative of zeta (Eq. 3) of cell (i, j) with respect to the velocities it depends on.
 * In Newton's matrix d zeta multiplies the strain rates (the flow direction times Delta); with a
 * dual variable (dual != NULL, the direction divided by floored Delta) that factor is Delta times the dual. */
static void CellZetaDerivative(Momentum m, const CellField **c, FaceField **x, const PetscReal *exyc, PetscInt i, PetscInt j,
                               const PetscReal *dual, CellDZeta *z)
{
  Grid            g  = m->grid;
  const Rheology *r  = m->rheo;
  PetscReal       e2 = r->ecc * r->ecc, exx, eyy, zeta, eta, Ps, h, exy[4], s2 = 0, eI, eII2, D, dzdD, P = c[j][i].P;
  MatStencil      col[4];
  PetscReal       cf[4];

  z->n      = 0;
  z->blocks = 0;
  CellRheology(m, c, x, exyc, i, j, &exx, &eyy, &zeta, &eta, &Ps, &h);
  z->h = h;
  if (h <= 0 && !m->pattern) return;
  for (PetscInt q = 0; q < 4; q++) {
    exy[q] = exyc[WIDX(m, i + (q & 1), j + (q >> 1))];
    s2 += 0.25 * exy[q] * exy[q];
  }
  eI   = exx + eyy;
  eII2 = (exx - eyy) * (exx - eyy) + 4 * s2;
  D    = PetscSqrtReal(eI * eI + eII2 / e2);
  {
    PetscReal Df = RheologyDeltaFloor(r, D), lxx = dual ? Df * dual[0] : exx, lyy = dual ? Df * dual[1] : eyy;
    z->axx = h * ((1 + 1 / e2) * lxx + (1 - 1 / e2) * lyy);
    z->ayy = h * ((1 + 1 / e2) * lyy + (1 - 1 / e2) * lxx);
    for (PetscInt q = 0; q < 4; q++) z->lg[q] = dual ? Df * dual[2 + q] : exy[q];
  }
  if (m->pattern) D = 1.0;                                      /* every entry a cell could ever give */
  if (r->floor == DELTA_FLOOR_MAX && D <= r->delta_min) return; /* the floor holds Delta: zeta does not move */
  if (D == 0.0) return;                                         /* the smooth floor is flat at rest */
  /* from here D is the floored rate: d(floor)/du = (D_raw / D) dD_raw/du, and dD_raw/du carries
   * 1/D_raw, so the coefficients below divide by the floored D alone */
  D = RheologyDeltaFloor(r, D);
  if (r->cap == VISCOSITY_CAP_TANH) {
    PetscReal xx = P / (2 * D * r->zeta_max), th = RheologyTanh(xx);
    dzdD = r->zeta_max * (1 - th * th) * (-xx / D);
  } else
    dzdD = (P / (2 * D) < r->zeta_max) ? -P / (2 * D * D) : 0.0;
  z->dz = dzdD;
  z->dp = r->replacement ? zeta + D * dzdD : 0.0; /* Ps/2 = zeta Delta */
  if (z->dz == 0.0 && z->dp == 0.0 && !m->pattern) return;
  /* dD = [eI deI + ((exx - eyy)(dexx - deyy) + sum_q exy_q dexy_q) / e^2] / D; an unknown that several terms share
   * (the corners share their faces) gets one entry, so that each row that adds the cell's derivative adds it once */
  {
    signed char place[ROW_BOX];
    memset(place, -1, sizeof(place));
#define ZADD(ii, jj, cc, v)                                                                                                      \
  do {                                                                                                                           \
    PetscInt o_ = 2 * (5 * ((jj)-j + 2) + (ii)-i + 2) + (cc);                                                                    \
    if (place[o_] < 0) {                                                                                                         \
      place[o_] = (signed char)z->n, z->off[z->n] = o_, z->d[z->n++] = 0;                                                        \
      z->blocks |= (uint32_t)1 << (o_ >> 1);                                                                                     \
    }                                                                                                                            \
    z->d[place[o_]] += (v) / D;                                                                                                  \
  } while (0)
    ZADD(i + 1, j, 0, (eI + (exx - eyy) / e2) / g->dx);
    ZADD(i, j, 0, -(eI + (exx - eyy) / e2) / g->dx);
    ZADD(i, j + 1, 1, (eI - (exx - eyy) / e2) / g->dy);
    ZADD(i, j, 1, -(eI - (exx - eyy) / e2) / g->dy);
    for (PetscInt q = 0; q < 4; q++) {
      PetscInt n = CornerShearCoeffs(g, i + (q & 1), j + (q >> 1), col, cf);
      for (PetscInt k = 0; k < n; k++) ZADD(col[k].i, col[k].j, col[k].c, exy[q] * cf[k] / e2);
    }
  }
#undef ZADD
}

/* The terms the Picard matrix leaves out: the derivatives of the viscosities and of the drag and
 * advection magnitudes. Added to its rows, they make it the Newton Jacobian (-momentum_jacobian newton).
 * z holds each patch cell's viscosity derivative (CellZetaDerivative()); the rows are interior faces. */
typedef struct {
  const CellDZeta  *z;
  FaceField       **x;
  const CellField **c;
  const FaceField **W, **Aw; /* prescribed current and wind, or NULL */
} NewtonTerms;

/* Adds (fz d zeta + fp d(Ps/2)) of cell (ci, cj) to the row. The cell's unknowns lie within 1 node
 * of its own, so for a cell within 1 node of the row's they stay in the row's box, shifted by s
 * nodes from the cell's. */
static inline void RowAddDZeta(RowBuilder *rb, const CellDZeta *z, PetscInt ci, PetscInt cj, PetscReal fz, PetscReal fp)
{
  PetscInt  s = 5 * (cj - rb->j) + (ci - rb->i);
  PetscReal f = fz * z->dz + fp * z->dp;
  if (PetscAbsInt(ci - rb->i) > 1 || PetscAbsInt(cj - rb->j) > 1) {
    rb->out = PETSC_TRUE;
    return;
  }
  rb->blocks |= s >= 0 ? z->blocks << s : z->blocks >> -s;
  for (PetscInt q = 0; q < z->n; q++) rb->val[z->off[q] + 2 * s] += f * z->d[q];
}
#define ADDZ(ci, cj, fz, fp) RowAddDZeta(rb, &z[WIDX(m, ci, cj)], ci, cj, fz, fp)

/* The Newton terms of the row of component comp (0: u, 1: v) at the interior face of node (i, j).
 * One form serves both rows: the face's normal n is x for u and y for v, and the other component
 * sits at the 4 nodes OtherNodes[comp] about the face, listed in the order the rows sum them. */
static const PetscInt OtherNodes[2][4][2] = {{{-1, 0}, {0, 0}, {-1, 1}, {0, 1}}, {{0, -1}, {1, -1}, {0, 0}, {1, 0}}};

static void NewtonRow(Momentum m, const NewtonTerms *nt, PetscInt comp, PetscInt i, PetscInt j, RowBuilder *rb)
{
  Grid              g  = m->grid;
  Forcing           fo = m->forcing;
  const PetscInt    ni = 1 - comp, nj = comp, oc = 1 - comp;              /* the normal, and the other component */
  const PetscReal   dn = comp ? g->dy : g->dx, ds = comp ? g->dx : g->dy; /* spacing along and across n */
  const PetscReal   e2 = m->rheo->ecc * m->rheo->ecc;
  const CellDZeta  *z = nt->z, *za = &z[WIDX(m, i, j)], *zb = &z[WIDX(m, i - ni, j - nj)];
  FaceField       **x  = nt->x;
  const CellField **c  = nt->c;
  FieldAtFn         at = comp ? FieldAtV : FieldAtU;
  PetscReal         M = FaceMass(m, &c[j - nj][i - ni], &c[j][i]), self = comp ? x[j][i].v : x[j][i].u, other = 0, cross = 0;
  PetscReal         rCaf, rCwf, r[2], rr;

  FaceDrag(m, c[j - nj][i - ni].N, c[j][i].N, &rCaf, &rCwf);
  for (PetscInt q = 0; q < 4; q++) {
    const FaceField *o = &x[j + OtherNodes[comp][q][1]][i + OtherNodes[comp][q][0]];
    other += comp ? o->u : o->v;
  }
  other *= 0.25;
  /* the normal stress of the cells on either side of the face */
  ADDZ(i, j, -(comp ? za->ayy : za->axx) / dn, za->h / dn);
  ADDZ(i - ni, j - nj, (comp ? zb->ayy : zb->axx) / dn, -zb->h / dn);
  for (PetscInt side = 0; side < 2; side++) { /* the shear at the face's corners: (i, j) + t with -1/ds, (i, j) with +1/ds */
    PetscInt  ki = i + (1 - side) * comp, kj = j + (1 - side) * (1 - comp), ci[4], cj[4], n = CornerCells(g, ki, kj, ci, cj);
    PetscReal sgn = side ? 1.0 / ds : -1.0 / ds;
    for (PetscInt t = 0; t < n; t++) {
      const CellDZeta *zt = &z[WIDX(m, ci[t], cj[t])];
      ADDZ(ci[t], cj[t], sgn * 2 * zt->lg[(ki - ci[t]) + 2 * (kj - cj[t])] * zt->h / (n * e2), 0.0);
    }
  }
  /* the drag magnitudes, of the water and (-wind_relative) of the wind: d(|r| r)/dr = |r| I + r r^T / |r|,
   * the first term is in the Picard matrix */
  for (PetscInt k = 0; k < (fo->wind_relative ? 2 : 1); k++) {
    at(k ? nt->Aw : nt->W, k ? fo->ua : fo->uw, k ? fo->va : fo->vw, i, j, &r[0], &r[1]);
    r[comp] -= self, r[oc] -= other, rr = PetscSqrtReal(r[0] * r[0] + r[1] * r[1]);
    if (rr > 0 || m->pattern) {
      PetscReal q = rr > 0 ? (k ? rCaf : rCwf) / rr : 0.0;
      RowAdd(rb, i, j, comp, q * r[comp] * r[comp]);
      cross += q * r[0] * r[1];
    }
  }
  if (m->advection) {
    PetscReal up = comp ? x[j + 1][i].v : x[j][i + 1].u, um = comp ? x[j - 1][i].v : x[j][i - 1].u;
    RowAdd(rb, i, j, comp, M * (up - um) / (2 * dn));
    cross +=
        M * (comp ? VAt(x, g, i + 1, j, i) - VAt(x, g, i - 1, j, i) : UAt(x, g, i, j + 1, j) - UAt(x, g, i, j - 1, j)) / (2 * ds);
  }
  if (cross != 0.0 || m->pattern)
    for (PetscInt q = 0; q < 4; q++) RowAdd(rb, i + OtherNodes[comp][q][0], j + OtherNodes[comp][q][1], oc, 0.25 * cross);
}
#undef ADDZ

/* The dual variable of the primal-dual Newton method starts as the flow direction of the iterate,
 * strain rates over the floored Delta, over the owned cells and one ring of ghosts. */
static void DualReset(Momentum m, DMDALocalInfo *info, FaceField **x)
{
  Grid           g  = m->grid;
  PetscReal      e2 = m->rheo->ecc * m->rheo->ecc, *exy = m->work + 4 * m->wxm * m->wym;
  const PetscInt cxs = PetscMax(info->xs - 1, 0), cxe = PetscMin(info->xs + info->xm + 1, g->nx);
  const PetscInt cys = PetscMax(info->ys - 1, 0), cye = PetscMin(info->ys + info->ym + 1, g->ny);

  CornerShearRates(m, x, cxs, cxe, cys, cye, exy);
  for (PetscInt j = cys; j < cye; j++)
    for (PetscInt i = cxs; i < cxe; i++) {
      PetscReal *l = &m->dual[6 * WIDX(m, i, j)], e[6], Df;
      CellStrain(m, x, exy, i, j, e);
      Df = RheologyDeltaFloor(m->rheo, PetscSqrtReal(DeltaDot(e2, e, e)));
      for (PetscInt k = 0; k < 6; k++) l[k] = e[k] / Df;
    }
}

/* After each Newton step W = X - alpha Y, the dual variable takes the same step along the
 * linearisation of Df(e) l = e at X: l_new = (e + de - chi l (C e / Df)^T de) / Df, with de the full
 * Newton step's strain rates and chi = 0 where the max floor holds Delta, then it is projected back
 * into |l| <= 1. Newton's own matrix is this one with l equal to e / Df. */
static PetscErrorCode DualUpdate(SNESLineSearch ls, Vec X, Vec Y, Vec W, PetscBool *changed_y, PetscBool *changed_w, void *ctx)
{
  Momentum          m   = (Momentum)ctx;
  Grid              g   = m->grid;
  const Rheology   *r   = m->rheo;
  PetscReal         e2  = r->ecc * r->ecc, xy, wy, yy, alpha;
  PetscReal        *exy = m->work + 4 * m->wxm * m->wym, *dexy = m->work; /* the corner shear rates of X and of Y */
  PetscInt          cxs, cxe, cys, cye;
  Vec               lx, ly;
  DMDALocalInfo     info;
  const FaceField **x, **y;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_DUAL, 0, 0, 0, 0));
  *changed_y = *changed_w = PETSC_FALSE;
  PetscCall(VecDot(X, Y, &xy));
  PetscCall(VecDot(W, Y, &wy));
  PetscCall(VecDot(Y, Y, &yy));
  alpha = yy > 0 ? (xy - wy) / yy : 0.0;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMGetLocalVector(g->dau, &lx));
  PetscCall(DMGetLocalVector(g->dau, &ly));
  PetscCall(DMGlobalToLocal(g->dau, X, INSERT_VALUES, lx));
  PetscCall(DMGlobalToLocal(g->dau, Y, INSERT_VALUES, ly));
  PetscCall(DMDAVecGetArrayRead(g->dau, lx, &x));
  PetscCall(DMDAVecGetArrayRead(g->dau, ly, &y));
  cxs = PetscMax(info.xs - 1, 0), cxe = PetscMin(info.xs + info.xm + 1, g->nx);
  cys = PetscMax(info.ys - 1, 0), cye = PetscMin(info.ys + info.ym + 1, g->ny);
  CornerShearRates(m, (FaceField **)x, cxs, cxe, cys, cye, exy);
  CornerShearRates(m, (FaceField **)y, cxs, cxe, cys, cye, dexy);
  for (PetscInt j = cys; j < cye; j++)
    for (PetscInt i = cxs; i < cxe; i++) {
      PetscReal *l = &m->dual[6 * WIDX(m, i, j)], e[6], de[6], D, Df, s = 0, nrm;
      CellStrain(m, (FaceField **)x, exy, i, j, e);
      CellStrain(m, (FaceField **)y, dexy, i, j, de);
      for (PetscInt k = 0; k < 6; k++) de[k] = -de[k]; /* the full step is -Y */
      D  = PetscSqrtReal(DeltaDot(e2, e, e));
      Df = RheologyDeltaFloor(r, D);
      if (!(r->floor == DELTA_FLOOR_MAX && D <= r->delta_min)) s = DeltaDot(e2, e, de) / Df;
      for (PetscInt k = 0; k < 6; k++) l[k] += alpha * ((e[k] + de[k] - s * l[k]) / Df - l[k]);
      nrm = PetscSqrtReal(DeltaDot(e2, l, l));
      if (nrm > 1)
        for (PetscInt k = 0; k < 6; k++) l[k] /= nrm;
    }
  PetscCall(DMDAVecRestoreArrayRead(g->dau, lx, &x));
  PetscCall(DMDAVecRestoreArrayRead(g->dau, ly, &y));
  PetscCall(DMRestoreLocalVector(g->dau, &lx));
  PetscCall(DMRestoreLocalVector(g->dau, &ly));
  m->dual_updated = PETSC_TRUE;
  PetscCall(PetscLogEventEnd(EV_DUAL, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* -momentum_mf_kept: the operator of the linear solves, the assembled matrix or the residual's differences. */
static PetscErrorCode OperatorMult(Mat A, Vec x, Vec y)
{
  Momentum m;

  PetscFunctionBeginUser;
  PetscCall(MatShellGetContext(A, &m));
  PetscCall(MatMult(m->use_mf ? m->mf : m->P, x, y));
  PetscFunctionReturn(0);
}

static PetscErrorCode FormIJacobianLocal(DMDALocalInfo *info, PetscReal t, FaceField **x, FaceField **xdot, PetscReal shift,
                                         Mat J, Mat P, void *ctx)
{
  Momentum          m  = (Momentum)ctx;
  Grid              g  = m->grid;
  Forcing           fo = m->forcing;
  const PetscInt    nx = g->nx, ny = g->ny;
  const PetscReal   dx = g->dx, dy = g->dy;
  const PetscInt    cxs = PetscMax(info->xs - 1, 0), cxe = PetscMin(info->xs + info->xm + 1, nx);
  const PetscInt    cys = PetscMax(info->ys - 1, 0), cye = PetscMin(info->ys + info->ym + 1, ny);
  const CellField **c;
  PetscReal        *zh = m->work, *eh = zh + m->wxm * m->wym, *E = eh + m->wxm * m->wym, *exy = m->work + 4 * m->wxm * m->wym;
  const FaceField **W = NULL, **Aw = NULL;
  MatStencil        ccol[4];
  PetscReal         ccf[4];
  RowBuilder        ru, rv;
  NewtonTerms       nts, *nt = NULL;
  CellDZeta        *z     = NULL;
  PetscScalar      *a[2]  = {NULL, NULL}; /* BAIJ value arrays, written in place: owned columns, others */
  Mat               Pb[2] = {NULL, NULL}; /* and their matrices */

  PetscFunctionBeginUser;
  if (!m->pattern) {
    SNES      snes;
    PetscInt  its;
    PetscReal dt;
    PetscCall(TSGetSNES(m->ts, &snes));
    PetscCall(SNESGetIterationNumber(snes, &its));
    PetscCall(TSGetTimeStep(m->ts, &dt));
    /* the SNES applies its lag right after this call: -1 keeps the preconditioner once, 1 rebuilds it */
    if (m->pc_carry || m->pc_keep_rtol > 0) {
      PetscBool keep = PETSC_FALSE;
      if (its == 0)
        keep = m->pc_carry && m->pc_dt == dt;
      else if (m->pc_keep_rtol > 0) {
        PetscReal *hist, fnorm;
        PetscInt   nh;
        PetscCall(SNESGetConvergenceHistory(snes, &hist, NULL, &nh));
        PetscCall(SNESGetFunctionNorm(snes, &fnorm));
        keep = nh > 0 && fnorm < m->pc_keep_rtol * hist[0];
      }
      PetscCall(SNESSetLagPreconditioner(snes, keep ? -1 : 1));
      m->use_mf = m->mf_kept && keep;
    }
    if (m->jacobian == JACOBIAN_PRIMALDUAL) {
      if (its == 0 || !m->dual_updated) DualReset(m, info, x);
      m->dual_updated = PETSC_FALSE;
    }
    if (m->use_mf) { /* the kept factors stay, the matrix is not assembled: the differences take its place */
      PetscCall(MatAssemblyBegin(m->mf, MAT_FINAL_ASSEMBLY)); /* at the SNES's current iterate and residual */
      PetscCall(MatAssemblyEnd(m->mf, MAT_FINAL_ASSEMBLY));
      PetscFunctionReturn(0);
    }
  }
  PetscCall(DMDAVecGetArrayRead(g->dac, m->lcell, &c));
  if (m->lwater) PetscCall(DMDAVecGetArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecGetArrayRead(g->dau, m->lair, &Aw));
  CornerShearRates(m, x, cxs, cxe, cys, cye, exy);
  for (PetscInt j = cys; j < cye; j++)
    for (PetscInt i = cxs; i < cxe; i++) {
      PetscReal h, zeta, eta, Ps, exx, eyy; /* the stress pressure is a source here: frozen, as the viscosities */
      CellRheology(m, c, x, exy, i, j, &exx, &eyy, &zeta, &eta, &Ps, &h);
      zh[WIDX(m, i, j)] = zeta * h;
      eh[WIDX(m, i, j)] = eta * h;
    }
  CornerMean(m, info, eh, E); /* d(sigma_xy h)/d(exy) = 2 E */
  if (m->jacobian == JACOBIAN_NEWTON || m->jacobian == JACOBIAN_PRIMALDUAL) {
    if (!m->dzeta) PetscCall(PetscMalloc1(m->wxm * m->wym, (CellDZeta **)&m->dzeta));
    z = (CellDZeta *)m->dzeta;
    for (PetscInt j = cys; j < cye; j++)
      for (PetscInt i = cxs; i < cxe; i++)
        CellZetaDerivative(m, c, x, exy, i, j, m->jacobian == JACOBIAN_PRIMALDUAL ? &m->dual[6 * WIDX(m, i, j)] : NULL,
                           &z[WIDX(m, i, j)]);
    nts.z = z, nts.x = x, nts.c = c, nts.W = W, nts.Aw = Aw;
    nt = &nts;
  }
  if (m->slot) { /* every entry is written below */
    PetscCall(BAIJParts(P, Pb, NULL));
    for (PetscInt k = 0; k < 2; k++)
      if (Pb[k]) PetscCall(MatSeqBAIJGetArray(Pb[k], &a[k]));
  } else if (!m->pattern)
    PetscCall(MatZeroEntries(P));
  for (PetscInt j = info->ys; j < info->ys + info->ym; j++)
    for (PetscInt i = info->xs; i < info->xs + info->xm; i++) {
      /* U row */
      RowBegin(&ru, i, j);
      if (j >= ny || GridUFaceLand(g, i, j) || ((i == 0 || i == nx) && !g->side[i == 0 ? SIDE_WEST : SIDE_EAST]))
        RowAdd(&ru, i, j, 0, 1.0);
      else if (i == 0)
        RowAdd(&ru, 0, j, 0, 1.0), RowAdd(&ru, 1, j, 0, -1.0);
      else if (i == nx)
        RowAdd(&ru, nx, j, 0, 1.0), RowAdd(&ru, nx - 1, j, 0, -1.0);
      else {
        PetscReal M = FaceMass(m, &c[j][i - 1], &c[j][i]);
        PetscReal rCaf, rCwf;
        FaceDrag(m, c[j][i - 1].N, c[j][i].N, &rCaf, &rCwf);
        PetscReal ua, va;
        FieldAtU(Aw, fo->ua, fo->va, i, j, &ua, &va);
        PetscReal vb = 0.25 * (x[j][i - 1].v + x[j][i].v + x[j + 1][i - 1].v + x[j + 1][i].v);
        PetscReal uw, vw;
        FieldAtU(W, fo->uw, fo->vw, i, j, &uw, &vw);
        PetscReal d = (m->mms.S ? 0.0 : M * shift) + rCwf * PetscSqrtReal(PetscSqr(uw - x[j][i].u) + PetscSqr(vw - vb));
        PetscReal a = zh[WIDX(m, i, j)] + eh[WIDX(m, i, j)], b = zh[WIDX(m, i, j)] - eh[WIDX(m, i, j)];
        PetscReal a1 = zh[WIDX(m, i - 1, j)] + eh[WIDX(m, i - 1, j)], b1 = zh[WIDX(m, i - 1, j)] - eh[WIDX(m, i - 1, j)];
        PetscInt  nc;
        if (fo->wind_relative) d += rCaf * PetscSqrtReal(PetscSqr(ua - x[j][i].u) + PetscSqr(va - vb));
        RowAdd(&ru, i, j, 0, d);
        if (m->advection) { /* Picard: the advecting velocity frozen */
          RowAdd(&ru, i + 1, j, 0, M * x[j][i].u / (2 * dx));
          RowAdd(&ru, i - 1, j, 0, -M * x[j][i].u / (2 * dx));
          RowAddUAt(&ru, g, i, j + 1, j, M * vb / (2 * dy));
          RowAddUAt(&ru, g, i, j - 1, j, -M * vb / (2 * dy));
        }
        if (fo->coriolis) {
          RowAdd(&ru, i - 1, j, 1, -0.25 * M * fo->f);
          RowAdd(&ru, i, j, 1, -0.25 * M * fo->f);
          RowAdd(&ru, i - 1, j + 1, 1, -0.25 * M * fo->f);
          RowAdd(&ru, i, j + 1, 1, -0.25 * M * fo->f);
        }
        /* -(S(i) - S(i-1))/dx, S = (zeta+eta) h exx + (zeta-eta) h eyy */
        RowAdd(&ru, i + 1, j, 0, -a / (dx * dx));
        RowAdd(&ru, i, j, 0, (a + a1) / (dx * dx));
        RowAdd(&ru, i - 1, j, 0, -a1 / (dx * dx));
        RowAdd(&ru, i, j + 1, 1, -b / (dx * dy));
        RowAdd(&ru, i, j, 1, b / (dx * dy));
        RowAdd(&ru, i - 1, j + 1, 1, b1 / (dx * dy));
        RowAdd(&ru, i - 1, j, 1, -b1 / (dx * dy));
        /* -(T(i,j+1) - T(i,j))/dy, T = 2 E exy */
        nc = CornerShearCoeffs(g, i, j + 1, ccol, ccf);
        for (PetscInt k = 0; k < nc; k++) RowAdd(&ru, ccol[k].i, ccol[k].j, ccol[k].c, -2.0 * E[WIDX(m, i, j + 1)] * ccf[k] / dy);
        nc = CornerShearCoeffs(g, i, j, ccol, ccf);
        for (PetscInt k = 0; k < nc; k++) RowAdd(&ru, ccol[k].i, ccol[k].j, ccol[k].c, 2.0 * E[WIDX(m, i, j)] * ccf[k] / dy);
        if (nt) NewtonRow(m, nt, 0, i, j, &ru);
      }
      /* V row */
      RowBegin(&rv, i, j);
      if (i >= nx || GridVFaceLand(g, i, j) || ((j == 0 || j == ny) && !g->side[j == 0 ? SIDE_SOUTH : SIDE_NORTH]))
        RowAdd(&rv, i, j, 1, 1.0);
      else if (j == 0)
        RowAdd(&rv, i, 0, 1, 1.0), RowAdd(&rv, i, 1, 1, -1.0);
      else if (j == ny)
        RowAdd(&rv, i, ny, 1, 1.0), RowAdd(&rv, i, ny - 1, 1, -1.0);
      else {
        PetscReal M = FaceMass(m, &c[j - 1][i], &c[j][i]);
        PetscReal rCaf, rCwf;
        FaceDrag(m, c[j - 1][i].N, c[j][i].N, &rCaf, &rCwf);
        PetscReal ua, va;
        FieldAtV(Aw, fo->ua, fo->va, i, j, &ua, &va);
        PetscReal ub = 0.25 * (x[j - 1][i].u + x[j - 1][i + 1].u + x[j][i].u + x[j][i + 1].u);
        PetscReal uw, vw;
        FieldAtV(W, fo->uw, fo->vw, i, j, &uw, &vw);
        PetscReal d = (m->mms.S ? 0.0 : M * shift) + rCwf * PetscSqrtReal(PetscSqr(uw - ub) + PetscSqr(vw - x[j][i].v));
        PetscReal a = zh[WIDX(m, i, j)] + eh[WIDX(m, i, j)], b = zh[WIDX(m, i, j)] - eh[WIDX(m, i, j)];
        PetscReal a1 = zh[WIDX(m, i, j - 1)] + eh[WIDX(m, i, j - 1)], b1 = zh[WIDX(m, i, j - 1)] - eh[WIDX(m, i, j - 1)];
        PetscInt  nc;
        if (fo->wind_relative) d += rCaf * PetscSqrtReal(PetscSqr(ua - ub) + PetscSqr(va - x[j][i].v));
        RowAdd(&rv, i, j, 1, d);
        if (m->advection) {
          RowAddVAt(&rv, g, i + 1, j, i, M * ub / (2 * dx));
          RowAddVAt(&rv, g, i - 1, j, i, -M * ub / (2 * dx));
          RowAdd(&rv, i, j + 1, 1, M * x[j][i].v / (2 * dy));
          RowAdd(&rv, i, j - 1, 1, -M * x[j][i].v / (2 * dy));
        }
        if (fo->coriolis) {
          RowAdd(&rv, i, j - 1, 0, 0.25 * M * fo->f);
          RowAdd(&rv, i + 1, j - 1, 0, 0.25 * M * fo->f);
          RowAdd(&rv, i, j, 0, 0.25 * M * fo->f);
          RowAdd(&rv, i + 1, j, 0, 0.25 * M * fo->f);
        }
        /* -(S(j) - S(j-1))/dy, S = (zeta+eta) h eyy + (zeta-eta) h exx */
        RowAdd(&rv, i, j + 1, 1, -a / (dy * dy));
        RowAdd(&rv, i, j, 1, (a + a1) / (dy * dy));
        RowAdd(&rv, i, j - 1, 1, -a1 / (dy * dy));
        RowAdd(&rv, i + 1, j, 0, -b / (dx * dy));
        RowAdd(&rv, i, j, 0, b / (dx * dy));
        RowAdd(&rv, i + 1, j - 1, 0, b1 / (dx * dy));
        RowAdd(&rv, i, j - 1, 0, -b1 / (dx * dy));
        /* -(T(i+1,j) - T(i,j))/dx */
        nc = CornerShearCoeffs(g, i + 1, j, ccol, ccf);
        for (PetscInt k = 0; k < nc; k++) RowAdd(&rv, ccol[k].i, ccol[k].j, ccol[k].c, -2.0 * E[WIDX(m, i + 1, j)] * ccf[k] / dx);
        nc = CornerShearCoeffs(g, i, j, ccol, ccf);
        for (PetscInt k = 0; k < nc; k++) RowAdd(&rv, ccol[k].i, ccol[k].j, ccol[k].c, 2.0 * E[WIDX(m, i, j)] * ccf[k] / dx);
        if (nt) NewtonRow(m, nt, 1, i, j, &rv);
      }
      PetscCall(NodeInsert(m, &ru, &rv, P, a));
    }
  if (m->lwater) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lwater, &W));
  if (m->lair) PetscCall(DMDAVecRestoreArrayRead(g->dau, m->lair, &Aw));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, m->lcell, &c));
  for (PetscInt k = 0; k < 2; k++) /* the assembly below marks the new values for the preconditioner */
    if (a[k]) PetscCall(MatSeqBAIJRestoreArray(Pb[k], &a[k]));
  PetscCall(MatAssemblyBegin(P, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(P, MAT_FINAL_ASSEMBLY));
  if (J != P) {
    PetscCall(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY));
  }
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
  PetscCall(BAIJParts(J, Jb, &colmap));
  PetscCall(MatGetOwnershipRange(J, &rstart, NULL));
  PetscCall(MatGetOwnershipRangeColumn(J, &cstart, &cend));
  rstart /= 2, cstart /= 2, cend /= 2;
  for (PetscInt k = 0; k < 2; k++) {
    ia[k] = ja[k] = NULL;
    if (!Jb[k]) continue;
    PetscCall(MatGetRowIJ(Jb[k], 0, PETSC_FALSE, PETSC_TRUE, &nrows, &ia[k], &ja[k], &done));
    PetscCheck(done, PETSC_COMM_SELF, PETSC_ERR_SUP, "The momentum matrix gave no block row structure");
  }
  PetscCall(PetscMalloc1(m->gxm * gym * (ROW_BOX / 2), &m->slot)); /* by local block row, as NodeInsert() reads it */
  for (PetscInt j = info->ys; j < info->ys + info->ym; j++)
    for (PetscInt i = info->xs; i < info->xs + info->xm; i++) {
      PetscInt lrow = LIDX(m, i, j, 0) / 2, row, *slot = &m->slot[lrow * (ROW_BOX / 2)];
      PetscCall(ISLocalToGlobalMappingApplyBlock(rmap, 1, &lrow, &row));
      row -= rstart;
      for (PetscInt b = 0; b < ROW_BOX / 2; b++) {
        PetscInt ci = i + b % 5 - 2, cj = j + b / 5 - 2, lcol, col, p;
        slot[b] = -1;
        if (ci < m->gxs || ci >= m->gxs + m->gxm || cj < m->gys || cj >= m->gys + gym) continue;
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
static PetscErrorCode MomentumCreateMatrix(Momentum m, Mat *J)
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
  m->pattern = PETSC_TRUE;
  PetscCall(FormIJacobianLocal(&info, 0.0, x, x, 1.0, pre, pre, m));
  m->pattern = PETSC_FALSE;
  PetscCall(DMDAVecRestoreArray(g->dau, lx, &x));
  PetscCall(DMRestoreLocalVector(g->dau, &lx));
  PetscCall(MatCreate(m->comm, J));
  PetscCall(MatSetType(*J, m->mat_type));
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
  while (k < m->asm_nbands - 1 && i >= m->asm_band_edge[k]) k++;
  return m->asm_band_level[k];
}

/* -momentum_asm_band_levels: ASM (or block Jacobi) makes its blocks' solvers at its set-up, all from the -sub_
 * options, and factorises them only at the first solve; in between, each band's block gets its own fill level, or
 * (-momentum_asm_band_split rows) the rank's one block gets IcePIC's ILU with a level a row. */
static PetscErrorCode ASMBandLevels(KSP ksp, Vec b, Vec x, void *ctx)
{
  Momentum  m = (Momentum)ctx;
  PC        pc, sub_pc;
  KSP      *sub;
  PetscInt  n;
  PetscBool bjacobi;

  PetscFunctionBeginUser;
  if (m->asm_levels_set) PetscFunctionReturn(0);
  PetscCall(KSPSetUp(ksp));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCBJACOBI, &bjacobi));
  if (bjacobi)
    PetscCall(PCBJacobiGetSubKSP(pc, &n, NULL, &sub));
  else
    PetscCall(PCASMGetSubKSP(pc, &n, NULL, &sub));
  PetscCheck(n == m->asm_nsub, PETSC_COMM_SELF, PETSC_ERR_PLIB,
             "ASM has %" PetscInt_FMT " blocks here, not the %" PetscInt_FMT " expected", n, m->asm_nsub);
  for (PetscInt k = 0; k < n; k++) {
    PetscBool ilu;
    PCType    type;
    PetscCall(KSPGetPC(sub[k], &sub_pc));
    PetscCall(PetscObjectTypeCompare((PetscObject)sub_pc, PCILU, &ilu));
    PetscCall(PCGetType(sub_pc, &type));
    PetscCheck(ilu, m->comm, PETSC_ERR_ARG_INCOMP, "Option -momentum_asm_band_levels needs -sub_pc_type ilu, not %s", type);
    if (m->asm_band_split == BAND_SPLIT_BLOCKS)
      PetscCall(PCFactorSetLevels(sub_pc, m->asm_sub_level[k]));
    else { /* the block's nodes lie row by row in the columns [box[0], box[1]) */
      Mat      Pk;
      PetscInt nr, w = m->asm_box[1] - m->asm_box[0], *level;
      PetscCall(KSPGetOperators(sub[k], NULL, &Pk));
      PetscCall(MatGetLocalSize(Pk, &nr, NULL));
      nr /= 2;
      PetscCheck(nr % w == 0, PETSC_COMM_SELF, PETSC_ERR_PLIB,
                 "The block's %" PetscInt_FMT " nodes do not fill rows of %" PetscInt_FMT, nr, w);
      PetscCall(PetscMalloc1(nr, &level));
      for (PetscInt r = 0; r < nr; r++) level[r] = BandLevel(m, m->asm_box[0] + r % w);
      PetscCall(PCSetBandILU(sub_pc, nr, level));
      PetscCall(PetscFree(level));
    }
  }
  m->asm_levels_set = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* The default fill of the momentum's ILU (MOMENTUM_ILU_LEVELS, where PETSc's is 0) for the blocks of block Jacobi or
 * additive Schwarz, whose solvers exist only after the outer set-up and are factorised at the first solve: given in
 * between, like the bands' levels. A block whose solver is not ILU, or a -sub_pc_factor_levels, is left alone. */
static PetscErrorCode DefaultSubLevels(KSP ksp, Vec b, Vec x, void *ctx)
{
  Momentum    m = (Momentum)ctx;
  PC          pc;
  KSP        *sub;
  PetscInt    n = 0;
  PetscBool   bjacobi, isasm, set;
  const char *prefix;

  PetscFunctionBeginUser;
  if (m->asm_levels_set) PetscFunctionReturn(0);
  m->asm_levels_set = PETSC_TRUE;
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
    PetscBool ilu;
    PetscCall(KSPGetPC(sub[k], &sub_pc));
    PetscCall(PCGetOptionsPrefix(sub_pc, &prefix));
    PetscCall(PetscOptionsHasName(NULL, prefix, "-pc_factor_levels", &set));
    PetscCall(PetscObjectTypeCompare((PetscObject)sub_pc, PCILU, &ilu));
    if (ilu && !set) PetscCall(PCFactorSetLevels(sub_pc, MOMENTUM_ILU_LEVELS));
  }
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
  for (PetscInt k = 0; k < m->asm_nbands - 1; k++)
    PetscCheck(m->asm_band_edge[k] > 0 && m->asm_band_edge[k] < m->grid->nx, m->comm, PETSC_ERR_ARG_OUTOFRANGE,
               "Option -momentum_asm_band_edges: %" PetscInt_FMT " is not in (0, %" PetscInt_FMT "), the grid's cell columns",
               m->asm_band_edge[k], m->grid->nx);
  PetscFunctionReturn(0);
}

/* -momentum_asm_overlap n: each rank's additive Schwarz block is its box of nodes grown by n on every side, listed
 * row by row across the whole grid. PETSc's own blocks (-pc_asm_overlap) list the rows in its global order, all the
 * rank's own nodes first and the overlap's after them, far from the nodes they couple to; ILU(k) of such a block fills
 * in between (on box2001 with 2 ranks, one graph layer of overlap raised the factorisation's work by a third). */
static PetscErrorCode MomentumASMSubdomains(Momentum m, KSP ksp)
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
  if (m->asm_overlap < 0) PetscFunctionReturn(0);
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCASM, &isasm));
  PetscCall(PCGetType(pc, &type));
  PetscCheck(isasm || !m->asm_nbands, m->comm, PETSC_ERR_ARG_INCOMP,
             "Option -momentum_asm_band_levels needs -pc_type asm (the bands are its blocks), not %s", type);
  if (!isasm && !m->asm_overlap_set) { /* the default overlap, of a preconditioner the user replaced */
    m->asm_overlap = -1;
    PetscFunctionReturn(0);
  }
  PetscCheck(isasm, m->comm, PETSC_ERR_ARG_INCOMP, "Option -momentum_asm_overlap %" PetscInt_FMT " needs -pc_type asm, not %s",
             m->asm_overlap, type);
  PetscCall(PCGetOptionsPrefix(pc, &prefix));
  for (PetscInt q = 0; q < 4; q++) { /* PETSc's own ways to choose the blocks */
    const char *other[] = {"-pc_asm_overlap", "-pc_asm_blocks", "-pc_asm_local_blocks", "-pc_asm_dm_subdomains"};
    PetscCall(PetscOptionsHasName(NULL, prefix, other[q], &set));
    PetscCheck(!set || !m->asm_overlap_set, m->comm, PETSC_ERR_ARG_INCOMP,
               "Options -momentum_asm_overlap and %s both set: give one", other[q]);
    if (set) { /* PETSc's blocks, as asked */
      PetscCheck(!m->asm_nbands, m->comm, PETSC_ERR_ARG_INCOMP,
                 "Options -momentum_asm_band_levels and %s both set: the bands are IcePIC's blocks", other[q]);
      m->asm_overlap = -1;
      PetscFunctionReturn(0);
    }
  }
  PetscCallMPI(MPI_Comm_size(m->comm, &size));
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  split = m->asm_nbands && m->asm_band_split == BAND_SPLIT_BLOCKS;
  if (m->asm_nbands && !split) { /* the rank's one block, its nodes row by row */
    m->asm_box[0] = PetscMax(info.xs - m->asm_overlap, 0);
    m->asm_box[1] = PetscMin(info.xs + info.xm + m->asm_overlap, info.mx);
    m->asm_nsub   = 1;
  }
  if (m->asm_nbands) {
    PetscCall(BandOptionsCheck(m, prefix));
    PetscCall(KSPSetPreSolve(ksp, ASMBandLevels, m)); /* gives the blocks their levels before they are factored */
  } else
    PetscCall(KSPSetPreSolve(ksp, DefaultSubLevels, m));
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
  ys = PetscMax(info.ys - m->asm_overlap, 0), ye = PetscMin(info.ys + info.ym + m->asm_overlap, info.my);
  /* a block for each band this rank meets (without bands or with a level a row, one: the rank's box), grown by the
   * overlap on every side */
  nb          = split ? m->asm_nbands : 1;
  m->asm_nsub = 0;
  for (PetscInt k = 0; k < nb; k++) {
    PetscInt b0 = k ? m->asm_band_edge[k - 1] : 0, b1 = k < nb - 1 ? m->asm_band_edge[k] : info.mx;
    PetscInt x0 = PetscMax(b0, info.xs), x1 = PetscMin(b1, info.xs + info.xm), n = m->asm_nsub;

    if (x0 >= x1) continue;
    PetscCall(
        NodeBoxIS(ao, info.mx, PetscMax(x0 - m->asm_overlap, 0), PetscMin(x1 + m->asm_overlap, info.mx), ys, ye, &outers[n]));
    PetscCall(NodeBoxIS(ao, info.mx, x0, x1, info.ys, info.ys + info.ym, &inners[n]));
    if (split) m->asm_sub_level[n] = m->asm_band_level[k];
    m->asm_nsub++;
  }
  PetscCall(PCASMSetLocalSubdomains(pc, m->asm_nsub, outers, inners));
  PetscCall(PCASMSetOverlap(pc, 0));               /* the blocks hold their overlap already */
  PetscCall(PCASMSetSortIndices(pc, PETSC_FALSE)); /* keep the row-by-row order for the factorisation */
  for (PetscInt k = 0; k < m->asm_nsub; k++) {
    PetscCall(ISDestroy(&outers[k]));
    PetscCall(ISDestroy(&inners[k]));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetUp(Momentum m, Grid g, Rheology *r, Forcing fo)
{
  DMDALocalInfo info;
  SNES          snes;

  PetscFunctionBeginUser;
  m->grid    = g;
  m->rheo    = r;
  m->forcing = fo;
  PetscCall(DMCreateGlobalVector(g->dau, &m->U));
  PetscCall(PetscObjectSetName((PetscObject)m->U, "velocity"));
  if (m->u0 != 0.0 || m->v0 != 0.0) {
    FaceField   **u;
    DMDALocalInfo vi;
    PetscCall(DMDAGetLocalInfo(g->dau, &vi));
    PetscCall(DMDAVecGetArray(g->dau, m->U, &u));
    for (PetscInt j = vi.ys; j < vi.ys + vi.ym; j++)
      for (PetscInt i = vi.xs; i < vi.xs + vi.xm; i++) {
        u[j][i].u = (j >= g->ny || (i == 0 && !g->side[SIDE_WEST]) || (i == g->nx && !g->side[SIDE_EAST])) ? 0.0 : m->u0;
        u[j][i].v = (i >= g->nx || (j == 0 && !g->side[SIDE_SOUTH]) || (j == g->ny && !g->side[SIDE_NORTH])) ? 0.0 : m->v0;
      }
    PetscCall(DMDAVecRestoreArray(g->dau, m->U, &u));
  }
  PetscCall(VecDuplicate(m->U, &m->Uprev));
  if (m->type == MOMENTUM_PRESCRIBED) PetscFunctionReturn(0); /* no residual, no TS */
  PetscCall(DMCreateLocalVector(g->dac, &m->lcell));
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  /* cells [xs-1, xs+xm+1) and corners [xs, xs+xm+1) of the patch, in both directions */
  m->wxs = info.xs - 1;
  m->wys = info.ys - 1;
  m->wxm = info.xm + 3;
  m->wym = info.ym + 3;
  m->gxs = info.gxs;
  m->gys = info.gys;
  m->gxm = info.gxm;
  PetscCall(PetscMalloc1(5 * m->wxm * m->wym, &m->work)); /* patch arrays: the residual's stresses or the Jacobian's viscosities,
                                                       and the corner shear rates */

  PetscCall(TSCreate(m->comm, &m->ts));
  PetscCall(TSSetDM(m->ts, g->dau));
  PetscCall(TSSetProblemType(m->ts, TS_NONLINEAR));
  PetscCall(TSSetType(m->ts, TSBEULER));
  PetscCall(DMDATSSetIFunctionLocal(g->dau, INSERT_VALUES, (DMDATSIFunctionLocal)FormIFunctionLocal, m));
  /* without a hand-written Jacobian, PETSc colours the DMDA stencil and differences the residual:
   * the exact (Newton) Jacobian, at one residual per colour */
  if (m->jacobian != JACOBIAN_COLORED) PetscCall(DMDATSSetIJacobianLocal(g->dau, (DMDATSIJacobianLocal)FormIJacobianLocal, m));
  PetscCall(TSSetTimeStep(m->ts, 9.0));
  PetscCall(TSSetMaxTime(m->ts, 3600.0));
  PetscCall(TSSetMaxSteps(m->ts, PETSC_MAX_INT));
  PetscCall(TSSetExactFinalTime(m->ts, TS_EXACTFINALTIME_MATCHSTEP));
  /* a failed solve is ours to retry; the TS must report it, not error out */
  PetscCall(TSSetMaxSNESFailures(m->ts, 1));
  PetscCall(TSSetErrorIfStepFails(m->ts, PETSC_FALSE));
  PetscCall(TSGetSNES(m->ts, &snes));
  PetscCall(SNESSetTolerances(snes, 1e-50, 1e-8, 1e-12, 50, 10000));
  /* JFNK: Newton on the true Jacobian's action (finite differences of the residual along the Krylov
   * vectors), preconditioned by the Picard matrix; -snes_mf_operator does the same from the command line */
  if (m->jacobian == JACOBIAN_JFNK) PetscCall(SNESSetUseMatrixFree(snes, PETSC_TRUE, PETSC_FALSE));
  /* kept per solve, so that each step's residual reduction can be reported */
  PetscCall(SNESSetConvergenceHistory(snes, NULL, NULL, PETSC_DECIDE, PETSC_TRUE));
  if (m->jacobian == JACOBIAN_PRIMALDUAL) { /* the dual variable keeps full steps bounded; backtracking on |F| only slows it */
    SNESLineSearch ls;
    PetscCall(SNESGetLineSearch(snes, &ls));
    PetscCall(SNESLineSearchSetType(ls, SNESLINESEARCHBASIC));
  }
  {
    KSP ksp;
    PC  pc;
    PetscCall(SNESGetKSP(snes, &ksp));
    PetscCall(KSPGetPC(ksp, &pc));
    /* the default preconditioner: additive Schwarz with IcePIC's blocks (-momentum_asm_overlap), ILU(1) in each */
    PetscCall(PCSetType(pc, PCASM));
  }
  PetscCall(TSSetFromOptions(m->ts));
  {
    const char *prefix;
    PetscCall(SNESGetOptionsPrefix(snes, &prefix));
    PetscCall(PetscOptionsHasName(NULL, prefix, "-snes_atol", &m->atol_user));
  }
  if (m->jacobian == JACOBIAN_PRIMALDUAL) {
    SNESLineSearch ls;
    PetscCall(PetscCalloc1(6 * m->wxm * m->wym, &m->dual));
    PetscCall(SNESGetLineSearch(snes, &ls));
    PetscCall(SNESLineSearchSetPostCheck(ls, DualUpdate, m));
  }
  PetscCall(TSGetTimeStep(m->ts, &m->dt));
  PetscCall(TSGetMaxTime(m->ts, &m->max_time));
  PetscCall(TSGetMaxSteps(m->ts, &m->max_steps));
  PetscCall(OptionsCheckReal(m->comm, "ts_dt", "s", m->dt, 0.0, 1e7, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(m->comm, "ts_max_time", "s", m->max_time, 0.0, 1e10, RANGE_LO_OPEN));
  PetscCall(OptionsCheckInt(m->comm, "ts_max_steps", m->max_steps, 1, PETSC_MAX_INT));
  if (!strcmp(m->mat_type, "auto")) { /* 2 x 2 blocks where the preconditioner is an incomplete factorisation */
    KSP       ksp;
    PC        pc;
    PetscBool blocks;
    PetscCall(SNESGetKSP(snes, &ksp));
    PetscCall(KSPGetPC(ksp, &pc));
    PetscCall(PetscObjectTypeCompareAny((PetscObject)pc, &blocks, PCILU, PCBJACOBI, PCASM, ""));
    PetscCall(PetscStrncpy(m->mat_type, blocks ? MATBAIJ : MATAIJ, sizeof(m->mat_type)));
  }
  if (m->jacobian != JACOBIAN_COLORED) { /* colouring needs the DMDA's own matrix */
    Mat J;
    PetscCall(MomentumCreateMatrix(m, &J));
    if (m->mf_kept) { /* the linear solves' operator: the matrix, or in iterations that keep the factors the differences */
      Mat      A;
      PetscInt n, N;
      PetscCall(MatCreateSNESMF(snes, &m->mf));
      PetscCall(MatSetFromOptions(m->mf));
      PetscCall(MatGetLocalSize(J, &n, NULL));
      PetscCall(MatGetSize(J, &N, NULL));
      PetscCall(MatCreateShell(m->comm, n, n, N, N, m, &A));
      PetscCall(MatShellSetOperation(A, MATOP_MULT, (void (*)(void))OperatorMult));
      m->P = J;
      PetscCall(TSSetIJacobian(m->ts, A, J, NULL, NULL));
      PetscCall(MatDestroy(&A));
    } else
      PetscCall(TSSetIJacobian(m->ts, J, J, NULL, NULL));
    PetscCall(MatDestroy(&J));
  }
  {
    KSP         ksp;
    PC          pc;
    PetscBool   ilu, set;
    const char *prefix;
    PetscCall(SNESGetKSP(snes, &ksp));
    PetscCall(MomentumASMSubdomains(m, ksp));
    /* ILU's default fill: one level, where PETSc's is none. With the primal-dual matrix of stiff ice (zeta_0 = 1e12)
     * ILU(0) leaves GMRES stalling; one level completes the stability suite (docs/stability.md) */
    PetscCall(KSPGetPC(ksp, &pc));
    PetscCall(PCGetOptionsPrefix(pc, &prefix));
    PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCILU, &ilu));
    PetscCall(PetscOptionsHasName(NULL, prefix, "-pc_factor_levels", &set));
    if (ilu && !set) PetscCall(PCFactorSetLevels(pc, MOMENTUM_ILU_LEVELS));
    if (m->asm_overlap < 0) PetscCall(KSPSetPreSolve(ksp, DefaultSubLevels, m)); /* and the blocks' of block Jacobi or ASM */
  }
  PetscCall(TSSetSolution(m->ts, m->U));
  PetscCall(TSSetUp(m->ts));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetWater(Momentum m, Vec W)
{
  PetscFunctionBeginUser;
  if (!m->lwater) PetscCall(DMCreateLocalVector(m->grid->dau, &m->lwater));
  PetscCall(DMGlobalToLocal(m->grid->dau, W, INSERT_VALUES, m->lwater));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetAir(Momentum m, Vec A)
{
  PetscFunctionBeginUser;
  if (!m->lair) PetscCall(DMCreateLocalVector(m->grid->dau, &m->lair));
  PetscCall(DMGlobalToLocal(m->grid->dau, A, INSERT_VALUES, m->lair));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetCellFields(Momentum m, Vec cell)
{
  PetscFunctionBeginUser;
  if (m->type == MOMENTUM_PRESCRIBED) PetscFunctionReturn(0);
  PetscCall(DMGlobalToLocal(m->grid->dac, cell, INSERT_VALUES, m->lcell));
  PetscFunctionReturn(0);
}

/* The prescribed field at the faces; walls keep zero normal velocity unless open. */
static PetscErrorCode PrescribedVelocity(Momentum m)
{
  Grid          g = m->grid;
  FaceField   **u;
  DMDALocalInfo info;

  PetscFunctionBeginUser;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMDAVecGetArray(g->dau, m->U, &u));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      PetscReal yu = (j + 0.5) * g->dy, xv = (i + 0.5) * g->dx; /* U at (i dx, yu), V at (xv, j dy) */
      if (m->prescribed == PRESCRIBED_UNIFORM) {
        u[j][i].u = m->pu;
        u[j][i].v = m->pv;
      } else {
        u[j][i].u = -m->omega * (yu - m->pc[1]);
        u[j][i].v = m->omega * (xv - m->pc[0]);
      }
      if (j >= g->ny || (i == 0 && !g->side[SIDE_WEST]) || (i == g->nx && !g->side[SIDE_EAST])) u[j][i].u = 0.0;
      if (i >= g->nx || (j == 0 && !g->side[SIDE_SOUTH]) || (j == g->ny && !g->side[SIDE_NORTH])) u[j][i].v = 0.0;
      if (GridUFaceLand(g, i, j)) u[j][i].u = 0.0;
      if (GridVFaceLand(g, i, j)) u[j][i].v = 0.0;
    }
  PetscCall(DMDAVecRestoreArray(g->dau, m->U, &u));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumStep(Momentum m, PetscReal dt, PetscReal *dt_taken, PetscBool *ok)
{
  PetscReal           t0, bound = 0, drift[2];
  TSConvergedReason   reason;
  SNESConvergedReason sreason;
  SNES                snes;

  PetscFunctionBeginUser;
  if (m->type == MOMENTUM_PRESCRIBED) {
    PetscCall(PrescribedVelocity(m));
    *dt_taken = dt;
    *ok       = PETSC_TRUE;
    PetscFunctionReturn(0);
  }
  *ok             = PETSC_FALSE;
  m->speed_failed = PETSC_FALSE;
  PetscCall(TSGetTime(m->ts, &t0));
  PetscCall(TSGetSNES(m->ts, &snes));
  PetscCall(VecCopy(m->U, m->Uprev));
  PetscCall(MomentumForceScales(m, &m->force_drive, &m->force_terms, drift, &m->decay_rate));
  if (m->ringing_check) {
    PetscBool theta;
    PetscCall(PetscObjectTypeCompareAny((PetscObject)m->ts, &theta, TSTHETA, TSCN, ""));
    if (theta) { /* TSCN is TSTHETA's type with theta 1/2 and the end point */
      PetscReal th;
      PetscCall(TSThetaGetTheta(m->ts, &th));
      PetscCheck(th >= 1 || m->decay_rate * dt <= 1.0 / (1.0 - th), m->comm, PETSC_ERR_ARG_INCOMP,
                 "The theta method with theta = %g does not damp this scene's stiffest mode at t = %g s: it decays at %g 1/s "
                 "(water drag and viscosity over a face's mass), and at dt = %g s it would change sign every step (rate dt = %g, "
                 "more than "
                 "1/(1 - theta) = %g). Only theta = 1 (-ts_type beuler) is L-stable; theta < 1 rings on the VP equations "
                 "(docs/momentum.md). Use -ts_type beuler, a step of at most %g s, or -check_ringing false",
                 (double)th, (double)t0, (double)m->decay_rate, (double)dt, (double)(m->decay_rate * dt),
                 (double)(1.0 / (1.0 - th)), (double)(1.0 / ((1.0 - th) * m->decay_rate)));
    }
  }
  {
    PetscReal atol, rtol, stol;
    PetscInt  maxit, maxf;
    PetscCall(SNESGetTolerances(snes, &atol, &rtol, &stol, &maxit, &maxf));
    if (!m->atol_user) {
      atol = PetscMax(rtol * m->force_drive, MOMENTUM_ROUNDING * PETSC_MACHINE_EPSILON * m->force_terms);
      PetscCall(SNESSetTolerances(snes, atol, rtol, stol, maxit, maxf));
    }
    m->atol = atol;
  }
  if (m->speed_factor > 0) {
    /* Inertia and the stress the ice has built up may carry it as fast as any earlier forcing drove it, so the
     * reference is the largest free drift of the run so far: of the wind, current and tilt at every step, and of the
     * pressure of the initial ice, whose edges spread under it. Later pressure is not a reference: it is built by the
     * forcing and balances it, and a ringing step would pile up a false ridge whose pressure widened its own bound. */
    if (m->speed_last < 0) {
      PetscCall(MomentumFaceSpeedMax(m, m->U, &m->speed_start));
      m->speed_last  = m->speed_start;
      m->speed_drift = drift[1];
    }
    m->speed_drift = PetscMax(m->speed_drift, drift[0]);
    bound          = PetscMax(m->speed_factor * m->speed_drift, m->speed_start);
    if (PetscIsInfOrNanReal(bound)) bound = 0; /* no water drag: nothing bounds the drift, so nothing is checked */
  }
  m->speed_bound = bound;
  for (PetscInt attempt = 0; attempt <= m->retry_max; attempt++) {
    PetscBool more = (PetscBool)(attempt < m->retry_max);
    PetscCall(TSSetTimeStep(m->ts, dt));
    PetscCall(TSStep(m->ts));
    PetscCall(TSGetConvergedReason(m->ts, &reason));
    m->pc_dt = reason >= 0 ? dt : 0.0; /* after a failed solve the preconditioner is rebuilt */
    if (reason >= 0) {
      PetscReal t1, nrm, speed = 0;
      PetscCall(TSGetTime(m->ts, &t1));
      PetscCall(VecNorm(m->U, NORM_INFINITY, &nrm));
      PetscCheck(!PetscIsInfOrNanReal(nrm), m->comm, PETSC_ERR_FP, "The momentum solve at t = %g s gave a non-finite velocity",
                 (double)t0);
      if (bound > 0) PetscCall(MomentumFaceSpeedMax(m, m->U, &speed));
      if (speed <= bound * (1 + 1e-12)) {
        PetscReal *hist, fnorm;
        PetscInt   nh, its;
        *dt_taken     = t1 - t0;
        *ok           = PETSC_TRUE;
        m->speed_last = speed;
        /* the history's first entry is the step's initial residual; the last may be cut off, the
         * solver's own norm is not */
        PetscCall(SNESGetConvergenceHistory(snes, &hist, NULL, &nh));
        PetscCall(SNESGetFunctionNorm(snes, &fnorm));
        PetscCall(SNESGetIterationNumber(snes, &its));
        m->snes_its_step_max = PetscMax(m->snes_its_step_max, its);
        PetscCheck(m->its_max < 0 || its <= m->its_max, m->comm, PETSC_ERR_PLIB,
                   "The momentum solve of the step from t = %g s took %" PetscInt_FMT
                   " nonlinear iterations, more than -check_snes_its_max %" PetscInt_FMT,
                   (double)t0, its, m->its_max);
        PetscCall(SNESGetConvergedReason(snes, &sreason));
        /* a step solved below the absolute tolerance (ice at rest, or a residual already small against the force that
         * drives the ice) has reduced its own residual by less: counted apart, not taken for the worst reduction */
        if (sreason == SNES_CONVERGED_FNORM_ABS)
          m->snes_abs_stops++;
        else {
          if (nh > 0 && hist[0] > 0) m->rel_res_max = PetscMax(m->rel_res_max, fnorm / hist[0]);
          /* the step-length test (-snes_stol) may end a solve before -snes_rtol can: counted, so the summary says so */
          if (sreason != SNES_CONVERGED_FNORM_RELATIVE) m->snes_other_stops++;
        }
        PetscFunctionReturn(0);
      }
      /* a solved step faster than the forcing can drive the ice: a stiff mode rings (theta < 1 not damping it) or the
       * step is too long; cut it like a failed solve */
      m->speed_cuts++;
      m->pc_dt = 0.0;
      PetscCall(PetscPrintf(m->comm,
                            "  momentum step at t = %g s with dt = %g s: face speed %g m/s above the bound %g m/s "
                            "(-check_speed_factor %g times the free drift %g m/s, or the initial %g m/s)%s\n",
                            (double)t0, (double)dt, (double)speed, (double)bound, (double)m->speed_factor, (double)m->speed_drift,
                            (double)m->speed_start, more ? "; retrying with a smaller step" : ""));
      if (!more) m->speed_failed = PETSC_TRUE;
    } else {
      PetscCall(SNESGetConvergedReason(snes, &sreason));
      m->snes_failures++;
      PetscCall(PetscPrintf(m->comm, "  momentum solve failed at t = %g s with dt = %g s (%s)%s\n", (double)t0, (double)dt,
                            SNESConvergedReasons[sreason], more ? "; retrying with a smaller step" : ""));
    }
    PetscCall(VecCopy(m->Uprev, m->U));
    PetscCall(TSSetTime(m->ts, t0));
    PetscCall(TSSetConvergedReason(m->ts, TS_CONVERGED_ITERATING));
    dt *= m->retry_factor;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumDestroy(Momentum *momentum)
{
  Momentum m = *momentum;

  PetscFunctionBeginUser;
  if (!m) PetscFunctionReturn(0);
  PetscCall(TSDestroy(&m->ts));
  PetscCall(VecDestroy(&m->U));
  PetscCall(VecDestroy(&m->Uprev));
  PetscCall(VecDestroy(&m->lcell));
  PetscCall(VecDestroy(&m->lwater));
  PetscCall(VecDestroy(&m->lair));
  PetscCall(MMSDestroy(&m->mms));
  PetscCall(PetscFree(m->work));
  PetscCall(PetscFree(m->dzeta));
  PetscCall(PetscFree(m->slot));
  PetscCall(MatDestroy(&m->mf));
  PetscCall(PetscFree(m->dual));
  PetscCall(PetscFree(m));
  *momentum = NULL;
  PetscFunctionReturn(0);
}
