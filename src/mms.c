#include "mms.h"

const char *const MMSTypes[] = {"none", "viscous", "plastic", "MMSType", "MMS_", NULL};

void MMSExact(const MMS *s, Grid g, PetscReal x, PetscReal y, PetscReal *u, PetscReal *v, PetscReal *h)
{
  /* zero on every wall, so closed no-slip walls hold exactly; the divergence is not zero, so both
   * viscosities and the pressure term are exercised */
  PetscReal a = PETSC_PI * x / g->lx, b = PETSC_PI * y / g->ly;
  *u = s->U0 * PetscSinReal(a) * PetscSinReal(b) * (1.0 + 0.3 * PetscCosReal(b));
  *v = 0.5 * s->U0 * PetscSinReal(2 * a) * PetscSinReal(b);
  *h = s->h0 * (1.0 + 0.5 * PetscSinReal(a) * PetscSinReal(b) + 0.2 * PetscCosReal(2 * a));
}

/* Velocity gradient of the exact field at a point by central differences with a step far below the
 * grid spacing (its error, about 1e-8 relative, sits far below the discretisation error measured). */
typedef struct {
  PetscReal ux, uy, vx, vy, h;
} ExactGradient;

static ExactGradient Gradient(const MMS *s, Grid g, PetscReal x, PetscReal y, PetscReal del)
{
  PetscReal     ue, uw, un, us, ve, vw, vn, vs, t;
  ExactGradient d;
  MMSExact(s, g, x + del, y, &ue, &ve, &t);
  MMSExact(s, g, x - del, y, &uw, &vw, &t);
  MMSExact(s, g, x, y + del, &un, &vn, &t);
  MMSExact(s, g, x, y - del, &us, &vs, &t);
  MMSExact(s, g, x, y, &t, &t, &d.h);
  d.ux = (ue - uw) / (2 * del);
  d.uy = (un - us) / (2 * del);
  d.vx = (ve - vw) / (2 * del);
  d.vy = (vn - vs) / (2 * del);
  return d;
}

/* The continuous stress times thickness at a point. */
static void StressH(const MMS *s, Grid g, const Rheology *r, PetscReal x, PetscReal y, PetscReal del, PetscReal *sxx,
                    PetscReal *syy, PetscReal *sxy)
{
  ExactGradient d   = Gradient(s, g, x, y, del);
  PetscReal     exy = 0.5 * (d.uy + d.vx), P = RheologyPressure(r, d.h, 1.0), zeta, eta, Ps;
  RheologyViscosity(r, P, d.ux, d.vy, exy * exy, &zeta, &eta, &Ps);
  RheologyNormalStress(zeta, eta, Ps, d.ux, d.vy, sxx, syy);
  *sxx *= d.h;
  *syy *= d.h;
  *sxy = 2 * eta * exy * d.h;
}

