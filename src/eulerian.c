#include "eulerian.h"
#include "log.h"

const char *const TransportTypes[] = {"pic", "upwind", "none", "TransportType", "TRANSPORT_", NULL};

/* Upwind flux of q through the x-face i of row j (u > 0 takes the west cell). Closed walls carry
 * no flux; an open side lets ice out but none in. */
static inline PetscReal FluxX(Grid g, const CellField *const *c, PetscInt i, PetscInt j, PetscReal u, PetscInt comp)
{
  const PetscReal *w, *e;
  if (GridUFaceLand(g, i, j)) return 0.0;
  if (i == 0) {
    if (!g->side[SIDE_WEST] || u >= 0) return 0.0;
    return u * ((const PetscReal *)&c[j][0])[comp];
  }
  if (i == g->nx) {
    if (!g->side[SIDE_EAST] || u <= 0) return 0.0;
    return u * ((const PetscReal *)&c[j][g->nx - 1])[comp];
  }
  w = (const PetscReal *)&c[j][i - 1];
  e = (const PetscReal *)&c[j][i];
  return u > 0 ? u * w[comp] : u * e[comp];
}

static inline PetscReal FluxY(Grid g, const CellField *const *c, PetscInt i, PetscInt j, PetscReal v, PetscInt comp)
{
  const PetscReal *s, *n;
  if (GridVFaceLand(g, i, j)) return 0.0;
  if (j == 0) {
    if (!g->side[SIDE_SOUTH] || v >= 0) return 0.0;
    return v * ((const PetscReal *)&c[0][i])[comp];
  }
  if (j == g->ny) {
    if (!g->side[SIDE_NORTH] || v <= 0) return 0.0;
    return v * ((const PetscReal *)&c[g->ny - 1][i])[comp];
  }
  s = (const PetscReal *)&c[j - 1][i];
  n = (const PetscReal *)&c[j][i];
  return v > 0 ? v * s[comp] : v * n[comp];
}

PetscErrorCode EulerianAdvect(Grid g, Vec cell, Vec U, PetscReal dt, PetscReal rho_i, PetscReal nmax, PetscReal *mass_lost)
{
  Vec           lcell, lu;
  CellField   **cn;
  FaceField   **u;
  DMDALocalInfo info;
  PetscReal     umax, courant, h, lost = 0, glost;
  PetscInt      nsub;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_ADVECT, 0, 0, 0, 0));
  PetscCall(VecNorm(U, NORM_INFINITY, &umax));
  courant = dt * umax * (1.0 / g->dx + 1.0 / g->dy);
  nsub    = PetscMax(1, (PetscInt)PetscCeilReal(courant - 1e-12));
  h       = dt / nsub;
  PetscCall(DMDAGetLocalInfo(g->dac, &info));
  PetscCall(DMGetLocalVector(g->dac, &lcell));
  PetscCall(DMGetLocalVector(g->dau, &lu));
  PetscCall(DMGlobalToLocal(g->dau, U, INSERT_VALUES, lu));
  PetscCall(DMDAVecGetArrayRead(g->dau, lu, &u));
  for (PetscInt s = 0; s < nsub; s++) {
    const CellField **c;
    PetscCall(DMGlobalToLocal(g->dac, cell, INSERT_VALUES, lcell));
    PetscCall(DMDAVecGetArrayRead(g->dac, lcell, &c));
    PetscCall(DMDAVecGetArray(g->dac, cell, &cn));
    for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
      for (PetscInt i = info.xs; i < info.xs + info.xm; i++)
        for (PetscInt comp = 0; comp < 3; comp += 2) { /* M and N */
          PetscReal fw = FluxX(g, c, i, j, u[j][i].u, comp), fe = FluxX(g, c, i + 1, j, u[j][i + 1].u, comp);
          PetscReal fs = FluxY(g, c, i, j, u[j][i].v, comp), fn = FluxY(g, c, i, j + 1, u[j + 1][i].v, comp);
          ((PetscReal *)&cn[j][i])[comp] -= h * ((fe - fw) / g->dx + (fn - fs) / g->dy);
          if (comp == 0) {
            /* what leaves through an open side */
            if (i == 0) lost -= h * g->dy * fw;
            if (i == g->nx - 1) lost += h * g->dy * fe;
            if (j == 0) lost -= h * g->dx * fs;
            if (j == g->ny - 1) lost += h * g->dx * fn;
          }
        }
    PetscCall(DMDAVecRestoreArray(g->dac, cell, &cn));
    PetscCall(DMDAVecRestoreArrayRead(g->dac, lcell, &c));
  }
  PetscCall(DMDAVecRestoreArrayRead(g->dau, lu, &u));
  PetscCall(DMRestoreLocalVector(g->dau, &lu));
  PetscCall(DMRestoreLocalVector(g->dac, &lcell));
  /* convergence beyond N_max thickens the ice (mass is untouched), as Eq. 18 does for particles */
  PetscCall(DMDAVecGetArray(g->dac, cell, &cn));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      cn[j][i].N  = PetscMin(cn[j][i].N, nmax);
      cn[j][i].hi = cn[j][i].N > 0 ? cn[j][i].M / (rho_i * cn[j][i].N) : 0.0;
    }
  PetscCall(DMDAVecRestoreArray(g->dac, cell, &cn));
  PetscCall(MPIU_Allreduce(&lost, &glost, 1, MPIU_REAL, MPIU_SUM, g->comm));
  *mass_lost += glost;
  PetscCall(PetscLogEventEnd(EV_ADVECT, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}
