static const char help[] = "Unit tests of the Gaussian kernel (Eqs. 7, 13, 14): separability, normalisation, truncation.\n";

#include <petsc.h>
#include "unit.h"
#include "interp.h"

int main(int argc, char **argv)
{
  PetscInt  failures = 0;
  PetscReal dx = 400.0, h0 = 400.0, support = 3.0, wx[16], wy[16], err = 0, sum = 0;
  PetscReal px = 1234.5, py = 987.25; /* a particle inside cell (3, 2) */

  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
  /* separable product against the full 2D Gaussian exp(-|r|^2/h0^2) on a 7 x 7 stencil */
  KernelWeights1D((3 - 3 + 0.5) * dx, dx, 7, px, h0, support, wx);
  KernelWeights1D((2 - 3 + 0.5) * dx, dx, 7, py, h0, support, wy);
  for (PetscInt b = 0; b < 7; b++)
    for (PetscInt a = 0; a < 7; a++) {
      PetscReal X = (a + 0.5) * dx, Y = (b - 1 + 0.5) * dx, r2 = (X - px) * (X - px) + (Y - py) * (Y - py);
      PetscReal full =
          (PetscAbsReal(X - px) <= support * h0 && PetscAbsReal(Y - py) <= support * h0) ? PetscExpReal(-r2 / (h0 * h0)) : 0.0;
      err = PetscMax(err, PetscAbsReal(wx[a] * wy[b] - full));
      sum += wx[a] * wy[b] * dx * dx / (PETSC_PI * h0 * h0);
    }
  PetscCall(
      Report((PetscBool)(err < 1e-14), "separable weights equal the 2D Gaussian (max abs diff < 1e-14)", err, 1e-14, &failures));
  /* with h0 = dx the node sum of W dx dy is 1 within a few 1e-4 (the notes quote 1.0002) */
  PetscCall(Report((PetscBool)(PetscAbsReal(sum - 1.0) < 5e-4), "sum of W dx dy over a 7x7 stencil is 1 within 5e-4", sum - 1.0,
                   5e-4, &failures));
  /* the truncation radius: W(3 h0) / W(0) = e^-9, and zero beyond */
  KernelWeights1D(0.0, 0.5 * h0, 8, 0.0, h0, support, wx);
  PetscCall(Report((PetscBool)(PetscAbsReal(wx[6] / wx[0] - PetscExpReal(-9.0)) < 1e-15), "W(3 h0)/W(0) = exp(-9)", wx[6] / wx[0],
                   1e-15, &failures));
  PetscCall(Report((PetscBool)(wx[7] == 0.0), "W is zero beyond the support radius", wx[7], 0.0, &failures));
  /* symmetry: a particle on a node gives mirror-equal weights */
  KernelWeights1D(-3 * dx, dx, 7, 0.0, h0, support, wx);
  PetscCall(Report((PetscBool)(PetscAbsReal(wx[0] - wx[6]) <= 1e-14 * wx[3] && PetscAbsReal(wx[1] - wx[5]) <= 1e-14 * wx[3] &&
                               PetscAbsReal(wx[2] - wx[4]) <= 1e-14 * wx[3]),
                   "weights are symmetric about the particle (within 1e-14: the recurrence rounds)", 0, 0, &failures));
  PetscCheck(!failures, PETSC_COMM_WORLD, PETSC_ERR_PLIB, "%" PetscInt_FMT " kernel check(s) failed", failures);
  PetscCall(PetscFinalize());
  return 0;
}

/*TEST

  test:
    suffix: 1

TEST*/
