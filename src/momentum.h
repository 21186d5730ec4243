/* The viscous-plastic momentum equation on the C-grid (Eqs. 1, 10-12), solved fully implicitly
 * for (U, V) each step by PETSc TS (backward Euler by default, -ts_type theta for Crank-Nicolson)
 * with SNES/KSP from options. Written in the M-multiplied form M dV/dt = tau_a + tau_w + F (+ Coriolis),
 * which stays well posed in open water through a minimum mass per area. */
#ifndef ICEPIC_MOMENTUM_H
#define ICEPIC_MOMENTUM_H

#include "grid.h"
#include "rheology.h"
#include "forcing.h"
#include "mms.h"
#include "output.h"

typedef enum { MOMENTUM_VP, MOMENTUM_PRESCRIBED } MomentumType;
PETSC_INTERN const char *const MomentumTypes[];
/* coupled: (U, V) solved together each step; split: the two half steps of the paper (Sec. 3.2), each solving one
 * component implicitly and the other explicitly */
typedef enum { SCHEME_COUPLED, SCHEME_SPLIT } MomentumScheme;
PETSC_INTERN const char *const MomentumSchemes[];
typedef enum { PRESCRIBED_UNIFORM, PRESCRIBED_ROTATION } PrescribedType;
typedef enum { JACOBIAN_JFNK, JACOBIAN_PICARD, JACOBIAN_NEWTON, JACOBIAN_COLORED, JACOBIAN_PRIMALDUAL } JacobianType;
PETSC_INTERN const char *const JacobianTypes[];
typedef enum { BAND_SPLIT_BLOCKS, BAND_SPLIT_ROWS } BandSplit;
typedef enum { MG_TRANSFER_CGRID, MG_TRANSFER_DMDA } MGTransfer;
PETSC_INTERN const char *const MGTransfers[];
PETSC_INTERN const char *const BandSplits[];
PETSC_INTERN const char *const PrescribedTypes[];

#define MOMENTUM_BANDS_MAX 16 /* -momentum_asm_band_levels: at most this many bands */
/* A residual below this many machine epsilons times the magnitude of the terms it sums is their rounding, not an
 * imbalance: the residual of ice at rest under a balanced pressure measures a few (docs/momentum.md) */
#define MOMENTUM_ROUNDING 1000.0
/* The fill level of the momentum's ILU unless -pc_factor_levels (or -sub_pc_factor_levels) says otherwise */
#define MOMENTUM_ILU_LEVELS 1

