/* Diagnostics of the ridging test (Sec. 4 of the paper): the thickness profile averaged across
 * the wind, against the analytic steady profile derived from Eq. 2 (docs/ridging.md). Kept only
 * with -ridging_check, a NULL handle otherwise (every call takes NULL and does nothing); the wind must blow along a grid
 * axis, from either side: the profile runs along the wind, averaged across it. */
#ifndef ICEPIC_RIDGING_H
#define ICEPIC_RIDGING_H

#include "grid.h"
#include "rheology.h"
#include "forcing.h"
#include "output.h"
#include "checkpoint.h"

typedef struct _n_Ridging *Ridging; /* the body: src/ridging_impl.h */

PETSC_INTERN PetscErrorCode RidgingCreate(MPI_Comm, Ridging *);
PETSC_INTERN PetscErrorCode RidgingSetFromOptions(Ridging);
/* Whether the scene asked for the test (-ridging_check): without it the driver destroys the object and holds NULL. */
PETSC_INTERN PetscErrorCode RidgingIsEnabled(Ridging, PetscBool *);
PETSC_INTERN PetscErrorCode RidgingSetUp(Ridging, Grid, const Rheology *, Forcing, PetscReal t0);
/* Creates P_profile.csv and P_history.csv (at the start of the run, once the options are known to be valid). */
PETSC_INTERN PetscErrorCode RidgingOpen(Ridging, const char prefix[]);
/* Closes them, checked. */
PETSC_INTERN PetscErrorCode RidgingClose(Ridging);
/* At every output: the profile into P_profile.csv; every step: kinetic energy and ridge height history. */
PETSC_INTERN PetscErrorCode RidgingProfile(Ridging, Grid, Vec cell, PetscReal rho_i, PetscReal t, PetscBool write);
PETSC_INTERN PetscErrorCode RidgingHistory(Ridging, PetscReal t, PetscReal ke);
/* At every output: the step's profile (made by RidgingProfile()) into /ridging of the HDF5 file, and with first the
 * analytic one. */
PETSC_INTERN PetscErrorCode RidgingWriteOutput(Ridging, Output, PetscBool first);
/* At the end: errors against the analytic profile, ridge height and length, checked against the tolerances. */
PETSC_INTERN PetscErrorCode RidgingFinal(Ridging, Grid, Vec cell, PetscReal rho_i);
/* Why the final figures miss the tolerances given, or an empty string when they meet them (or there is no check). */
PETSC_INTERN PetscErrorCode RidgingVerdict(Ridging, char why[], size_t len);
/* Its figures in the run's JSON summary. */
PETSC_INTERN PetscErrorCode RidgingWriteSummary(Ridging, JSONWriter *);
PETSC_INTERN PetscErrorCode RidgingDestroy(Ridging *);
/* The scalars a checkpoint carries: the peak kinetic energy and the steady time so far; nothing without the test. */
PETSC_INTERN PetscErrorCode RidgingStateItems(Ridging, StateItem s[], PetscInt *n);

#endif
