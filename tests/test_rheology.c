static const char help[] =
    "Unit tests of the viscous-plastic rheology (Eqs. 2-5): pressure, viscous and plastic regimes, caps.\n";

#include <petsc.h>
#include "unit.h"
#include "rheology.h"

/* Hibler's ellipse in stress invariants: ((sI + P/2)/(P/2))^2 + (sII/(P/(2e)))^2, which is 1 on the yield curve. */
static PetscReal Ellipse(const Rheology *r, PetscReal P, PetscReal exx, PetscReal eyy, PetscReal exy)
{
  PetscReal zeta, eta, sxx, syy, sxy, sI, sII, Ps;
  RheologyViscosity(r, P, exx, eyy, exy * exy, &zeta, &eta, &Ps);
  RheologyNormalStress(zeta, eta, Ps, exx, eyy, &sxx, &syy);
  sxy = 2.0 * eta * exy;
  sI  = 0.5 * (sxx + syy);
  sII = PetscSqrtReal(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
  return PetscSqr((sI + 0.5 * P) / (0.5 * P)) + PetscSqr(sII / (0.5 * P / r->ecc));
}

/* The derivatives the Newton and primal-dual matrices take (rheology.h), d zeta and d Ps with respect to exx, eyy and a
 * shear rate s (every corner at s, exy2 = s^2), against central differences of RheologyViscosity(): the largest error
 * relative to the natural scales zeta / Delta and P / Delta. */
static PetscReal DerivativeError(const Rheology *r, PetscReal P, const PetscReal e0[3])
{
  PetscReal D = RheologyDelta(r, e0[0], e0[1], e0[2] * e0[2]), Df = RheologyDeltaFloor(r, D), zeta, eta, Ps, dz = 0, dp = 0;
  PetscReal g[3], worst = 0;

  RheologyViscosity(r, P, e0[0], e0[1], e0[2] * e0[2], &zeta, &eta, &Ps);
  if (!RheologyDeltaFloorHolds(r, D) && D > 0) {
    dz = RheologyZetaDerivative(r, P, Df);
    dp = RheologyStressPressureDerivative(r, zeta, Df, dz);
  }
  RheologyDeltaGradient(r, e0[0], e0[1], &g[0], &g[1]);
  g[2] = 4 * e0[2] / (r->ecc * r->ecc); /* four corners, each exy_q / e^2 */
  for (PetscInt k = 0; k < 3; k++) {
    PetscReal h = 1e-6 * PetscMax(PetscAbsReal(e0[k]), D), ep[3] = {e0[0], e0[1], e0[2]}, em[3] = {e0[0], e0[1], e0[2]};
    PetscReal zp, zm, Pp, Pm;
    ep[k] += h, em[k] -= h;
    RheologyViscosity(r, P, ep[0], ep[1], ep[2] * ep[2], &zp, &eta, &Pp);
    RheologyViscosity(r, P, em[0], em[1], em[2] * em[2], &zm, &eta, &Pm);
    worst = PetscMax(worst, PetscAbsReal((zp - zm) / (2 * h) - dz * g[k] / Df) / (zeta / Df));
    worst = PetscMax(worst, PetscAbsReal((Pp - Pm) / (2 * h) - 2 * dp * g[k] / Df) / (P / Df));
  }
  return worst;
}

int main(int argc, char **argv)
{
  Rheology  r;
  PetscInt  failures = 0;
  PetscReal P, zeta, eta, sxx, syy, F, Ps;

  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
  PetscCall(RheologyDefaults(&r));
  PetscCall(RheologySetUp(PETSC_COMM_WORLD, &r, 1010.0));
  /* Table 1 values; K_p = 5414.6 N/m^3 is the hand calculation in the equations notes */
  PetscCall(Report((PetscBool)(PetscAbsReal(r.kp - 5414.6) < 0.1), "passive K_p for Table 1 is 5414.6 N/m^3 (within 0.1)", r.kp,
                   0.1, &failures));
  P = RheologyPressure(&r, 0.2, 1.0);
  PetscCall(Report((PetscBool)(PetscAbsReal(P - 0.5 * r.kp * 0.2) < 1e-12 * P), "P = K_p h_i / 2 at N = N_max", P, 0, &failures));
  PetscCall(Report((PetscBool)(PetscAbsReal(RheologyPressure(&r, 0.2, 0.5) / P - PetscPowReal(0.5, 15.0)) < 1e-14),
                   "P scales as (N/N_max)^15", 0, 0, &failures));
  PetscCall(Report((PetscBool)(RheologyPressure(&r, 0.2, 1.2) == P), "P does not grow past N_max", 0, 0, &failures));
  /* viscous regime: tiny strain rates give zeta = zeta_0 and eta = zeta_0 / e^2 */
  RheologyViscosity(&r, P, 1e-12, -2e-12, 1e-24, &zeta, &eta, &Ps);
  PetscCall(Report((PetscBool)(zeta == r.zeta_max && PetscAbsReal(eta - r.zeta_max / 4) < 1e-9),
                   "viscous regime: zeta = zeta_0, eta = zeta_0/e^2", zeta, 0, &failures));
  /* at rest the stress is the isotropic -P/2 of Eq. 2 */
  RheologyNormalStress(zeta, eta, P, 0, 0, &sxx, &syy);
  PetscCall(Report((PetscBool)(sxx == -0.5 * P && syy == -0.5 * P), "at rest sigma_xx = sigma_yy = -P/2", sxx, 0, &failures));
  /* plastic regime (Delta > P/(2 zeta_0) = 2.7e-4 1/s here): the stress lies on the ellipse */
  {
    const PetscReal st[4][3] = {{1e-3, 0, 0}, {-1e-3, -1e-3, 0}, {0, 0, 3e-3}, {2e-3, -1e-3, 1e-3}};
    PetscReal       worst    = 0;
    for (PetscInt k = 0; k < 4; k++) worst = PetscMax(worst, PetscAbsReal(Ellipse(&r, P, st[k][0], st[k][1], st[k][2]) - 1.0));
    PetscCall(Report((PetscBool)(worst < 1e-12), "plastic regime: stress on the elliptical yield curve (within 1e-12)", worst,
                     1e-12, &failures));
  }
  /* viscous stress lies inside the ellipse */
  F = Ellipse(&r, P, 1e-9, 0, 0);
  PetscCall(Report((PetscBool)(F < 1.0), "viscous regime: stress inside the yield curve", F, 1.0, &failures));
  /* the floor keeps zeta finite at zero strain rate */
  r.zeta_max = 1e30;
  RheologyViscosity(&r, P, 0, 0, 0, &zeta, &eta, &Ps);
  PetscCall(Report((PetscBool)(PetscAbsReal(zeta - P / (2 * r.delta_min)) < 1e-12 * zeta),
                   "Delta_min floor: zeta = P/(2 Delta_min) at rest", zeta, 0, &failures));
  /* the tanh cap is below the min cap, and matches it in both limits */
  r.zeta_max = 1e6;
  {
    PetscReal zmin, ztanh, e;
    r.cap = VISCOSITY_CAP_TANH;
    RheologyViscosity(&r, P, 1e-12, 0, 0, &ztanh, &e, &Ps);
    PetscCall(Report((PetscBool)(PetscAbsReal(ztanh - r.zeta_max) < 1e-9 * r.zeta_max),
                     "tanh cap: zeta -> zeta_0 at small strain rate", ztanh, 0, &failures));
    RheologyViscosity(&r, P, 1e-1, 0, 0, &ztanh, &e, &Ps);
    r.cap = VISCOSITY_CAP_MIN;
    RheologyViscosity(&r, P, 1e-1, 0, 0, &zmin, &e, &Ps);
    /* tanh(x) = x (1 - x^2/3 + ...), with x = P/(2 Delta zeta_0) = 2.4e-3 here: a relative gap of 2e-6 */
    PetscCall(Report((PetscBool)(PetscAbsReal(ztanh - zmin) < 1e-5 * zmin),
                     "tanh cap: zeta -> P/(2 Delta) at large strain rate (within 1e-5)", ztanh - zmin, 0, &failures));
    r.cap = VISCOSITY_CAP_TANH;
    RheologyViscosity(&r, P, P / (2 * r.zeta_max), 0, 0, &ztanh, &e, &Ps);
    PetscCall(Report((PetscBool)(ztanh < r.zeta_max && ztanh < P / (2 * P / (2 * r.zeta_max))),
                     "tanh cap is below both branches at the corner", ztanh, 0, &failures));
  }
  /* replacement pressure: the same stress where the ice is plastic, none at rest, and inside the
   * yield curve where it is viscous */
  r.cap         = VISCOSITY_CAP_MIN;
  r.replacement = PETSC_TRUE;
  RheologyViscosity(&r, P, 0, 0, 0, &zeta, &eta, &Ps);
  RheologyNormalStress(zeta, eta, Ps, 0, 0, &sxx, &syy);
  PetscCall(
      Report((PetscBool)(PetscAbsReal(sxx) < 1e-12 * P), "replacement pressure: no stress at rest", sxx, 1e-12 * P, &failures));
  RheologyViscosity(&r, P, 2e-3, -1e-3, 1e-6, &zeta, &eta, &Ps);
  PetscCall(Report((PetscBool)(PetscAbsReal(Ps - P) < 1e-12 * P), "replacement pressure: P_r = P where the ice is plastic",
                   Ps - P, 1e-12 * P, &failures));
  {
    const PetscReal st[4][3] = {{1e-3, 0, 0}, {-1e-3, -1e-3, 0}, {0, 0, 3e-3}, {2e-3, -1e-3, 1e-3}};
    PetscReal       worst    = 0;
    for (PetscInt k = 0; k < 4; k++) worst = PetscMax(worst, PetscAbsReal(Ellipse(&r, P, st[k][0], st[k][1], st[k][2]) - 1.0));
    PetscCall(Report((PetscBool)(worst < 1e-12), "replacement pressure, plastic regime: stress on the yield curve (within 1e-12)",
                     worst, 1e-12, &failures));
  }
  F = Ellipse(&r, P, 1e-9, 0, 0);
  PetscCall(
      Report((PetscBool)(F < 1.0), "replacement pressure, viscous regime: stress inside the yield curve", F, 1.0, &failures));
  r.replacement = PETSC_FALSE;
  /* Hibler's strength: P* h at full cover, falling by e^-C* per unit of open water */
  r.strength = STRENGTH_HIBLER;
  P          = RheologyPressure(&r, 2.0, 1.0);
  PetscCall(Report((PetscBool)(PetscAbsReal(P - 5.5e4) < 1e-9 * 5.5e4), "Hibler strength: P = P* h = 5.5e4 N/m at h 2 m, A = 1",
                   P, 0, &failures));
  F = RheologyPressure(&r, 2.0, 0.9) / (0.9 * P);
  PetscCall(Report((PetscBool)(PetscAbsReal(F - PetscExpReal(-2.0)) < 1e-12),
                   "Hibler strength: factor exp(-C* (1 - A)) = e^-2 at A = 0.9", F, 0, &failures));
  r.strength = STRENGTH_PAPER;
  /* the smooth cap's tanh: its series below 1e-4 agrees with libm's to rounding */
  {
    const PetscReal xs[]  = {1e-12, 3e-7, 9.99e-5, 1e-4, 0.3, 5.0};
    PetscReal       worst = 0;
    for (PetscInt k = 0; k < 6; k++)
      for (PetscInt sgn = -1; sgn <= 1; sgn += 2)
        worst = PetscMax(worst, PetscAbsReal(RheologyTanh(sgn * xs[k]) / PetscTanhReal(sgn * xs[k]) - 1));
    PetscCall(Report((PetscBool)(worst < 4e-16), "tanh of the smooth cap: libm's to 4e-16 (series below 1e-4)", worst, 4e-16,
                     &failures));
  }
  /* the law's derivatives with respect to the strain rates, under every cap, floor and stress pressure: in the plastic
   * regime, the viscous one, near the min cap's corner (Delta 0.9 of P / (2 zeta_0)), and where the floor holds Delta */
  {
    const PetscReal st[7][3] = {{2e-3, -1e-3, 1e-3}, {1e-3, 0, 0},    {-1e-3, -1e-3, 0}, {0, 0, 3e-3},
                                {1e-5, -3e-6, 2e-6}, {2e-4, 0, 1e-4}, {1e-7, 2e-8, 0}};
    PetscReal       worst = 0, dot = 0;
    P          = RheologyPressure(&r, 0.2, 1.0);
    r.zeta_max = 1e6;
    for (PetscInt cap = 0; cap < 2; cap++)
      for (PetscInt fl = 0; fl < 2; fl++)
        for (PetscInt rep = 0; rep < 2; rep++)
          for (PetscInt k = 0; k < 7; k++) {
            r.cap         = cap ? VISCOSITY_CAP_TANH : VISCOSITY_CAP_MIN;
            r.floor       = fl ? DELTA_FLOOR_SMOOTH : DELTA_FLOOR_MAX;
            r.replacement = (PetscBool)rep;
            r.delta_min   = k == 6 ? 1e-6 : 1e-20; /* the last state lies below the floor */
            worst         = PetscMax(worst, DerivativeError(&r, P, st[k]));
          }
    PetscCall(Report((PetscBool)(worst < 1e-6),
                     "d zeta and d Ps by the strain rates: central differences to 1e-6, both caps, floors and pressures", worst,
                     1e-6, &failures));
    for (PetscInt k = 0; k < 6; k++) {
      PetscReal e[6] = {st[k][0], st[k][1], st[k][2], st[k][2], st[k][2], st[k][2]},
                D    = RheologyDelta(&r, st[k][0], st[k][1], st[k][2] * st[k][2]);
      dot            = PetscMax(dot, PetscAbsReal(RheologyDeltaDot(r.ecc * r.ecc, e, e) / (D * D) - 1));
    }
    PetscCall(Report((PetscBool)(dot < 1e-14), "the Delta inner product of a strain with itself is Delta^2 (to 1e-14)", dot,
                     1e-14, &failures));
    r.cap         = VISCOSITY_CAP_MIN;
    r.floor       = DELTA_FLOOR_MAX;
    r.replacement = PETSC_FALSE;
    r.delta_min   = 1e-20;
  }
  PetscCheck(!failures, PETSC_COMM_WORLD, PETSC_ERR_PLIB, "%" PetscInt_FMT " rheology check(s) failed", failures);
  PetscCall(PetscFinalize());
  return 0;
}

/*TEST

  test:
    suffix: 1

TEST*/
