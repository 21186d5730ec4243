/* Probes: time series of the ice at named points (a platform, a port), interpolated from the grid.
 * Created only when a scene names points (-probe_lonlat or -probe_xy). */
#ifndef ICEPIC_PROBES_H
#define ICEPIC_PROBES_H

#include "grid.h"
#include "tide.h"
#include "output.h"

#define PROBE_MAX 16
#define PROBE_FIELDS                                                                                                             \
  9 /* mean thickness h = M / rho_i (m), N, h_i (m), u, v, speed (m/s), and with a tide eta (m), u_w, v_w (m/s) */

typedef struct _n_Probes *Probes; /* the body: src/probes_impl.h */

/* Reads the probe options; *probes stays NULL when the scene names none. */
PETSC_INTERN PetscErrorCode ProbesCreate(MPI_Comm, Grid, PetscBool tide, Probes *);
/* Creates <prefix>_probes.csv (at the start of the run, once the options are known to be valid); closes it, checked. */
PETSC_INTERN PetscErrorCode ProbesOpen(Probes, const char prefix[]);
PETSC_INTERN PetscErrorCode ProbesClose(Probes);
/* Appends one row per probe to <prefix>_probes.csv at time t (s); tide_da and tide_X are the tide
 * model's (eta, u, v at the nodes), or NULL. */
PETSC_INTERN PetscErrorCode ProbesRecord(Probes, Grid, PetscReal t, Vec cell, Vec U, PetscReal rho_i, DM tide_da, Vec tide_X);
/* Writes each probe's series into /probes/<name> of the HDF5 file: (records, 1 + PROBE_FIELDS) with
 * the columns of the CSV file (time, then the fields). */
PETSC_INTERN PetscErrorCode ProbesWriteHDF5(Probes, Output);
PETSC_INTERN PetscErrorCode ProbesDestroy(Probes *);

#endif
