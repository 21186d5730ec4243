/* Viscous-plastic rheology (Eqs. 2-5 of the paper; see docs/equations in the README).
 * Pure functions of the local state, kept apart from assembly so they can be unit-tested. */
#ifndef ICEPIC_RHEOLOGY_H
#define ICEPIC_RHEOLOGY_H

#include <petsc.h>

typedef enum { PRESSURE_PASSIVE, PRESSURE_ACTIVE } PressureState;
PETSC_INTERN const char *const PressureStates[];
typedef enum { VISCOSITY_CAP_MIN, VISCOSITY_CAP_TANH } ViscosityCap;
PETSC_INTERN const char *const ViscosityCaps[];
typedef enum { STRENGTH_PAPER, STRENGTH_HIBLER } StrengthType;
PETSC_INTERN const char *const StrengthTypes[];
typedef enum { DELTA_FLOOR_MAX, DELTA_FLOOR_SMOOTH } DeltaFloor;
PETSC_INTERN const char *const DeltaFloors[];

typedef struct {
  PetscReal     rho_i;     /* ice density (kg/m^3) */
  PetscReal     rho_w;     /* water density (kg/m^3), for the buoyancy factor of Eq. 5 */
  PetscReal     g;         /* gravity (m/s^2) */
  PetscReal     phi;       /* internal friction angle (degrees) */
  PetscReal     zeta_max;  /* zeta_0 of Eq. 3 (N s/m^2) */
  PetscReal     ecc;       /* e of Eq. 4 */
  PetscReal     jexp;      /* j of Eq. 5 */
  PetscReal     nmax;      /* N_max of Eqs. 5 and 18 */
  PetscReal     delta_min; /* floor on Delta (1/s) */
  DeltaFloor    floor;     /* max(Delta, delta_min) or sqrt(Delta^2 + delta_min^2) */
  PressureState state;
  ViscosityCap  cap;
  PetscBool     replacement; /* replacement pressure P_r = 2 zeta Delta in the stress (Kreyscher et al. 2000) */
  StrengthType  strength;    /* the pressure of Eq. 5, or Hibler's (1979) P* h exp(-C* (1 - A)) */
  PetscReal     pstar;       /* P* (N/m^2) */
  PetscReal     cstar;       /* C* */
  PetscReal     kp;          /* derived: tan^2(pi/4 +- phi/2) (1 - rho_i/rho_w) rho_i g (N/m^3) */
} Rheology;

PETSC_INTERN PetscErrorCode RheologyDefaults(Rheology *);
PETSC_INTERN PetscErrorCode RheologySetFromOptions(MPI_Comm, Rheology *);
/* Derives kp once the water density is known. */
PETSC_INTERN PetscErrorCode RheologySetUp(MPI_Comm, Rheology *, PetscReal rho_w);

/* Eq. 5: P = kp h_i / 2 (N / N_max)^j; or Hibler's (1979) strength P* h exp(-C* (1 - N)) of the
 * mean thickness h = N h_i, the strength of the CICE box tests. */
static inline PetscReal RheologyPressure(const Rheology *r, PetscReal hi, PetscReal N)
{
  PetscReal c = PetscMin(PetscMax(N, 0.0), r->nmax) / r->nmax;
  if (r->strength == STRENGTH_HIBLER)
    return r->pstar * PetscMax(hi, 0.0) * c * r->nmax * PetscExpReal(-r->cstar * (1.0 - c * r->nmax));
  return 0.5 * r->kp * PetscMax(hi, 0.0) * PetscPowReal(c, r->jexp);
}

/* The floored deformation rate: max(D, delta_min) as usual, or sqrt(D^2 + delta_min^2), which is
 * differentiable, so that Newton's method does not stall where cells cross the floor. */
static inline PetscReal RheologyDeltaFloor(const Rheology *r, PetscReal D)
{
  if (r->floor == DELTA_FLOOR_SMOOTH) return PetscSqrtReal(D * D + r->delta_min * r->delta_min);
  return PetscMax(D, r->delta_min);
}

/* tanh(x); below 1e-4 its series x - x^3/3, whose next term is 1.3e-17 of it: with zeta_0 far above P / (2 Delta)
 * (box2001's 1e20) every cell's argument is tiny, and libm's tanh costs as much as the rest of the viscosity. */
static inline PetscReal RheologyTanh(PetscReal x)
{
  return PetscAbsReal(x) < 1e-4 ? x * (1.0 - x * x / 3.0) : PetscTanhReal(x);
}

/* Eqs. 3-4: zeta = min(P / (2 Delta), zeta_0) (or the smooth cap zeta_0 tanh(P / (2 Delta zeta_0))),
 * eta = zeta / e^2, with Delta = sqrt(eps_I^2 + eps_II^2 / e^2) floored at delta_min.
 * exy2 is the squared shear strain rate (a mean over corners on the C-grid).
 * Ps is the pressure the stress uses: P as printed, or with -ice_replacement_pressure the
 * replacement pressure 2 zeta Delta, which equals P where the ice is plastic and vanishes with the
 * deformation, so ice at rest under its own pressure does not creep. */
static inline void RheologyViscosity(const Rheology *r, PetscReal P, PetscReal exx, PetscReal eyy, PetscReal exy2,
                                     PetscReal *zeta, PetscReal *eta, PetscReal *Ps)
{
  PetscReal e2 = r->ecc * r->ecc;
  PetscReal eI = exx + eyy, eII2 = (exx - eyy) * (exx - eyy) + 4.0 * exy2;
  PetscReal delta = RheologyDeltaFloor(r, PetscSqrtReal(eI * eI + eII2 / e2));
  PetscReal z;

  if (r->cap == VISCOSITY_CAP_TANH)
    z = r->zeta_max * RheologyTanh(P / (2.0 * delta * r->zeta_max));
  else
    z = PetscMin(P / (2.0 * delta), r->zeta_max);
  *zeta = z;
  *eta  = z / e2;
  *Ps   = r->replacement ? 2.0 * z * delta : P;
}

/* Eq. 2 (Eq. 12 in components): sigma = 2 eta eps + (zeta - eta) tr(eps) I - P I / 2. */
static inline void RheologyNormalStress(PetscReal zeta, PetscReal eta, PetscReal P, PetscReal exx, PetscReal eyy, PetscReal *sxx,
                                        PetscReal *syy)
{
  *sxx = (zeta + eta) * exx + (zeta - eta) * eyy - 0.5 * P;
  *syy = (zeta + eta) * eyy + (zeta - eta) * exx - 0.5 * P;
}

#endif
