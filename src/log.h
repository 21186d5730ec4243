/* Every log stage and event of IcePIC, registered in one place (log.c), so that -log_view shows one
 * stage per phase of the PIC cycle. */
#ifndef ICEPIC_LOG_H
#define ICEPIC_LOG_H

#include <petsc.h>

typedef enum {
  STAGE_SETUP,
  STAGE_P2G,
  STAGE_MOMENTUM,
  STAGE_G2P,
  STAGE_ADVECT,
  STAGE_DENSITY,
  STAGE_OUTPUT,
  STAGE_TIDE,
  STAGE_FORCING,
  STAGE_COUNT
} IcePICStage;

PETSC_INTERN PetscLogStage IcePICStages[STAGE_COUNT];
PETSC_INTERN PetscLogEvent EV_P2G, EV_G2P, EV_ADVECT, EV_MIGRATE, EV_DENSITY, EV_THICKNESS, EV_RESIDUAL, EV_OUTPUT, EV_CHECK,
    EV_TIDE, EV_DUAL, EV_EVP, EV_BANDILU_SYMBOLIC, EV_BANDILU_NUMERIC, EV_BANDILU_SOLVE, EV_FORCING_READ;

PETSC_INTERN PetscErrorCode LogRegister(void);

#endif
