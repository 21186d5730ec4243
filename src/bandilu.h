/* An incomplete LU factorisation of a matrix in 2 x 2 blocks (SeqBAIJ, block size 2) whose fill level varies by
 * block row. ILU(k) spends the same fill on every row; where the ice is weak the momentum rows are nearly
 * diagonal and ILU(0) is close to exact, where it is strong they need ILU(4). One factorisation with a level a
 * row does what one additive Schwarz block a band did, without the copies of the blocks and their overlaps. */
#ifndef ICEPIC_BANDILU_H
#define ICEPIC_BANDILU_H

#include <petscpc.h>

#define BANDILU_LEVEL_MAX 20

/* The PC type, registered by PCBandILURegister() (IcePICInitialize() calls it) in real double-precision builds. Set
 * by name (-pc_type bandilu, -sub_pc_type bandilu) it puts -pc_bandilu_level on every row, or with
 * -pc_bandilu_auto_tol tol gives each block row the level its coupling asks for, at most -pc_bandilu_level: with
 * q = |D^-1| sum |A_rc| over the row's blocks, the least level whose first dropped fill, about q^(level+1), is at
 * most tol. */
#define PCBANDILU "bandilu"
PETSC_INTERN PetscErrorCode PCBandILURegister(void);

/* The levels of a PCBANDILU: level[r] the fill level of block row r, 0 <= level[r] <= BANDILU_LEVEL_MAX, for the
 * nrows block rows of the matrix. A later set-up factorises anew. */
PETSC_INTERN PetscErrorCode PCBandILUSetLevels(PC pc, PetscInt nrows, const PetscInt level[]);

/* The level of every block row of a PCBANDILU (not yet set up) that was given no levels a row, and the cap of
 * -pc_bandilu_auto_tol's: -pc_bandilu_level, which this sets the default of. */
PETSC_INTERN PetscErrorCode PCBandILUSetUniformLevel(PC pc, PetscInt level);
/* Whether a PCBANDILU keeps its factors L and U in single precision (the default; -pc_bandilu_single), the pivots'
 * inverses and all arithmetic in double. A later set-up factorises anew. */
PETSC_INTERN PetscErrorCode PCBandILUSetSingle(PC pc, PetscBool single);

/* Makes pc (not yet set up) this factorisation of its preconditioning matrix with the given levels: PCSetType() to
 * PCBANDILU and PCBandILUSetLevels(). */
PETSC_INTERN PetscErrorCode PCSetBandILU(PC pc, PetscInt nrows, const PetscInt level[]);

#endif
