#if !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* getline, strtok_r */
#endif
#include "forcing_impl.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "options.h"

const char *const TiltTypes[]         = {"none", "uniform", "geostrophic", "field", "TiltType", "TILT_", NULL};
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
  {
    static const char *what[3][3] = {
        {"-wind_file",
         "Wind at 10 m from a netCDF file (path): the two variables -forcing_wind_vars (m/s, eastward and northward or along x "
         "and y), (time, y, x) on a lon/lat or x/y grid; replaces -wind_speed, -wind_direction and -wind_file",
         "-wind_vars"},
        {"-current_file",
         "Ocean surface current from a netCDF file (path): the two variables -forcing_current_vars (m/s), as the wind's; "
         "replaces -current_speed and -current_direction",
         "-current_vars"},
        {"-ssh_file",
         "Sea-surface height xi_w from a netCDF file (path): the variable -forcing_ssh_var (m), whose gradient gives the tilt "
         "force -M g grad(xi_w) of Eq. 1; replaces -tilt_type",
         "-ssh_var"}};
    static const char *defaults[3][2] = {{"u10", "v10"}, {"uo", "vo"}, {"zos", NULL}};
    for (PetscInt k = 0; k < 3; k++) {
      PetscInt n = k == FILE_SSH ? 1 : 2;
      PetscCall(PetscOptionsString(what[k][0], what[k][1], NULL, fo->file[k], fo->file[k], sizeof(fo->file[k]), NULL));
      for (PetscInt q = 0; q < n; q++)
        if (!fo->vars[k][q]) PetscCall(PetscStrallocpy(defaults[k][q], &fo->vars[k][q]));
      {
        char     *given[3] = {NULL, NULL, NULL}; /* one more than wanted: a name too many is seen, not dropped */
        PetscInt  ng       = n + 1;
        PetscBool set;
        char      help[160];
        PetscCall(PetscSNPrintf(help, sizeof(help), "The variable name%s of %s%s (default %s%s%s)", n > 1 ? "s" : "",
                                what[k][0] + 1, n > 1 ? ", comma-separated" : "", defaults[k][0], n > 1 ? "," : "",
                                n > 1 ? defaults[k][1] : ""));
        PetscCall(PetscOptionsStringArray(what[k][2], help, NULL, given, &ng, &set));
        if (set) {
          PetscCheck(ng == n, fo->comm, PETSC_ERR_ARG_WRONG,
                     "Option -forcing_%s needs %" PetscInt_FMT " variable name%s, got %" PetscInt_FMT, what[k][2] + 1, n,
                     n > 1 ? "s" : "", ng);
          for (PetscInt q = 0; q < n; q++) {
            PetscCall(PetscFree(fo->vars[k][q]));
            fo->vars[k][q] = given[q];
          }
        }
      }
      fo->nvars[k] = n;
    }
  }
  PetscOptionsEnd();
  PetscCall(OptionsCheckReal(fo->comm, "forcing_field_period", "s", fo->field_period, 0.0, 1e9, RANGE_LO_OPEN));
  {
    static const char *other[3][4] = {{"-wind_speed", "-wind_direction", "-wind_file", NULL},
                                      {"-current_speed", "-current_direction", NULL, NULL},
                                      {"-tilt_type", "-tilt_slope_x", "-tilt_slope_y", NULL}};
    static const char *name[3]     = {"-forcing_wind_file", "-forcing_current_file", "-forcing_ssh_file"};
    for (PetscInt k = 0; k < 3; k++) {
      if (!fo->file[k][0]) continue;
      PetscCheck(!fo->field, fo->comm, PETSC_ERR_ARG_INCOMP, "Options %s and -forcing_field are incompatible: both set the %s",
                 name[k],
                 k == FILE_SSH    ? "forcing"
                 : k == FILE_WIND ? "wind"
                                  : "current");
      for (PetscInt q = 0; other[k][q]; q++) {
        PetscBool set;
        PetscCall(PetscOptionsHasName(NULL, NULL, other[k][q], &set));
        PetscCheck(!set, fo->comm, PETSC_ERR_ARG_INCOMP, "Options %s and %s are incompatible: the file replaces it", name[k],
                   other[k][q]);
      }
      PetscCall(OptionsCheckFileReadable(fo->comm, name[k] + 1, fo->file[k]));
    }
  }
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
  if (fo->file[FILE_SSH][0]) fo->t.tilt = TILT_FIELD;
  PetscCheck(fo->t.tilt != TILT_FIELD || fo->file[FILE_SSH][0], fo->comm, PETSC_ERR_ARG_WRONG,
             "-tilt_type field is set by -forcing_ssh_file: give the file instead");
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

