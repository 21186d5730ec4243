#include "log.h"

PetscLogStage IcePICStages[STAGE_COUNT];
PetscLogEvent EV_P2G, EV_G2P, EV_ADVECT, EV_MIGRATE, EV_DENSITY, EV_THICKNESS, EV_RESIDUAL, EV_OUTPUT, EV_CHECK, EV_TIDE, EV_DUAL,
    EV_EVP, EV_BANDILU_SYMBOLIC, EV_BANDILU_NUMERIC, EV_BANDILU_SOLVE, EV_FORCING_READ;

PetscErrorCode LogRegister(void)
{
  static PetscBool registered = PETSC_FALSE;
  PetscClassId     cid;

  PetscFunctionBeginUser;
  if (registered) PetscFunctionReturn(0);
  registered = PETSC_TRUE;
  PetscCall(PetscClassIdRegister("IcePIC", &cid));
  /* The names follow the architecture: one stage per arrow of the time step. */
  PetscCall(PetscLogStageRegister("Set-up", &IcePICStages[STAGE_SETUP]));
  PetscCall(PetscLogStageRegister("P2G", &IcePICStages[STAGE_P2G]));
  PetscCall(PetscLogStageRegister("Momentum solve", &IcePICStages[STAGE_MOMENTUM]));
  PetscCall(PetscLogStageRegister("G2P", &IcePICStages[STAGE_G2P]));
  PetscCall(PetscLogStageRegister("Advect+migrate", &IcePICStages[STAGE_ADVECT]));
  PetscCall(PetscLogStageRegister("Density update", &IcePICStages[STAGE_DENSITY]));
  PetscCall(PetscLogStageRegister("Output", &IcePICStages[STAGE_OUTPUT]));
  PetscCall(PetscLogStageRegister("Tide", &IcePICStages[STAGE_TIDE])); /* only a scene with tides enters it */
  /* only a scene with prescribed fields (forcing files, box2001) enters it */
  PetscCall(PetscLogStageRegister("Forcing", &IcePICStages[STAGE_FORCING]));
  PetscCall(PetscLogEventRegister("IceP2G", cid, &EV_P2G));
  PetscCall(PetscLogEventRegister("IceG2P", cid, &EV_G2P));
  PetscCall(PetscLogEventRegister("IceAdvect", cid, &EV_ADVECT));
  PetscCall(PetscLogEventRegister("IceMigrate", cid, &EV_MIGRATE));
  PetscCall(PetscLogEventRegister("IceDensity", cid, &EV_DENSITY));
  PetscCall(PetscLogEventRegister("IceThickness", cid, &EV_THICKNESS));
  PetscCall(PetscLogEventRegister("IceResidual", cid, &EV_RESIDUAL));
  PetscCall(PetscLogEventRegister("IceOutput", cid, &EV_OUTPUT));
  PetscCall(PetscLogEventRegister("IceCheck", cid, &EV_CHECK));
  PetscCall(PetscLogEventRegister("IceTideRHS", cid, &EV_TIDE));
  PetscCall(PetscLogEventRegister("IceDualUpdate", cid, &EV_DUAL));
  PetscCall(PetscLogEventRegister("IceEVPSubcycle", cid, &EV_EVP));
  PetscCall(PetscLogEventRegister("IceILUSymbolic", cid, &EV_BANDILU_SYMBOLIC));
  PetscCall(PetscLogEventRegister("IceILUFactor", cid, &EV_BANDILU_NUMERIC));
  PetscCall(PetscLogEventRegister("IceILUSolve", cid, &EV_BANDILU_SOLVE));
  PetscCall(PetscLogEventRegister("IceForcingRead", cid, &EV_FORCING_READ)); /* a record read and interpolated */
  PetscFunctionReturn(0);
}
