#include "momentum_impl.h"

const char *const MomentumTypes[]   = {"vp", "prescribed", "MomentumType", "MOMENTUM_", NULL};
const char *const MomentumSchemes[] = {"coupled", "split", "MomentumScheme", "SCHEME_", NULL};
const char *const BandSplits[]      = {"blocks", "rows", "BandSplit", "BAND_SPLIT_", NULL};
const char *const MGTransfers[]     = {"cgrid", "dmda", "MGTransfer", "MG_TRANSFER_", NULL};
const char *const MomentumSolvers[] = {"newton", "mevp", "aevp", "MomentumSolver", "SOLVER_", NULL};
const char *const MomentumGuesses[] = {"last", "extrapolate", "auto", "MomentumGuess", "GUESS_", NULL};
const char *const JacobianTypes[]   = {"jfnk", "picard", "newton", "colored", "primaldual", "JacobianType", "JACOBIAN_", NULL};
const char *const PrescribedTypes[] = {"uniform", "rotation", "PrescribedType", "PRESCRIBED_", NULL};

PetscErrorCode MomentumCreate(MPI_Comm comm, Momentum *momentum)
{
  Momentum m;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&m));
  m->comm               = comm;
  m->opt.mass_min       = 1.0;
  m->opt.retry_max      = 4;
  m->opt.retry_factor   = 0.5;
  m->opt.asm_overlap    = 4;  /* two reaches of the stencil (2 nodes): the default preconditioner's blocks (docs/stability.md) */
  m->scale.speed_start  = -1; /* not known before the first step */
  m->opt.its_max        = -1;
  m->expl.comp          = -1;
  m->opt.evp_n          = 500; /* CICE's and MITgcm's order (../shared/notes/solver-literature.md) */
  m->opt.evp_alpha      = 300;
  m->opt.evp_beta       = 300;
  m->opt.aevp_c         = 4.0; /* Kimmritz, Danilov and Losch 2016, as CICE and MITgcm use them */
  m->opt.aevp_ctilde    = 0.5;
  m->opt.aevp_alpha_min = 5.0;
  m->opt.guess          = GUESS_AUTO; /* docs/momentum.md, "The first iterate of a step" */
  m->opt.pc_carry       = PETSC_TRUE; /* docs/momentum.md, "Factors carried to the next step" */
  m->opt.pc_carry_cost  = -1;
  m->opt.jacobian       = JACOBIAN_PRIMALDUAL; /* the one default that completes the stiff cases (docs/stability.md) */
  PetscCall(PetscStrncpy(m->opt.mat_type, "auto", sizeof(m->opt.mat_type)));
  *momentum = m;
  PetscFunctionReturn(0);
}

/* -momentum_asm_band_edges, -momentum_asm_band_levels and -momentum_asm_band_split, in the momentum_ options block. */
static PetscErrorCode BandOptions(PetscOptionItems *PetscOptionsObject, Momentum m)
{
  PetscFunctionBeginUser;
  PetscInt  ne = MOMENTUM_BANDS_MAX - 1, nl = MOMENTUM_BANDS_MAX;
  PetscBool se, sl;
  PetscCall(PetscOptionsIntArray(
      "-asm_band_edges",
      "With -momentum_asm_band_levels: where bands of the grid meet (cell columns, counted from 0 at the west edge), "
      "increasing, each in (0, columns)",
      NULL, m->opt.asm_band_edge, &ne, &se));
  PetscCall(PetscOptionsIntArray(
      "-asm_band_levels",
      "With -momentum_asm_overlap and ILU blocks: the ILU fill level of each band (1), west to east (one more than "
      "-momentum_asm_band_edges), each in [0, 20], in place of "
      "-sub_pc_factor_levels. Each rank's part of a band is its own additive Schwarz block, grown by -momentum_asm_overlap: "
      "where the ice is weak its rows are nearly diagonal, and little fill does. The bands stay where they are for the run",
      NULL, m->opt.asm_band_level, &nl, &sl));
  PetscCheck(se == sl, m->comm, PETSC_ERR_ARG_WRONG,
             "Options -momentum_asm_band_edges and -momentum_asm_band_levels go together: %s given alone",
             se ? "-momentum_asm_band_edges" : "-momentum_asm_band_levels");
  if (se) {
    PetscCheck(nl == ne + 1, m->comm, PETSC_ERR_ARG_WRONG,
               "Option -momentum_asm_band_levels has %" PetscInt_FMT " values; it needs one more than the %" PetscInt_FMT
               " of -momentum_asm_band_edges",
               nl, ne);
    for (PetscInt k = 0; k < nl; k++)
      PetscCall(OptionsCheckInt(m->comm, "momentum_asm_band_levels", m->opt.asm_band_level[k], 0, 20));
    for (PetscInt k = 1; k < ne; k++)
      PetscCheck(m->opt.asm_band_edge[k] > m->opt.asm_band_edge[k - 1], m->comm, PETSC_ERR_ARG_OUTOFRANGE,
                 "Option -momentum_asm_band_edges must increase: %" PetscInt_FMT " follows %" PetscInt_FMT,
                 m->opt.asm_band_edge[k], m->opt.asm_band_edge[k - 1]);
    m->opt.asm_nbands = nl;
  }
  PetscCall(OptionsEnum(
      "-asm_band_split",
      "With -momentum_asm_band_levels: blocks (each rank's part of each band is its own additive Schwarz block, with "
      "PETSc's ILU) or rows (each rank has one block, factored by IcePIC's ILU with each node's fill level from its band: "
      "no copies of the blocks, no overlaps between the bands; needs -momentum_mat_type baij)",
      NULL, BandSplits, (PetscEnum)m->opt.asm_band_split, (PetscEnum *)&m->opt.asm_band_split, NULL));
  PetscFunctionReturn(0);
}

