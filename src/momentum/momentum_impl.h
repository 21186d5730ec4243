/* The momentum module's private header: what its files share (src/momentum/). */
#ifndef ICEPIC_MOMENTUM_IMPL_H
#define ICEPIC_MOMENTUM_IMPL_H

#include "stencil.h"
#include "../options.h"
#include "../log.h"
#include "../bandilu.h"
#include <stdint.h>

/* Whether -momentum_mat_type is a storage in 2 x 2 blocks: baij, seqbaij or mpibaij (the only such the check admits). */
static inline PetscBool MomentumStorageBlocked(Momentum m)
{
  return (PetscBool)(strstr(m->opt.mat_type, "baij") != NULL);
}

/* One matrix row gathered over its stencil box (5 x 5 nodes, 2 components, about the row's node),
 * so that each entry goes into the matrix once, in the order of the local indices. */
#define ROW_BOX 50
typedef struct {
  PetscInt  i, j;   /* the row's node */
  PetscBool out;    /* a column fell outside the box: an assembly bug, reported by NodeInsert() */
  uint32_t  blocks; /* bit b: the row touched a column of box node b (5 dj + di, offsets + 2 from the row's) */
  PetscReal val[ROW_BOX];
} RowBuilder;

static inline void RowBegin(RowBuilder *rb, PetscInt i, PetscInt j)
{
  rb->i      = i;
  rb->j      = j;
  rb->out    = PETSC_FALSE;
  rb->blocks = 0;
  memset(rb->val, 0, sizeof(rb->val));
}

static inline void RowAdd(RowBuilder *rb, PetscInt i, PetscInt j, PetscInt c, PetscReal v)
{
  PetscInt di = i - rb->i + 2, dj = j - rb->j + 2, k = 2 * (5 * dj + di) + c;
  if (di < 0 || di > 4 || dj < 0 || dj > 4) {
    rb->out = PETSC_TRUE;
    return;
  }
  rb->blocks |= (uint32_t)1 << (k >> 1);
  rb->val[k] += v;
}

/* Index of component c at node (i, j) in the ghosted local vector of the velocity DMDA. */
#define LIDX(m, i, j, c) ((((j) - (m)->patch.gys) * (m)->patch.gxm + ((i) - (m)->patch.gxs)) * 2 + (c))

/* residual.c, jacobian.c: the TS callbacks */
PETSC_INTERN PetscErrorCode MomentumFormIFunctionLocal(DMDALocalInfo *, PetscReal, FaceField **, FaceField **, FaceField **,
                                                       void *);
PETSC_INTERN PetscErrorCode MomentumFormIJacobianLocal(DMDALocalInfo *, PetscReal, FaceField **, FaceField **, PetscReal, Mat,
                                                       Mat, void *);
/* scales.c */
PETSC_INTERN PetscErrorCode MomentumForceScales(Momentum, PetscReal *, PetscReal *, PetscReal[2], PetscReal *);
/* matrix.c */
PETSC_INTERN PetscErrorCode MomentumCreateMatrix(Momentum, Mat *);
PETSC_INTERN PetscErrorCode MomentumBAIJParts(Mat, Mat[2], const PetscInt **);
PETSC_INTERN PetscErrorCode MomentumNodeInsert(Momentum, const RowBuilder *, const RowBuilder *, Mat, PetscScalar *const[2]);
/* dual.c */
PETSC_INTERN void           MomentumDualReset(Momentum, DMDALocalInfo *, FaceField **);
PETSC_INTERN PetscErrorCode MomentumDualUpdate(SNESLineSearch, Vec, Vec, Vec, PetscBool *, PetscBool *, void *);
PETSC_INTERN PetscErrorCode MomentumDualPreStage(TS, PetscReal);
/* pc.c */
PETSC_INTERN PetscErrorCode MomentumASMSubdomains(Momentum, KSP);
PETSC_INTERN PetscErrorCode MomentumILUDefaults(Momentum, KSP);
PETSC_INTERN PetscErrorCode MomentumIterationStartSetUp(Momentum, SNES);
PETSC_INTERN PetscErrorCode MomentumInnerSolversCount(Momentum, SNES);
PETSC_INTERN PetscErrorCode MomentumOperatorMult(Mat, Vec, Vec);
PETSC_INTERN PetscErrorCode MomentumHelpBlocks(Momentum, KSP);
/* mg.c */
PETSC_INTERN PetscErrorCode MomentumMGSetUp(Momentum, KSP);

#endif
