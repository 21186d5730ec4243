/* The probes' private header: their body, for probes.c alone. */
#ifndef ICEPIC_PROBES_IMPL_H
#define ICEPIC_PROBES_IMPL_H

#include "probes.h"

struct _n_Probes {
  MPI_Comm   comm;
  PetscInt   n;
  char      *names[PROBE_MAX];
  PetscReal  x[PROBE_MAX], y[PROBE_MAX]; /* m */
  TextFile   csv;                        /* P_probes.csv, opened when the run starts */
  PetscBool  tide;                       /* the columns of the tide model too */
  PetscReal  last[PROBE_MAX][PROBE_FIELDS];
  PetscReal *hist; /* rank 0: per record, t and each probe's fields, for the HDF5 file */
  PetscInt   nrec, cap;
};

#endif
