/* Gridded, time-varying fields from netCDF files (CF conventions): the wind, the ocean current, the sea-surface
 * height and the initial ice of a real scene. A file's grid is regular in longitude and latitude (either order of
 * either axis, longitudes in -180..180 or 0..360, a global one wrapping) or in the model's own x and y (m or km);
 * values are interpolated bilinearly in space to the points a rank asks for and linearly in time between the two
 * records about the time asked, which are the only ones held. Every rank opens the file itself and reads only the
 * box of each record that its points need; every failure is agreed by all ranks and names the file, the variable
 * and what is wrong. */
#ifndef ICEPIC_GRIDDED_H
#define ICEPIC_GRIDDED_H

#include "grid.h"
#include "clock.h"

typedef struct _n_Gridded *Gridded;

/* What a quantity's variables may be: the units accepted (a factor to SI for each), for the messages its name. */
typedef enum { GRIDDED_VELOCITY, GRIDDED_LENGTH, GRIDDED_FRACTION } GriddedQuantity;

/* Opens file (named by option, e.g. "-forcing_wind_file") for the nvar variables vars (1 or 2), each (time, y, x) or
 * (y, x) for a field constant in time, of the quantity q; a dated file needs the clock's -start_date and calendar. */
PETSC_INTERN PetscErrorCode GriddedOpen(MPI_Comm comm, const char option[], const char file[], PetscInt nvar, char *const vars[],
                                        GriddedQuantity q, const RunClock *clock, Grid g, Gridded *gd);
/* The n points (m, in the grid's frame) where variable var is wanted on this rank; need[k] false where any value will
 * do (land, or a point outside the domain): a point with no valid value around it is refused only where it is needed.
 * A point the file's grid does not cover is refused. Collective. */
PETSC_INTERN PetscErrorCode GriddedSetPoints(Gridded gd, PetscInt var, PetscInt n, const PetscReal x[], const PetscReal y[],
                                             const PetscBool need[]);
/* Refuses a time axis that does not cover [t0, t1] (s on the run's clock). */
PETSC_INTERN PetscErrorCode GriddedCheckTimes(Gridded gd, PetscReal t0, PetscReal t1);
/* The values of variable var at its points at time t (s), into v[n] (SI units). Collective. */
PETSC_INTERN PetscErrorCode GriddedEvaluate(Gridded gd, PetscReal t, PetscInt var, PetscReal v[]);
PETSC_INTERN PetscErrorCode GriddedDestroy(Gridded *gd);
/* Whether path holds netCDF (classic, 64-bit offset, CDF-5, or netCDF-4/HDF5), by its first bytes. */
PETSC_INTERN PetscErrorCode GriddedIsNetCDF(MPI_Comm comm, const char path[], PetscBool *is);
/* Whether the netCDF file path has a variable var (rank 0 looks; false for a file it cannot open). Collective. */
PETSC_INTERN PetscErrorCode GriddedHasVariable(MPI_Comm comm, const char path[], const char var[], PetscBool *has);

#endif