PetscErrorCode MMSSetUp(MMS *s, Grid g, const Rheology *r, Forcing forcing, PetscBool advection, Vec cell)
{
  CellField         **c;
  FaceField         **S, **E;
  DMDALocalInfo       info;
  PetscReal           del = 1e-4 * PetscMin(g->lx, g->ly), rCw;
  const ForcingTerms *fo;

  PetscFunctionBeginUser;
  PetscCall(ForcingGetTerms(forcing, &fo));
  rCw = fo->rho_w * fo->Cw;
  PetscCheck(!fo->coriolis && !fo->tilt, g->comm, PETSC_ERR_ARG_INCOMP,
             "-momentum_mms needs no Coriolis and no tilt: its source balances stress and drag only");
  PetscCall(DMDAGetLocalInfo(g->dac, &info));
  PetscCall(DMDAVecGetArray(g->dac, cell, &c));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      PetscReal u, v, h;
      MMSExact(s, g, (i + 0.5) * g->dx, (j + 0.5) * g->dy, &u, &v, &h);
      c[j][i].M  = r->rho_i * h;
      c[j][i].hi = h;
      c[j][i].N  = 1.0;
      c[j][i].P  = RheologyPressure(r, h, 1.0);
    }
  PetscCall(DMDAVecRestoreArray(g->dac, cell, &c));
  {
    PetscReal loc = 0, glob;
    for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
      for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
        ExactGradient d  = Gradient(s, g, (i + 0.5) * g->dx, (j + 0.5) * g->dy, del);
        PetscReal     e2 = r->ecc * r->ecc, exy = 0.5 * (d.uy + d.vx);
        PetscReal     D = PetscSqrtReal(PetscSqr(d.ux + d.vy) + (PetscSqr(d.ux - d.vy) + 4 * exy * exy) / e2);
        if (RheologyPressure(r, d.h, 1.0) / (2 * D) < r->zeta_max) loc++;
      }
    PetscCall(MPIU_Allreduce(&loc, &glob, 1, MPIU_REAL, MPIU_SUM, g->comm));
    s->plastic_fraction = glob / (g->nx * g->ny);
  }
  PetscCall(DMCreateGlobalVector(g->dau, &s->S));
  PetscCall(DMCreateGlobalVector(g->dau, &s->Uex));
  PetscCall(DMDAVecGetArray(g->dau, s->S, &S));
  PetscCall(DMDAVecGetArray(g->dau, s->Uex, &E));
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      PetscReal xs[2] = {i * g->dx, (i + 0.5) * g->dx}, ys[2] = {(j + 0.5) * g->dy, j * g->dy};
      for (PetscInt comp = 0; comp < 2; comp++) {
        PetscReal x = xs[comp], y = ys[comp], u, v, h, F;
        PetscReal sxx_e, syy_e, sxy_e, sxx_w, syy_w, sxy_w, sxx_n, syy_n, sxy_n, sxx_s, syy_s, sxy_s;
        MMSExact(s, g, x, y, &u, &v, &h);
        if (comp == 0)
          E[j][i].u = (j < g->ny) ? u : 0.0;
        else
          E[j][i].v = (i < g->nx) ? v : 0.0;
        StressH(s, g, r, x + del, y, del, &sxx_e, &syy_e, &sxy_e);
        StressH(s, g, r, x - del, y, del, &sxx_w, &syy_w, &sxy_w);
        StressH(s, g, r, x, y + del, del, &sxx_n, &syy_n, &sxy_n);
        StressH(s, g, r, x, y - del, del, &sxx_s, &syy_s, &sxy_s);
        if (comp == 0)
          F = (sxx_e - sxx_w) / (2 * del) + (sxy_n - sxy_s) / (2 * del);
        else
          F = (syy_n - syy_s) / (2 * del) + (sxy_e - sxy_w) / (2 * del);
        /* steady: 0 = F + tau_a + tau_w + S; with no wind the relative wind stress still drags */
        {
          PetscReal tax, tay, twx, twy;
          if (fo->wind_relative)
            ForcingDrag(fo->rho_a * fo->Ca, fo->ua - u, fo->va - v, &tax, &tay);
          else
            ForcingDrag(fo->rho_a * fo->Ca, fo->ua, fo->va, &tax, &tay);
          ForcingDrag(rCw, fo->uw - u, fo->vw - v, &twx, &twy);
          if (comp == 0)
            S[j][i].u = -(F + tax + twx);
          else
            S[j][i].v = -(F + tay + twy);
          if (advection) { /* + M (V . grad) V of Eq. 10 */
            ExactGradient d = Gradient(s, g, x, y, del);
            if (comp == 0)
              S[j][i].u += r->rho_i * h * (u * d.ux + v * d.uy);
            else
              S[j][i].v += r->rho_i * h * (u * d.vx + v * d.vy);
          }
        }
      }
    }
  PetscCall(DMDAVecRestoreArray(g->dau, s->Uex, &E));
  PetscCall(DMDAVecRestoreArray(g->dau, s->S, &S));
  PetscFunctionReturn(0);
}

PetscErrorCode MMSError(MMS *s, Grid g, Vec U, PetscReal *err)
{
  const FaceField **u, **e;
  DMDALocalInfo     info;
  PetscReal         loc[2] = {0, 0}, glob[2];

  PetscFunctionBeginUser;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMDAVecGetArrayRead(g->dau, U, &u));
  PetscCall(DMDAVecGetArrayRead(g->dau, s->Uex, &e));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      if (j < g->ny && i > 0 && i < g->nx) {
        loc[0] += PetscSqr(u[j][i].u - e[j][i].u);
        loc[1] += PetscSqr(e[j][i].u);
      }
      if (i < g->nx && j > 0 && j < g->ny) {
        loc[0] += PetscSqr(u[j][i].v - e[j][i].v);
        loc[1] += PetscSqr(e[j][i].v);
      }
    }
  PetscCall(DMDAVecRestoreArrayRead(g->dau, s->Uex, &e));
  PetscCall(DMDAVecRestoreArrayRead(g->dau, U, &u));
  PetscCall(MPIU_Allreduce(loc, glob, 2, MPIU_REAL, MPIU_SUM, g->comm));
  *err = PetscSqrtReal(glob[0] / glob[1]);
  PetscFunctionReturn(0);
}

PetscErrorCode MMSWriteSummary(MMS *s, Grid g, Vec U, JSONWriter *w)
{
  PetscReal err;

  PetscFunctionBeginUser;
  PetscCall(MMSError(s, g, U, &err));
  PetscCall(OutputJSONReal(w, "mms_error_L2", err));
  PetscCall(OutputJSONReal(w, "mms_plastic_fraction", s->plastic_fraction));
  PetscCall(PetscPrintf(g->comm,
                        "  manufactured solution (%s): relative L2 velocity error %.6e; plastic in %.1f %% of the cells\n",
                        MMSTypes[s->type], (double)err, (double)(100 * s->plastic_fraction)));
  PetscFunctionReturn(0);
}

PetscErrorCode MMSDestroy(MMS *s)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&s->S));
  PetscCall(VecDestroy(&s->Uex));
  PetscFunctionReturn(0);
}
