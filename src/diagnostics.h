/* Conservation and sanity checks, and the figures a run reports. */
#ifndef ICEPIC_DIAGNOSTICS_H
#define ICEPIC_DIAGNOSTICS_H

#include "grid.h"
#include "particles.h"
#include "output.h"
#include "checkpoint.h"

typedef struct _n_Diagnostics *Diagnostics; /* the body: src/diagnostics_impl.h */

PETSC_INTERN PetscErrorCode DiagnosticsCreate(MPI_Comm, Diagnostics *);
PETSC_INTERN PetscErrorCode DiagnosticsSetFromOptions(Diagnostics);
PETSC_INTERN PetscErrorCode DiagnosticsDestroy(Diagnostics *);
/* The scalars a checkpoint carries: the initial mass and the largest grid mass error so far. */
PETSC_INTERN PetscErrorCode DiagnosticsStateItems(Diagnostics, StateItem s[], PetscInt *n);
/* After each P2G: grid mass against the ice mass the run should hold, within mass_tol, or an error. */
PETSC_INTERN PetscErrorCode DiagnosticsCheckMass(Diagnostics, Grid, PetscReal expected, Vec cell, PetscReal rho_i);
/* Keeps the start for -check_return_to_start; exact_N (nx ny cell values, or NULL) replaces its
 * concentration when the ice came from a file. */
PETSC_INTERN PetscErrorCode DiagnosticsSaveStart(Diagnostics, Grid, Vec cell, const PetscReal *exact_N);
/* Concentration errors against the start (relative L1, L2, Linf), the mean displacement of the
 * N = 1/2 edge (area of the symmetric difference over the initial edge length, m), area and mass ratios. */
PETSC_INTERN PetscErrorCode DiagnosticsReturnToStart(Diagnostics, Grid, Vec cell);
/* Maximum face speed, kinetic energy and mean velocity (cell-centred averages). */
/* Kinetic energy (with the snow: rho_s times the snow field's volume per area, or without one the uniform load
 * rho_s h_s per unit concentration), mean, max and rms speeds. */
PETSC_INTERN PetscErrorCode DiagnosticsVelocity(Diagnostics, Grid, Vec U, Vec cell, PetscReal snow_load, PetscReal rho_s,
                                                Vec snow);
/* Its part of the run summary: with a JSONWriter the run's figures (mass, speeds, kinetic energy, the Courant peak,
 * -check_return_to_start's errors), otherwise its lines of the text summary (the return to the start, the maxima). */
PETSC_INTERN PetscErrorCode DiagnosticsView(Diagnostics, JSONWriter *);

/* What the driver reads and sets: the checks it hands to the momentum solve (-check_speed_factor, -check_ringing,
 * -check_snes_its_max), the initial ice mass (kg) and the largest relative grid mass error so far, the latest kinetic
 * energy (J) and rms ice speed (m/s), the latest maximum mean thickness (m) and ice speed (m/s), and the start's cell
 * fields that -check_return_to_start keeps (NULL without it), which a checkpoint carries. */
PETSC_INTERN PetscErrorCode DiagnosticsGetChecks(Diagnostics, PetscReal *speed_factor, PetscBool *ringing, PetscInt *its_max);
PETSC_INTERN PetscErrorCode DiagnosticsSetInitialMass(Diagnostics, PetscReal);
PETSC_INTERN PetscErrorCode DiagnosticsGetMass(Diagnostics, PetscReal *initial, PetscReal *err_max);
PETSC_INTERN PetscErrorCode DiagnosticsGetEnergy(Diagnostics, PetscReal *kinetic_energy, PetscReal *rms_ice_speed);
PETSC_INTERN PetscErrorCode DiagnosticsGetMaxima(Diagnostics, PetscReal *max_h, PetscReal *max_ice_speed);
PETSC_INTERN PetscErrorCode DiagnosticsGetStart(Diagnostics, Vec *cell0);

/* The run's peaks (the largest mean thickness and when) from the figures of the state at time t: each recorded state,
 * the start's and each accepted step's. */
PETSC_INTERN PetscErrorCode DiagnosticsRecordPeaks(Diagnostics, PetscReal t);
/* After a step of dt at time t: the ice Courant number max |u_ice| dt / min(dx, dy) against -check_courant_max. */
PETSC_INTERN PetscErrorCode DiagnosticsCheckCourant(Diagnostics, Grid, PetscReal dt, PetscReal t);

#endif