/* The momentum_ solver options against each other and against PETSc's. */
static PetscErrorCode SolverOptionsCheck(Momentum m)
{
  PetscFunctionBeginUser;
  PetscCall(OptionsCheckReal(m->comm, "momentum_pc_keep_rtol", "(dimensionless)", m->opt.pc_keep_rtol, 0.0, 1.0, RANGE_HI_OPEN));
  PetscCall(OptionsCheckInt(m->comm, "momentum_asm_overlap", m->opt.asm_overlap, -1, 1000));
  PetscCheck(!m->opt.asm_nbands || m->opt.asm_band_split == BAND_SPLIT_BLOCKS || MomentumStorageBlocked(m) ||
                 !strcmp(m->opt.mat_type, "auto"), /* the bands' additive Schwarz takes baij */
             m->comm, PETSC_ERR_ARG_INCOMP,
             "Option -momentum_asm_band_split rows needs -momentum_mat_type baij (2 x 2 blocks), not %s", m->opt.mat_type);
  PetscCheck(!m->opt.asm_nbands || m->opt.asm_overlap >= 0, m->comm, PETSC_ERR_ARG_INCOMP,
             "Option -momentum_asm_band_levels needs -momentum_asm_overlap >= 0 (the bands are its blocks), not %" PetscInt_FMT,
             m->opt.asm_overlap);
  PetscCheck(
      !m->opt.mf_kept || m->opt.pc_carry || m->opt.pc_keep_rtol > 0, m->comm, PETSC_ERR_ARG_INCOMP,
      "Option -momentum_mf_kept needs -momentum_pc_carry or -momentum_pc_keep_rtol: no iteration keeps the preconditioner");
  PetscCheck(!m->opt.mf_kept || m->opt.jacobian == JACOBIAN_NEWTON || m->opt.jacobian == JACOBIAN_PRIMALDUAL, m->comm,
             PETSC_ERR_ARG_INCOMP,
             "Option -momentum_mf_kept needs -momentum_jacobian newton or primaldual, not %s: the differences give Newton's "
             "direction",
             JacobianTypes[m->opt.jacobian]);
  PetscCheck(m->opt.pc_carry_cost == -1 || (m->opt.pc_carry_cost >= 0 && !PetscIsInfOrNanReal(m->opt.pc_carry_cost)), m->comm,
             PETSC_ERR_ARG_OUTOFRANGE,
             "Option -momentum_pc_carry_cost %g is out of range: a rebuild's cost in linear iterations, >= 0, or -1 to take it "
             "from PETSc's flop counts",
             (double)m->opt.pc_carry_cost);
  if (m->opt.pc_carry || m->opt.pc_keep_rtol > 0) {
    PetscBool lag;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-snes_lag_preconditioner", &lag));
    PetscCheck(!lag, m->comm, PETSC_ERR_ARG_INCOMP,
               "Options %s and -snes_lag_preconditioner both set when the preconditioner is rebuilt: give one",
               m->opt.pc_carry ? "-momentum_pc_carry" : "-momentum_pc_keep_rtol");
  }
  {
    static const char *const types[] = {"auto", MATAIJ, MATSEQAIJ, MATMPIAIJ, MATBAIJ, MATSEQBAIJ, MATMPIBAIJ};
    PetscBool                known   = PETSC_FALSE;
    for (size_t k = 0; k < sizeof(types) / sizeof(types[0]); k++)
      known = (PetscBool)(known || !strcmp(m->opt.mat_type, types[k]));
    PetscCheck(known, m->comm, PETSC_ERR_ARG_UNKNOWN_TYPE,
               "Option -momentum_mat_type: %s is not a storage the momentum assembly writes (auto, aij, seqaij, mpiaij, "
               "baij, seqbaij, mpibaij)",
               m->opt.mat_type);
  }
  PetscFunctionReturn(0);
}

