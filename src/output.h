/* Output: grid and particle fields in HDF5 (PetscViewerHDF5), an XDMF index for ParaView, and a
 * machine-readable JSON run summary. The layout is documented in the README. */
#ifndef ICEPIC_OUTPUT_H
#define ICEPIC_OUTPUT_H

#include "grid.h"
#include "particles.h"
#include "files.h"

typedef struct _n_Output *Output; /* the body: src/output_impl.h */

PETSC_INTERN PetscErrorCode OutputCreate(MPI_Comm, Output *);
PETSC_INTERN PetscErrorCode OutputSetFromOptions(Output);
PETSC_INTERN PetscErrorCode OutputSetUp(Output, Grid);
/* The prescribed face fields (borrowed, current at each output; NULL where the scene has none), written with each step
 * under -output_forcing. */
PETSC_INTERN PetscErrorCode OutputSetForcing(Output, Vec air, Vec water, Vec tilt);
/* The snow field the particles carry (a borrowed global vector of snow volume per area of cell): each record then holds
 * the snow thickness on the ice h_s = V_s / N, and the particles' records their snow. */
PETSC_INTERN PetscErrorCode OutputSetSnow(Output, Vec snow);
/* The time axis's units: seconds since start_date in calendar (CF names), or plain seconds with start_date NULL. */
PETSC_INTERN PetscErrorCode OutputSetDates(Output, const char start_date[], const char calendar[]);
/* Creates the HDF5 file, marked status "running", and an empty XDMF index. Called once the options are known to be
 * valid and the run starts, so that a mistyped option or -help never truncates an earlier run's files. The earlier
 * run's P.xmf and P.h5 go first, and the new file takes its name only once it is marked: a kill leaves either no HDF5
 * file or one that says "running", but for the moments before the first removal, when it leaves the earlier run's
 * files whole (the summary already says "running"), and between the two removals, when it leaves the earlier run's
 * whole file and no index. */
PETSC_INTERN PetscErrorCode OutputOpen(Output, Grid);
/* Marks the HDF5 file with the run's final status; "completed" also sets the attribute complete = 1. */
PETSC_INTERN PetscErrorCode OutputSetStatus(Output, const char status[]);
PETSC_INTERN PetscErrorCode OutputDestroy(Output *);
/* The run's prefix (-output_prefix), the simulated seconds between outputs (0: the start and the end only), and the
 * whole output steps written so far. */
PETSC_INTERN PetscErrorCode OutputGetPrefix(Output, const char **);
PETSC_INTERN PetscErrorCode OutputGetInterval(Output, PetscReal *);
PETSC_INTERN PetscErrorCode OutputGetCount(Output, PetscInt *);
/* The text summary's line that names the run's files. */
PETSC_INTERN PetscErrorCode OutputView(Output);
/* Writes the fields of one output step at time t; the step counts once OutputEndStep() has run. */
PETSC_INTERN PetscErrorCode OutputWrite(Output, Grid, Particles, Vec cell, Vec U, PetscReal rho_i, PetscReal t);
/* Ends the step OutputWrite() began: /fields@steps and time_last say it is whole, the file is flushed, and only then
 * the XDMF index lists it. A kill at any moment leaves the file with every step the index lists. */
PETSC_INTERN PetscErrorCode OutputEndStep(Output, Grid, PetscReal t);

/* A 1D profile of n values (held on every rank) into group/name of the HDF5 file, at the latest
 * output step; with steady, once and without a time dimension. */
PETSC_INTERN PetscErrorCode OutputWriteProfile(Output, const char group[], const char name[], PetscInt n, const PetscReal v[],
                                               PetscBool steady);

/* A table of nrows x ncols values (held on rank 0) into group/name of the HDF5 file, once. */
PETSC_INTERN PetscErrorCode OutputWriteTable(Output, const char group[], const char name[], PetscInt nrows, PetscInt ncols,
                                             const PetscReal v[]);

/* A JSON object written by rank 0, one "key": value (a number, an array of numbers, a string) per call. */
typedef struct {
  TextFile  f;
  PetscBool first;
} JSONWriter;
PETSC_INTERN PetscErrorCode OutputJSONOpen(Output, JSONWriter *);
PETSC_INTERN PetscErrorCode OutputJSONInt(JSONWriter *, const char key[], PetscInt v);
PETSC_INTERN PetscErrorCode OutputJSONReal(JSONWriter *, const char key[], PetscReal v);
/* An array of n numbers, v[0], v[stride], ... */
PETSC_INTERN PetscErrorCode OutputJSONRealArray(JSONWriter *, const char key[], PetscInt n, PetscInt stride, const PetscReal v[]);
PETSC_INTERN PetscErrorCode OutputJSONString(JSONWriter *, const char key[], const char v[]);
PETSC_INTERN PetscErrorCode OutputJSONClose(JSONWriter *);

#endif
