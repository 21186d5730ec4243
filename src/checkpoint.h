/* Checkpoint and restart: the state the next step reads, written every -checkpoint_interval seconds of simulated
 * time and at the end to <output_prefix>_checkpoint.h5 (through a temporary name and a rename, so that a kill during
 * a write keeps the previous checkpoint), and read back with -restart_file. */
#ifndef ICEPIC_CHECKPOINT_H
#define ICEPIC_CHECKPOINT_H

#include <petscsys.h>

/* One scalar of the run's state that a checkpoint carries, by name: each module lists its own (MomentumStateItems(), ...),
 * and the checkpoint writes and reads the list without knowing the modules' fields. */
typedef struct {
  const char   *name;
  PetscDataType type; /* PETSC_INT or PETSC_REAL */
  void         *v;
} StateItem;
#define STATE_ITEMS_MAX 32
/* Appends an item to the list s of *n items. */
static inline PetscErrorCode StateItemAdd(StateItem s[], PetscInt *n, const char name[], PetscDataType type, void *v)
{
  PetscFunctionBeginUser;
  PetscCheck(*n < STATE_ITEMS_MAX, PETSC_COMM_SELF, PETSC_ERR_PLIB, "More than %d checkpoint state items", STATE_ITEMS_MAX);
  s[*n].name = name, s[*n].type = type, s[*n].v = v, (*n)++;
  PetscFunctionReturn(0);
}

typedef struct _n_Checkpoint *Checkpoint; /* the body: src/checkpoint_impl.h */

/* Reads the options; *ckpt stays NULL when the run neither writes nor reads a checkpoint. */
PETSC_INTERN PetscErrorCode CheckpointCreate(MPI_Comm, const char prefix[], Checkpoint *);
PETSC_INTERN PetscErrorCode CheckpointCreateForced(MPI_Comm, const char prefix[], Checkpoint *);
PETSC_INTERN PetscErrorCode CheckpointDestroy(Checkpoint *);
/* Whether the run continues a checkpoint (-restart_file), and the checkpoint this run writes. */
PETSC_INTERN PetscErrorCode CheckpointIsRestart(Checkpoint, PetscBool *);
PETSC_INTERN PetscErrorCode CheckpointGetPath(Checkpoint, const char **);

/* checkpoint_options.c: whether an option may differ between a run and its restart (the solvers, the end, the output,
 * the checks, logging), and the refusal of a restart whose options change the physics, naming the first that does. */
PETSC_INTERN PetscBool      CheckpointOptionMayChange(const char *name);
PETSC_INTERN PetscErrorCode CheckpointOptionsCompare(MPI_Comm, const char file[], const char *saved);

#endif
