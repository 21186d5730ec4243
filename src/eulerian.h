/* The Eulerian baseline: first-order upwind finite-volume advection of the ice mass M and
 * concentration N on the same C-grid, the method the paper's PIC improves on (Sec. 1). Selected by
 * -transport upwind; the particles then only provide the initial state. */
#ifndef ICEPIC_EULERIAN_H
#define ICEPIC_EULERIAN_H

#include "grid.h"

typedef enum { TRANSPORT_PIC, TRANSPORT_UPWIND, TRANSPORT_NONE } TransportType;
PETSC_INTERN const char *const TransportTypes[];

/* Advances M and N of the cell fields (a global vector of grid->dac) by dt with the face velocities
 * U, sub-stepping so that the Courant number stays at most 1, then sets h_i = M/(rho_i N) with N
 * capped at nmax. Adds the mass that left through open sides to *mass_lost (kg). */
PETSC_INTERN PetscErrorCode EulerianAdvect(Grid, Vec cell, Vec U, PetscReal dt, PetscReal rho_i, PetscReal nmax,
                                           PetscReal *mass_lost);

#endif
