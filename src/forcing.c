#if !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* getline, strtok_r */
#endif
#include "forcing_impl.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "options.h"

const char *const TiltTypes[]         = {"none", "uniform", "geostrophic", "TiltType", "TILT_", NULL};
const char *const ForcingFieldTypes[] = {"none", "box2001", "ForcingFieldType", "FIELD_", NULL};

PetscErrorCode ForcingCreate(MPI_Comm comm, Forcing *forcing)
{
  Forcing fo;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&fo));
  fo->comm = comm;
  /* Table 1 of the paper */
  fo->t.rho_a         = 1.29;
  fo->t.Ca            = 0.0015;
  fo->t.rho_w         = 1010.0;
  fo->t.Cw            = 0.0045;
  fo->t.wind_dir      = 270.0;
  fo->t.wind_relative = PETSC_TRUE;
  fo->t.g             = 9.81;
  fo->field_period    = 4 * 86400.0;
  *forcing            = fo;
  PetscFunctionReturn(0);
}

/* Rank 0 reads the series and broadcasts it with its verdict, so every rank fails together. */
static PetscErrorCode ReadWindFile(Forcing fo)
{
  PetscMPIInt rank;
  PetscInt    status[2] = {0, 0}, cap = 0; /* error code, line number */
  PetscReal   bad[3] = {0, 0, 0};
  PetscBool   other;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsHasName(NULL, NULL, "-wind_speed", &other));
  if (!other) PetscCall(PetscOptionsHasName(NULL, NULL, "-wind_direction", &other));
  PetscCheck(!other, fo->comm, PETSC_ERR_ARG_INCOMP, "Option -wind_file is incompatible with -wind_speed and -wind_direction");
  PetscCall(OptionsCheckFileReadable(fo->comm, "wind_file", fo->wind_file));
  PetscCallMPI(MPI_Comm_rank(fo->comm, &rank));
  if (rank == 0) {
    FILE  *fp   = fopen(fo->wind_file, "r");
    char  *line = NULL;
    size_t lcap = 0;
    while (fp && getline(&line, &lcap, fp) > 0 && !status[0]) {
      double v[3];
      int    nv   = 0;
      char  *save = NULL, *tok;
      status[1]++;
      if (line[0] == '#' || line[0] == '\n') continue;
      /* exactly three numbers, each a whole field: "0,5,0junk" or a fourth column is no wind row */
      for (tok = strtok_r(line, ",\n", &save); tok; tok = strtok_r(NULL, ",\n", &save)) {
        char *end;
        if (nv == 3) {
          nv = 4;
          break;
        }
        v[nv] = strtod(tok, &end);
        while (*end == ' ' || *end == '\t' || *end == '\r') end++;
        if (end == tok || *end) {
          nv = -1;
          break;
        }
        nv++;
      }
      if (nv != 3) {
        status[0] = 1;
        break;
      }
      double t = v[0], sp = v[1], dir = v[2];
      if (!(sp >= 0 && sp <= 200) || !(dir >= 0 && dir <= 360) || PetscIsInfOrNanReal(t) ||
          (fo->wind_n > 0 && !(t > fo->wind_t[fo->wind_n - 1]))) {
        status[0] = 2, bad[0] = t, bad[1] = sp, bad[2] = dir;
        break;
      }
      if (fo->wind_n == cap) {
        cap = cap ? 2 * cap : 64;
        PetscCall(PetscRealloc(cap * sizeof(PetscReal), &fo->wind_t));
        PetscCall(PetscRealloc(cap * sizeof(PetscReal), &fo->wind_u));
        PetscCall(PetscRealloc(cap * sizeof(PetscReal), &fo->wind_v));
      }
      /* meteorological: the wind comes from dir, measured clockwise from north */
      fo->wind_t[fo->wind_n] = t;
      fo->wind_u[fo->wind_n] = -sp * PetscSinReal(dir * PETSC_PI / 180.0);
      fo->wind_v[fo->wind_n] = -sp * PetscCosReal(dir * PETSC_PI / 180.0);
      fo->wind_n++;
    }
    free(line);
    if (fp) fclose(fp);
    if (!status[0] && fo->wind_n == 0) status[0] = 3;
  }
  PetscCallMPI(MPI_Bcast(status, 2, MPIU_INT, 0, fo->comm));
  PetscCallMPI(MPI_Bcast(bad, 3, MPIU_REAL, 0, fo->comm));
  PetscCheck(status[0] != 1, fo->comm, PETSC_ERR_FILE_UNEXPECTED,
             "Option -wind_file %s: line %" PetscInt_FMT " is not 'time (s), speed (m/s), direction (degrees)'", fo->wind_file,
             status[1]);
  PetscCheck(status[0] != 2, fo->comm, PETSC_ERR_FILE_UNEXPECTED,
             "Option -wind_file %s: line %" PetscInt_FMT
             " (time %g s, speed %g m/s, direction %g degrees): needs speed in [0, 200], "
             "direction in [0, 360] and times increasing",
             fo->wind_file, status[1], (double)bad[0], (double)bad[1], (double)bad[2]);
  PetscCheck(status[0] != 3, fo->comm, PETSC_ERR_FILE_UNEXPECTED, "Option -wind_file %s: no data rows", fo->wind_file);
  PetscCallMPI(MPI_Bcast(&fo->wind_n, 1, MPIU_INT, 0, fo->comm));
  if (rank != 0) {
    PetscCall(PetscMalloc1(fo->wind_n, &fo->wind_t));
    PetscCall(PetscMalloc1(fo->wind_n, &fo->wind_u));
    PetscCall(PetscMalloc1(fo->wind_n, &fo->wind_v));
  }
  PetscCallMPI(MPI_Bcast(fo->wind_t, (PetscMPIInt)fo->wind_n, MPIU_REAL, 0, fo->comm));
  PetscCallMPI(MPI_Bcast(fo->wind_u, (PetscMPIInt)fo->wind_n, MPIU_REAL, 0, fo->comm));
  PetscCallMPI(MPI_Bcast(fo->wind_v, (PetscMPIInt)fo->wind_n, MPIU_REAL, 0, fo->comm));
  PetscFunctionReturn(0);
}