typedef struct _n_Momentum *Momentum;
struct _n_Momentum {
  MPI_Comm  comm;
  Grid      grid;
  Rheology *rheo;
  Forcing   forcing;
  TS        ts;       /* only for MOMENTUM_VP */
  Vec       U, Uprev; /* face velocities (global vectors of grid->dau) */
  Vec       lcell;    /* ghosted cell fields the residual reads: M, h_i, N, P */
  Vec       lwater;   /* ghosted water velocity at the faces (tide model or field); NULL: the uniform current */
  Vec       lair;     /* ghosted wind at the faces (a prescribed field); NULL: the uniform wind */
  MMS      *mms;      /* manufactured solution: source and exact velocity; NULL without -momentum_mms */
  struct {            /* the options (-momentum_..., the TS times, and the checks and snow the PIC cycle hands over) */
    MomentumType   type;
    MomentumScheme scheme;       /* -momentum_scheme */
    char           mat_type[64]; /* -momentum_mat_type: storage of the momentum matrix */
    PetscBool      pc_carry;     /* -momentum_pc_carry: a step's first Newton iteration keeps the last preconditioner */
    PetscReal  pc_keep_rtol; /* -momentum_pc_keep_rtol: Newton iterations below this relative residual keep the preconditioner */
    PetscBool  mf_kept;      /* -momentum_mf_kept: iterations that keep the preconditioner difference the residual, no assembly */
    PetscInt   asm_overlap;  /* -momentum_asm_overlap: nodes of overlap of each rank's ASM block, in grid order (-1: PETSc's) */
    PetscBool  asm_overlap_set; /* given by the user (else the default's, dropped for another preconditioner) */
    MGTransfer mg_transfer;     /* -momentum_mg_transfer: the transfers between multigrid levels (mg.c) */
    PetscBool  mg_transfer_set;
    PetscInt   asm_nbands; /* -momentum_asm_band_levels: bands of cell columns with their own ILU fill (0: none) */
    PetscInt   asm_band_edge[MOMENTUM_BANDS_MAX - 1], asm_band_level[MOMENTUM_BANDS_MAX];
    BandSplit  asm_band_split; /* -momentum_asm_band_split: a block a band, or one block with a level a row */
    JacobianType   jacobian; /* the nonlinear solve: JFNK, or the matrix the SNES gets (Picard, Newton, primal-dual, coloured) */
    PrescribedType prescribed;   /* with MOMENTUM_PRESCRIBED: the velocity field */
    PetscReal      pu, pv;       /* uniform velocity (m/s) */
    PetscReal      omega, pc[2]; /* solid-body rotation rate (rad/s) about pc (m) */
    PetscReal      mass_min;     /* floor on the mass per area at a face (kg/m^2) */
    PetscReal      u0, v0;       /* uniform initial velocity (m/s) */
    PetscBool      advection;    /* the advection terms of Eq. 10 */
    PetscInt       retry_max;    /* step retries after a failed nonlinear solve */
    PetscBool      accept_other; /* -momentum_accept_other_tests: keep a step the SNES ended on another test than the
                                    residual's, whatever its residual */
    PetscReal      retry_factor;
    PetscReal      dt, max_time;
    PetscInt       max_steps;
    PetscBool      atol_user;     /* -snes_atol given: it replaces the tolerance derived from the force scale */
    PetscReal      speed_factor;  /* -check_speed_factor: an accepted step's face speed stays below this many speed_drift */
    PetscInt       its_max;       /* -check_snes_its_max: the most nonlinear iterations an accepted step may take (-1: any) */
    PetscBool      ringing_check; /* -check_ringing: refuse a theta method whose step leaves that decay unresolved */
    PetscReal      snow_load;     /* snow mass on the ice per unit concentration, rho_s h_s (kg/m^2) */
  } opt;
  struct {                                       /* the preconditioner state: kept factors, the ASM blocks and their levels */
    Mat       mf, P;                             /* with it: the residual's differences, and the assembled matrix */
    PetscBool use_mf;                            /* this Newton iteration takes the differences */
    PetscInt  asm_nsub;                          /* this rank's ASM blocks with bands, one a band it meets */
    PetscInt  asm_box[2];                        /* with rows: the node columns [box[0], box[1]) of the rank's one block */
    PetscInt  asm_sub_level[MOMENTUM_BANDS_MAX]; /* and their ILU fill levels */
    PetscBool asm_levels_set;                    /* given to the blocks' factorisations (at the first solve) */
    PetscReal pc_dt; /* the step of the last accepted solve (0: none, or it failed): its preconditioner may be kept */
  } pcs;
  struct { /* -momentum_scheme split: the component a half step takes explicitly (0 U, 1 V; -1 none), and its forces */
    PetscInt comp;
    Vec      F0;   /* the residual at the step's start with no rate, -(forces): the explicit rows' right-hand side */
    Vec      zero; /* the zero rate it is evaluated with */
  } expl;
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
  struct { /* the step being solved: its force scales, absolute tolerance and speed bound (MomentumForceScales()) */
    PetscReal force_drive; /* of the step being solved: the norm of the net force on the ice at rest (N/m^2) */
    PetscReal force_terms; /* and of the sum of the magnitudes of the forcing terms, the rounding scale (N/m^2) */
    PetscReal atol;        /* the absolute tolerance derived from them (N/m^2) */
    PetscReal speed_drift; /* the largest free drift of the run so far, plus the fastest water (m/s) */
    PetscReal speed_start; /* the largest face speed at the start (m/s); -1 before the first step */
    PetscReal speed_bound; /* the bound the last step was held to (m/s); 0: none */
    PetscReal decay_rate;  /* the fastest decay rate of a face's velocity, drag and viscosity over mass (1/s) */
  } scale;
  struct {                   /* work arrays over the rank's patch of cells and corners, and the matrix's places */
    PetscReal *work;         /* per-patch stress products, sized at set-up */
    PetscInt  *slot;         /* BAIJ: per local block row, its box blocks' places (MomentumSlotsCreate()) */
    Mat        slot_mat;     /* the matrix the places are of (not a reference): a solver's own matrix has none */
    void      *dzeta;        /* per patch cell the viscosity derivative of the Newton matrix, allocated at its first use */
    PetscReal *dual;         /* -momentum_jacobian primaldual: per patch cell the dual strain rate (exx, eyy, and the
                                       shear at its 4 corners) divided by the floored Delta, |dual|_Delta <= 1 */
    PetscBool  dual_updated; /* the dual variable took the last Newton step (else it restarts from the iterate) */
    PetscInt   wxs, wys, wxm, wym;
    PetscInt   gxs, gys, gxm; /* the ghosted patch of the velocity DMDA, for local matrix indices */
    PetscBool  pattern;       /* assembling the matrix's pattern: every entry any state could give */
  } patch;
};

PETSC_INTERN PetscErrorCode MomentumCreate(MPI_Comm, Momentum *);
PETSC_INTERN PetscErrorCode MomentumSetFromOptions(Momentum);
PETSC_INTERN PetscErrorCode MomentumSetUp(Momentum, Grid, Rheology *, Forcing);
PETSC_INTERN PetscErrorCode MomentumDestroy(Momentum *);
/* Makes the cell fields (a global vector of grid->dac) current for the residual. */
PETSC_INTERN PetscErrorCode MomentumSetCellFields(Momentum, Vec cell);
/* The water velocity at the faces (a global vector of grid->dau) replaces the uniform current. */
PETSC_INTERN PetscErrorCode MomentumSetWater(Momentum, Vec W);
/* The wind at the faces (a global vector of grid->dau) replaces the uniform wind. */
PETSC_INTERN PetscErrorCode MomentumSetAir(Momentum, Vec A);
/* The component the next steps take explicitly, with the forces of the step's start (forward Euler), while they solve
 * the other implicitly (0 U, 1 V; -1: none, the coupled solve): a half step of -momentum_scheme split. */
PETSC_INTERN PetscErrorCode MomentumSetExplicit(Momentum, PetscInt comp);
/* One step of at most dt from the TS's current time; on a failed solve the step is retried with
 * dt * retry_factor up to retry_max times. Returns the step taken, or *ok = false after that. */
PETSC_INTERN PetscErrorCode MomentumStep(Momentum, PetscReal dt, PetscReal *dt_taken, PetscBool *ok);
/* The solver's figures in the run's JSON summary: iterations, failures, the tolerances and the speed bound. */
/* The run's nonlinear and linear iterations, those of the run restarted from included; with inner, the linear ones
 * also count the inner solvers' (which a checkpoint keeps apart). */
PETSC_INTERN PetscErrorCode MomentumIterations(Momentum, PetscBool inner, PetscInt *snes_its, PetscInt *ksp_its);
PETSC_INTERN PetscErrorCode MomentumWriteSummary(Momentum, JSONWriter *);

#endif