PetscErrorCode ForcingSetUp(Forcing fo, Grid g, const RunClock *clock)
{
  static const char     *name[3] = {"-forcing_wind_file", "-forcing_current_file", "-forcing_ssh_file"};
  static GriddedQuantity q[3]    = {GRIDDED_VELOCITY, GRIDDED_VELOCITY, GRIDDED_LENGTH};
  DMDALocalInfo          info;
  PetscReal             *x, *y;
  PetscBool             *need;

  PetscFunctionBeginUser;
  if (!fo->file[FILE_WIND][0] && !fo->file[FILE_CURRENT][0] && !fo->file[FILE_SSH][0]) PetscFunctionReturn(0);
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  fo->nface = info.xm * info.ym;
  fo->ncell = (info.xm + 2) * (info.ym + 2);
  PetscCall(PetscMalloc3(PetscMax(fo->nface, fo->ncell), &x, PetscMax(fo->nface, fo->ncell), &y, PetscMax(fo->nface, fo->ncell),
                         &need));
  PetscCall(PetscMalloc1(PetscMax(fo->nface, fo->ncell), &fo->val));
  for (PetscInt k = 0; k < 3; k++) {
    if (!fo->file[k][0]) continue;
    PetscCall(GriddedOpen(fo->comm, name[k], fo->file[k], fo->nvars[k], fo->vars[k], q[k], clock, g, &fo->gd[k]));
    if (k == FILE_SSH) { /* the height at the cell centres about this rank's faces (the domain's edge cells repeated) */
      PetscInt p = 0;
      for (PetscInt j = info.ys - 1; j <= info.ys + info.ym; j++)
        for (PetscInt i = info.xs - 1; i <= info.xs + info.xm; i++, p++) {
          PetscInt ci = PetscMin(PetscMax(i, 0), g->nx - 1), cj = PetscMin(PetscMax(j, 0), g->ny - 1);
          x[p] = (ci + 0.5) * g->dx, y[p] = (cj + 0.5) * g->dy;
          need[p] = (PetscBool)(ci == i && cj == j && !GridLand(g, i, j));
        }
      PetscCall(GriddedSetPoints(fo->gd[k], 0, fo->ncell, x, y, need));
      continue;
    }
    for (PetscInt comp = 0; comp < 2; comp++) { /* u at the x-faces, v at the y-faces; the grid's extra nodes repeat the last */
      PetscInt p = 0;
      for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
        for (PetscInt i = info.xs; i < info.xs + info.xm; i++, p++) {
          if (comp == 0) {
            x[p] = i * g->dx, y[p] = (PetscMin(j, g->ny - 1) + 0.5) * g->dy;
            need[p] = (PetscBool)(j < g->ny && !GridUFaceLand(g, i, j));
          } else {
            x[p] = (PetscMin(i, g->nx - 1) + 0.5) * g->dx, y[p] = j * g->dy;
            need[p] = (PetscBool)(i < g->nx && !GridVFaceLand(g, i, j));
          }
        }
      PetscCall(GriddedSetPoints(fo->gd[k], comp, fo->nface, x, y, need));
    }
  }
  PetscCall(PetscFree3(x, y, need));
  PetscFunctionReturn(0);
}

PetscErrorCode ForcingGetSeriesSpan(Forcing fo, PetscReal *w0, PetscReal *w1)
{
  PetscFunctionBeginUser;
  *w0 = fo->wind_n ? fo->wind_t[0] : 1;
  *w1 = fo->wind_n ? fo->wind_t[fo->wind_n - 1] : 0;
  PetscFunctionReturn(0);
}

PetscErrorCode ForcingCheckTimes(Forcing fo, PetscReal t0, PetscReal t1)
{
  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < 3; k++)
    if (fo->gd[k]) PetscCall(GriddedCheckTimes(fo->gd[k], t0, t1));
  PetscFunctionReturn(0);
}

