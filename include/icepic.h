/* IcePIC: a particle-in-cell sea-ice dynamics solver on PETSc.
 *
 * The public API is a handful of calls around one opaque object, in PETSc's life cycle:
 *   IcePICInitialize -> IcePICCreate -> IcePICSetFromOptions -> IcePICSetUp -> IcePICRun
 *   -> IcePICDestroy -> IcePICFinalize
 * Every setting is a PETSc option; run `icepic -help` to list them with their units. */
#ifndef ICEPIC_H
#define ICEPIC_H

#include <petsc.h>

typedef struct _p_IcePIC *IcePIC;

/* Registers log stages and events; call once after PetscInitialize(). */
PETSC_EXTERN PetscErrorCode IcePICInitialize(void);
PETSC_EXTERN PetscErrorCode IcePICFinalize(void);

PETSC_EXTERN PetscErrorCode IcePICCreate(MPI_Comm, IcePIC *);
PETSC_EXTERN PetscErrorCode IcePICSetFromOptions(IcePIC);
PETSC_EXTERN PetscErrorCode IcePICSetUp(IcePIC);
PETSC_EXTERN PetscErrorCode IcePICRun(IcePIC);
PETSC_EXTERN PetscErrorCode IcePICDestroy(IcePIC *);

/* A run stopped by SIGTERM or SIGINT ends cleanly, its checkpoint written, with this exit status, which no PETSc error
 * code takes (they stay below PETSC_ERR_MAX_VALUE, 100): a crash (PETSc's PETSC_ERR_SIG, 59) never reads as an
 * interruption. */
#define ICEPIC_EXIT_INTERRUPTED 100
/* The exit status a run that did not fail ends with: 0, or ICEPIC_EXIT_INTERRUPTED. */
PETSC_EXTERN PetscErrorCode IcePICGetExitCode(IcePIC, int *);

#endif
