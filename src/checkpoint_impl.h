/* The checkpoint's private header: its body, for checkpoint.c alone. */
#ifndef ICEPIC_CHECKPOINT_IMPL_H
#define ICEPIC_CHECKPOINT_IMPL_H

#include "checkpoint.h"

struct _n_Checkpoint {
  MPI_Comm  comm;
  PetscReal interval;                    /* -checkpoint_interval: s of simulated time between checkpoints; 0: none */
  char      restart[PETSC_MAX_PATH_LEN]; /* -restart_file: continue from this checkpoint; empty: start afresh */
  char      path[PETSC_MAX_PATH_LEN];    /* the checkpoint this run writes */
  char      prefix[PETSC_MAX_PATH_LEN];  /* this run's -output_prefix as an absolute path, which its checkpoints name */
  PetscReal next;                        /* simulated time of the next checkpoint (s) */
  PetscInt  written;
  PetscReal time_last; /* simulated time of the last checkpoint written (s); -1: none */
  PetscBool inexact;   /* -restart_inexact: restart an integrator whose state the file does not hold */
  PetscInt  keep;      /* -checkpoint_keep: the last this many checkpoints are kept by time as well; 0: the latest only */
  char    **kept;      /* rank 0: the timed names this run wrote, oldest first (keep of them) */
  PetscInt  nkept;
};

#endif
