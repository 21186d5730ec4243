/* The momentum module's private header: what its files share (src/momentum/). */
#ifndef ICEPIC_MOMENTUM_IMPL_H
#define ICEPIC_MOMENTUM_IMPL_H

#include "../momentum.h"
#include "../options.h"
#include "../log.h"
#include "../bandilu.h"
#include <stdint.h>

struct _n_Momentum {
  MPI_Comm            comm;
  Grid                grid;
  Rheology           *rheo;
  Forcing             forcing;
  const ForcingTerms *fterms;   /* the forcing's live terms (ForcingGetTerms()) */
  TS                  ts;       /* the driver's (MomentumSetClock()), only for MOMENTUM_VP; a reference held */
  Vec                 U, Uprev; /* face velocities (global vectors of grid->dau) */
  Vec                 lcell;    /* ghosted cell fields the residual reads: M, h_i, N, P */
  Vec                 lsnow;    /* ghosted snow volume per area of cell (m) the particles carry; NULL without a snow field */
  const PetscScalar **snow;     /* its array, held from MomentumSetSnow() to the next or to the end (FaceMass()) */
  Vec                 lwater;   /* ghosted water velocity at the faces (tide model or field); NULL: the uniform current */
  Vec                 lair;     /* ghosted wind at the faces (a prescribed field); NULL: the uniform wind */
  Vec                 ltilt;    /* ghosted tilt force per mass -g grad(xi_w) at the faces (a sea-surface height field) */
  MMS                *mms;      /* manufactured solution: source and exact velocity; NULL without -momentum_mms */
  struct {                      /* the options (-momentum_..., the TS times, and the checks and snow the PIC cycle hands over) */
    MomentumType   type;
    MomentumScheme scheme;        /* -momentum_scheme */
    char           mat_type[64];  /* -momentum_mat_type: storage of the momentum matrix */
    PetscBool      pc_carry;      /* -momentum_pc_carry: a step's first Newton iteration keeps the last preconditioner */
    PetscReal      pc_carry_cost; /* -momentum_pc_carry_cost: a rebuild's cost in linear iterations (-1: from the flop counts) */
    PetscReal  pc_keep_rtol; /* -momentum_pc_keep_rtol: Newton iterations below this relative residual keep the preconditioner */
    PetscBool  mf_kept;      /* -momentum_mf_kept: iterations that keep the preconditioner difference the residual, no assembly */
    PetscInt   asm_overlap;  /* -momentum_asm_overlap: nodes of overlap of each rank's ASM block, in grid order (-1: PETSc's) */
    PetscBool  asm_overlap_set; /* given by the user (else the default's, dropped for another preconditioner) */
    MGTransfer mg_transfer;     /* -momentum_mg_transfer: the transfers between multigrid levels (mg.c) */
    PetscBool  mg_transfer_set;
    PetscInt   asm_nbands; /* -momentum_asm_band_levels: bands of cell columns with their own ILU fill (0: none) */
    PetscInt   asm_band_edge[MOMENTUM_BANDS_MAX - 1], asm_band_level[MOMENTUM_BANDS_MAX];
    BandSplit  asm_band_split; /* -momentum_asm_band_split: a block a band, or one block with a level a row */
    MomentumSolver solver;     /* -momentum_solver */
    PetscInt       evp_n;      /* -momentum_evp_subcycles */
    PetscReal      evp_alpha;  /* -momentum_evp_alpha: the stress's relaxation */
    PetscReal      evp_beta;   /* -momentum_evp_beta: the velocity's relaxation */
    PetscReal      aevp_c, aevp_ctilde, aevp_alpha_min; /* -momentum_aevp_*: the local bound's constants (aevp) */
    MomentumGuess  guess;                               /* -momentum_initial_guess: each step's first iterate */
    JacobianType   jacobian; /* the nonlinear solve: JFNK, or the matrix the SNES gets (Picard, Newton, primal-dual, coloured) */
    PrescribedType prescribed;           /* with MOMENTUM_PRESCRIBED: the velocity field */
    PetscReal      pu, pv;               /* uniform velocity (m/s) */
    PetscReal      omega, rot_center[2]; /* solid-body rotation rate (rad/s) about rot_center (m) */
    PetscReal      mass_min;             /* floor on the mass per area at a face (kg/m^2) */
    PetscReal      u0, v0;               /* uniform initial velocity (m/s) */
    PetscBool      advection;            /* the advection terms of Eq. 10 */
    PetscInt       retry_max;            /* step retries after a failed nonlinear solve */
    PetscBool      accept_other;         /* -momentum_accept_other_tests: keep a step the SNES ended on another test than the
                                    residual's, whatever its residual */
    PetscReal      retry_factor;
    PetscBool      atol_user;     /* -snes_atol given: it replaces the tolerance derived from the force scale */
    PetscReal      speed_factor;  /* -check_speed_factor: an accepted step's face speed stays below this many speed_drift */
    PetscInt       its_max;       /* -check_snes_its_max: the most nonlinear iterations an accepted step may take (-1: any) */
    PetscBool      ringing_check; /* -check_ringing: refuse a theta method whose step leaves that decay unresolved */
    PetscReal      snow_load;     /* snow mass on the ice per unit concentration, rho_s h_s (kg/m^2) */
    PetscReal      snow_density;  /* rho_s (kg/m^3), for a snow field */
  } opt;
  struct {                                       /* the preconditioner state: kept factors, the ASM blocks and their levels */
    Mat       mf, P;                             /* with it: the residual's differences, and the assembled matrix */
    PetscBool use_mf;                            /* this Newton iteration takes the differences */
    PetscInt  asm_nsub;                          /* this rank's ASM blocks with bands, one a band it meets */
    PetscInt  asm_box[2];                        /* with rows: the node columns [box[0], box[1]) of the rank's one block */
    PetscInt  asm_sub_level[MOMENTUM_BANDS_MAX]; /* and their ILU fill levels */
    PetscBool asm_levels_set;                    /* given to the blocks' factorisations (at the first solve) */
    PetscReal pc_dt;       /* the step of the last accepted solve (0: none, or it failed): its preconditioner may be kept */
    struct {               /* -momentum_pc_carry's account since the last rebuild, in linear iterations and PETSc's flop counts */
      PetscBool      kept; /* this Newton iteration keeps the factors at a step's first iteration */
      PetscLogDouble flops0;      /* this rank's flops counted when this Newton iteration began */
      PetscLogDouble fresh_flops; /* the rebuild's solve: its set-up and its iterations */
      PetscInt       fresh_its;   /* (-1: no rebuild since the account was opened) */
      PetscReal      excess;      /* the linear iterations the kept solves took beyond the rebuild's solve */
      PetscReal      cost;        /* a rebuild's set-up in linear iterations, from the last kept solve (-1: not known) */
      PetscInt       skip;        /* steps whose first iteration rebuilds without a try: a kept solve cost more than a rebuild */
      PetscInt       backoff;     /* the skip after the next such solve: doubled at each in a row, 1 after one that paid */
    } carry;
  } pcs;
  struct { /* -momentum_scheme split: the component a half step takes explicitly (0 U, 1 V; -1 none), and its forces */
    PetscInt comp;
    Vec      F0;   /* the residual at the step's start with no rate, -(forces): the explicit rows' right-hand side */
    Vec      zero; /* the zero rate it is evaluated with */
  } expl;
  struct {                      /* -momentum_solver mevp: the relaxed stresses, kept between steps, and the step's work vectors */
    PetscBool  relax;           /* the residual relaxes its stresses toward these (during a subcycle only) */
    PetscReal *sxx, *syy, *sxy; /* over the patch's cells and corners (WIDX()), sigma h */
    Vec        Un, Udot, R;
    DM         dacs, dauc;               /* the checkpoint's layouts of the relaxed stress: cells (sxx, syy) and corners (sxy) */
    Vec        gcells, gcorners;         /* and its global vectors, made at the first checkpoint */
    PetscReal  vp_res_max;               /* the largest implicit VP residual of a step's final iterate over the step's drive */
    PetscReal  vp_res_last;              /* and the last step's */
    PetscReal *series;                   /* each step of the run, restarted part and before: its end time and that ratio */
    PetscInt   nseries, series_cap;      /* steps recorded (a checkpoint scalar), and pairs allocated */
    PetscReal *alpha, *ralpha, *ralphaz; /* aevp: each cell's alpha (= beta) at the current subcycle, its 1/alpha, and each
                                          corner's 1/alpha (WIDX()) */
    PetscReal  dt;                       /* the step the subcycles relax toward */
    PetscReal  alpha_max;                /* aevp: the largest alpha of the run (the viscous bound's) */
    PetscReal  beta_max;                 /* and the largest beta, the drag's bound included */
    PetscInt   steps_far;                /* steps whose final iterate's VP residual exceeds the step's drive */
    void *faces; /* a step's constants at each owned face (EVPFaceConst, residual.c: u then v a node), made at its first use */
    unsigned char *seanode;  /* per owned node: both its faces are sea, and the subcycle takes them from faces */
    PetscBool      faces_ok; /* they hold for this step: its subcycles read them in place of the fields */
  } evp;
  struct { /* the run's solver figures, for the summary */
    PetscInt  snes_failures;
    PetscReal rel_res_max;         /* the largest final/initial residual norm of an accepted step */
    PetscInt  snes_its_step_max;   /* the most nonlinear iterations of an accepted step */
    PetscInt  snes_other_stops;    /* accepted steps that converged on another test than -snes_rtol or the force scale */
    PetscInt  snes_unsolved;       /* of those, steps kept by -momentum_accept_other_tests above the residual test */
    PetscInt  snes_abs_stops;      /* accepted steps that converged on the absolute test (the force scale, or -snes_atol) */
    PetscInt  speed_cuts;          /* steps cut because their speed passed the bound */
    PetscBool speed_failed;        /* the last step could not be brought under the bound by its retries */
    PetscInt  snes_its0, ksp_its0; /* the iterations of the run restarted from (its checkpoint); the TS counts from 0 */
    PetscInt  inner_snes_its;      /* iterations of the solvers inside the momentum SNES (-npc_snes_type, FAS's smoothers) */
    PetscInt  inner_ksp_its;       /* and their linear iterations, which the TS's counts leave out */
    SNES      inner[16];           /* the inner solvers counted (not references) */
    PetscInt  ninner;
  } stats;
  struct {                  /* -momentum_initial_guess: what the first iterate of a step is made from */
    Vec       last;         /* the velocity at the start of the last accepted step (NULL until one is needed) */
    Vec       work;         /* auto: the residual at the TS's own first iterate */
    Vec       work_ext;     /* and at the extrapolation */
    PetscReal dt_last;      /* that step's length (s); 0: no last step to carry on (the first, after a failure or restart) */
    PetscReal f0;           /* the residual norm at the first iterate chosen (-1: not evaluated) */
    PetscInt  extrapolated; /* steps that started from the extrapolated velocity */
  } guess;
  /* the residual test of a step's stage solves, taken as each ends (TSSetPostStage): once the step is done the TS's
   * residual takes its rate against the new velocity, not the step's start */
  struct {
    Vec       first;     /* the first iterate of the stage's solve (MomentumInitialGuess), for a SNES with no history */
    PetscBool started;   /* a solve began in this stage (an explicit stage has none) */
    PetscInt  count;     /* the stage solves of this step tested */
    PetscBool solved;    /* every one of them passed */
    PetscReal fnorm;     /* the largest final residual norm of them (N/m^2) */
    PetscReal reduction; /* and the largest reduction (-1: none measured) */
  } stage;
  struct { /* the step being solved: its force scales, absolute tolerance and speed bound (MomentumForceScales()) */
    PetscReal force_drive; /* of the step being solved: the norm of the net force on the ice at rest (N/m^2) */
    PetscReal force_terms; /* and of the sum of the magnitudes of the forcing terms, the rounding scale (N/m^2) */
    PetscReal atol;        /* the absolute tolerance derived from them (N/m^2) */
    PetscReal speed_drift; /* the largest free drift of the run so far, plus the fastest water (m/s) */
    PetscReal speed_start; /* the largest face speed at the start (m/s); -1 before the first step */
    PetscReal speed_bound; /* the bound the last step was held to (m/s); 0: none */
    PetscReal decay_rate;  /* the fastest decay rate of a face's velocity, drag and viscosity over mass (1/s) */
  } scale;
  struct {                       /* work arrays over the rank's patch of cells and corners, and the matrix's places */
    PetscReal     *work;         /* per-patch stress products, sized at set-up */
    PetscInt      *slot;         /* BAIJ: per local block row, its box blocks' places (MomentumSlotsCreate()) */
    Mat            slot_mat;     /* the matrix the places are of (not a reference): a solver's own matrix has none */
    void          *dzeta;        /* per patch cell the viscosity derivative of the Newton matrix, allocated at its first use */
    PetscReal     *dual;         /* -momentum_jacobian primaldual: per patch cell the dual strain rate (exx, eyy, and the
                                       shear at its 4 corners) divided by the floored Delta, |dual|_Delta <= 1 */
    PetscBool      dual_updated; /* the dual variable took the last Newton step (else it restarts from the iterate) */
    PetscInt       wxs, wys, wxm, wym;
    unsigned char *plain; /* per patch corner (WIDX()): its shear rate is the plain difference of both components across it
                             (no wall or land beside it; CornerShearRates()), which depends on the grid alone */
    PetscInt       gxs, gys, gxm; /* the ghosted patch of the velocity DMDA, for local matrix indices */
    PetscBool      pattern;       /* assembling the matrix's pattern: every entry any state could give */
  } patch;
};

