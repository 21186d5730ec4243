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
#include "checkpoint.h"

typedef enum { MOMENTUM_VP, MOMENTUM_PRESCRIBED } MomentumType;
PETSC_INTERN const char *const MomentumTypes[];
/* coupled: (U, V) solved together each step; split: the two half steps of the paper (Sec. 3.2), each solving one
 * component implicitly and the other explicitly */
typedef enum { SCHEME_COUPLED, SCHEME_SPLIT } MomentumScheme;
PETSC_INTERN const char *const MomentumSchemes[];
typedef enum { PRESCRIBED_UNIFORM, PRESCRIBED_ROTATION } PrescribedType;
/* newton: the implicit solve (SNES on the backward Euler step); mevp: the modified elastic-viscous-plastic iteration
 * (Bouillon et al. 2013; Kimmritz, Danilov and Losch 2015), a fixed number of subcycles relaxing the stress and the
 * velocity toward the same implicit step, on the same residual */
typedef enum { SOLVER_NEWTON, SOLVER_MEVP, SOLVER_AEVP } MomentumSolver;
PETSC_INTERN const char *const MomentumSolvers[];
typedef enum { GUESS_LAST, GUESS_EXTRAPOLATE, GUESS_AUTO } MomentumGuess;
PETSC_INTERN const char *const MomentumGuesses[];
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

typedef struct _n_Momentum *Momentum; /* the body: src/momentum/momentum_impl.h */

PETSC_INTERN PetscErrorCode MomentumCreate(MPI_Comm, Momentum *);
PETSC_INTERN PetscErrorCode MomentumSetFromOptions(Momentum);
PETSC_INTERN PetscErrorCode MomentumSetUp(Momentum, Grid, Rheology *, Forcing);
PETSC_INTERN PetscErrorCode MomentumDestroy(Momentum *);
/* Makes the cell fields (a global vector of grid->dac) current for the residual. */
PETSC_INTERN PetscErrorCode MomentumSetCellFields(Momentum, Vec cell);
/* The snow the particles carry, a volume per area of cell (m; a global vector of a one-dof DMDA of grid->dac's layout),
 * whose mass rho_s V_s the ice moves with in place of the uniform -snow_thickness; set after each deposit. */
PETSC_INTERN PetscErrorCode MomentumSetSnow(Momentum, Vec snow);
/* The water velocity at the faces (a global vector of grid->dau) replaces the uniform current. */
PETSC_INTERN PetscErrorCode MomentumSetWater(Momentum, Vec W);
/* The wind at the faces (a global vector of grid->dau) replaces the uniform wind. */
PETSC_INTERN PetscErrorCode MomentumSetAir(Momentum, Vec A);
/* The tilt force per unit mass -g grad(xi_w) at the faces (m/s^2), of a sea-surface height field (-forcing_ssh_file). */
PETSC_INTERN PetscErrorCode MomentumSetTilt(Momentum, Vec T);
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
/* The momentum solve's part of the run summary: with a JSONWriter its fields of the JSON summary (iterations,
 * failures, the tolerances and the speed bound), otherwise its lines of the text summary, whose per-step line also
 * carries the run's kinetic energy and rms ice speed (the diagnostics'). */
PETSC_INTERN PetscErrorCode MomentumView(Momentum, PetscInt steps, PetscReal kinetic_energy, PetscReal rms_ice_speed,
                                         JSONWriter *);

/* What the driver hands over before MomentumSetUp(): the run clock's TS (ClockCreateTS(): the step, the end time and
 * the step limit set; NULL with a prescribed velocity), to which momentum adds its equations and solvers, and the
 * diagnostics' checks on each step's solve. */
PETSC_INTERN PetscErrorCode MomentumSetClock(Momentum, TS);
PETSC_INTERN PetscErrorCode MomentumSetChecks(Momentum, PetscReal speed_factor, PetscBool ringing, PetscInt its_max);
/* With -momentum_mms: checks that the ice stays put (transport none) and sets the manufactured solution up on the cell
 * fields; nothing otherwise. */
PETSC_INTERN PetscErrorCode MomentumSetUpManufactured(Momentum, PetscBool transport_none, Vec cell);

/* What the driver reads: the face velocities (a borrowed reference, a global vector of grid->dau), whether the velocity
 * is solved (vp) or prescribed, the scheme, the uniform snow's mass per unit concentration (kg/m^2) and the snow
 * density (kg/m^3). */
PETSC_INTERN PetscErrorCode MomentumGetVelocity(Momentum, Vec *U);
PETSC_INTERN PetscErrorCode MomentumGetType(Momentum, MomentumType *);
PETSC_INTERN PetscErrorCode MomentumGetScheme(Momentum, MomentumScheme *);
PETSC_INTERN PetscErrorCode MomentumGetSnow(Momentum, PetscReal *snow_load, PetscReal *rho_s);
/* After an accepted step: the TS's monitors (-ts_monitor), which TSSolve() would call. */
PETSC_INTERN PetscErrorCode MomentumMonitor(Momentum, PetscInt step, PetscReal time);
/* At the end of the run: -ts_converged_reason, -ts_view and -ts_view_solution, which TSSolve() would honour, with the
 * reason the run ended. */
PETSC_INTERN PetscErrorCode MomentumEndView(Momentum, TSConvergedReason, PetscInt steps, PetscReal time);
/* A failed run: its status ("speed_bound_exceeded" or "solver_failure"), and the error that names why at time t, with
 * the output prefix whose files hold the last state. */
PETSC_INTERN const char    *MomentumFailureStatus(Momentum);
PETSC_INTERN PetscErrorCode MomentumFailed(Momentum, PetscReal t, const char prefix[]);
/* The solver's state a checkpoint carries (its figures and speed scales), appended to the list s of *n items. */
PETSC_INTERN PetscErrorCode MomentumStateItems(Momentum, StateItem s[], PetscInt *n);
/* The TS's own time (the sum of its steps, which may differ from the run's in the last bit; unchanged without a TS), and
 * a restart: the iterations of the run restarted from, and the TS's time and step at the checkpoint. */
PETSC_INTERN PetscErrorCode MomentumGetTSTime(Momentum, PetscReal *);
PETSC_INTERN PetscErrorCode MomentumRestart(Momentum, PetscInt snes_its, PetscInt ksp_its, PetscReal ts_time, PetscInt step);
/* Drops the factors kept from the last step (a checkpoint does not hold them), so that the next step is solved as a
 * restarted run solves it. */
PETSC_INTERN PetscErrorCode MomentumDropKept(Momentum);
/* -momentum_solver mevp's relaxed stresses as global vectors for the checkpoint (named; both NULL for another solver):
 * filled from the solver by the first, and after the checkpoint has loaded them, handed back by the second. */
PETSC_INTERN PetscErrorCode MomentumEVPStressVectors(Momentum, Vec *cells, Vec *corners);
PETSC_INTERN PetscErrorCode MomentumEVPStressLoaded(Momentum);
/* And its steps' VP residuals over their drives with their end times (the summary's per-step series), the same way. */
PETSC_INTERN PetscErrorCode MomentumEVPSeriesVector(Momentum, Vec *);
PETSC_INTERN PetscErrorCode MomentumEVPSeriesLoaded(Momentum, Vec);
/* -momentum_initial_guess: the velocity at the start of the last step, which the next step's extrapolation reads, for
 * the checkpoint (named; NULL where no step will extrapolate, which the state scalars say). Created if need be, so that
 * a restart loads into it. */
PETSC_INTERN PetscErrorCode MomentumGuessVector(Momentum, Vec *);

#endif
