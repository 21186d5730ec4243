#include "momentum.h"
#include "options.h"
#include "log.h"

const char *const MomentumTypes[]   = {"vp", "prescribed", "MomentumType", "MOMENTUM_", NULL};
const char *const PrescribedTypes[] = {"uniform", "rotation", "PrescribedType", "PRESCRIBED_", NULL};

PetscErrorCode MomentumCreate(MPI_Comm comm, Momentum *momentum)
{
  Momentum m;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&m));
  m->comm         = comm;
  m->mass_min     = 1.0;
  m->retry_max    = 4;
  m->retry_factor = 0.5;
  m->dt           = 9.0;
  m->max_time     = 3600.0;
  m->max_steps    = PETSC_MAX_INT;
  *momentum       = m;
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetFromOptions(Momentum m)
{
  PetscInt  nc = 2;
  PetscBool set;

  PetscFunctionBeginUser;
  PetscOptionsBegin(m->comm, "momentum_",
                    "Momentum: the implicit VP solve (TS, SNES and KSP take their own -ts_, -snes_, -ksp_, -pc_ options)", NULL);
  PetscCall(PetscOptionsReal("-u0", "Initial x-velocity of the ice, uniform (m/s), in [-100, 100]", NULL, m->u0, &m->u0, NULL));
  PetscCall(PetscOptionsReal("-v0", "Initial y-velocity of the ice, uniform (m/s), in [-100, 100]", NULL, m->v0, &m->v0, NULL));
  PetscCall(PetscOptionsEnum(
      "-type", "vp: solve the viscous-plastic momentum equation; prescribed: a velocity field given by -prescribed_*", NULL,
      MomentumTypes, (PetscEnum)m->type, (PetscEnum *)&m->type, NULL));
  PetscCall(PetscOptionsReal(
      "-mass_min",
      "Minimum ice mass per area at a face (kg/m^2), in (0, 1e4]; below it the face is free drift of this mass (open water)",
      NULL, m->mass_min, &m->mass_min, NULL));
  PetscCall(PetscOptionsInt("-retry_max", "Retries of a step whose nonlinear solve failed (1), in [0, 30]", NULL, m->retry_max,
                            &m->retry_max, NULL));
  PetscCall(PetscOptionsReal("-retry_factor", "Time-step factor of each retry (1), in (0, 1)", NULL, m->retry_factor,
                             &m->retry_factor, NULL));
  PetscOptionsEnd();
  if (m->type == MOMENTUM_PRESCRIBED) {
    PetscOptionsBegin(m->comm, "prescribed_", "Prescribed velocity (with -momentum_type prescribed; no momentum solve)", NULL);
    PetscCall(PetscOptionsEnum(
        "-velocity", "The field: uniform (-prescribed_u, -prescribed_v) or rotation (-prescribed_omega about -prescribed_center)",
        NULL, PrescribedTypes, (PetscEnum)m->prescribed, (PetscEnum *)&m->prescribed, NULL));
    PetscCall(PetscOptionsReal("-u", "Uniform x-velocity (m/s), in [-100, 100]", NULL, m->pu, &m->pu, NULL));
    PetscCall(PetscOptionsReal("-v", "Uniform y-velocity (m/s), in [-100, 100]", NULL, m->pv, &m->pv, NULL));
    PetscCall(
        PetscOptionsReal("-omega", "Rotation rate, counter-clockwise (rad/s), in [-1, 1]", NULL, m->omega, &m->omega, NULL));
    PetscCall(PetscOptionsRealArray("-center", "Centre of the rotation x,y (m)", NULL, m->pc, &nc, &set));
    PetscOptionsEnd();
    PetscCheck(!set || nc == 2, m->comm, PETSC_ERR_ARG_SIZ,
               "Option -prescribed_center needs 2 values x,y (m); got %" PetscInt_FMT, nc);
    PetscCall(OptionsCheckReal(m->comm, "prescribed_u", "m/s", m->pu, -100, 100, RANGE_CLOSED));
    PetscCall(OptionsCheckReal(m->comm, "prescribed_v", "m/s", m->pv, -100, 100, RANGE_CLOSED));
    PetscCall(OptionsCheckReal(m->comm, "prescribed_omega", "rad/s", m->omega, -1, 1, RANGE_CLOSED));
    PetscCall(OptionsCheckReal(m->comm, "prescribed_center", "m", m->pc[0], -1e8, 1e8, RANGE_CLOSED));
    PetscCall(OptionsCheckReal(m->comm, "prescribed_center", "m", m->pc[1], -1e8, 1e8, RANGE_CLOSED));
    /* no TS is created: the time step and end time keep their TS names */
    PetscOptionsBegin(m->comm, "ts_", "Time stepping of a prescribed-velocity run", NULL);
    PetscCall(PetscOptionsReal("-dt", "Time step (s), in (0, 1e7]", NULL, m->dt, &m->dt, NULL));
    PetscCall(PetscOptionsReal("-max_time", "End time (s), in (0, 1e10]", NULL, m->max_time, &m->max_time, NULL));
    PetscCall(PetscOptionsInt("-max_steps", "Maximum number of steps, in [1, 2^31)", NULL, m->max_steps, &m->max_steps, NULL));
    PetscOptionsEnd();
    PetscCall(OptionsCheckReal(m->comm, "ts_dt", "s", m->dt, 0.0, 1e7, RANGE_LO_OPEN));
    PetscCall(OptionsCheckReal(m->comm, "ts_max_time", "s", m->max_time, 0.0, 1e10, RANGE_LO_OPEN));
    PetscCall(OptionsCheckInt(m->comm, "ts_max_steps", m->max_steps, 1, PETSC_MAX_INT));
  }
  PetscCall(OptionsCheckReal(m->comm, "momentum_u0", "m/s", m->u0, -100, 100, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(m->comm, "momentum_v0", "m/s", m->v0, -100, 100, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(m->comm, "momentum_mass_min", "kg/m^2", m->mass_min, 0.0, 1e4, RANGE_LO_OPEN));
  PetscCall(OptionsCheckInt(m->comm, "momentum_retry_max", m->retry_max, 0, 30));
  PetscCall(OptionsCheckReal(m->comm, "momentum_retry_factor", "(dimensionless)", m->retry_factor, 0.0, 1.0, RANGE_OPEN));
  PetscFunctionReturn(0);
}

/* Index of the work arrays: cells and corners of the patch [wxs, wxs+wxm) x [wys, wys+wym). */
#define WIDX(m, i, j) (((j) - (m)->wys) * (m)->wxm + ((i) - (m)->wxs))

/* Shear strain rate at corner (i, j), with no slip at the walls (a mirrored ghost velocity). */
static inline PetscReal CornerShear(FaceField **x, PetscInt i, PetscInt j, Grid g)
{
  const PetscInt nx = g->nx, ny = g->ny;
  PetscReal      dudy, dvdx;
  /* at an open side the ghost velocity equals the inside one (free slip, zero gradient) */
  if (j == 0)
    dudy = g->side[SIDE_SOUTH] ? 0.0 : 2.0 * x[0][i].u;
  else if (j == ny)
    dudy = g->side[SIDE_NORTH] ? 0.0 : -2.0 * x[ny - 1][i].u;
  else
    dudy = x[j][i].u - x[j - 1][i].u;
  if (i == 0)
    dvdx = g->side[SIDE_WEST] ? 0.0 : 2.0 * x[j][0].v;
  else if (i == nx)
    dvdx = g->side[SIDE_EAST] ? 0.0 : -2.0 * x[j][nx - 1].v;
  else
    dvdx = x[j][i].v - x[j][i - 1].v;
  return 0.5 * (dudy / g->dy + dvdx / g->dx);
}

/* The residual of M dV/dt = tau_a + tau_w + F (+ Coriolis) at every face.
 * Normal stresses sit at cell centres, shear stress at corners (the usual C-grid VP layout);
 * the viscosities of a cell use the mean of the squared shear rates at its four corners. */
static PetscErrorCode FormIFunctionLocal(DMDALocalInfo *info, PetscReal t, FaceField **x, FaceField **xdot, FaceField **f,
                                         void *ctx)
{
  Momentum          m  = (Momentum)ctx;
  Grid              g  = m->grid;
  const Rheology   *r  = m->rheo;
  Forcing           fo = m->forcing;
  const PetscInt    nx = g->nx, ny = g->ny;
  const PetscReal   dx = g->dx, dy = g->dy, rCa = fo->rho_a * fo->Ca, rCw = fo->rho_w * fo->Cw;
  const PetscInt    cxs = PetscMax(info->xs - 1, 0), cxe = PetscMin(info->xs + info->xm + 1, nx);
  const PetscInt    cys = PetscMax(info->ys - 1, 0), cye = PetscMin(info->ys + info->ym + 1, ny);
  const CellField **c;
  PetscReal        *sxx = m->work, *syy = sxx + m->wxm * m->wym, *etah = syy + m->wxm * m->wym, *sxy = etah + m->wxm * m->wym;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_RESIDUAL, 0, 0, 0, 0));
  PetscCall(DMDAVecGetArrayRead(g->dac, m->lcell, &c));
  /* cell-centred stresses times mean thickness, over the owned cells and one ring of ghosts */
  for (PetscInt j = cys; j < cye; j++)
    for (PetscInt i = cxs; i < cxe; i++) {
      PetscReal h = c[j][i].M / r->rho_i, zeta, eta, s2 = 0, exx, eyy, a, b;
      if (h <= 0.0) {
        sxx[WIDX(m, i, j)] = syy[WIDX(m, i, j)] = etah[WIDX(m, i, j)] = 0.0;
        continue;
      }
      exx = (x[j][i + 1].u - x[j][i].u) / dx;
      eyy = (x[j + 1][i].v - x[j][i].v) / dy;
      for (PetscInt q = 0; q < 4; q++) {
        PetscReal e = CornerShear(x, i + (q & 1), j + (q >> 1), g);
        s2 += 0.25 * e * e;
      }
      RheologyViscosity(r, c[j][i].P, exx, eyy, s2, &zeta, &eta);
      RheologyNormalStress(zeta, eta, c[j][i].P, exx, eyy, &a, &b);
      sxx[WIDX(m, i, j)]  = a * h;
      syy[WIDX(m, i, j)]  = b * h;
      etah[WIDX(m, i, j)] = eta * h;
    }
  /* corner shear stress times thickness; eta h averaged over the cells that touch the corner */
  for (PetscInt j = info->ys; j < PetscMin(info->ys + info->ym + 1, ny + 1); j++)
    for (PetscInt i = info->xs; i < PetscMin(info->xs + info->xm + 1, nx + 1); i++) {
      PetscReal s = 0;
      PetscInt  n = 0;
      for (PetscInt q = 0; q < 4; q++) {
        PetscInt ci = i - 1 + (q & 1), cj = j - 1 + (q >> 1);
        if (ci < 0 || ci >= nx || cj < 0 || cj >= ny) continue;
        s += etah[WIDX(m, ci, cj)];
        n++;
      }
      sxy[WIDX(m, i, j)] = n ? 2.0 * (s / n) * CornerShear(x, i, j, g) : 0.0;
    }

  for (PetscInt j = info->ys; j < info->ys + info->ym; j++)
    for (PetscInt i = info->xs; i < info->xs + info->xm; i++) {
      /* U at the x-face (i, j) */
      if (j >= ny)
        f[j][i].u = x[j][i].u; /* unused slot */
      else if (i == 0)
        f[j][i].u = g->side[SIDE_WEST] ? x[j][0].u - x[j][1].u : x[j][0].u; /* open: zero gradient; wall: no flow */
      else if (i == nx)
        f[j][i].u = g->side[SIDE_EAST] ? x[j][nx].u - x[j][nx - 1].u : x[j][nx].u;
      else {
        PetscReal M  = PetscMax(0.5 * (c[j][i - 1].M + c[j][i].M), m->mass_min);
        PetscReal vb = 0.25 * (x[j][i - 1].v + x[j][i].v + x[j + 1][i - 1].v + x[j + 1][i].v);
        PetscReal Fx = (sxx[WIDX(m, i, j)] - sxx[WIDX(m, i - 1, j)]) / dx + (sxy[WIDX(m, i, j + 1)] - sxy[WIDX(m, i, j)]) / dy;
        PetscReal tax, tay, twx, twy, rhs;
        if (fo->wind_relative)
          ForcingDrag(rCa, fo->ua - x[j][i].u, fo->va - vb, &tax, &tay);
        else
          ForcingDrag(rCa, fo->ua, fo->va, &tax, &tay);
        ForcingDrag(rCw, fo->uw - x[j][i].u, fo->vw - vb, &twx, &twy);
        rhs = tax + twx + Fx;
        if (fo->coriolis) rhs += M * fo->f * vb;
        if (fo->tilt) rhs += M * fo->tilt_ax;
        f[j][i].u = M * xdot[j][i].u - rhs;
      }
      /* V at the y-face (i, j) */
      if (i >= nx)
        f[j][i].v = x[j][i].v;
      else if (j == 0)
        f[j][i].v = g->side[SIDE_SOUTH] ? x[0][i].v - x[1][i].v : x[0][i].v;
      else if (j == ny)
        f[j][i].v = g->side[SIDE_NORTH] ? x[ny][i].v - x[ny - 1][i].v : x[ny][i].v;
      else {
        PetscReal M  = PetscMax(0.5 * (c[j - 1][i].M + c[j][i].M), m->mass_min);
        PetscReal ub = 0.25 * (x[j - 1][i].u + x[j - 1][i + 1].u + x[j][i].u + x[j][i + 1].u);
        PetscReal Fy = (syy[WIDX(m, i, j)] - syy[WIDX(m, i, j - 1)]) / dy + (sxy[WIDX(m, i + 1, j)] - sxy[WIDX(m, i, j)]) / dx;
        PetscReal tax, tay, twx, twy, rhs;
        if (fo->wind_relative)
          ForcingDrag(rCa, fo->ua - ub, fo->va - x[j][i].v, &tax, &tay);
        else
          ForcingDrag(rCa, fo->ua, fo->va, &tax, &tay);
        ForcingDrag(rCw, fo->uw - ub, fo->vw - x[j][i].v, &twx, &twy);
        rhs = tay + twy + Fy;
        if (fo->coriolis) rhs -= M * fo->f * ub;
        if (fo->tilt) rhs += M * fo->tilt_ay;
        f[j][i].v = M * xdot[j][i].v - rhs;
      }
    }
  PetscCall(DMDAVecRestoreArrayRead(g->dac, m->lcell, &c));
  PetscCall(PetscLogEventEnd(EV_RESIDUAL, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetUp(Momentum m, Grid g, Rheology *r, Forcing fo)
{
  DMDALocalInfo info;
  SNES          snes;

  PetscFunctionBeginUser;
  m->grid    = g;
  m->rheo    = r;
  m->forcing = fo;
  PetscCall(DMCreateGlobalVector(g->dau, &m->U));
  PetscCall(PetscObjectSetName((PetscObject)m->U, "velocity"));
  if (m->u0 != 0.0 || m->v0 != 0.0) {
    FaceField   **u;
    DMDALocalInfo vi;
    PetscCall(DMDAGetLocalInfo(g->dau, &vi));
    PetscCall(DMDAVecGetArray(g->dau, m->U, &u));
    for (PetscInt j = vi.ys; j < vi.ys + vi.ym; j++)
      for (PetscInt i = vi.xs; i < vi.xs + vi.xm; i++) {
        u[j][i].u = (j >= g->ny || (i == 0 && !g->side[SIDE_WEST]) || (i == g->nx && !g->side[SIDE_EAST])) ? 0.0 : m->u0;
        u[j][i].v = (i >= g->nx || (j == 0 && !g->side[SIDE_SOUTH]) || (j == g->ny && !g->side[SIDE_NORTH])) ? 0.0 : m->v0;
      }
    PetscCall(DMDAVecRestoreArray(g->dau, m->U, &u));
  }
  PetscCall(VecDuplicate(m->U, &m->Uprev));
  if (m->type == MOMENTUM_PRESCRIBED) PetscFunctionReturn(0); /* no residual, no TS */
  PetscCall(DMCreateLocalVector(g->dac, &m->lcell));
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  /* cells [xs-1, xs+xm+1) and corners [xs, xs+xm+1) of the patch, in both directions */
  m->wxs = info.xs - 1;
  m->wys = info.ys - 1;
  m->wxm = info.xm + 3;
  m->wym = info.ym + 3;
  PetscCall(PetscMalloc1(4 * m->wxm * m->wym, &m->work));

  PetscCall(TSCreate(m->comm, &m->ts));
  PetscCall(TSSetDM(m->ts, g->dau));
  PetscCall(TSSetProblemType(m->ts, TS_NONLINEAR));
  PetscCall(TSSetType(m->ts, TSBEULER));
  PetscCall(DMDATSSetIFunctionLocal(g->dau, INSERT_VALUES, (DMDATSIFunctionLocal)FormIFunctionLocal, m));
  PetscCall(TSSetTimeStep(m->ts, 9.0));
  PetscCall(TSSetMaxTime(m->ts, 3600.0));
  PetscCall(TSSetMaxSteps(m->ts, PETSC_MAX_INT));
  PetscCall(TSSetExactFinalTime(m->ts, TS_EXACTFINALTIME_MATCHSTEP));
  /* a failed solve is ours to retry; the TS must report it, not error out */
  PetscCall(TSSetMaxSNESFailures(m->ts, 1));
  PetscCall(TSSetErrorIfStepFails(m->ts, PETSC_FALSE));
  PetscCall(TSGetSNES(m->ts, &snes));
  PetscCall(SNESSetTolerances(snes, 1e-50, 1e-8, 1e-12, 50, 10000));
  PetscCall(TSSetFromOptions(m->ts));
  PetscCall(TSGetTimeStep(m->ts, &m->dt));
  PetscCall(TSGetMaxTime(m->ts, &m->max_time));
  PetscCall(TSGetMaxSteps(m->ts, &m->max_steps));
  PetscCall(OptionsCheckReal(m->comm, "ts_dt", "s", m->dt, 0.0, 1e7, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(m->comm, "ts_max_time", "s", m->max_time, 0.0, 1e10, RANGE_LO_OPEN));
  PetscCall(OptionsCheckInt(m->comm, "ts_max_steps", m->max_steps, 1, PETSC_MAX_INT));
  PetscCall(TSSetSolution(m->ts, m->U));
  PetscCall(TSSetUp(m->ts));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumSetCellFields(Momentum m, Vec cell)
{
  PetscFunctionBeginUser;
  if (m->type == MOMENTUM_PRESCRIBED) PetscFunctionReturn(0);
  PetscCall(DMGlobalToLocal(m->grid->dac, cell, INSERT_VALUES, m->lcell));
  PetscFunctionReturn(0);
}

/* The prescribed field at the faces; walls keep zero normal velocity unless open. */
static PetscErrorCode PrescribedVelocity(Momentum m)
{
  Grid          g = m->grid;
  FaceField   **u;
  DMDALocalInfo info;

  PetscFunctionBeginUser;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMDAVecGetArray(g->dau, m->U, &u));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      PetscReal yu = (j + 0.5) * g->dy, xv = (i + 0.5) * g->dx; /* U at (i dx, yu), V at (xv, j dy) */
      if (m->prescribed == PRESCRIBED_UNIFORM) {
        u[j][i].u = m->pu;
        u[j][i].v = m->pv;
      } else {
        u[j][i].u = -m->omega * (yu - m->pc[1]);
        u[j][i].v = m->omega * (xv - m->pc[0]);
      }
      if (j >= g->ny || (i == 0 && !g->side[SIDE_WEST]) || (i == g->nx && !g->side[SIDE_EAST])) u[j][i].u = 0.0;
      if (i >= g->nx || (j == 0 && !g->side[SIDE_SOUTH]) || (j == g->ny && !g->side[SIDE_NORTH])) u[j][i].v = 0.0;
    }
  PetscCall(DMDAVecRestoreArray(g->dau, m->U, &u));
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumStep(Momentum m, PetscReal dt, PetscReal *dt_taken, PetscBool *ok)
{
  PetscReal           t0;
  TSConvergedReason   reason;
  SNESConvergedReason sreason;
  SNES                snes;

  PetscFunctionBeginUser;
  if (m->type == MOMENTUM_PRESCRIBED) {
    PetscCall(PrescribedVelocity(m));
    *dt_taken = dt;
    *ok       = PETSC_TRUE;
    PetscFunctionReturn(0);
  }
  *ok = PETSC_FALSE;
  PetscCall(TSGetTime(m->ts, &t0));
  PetscCall(TSGetSNES(m->ts, &snes));
  PetscCall(VecCopy(m->U, m->Uprev));
  for (PetscInt attempt = 0; attempt <= m->retry_max; attempt++) {
    PetscCall(TSSetTimeStep(m->ts, dt));
    PetscCall(TSStep(m->ts));
    PetscCall(TSGetConvergedReason(m->ts, &reason));
    if (reason >= 0) {
      PetscReal t1, nrm;
      PetscCall(TSGetTime(m->ts, &t1));
      PetscCall(VecNorm(m->U, NORM_INFINITY, &nrm));
      PetscCheck(!PetscIsInfOrNanReal(nrm), m->comm, PETSC_ERR_FP, "The momentum solve at t = %g s gave a non-finite velocity",
                 (double)t0);
      *dt_taken = t1 - t0;
      *ok       = PETSC_TRUE;
      PetscFunctionReturn(0);
    }
    PetscCall(SNESGetConvergedReason(snes, &sreason));
    m->snes_failures++;
    PetscCall(PetscPrintf(m->comm, "  momentum solve failed at t = %g s with dt = %g s (%s)%s\n", (double)t0, (double)dt,
                          SNESConvergedReasons[sreason], attempt < m->retry_max ? "; retrying with a smaller step" : ""));
    PetscCall(VecCopy(m->Uprev, m->U));
    PetscCall(TSSetTime(m->ts, t0));
    PetscCall(TSSetConvergedReason(m->ts, TS_CONVERGED_ITERATING));
    dt *= m->retry_factor;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode MomentumDestroy(Momentum *momentum)
{
  Momentum m = *momentum;

  PetscFunctionBeginUser;
  if (!m) PetscFunctionReturn(0);
  PetscCall(TSDestroy(&m->ts));
  PetscCall(VecDestroy(&m->U));
  PetscCall(VecDestroy(&m->Uprev));
  PetscCall(VecDestroy(&m->lcell));
  PetscCall(PetscFree(m->work));
  PetscCall(PetscFree(m));
  *momentum = NULL;
  PetscFunctionReturn(0);
}
