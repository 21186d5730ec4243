#include "ridging_impl.h"
#include "options.h"
#include "output.h"

PetscErrorCode RidgingCreate(MPI_Comm comm, Ridging *ridging)
{
  Ridging r;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&r));
  r->comm         = comm;
  r->side_cells   = 2;
  r->steady_ratio = 1e-2;
  r->t_steady     = -1;
  *ridging        = r;
  PetscFunctionReturn(0);
}

PetscErrorCode RidgingSetFromOptions(Ridging r)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(r->comm, "ridging_", "Ridging test (Sec. 4): profile against the analytic steady ridge", NULL);
  PetscCall(OptionsBool("-check", "Compute the cross-wind profile and compare it with the analytic steady ridge (wind along x)",
                        NULL, r->enabled, &r->enabled, NULL));
  PetscCall(
      OptionsBool("-free_edge",
                  "Compare with the steady state of a free up-wind edge: level ice t_i0 over K_p t_i0^2/(4 tau_a), where the "
                  "stress rises from 0 to the level ice's yield, then the ridge; false: the paper's profile, the ridge "
                  "from the edge (docs/ridging.md)",
                  NULL, r->free_edge, &r->free_edge, NULL));
  PetscCall(PetscOptionsInt("-side_cells", "Cells next to each side wall left out of the cross-wind average (cells), in [0, 100]",
                            NULL, r->side_cells, &r->side_cells, NULL));
  PetscCall(PetscOptionsReal(
      "-steady_ratio", "Steady state: the first time the kinetic energy falls below this fraction of its peak (1), in (0, 1)",
      NULL, r->steady_ratio, &r->steady_ratio, NULL));
  PetscCall(PetscOptionsReal(
      "-height_tol",
      "Fail the run if the ridge height misses the analytic one by more than this fraction (1), in [0, 1]; 0: no check", NULL,
      r->height_tol, &r->height_tol, NULL));
  PetscCall(PetscOptionsReal("-l2_tol",
                             "Fail the run if the profile's relative L2 error exceeds this (1), in [0, 10]; 0: no check", NULL,
                             r->l2_tol, &r->l2_tol, NULL));
  PetscCall(PetscOptionsReal("-cross_tol",
                             "Fail the run if the profile's cross-wind variation (the largest standard deviation across the "
                             "wind over the analytic height) exceeds this (1), in [0, 10]; 0: no check",
                             NULL, r->cross_tol, &r->cross_tol, NULL));
  PetscOptionsEnd();
  PetscCall(OptionsCheckInt(r->comm, "ridging_side_cells", r->side_cells, 0, 100));
  PetscCall(OptionsCheckReal(r->comm, "ridging_steady_ratio", "(dimensionless)", r->steady_ratio, 0.0, 1.0, RANGE_OPEN));
  PetscCall(OptionsCheckReal(r->comm, "ridging_height_tol", "(dimensionless)", r->height_tol, 0.0, 1.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(r->comm, "ridging_l2_tol", "(dimensionless)", r->l2_tol, 0.0, 10.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(r->comm, "ridging_cross_tol", "(dimensionless)", r->cross_tol, 0.0, 10.0, RANGE_CLOSED));
  PetscFunctionReturn(0);
}

/* The steady ridge of docs/ridging.md: at rest sigma_xx = -P/2 (Eq. 2) with N = 1, so
 * (K_p/4) d(h^2)/dx = tau_a and h^2 = t0^2 + 4 tau_a s / K_p, s measured from the ridge's up-wind
 * end; its length l holds the ice volume t0 L: (K_p / (6 tau_a)) [(t0^2 + 4 tau_a l/K_p)^(3/2) - t0^3] = t0 L. */
static PetscReal RidgeVolume(const Ridging r, PetscReal l)
{
  return r->kp / (6 * r->tau_a) * (PetscPowReal(r->t0 * r->t0 + 4 * r->tau_a * l / r->kp, 1.5) - PetscPowReal(r->t0, 3.0));
}

/* The along-wind coordinate of cell i's centre along the profile, measured downwind from the up-wind wall. */
static inline PetscReal Downwind(const Ridging r, PetscReal x)
{
  return r->sign > 0 ? x : r->L - x;
}

PetscErrorCode RidgingSetUp(Ridging r, Grid g, const Rheology *rh, Forcing forcing, PetscReal t0)
{
  PetscReal           a = 0, b, vol, tiny;
  const ForcingTerms *fo;

  PetscFunctionBeginUser;
  if (!r) PetscFunctionReturn(0);
  PetscCall(ForcingGetTerms(forcing, &fo));
  tiny = 1e-12 * PetscMax(fo->wind_speed, 1e-300) + 1e-12;
  /* the analytic ridge lies against the down-wind wall: a wind along x (270 or 90 degrees) or along y (180 or 0) */
  PetscCheck(fo->wind_speed > 0 && (PetscAbsReal(fo->va) < tiny || PetscAbsReal(fo->ua) < tiny), r->comm, PETSC_ERR_ARG_INCOMP,
             "-ridging_check needs a wind along a grid axis (-wind_direction 270, 90, 180 or 0; got %g) and -wind_speed > 0",
             (double)fo->wind_dir);
  r->axis = PetscAbsReal(fo->va) < tiny ? 0 : 1;
  r->sign = (r->axis ? fo->va : fo->ua) > 0 ? 1 : -1;
  r->n    = r->axis ? g->ny : g->nx;
  r->m    = r->axis ? g->nx : g->ny;
  r->d    = r->axis ? g->dy : g->dx;
  r->L    = r->axis ? g->ly : g->lx;
  PetscCheck(!g->side[r->axis ? (r->sign > 0 ? SIDE_NORTH : SIDE_SOUTH) : (r->sign > 0 ? SIDE_EAST : SIDE_WEST)], r->comm,
             PETSC_ERR_ARG_INCOMP, "-ridging_check needs a closed down-wind wall for the ridge to form against");
  PetscCheck(2 * r->side_cells < r->m, r->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "-ridging_side_cells %" PetscInt_FMT " leaves no row across the wind to average", r->side_cells);
  r->t0    = t0;
  r->kp    = rh->kp;
  r->tau_a = fo->rho_a * fo->Ca * fo->wind_speed * fo->wind_speed;
  /* A free edge carries no stress, and level ice yields only where the stress has reached K_p t0^2 / 4 (Eq. 2
   * with h = t0): over the length that the wind stress takes to build it, the ice stays level, and the ridge
   * holds the rest of the volume. The paper's profile starts the ridge at the edge, which is the limit of
   * strong compression: the level ice is 1/(c^2 - 1) of the ridge's length at a compression c = h_wall/t0. */
  r->apron = r->free_edge ? r->kp * t0 * t0 / (4 * r->tau_a) : 0;
  PetscCheck(r->apron < r->L, r->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "-ridging_free_edge: the level ice before the ridge (%g m) would be longer than the basin (%g m)", (double)r->apron,
             (double)r->L);
  b   = r->L - r->apron;
  vol = t0 * b;
  PetscCheck(RidgeVolume(r, b) > vol, r->comm, PETSC_ERR_ARG_OUTOFRANGE, "The analytic ridge would be longer than the basin");
  for (PetscInt it = 0; it < 200; it++) {
    PetscReal mid = 0.5 * (a + b);
    if (RidgeVolume(r, mid) < vol)
      a = mid;
    else
      b = mid;
  }
  r->height_an = PetscSqrtReal(t0 * t0 + 4 * r->tau_a * 0.5 * (a + b) / r->kp);
  r->length_an = 0.5 * (a + b) + r->apron; /* from the up-wind edge, as RidgingFinal() measures it */
  PetscCall(PetscMalloc2(r->n, &r->profile, r->n, &r->analytic));
  /* the analytic mean thickness of each cell: the profile averaged over the cell (a fine midpoint sum) */
  for (PetscInt i = 0; i < r->n; i++) {
    PetscReal sum = 0;
    for (PetscInt q = 0; q < 64; q++) {
      PetscReal dd = Downwind(r, (i + (q + 0.5) / 64) * r->d) - (r->L - r->length_an);
      sum += dd < 0 ? 0.0 : dd < r->apron ? t0 : PetscSqrtReal(t0 * t0 + 4 * r->tau_a * (dd - r->apron) / r->kp);
    }
    r->analytic[i] = sum / 64;
  }
  PetscCall(PetscPrintf(r->comm,
                        "Ridging: tau_a %.4f N/m^2, K_p %.1f N/m^3, analytic ridge %.1f m long, %.4f m high at the %s wall\n",
                        (double)r->tau_a, (double)r->kp, (double)r->length_an, (double)r->height_an,
                        r->axis ? (r->sign > 0 ? "north" : "south") : (r->sign > 0 ? "east" : "west")));
  if (r->free_edge)
    PetscCall(PetscPrintf(r->comm, "Ridging: free up-wind edge (-ridging_free_edge): level ice %.1f m long before the ridge\n",
                          (double)r->apron));
  PetscFunctionReturn(0);
}

/* Sums over the cells away from the side walls of f(c, i_along) into the along-wind array out (every rank). */
#define RIDGING_ACROSS_SUM(r, g, c, info, expr, loc)                                                                             \
  for (PetscInt j = (info).ys; j < (info).ys + (info).ym; j++)                                                                   \
    for (PetscInt i = (info).xs; i < (info).xs + (info).xm; i++) {                                                               \
      PetscInt along = (r)->axis ? j : i, across = (r)->axis ? i : j;                                                            \
      if (across < (r)->side_cells || across >= (r)->m - (r)->side_cells) continue;                                              \
      loc[along] += (expr);                                                                                                      \
    }

PetscErrorCode RidgingProfile(Ridging r, Grid g, Vec cell, PetscReal rho_i, PetscReal t, PetscBool write)
{
  const CellField **c;
  DMDALocalInfo     info;
  PetscReal        *loc;
  PetscInt          nrow;

  PetscFunctionBeginUser;
  if (!r) PetscFunctionReturn(0);
  nrow = r->m - 2 * r->side_cells;
  PetscCall(PetscCalloc1(r->n, &loc));
  PetscCall(DMDAGetLocalInfo(g->dac, &info));
  PetscCall(DMDAVecGetArrayRead(g->dac, cell, &c));
  RIDGING_ACROSS_SUM(r, g, c, info, c[j][i].M / (rho_i * nrow), loc);
  PetscCall(DMDAVecRestoreArrayRead(g->dac, cell, &c));
  PetscCall(MPIU_Allreduce(loc, r->profile, r->n, MPIU_REAL, MPIU_SUM, r->comm));
  PetscCall(PetscFree(loc));
  if (write) {
    for (PetscInt i = 0; i < r->n; i++)
      TextFilePrintf(&r->csv, "%.6g,%.6g,%.10g,%.10g\n", (double)t, (double)((i + 0.5) * r->d), (double)r->profile[i],
                     (double)r->analytic[i]);
    PetscCall(TextFileSync(&r->csv));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode RidgingHistory(Ridging r, PetscReal t, PetscReal ke)
{
  PetscFunctionBeginUser;
  if (!r) PetscFunctionReturn(0);
  r->ke_peak = PetscMax(r->ke_peak, ke);
  if (r->t_steady < 0 && t > 0 && ke < r->steady_ratio * r->ke_peak) r->t_steady = t;
  if (r->t_steady >= 0 && ke >= r->steady_ratio * r->ke_peak) r->t_steady = -1; /* it moved again: not steady yet */
  {
    PetscReal hmax = 0;
    for (PetscInt i = 0; r->profile && i < r->n; i++) hmax = PetscMax(hmax, r->profile[i]); /* the latest RidgingProfile() */
    TextFilePrintf(&r->hist, "%.6g,%.10g,%.10g\n", (double)t, (double)ke, (double)hmax);
    PetscCall(TextFileSync(&r->hist));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode RidgingFinal(Ridging r, Grid g, Vec cell, PetscReal rho_i)
{
  PetscReal         se = 0, sa = 0, me = 0, hmax = 0, edge = r ? r->L : 0;
  const CellField **c;
  DMDALocalInfo     info;
  PetscReal        *var, *gl;

  PetscFunctionBeginUser;
  if (!r) PetscFunctionReturn(0);
  PetscCall(RidgingProfile(r, g, cell, rho_i, 0, PETSC_FALSE));
  for (PetscInt i = 0; i < r->n; i++) {
    PetscReal e = r->profile[i] - r->analytic[i];
    se += e * e;
    sa += r->analytic[i] * r->analytic[i];
    me   = PetscMax(me, PetscAbsReal(e));
    hmax = PetscMax(hmax, r->profile[i]);
  }
  /* the ridge starts where the profile, read downwind, first reaches half the level-ice thickness */
  for (PetscInt q = 0; q < r->n; q++) {
    PetscInt i = r->sign > 0 ? q : r->n - 1 - q, prev = r->sign > 0 ? i - 1 : i + 1;
    if (r->profile[i] >= 0.5 * r->t0) {
      PetscReal h0 = q ? r->profile[prev] : 0, s0 = (q - 0.5) * r->d;
      edge = s0 + r->d * (0.5 * r->t0 - h0) / (r->profile[i] - h0);
      break;
    }
  }
  r->l2_err  = PetscSqrtReal(se / sa);
  r->max_err = me;
  r->height  = hmax;
  r->length  = r->L - edge;
  /* how much the profile varies across the wind, away from the side walls: the largest standard
   * deviation over the rows, relative to the ridge height */
  PetscCall(PetscCalloc2(r->n, &var, r->n, &gl));
  PetscCall(DMDAGetLocalInfo(g->dac, &info));
  PetscCall(DMDAVecGetArrayRead(g->dac, cell, &c));
  RIDGING_ACROSS_SUM(r, g, c, info, PetscSqr(c[j][i].M / rho_i - r->profile[along]), var);
  PetscCall(DMDAVecRestoreArrayRead(g->dac, cell, &c));
  PetscCall(MPIU_Allreduce(var, gl, r->n, MPIU_REAL, MPIU_SUM, r->comm));
  r->cross_var = 0;
  for (PetscInt i = 0; i < r->n; i++)
    r->cross_var = PetscMax(r->cross_var, PetscSqrtReal(gl[i] / (r->m - 2 * r->side_cells)) / r->height_an);
  PetscCall(PetscFree2(var, gl));
  {
    char steady[64] = "not reached"; /* the summary's steady_time_s is then -1 */
    if (r->t_steady >= 0) PetscCall(PetscSNPrintf(steady, sizeof(steady), "from t = %.0f s", (double)r->t_steady));
    PetscCall(PetscPrintf(r->comm,
                          "Ridging: ridge height %.4f m (analytic %.4f, %+.2f %%), length %.0f m (analytic %.0f); profile error "
                          "L2 %.2f %%, max %.4f m; cross-wind variation %.2f %%; steady (kinetic energy below %g of its peak) "
                          "%s\n",
                          (double)r->height, (double)r->height_an, (double)(100 * (r->height / r->height_an - 1)),
                          (double)r->length, (double)r->length_an, (double)(100 * r->l2_err), (double)r->max_err,
                          (double)(100 * r->cross_var), (double)r->steady_ratio, steady));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode RidgingWriteSummary(Ridging r, JSONWriter *w)
{
  PetscFunctionBeginUser;
  if (!r) PetscFunctionReturn(0);
  PetscCall(OutputJSONReal(w, "ridge_height_m", r->height));
  PetscCall(OutputJSONReal(w, "ridge_height_analytic_m", r->height_an));
  PetscCall(OutputJSONReal(w, "ridge_length_m", r->length));
  PetscCall(OutputJSONReal(w, "ridge_length_analytic_m", r->length_an));
  PetscCall(OutputJSONReal(w, "ridge_level_ice_analytic_m", r->apron));
  PetscCall(OutputJSONReal(w, "profile_error_L2_rel", r->l2_err));
  PetscCall(OutputJSONReal(w, "profile_error_max_m", r->max_err));
  PetscCall(OutputJSONReal(w, "cross_wind_variation_rel", r->cross_var));
  PetscCall(OutputJSONReal(w, "steady_time_s", r->t_steady));
  PetscFunctionReturn(0);
}

PetscErrorCode RidgingVerdict(Ridging r, char why[], size_t len)
{
  PetscFunctionBeginUser;
  why[0] = 0;
  if (!r) PetscFunctionReturn(0);
  if (r->height_tol > 0 && PetscAbsReal(r->height / r->height_an - 1) > r->height_tol)
    PetscCall(PetscSNPrintf(
        why, len, "Ridge height %.4f m misses the analytic %.4f m by %.2f %%, more than -ridging_height_tol %g",
        (double)r->height, (double)r->height_an, (double)(100 * (r->height / r->height_an - 1)), (double)r->height_tol));
  else if (r->l2_tol > 0 && !(r->l2_err <= r->l2_tol))
    PetscCall(PetscSNPrintf(why, len, "Profile L2 error %.4f exceeds -ridging_l2_tol %g", (double)r->l2_err, (double)r->l2_tol));
  else if (r->cross_tol > 0 && !(r->cross_var <= r->cross_tol))
    PetscCall(PetscSNPrintf(why, len, "Cross-wind variation %.4f of the profile exceeds -ridging_cross_tol %g",
                            (double)r->cross_var, (double)r->cross_tol));
  PetscFunctionReturn(0);
}

PetscErrorCode RidgingOpen(Ridging r, const char prefix[])
{
  char name[PETSC_MAX_PATH_LEN + 16];

  PetscFunctionBeginUser;
  if (!r) PetscFunctionReturn(0);
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_profile.csv", prefix));
  PetscCall(TextFileOpen(r->comm, name, PETSC_FALSE, &r->csv));
  TextFilePrintf(&r->csv, r->axis ? "time_s,y_m,h_mean_m,h_analytic_m\n" : "time_s,x_m,h_mean_m,h_analytic_m\n");
  PetscCall(TextFileSync(&r->csv));
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_history.csv", prefix));
  PetscCall(TextFileOpen(r->comm, name, PETSC_FALSE, &r->hist));
  TextFilePrintf(&r->hist, "time_s,kinetic_energy_J,ridge_height_m\n");
  PetscCall(TextFileSync(&r->hist));
  PetscFunctionReturn(0);
}

PetscErrorCode RidgingClose(Ridging r)
{
  PetscFunctionBeginUser;
  if (!r) PetscFunctionReturn(0);
  PetscCall(TextFileClose(&r->csv));
  PetscCall(TextFileClose(&r->hist));
  PetscFunctionReturn(0);
}

PetscErrorCode RidgingDestroy(Ridging *ridging)
{
  Ridging r = *ridging;

  PetscFunctionBeginUser;
  if (!r) PetscFunctionReturn(0);
  TextFileAbandon(&r->csv); /* closed and checked by RidgingClose() in a run that ends normally */
  TextFileAbandon(&r->hist);
  PetscCall(PetscFree2(r->profile, r->analytic));
  PetscCall(PetscFree(r));
  *ridging = NULL;
  PetscFunctionReturn(0);
}

PetscErrorCode RidgingStateItems(Ridging r, StateItem s[], PetscInt *n)
{
  PetscFunctionBeginUser;
  if (!r) PetscFunctionReturn(0);
  PetscCall(StateItemAdd(s, n, "ridging_ke_peak", PETSC_REAL, &r->ke_peak));
  PetscCall(StateItemAdd(s, n, "ridging_t_steady", PETSC_REAL, &r->t_steady));
  PetscFunctionReturn(0);
}

PetscErrorCode RidgingIsEnabled(Ridging r, PetscBool *enabled)
{
  PetscFunctionBeginUser;
  *enabled = r ? r->enabled : PETSC_FALSE;
  PetscFunctionReturn(0);
}

PetscErrorCode RidgingWriteOutput(Ridging r, Output out, PetscBool first)
{
  PetscFunctionBeginUser;
  if (!r) PetscFunctionReturn(0);
  PetscCall(OutputWriteProfile(out, "/ridging", "profile", r->n, r->profile, PETSC_FALSE));
  if (first) PetscCall(OutputWriteProfile(out, "/ridging", "profile_analytic", r->n, r->analytic, PETSC_TRUE));
  PetscFunctionReturn(0);
}