PetscErrorCode ForcingGetFields(Forcing fo, PetscBool *air, PetscBool *water, PetscBool *tilt)
{
  PetscFunctionBeginUser;
  *air   = (PetscBool)(fo->field != FIELD_NONE || fo->file[FILE_WIND][0]);
  *water = (PetscBool)(fo->field != FIELD_NONE || fo->file[FILE_CURRENT][0]);
  *tilt  = (PetscBool)(fo->file[FILE_SSH][0] != 0);
  PetscFunctionReturn(0);
}

/* A face field of a forcing file at time t: its first variable at the x-faces, its second at the y-faces. */
static PetscErrorCode FileFaceField(Forcing fo, Grid g, PetscInt k, PetscReal t, Vec out)
{
  FaceField   **a;
  DMDALocalInfo info;

  PetscFunctionBeginUser;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  PetscCall(DMDAVecGetArray(g->dau, out, &a));
  for (PetscInt comp = 0; comp < 2; comp++) {
    PetscInt p = 0;
    PetscCall(GriddedEvaluate(fo->gd[k], t, comp, fo->val));
    for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
      for (PetscInt i = info.xs; i < info.xs + info.xm; i++, p++) {
        if (comp)
          a[j][i].v = fo->val[p];
        else
          a[j][i].u = fo->val[p];
      }
  }
  PetscCall(DMDAVecRestoreArray(g->dau, out, &a));
  PetscFunctionReturn(0);
}

/* The tilt force per unit mass -g grad(xi_w) at each sea face between two sea cells, of the height at their centres;
 * 0 at the coast and on the domain's edge, whose faces carry no free flow. */
static PetscErrorCode FileTilt(Forcing fo, Grid g, PetscReal t, Vec out)
{
  FaceField   **a;
  DMDALocalInfo info;
  PetscInt      w;

  PetscFunctionBeginUser;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  w = info.xm + 2;
  PetscCall(GriddedEvaluate(fo->gd[FILE_SSH], t, 0, fo->val));
  PetscCall(DMDAVecGetArray(g->dau, out, &a));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      const PetscReal *xi = &fo->val[(j - info.ys + 1) * w + (i - info.xs + 1)]; /* the cell (i, j) */
      PetscBool        su = (PetscBool)(i > 0 && i < g->nx && j < g->ny && !GridLand(g, i - 1, j) && !GridLand(g, i, j));
      PetscBool        sv = (PetscBool)(j > 0 && j < g->ny && i < g->nx && !GridLand(g, i, j - 1) && !GridLand(g, i, j));
      a[j][i].u           = su ? -fo->t.g * (xi[0] - xi[-1]) / g->dx : 0.0;
      a[j][i].v           = sv ? -fo->t.g * (xi[0] - xi[-w]) / g->dy : 0.0;
    }
  PetscCall(DMDAVecRestoreArray(g->dau, out, &a));
  PetscFunctionReturn(0);
}

PetscErrorCode ForcingFieldEvaluate(Forcing fo, Grid g, PetscReal t, Vec air, Vec water, Vec tilt)
{
  FaceField     **a, **w = NULL;
  DMDALocalInfo   info;
  const PetscReal s = PetscSinReal(2 * PETSC_PI * t / fo->field_period) - 3.0, nx = g->nx, ny = g->ny;

  PetscFunctionBeginUser;
  if (fo->field == FIELD_NONE) {
    if (air && fo->gd[FILE_WIND]) PetscCall(FileFaceField(fo, g, FILE_WIND, t, air));
    if (water && fo->gd[FILE_CURRENT]) PetscCall(FileFaceField(fo, g, FILE_CURRENT, t, water));
    if (tilt && fo->gd[FILE_SSH]) PetscCall(FileTilt(fo, g, t, tilt));
    PetscFunctionReturn(0);
  }
  if (!air) PetscFunctionReturn(0); /* box2001's current does not change */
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
    for (PetscInt k = 0; k < 3; k++) {
      PetscCall(GriddedDestroy(&(*forcing)->gd[k]));
      for (PetscInt q = 0; q < 2; q++) PetscCall(PetscFree((*forcing)->vars[k][q]));
    }
    PetscCall(PetscFree((*forcing)->val));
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