/* Snow on the ice (-snow_thickness, -snow_density): its mass only. */
static PetscErrorCode SnowFromOptions(Momentum m)
{
  PetscFunctionBeginUser;
  PetscReal hs = 0.0, rho_s = 330.0;
  PetscOptionsBegin(m->comm, "snow_", "Snow on the ice: mass only (inertia, Coriolis, tilt), no strength", NULL);
  PetscCall(PetscOptionsReal("-thickness",
                             "Snow depth on the ice, uniform (m), in [0, 10]; 0: no snow; a snow field of -ice_init_file "
                             "(-ice_init_snow_var) replaces it",
                             NULL, hs, &hs, NULL));
  PetscCall(PetscOptionsReal("-density", "Snow density (kg/m^3), in (0, 1000]", NULL, rho_s, &rho_s, NULL));
  PetscOptionsEnd();
  PetscCall(OptionsCheckReal(m->comm, "snow_thickness", "m", hs, 0.0, 10.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(m->comm, "snow_density", "kg/m^3", rho_s, 0.0, 1000.0, RANGE_LO_OPEN));
  m->opt.snow_load    = rho_s * hs;
  m->opt.snow_density = rho_s;
  PetscFunctionReturn(0);
}

/* The integrators and nonlinear solvers PETSc 3.18 offers that cannot solve IcePIC's momentum equation, each with the
 * reason (measured on the basin, 1 and 2 ranks, 2026-12-24): refused at set-up, where they would otherwise fail with
 * PETSc's own message, crash, or take steps the PIC cycle cannot follow. The equation is one implicit residual
 * (TSSetIFunction: M du/dt - F(u) = 0), stiff in its drag and viscosity, on a DMDA. */
typedef struct {
  const char *type, *why;
} Refusal;
static const Refusal TSRefused[] = {
    {TSEULER, "an explicit integrator, and the momentum equation is an implicit residual too stiff (drag, viscosity) for an "
              "explicit step; IcePIC's explicit family is -momentum_solver mevp or aevp"},
    {TSRK, "an explicit integrator, and the momentum equation is an implicit residual too stiff (drag, viscosity) for an "
           "explicit step; IcePIC's explicit family is -momentum_solver mevp or aevp"},
    {TSSSP, "an explicit integrator, and the momentum equation is an implicit residual too stiff (drag, viscosity) for an "
            "explicit step; IcePIC's explicit family is -momentum_solver mevp or aevp"},
    {TSBASICSYMPLECTIC, "it needs the right-hand side split into position and momentum (TSRHSSplitSetIS), which a "
                        "first-order momentum equation does not have"},
    {TSMPRK, "it needs the right-hand side split into slow and fast parts (TSRHSSplitSetIS), which the momentum equation "
             "is not given as"},
    {TSALPHA2, "it integrates second-order equations (TSSetI2Function); the momentum equation is first order (it crashes "
               "on it)"},
    {TSDISCGRAD, "it needs an energy and its gradient (TSDiscGradSetFormulation), which the VP equations are not given as "
                 "(it crashes without them)"},
    {TSEIMEX, "an extrapolated IMEX method needs the non-stiff part as a right-hand side apart from the stiff one; with "
              "the whole equation implicit every solve fails"},
    {TSMIMEX, "an IMEX method needs the non-stiff part as a right-hand side apart from the stiff one (it crashes on the "
              "whole equation implicit)"},
    {TSGLEE, "PETSc 3.18's GL method with error estimation crashes on this equation's set-up"},
    {TSGLLE, "PETSc 3.18's GL method does not support this equation's set-up ('No support for this operation')"},
    {TSIRK, "PETSc 3.18's fully implicit Runge-Kutta method does not support this equation's set-up ('No support for this "
            "operation' on 1 rank, an MPI error on 2)"},
    {TSPSEUDO, "pseudo-transient continuation grows its own step toward a steady state (66 s after an asked 60 s), and the "
               "PIC cycle moves the ice by the step it asks"},
};
static const Refusal SNESRefused[] = {
    {SNESKSPTRANSPOSEONLY, "it solves the transposed linear system, not the momentum equation"},
    {SNESVINEWTONRSLS, "a variational-inequality solver needs bounds on the unknowns (SNESVISetVariableBounds), which the "
                       "velocities have none of (it crashes without them)"},
    {SNESSHELL, "it needs a solve routine set in code (SNESShellSetSolve)"},
    {SNESPATCH, "it works on the patches of a DMPlex mesh, and the velocities live on a DMDA"},
};

/* Refuses, at set-up, an integrator or a nonlinear solver that cannot run this equation, from its option before the
 * TS and SNES read them (some of these crash in their own set-up), and, after, a step adaptor that chooses the steps. */
static PetscErrorCode CheckSolverType(Momentum m, PetscObject obj, const char option[], const Refusal *refused, size_t n)
{
  const char *prefix;
  char        type[64];
  PetscBool   set, match;

  PetscFunctionBeginUser;
  PetscCall(PetscObjectGetOptionsPrefix(obj, &prefix));
  PetscCall(PetscOptionsGetString(NULL, prefix, option, type, sizeof(type), &set));
  for (size_t k = 0; set && k < n; k++) {
    PetscCall(PetscStrcmp(type, refused[k].type, &match));
    PetscCheck(!match, m->comm, PETSC_ERR_ARG_INCOMP, "Option %s %s cannot solve the momentum equation: %s. %s", option, type,
               refused[k].why,
               refused == TSRefused ? "Use -ts_type beuler (the default), theta, cn, alpha or bdf"
                                    : "Use -snes_type newtonls (the default), newtontr, qn, ngmres, anderson or fas");
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckSolverTypes(Momentum m, SNES snes)
{
  PetscBool match;

  PetscFunctionBeginUser;
  PetscCall(CheckSolverType(m, (PetscObject)m->ts, "-ts_type", TSRefused, sizeof(TSRefused) / sizeof(TSRefused[0])));
  PetscCall(CheckSolverType(m, (PetscObject)snes, "-snes_type", SNESRefused, sizeof(SNESRefused) / sizeof(SNESRefused[0])));
  {
    const char *prefix;
    char        type[64];
    PetscBool   set, given;
    PetscCall(SNESGetOptionsPrefix(snes, &prefix));
    PetscCall(PetscOptionsGetString(NULL, prefix, "-snes_type", type, sizeof(type), &set));
    PetscCall(PetscStrcmp(type, SNESCOMPOSITE, &match));
    PetscCall(PetscOptionsHasName(NULL, prefix, "-snes_composite_sneses", &given));
    PetscCheck(!set || !match || given, m->comm, PETSC_ERR_ARG_INCOMP,
               "Option -snes_type composite needs its solvers, -snes_composite_sneses (for example newtonls,ngs)");
  }
  PetscFunctionReturn(0);
}

/* After TSSetFromOptions(): the step adaptor must leave the step to the run. */
static PetscErrorCode CheckStepAdaptor(Momentum m)
{
  TSType      ts_type;
  TSAdapt     adapt;
  TSAdaptType atype;
  PetscBool   match;

  PetscFunctionBeginUser;
  PetscCall(TSGetType(m->ts, &ts_type));
  PetscCall(TSGetAdapt(m->ts, &adapt));
  PetscCall(TSAdaptGetType(adapt, &atype));
  PetscCall(PetscStrcmp(atype, TSADAPTNONE, &match));
  PetscCheck(match, m->comm, PETSC_ERR_ARG_INCOMP,
             "Option -ts_type %s steps with -ts_adapt_type %s, which chooses its own steps, and the PIC cycle moves and "
             "deposits the ice by the step it asks (-ts_dt): give -ts_type %s with -ts_adapt_type none",
             ts_type, atype, ts_type);
  PetscFunctionReturn(0);
}

/* The prescribed velocity (-momentum_type prescribed) and, with no TS, the time options under the TS's names. */
static PetscErrorCode PrescribedFromOptions(Momentum m)
{
  PetscInt  nc = 2;
  PetscBool set;

  PetscFunctionBeginUser;
  PetscOptionsBegin(m->comm, "prescribed_", "Prescribed velocity (with -momentum_type prescribed; no momentum solve)", NULL);
  PetscCall(OptionsEnum(
      "-velocity", "The field: uniform (-prescribed_u, -prescribed_v) or rotation (-prescribed_omega about -prescribed_center)",
      NULL, PrescribedTypes, (PetscEnum)m->opt.prescribed, (PetscEnum *)&m->opt.prescribed, NULL));
  PetscCall(PetscOptionsReal("-u", "Uniform x-velocity (m/s), in [-100, 100]", NULL, m->opt.pu, &m->opt.pu, NULL));
  PetscCall(PetscOptionsReal("-v", "Uniform y-velocity (m/s), in [-100, 100]", NULL, m->opt.pv, &m->opt.pv, NULL));
  PetscCall(PetscOptionsReal("-omega", "Rotation rate, counter-clockwise (rad/s), in [-1, 1]", NULL, m->opt.omega, &m->opt.omega,
                             NULL));
  PetscCall(PetscOptionsRealArray("-center", "Centre of the rotation x,y (m)", NULL, m->opt.rot_center, &nc, &set));
  PetscOptionsEnd();
  PetscCheck(!set || nc == 2, m->comm, PETSC_ERR_ARG_SIZ, "Option -prescribed_center needs 2 values x,y (m); got %" PetscInt_FMT,
             nc);
  PetscCall(OptionsCheckReal(m->comm, "prescribed_u", "m/s", m->opt.pu, -100, 100, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(m->comm, "prescribed_v", "m/s", m->opt.pv, -100, 100, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(m->comm, "prescribed_omega", "rad/s", m->opt.omega, -1, 1, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(m->comm, "prescribed_center", "m", m->opt.rot_center[0], -1e8, 1e8, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(m->comm, "prescribed_center", "m", m->opt.rot_center[1], -1e8, 1e8, RANGE_CLOSED));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetFromOptions(Momentum m)
{
  MMSType   mms_type  = MMS_NONE;
  PetscReal mms_speed = 0.1;

  PetscFunctionBeginUser;
  PetscOptionsBegin(m->comm, "momentum_",
                    "Momentum: the implicit VP solve (TS, SNES and KSP take their own -ts_, -snes_, -ksp_, -pc_ options)", NULL);
  PetscCall(
      PetscOptionsReal("-u0", "Initial x-velocity of the ice, uniform (m/s), in [-100, 100]", NULL, m->opt.u0, &m->opt.u0, NULL));
  PetscCall(
      PetscOptionsReal("-v0", "Initial y-velocity of the ice, uniform (m/s), in [-100, 100]", NULL, m->opt.v0, &m->opt.v0, NULL));
  PetscCall(OptionsBool("-advection", "Keep the momentum advection terms U dU/dx + V dU/dy of Eq. 10 (centred)", NULL,
                        m->opt.advection, &m->opt.advection, NULL));
  PetscCall(OptionsEnum("-mms",
                        "Manufactured solution for verification: none, viscous or plastic (with -transport none; solved steady)",
                        NULL, MMSTypes, (PetscEnum)mms_type, (PetscEnum *)&mms_type, NULL));
  PetscCall(PetscOptionsReal("-mms_speed", "Velocity scale of the manufactured solution (m/s), in (0, 10]", NULL, mms_speed,
                             &mms_speed, NULL));
  PetscCall(OptionsEnum("-solver",
                        "The momentum step: newton (the implicit solve by SNES, -momentum_jacobian), mevp (the modified "
                        "elastic-viscous-plastic iteration of Kimmritz et al. 2015: -momentum_evp_subcycles relaxations of "
                        "the stress and the velocity toward the same implicit step, not iterated to a tolerance) or aevp "
                        "(the same with alpha = beta set in each cell from its stability bound, Kimmritz et al. 2016)",
                        NULL, MomentumSolvers, (PetscEnum)m->opt.solver, (PetscEnum *)&m->opt.solver, NULL));
  PetscCall(PetscOptionsInt("-evp_subcycles", "With -momentum_solver mevp: subcycles a step (1), in [1, 1e6]", NULL, m->opt.evp_n,
                            &m->opt.evp_n, NULL));
  PetscCall(PetscOptionsReal("-evp_alpha",
                             "With -momentum_solver mevp: the stress's relaxation alpha (1), in (1, 1e8]; stable for alpha "
                             "beta above about zeta dt / (M dx^2) pi^2",
                             NULL, m->opt.evp_alpha, &m->opt.evp_alpha, NULL));
  PetscCall(PetscOptionsReal("-evp_beta", "With -momentum_solver mevp: the velocity's relaxation beta (1), in (1, 1e8]", NULL,
                             m->opt.evp_beta, &m->opt.evp_beta, NULL));
  PetscCall(PetscOptionsReal("-aevp_c",
                             "With -momentum_solver aevp: c of alpha = beta = max(ctilde pi sqrt(c zeta h dt / (A M)), "
                             "alpha_min) in each cell, A its area and M its mass per area (1), in (0, 1e3]",
                             NULL, m->opt.aevp_c, &m->opt.aevp_c, NULL));
  PetscCall(PetscOptionsReal("-aevp_ctilde", "With -momentum_solver aevp: ctilde of the local alpha (1), in (0, 1e3]", NULL,
                             m->opt.aevp_ctilde, &m->opt.aevp_ctilde, NULL));
  PetscCall(PetscOptionsReal("-aevp_alpha_min", "With -momentum_solver aevp: the least alpha = beta of a cell (1), in (1, 1e8]",
                             NULL, m->opt.aevp_alpha_min, &m->opt.aevp_alpha_min, NULL));
  PetscCall(OptionsEnum(
      "-jacobian",
      "The nonlinear solve: jfnk (Newton-Krylov with the true Jacobian's action, preconditioned by the Picard matrix), "
      "picard (the hand-written Picard matrix: viscosities and drag frozen), newton (the hand-written Newton Jacobian), "
      "colored (Newton with a Jacobian by coloured finite differences) or primaldual (Newton's matrix with the plastic "
      "flow direction carried as a dual variable that takes its own linearised step, as in the primal-dual Newton method "
      "of Shih et al. 2023; full steps unless -snes_linesearch_type says otherwise)",
      NULL, JacobianTypes, (PetscEnum)m->opt.jacobian, (PetscEnum *)&m->opt.jacobian, NULL));
  PetscCall(OptionsEnum(
      "-initial_guess",
      "The first iterate of each step's nonlinear solve: last (the last step's velocity), extrapolate (the velocity "
      "carried on at the last step's rate of change, U + dt (U - U_last) / dt_last) or auto (the default: the "
      "extrapolation where its residual is at most half the last velocity's, one more residual a step). The step is "
      "solved to the same tolerance from either; a step "
      "that follows a failed solve, a restart without the last step, or a split half step starts from the last velocity",
      NULL, MomentumGuesses, (PetscEnum)m->opt.guess, (PetscEnum *)&m->opt.guess, NULL));
  PetscCall(OptionsEnum(
      "-scheme",
      "coupled: solve (U, V) together in one implicit step; split: the paper's two half steps of dt/2 (Wang et al. 2005, "
      "Sec. 3.2), U implicit with V explicit (forward Euler), a particle update, then V implicit with U explicit and a "
      "particle update. Both halves use the one residual: the explicit component's rows take its forces at the half's "
      "start. The explicit half is stable only for steps under the viscous limit (about M dx^2 / (zeta h)); the speed "
      "check cuts longer ones",
      NULL, MomentumSchemes, (PetscEnum)m->opt.scheme, (PetscEnum *)&m->opt.scheme, NULL));
  PetscCall(OptionsEnum("-type",
                        "vp: solve the viscous-plastic momentum equation; prescribed: a velocity field given by -prescribed_*",
                        NULL, MomentumTypes, (PetscEnum)m->opt.type, (PetscEnum *)&m->opt.type, NULL));
  PetscCall(PetscOptionsReal(
      "-mass_min",
      "Minimum ice mass per area at a face (kg/m^2), in (0, 1e4]; below it the face is free drift of this mass (open water)",
      NULL, m->opt.mass_min, &m->opt.mass_min, NULL));
  PetscCall(PetscOptionsInt("-retry_max", "Retries of a step whose nonlinear solve failed (1), in [0, 30]", NULL,
                            m->opt.retry_max, &m->opt.retry_max, NULL));
  PetscCall(OptionsBool("-accept_other_tests",
                        "Keep a step that the SNES ended on another test than the residual's (-snes_stol, newtontr's "
                        "trust region, ksponly) even when its residual is above -snes_rtol and the absolute tolerance; "
                        "by default such a step is a failed solve",
                        NULL, m->opt.accept_other, &m->opt.accept_other, NULL));
  PetscCall(PetscOptionsReal("-retry_factor", "Time-step factor of each retry (1), in (0, 1)", NULL, m->opt.retry_factor,
                             &m->opt.retry_factor, NULL));
  {
    PetscBool set, lag;
    PetscCall(OptionsBool("-pc_carry",
                          "Keep the preconditioner of a step's last Newton iteration for the next step's first one (whose "
                          "matrix is at nearly the same velocity) while the linear iterations the kept factors cost beyond "
                          "those of their own first solve stay below a rebuild's cost (-momentum_pc_carry_cost); on by "
                          "default, off where -snes_lag_preconditioner is given",
                          NULL, m->opt.pc_carry, &m->opt.pc_carry, &set));
    PetscCall(PetscOptionsHasName(NULL, NULL, "-snes_lag_preconditioner", &lag));
    if (lag && !set) m->opt.pc_carry = PETSC_FALSE; /* the user's own lag rules the factors */
  }
  PetscCall(PetscOptionsReal("-pc_carry_cost",
                             "With -momentum_pc_carry: a rebuild of the preconditioner counted in linear iterations (>= 0); "
                             "-1: its set-up's flops over the flops of a kept solve's iteration, as PETSc counts them",
                             NULL, m->opt.pc_carry_cost, &m->opt.pc_carry_cost, NULL));
  PetscCall(PetscOptionsReal(
      "-pc_keep_rtol",
      "Keep the preconditioner for a Newton iteration whose residual is already below this fraction of the step's initial "
      "residual (1), in [0, 1); 0: rebuild it at every iteration. Near convergence the matrix changes little. Not with "
      "-snes_lag_preconditioner",
      NULL, m->opt.pc_keep_rtol, &m->opt.pc_keep_rtol, NULL));
  PetscCall(OptionsBool("-mf_kept",
                        "Newton iterations that keep the preconditioner (-momentum_pc_carry, -momentum_pc_keep_rtol) take "
                        "the matrix's action from differences of the residual instead of assembling it (with newton or "
                        "primaldual: the primal-dual matrix is Newton's at a step's first iteration)",
                        NULL, m->opt.mf_kept, &m->opt.mf_kept, NULL));
  PetscCall(PetscOptionsInt(
      "-asm_overlap",
      "With -pc_type asm (the default): each rank's block is its own nodes and this many more on every side (nodes), listed "
      "row by row across the grid, so that its ILU sees a banded matrix, in [0, 1000]; -1: PETSc's blocks (-pc_asm_overlap, "
      "also taken when one of PETSc's ASM options is given). On one rank the one block (without -momentum_asm_band_levels) "
      "is the whole matrix, factored in place as block Jacobi's",
      NULL, m->opt.asm_overlap, &m->opt.asm_overlap, &m->opt.asm_overlap_set));
  PetscCall(BandOptions(PetscOptionsObject, m));
  PetscCall(OptionsEnum("-mg_transfer",
                        "With -pc_type mg: the transfers between levels, cgrid (IcePIC's, of the staggered faces, "
                        "with the land mask and open sides on every level) or dmda (PETSc's DMDA interpolation, the "
                        "nodes' Q1, blind to the staggering and the mask)",
                        NULL, MGTransfers, (PetscEnum)m->opt.mg_transfer, (PetscEnum *)&m->opt.mg_transfer,
                        &m->opt.mg_transfer_set));
  PetscCall(PetscOptionsString("-mat_type",
                               "Storage of the momentum matrix: auto (baij under ILU, block Jacobi or additive Schwarz, whose "
                               "incomplete factors it makes stronger and faster; aij under any other preconditioner), aij "
                               "(points; seqaij, mpiaij), or baij (2 x 2 blocks, the u and v of a node; seqbaij, mpibaij): the "
                               "types the assembly writes",
                               "MatSetType", m->opt.mat_type, m->opt.mat_type, sizeof(m->opt.mat_type), NULL));
  PetscOptionsEnd();
  PetscCall(SolverOptionsCheck(m));
  if (m->opt.type == MOMENTUM_VP) PetscCall(SnowFromOptions(m));
  {
    PetscBool help; /* -help lists the prescribed velocity's options whatever the type */
    PetscCall(PetscOptionsHasHelp(NULL, &help));
    if (m->opt.type == MOMENTUM_PRESCRIBED || help) PetscCall(PrescribedFromOptions(m));
  }
  PetscCall(OptionsCheckReal(m->comm, "momentum_u0", "m/s", m->opt.u0, -100, 100, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(m->comm, "momentum_mms_speed", "m/s", mms_speed, 0.0, 10.0, RANGE_LO_OPEN));
  if (mms_type != MMS_NONE) { /* a manufactured solution only when asked for: a NULL handle otherwise */
    PetscCall(PetscNew(&m->mms));
    m->mms->type = mms_type;
    m->mms->U0   = mms_speed;
    m->mms->h0   = 0.5;
  }
  PetscCheck(m->opt.scheme == SCHEME_COUPLED || (m->opt.type == MOMENTUM_VP && !m->mms), m->comm, PETSC_ERR_ARG_INCOMP,
             "Option -momentum_scheme split needs -momentum_type vp and no -momentum_mms: it splits the momentum solve");
  PetscCall(OptionsCheckInt(m->comm, "momentum_evp_subcycles", m->opt.evp_n, 1, 1000000));
  PetscCall(OptionsCheckReal(m->comm, "momentum_evp_alpha", "(dimensionless)", m->opt.evp_alpha, 1.0, 1e8, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(m->comm, "momentum_evp_beta", "(dimensionless)", m->opt.evp_beta, 1.0, 1e8, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(m->comm, "momentum_aevp_c", "(dimensionless)", m->opt.aevp_c, 0.0, 1e3, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(m->comm, "momentum_aevp_ctilde", "(dimensionless)", m->opt.aevp_ctilde, 0.0, 1e3, RANGE_LO_OPEN));
  PetscCall(
      OptionsCheckReal(m->comm, "momentum_aevp_alpha_min", "(dimensionless)", m->opt.aevp_alpha_min, 1.0, 1e8, RANGE_LO_OPEN));
  PetscCheck(!MomentumIsEVP(m) || (m->opt.type == MOMENTUM_VP && m->opt.scheme == SCHEME_COUPLED && !m->mms), m->comm,
             PETSC_ERR_ARG_INCOMP,
             "Option -momentum_solver %s needs -momentum_type vp, -momentum_scheme coupled and no -momentum_mms",
             MomentumSolvers[m->opt.solver]);
  PetscCall(OptionsCheckReal(m->comm, "momentum_v0", "m/s", m->opt.v0, -100, 100, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(m->comm, "momentum_mass_min", "kg/m^2", m->opt.mass_min, 0.0, 1e4, RANGE_LO_OPEN));
  PetscCall(OptionsCheckInt(m->comm, "momentum_retry_max", m->opt.retry_max, 0, 30));
  PetscCall(OptionsCheckReal(m->comm, "momentum_retry_factor", "(dimensionless)", m->opt.retry_factor, 0.0, 1.0, RANGE_OPEN));
  PetscFunctionReturn(0);
}

/* -momentum_u0, -momentum_v0: a uniform start, with no flow through the shut faces (walls, coasts). */
static PetscErrorCode InitialVelocity(Momentum m)
{
  Grid g = m->grid;

  PetscFunctionBeginUser;
  FaceField   **u;
  DMDALocalInfo vi;
  PetscCall(DMDAGetLocalInfo(g->dau, &vi));
  PetscCall(DMDAVecGetArray(g->dau, m->U, &u));
  for (PetscInt j = vi.ys; j < vi.ys + vi.ym; j++)
    for (PetscInt i = vi.xs; i < vi.xs + vi.xm; i++) {
      u[j][i].u = FaceKindOf(g, i, j, 0) == FACE_SHUT ? 0.0 : m->opt.u0;
      u[j][i].v = FaceKindOf(g, i, j, 1) == FACE_SHUT ? 0.0 : m->opt.v0;
    }
  PetscCall(DMDAVecRestoreArray(g->dau, m->U, &u));
  PetscFunctionReturn(0);
}

/* The momentum matrix in the storage -momentum_mat_type resolves to, and the operator of the linear solves: the
 * matrix, or with -momentum_mf_kept a shell that differences the residual in the iterations that keep the factors. */
static PetscErrorCode SolverMatrices(Momentum m, SNES snes)
{
  PetscFunctionBeginUser;
  if (!strcmp(m->opt.mat_type, "auto")) { /* 2 x 2 blocks where the preconditioner is an incomplete factorisation */
    KSP       ksp;
    PC        pc;
    PetscBool blocks;
    PetscCall(SNESGetKSP(snes, &ksp));
    PetscCall(KSPGetPC(ksp, &pc));
    PetscCall(PetscObjectTypeCompareAny((PetscObject)pc, &blocks, PCILU, PCBJACOBI, PCASM, ""));
    PetscCall(PetscStrncpy(m->opt.mat_type, blocks ? MATBAIJ : MATAIJ, sizeof(m->opt.mat_type)));
  }
  {
    KSP       ksp;
    PC        pc;
    PetscBool gamg;
    PetscCall(SNESGetKSP(snes, &ksp));
    PetscCall(KSPGetPC(ksp, &pc));
    PetscCall(PetscObjectTypeCompare((PetscObject)pc, PCGAMG, &gamg));
    /* PETSc 3.18's GAMG builds its graph from AIJ only ("No method creategraph for mpibaij") */
    PetscCheck(!gamg || !MomentumStorageBlocked(m), m->comm, PETSC_ERR_ARG_INCOMP,
               "Option -pc_type gamg needs the momentum matrix in points: give -momentum_mat_type aij (or auto), not %s",
               m->opt.mat_type);
  }
  if (m->opt.jacobian != JACOBIAN_COLORED) { /* colouring needs the DMDA's own matrix */
    Mat J;
    PetscCall(MomentumCreateMatrix(m, &J));
    if (m->opt.mf_kept) { /* the linear solves' operator: the matrix, or in iterations that keep the factors the differences */
      Mat      A;
      PetscInt n, N;
      PetscCall(MatCreateSNESMF(snes, &m->pcs.mf));
      PetscCall(MatSetFromOptions(m->pcs.mf));
      PetscCall(MatGetLocalSize(J, &n, NULL));
      PetscCall(MatGetSize(J, &N, NULL));
      PetscCall(MatCreateShell(m->comm, n, n, N, N, m, &A));
      PetscCall(MatShellSetOperation(A, MATOP_MULT, (void (*)(void))MomentumOperatorMult));
      m->pcs.P = J;
      PetscCall(TSSetIJacobian(m->ts, A, J, NULL, NULL));
      PetscCall(MatDestroy(&A));
    } else
      PetscCall(TSSetIJacobian(m->ts, J, J, NULL, NULL));
    PetscCall(MatDestroy(&J));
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
  PetscCall(ForcingGetTerms(fo, &m->fterms));
  PetscCall(DMCreateGlobalVector(g->dau, &m->U));
  PetscCall(PetscObjectSetName((PetscObject)m->U, "velocity"));
  if (m->opt.u0 != 0.0 || m->opt.v0 != 0.0) PetscCall(InitialVelocity(m));
  PetscCall(VecDuplicate(m->U, &m->Uprev));
  if (m->opt.type == MOMENTUM_PRESCRIBED) PetscFunctionReturn(0); /* no residual, no TS */
  PetscCall(DMCreateLocalVector(g->dac, &m->lcell));
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  /* cells [xs-1, xs+xm+1) and corners [xs, xs+xm+1) of the patch, in both directions */
  m->patch.wxs = info.xs - 1;
  m->patch.wys = info.ys - 1;
  m->patch.wxm = info.xm + 3;
  m->patch.wym = info.ym + 3;
  m->patch.gxs = info.gxs;
  m->patch.gys = info.gys;
  m->patch.gxm = info.gxm;
  PetscCall(PetscMalloc1(WORK_SLOTS * m->patch.wxm * m->patch.wym, &m->patch.work)); /* MomentumWork()'s slots */
  PetscCall(PetscMalloc1(m->patch.wxm * m->patch.wym, &m->patch.plain));
  for (PetscInt j = m->patch.wys; j < m->patch.wys + m->patch.wym; j++)
    for (PetscInt i = m->patch.wxs; i < m->patch.wxs + m->patch.wxm; i++) {
      PetscBool plain = (PetscBool)(i > 0 && i < g->nx && j > 0 && j < g->ny);
      /* CornerJumpOf()'s last case, +1 at k and -1 at k - 1, is its only one of two terms */
      for (PetscInt comp = 0; comp < 2 && plain; comp++) plain = (PetscBool)(CornerJumpOf(g, i, j, comp).n == 2);
      m->patch.plain[WIDX(m, i, j)] = (unsigned char)plain;
    }

  PetscCheck(m->ts, m->comm, PETSC_ERR_ORDER, "MomentumSetClock() must give the run clock's TS before MomentumSetUp()");
  if (m->opt.scheme == SCHEME_SPLIT) { /* only a split run keeps the explicit forces */
    PetscCall(VecDuplicate(m->U, &m->expl.F0));
    PetscCall(VecDuplicate(m->U, &m->expl.zero));
    PetscCall(VecZeroEntries(m->expl.zero)); /* read only, as the rate of TSComputeIFunction() */
  }
  PetscCall(DMDATSSetIFunctionLocal(g->dau, INSERT_VALUES, (DMDATSIFunctionLocal)MomentumFormIFunctionLocal, m));
  /* without a hand-written Jacobian, PETSc colours the DMDA stencil and differences the residual:
   * the exact (Newton) Jacobian, at one residual per colour */
  if (m->opt.jacobian != JACOBIAN_COLORED)
    PetscCall(DMDATSSetIJacobianLocal(g->dau, (DMDATSIJacobianLocal)MomentumFormIJacobianLocal, m));
  /* a failed solve is ours to retry; the TS must report it, not error out */
  PetscCall(TSSetMaxSNESFailures(m->ts, 1));
  PetscCall(TSSetErrorIfStepFails(m->ts, PETSC_FALSE));
  PetscCall(TSGetSNES(m->ts, &snes));
  PetscCall(SNESSetTolerances(snes, 1e-50, 1e-8, 1e-12, 50, 10000));
  /* JFNK: Newton on the true Jacobian's action (finite differences of the residual along the Krylov
   * vectors), preconditioned by the Picard matrix; -snes_mf_operator does the same from the command line */
  if (m->opt.jacobian == JACOBIAN_JFNK) PetscCall(SNESSetUseMatrixFree(snes, PETSC_TRUE, PETSC_FALSE));
  /* kept per solve, so that each step's residual reduction can be reported */
  PetscCall(SNESSetConvergenceHistory(snes, NULL, NULL, PETSC_DECIDE, PETSC_TRUE));
  if (m->opt.jacobian ==
      JACOBIAN_PRIMALDUAL) { /* the dual variable keeps full steps bounded; backtracking on |F| only slows it */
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
  PetscCall(CheckSolverTypes(m, snes));
  PetscCall(TSSetFromOptions(m->ts));
  PetscCall(CheckStepAdaptor(m));
  {
    const char *prefix;
    PetscCall(SNESGetOptionsPrefix(snes, &prefix));
    PetscCall(PetscOptionsHasName(NULL, prefix, "-snes_atol", &m->opt.atol_user));
  }
  if (m->opt.jacobian == JACOBIAN_PRIMALDUAL && !MomentumIsEVP(m)) {
    SNESLineSearch ls;
    PetscCall(PetscCalloc1(6 * m->patch.wxm * m->patch.wym, &m->patch.dual));
    PetscCall(SNESGetLineSearch(snes, &ls));
    PetscCall(SNESLineSearchSetPostCheck(ls, MomentumDualUpdate, m));
  }
  PetscCall(TSSetApplicationContext(m->ts, m));
  PetscCall(TSSetPreStage(m->ts, MomentumPreStage));
  PetscCall(TSSetPostStage(m->ts, MomentumPostStage));
  PetscCall(TSSetSolution(m->ts, m->U));
  if (MomentumIsEVP(m)) { /* the subcycles take the residual alone: no matrix, no linear solver (its options were read) */
    PetscCall(MomentumEVPSetUp(m));
    PetscFunctionReturn(0);
  }
  PetscCall(SolverMatrices(m, snes));
  {
    KSP ksp;
    PetscCall(SNESGetKSP(snes, &ksp));
    PetscCall(MomentumASMSubdomains(m, ksp));
    PetscCall(MomentumILUDefaults(m, ksp));
    PetscCall(MomentumMGSetUp(m, ksp));
    PetscCall(MomentumHelpBlocks(m, ksp));
  }
  PetscCall(MomentumIterationStartSetUp(m, snes)); /* inner solvers counted; factors kept at a step's first iteration */
  PetscCall(SNESSetComputeInitialGuess(snes, MomentumInitialGuess, m));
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

PetscErrorCode MomentumSetTilt(Momentum m, Vec T)
{
  PetscFunctionBeginUser;
  if (!m->ltilt) PetscCall(DMCreateLocalVector(m->grid->dau, &m->ltilt));
  PetscCall(DMGlobalToLocal(m->grid->dau, T, INSERT_VALUES, m->ltilt));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetCellFields(Momentum m, Vec cell)
{
  PetscFunctionBeginUser;
  if (m->opt.type == MOMENTUM_PRESCRIBED) PetscFunctionReturn(0);
  PetscCall(DMGlobalToLocal(m->grid->dac, cell, INSERT_VALUES, m->lcell));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetSnow(Momentum m, Vec snow)
{
  DM das;

  PetscFunctionBeginUser;
  if (m->opt.type == MOMENTUM_PRESCRIBED) PetscFunctionReturn(0);
  PetscCall(VecGetDM(snow, &das));
  if (!m->lsnow) PetscCall(DMCreateLocalVector(das, &m->lsnow));
  if (m->snow) PetscCall(DMDAVecRestoreArrayRead(das, m->lsnow, &m->snow));
  PetscCall(DMGlobalToLocal(das, snow, INSERT_VALUES, m->lsnow));
  PetscCall(DMDAVecGetArrayRead(das, m->lsnow, &m->snow));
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
  PetscCall(VecDestroy(&m->guess.last));
  PetscCall(VecDestroy(&m->guess.work));
  PetscCall(VecDestroy(&m->guess.work_ext));
  PetscCall(VecDestroy(&m->stage.first));
  PetscCall(VecDestroy(&m->expl.F0));
  PetscCall(VecDestroy(&m->expl.zero));
  PetscCall(VecDestroy(&m->lcell));
  if (m->snow) {
    DM das;
    PetscCall(VecGetDM(m->lsnow, &das));
    PetscCall(DMDAVecRestoreArrayRead(das, m->lsnow, &m->snow));
  }
  PetscCall(VecDestroy(&m->lsnow));
  PetscCall(VecDestroy(&m->lwater));
  PetscCall(VecDestroy(&m->lair));
  PetscCall(VecDestroy(&m->ltilt));
  if (m->mms) PetscCall(MMSDestroy(m->mms));
  PetscCall(PetscFree(m->mms));
  PetscCall(MomentumEVPDestroy(m));
  PetscCall(PetscFree(m->patch.work));
  PetscCall(PetscFree(m->patch.plain));
  PetscCall(PetscFree(m->patch.dzeta));
  PetscCall(PetscFree(m->patch.slot));
  PetscCall(MatDestroy(&m->pcs.mf));
  PetscCall(PetscFree(m->patch.dual));
  PetscCall(PetscFree(m));
  *momentum = NULL;
  PetscFunctionReturn(0);
}