PetscErrorCode ForcingSetTime(Forcing fo, PetscReal t)
{
  PetscInt k = 0;

  PetscFunctionBeginUser;
  if (!fo->wind_n) PetscFunctionReturn(0);
  if (t <= fo->wind_t[0]) {
    fo->t.ua = fo->wind_u[0], fo->t.va = fo->wind_v[0];
  } else if (t >= fo->wind_t[fo->wind_n - 1]) {
    fo->t.ua = fo->wind_u[fo->wind_n - 1], fo->t.va = fo->wind_v[fo->wind_n - 1];
  } else {
    while (fo->wind_t[k + 1] < t) k++;
    PetscReal w = (t - fo->wind_t[k]) / (fo->wind_t[k + 1] - fo->wind_t[k]);
    fo->t.ua    = (1 - w) * fo->wind_u[k] + w * fo->wind_u[k + 1];
    fo->t.va    = (1 - w) * fo->wind_v[k] + w * fo->wind_v[k + 1];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ForcingSetFromOptions(Forcing fo)
{
  PetscReal a;

  PetscFunctionBeginUser;
  PetscOptionsBegin(fo->comm, "air_", "Air: density and drag", NULL);
  PetscCall(PetscOptionsReal("-density", "Air density rho_a (kg/m^3), in (0, 100]", NULL, fo->t.rho_a, &fo->t.rho_a, NULL));
  PetscCall(PetscOptionsReal("-drag", "Air drag coefficient C_a (1), in [0, 1]", NULL, fo->t.Ca, &fo->t.Ca, NULL));
  PetscCall(OptionsBool("-drag_concentration", "Scale the wind stress by the concentration N, as CICE does (Eq. 1 does not)",
                        NULL, fo->t.air_scaled, &fo->t.air_scaled, NULL));
  PetscOptionsEnd();
  PetscOptionsBegin(fo->comm, "water_", "Water: density and drag", NULL);
  PetscCall(PetscOptionsReal("-density", "Water density rho_w (kg/m^3), in (0, 1e4]", NULL, fo->t.rho_w, &fo->t.rho_w, NULL));
  PetscCall(PetscOptionsReal("-drag", "Water drag coefficient C_w (1), in [0, 1]", NULL, fo->t.Cw, &fo->t.Cw, NULL));
  PetscCall(OptionsBool("-drag_concentration", "Scale the water drag by the concentration N, as CICE does (Eq. 1 does not)", NULL,
                        fo->t.water_scaled, &fo->t.water_scaled, NULL));
  PetscOptionsEnd();
  PetscOptionsBegin(fo->comm, "wind_", "Wind: uniform and constant", NULL);
  PetscCall(PetscOptionsReal("-speed", "Wind speed (m/s), in [0, 200]", NULL, fo->t.wind_speed, &fo->t.wind_speed, NULL));
  PetscCall(OptionsBool("-relative", "Wind stress on the relative velocity V_a - V (Eq. 1); false: on V_a alone, as CICE does",
                        NULL, fo->t.wind_relative, &fo->t.wind_relative, NULL));
  PetscCall(PetscOptionsReal("-direction",
                             "Direction the wind blows FROM (degrees, meteorological: 270 blows toward +x), in [0, 360]", NULL,
                             fo->t.wind_dir, &fo->t.wind_dir, NULL));
  PetscCall(PetscOptionsString("-file",
                               "Wind time series (path, CSV): '#' comment lines, then rows time (s), speed (m/s), direction it "
                               "blows from (degrees); replaces -wind_speed and -wind_direction",
                               NULL, fo->wind_file, fo->wind_file, sizeof(fo->wind_file), NULL));
  PetscOptionsEnd();
  PetscOptionsBegin(fo->comm, "current_", "Ocean current: uniform and constant", NULL);
  PetscCall(PetscOptionsReal("-speed", "Current speed (m/s), in [0, 20]", NULL, fo->t.current_speed, &fo->t.current_speed, NULL));
  PetscCall(PetscOptionsReal("-direction",
                             "Direction the current flows TO (degrees, oceanographic: 90 flows toward +x), in [0, 360]", NULL,
                             fo->t.current_dir, &fo->t.current_dir, NULL));
  PetscOptionsEnd();
  PetscOptionsBegin(fo->comm, "tilt_", "Sea-surface tilt: the force -M g grad(xi_w) of Eq. 1", NULL);
  PetscCall(OptionsEnum(
      "-type",
      "none; uniform (slopes -tilt_slope_x, -tilt_slope_y); geostrophic (the tilt that balances the current: M f k x V_w)", NULL,
      TiltTypes, (PetscEnum)fo->t.tilt, (PetscEnum *)&fo->t.tilt, NULL));
  PetscCall(PetscOptionsReal("-slope_x", "Sea-surface slope d xi_w/dx (1), in [-1e-3, 1e-3]", NULL, fo->t.tilt_sx, &fo->t.tilt_sx,
                             NULL));
  PetscCall(PetscOptionsReal("-slope_y", "Sea-surface slope d xi_w/dy (1), in [-1e-3, 1e-3]", NULL, fo->t.tilt_sy, &fo->t.tilt_sy,
                             NULL));
  PetscOptionsEnd();
  PetscOptionsBegin(fo->comm, "forcing_", "Prescribed forcing fields", NULL);
  PetscCall(OptionsEnum(
      "-field", "Wind and current fields instead of the uniform ones: none, or box2001 (Hunke 2001, the box test of CICE)", NULL,
      ForcingFieldTypes, (PetscEnum)fo->field, (PetscEnum *)&fo->field, NULL));
  PetscCall(PetscOptionsReal("-field_period", "Period T of the box2001 wind (s), in (0, 1e9]", NULL, fo->field_period,
                             &fo->field_period, NULL));
  PetscOptionsEnd();
  PetscCall(OptionsCheckReal(fo->comm, "forcing_field_period", "s", fo->field_period, 0.0, 1e9, RANGE_LO_OPEN));
  if (fo->field) {
    PetscBool other;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-current_speed", &other));
    if (!other) PetscCall(PetscOptionsHasName(NULL, NULL, "-wind_speed", &other));
    PetscCheck(!other && !fo->wind_file[0], fo->comm, PETSC_ERR_ARG_INCOMP,
               "Option -forcing_field sets the wind and the current: it is incompatible with -wind_speed, -wind_file and "
               "-current_speed");
  }
  PetscOptionsBegin(fo->comm, "coriolis_", "Coriolis", NULL);
  PetscCall(PetscOptionsReal("-f", "Coriolis parameter f (1/s), in [-1e-3, 1e-3]; 0 leaves the term out", NULL, fo->t.f, &fo->t.f,
                             NULL));
  PetscOptionsEnd();

  PetscCall(OptionsCheckReal(fo->comm, "air_density", "kg/m^3", fo->t.rho_a, 0.0, 100.0, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(fo->comm, "air_drag", "(dimensionless)", fo->t.Ca, 0.0, 1.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(fo->comm, "water_density", "kg/m^3", fo->t.rho_w, 0.0, 1e4, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(fo->comm, "water_drag", "(dimensionless)", fo->t.Cw, 0.0, 1.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(fo->comm, "wind_speed", "m/s", fo->t.wind_speed, 0.0, 200.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(fo->comm, "wind_direction", "degrees", fo->t.wind_dir, 0.0, 360.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(fo->comm, "current_speed", "m/s", fo->t.current_speed, 0.0, 20.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(fo->comm, "current_direction", "degrees", fo->t.current_dir, 0.0, 360.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(fo->comm, "coriolis_f", "1/s", fo->t.f, -1e-3, 1e-3, RANGE_CLOSED));

  if (fo->wind_file[0]) PetscCall(ReadWindFile(fo));
  /* Meteorological: the wind comes from wind_dir, measured clockwise from north. */
  a        = fo->t.wind_dir * PETSC_PI / 180.0;
  fo->t.ua = -fo->t.wind_speed * PetscSinReal(a);
  fo->t.va = -fo->t.wind_speed * PetscCosReal(a);
  /* Oceanographic: the current flows toward current_dir. */
  a              = fo->t.current_dir * PETSC_PI / 180.0;
  fo->t.uw       = fo->t.current_speed * PetscSinReal(a);
  fo->t.vw       = fo->t.current_speed * PetscCosReal(a);
  fo->t.coriolis = (PetscBool)(fo->t.f != 0.0);
  if (fo->wind_n) PetscCall(ForcingSetTime(fo, 0.0));
  PetscCall(OptionsCheckReal(fo->comm, "tilt_slope_x", "(dimensionless)", fo->t.tilt_sx, -1e-3, 1e-3, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(fo->comm, "tilt_slope_y", "(dimensionless)", fo->t.tilt_sy, -1e-3, 1e-3, RANGE_CLOSED));
  PetscCheck(fo->t.tilt != TILT_GEOSTROPHIC || fo->t.coriolis, fo->comm, PETSC_ERR_ARG_INCOMP,
             "-tilt_type geostrophic needs a Coriolis parameter: set -coriolis_f");
  /* per unit mass: -g grad(xi), or for the geostrophic tilt f k x V_w = (-f v_w, f u_w) */
  if (fo->t.tilt == TILT_UNIFORM) {
    fo->t.tilt_ax = -fo->t.g * fo->t.tilt_sx;
    fo->t.tilt_ay = -fo->t.g * fo->t.tilt_sy;
  } else if (fo->t.tilt == TILT_GEOSTROPHIC) {
    fo->t.tilt_ax = -fo->t.f * fo->t.vw;
    fo->t.tilt_ay = fo->t.f * fo->t.uw;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ForcingFieldEvaluate(Forcing fo, Grid g, PetscReal t, Vec air, Vec water)
{
  FaceField     **a, **w = NULL;
  DMDALocalInfo   info;
  const PetscReal s = PetscSinReal(2 * PETSC_PI * t / fo->field_period) - 3.0, nx = g->nx, ny = g->ny;

  PetscFunctionBeginUser;
  PetscCall(DMDAVecGetArray(g->dau, air, &a));
  if (water) PetscCall(DMDAVecGetArray(g->dau, water, &w));
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      /* cell-index coordinates of the x-face (i, j) and the y-face (i, j): cell centres are integers */
      PetscReal Xu = i + 0.5, Yu = j + 1.0, Xv = i + 1.0, Yv = j + 0.5;
      a[j][i].u = 5 + s * PetscSinReal(2 * PETSC_PI * Xu / nx) * PetscSinReal(PETSC_PI * Yu / ny);
      a[j][i].v = 5 + s * PetscSinReal(PETSC_PI * Xv / nx) * PetscSinReal(2 * PETSC_PI * Yv / ny);
      if (w) {
        w[j][i].u = 0.2 * Yu / ny - 0.1;
        w[j][i].v = -0.2 * Xv / nx + 0.1;
      }
    }
  if (water) PetscCall(DMDAVecRestoreArray(g->dau, water, &w));
  PetscCall(DMDAVecRestoreArray(g->dau, air, &a));
  PetscFunctionReturn(0);
}

PetscErrorCode ForcingDestroy(Forcing *forcing)
{
  PetscFunctionBeginUser;
  if (*forcing) {
    PetscCall(PetscFree((*forcing)->wind_t));
    PetscCall(PetscFree((*forcing)->wind_u));
    PetscCall(PetscFree((*forcing)->wind_v));
  }
  PetscCall(PetscFree(*forcing));
  PetscFunctionReturn(0);
}

PetscErrorCode ForcingGetTerms(Forcing fo, const ForcingTerms **t)
{
  PetscFunctionBeginUser;
  *t = &fo->t;
  PetscFunctionReturn(0);
}

PetscErrorCode ForcingSetCoriolisDefault(Forcing fo, PetscReal f)
{
  PetscFunctionBeginUser;
  fo->t.f = f;
  PetscFunctionReturn(0);
}

PetscErrorCode ForcingHasFields(Forcing fo, PetscBool *has)
{
  PetscFunctionBeginUser;
  *has = (PetscBool)(fo->field != FIELD_NONE);
  PetscFunctionReturn(0);
}