#include "stencil.h" /* its inline pieces read the body above */

/* The patch's work arrays (patch.work), each a value a patch cell or corner (WIDX()): the corner shear rates of the
 * iterate in one slot that every user shares, and four more that the residual, the Jacobian and the dual update each
 * use for their own products in turn (none calls another while it holds them). */
typedef enum {
  WORK_STRESS_XX    = 0, /* residual: sigma_xx h, sigma_yy h, the corners' eta h and sigma_xy h */
  WORK_STRESS_YY    = 1,
  WORK_ETA_H        = 2,
  WORK_STRESS_XY    = 3,
  WORK_ZETA_HC      = 0, /* Jacobian: each cell's zeta h and eta h, and the corners' mean eta h */
  WORK_ETA_HC       = 1,
  WORK_ETA_H_CORNER = 2,
  WORK_STEP_SHEAR   = 0, /* dual update: the corner shear rates of the Newton step */
  WORK_SHEAR        = 4, /* everyone: the corner shear rates of the iterate (CornerShearRates()) */
  WORK_SLOTS        = 5
} WorkSlot;
static inline PetscReal *MomentumWork(Momentum m, WorkSlot slot)
{
  return m->patch.work + (size_t)slot * m->patch.wxm * m->patch.wym;
}

/* Whether -momentum_mat_type is a storage in 2 x 2 blocks: baij, seqbaij or mpibaij (the only such the check admits). */
static inline PetscBool MomentumStorageBlocked(Momentum m)
{
  return (PetscBool)(strstr(m->opt.mat_type, "baij") != NULL);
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
#define LIDX(m, i, j, c) ((((j) - (m)->patch.gys) * (m)->patch.gxm + ((i) - (m)->patch.gxs)) * 2 + (c))

/* residual.c, jacobian.c: the TS callbacks */
PETSC_INTERN PetscErrorCode MomentumFormIFunctionLocal(DMDALocalInfo *, PetscReal, FaceField **, FaceField **, FaceField **,
                                                       void *);
PETSC_INTERN PetscErrorCode MomentumFormIJacobianLocal(DMDALocalInfo *, PetscReal, FaceField **, FaceField **, PetscReal, Mat,
                                                       Mat, void *);
/* scales.c */
PETSC_INTERN PetscErrorCode MomentumForceScales(Momentum, PetscReal *, PetscReal *, PetscReal[2], PetscReal *);
/* matrix.c */
PETSC_INTERN PetscErrorCode MomentumCreateMatrix(Momentum, Mat *);
/* -momentum_pc_carry's account and its doubling, closed: the next step's first iteration rebuilds (src/momentum/pc.c) */
PETSC_INTERN void           MomentumCarryReset(Momentum);
PETSC_INTERN PetscErrorCode MomentumBAIJParts(Mat, Mat[2], const PetscInt **);
PETSC_INTERN PetscErrorCode MomentumNodeInsert(Momentum, const RowBuilder *, const RowBuilder *, Mat, PetscScalar *const[2]);
/* dual.c */
PETSC_INTERN void           MomentumDualReset(Momentum, DMDALocalInfo *, FaceField **);
PETSC_INTERN PetscErrorCode MomentumDualUpdate(SNESLineSearch, Vec, Vec, Vec, PetscBool *, PetscBool *, void *);
PETSC_INTERN PetscErrorCode MomentumDualPreStage(Momentum);
/* Whether the step is one of the explicit family (mevp, aevp): subcycles, no SNES. */
static inline PetscBool MomentumIsEVP(Momentum m)
{
  return (PetscBool)(m->opt.solver == SOLVER_MEVP || m->opt.solver == SOLVER_AEVP);
}

/* evp.c: one step of -momentum_solver mevp from t0 over dt, and its work arrays */
PETSC_INTERN PetscErrorCode MomentumEVPSetUp(Momentum);
/* residual.c: one subcycle of the explicit family, U updated in place from the relaxed stresses and the residual */
PETSC_INTERN PetscErrorCode MomentumEVPSubcycle(Momentum, Vec U);
PETSC_INTERN PetscErrorCode MomentumEVPFaces(Momentum);
PETSC_INTERN PetscErrorCode MomentumEVPStep(Momentum, PetscReal t0, PetscReal dt);
PETSC_INTERN PetscErrorCode MomentumEVPDestroy(Momentum);
/* pc.c */
PETSC_INTERN PetscErrorCode MomentumASMSubdomains(Momentum, KSP);
PETSC_INTERN PetscErrorCode MomentumILUDefaults(Momentum, KSP);
PETSC_INTERN PetscErrorCode MomentumIterationStartSetUp(Momentum, SNES);
PETSC_INTERN PetscErrorCode MomentumInnerSolversCount(Momentum, SNES);
PETSC_INTERN PetscErrorCode MomentumOperatorMult(Mat, Vec, Vec);
PETSC_INTERN PetscErrorCode MomentumHelpBlocks(Momentum, KSP);
PETSC_INTERN PetscErrorCode MomentumInitialGuess(SNES, Vec, void *);
PETSC_INTERN PetscErrorCode MomentumPreStage(TS, PetscReal);
PETSC_INTERN PetscErrorCode MomentumPostStage(TS, PetscReal, PetscInt, Vec *);
/* mg.c */
PETSC_INTERN PetscErrorCode MomentumMGSetUp(Momentum, KSP);

#endif
