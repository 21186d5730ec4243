/* The grid's private part: what its options set up, and the writable handle its life cycle uses. Included by grid.c
 * only. */
#ifndef ICEPIC_GRID_IMPL_H
#define ICEPIC_GRID_IMPL_H

#include "grid.h"

struct _n_GridSettings {
  char          mask_file[PETSC_MAX_PATH_LEN]; /* -grid_mask_file: 0 sea, 1 land per cell, north row first */
  PetscInt      land_rim;                      /* -grid_land_rim: the outer rows and columns of cells that are land */
  GridPartition partition;                     /* -grid_partition: how the ranks share the cells */
  PetscBool    *land;                          /* the arrays the body shows read-only, owned here */
  PetscMPIInt  *colx, *rowy;
};

/* The body as grid.c writes it in GridCreate(), GridSetFromOptions(), GridSetUp() and GridDestroy(). */
typedef struct _n_Grid *GridBody;

#endif
