/* Manufactured solutions for the VP momentum operator: a smooth exact velocity and ice field, and
 * the source that makes them a steady solution of the continuous equations. Only created with
 * -momentum_mms viscous|plastic. */
#ifndef ICEPIC_MMS_H
#define ICEPIC_MMS_H

#include "grid.h"
#include "rheology.h"
#include "forcing.h"
#include "output.h"

typedef enum { MMS_NONE, MMS_VISCOUS, MMS_PLASTIC } MMSType;
PETSC_INTERN const char *const MMSTypes[];

typedef struct {
  MMSType   type;
  PetscReal U0;               /* velocity scale (m/s): small keeps the ice viscous, large makes it plastic */
  PetscReal h0;               /* mean thickness scale (m) */
  Vec       S;                /* source at the faces (N/m^2), a global vector of grid->dau */
  Vec       Uex;              /* exact face velocities */
  PetscReal plastic_fraction; /* cells where the exact state is plastic: P / (2 Delta) < zeta_0 */
} MMS;

/* Exact velocity and mean thickness at a point. */
PETSC_INTERN void MMSExact(const MMS *, Grid, PetscReal x, PetscReal y, PetscReal *u, PetscReal *v, PetscReal *h);
/* Sets the cell fields to the exact ice (N = 1) and builds the source and exact velocity. */
PETSC_INTERN PetscErrorCode MMSSetUp(MMS *, Grid, const Rheology *, Forcing, PetscBool advection, Vec cell);
/* Relative L2 error of U against the exact face velocities (faces inside the domain). */
PETSC_INTERN PetscErrorCode MMSError(MMS *, Grid, Vec U, PetscReal *err);
/* The error of U and the plastic fraction: into the JSON summary and printed. */
PETSC_INTERN PetscErrorCode MMSWriteSummary(MMS *, Grid, Vec U, JSONWriter *);
PETSC_INTERN PetscErrorCode MMSDestroy(MMS *);

#endif
