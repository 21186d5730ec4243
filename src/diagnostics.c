#include "diagnostics.h"
#include "options.h"
#include "log.h"

PetscErrorCode DiagnosticsCreate(MPI_Comm comm, Diagnostics *diag)
{
  Diagnostics d;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&d));
  d->comm     = comm;
  d->mass_tol = 1e-12;
  *diag       = d;
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsSetFromOptions(Diagnostics d)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(d->comm, "check_", "Checks: conservation and sanity, enforced every step", NULL);
  PetscCall(PetscOptionsReal("-mass_tol", "Largest relative difference between grid and particle ice mass (1), in (0, 1]", NULL,
                             d->mass_tol, &d->mass_tol, NULL));
  PetscOptionsEnd();
  PetscCall(OptionsCheckReal(d->comm, "check_mass_tol", "(relative)", d->mass_tol, 0.0, 1.0, RANGE_LO_OPEN));
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsCheckMass(Diagnostics d, Grid g, Particles p, Vec cell, PetscReal rho_i)
{
  PetscReal sumM, maxM, err;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_CHECK, 0, 0, 0, 0));
  PetscCall(VecStrideNorm(cell, 0, NORM_1, &sumM)); /* M >= 0: the 1-norm is the sum */
  PetscCall(VecStrideMax(cell, 0, NULL, &maxM));
  d->mass_grid    = sumM * g->dx * g->dy;
  d->max_h        = maxM / rho_i;
  err             = PetscAbsReal(d->mass_grid - p->mass) / p->mass;
  d->mass_err_max = PetscMax(d->mass_err_max, err);
  PetscCheck(!PetscIsInfOrNanReal(d->mass_grid), d->comm, PETSC_ERR_FP, "The grid ice mass is not finite");
  PetscCheck(err <= d->mass_tol, d->comm, PETSC_ERR_PLIB,
             "Grid ice mass %.15g kg differs from particle mass %.15g kg by %g (relative), more than -check_mass_tol %g",
             (double)d->mass_grid, (double)p->mass, (double)err, (double)d->mass_tol);
  PetscCall(PetscLogEventEnd(EV_CHECK, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsVelocity(Diagnostics d, Vec U)
{
  PetscFunctionBeginUser;
  PetscCall(VecNorm(U, NORM_INFINITY, &d->max_speed));
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsDestroy(Diagnostics *diag)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(*diag));
  PetscFunctionReturn(0);
}
