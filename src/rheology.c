#include "rheology.h"
#include "options.h"

const char *const PressureStates[] = {"passive", "active", "PressureState", "PRESSURE_", NULL};
const char *const ViscosityCaps[]  = {"min", "tanh", "ViscosityCap", "VISCOSITY_CAP_", NULL};
const char *const StrengthTypes[]  = {"paper", "hibler", "StrengthType", "STRENGTH_", NULL};
const char *const DeltaFloors[]    = {"max", "smooth", "DeltaFloor", "DELTA_FLOOR_", NULL};

PetscErrorCode RheologyDefaults(Rheology *r)
{
  PetscFunctionBeginUser;
  /* Table 1 of the paper */
  r->rho_i       = 910.0;
  r->rho_w       = 1010.0;
  r->g           = 9.81;
  r->phi         = 46.0;
  r->zeta_max    = 1.0e6;
  r->ecc         = 2.0;
  r->jexp        = 15.0;
  r->nmax        = 1.0;
  r->delta_min   = 1.0e-20;
  r->floor       = DELTA_FLOOR_MAX;
  r->state       = PRESSURE_PASSIVE;
  r->cap         = VISCOSITY_CAP_MIN;
  r->replacement = PETSC_FALSE;
  r->strength    = STRENGTH_PAPER;
  r->pstar       = 2.75e4; /* Hibler (1979) */
  r->cstar       = 20.0;
  PetscFunctionReturn(0);
}

PetscErrorCode RheologySetFromOptions(MPI_Comm comm, Rheology *r)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, "ice_", "Ice: viscous-plastic rheology (Eqs. 2-5)", NULL);
  PetscCall(PetscOptionsReal("-density", "Ice density rho_i (kg/m^3), in (0, 1e4]", NULL, r->rho_i, &r->rho_i, NULL));
  PetscCall(
      PetscOptionsReal("-friction_angle", "Internal friction angle phi (degrees), in [0, 90)", NULL, r->phi, &r->phi, NULL));
  PetscCall(PetscOptionsReal("-zeta_max", "Maximum bulk viscosity zeta_0 (N s/m^2), in (0, 1e20]", NULL, r->zeta_max,
                             &r->zeta_max, NULL));
  PetscCall(PetscOptionsReal("-eccentricity", "Eccentricity e of the elliptical yield curve (1), in [0.1, 100]", NULL, r->ecc,
                             &r->ecc, NULL));
  PetscCall(PetscOptionsReal("-pressure_exponent", "Concentration exponent j of the pressure (1), in [0, 100]", NULL, r->jexp,
                             &r->jexp, NULL));
  PetscCall(PetscOptionsReal("-nmax", "Maximum concentration N_max (1), in (0, 1]", NULL, r->nmax, &r->nmax, NULL));
  PetscCall(PetscOptionsReal("-delta_min", "Floor on the deformation rate Delta (1/s), in (0, 1]", NULL, r->delta_min,
                             &r->delta_min, NULL));
  PetscCall(OptionsEnum("-delta_floor",
                        "How -ice_delta_min floors Delta: max (max(Delta, Delta_min), as CICE) or smooth "
                        "(sqrt(Delta^2 + Delta_min^2), differentiable for Newton's method)",
                        NULL, DeltaFloors, (PetscEnum)r->floor, (PetscEnum *)&r->floor, NULL));
  PetscCall(PetscOptionsReal("-gravity", "Gravitational acceleration g (m/s^2), in (0, 100]", NULL, r->g, &r->g, NULL));
  PetscCall(OptionsEnum("-pressure_state", "Pressure of Eq. 5: passive (tan^2(pi/4+phi/2)) or active (tan^2(pi/4-phi/2))", NULL,
                        PressureStates, (PetscEnum)r->state, (PetscEnum *)&r->state, NULL));
  PetscCall(OptionsEnum("-viscosity_cap", "Viscosity cap of Eq. 3: min (as printed) or tanh (smooth, differentiable)", NULL,
                        ViscosityCaps, (PetscEnum)r->cap, (PetscEnum *)&r->cap, NULL));
  PetscCall(OptionsBool("-replacement_pressure",
                        "Use the replacement pressure 2 zeta Delta in the stress instead of P (Kreyscher et al. 2000): "
                        "no creep of ice at rest; not in the paper",
                        NULL, r->replacement, &r->replacement, NULL));
  PetscCall(OptionsEnum("-strength", "Ice pressure: paper (Eq. 5) or hibler (P* h exp(-C* (1 - N)), Hibler 1979)", NULL,
                        StrengthTypes, (PetscEnum)r->strength, (PetscEnum *)&r->strength, NULL));
  PetscCall(PetscOptionsReal("-strength_pstar", "P* of Hibler's strength (N/m^2), in [0, 1e7]", NULL, r->pstar, &r->pstar, NULL));
  PetscCall(PetscOptionsReal("-strength_cstar", "C* of Hibler's strength (1), in [0, 100]", NULL, r->cstar, &r->cstar, NULL));
  PetscOptionsEnd();
  PetscCall(OptionsCheckReal(comm, "ice_strength_pstar", "N/m^2", r->pstar, 0.0, 1e7, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(comm, "ice_strength_cstar", "(dimensionless)", r->cstar, 0.0, 100.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(comm, "ice_density", "kg/m^3", r->rho_i, 0.0, 1e4, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(comm, "ice_friction_angle", "degrees", r->phi, 0.0, 90.0, RANGE_HI_OPEN));
  PetscCall(OptionsCheckReal(comm, "ice_zeta_max", "N s/m^2", r->zeta_max, 0.0, 1e20, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(comm, "ice_eccentricity", "(dimensionless)", r->ecc, 0.1, 100.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(comm, "ice_pressure_exponent", "(dimensionless)", r->jexp, 0.0, 100.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(comm, "ice_nmax", "(dimensionless)", r->nmax, 0.0, 1.0, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(comm, "ice_delta_min", "1/s", r->delta_min, 0.0, 1.0, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(comm, "ice_gravity", "m/s^2", r->g, 0.0, 100.0, RANGE_LO_OPEN));
  PetscFunctionReturn(0);
}

PetscErrorCode RheologySetUp(MPI_Comm comm, Rheology *r, PetscReal rho_w)
{
  PetscReal t;

  PetscFunctionBeginUser;
  PetscCheck(rho_w > r->rho_i, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Ice must float: -water_density %g must exceed -ice_density %g (kg/m^3)", (double)rho_w, (double)r->rho_i);
  r->rho_w  = rho_w;
  t         = PetscTanReal(0.25 * PETSC_PI + (r->state == PRESSURE_PASSIVE ? 0.5 : -0.5) * r->phi * PETSC_PI / 180.0);
  r->kp     = t * t * (1.0 - r->rho_i / r->rho_w) * r->rho_i * r->g;
  r->re2    = 1.0 / (r->ecc * r->ecc);
  r->rrho_i = 1.0 / r->rho_i;
  PetscFunctionReturn(0);
}
