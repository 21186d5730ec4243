/* What the unit tests share: each check prints one verdict line (compared by petscdiff), and a
 * failed check also prints its value and counts towards a non-zero exit. */
#ifndef ICEPIC_UNIT_H
#define ICEPIC_UNIT_H

#include <petsc.h>

static inline PetscErrorCode Report(PetscBool pass, const char what[], PetscReal value, PetscReal tol, PetscInt *failures)
{
  PetscFunctionBeginUser;
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s %s\n", pass ? "pass:" : "FAIL:", what));
  if (!pass) {
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "      value %g, tolerance %g\n", (double)value, (double)tol));
    (*failures)++;
  }
  PetscFunctionReturn(0);
}

#endif
