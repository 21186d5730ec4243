#include "diagnostics_impl.h"
#include "options.h"
#include "log.h"

PetscErrorCode DiagnosticsCreate(MPI_Comm comm, Diagnostics *diag)
{
  Diagnostics d;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&d));
  d->comm         = comm;
  d->mass_tol     = 1e-12;
  d->speed_factor = 2.0;
  d->courant_max  = 1.0;
  d->ringing      = PETSC_TRUE;
  d->its_max      = -1;
  *diag           = d;
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsSetFromOptions(Diagnostics d)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(d->comm, "check_", "Checks: conservation and sanity, enforced every step", NULL);
  PetscCall(PetscOptionsReal("-mass_tol", "Largest relative difference between grid and particle ice mass (1), in (0, 1]", NULL,
                             d->mass_tol, &d->mass_tol, NULL));
  PetscCall(OptionsBool("-return_to_start", "At the end, compare the concentration with the initial one (after a full turn, say)",
                        NULL, d->return_check, &d->return_check, NULL));
  PetscCall(PetscOptionsReal("-speed_max",
                             "Stop if any face speed (ice or open water) exceeds this bound, a free-drift speed say (m/s), "
                             "in [0, 1e3]; 0: unchecked",
                             NULL, d->speed_max, &d->speed_max, NULL));
  PetscCall(PetscOptionsReal(
      "-speed_factor",
      "Cut a step (and stop once its retries run out) whose largest face speed exceeds this many times the largest free "
      "drift of the run, sqrt(|f| / (rho_w C_w)) of the force f at a face of the wind and tilt (each step) and of the "
      "initial ice's pressure, plus the fastest water, or the initial speed if faster (1), in [1, 1e6]; 0: unchecked",
      NULL, d->speed_factor, &d->speed_factor, NULL));
  PetscCall(
      PetscOptionsInt("-snes_its_max",
                      "Stop if an accepted step's momentum solve took more nonlinear iterations than this (iterations), in [-1, "
                      "1e6]; -1: any (a regression check: ice at rest must converge at once)",
                      NULL, d->its_max, &d->its_max, NULL));
  PetscCall(
      PetscOptionsReal("-courant_max",
                       "Stop if the ice crosses more than this many cells in one step (max ice speed x dt / cell side) (1), "
                       "in [0, 1e3]; 0: unchecked. The pressure of a step is that of its start, so ice crossing more than a "
                       "cell in one step piles up unopposed",
                       NULL, d->courant_max, &d->courant_max, NULL));
  PetscCall(OptionsBool("-ringing",
                        "Refuse a theta method (-ts_type theta or cn, theta < 1) whose step does not resolve the fastest "
                        "decay of the velocity (rate dt > 1/(1 - theta)): that mode would change sign every step",
                        NULL, d->ringing, &d->ringing, NULL));
  PetscOptionsEnd();
  if (d->speed_factor != 0)
    PetscCall(OptionsCheckReal(d->comm, "check_speed_factor", "(dimensionless)", d->speed_factor, 1.0, 1e6, RANGE_CLOSED));
  PetscCall(OptionsCheckInt(d->comm, "check_snes_its_max", d->its_max, -1, 1000000));
  PetscCall(OptionsCheckReal(d->comm, "check_mass_tol", "(relative)", d->mass_tol, 0.0, 1.0, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(d->comm, "check_speed_max", "m/s", d->speed_max, 0.0, 1e3, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(d->comm, "check_courant_max", "(cells per step)", d->courant_max, 0.0, 1e3, RANGE_CLOSED));
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsCheckMass(Diagnostics d, Grid g, PetscReal expected, Vec cell, PetscReal rho_i)
{
  PetscReal sumM, maxM, err;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_CHECK, 0, 0, 0, 0));
  PetscCall(VecStrideNorm(cell, 0, NORM_1, &sumM)); /* M >= 0: the 1-norm is the sum */
  PetscCall(VecStrideMax(cell, 0, NULL, &maxM));
  PetscCall(VecStrideMin(cell, 0, NULL, &d->min_M));
  PetscCall(VecStrideMax(cell, 2, NULL, &d->max_N));
  PetscCall(VecStrideMin(cell, 2, NULL, &d->min_N));
  d->mass_grid    = sumM * g->dx * g->dy;
  d->max_h        = maxM / rho_i;
  err             = expected > 0 ? PetscAbsReal(d->mass_grid - expected) / expected : d->mass_grid;
  d->mass_err_max = PetscMax(d->mass_err_max, err);
  PetscCheck(!PetscIsInfOrNanReal(d->mass_grid), d->comm, PETSC_ERR_FP, "The grid ice mass is not finite");
  /* the kernels' weights are positive and N is capped at N_max <= 1: anything else is a defect */
  PetscCheck(d->min_M >= 0 && d->min_N >= 0 && d->max_N <= 1 + 1e-12, d->comm, PETSC_ERR_PLIB,
             "Grid fields out of bounds: M min %g kg/m^2 (>= 0), N in [%g, %g] (within [0, 1])", (double)d->min_M,
             (double)d->min_N, (double)d->max_N);
  PetscCheck(err <= d->mass_tol, d->comm, PETSC_ERR_PLIB,
             "Grid ice mass %.15g kg differs from the ice mass %.15g kg by %g (relative), more than -check_mass_tol %g",
             (double)d->mass_grid, (double)expected, (double)err, (double)d->mass_tol);
  PetscCall(PetscLogEventEnd(EV_CHECK, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsVelocity(Diagnostics d, Grid g, Vec U, Vec cell, PetscReal snow_load, PetscReal rho_s, Vec snow)
{
  Vec                 lu;
  const FaceField   **u;
  const CellField   **c;
  const PetscScalar **vs  = NULL;
  DM                  das = NULL;
  DMDALocalInfo       info;
  PetscReal           loc[6] = {0, 0, 0, 0, 0, 0}, glob[6], vmax[2] = {0, 0}, gmax[2];

  PetscFunctionBeginUser;
  PetscCall(DMGetLocalVector(g->dau, &lu));
  PetscCall(DMGlobalToLocal(g->dau, U, INSERT_VALUES, lu));
  PetscCall(DMDAVecGetArrayRead(g->dau, lu, &u));
  PetscCall(DMDAVecGetArrayRead(g->dac, cell, &c));
  if (snow) {
    PetscCall(VecGetDM(snow, &das));
    PetscCall(DMDAVecGetArrayRead(das, snow, &vs));
  }
  PetscCall(DMDAGetLocalInfo(g->dac, &info));
  /* kinetic energy of the ice and its snow, with the velocity averaged to cell centres; the ice's mean velocity, its
   * momentum over its mass, where there is ice (open water and land would pull a plain mean of the cells to zero, or
   * push it past the ice's own speed with a drifting skin) */
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      PetscReal uc = 0.5 * (u[j][i].u + u[j][i + 1].u), vc = 0.5 * (u[j][i].v + u[j + 1][i].v);
      loc[0] += 0.5 * (c[j][i].M + (vs ? rho_s * vs[j][i] : snow_load * c[j][i].N)) * (uc * uc + vc * vc) * g->dx * g->dy;
      /* the ice's own speed, at cells with at least 1 % ice: open water drifts as a massless skin */
      if (c[j][i].N > 0.01) {
        vmax[0] = PetscMax(vmax[0], PetscSqrtReal(uc * uc + vc * vc));
        loc[1] += c[j][i].M * uc;
        loc[2] += c[j][i].M * vc;
        loc[3] += uc * uc + vc * vc;
        loc[4] += 1;
        loc[5] += c[j][i].M;
      }
    }
  PetscCall(GridFaceSpeed2MaxLocal(g, u, &vmax[1])); /* every face, open water included */
  if (snow) PetscCall(DMDAVecRestoreArrayRead(das, snow, &vs));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, cell, &c));
  PetscCall(DMDAVecRestoreArrayRead(g->dau, lu, &u));
  PetscCall(DMRestoreLocalVector(g->dau, &lu));
  PetscCall(MPIU_Allreduce(loc, glob, 6, MPIU_REAL, MPIU_SUM, d->comm));
  PetscCall(MPIU_Allreduce(vmax, gmax, 2, MPIU_REAL, MPIU_MAX, d->comm));
  d->max_ice_speed = gmax[0];
  d->max_speed     = PetscSqrtReal(gmax[1]);
  PetscCheck(!PetscIsInfOrNanReal(glob[0]), d->comm, PETSC_ERR_FP, "The ice's kinetic energy is not finite");
  /* the bound holds for open water too, which drifts as a thin skin of -momentum_mass_min */
  PetscCheck(d->speed_max <= 0 || d->max_speed <= d->speed_max, d->comm, PETSC_ERR_PLIB,
             "The largest face speed %g m/s (the ice's %g m/s) exceeds -check_speed_max %g m/s", (double)d->max_speed,
             (double)d->max_ice_speed, (double)d->speed_max);
  d->kinetic_energy = glob[0];
  d->rms_ice_speed  = glob[4] > 0 ? PetscSqrtReal(glob[3] / glob[4]) : 0.0;
  d->mean_u         = glob[5] > 0 ? glob[1] / glob[5] : 0.0;
  d->mean_v         = glob[5] > 0 ? glob[2] / glob[5] : 0.0;
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsSaveStart(Diagnostics d, Grid g, Vec cell, const PetscReal *exact_N)
{
  PetscFunctionBeginUser;
  if (!d->return_check) PetscFunctionReturn(0);
  PetscCall(VecDuplicate(cell, &d->cell0));
  PetscCall(VecCopy(cell, d->cell0));
  /* Where the ice came from cell values, measure against them, not against their interpolation to
   * the grid: the kernel's smoothing of the start is part of the method's error. */
  d->return_exact = (PetscBool)(exact_N != NULL);
  if (exact_N) {
    CellField   **c0;
    DMDALocalInfo info;
    PetscCall(DMDAGetLocalInfo(g->dac, &info));
    PetscCall(DMDAVecGetArray(g->dac, d->cell0, &c0));
    for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
      for (PetscInt i = info.xs; i < info.xs + info.xm; i++) c0[j][i].N = exact_N[j * g->nx + i];
    PetscCall(DMDAVecRestoreArray(g->dac, d->cell0, &c0));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsReturnToStart(Diagnostics d, Grid g, Vec cell)
{
  const CellField **c, **c0;
  Vec               l0;
  DMDALocalInfo     info;
  /* sums: |dN|, dN^2, N0, N0^2, N, M, M0, cells in one set only, edge faces of the initial set */
  PetscReal loc[9] = {0}, glob[9], lmax[3] = {0, -PETSC_MAX_REAL, 0}, gmax[3], lmin = PETSC_MAX_REAL, gmin;

  PetscFunctionBeginUser;
  if (!d->return_check) PetscFunctionReturn(0);
  PetscCall(DMDAGetLocalInfo(g->dac, &info));
  PetscCall(DMGetLocalVector(g->dac, &l0));
  PetscCall(DMGlobalToLocal(g->dac, d->cell0, INSERT_VALUES, l0));
  PetscCall(DMDAVecGetArrayRead(g->dac, cell, &c));
  PetscCall(DMDAVecGetArrayRead(g->dac, l0, &c0));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      PetscReal N = c[j][i].N, N0 = c0[j][i].N, e = N - N0;
      PetscBool in = (PetscBool)(N >= 0.5), in0 = (PetscBool)(N0 >= 0.5);
      loc[0] += PetscAbsReal(e);
      loc[1] += e * e;
      loc[2] += PetscAbsReal(N0);
      loc[3] += N0 * N0;
      loc[4] += N;
      loc[5] += c[j][i].M;
      loc[6] += c0[j][i].M;
      loc[7] += (in != in0);
      /* faces between an inside and an outside cell of the initial field, east and north of this cell */
      if (i + 1 < g->nx && in0 != (c0[j][i + 1].N >= 0.5)) loc[8] += g->dy;
      if (j + 1 < g->ny && in0 != (c0[j + 1][i].N >= 0.5)) loc[8] += g->dx;
      lmax[0] = PetscMax(lmax[0], PetscAbsReal(e));
      lmax[1] = PetscMax(lmax[1], N);
      lmax[2] = PetscMax(lmax[2], PetscAbsReal(N0));
      lmin    = PetscMin(lmin, N);
    }
  PetscCall(DMDAVecRestoreArrayRead(g->dac, l0, &c0));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, cell, &c));
  PetscCall(DMRestoreLocalVector(g->dac, &l0));
  PetscCall(MPIU_Allreduce(loc, glob, 9, MPIU_REAL, MPIU_SUM, d->comm));
  PetscCall(MPIU_Allreduce(lmax, gmax, 3, MPIU_REAL, MPIU_MAX, d->comm));
  PetscCall(MPIU_Allreduce(&lmin, &gmin, 1, MPIU_REAL, MPIU_MIN, d->comm));
  d->ret_l1         = glob[0] / glob[2];
  d->ret_l2         = PetscSqrtReal(glob[1] / glob[3]);
  d->ret_linf       = gmax[0] / gmax[2];
  d->ret_edge       = glob[8] > 0 ? glob[7] * g->dx * g->dy / glob[8] : 0.0;
  d->ret_area_ratio = glob[4] / (glob[2]);
  d->ret_mass_ratio = glob[5] / glob[6];
  d->ret_nmin       = gmin;
  d->ret_nmax       = gmax[1];
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsDestroy(Diagnostics *diag)
{
  PetscFunctionBeginUser;
  if (*diag) PetscCall(VecDestroy(&(*diag)->cell0));
  PetscCall(PetscFree(*diag));
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteReturn(Diagnostics d, JSONWriter *w)
{
  PetscFunctionBeginUser;
  if (!d->return_check) PetscFunctionReturn(0);
  PetscCall(OutputJSONString(w, "return_reference", d->return_exact ? "initial_data" : "start_grid"));
  PetscCall(OutputJSONReal(w, "return_N_error_L1", d->ret_l1));
  PetscCall(OutputJSONReal(w, "return_N_error_L2", d->ret_l2));
  PetscCall(OutputJSONReal(w, "return_N_error_Linf", d->ret_linf));
  PetscCall(OutputJSONReal(w, "return_edge_error_m", d->ret_edge));
  PetscCall(OutputJSONReal(w, "return_area_ratio", d->ret_area_ratio));
  PetscCall(OutputJSONReal(w, "return_mass_ratio", d->ret_mass_ratio));
  PetscCall(OutputJSONReal(w, "return_N_min", d->ret_nmin));
  PetscCall(OutputJSONReal(w, "return_N_max", d->ret_nmax));
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsRecordPeaks(Diagnostics d, PetscReal t)
{
  PetscFunctionBeginUser;
  if (d->max_h > d->max_h_run) {
    d->max_h_run = d->max_h;
    d->max_h_at  = t;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsCheckCourant(Diagnostics d, Grid g, PetscReal dt, PetscReal t)
{
  PetscReal cell = PetscMin(g->dx, g->dy), c = d->max_ice_speed * dt / cell;

  PetscFunctionBeginUser;
  d->courant_peak = PetscMax(d->courant_peak, c);
  /* The momentum step is implicit in the velocity but takes the pressure (Eq. 5) of the ice at the start of the step:
   * ice that crosses more than a cell in one step builds a ridge the grid never pushed back against. The particles'
   * sub-steps (-particles_courant_max) make their paths accurate, not the momentum step. */
  PetscCheck(d->courant_max <= 0 || c <= d->courant_max, d->comm, PETSC_ERR_PLIB,
             "At t = %g s the ice crossed %.3g cells in one step (ice speed %g m/s x -ts_dt %g s / cell %g m), more than "
             "-check_courant_max %g: the step's pressure is that of its start, so the ice piled up unopposed and the thickness "
             "would be nonsense. Shorten -ts_dt to at most %.3g s, or give -check_courant_max 0 to go on regardless",
             (double)t, (double)c, (double)d->max_ice_speed, (double)dt, (double)cell, (double)d->courant_max,
             (double)(d->courant_max * cell / d->max_ice_speed));
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsView(Diagnostics d, JSONWriter *w)
{
  PetscFunctionBeginUser;
  if (!w) {
    if (d->return_check)
      PetscCall(
          PetscPrintf(d->comm,
                      "  back at the start: N error L1 %.4f, L2 %.4f, Linf %.4f; edge displacement %.1f m; area ratio %.6f, "
                      "mass ratio %.15f; N in [%.4f, %.4f]\n",
                      (double)d->ret_l1, (double)d->ret_l2, (double)d->ret_linf, (double)d->ret_edge, (double)d->ret_area_ratio,
                      (double)d->ret_mass_ratio, (double)d->ret_nmin, (double)d->ret_nmax));
    PetscCall(PetscPrintf(d->comm, "  max mean thickness %g m over the run (at t = %g s), %g m at the end\n",
                          (double)d->max_h_run, (double)d->max_h_at, (double)d->max_h));
    PetscCall(PetscPrintf(d->comm, "  at the end: max ice speed %g m/s (max face speed %g m/s, open water included)\n",
                          (double)d->max_ice_speed, (double)d->max_speed));
    PetscFunctionReturn(0);
  }
  PetscCall(OutputJSONReal(w, "ice_courant_max", d->courant_peak));
  PetscCall(OutputJSONReal(w, "mass_initial_kg", d->mass_initial));
  PetscCall(OutputJSONReal(w, "mass_grid_kg", d->mass_grid));
  PetscCall(OutputJSONReal(w, "mass_grid_rel_error_max", d->mass_err_max));
  PetscCall(WriteReturn(d, w));
  PetscCall(OutputJSONReal(w, "max_mean_thickness_m", d->max_h_run));
  PetscCall(OutputJSONReal(w, "max_mean_thickness_time_s", d->max_h_at));
  PetscCall(OutputJSONReal(w, "max_mean_thickness_final_m", d->max_h));
  PetscCall(OutputJSONReal(w, "max_speed_m_s", d->max_speed));
  PetscCall(OutputJSONReal(w, "max_ice_speed_m_s", d->max_ice_speed));
  PetscCall(OutputJSONReal(w, "grid_N_min", d->min_N));
  PetscCall(OutputJSONReal(w, "grid_N_max", d->max_N));
  PetscCall(OutputJSONReal(w, "grid_M_min_kg_m2", d->min_M));
  PetscCall(OutputJSONReal(w, "rms_ice_speed_m_s", d->rms_ice_speed));
  PetscCall(OutputJSONReal(w, "kinetic_energy_J", d->kinetic_energy));
  PetscCall(OutputJSONReal(w, "mean_u_m_s", d->mean_u));
  PetscCall(OutputJSONReal(w, "mean_v_m_s", d->mean_v));
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsStateItems(Diagnostics d, StateItem s[], PetscInt *n)
{
  PetscFunctionBeginUser;
  PetscCall(StateItemAdd(s, n, "mass_initial", PETSC_REAL, &d->mass_initial));
  PetscCall(StateItemAdd(s, n, "mass_err_max", PETSC_REAL, &d->mass_err_max));
  PetscCall(StateItemAdd(s, n, "ice_courant_max", PETSC_REAL, &d->courant_peak));
  PetscCall(StateItemAdd(s, n, "max_mean_thickness", PETSC_REAL, &d->max_h_run));
  PetscCall(StateItemAdd(s, n, "max_mean_thickness_time", PETSC_REAL, &d->max_h_at));
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsGetChecks(Diagnostics d, PetscReal *speed_factor, PetscBool *ringing, PetscInt *its_max)
{
  PetscFunctionBeginUser;
  *speed_factor = d->speed_factor;
  *ringing      = d->ringing;
  *its_max      = d->its_max;
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsSetInitialMass(Diagnostics d, PetscReal mass)
{
  PetscFunctionBeginUser;
  d->mass_initial = mass;
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsGetMass(Diagnostics d, PetscReal *initial, PetscReal *err_max)
{
  PetscFunctionBeginUser;
  if (initial) *initial = d->mass_initial;
  if (err_max) *err_max = d->mass_err_max;
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsGetEnergy(Diagnostics d, PetscReal *kinetic_energy, PetscReal *rms_ice_speed)
{
  PetscFunctionBeginUser;
  if (kinetic_energy) *kinetic_energy = d->kinetic_energy;
  if (rms_ice_speed) *rms_ice_speed = d->rms_ice_speed;
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsGetMaxima(Diagnostics d, PetscReal *max_h, PetscReal *max_ice_speed)
{
  PetscFunctionBeginUser;
  if (max_h) *max_h = d->max_h;
  if (max_ice_speed) *max_ice_speed = d->max_ice_speed;
  PetscFunctionReturn(0);
}

PetscErrorCode DiagnosticsGetStart(Diagnostics d, Vec *cell0)
{
  PetscFunctionBeginUser;
  *cell0 = d->cell0;
  PetscFunctionReturn(0);
}
