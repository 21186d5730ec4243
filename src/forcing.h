/* External forcing of the momentum equation (Eq. 1): wind and water drag, Coriolis.
 * A term a scene does not use is switched off here and never evaluated in the residual. */
#ifndef ICEPIC_FORCING_H
#define ICEPIC_FORCING_H

#include <petsc.h>
#include "grid.h"
#include "clock.h"

typedef enum { TILT_NONE, TILT_UNIFORM, TILT_GEOSTROPHIC, TILT_FIELD } TiltType; /* field: of -forcing_ssh_file */
PETSC_INTERN const char *const TiltTypes[];

typedef enum { FIELD_NONE, FIELD_BOX2001 } ForcingFieldType;
PETSC_INTERN const char *const ForcingFieldTypes[];

/* The terms of Eq. 1 as the momentum stencil reads them: the drag parameters, the uniform wind and current, the
 * Coriolis parameter and the tilt, which ForcingSetTime() keeps current. A read-only view (ForcingGetTerms()). */
typedef struct {
  PetscReal rho_a, Ca;                  /* air density (kg/m^3), air drag coefficient */
  PetscReal rho_w, Cw;                  /* water density (kg/m^3), water drag coefficient */
  PetscReal wind_speed, wind_dir;       /* m/s; degrees, meteorological (where it blows from) */
  PetscReal current_speed, current_dir; /* m/s; degrees, oceanographic (where it flows to) */
  PetscReal ua, va, uw, vw;             /* derived wind and current vectors (m/s) */
  PetscReal f;                          /* Coriolis parameter (1/s) */
  PetscBool coriolis;                   /* f != 0: only then is the Coriolis term evaluated */
  PetscBool wind_relative;              /* wind stress on V_a - V (Eq. 1) or on V_a alone */
  PetscBool air_scaled, water_scaled;   /* drag scaled by the concentration (CICE), or as in Eq. 1 */
  TiltType  tilt;                       /* sea-surface tilt term -M g grad(xi_w) */
  PetscReal tilt_sx, tilt_sy;           /* uniform sea-surface slope d xi/dx, d xi/dy (1) */
  PetscReal tilt_ax, tilt_ay;           /* derived: the tilt force per unit mass (m/s^2) */
  PetscReal g;
} ForcingTerms;

typedef struct _n_Forcing *Forcing; /* the body: src/forcing_impl.h */

PETSC_INTERN PetscErrorCode ForcingCreate(MPI_Comm, Forcing *);
PETSC_INTERN PetscErrorCode ForcingSetFromOptions(Forcing);
PETSC_INTERN PetscErrorCode ForcingDestroy(Forcing *);
/* The live terms (borrowed: they follow ForcingSetTime()); the Coriolis parameter a geographic grid gives before the
 * options are read (-coriolis_f still overrides it); whether prescribed fields replace the uniform wind and current. */
PETSC_INTERN PetscErrorCode ForcingGetTerms(Forcing, const ForcingTerms **);
PETSC_INTERN PetscErrorCode ForcingSetCoriolisDefault(Forcing, PetscReal f);
/* Opens the forcing files (-forcing_wind_file, -forcing_current_file, -forcing_ssh_file) for this rank's faces of the
 * grid, their times placed on the clock: nothing to do without one. */
PETSC_INTERN PetscErrorCode ForcingSetUp(Forcing, Grid, const RunClock *);
/* The times of the -wind_file series (s); w0 > w1 without one. */
PETSC_INTERN PetscErrorCode ForcingGetSeriesSpan(Forcing, PetscReal *w0, PetscReal *w1);
/* Refuses a forcing file whose records do not cover the run's [t0, t1] (s). */
PETSC_INTERN PetscErrorCode ForcingCheckTimes(Forcing, PetscReal t0, PetscReal t1);
/* Which face fields the forcing prescribes (the box2001 fields or files): the wind, the water velocity, the tilt. */
PETSC_INTERN PetscErrorCode ForcingGetFields(Forcing, PetscBool *air, PetscBool *water, PetscBool *tilt);
/* Sets the wind of a -wind_file series at time t (s): its vector components are interpolated
 * linearly, and held at the end values outside the series. Nothing to do without a file. */
PETSC_INTERN PetscErrorCode ForcingSetTime(Forcing, PetscReal t);
/* The prescribed fields at time t (s) at the faces: the wind into air, the current into water and the tilt force per
 * unit mass into tilt (global vectors of grid->dau; each NULL where not wanted), from the forcing files or the
 * analytic box2001 wind and current. box2001 is the wind and current of Hunke
 * (2001), the box test of CICE, with X = x/dx + 1/2, Y = y/dy + 1/2 the cell-index coordinates:
 * u_a = 5 + (sin(2 pi t/T) - 3) sin(2 pi X/nx) sin(pi Y/ny), v_a = 5 + (sin(2 pi t/T) - 3) sin(pi X/nx)
 * sin(2 pi Y/ny), u_w = 0.2 Y/ny - 0.1, v_w = -0.2 X/nx + 0.1 (m/s). */
PETSC_INTERN PetscErrorCode ForcingFieldEvaluate(Forcing, Grid, PetscReal t, Vec air, Vec water, Vec tilt);

/* Quadratic drag rho C |Vr| Vr on a relative velocity Vr = (du, dv). */
static inline void ForcingDrag(PetscReal rhoC, PetscReal du, PetscReal dv, PetscReal *tx, PetscReal *ty)
{
  PetscReal s = rhoC * PetscSqrtReal(du * du + dv * dv);
  *tx         = s * du;
  *ty         = s * dv;
}

#endif
