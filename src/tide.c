#include "tide_impl.h"
#include "options.h"
#include "log.h"

/* Periods of the constituents the scenes may name (s). */
static const struct {
  const char *name;
  PetscReal   period;
} Constituents[] = {{"M2", 44714.16}, {"S2", 43200.00}, {"K1", 86164.09}, {"O1", 92949.63}};

PetscErrorCode TideCreate(MPI_Comm comm, Grid g, PetscReal f, PetscReal grav, Tide *tide)
{
  Tide      td;
  char     *names[TIDE_MAX], depth_file[PETSC_MAX_PATH_LEN] = "";
  PetscInt  nn = TIDE_MAX, na = TIDE_MAX, np = TIDE_MAX;
  PetscReal amp[TIDE_MAX] = {0}, ph[TIDE_MAX] = {0}, depth = 0, h_min = 3.0, cd = 2.5e-3, spinup = 2 * 86400.0,
            ramp = 12 * 3600.0, dt = 0;
  PetscBool set, seta, setp, other[8] = {PETSC_FALSE};

  PetscFunctionBeginUser;
  *tide = NULL;
  /* one block, read whole, so that -help lists every option of the tide whether or not the scene has one */
  PetscOptionsBegin(comm, "tide_", "Tide: 2D shallow-water model forced at the open sides", NULL);
  PetscCall(PetscOptionsStringArray("-constituents",
                                    "Tidal constituents of the boundary elevation (names): any of M2, S2, K1, O1; none: no tide "
                                    "(nothing of it is computed or allocated)",
                                    NULL, names, &nn, &set));
  PetscCall(PetscOptionsRealArray("-amplitudes",
                                  "Boundary amplitude of each constituent (m), in [0, 10]; no default: one a constituent", NULL,
                                  amp, &na, &seta));
  PetscCall(PetscOptionsRealArray("-phases",
                                  "Boundary phase lag of each constituent (degrees), in [0, 360]; no default: one a constituent",
                                  NULL, ph, &np, &setp));
  PetscCall(PetscOptionsString("-depth_file",
                               "Water depth at the cell centres (path, m, positive down): '#' comment lines, ny rows of nx "
                               "values, north row first",
                               NULL, depth_file, depth_file, sizeof(depth_file), &other[0]));
  PetscCall(
      PetscOptionsReal("-depth", "Uniform water depth without a depth file (m), in (0, 1e4]", NULL, depth, &depth, &other[1]));
  PetscCall(PetscOptionsReal("-depth_min", "Smallest depth of a sea cell (m), in (0, 1e3]", NULL, h_min, &h_min, &other[2]));
  PetscCall(PetscOptionsReal("-bottom_drag", "Quadratic bottom drag coefficient C_d (1), in [0, 1]", NULL, cd, &cd, &other[3]));
  PetscCall(
      PetscOptionsReal("-spinup", "Time the tide runs before the ice starts (s), in [0, 1e7]", NULL, spinup, &spinup, &other[4]));
  PetscCall(PetscOptionsReal("-ramp",
                             "Time over which the boundary forcing ramps up from 0 at the start of the spin-up (s), in [0, 1e7]",
                             NULL, ramp, &ramp, &other[5]));
  PetscCall(PetscOptionsReal("-dt", "Time step of the tide model (s), in [0, 1e5]; 0 chooses half the gravity-wave limit", NULL,
                             dt, &dt, &other[6]));
  PetscOptionsEnd();
  other[7] = (PetscBool)(seta || setp);
  if (!set) { /* no tide: nothing is allocated; an option of it given alone is a mistake */
    for (PetscInt k = 0; k < 8; k++)
      PetscCheck(!other[k], comm, PETSC_ERR_ARG_INCOMP,
                 "Options -tide_amplitudes, -tide_phases, -tide_depth_file, -tide_depth, -tide_depth_min, -tide_bottom_drag, "
                 "-tide_spinup, -tide_ramp and -tide_dt need -tide_constituents (M2, S2, K1, O1): one was given without it");
    PetscFunctionReturn(0);
  }
  PetscCall(PetscNew(&td));
  td->comm        = comm;
  td->grid        = g;
  td->f           = f;
  td->g           = grav;
  td->h_min       = h_min;
  td->cd          = cd;
  td->spinup      = spinup;
  td->ramp        = ramp;
  td->dt          = dt;
  td->depth_const = depth;
  td->ncons       = nn;
  PetscCall(PetscStrncpy(td->depth_file, depth_file, sizeof(td->depth_file)));
  PetscCheck(seta && na == nn, comm, PETSC_ERR_ARG_SIZ,
             "Option -tide_amplitudes needs one amplitude (m) per constituent of -tide_constituents (%" PetscInt_FMT
             "), got %" PetscInt_FMT,
             nn, seta ? na : 0);
  PetscCheck(!setp || np == nn, comm, PETSC_ERR_ARG_SIZ,
             "Option -tide_phases needs one phase (degrees) per constituent (%" PetscInt_FMT "), got %" PetscInt_FMT, nn, np);
  for (PetscInt k = 0; k < nn; k++) {
    PetscInt c = -1;
    for (PetscInt q = 0; q < 4; q++) {
      PetscBool same;
      PetscCall(PetscStrcasecmp(names[k], Constituents[q].name, &same));
      if (same) c = q;
    }
    PetscCheck(c >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE,
               "Option -tide_constituents: unknown constituent %s (valid: M2, S2, K1, O1)", names[k]);
    PetscCall(OptionsCheckReal(comm, "tide_amplitudes", "m", amp[k], 0.0, 10.0, RANGE_CLOSED));
    if (setp) PetscCall(OptionsCheckReal(comm, "tide_phases", "degrees", ph[k], 0.0, 360.0, RANGE_CLOSED));
    td->amp[k]   = amp[k];
    td->phase[k] = setp ? ph[k] * PETSC_PI / 180.0 : 0.0;
    td->omega[k] = 2 * PETSC_PI / Constituents[c].period;
    PetscCall(PetscStrncpy(td->names[k], Constituents[c].name, sizeof(td->names[k])));
    PetscCall(PetscFree(names[k]));
  }
  PetscCheck(td->depth_file[0] || td->depth_const > 0, comm, PETSC_ERR_ARG_WRONG,
             "The tide needs a depth: set -tide_depth_file (m, positive down) or -tide_depth (m)");
  PetscCall(OptionsCheckReal(comm, "tide_depth_min", "m", td->h_min, 0.0, 1e3, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(comm, "tide_bottom_drag", "(dimensionless)", td->cd, 0.0, 1.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(comm, "tide_spinup", "s", td->spinup, 0.0, 1e7, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(comm, "tide_ramp", "s", td->ramp, 0.0, 1e7, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(comm, "tide_dt", "s", td->dt, 0.0, 1e5, RANGE_CLOSED));
  PetscCheck(g->any_open, comm, PETSC_ERR_ARG_INCOMP,
             "The tide is forced at open sides: set one of -grid_west, -grid_east, -grid_south, -grid_north open");
  *tide = td;
  PetscFunctionReturn(0);
}

/* The forcing ramps in from the start of the spin-up, so the basin is not shocked. */
static PetscReal Ramp(Tide td, PetscReal t, PetscReal *dramp)
{
  PetscReal s = t + td->spinup;
  if (td->ramp <= 0 || s >= td->ramp) {
    *dramp = 0;
    return 1.0;
  }
  *dramp = s > 0 ? 1.0 / td->ramp : 0;
  return s > 0 ? s / td->ramp : 0.0;
}

PetscReal TideBoundaryElevation(Tide td, PetscReal t)
{
  PetscReal dr, r = Ramp(td, t, &dr), e = 0;
  for (PetscInt k = 0; k < td->ncons; k++) e += td->amp[k] * PetscCosReal(td->omega[k] * t - td->phase[k]);
  return r * e;
}

static PetscReal BoundaryRate(Tide td, PetscReal t)
{
  PetscReal dr, r = Ramp(td, t, &dr), e = 0, de = 0;
  for (PetscInt k = 0; k < td->ncons; k++) {
    e += td->amp[k] * PetscCosReal(td->omega[k] * t - td->phase[k]);
    de -= td->amp[k] * td->omega[k] * PetscSinReal(td->omega[k] * t - td->phase[k]);
  }
  return dr * e + r * de;
}

/* A sea cell on an open side: its elevation is the boundary's. */
static inline PetscBool BoundaryCell(Grid g, PetscInt i, PetscInt j)
{
  return (PetscBool)((i == 0 && g->side[SIDE_WEST]) || (i == g->nx - 1 && g->side[SIDE_EAST]) ||
                     (j == 0 && g->side[SIDE_SOUTH]) || (j == g->ny - 1 && g->side[SIDE_NORTH]));
}

/* The depth of cell (i, j); 0 outside the domain (the faces there carry no flow). */
static inline PetscReal HAt(Tide td, PetscInt i, PetscInt j)
{
  return (i < 0 || j < 0 || i >= td->grid->nx || j >= td->grid->ny) ? 0.0 : td->H[j * td->grid->nx + i];
}

/* Linear continuity, momentum with Coriolis (the four-point mean of the other component) and
 * quadratic bottom drag; faces on the domain's edge and at coasts carry no flow. */
static PetscErrorCode RHSLocal(DMDALocalInfo *info, PetscReal t, TideField **x, TideField **f, void *ctx)
{
  Tide             td = (Tide)ctx;
  Grid             g  = td->grid;
  const PetscInt   nx = g->nx, ny = g->ny;
  const PetscReal  dx = g->dx, dy = g->dy, rate = BoundaryRate(td, t);
  const PetscReal *H = td->H;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_TIDE, 0, 0, 0, 0));
  for (PetscInt j = info->ys; j < info->ys + info->ym; j++)
    for (PetscInt i = info->xs; i < info->xs + info->xm; i++) {
      /* elevation of cell (i, j) */
      if (i >= nx || j >= ny || GridLand(g, i, j))
        f[j][i].eta = 0;
      else if (BoundaryCell(g, i, j))
        f[j][i].eta = rate;
      else {
        PetscReal Hc = H[j * nx + i];
        PetscReal Hw = 0.5 * (Hc + HAt(td, i - 1, j)), He = 0.5 * (Hc + HAt(td, i + 1, j));
        PetscReal Hs = 0.5 * (Hc + HAt(td, i, j - 1)), Hn = 0.5 * (Hc + HAt(td, i, j + 1));
        f[j][i].eta = -(He * x[j][i + 1].u - Hw * x[j][i].u) / dx - (Hn * x[j + 1][i].v - Hs * x[j][i].v) / dy;
      }
      /* U at the x-face (i, j), between cells i-1 and i */
      if (j >= ny || i == 0 || i == nx || GridUFaceLand(g, i, j))
        f[j][i].u = 0;
      else {
        PetscReal Hu = 0.5 * (H[j * nx + i - 1] + H[j * nx + i]);
        PetscReal vb = 0.25 * (x[j][i - 1].v + x[j][i].v + x[j + 1][i - 1].v + x[j + 1][i].v);
        PetscReal sp = PetscSqrtReal(x[j][i].u * x[j][i].u + vb * vb);
        f[j][i].u    = td->f * vb - td->g * (x[j][i].eta - x[j][i - 1].eta) / dx - td->cd * sp * x[j][i].u / Hu;
      }
      /* V at the y-face (i, j), between cells j-1 and j */
      if (i >= nx || j == 0 || j == ny || GridVFaceLand(g, i, j))
        f[j][i].v = 0;
      else {
        PetscReal Hv = 0.5 * (H[(j - 1) * nx + i] + H[j * nx + i]);
        PetscReal ub = 0.25 * (x[j - 1][i].u + x[j - 1][i + 1].u + x[j][i].u + x[j][i + 1].u);
        PetscReal sp = PetscSqrtReal(x[j][i].v * x[j][i].v + ub * ub);
        f[j][i].v    = -td->f * ub - td->g * (x[j][i].eta - x[j - 1][i].eta) / dy - td->cd * sp * x[j][i].v / Hv;
      }
    }
  PetscCall(PetscLogEventEnd(EV_TIDE, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode TideSetUp(Tide td)
{
  Grid           g = td->grid;
  TideField    **x;
  DMDALocalInfo  info;
  const PetscInt n = g->nx * g->ny;

  PetscFunctionBeginUser;
  PetscCall(PetscLogStagePush(IcePICStages[STAGE_TIDE]));
  PetscCall(PetscMalloc1(n, &td->H));
  if (td->depth_file[0]) PetscCall(GridReadCellValues(g, "tide_depth_file", td->depth_file, 1, -1e4, 1e4, td->H));
  td->hmax = 0;
  for (PetscInt k = 0; k < n; k++) {
    PetscReal h = td->depth_file[0] ? td->H[k] : td->depth_const;
    td->H[k]    = g->land && g->land[k] ? 0.0 : PetscMax(h, td->h_min); /* ETOPO5 is too shallow at coasts */
    td->hmax    = PetscMax(td->hmax, td->H[k]);
  }
  if (td->dt <= 0) { /* explicit RK: half the limit of the fastest gravity wave */
    PetscReal c = PetscSqrtReal(td->g * td->hmax);
    td->dt      = 0.5 / (c * PetscSqrtReal(1.0 / (g->dx * g->dx) + 1.0 / (g->dy * g->dy)));
  }
  PetscCall(GridCreateNodeDA(g, 3, 1, &td->da));
  PetscCall(DMDASetFieldName(td->da, 0, "eta"));
  PetscCall(DMDASetFieldName(td->da, 1, "u"));
  PetscCall(DMDASetFieldName(td->da, 2, "v"));
  PetscCall(DMCreateGlobalVector(td->da, &td->X));
  /* at rest, at the boundary's elevation at the start of the spin-up */
  td->t = -td->spinup;
  PetscCall(VecSet(td->X, 0.0));
  PetscCall(DMDAVecGetArray(td->da, td->X, &x));
  PetscCall(DMDAGetLocalInfo(td->da, &info));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++)
      if (i < g->nx && j < g->ny && !GridLand(g, i, j) && BoundaryCell(g, i, j)) x[j][i].eta = TideBoundaryElevation(td, td->t);
  PetscCall(DMDAVecRestoreArray(td->da, td->X, &x));
  PetscCall(TSCreate(td->comm, &td->ts));
  PetscCall(TSSetOptionsPrefix(td->ts, "tide_"));
  PetscCall(TSSetDM(td->ts, td->da));
  PetscCall(TSSetProblemType(td->ts, TS_NONLINEAR));
  PetscCall(DMDATSSetRHSFunctionLocal(td->da, INSERT_VALUES, (DMDATSRHSFunctionLocal)RHSLocal, td));
  PetscCall(TSSetType(td->ts, TSRK));
  PetscCall(TSRKSetType(td->ts, TSRK3BS));
  PetscCall(TSSetTimeStep(td->ts, td->dt));
  PetscCall(TSSetTime(td->ts, td->t));
  PetscCall(TSSetMaxSteps(td->ts, PETSC_MAX_INT));
  PetscCall(TSSetExactFinalTime(td->ts, TS_EXACTFINALTIME_MATCHSTEP));
  {
    TSAdapt adapt; /* a fixed step below the gravity-wave limit; -tide_ts_adapt_type may change it */
    PetscCall(TSGetAdapt(td->ts, &adapt));
    PetscCall(TSAdaptSetType(adapt, TSADAPTNONE));
  }
  PetscCall(TSSetFromOptions(td->ts));
  PetscCall(PetscLogStagePop());
  PetscCall(TideAdvance(td, 0.0, NULL));
  PetscFunctionReturn(0);
}

PetscErrorCode TideAdvance(Tide td, PetscReal t, Vec W)
{
  Grid              g = td->grid;
  const TideField **x;
  FaceField       **w;
  DMDALocalInfo     info;

  PetscFunctionBeginUser;
  PetscCall(PetscLogStagePush(IcePICStages[STAGE_TIDE]));
  if (t > td->t) {
    PetscCall(TSSetMaxTime(td->ts, t));
    PetscCall(TSSetTimeStep(td->ts, td->dt)); /* the last step of a solve is shortened to land on t: restore it */
    PetscCall(TSSolve(td->ts, td->X));
    PetscCall(TSGetTime(td->ts, &td->t));
    {
      PetscReal nrm;
      PetscCall(VecNorm(td->X, NORM_INFINITY, &nrm));
      PetscCheck(!PetscIsInfOrNanReal(nrm) && nrm < 1e3, td->comm, PETSC_ERR_FP,
                 "The tide model blew up at t = %g s (largest |eta|, |u|, |v| = %g): reduce -tide_dt (%g s)", (double)td->t,
                 (double)nrm, (double)td->dt);
    }
  }
  if (W) {
    PetscCall(DMDAVecGetArrayRead(td->da, td->X, &x));
    PetscCall(DMDAVecGetArray(g->dau, W, &w));
    PetscCall(DMDAGetLocalInfo(td->da, &info));
    for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
      for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
        w[j][i].u = x[j][i].u;
        w[j][i].v = x[j][i].v;
      }
    PetscCall(DMDAVecRestoreArray(g->dau, W, &w));
    PetscCall(DMDAVecRestoreArrayRead(td->da, td->X, &x));
  }
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

PetscErrorCode TideDestroy(Tide *tide)
{
  PetscFunctionBeginUser;
  if (!*tide) PetscFunctionReturn(0);
  PetscCall(TSDestroy(&(*tide)->ts));
  PetscCall(VecDestroy(&(*tide)->X));
  PetscCall(DMDestroy(&(*tide)->da));
  PetscCall(PetscFree((*tide)->H));
  PetscCall(PetscFree(*tide));
  PetscFunctionReturn(0);
}

PetscErrorCode TideStateItems(Tide t, StateItem s[], PetscInt *n)
{
  PetscFunctionBeginUser;
  if (!t) PetscFunctionReturn(0);
  PetscCall(StateItemAdd(s, n, "tide_time", PETSC_REAL, &t->t));
  PetscFunctionReturn(0);
}

PetscErrorCode TideGetState(Tide t, DM *da, Vec *X)
{
  PetscFunctionBeginUser;
  if (da) *da = t ? t->da : NULL;
  if (X) *X = t ? t->X : NULL;
  PetscFunctionReturn(0);
}

PetscErrorCode TideRestartStep(Tide t)
{
  PetscFunctionBeginUser;
  if (t) PetscCall(TSRestartStep(t->ts));
  PetscFunctionReturn(0);
}

PetscErrorCode TideRestart(Tide t)
{
  PetscFunctionBeginUser;
  if (!t) PetscFunctionReturn(0);
  PetscCall(TSSetTime(t->ts, t->t));
  PetscCall(TSRestartStep(t->ts));
  PetscFunctionReturn(0);
}
