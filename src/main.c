static const char help[] = "IcePIC: modified particle-in-cell sea-ice dynamics (Wang, Ji, Shen & Yue 2005).\n"
                           "Usage: mpiexec -n <ranks> icepic -options_file options/<scene>.opts [-option value ...]\n\n";

#include <icepic.h>

int main(int argc, char **argv)
{
  IcePIC    icepic;
  PetscBool help_only;
  int       code = 0;

  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
  PetscCall(IcePICInitialize());
  PetscCall(PetscOptionsHasName(NULL, NULL, "-help", &help_only));
  PetscCall(IcePICCreate(PETSC_COMM_WORLD, &icepic));
  PetscCall(IcePICSetFromOptions(icepic));
  /* set-up runs under -help too, so that the TS, SNES and KSP options are listed */
  PetscCall(IcePICSetUp(icepic));
  if (!help_only) PetscCall(IcePICRun(icepic));
  PetscCall(IcePICGetExitCode(icepic, &code));
  PetscCall(IcePICDestroy(&icepic));
  PetscCall(IcePICFinalize());
  PetscCall(PetscFinalize());
  return code;
}
