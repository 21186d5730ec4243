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
  PetscReal     re2, rrho_i; /* derived: 1/e^2 and 1/rho_i, which the pointwise forms multiply by (a division costs more) */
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
  return PetscAbsReal(x) < 1e-4 ? x * (1.0 - x * x * (1.0 / 3.0)) : PetscTanhReal(x);
}

/* Eq. 4's Delta = sqrt(eps_I^2 + eps_II^2 / e^2) before its floor, eps_I = exx + eyy, eps_II^2 = (exx - eyy)^2 + 4 exy2,
 * where exy2 is the squared shear strain rate (on the C-grid the mean of its squares at the cell's four corners). */
static inline PetscReal RheologyDelta(const Rheology *r, PetscReal exx, PetscReal eyy, PetscReal exy2)
{
  PetscReal eI = exx + eyy, eII2 = (exx - eyy) * (exx - eyy) + 4.0 * exy2;
  return PetscSqrtReal(eI * eI + eII2 * r->re2);
}

/* Whether the max floor holds Delta at delta_min, where the floored rate, and so the viscosity, does not move with the
 * strain rates (the smooth floor always moves, except at rest). */
static inline PetscBool RheologyDeltaFloorHolds(const Rheology *r, PetscReal D)
{
  return (PetscBool)(r->floor == DELTA_FLOOR_MAX && D <= r->delta_min);
}

/* The Delta inner product of two strain vectors (exx, eyy and the shear rates at the cell's four corners), a^T C b,
 * with Delta^2 = e^T C e: Eq. 4 with the shear squared as the mean over the corners. C e is Delta times the gradient of
 * Delta (RheologyDeltaGradient()). e^T C e equals RheologyDelta()^2 up to the order of its sum (rounding). */
static inline PetscReal RheologyDeltaDot(PetscReal e2, const PetscReal a[6], const PetscReal b[6])
{
  return (a[0] + a[1]) * (b[0] + b[1]) +
         ((a[0] - a[1]) * (b[0] - b[1]) + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]) / e2;
}

/* Delta dDelta/dexx and Delta dDelta/deyy (C e's first two entries); a corner's shear rate exy_q enters as exy_q / e^2.
 * Where Delta is not held by the floor, d(floored Delta)/d(strain) is this over the floored Delta, for either floor
 * (the smooth floor's D / sqrt(D^2 + delta_min^2) cancels the raw Delta's 1/D). */
static inline void RheologyDeltaGradient(const Rheology *r, PetscReal exx, PetscReal eyy, PetscReal *gxx, PetscReal *gyy)
{
  PetscReal eI = exx + eyy;
  *gxx         = eI + (exx - eyy) * r->re2;
  *gyy         = eI - (exx - eyy) * r->re2;
}

/* Eq. 3 at the floored deformation rate delta: zeta = min(P / (2 delta), zeta_0), or the smooth cap
 * zeta_0 tanh(P / (2 delta zeta_0)). */
static inline PetscReal RheologyZeta(const Rheology *r, PetscReal P, PetscReal delta)
{
  if (r->cap == VISCOSITY_CAP_TANH) return r->zeta_max * RheologyTanh(P / (2.0 * delta * r->zeta_max));
  return PetscMin(P / (2.0 * delta), r->zeta_max);
}

/* d zeta / d delta of RheologyZeta() under either cap (0 where the min cap holds zeta at zeta_0). */
static inline PetscReal RheologyZetaDerivative(const Rheology *r, PetscReal P, PetscReal delta)
{
  if (r->cap == VISCOSITY_CAP_TANH) {
    PetscReal x = P / (2.0 * delta * r->zeta_max), th = RheologyTanh(x);
    return r->zeta_max * (1.0 - th * th) * (-x / delta);
  }
  return (P / (2.0 * delta) < r->zeta_max) ? -P / (2.0 * delta * delta) : 0.0;
}

/* d(Ps / 2) / d delta of the stress pressure: the replacement pressure's Ps / 2 = zeta delta; P as printed does not
 * move with the strain rates. dzeta is RheologyZetaDerivative() at the same delta. */
static inline PetscReal RheologyStressPressureDerivative(const Rheology *r, PetscReal zeta, PetscReal delta, PetscReal dzeta)
{
  return r->replacement ? zeta + delta * dzeta : 0.0;
}

/* Eqs. 3-4: zeta = min(P / (2 Delta), zeta_0) (or the smooth cap zeta_0 tanh(P / (2 Delta zeta_0))),
 * eta = zeta / e^2, with Delta = sqrt(eps_I^2 + eps_II^2 / e^2) floored at delta_min.
 * exy2 is the squared shear strain rate (a mean over corners on the C-grid).
 * Ps is the pressure the stress uses: P as printed, or with -ice_replacement_pressure the
 * replacement pressure 2 zeta Delta, which equals P where the ice is plastic and vanishes with the
 * deformation, so ice at rest under its own pressure does not creep. Its derivatives with respect to the strain rates:
 * RheologyZetaDerivative() and RheologyStressPressureDerivative() times RheologyDeltaGradient() over the floored Delta. */
static inline void RheologyViscosity(const Rheology *r, PetscReal P, PetscReal exx, PetscReal eyy, PetscReal exy2,
                                     PetscReal *zeta, PetscReal *eta, PetscReal *Ps)
{
  PetscReal delta = RheologyDeltaFloor(r, RheologyDelta(r, exx, eyy, exy2));
  PetscReal z     = RheologyZeta(r, P, delta);

  *zeta = z;
  *eta  = z * r->re2;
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
