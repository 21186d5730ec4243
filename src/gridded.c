#include "gridded.h"
#include "log.h"
#include <netcdf.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#define MSG_LEN (PETSC_MAX_PATH_LEN + 1024) /* a path and what is wrong with it */

typedef struct {
  char       name[NC_MAX_NAME + 1];
  int        varid;
  PetscBool  timed;                     /* (time, y, x); else (y, x), constant in time */
  double     scale, offset, fill, miss; /* packing (CF scale_factor, add_offset), _FillValue, missing_value */
  PetscBool  has_miss;
  double     si;      /* the variable's unit in SI */
  PetscInt   n;       /* this rank's points */
  PetscInt  *ix, *iy; /* the lower corner of each point's cell in the box: x index ix, ix + 1 (wrapped), y iy, iy + 1 */
  PetscReal *wx, *wy; /* the point's place in that cell, 0 to 1 */
  PetscReal *px, *py; /* the point in the file's coordinates, for the messages */
  PetscBool *need;
  PetscInt   bx0, bnx, by0, bny; /* the box of the file's grid the points need */
  PetscReal *rec[2];             /* the values at the points of the two records held */
} GVar;

struct _n_Gridded {
  MPI_Comm        comm;
  char            option[64], file[PETSC_MAX_PATH_LEN];
  int             ncid;
  GriddedQuantity q;
  PetscInt        nvar;
  GVar            v[2];
  PetscBool       lonlat;           /* the file's grid is in degrees; else in m of the grid's frame */
  PetscInt        nxf, nyf;         /* the file's grid */
  double         *xf, *yf;          /* its coordinates, increasing (xrev, yrev: stored decreasing in the file) */
  PetscBool       xrev, yrev, wrap; /* wrap: a global longitude axis, its last point next to its first */
  PetscInt        nt;               /* records; 0 for a file without a time axis */
  PetscReal      *t;                /* their times on the run's clock (s) */
  PetscInt        held[2];          /* the records in rec[0] and rec[1]; -1 none */
  char            date[64];         /* the run's start date, for the messages */
  Grid            g;
};

/* Every rank's verdict: the first failing rank's message (empty where it succeeded) is raised on all. */
static PetscErrorCode Agree(MPI_Comm comm, PetscErrorCode code, const char msg[])
{
  PetscMPIInt rank, size, who, first;
  char        buf[MSG_LEN];

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  who = msg[0] ? rank : size;
  PetscCallMPI(MPI_Allreduce(&who, &first, 1, MPI_INT, MPI_MIN, comm));
  if (first == size) PetscFunctionReturn(0);
  if (rank == first) PetscCall(PetscStrncpy(buf, msg, sizeof(buf)));
  PetscCallMPI(MPI_Bcast(buf, MSG_LEN, MPI_CHAR, first, comm));
  SETERRQ(comm, code, "%s", buf);
}

/* A text attribute, or "" where the variable has none; PETSC_FALSE if it has none. */
static PetscBool TextAtt(int ncid, int varid, const char name[], char out[], size_t len)
{
  size_t  n;
  nc_type type;

  out[0] = 0;
  if (nc_inq_att(ncid, varid, name, &type, &n) != NC_NOERR || type != NC_CHAR || n + 1 > len) return PETSC_FALSE;
  if (nc_get_att_text(ncid, varid, name, out) != NC_NOERR) return PETSC_FALSE;
  out[n] = 0;
  while (n > 0 && (out[n - 1] == ' ' || out[n - 1] == 0)) out[--n] = 0;
  return PETSC_TRUE;
}

static PetscBool NumAtt(int ncid, int varid, const char name[], double *v)
{
  size_t  n;
  nc_type type;

  if (nc_inq_att(ncid, varid, name, &type, &n) != NC_NOERR || type == NC_CHAR || type == NC_STRING || n < 1) return PETSC_FALSE;
  if (n == 1) return (PetscBool)(nc_get_att_double(ncid, varid, name, v) == NC_NOERR);
  {
    double w[16];
    if (n > 16 || nc_get_att_double(ncid, varid, name, w) != NC_NOERR) return PETSC_FALSE;
    *v = w[0];
  }
  return PETSC_TRUE;
}

/* The unit of a quantity in SI, or 0 for a unit IcePIC does not know. */
static double UnitFactor(GriddedQuantity q, const char u[])
{
  static const char *vel[] = {"m s-1",          "m/s",           "m s**-1", "m.s-1",       "m s^-1",
                              "meter second-1", "meters/second", "m sec-1", "meter/second"};
  static const char *len[] = {"m", "meter", "meters", "metre", "metres"};
  static const char *fra[] = {"1", "", "fraction", "0-1"};
  switch (q) {
  case GRIDDED_VELOCITY:
    for (size_t k = 0; k < sizeof(vel) / sizeof(vel[0]); k++)
      if (!strcasecmp(u, vel[k])) return 1.0;
    if (!strcasecmp(u, "cm s-1") || !strcasecmp(u, "cm/s")) return 0.01;
    return 0;
  case GRIDDED_LENGTH:
    for (size_t k = 0; k < sizeof(len) / sizeof(len[0]); k++)
      if (!strcasecmp(u, len[k])) return 1.0;
    if (!strcasecmp(u, "cm")) return 0.01;
    return 0;
  default:
    for (size_t k = 0; k < sizeof(fra) / sizeof(fra[0]); k++)
      if (!strcasecmp(u, fra[k])) return 1.0;
    if (!strcmp(u, "%") || !strcasecmp(u, "percent")) return 0.01;
    return 0;
  }
}

static const char *const QuantityUnits[] = {"m s-1 (or m/s, m s**-1, cm s-1)", "m (or cm)", "1 (or %)"};

/* The coordinate variable of dimension dim: its values (increasing in out, rev where the file stores them
 * decreasing) and whether they are degrees of longitude (kind 1), latitude (2) or metres (3). */
static void ReadAxis(Gridded gd, int dim, const char which[], double **out, PetscInt *n, PetscBool *rev, int *kind, char err[])
{
  char   dname[NC_MAX_NAME + 1], units[128], sname[128];
  size_t len;
  int    vid;
  double f = 1;

  *kind = 0;
  if (nc_inq_dim(gd->ncid, dim, dname, &len) != NC_NOERR) {
    snprintf(err, MSG_LEN, "%s %s: cannot read the %s dimension", gd->option, gd->file, which);
    return;
  }
  if (nc_inq_varid(gd->ncid, dname, &vid) != NC_NOERR) {
    snprintf(err, MSG_LEN, "%s %s: the %s dimension '%s' has no coordinate variable of that name", gd->option, gd->file, which,
             dname);
    return;
  }
  if (len < 2) {
    snprintf(err, MSG_LEN, "%s %s: the %s axis '%s' has %zu point(s); bilinear interpolation needs 2 or more", gd->option,
             gd->file, which, dname, len);
    return;
  }
  TextAtt(gd->ncid, vid, "units", units, sizeof(units));
  TextAtt(gd->ncid, vid, "standard_name", sname, sizeof(sname));
  if (!strncasecmp(units, "degrees_east", 12) || !strcasecmp(units, "degree_east") || !strcasecmp(units, "degrees_E") ||
      !strcasecmp(units, "degreesE") || !strcasecmp(sname, "longitude"))
    *kind = 1;
  else if (!strncasecmp(units, "degrees_north", 13) || !strcasecmp(units, "degree_north") || !strcasecmp(units, "degrees_N") ||
           !strcasecmp(units, "degreesN") || !strcasecmp(sname, "latitude"))
    *kind = 2;
  else if (!strcmp(units, "m") || !strcasecmp(units, "meter") || !strcasecmp(units, "meters") || !strcasecmp(units, "metre"))
    *kind = 3;
  else if (!strcmp(units, "km"))
    *kind = 3, f = 1000;
  else {
    snprintf(err, MSG_LEN,
             "%s %s: the %s axis '%s' has units '%s': IcePIC reads degrees_east, degrees_north (a lon/lat grid) or m, km (the "
             "grid's own x and y)",
             gd->option, gd->file, which, dname, units);
    return;
  }
  if (PetscMalloc1(len, out)) {
    snprintf(err, MSG_LEN, "%s %s: no memory for the %s axis", gd->option, gd->file, which);
    return;
  }
  if (nc_get_var_double(gd->ncid, vid, *out) != NC_NOERR) {
    snprintf(err, MSG_LEN, "%s %s: cannot read the %s axis '%s'", gd->option, gd->file, which, dname);
    return;
  }
  *n   = (PetscInt)len;
  *rev = (PetscBool)((*out)[1] < (*out)[0]);
  if (*rev)
    for (PetscInt k = 0; k < *n / 2; k++) {
      double s  = (*out)[k];
      (*out)[k] = (*out)[*n - 1 - k], (*out)[*n - 1 - k] = s;
    }
  for (PetscInt k = 0; k < *n; k++) {
    (*out)[k] *= f;
    if (!isfinite((*out)[k]) || (k && !((*out)[k] > (*out)[k - 1]))) {
      snprintf(err, MSG_LEN, "%s %s: the %s axis '%s' is not strictly monotonic (or not finite) at point %" PetscInt_FMT,
               gd->option, gd->file, which, dname, *rev ? *n - 1 - k : k);
      return;
    }
  }
}

/* The time axis: its records' times on the run's clock. */
static void ReadTimes(Gridded gd, int dim, const RunClock *clock, char err[])
{
  char         dname[NC_MAX_NAME + 1], units[128], cal[64];
  size_t       len;
  int          vid;
  CalendarType fcal;
  PetscReal    unit, ref;
  const char  *why = NULL;
  double      *v   = NULL;

  if (nc_inq_dim(gd->ncid, dim, dname, &len) != NC_NOERR || nc_inq_varid(gd->ncid, dname, &vid) != NC_NOERR) {
    snprintf(err, MSG_LEN, "%s %s: the time dimension has no coordinate variable of its name", gd->option, gd->file);
    return;
  }
  if (len < 1) {
    snprintf(err, MSG_LEN, "%s %s: the time axis '%s' has no records", gd->option, gd->file, dname);
    return;
  }
  if (!TextAtt(gd->ncid, vid, "calendar", cal, sizeof(cal))) PetscStrncpy(cal, "standard", sizeof(cal));
  if (!CalendarFromName(cal, &fcal)) {
    snprintf(err, MSG_LEN, "%s %s: time '%s' has calendar '%s', which IcePIC does not count (it counts %s)", gd->option, gd->file,
             dname, cal, "standard, gregorian, proleptic_gregorian, noleap, 365_day, all_leap, 366_day, 360_day");
    return;
  }
  if (!clock->dated) {
    snprintf(err, MSG_LEN, "%s %s: its times are dated: give the run's -start_date (and -calendar %s)", gd->option, gd->file,
             cal);
    return;
  }
  if (!CalendarSame(fcal, clock->calendar)) {
    snprintf(err, MSG_LEN, "%s %s: time '%s' is in the %s calendar and the run in the %s one (-calendar)", gd->option, gd->file,
             dname, cal, CalendarTypes[clock->calendar]);
    return;
  }
  if (!TextAtt(gd->ncid, vid, "units", units, sizeof(units)) || !CalendarParseUnits(units, fcal, &unit, &ref, &why)) {
    snprintf(err, MSG_LEN, "%s %s: time '%s' has units '%s': %s (CF: 'hours since 1900-01-01 00:00:00')", gd->option, gd->file,
             dname, units, why ? why : "none");
    return;
  }
  if (PetscMalloc1(len, &v) || PetscMalloc1(len, &gd->t) || nc_get_var_double(gd->ncid, vid, v) != NC_NOERR) {
    snprintf(err, MSG_LEN, "%s %s: cannot read the time axis '%s'", gd->option, gd->file, dname);
    PetscFree(v);
    return;
  }
  gd->nt = (PetscInt)len;
  for (PetscInt k = 0; k < gd->nt; k++) {
    gd->t[k] = v[k] * unit + ref - clock->start_s;
    if (!isfinite(v[k]) || (k && !(gd->t[k] > gd->t[k - 1]))) {
      snprintf(err, MSG_LEN, "%s %s: the times of '%s' do not increase at record %" PetscInt_FMT " (%g after %g %s)", gd->option,
               gd->file, dname, k, v[k], k ? v[k - 1] : 0.0, units);
      break;
    }
  }
  PetscFree(v);
}

static void OpenVariable(Gridded gd, GVar *v, int *dims, int *ndims, char err[])
{
  nc_type type;
  char    units[128];
  int     no_fill;

  if (nc_inq_varid(gd->ncid, v->name, &v->varid) != NC_NOERR) {
    snprintf(err, MSG_LEN, "%s %s: no variable '%s'", gd->option, gd->file, v->name);
    return;
  }
  nc_inq_varndims(gd->ncid, v->varid, ndims);
  if (*ndims != 2 && *ndims != 3) {
    snprintf(err, MSG_LEN, "%s %s: variable '%s' has %d dimensions; IcePIC reads (time, y, x) or (y, x) (select one level first)",
             gd->option, gd->file, v->name, *ndims);
    return;
  }
  nc_inq_vardimid(gd->ncid, v->varid, dims);
  nc_inq_vartype(gd->ncid, v->varid, &type);
  if (type == NC_CHAR || type == NC_STRING) {
    snprintf(err, MSG_LEN, "%s %s: variable '%s' is text, not numbers", gd->option, gd->file, v->name);
    return;
  }
  v->timed = (PetscBool)(*ndims == 3);
  v->scale = 1, v->offset = 0;
  NumAtt(gd->ncid, v->varid, "scale_factor", &v->scale);
  NumAtt(gd->ncid, v->varid, "add_offset", &v->offset);
  /* the fill value in use: the attribute, or the type's default */
  if (!NumAtt(gd->ncid, v->varid, "_FillValue", &v->fill)) {
    switch (type) {
    case NC_BYTE:
      v->fill = NC_FILL_BYTE;
      break;
    case NC_SHORT:
      v->fill = NC_FILL_SHORT;
      break;
    case NC_INT:
      v->fill = NC_FILL_INT;
      break;
    case NC_FLOAT:
      v->fill = NC_FILL_FLOAT;
      break;
    case NC_DOUBLE:
      v->fill = NC_FILL_DOUBLE;
      break;
    default:
      v->fill = NAN;
    }
    if (nc_inq_var_fill(gd->ncid, v->varid, &no_fill, NULL) == NC_NOERR && no_fill) v->fill = NAN;
  }
  v->has_miss = NumAtt(gd->ncid, v->varid, "missing_value", &v->miss);
  if (!TextAtt(gd->ncid, v->varid, "units", units, sizeof(units)) && gd->q != GRIDDED_FRACTION) {
    snprintf(err, MSG_LEN, "%s %s: variable '%s' has no units; IcePIC needs %s", gd->option, gd->file, v->name,
             QuantityUnits[gd->q]);
    return;
  }
  if (!(v->si = UnitFactor(gd->q, units)))
    snprintf(err, MSG_LEN, "%s %s: variable '%s' has units '%s'; IcePIC needs %s", gd->option, gd->file, v->name, units,
             QuantityUnits[gd->q]);
}

PetscErrorCode GriddedOpen(MPI_Comm comm, const char option[], const char file[], PetscInt nvar, char *const vars[],
                           GriddedQuantity q, const RunClock *clock, Grid g, Gridded *out)
{
  Gridded gd;
  char    err[MSG_LEN] = "";
  int     dims0[3], nd0 = 0;

  PetscFunctionBeginUser;
  PetscCheck(nvar >= 1 && nvar <= 2, comm, PETSC_ERR_PLIB, "%" PetscInt_FMT " variables", nvar);
  PetscCall(PetscNew(&gd));
  gd->comm = comm, gd->g = g, gd->q = q, gd->nvar = nvar, gd->ncid = -1;
  gd->held[0] = gd->held[1] = -1;
  PetscCall(PetscStrncpy(gd->option, option, sizeof(gd->option)));
  PetscCall(PetscStrncpy(gd->file, file, sizeof(gd->file)));
  PetscCall(PetscStrncpy(gd->date, clock->start_date, sizeof(gd->date)));
  *out = gd;
  {
    int r = nc_open(file, NC_NOWRITE, &gd->ncid);
    if (r != NC_NOERR) {
      gd->ncid = -1;
      snprintf(err, MSG_LEN, "%s %s: cannot open it as netCDF: %s", option, file, nc_strerror(r));
    }
  }
  PetscCall(Agree(comm, PETSC_ERR_FILE_OPEN, err));
  for (PetscInt k = 0; k < nvar && !err[0]; k++) {
    int dims[3], nd;
    PetscCall(PetscStrncpy(gd->v[k].name, vars[k], sizeof(gd->v[k].name)));
    OpenVariable(gd, &gd->v[k], dims, &nd, err);
    if (err[0]) break;
    if (k == 0) {
      nd0 = nd;
      for (int d = 0; d < nd; d++) dims0[d] = dims[d];
    } else if (nd != nd0 || memcmp(dims, dims0, (size_t)nd * sizeof(int)))
      snprintf(err, MSG_LEN, "%s %s: variables '%s' and '%s' do not have the same dimensions", option, file, vars[0], vars[k]);
  }
  if (!err[0]) {
    int kx, ky;
    ReadAxis(gd, dims0[nd0 - 1], "x (last)", &gd->xf, &gd->nxf, &gd->xrev, &kx, err);
    if (!err[0]) ReadAxis(gd, dims0[nd0 - 2], "y (second last)", &gd->yf, &gd->nyf, &gd->yrev, &ky, err);
    if (!err[0] && !((kx == 1 && ky == 2) || (kx == 3 && ky == 3)))
      snprintf(err, MSG_LEN, "%s %s: its axes are neither (latitude, longitude) nor (y, x) in metres", option, file);
    gd->lonlat = (PetscBool)(kx == 1);
    if (!err[0] && gd->lonlat && !g->geographic)
      snprintf(err, MSG_LEN, "%s %s: a longitude-latitude file needs a geographic grid (-grid_lonlat_box)", option, file);
    if (!err[0] && gd->lonlat) {
      double span = gd->xf[gd->nxf - 1] - gd->xf[0], d = gd->xf[gd->nxf - 1] - gd->xf[gd->nxf - 2];
      if (span >= 360 + 1e-9 * 360) snprintf(err, MSG_LEN, "%s %s: its longitudes span more than 360 degrees", option, file);
      gd->wrap = (PetscBool)(span + 1.5 * d >= 360); /* the last point within a spacing and a half of the first, around */
    }
  }
  if (!err[0] && nd0 == 3) ReadTimes(gd, dims0[0], clock, err);
  PetscCall(Agree(comm, PETSC_ERR_FILE_UNEXPECTED, err));
  PetscFunctionReturn(0);
}

/* Where p falls on the increasing axis a[n]: the lower index i (the upper is i + 1, or 0 across a wrap) and the
 * fraction w. PETSC_FALSE if the axis does not cover p. */
static PetscBool Bracket(const double *a, PetscInt n, PetscBool wrap, double p, PetscInt *i, PetscReal *w)
{
  if (wrap) { /* longitudes: p taken into [a0, a0 + 360) */
    p = a[0] + fmod(p - a[0], 360.0);
    if (p < a[0]) p += 360.0;
    if (p > a[n - 1]) {
      *i = n - 1;
      *w = (p - a[n - 1]) / (a[0] + 360.0 - a[n - 1]);
      return PETSC_TRUE;
    }
  }
  if (!(p >= a[0] && p <= a[n - 1])) return PETSC_FALSE;
  {
    PetscInt lo = 0, hi = n - 1;
    while (hi - lo > 1) {
      PetscInt mid = (lo + hi) / 2;
      if (a[mid] <= p)
        lo = mid;
      else
        hi = mid;
    }
    *i = lo;
    *w = (p - a[lo]) / (a[lo + 1] - a[lo]);
  }
  return PETSC_TRUE;
}

PetscErrorCode GriddedSetPoints(Gridded gd, PetscInt var, PetscInt n, const PetscReal x[], const PetscReal y[],
                                const PetscBool need[])
{
  GVar     *v            = &gd->v[var];
  Grid      g            = gd->g;
  char      err[MSG_LEN] = "";
  PetscInt  xlo = PETSC_MAX_INT, xhi = -1, ylo = PETSC_MAX_INT, yhi = -1;
  PetscBool across = PETSC_FALSE;

  PetscFunctionBeginUser;
  v->n = n;
  PetscCall(PetscMalloc7(n, &v->ix, n, &v->iy, n, &v->wx, n, &v->wy, n, &v->need, n, &v->px, n, &v->py));
  PetscCall(PetscMalloc1(n, &v->rec[0])); /* apart: the two slots trade places as the run moves on */
  PetscCall(PetscMalloc1(n, &v->rec[1]));
  for (PetscInt k = 0; k < n; k++) {
    double px = x[k], py = y[k];
    v->need[k] = need[k];
    if (gd->lonlat) { /* the inverse of the grid's projection (GridLonLatToXY) */
      px = g->lon_w + x[k] / (GRID_EARTH_RADIUS * PetscCosReal(g->phi0 * PETSC_PI / 180.0)) * 180.0 / PETSC_PI;
      py = g->lat_s + y[k] / GRID_EARTH_RADIUS * 180.0 / PETSC_PI;
    }
    if (!Bracket(gd->xf, gd->nxf, gd->wrap, px, &v->ix[k], &v->wx[k]) ||
        !Bracket(gd->yf, gd->nyf, PETSC_FALSE, py, &v->iy[k], &v->wy[k])) {
      snprintf(err, MSG_LEN,
               "%s %s: the grid's point %s (%.6g, %.6g) %s is outside the file's grid (%s %.6g to %.6g, %s %.6g to %.6g): it "
               "must cover "
               "the domain",
               gd->option, gd->file, gd->lonlat ? "(lon, lat)" : "(x, y)", px, py, gd->lonlat ? "degrees" : "m",
               gd->lonlat ? "lon" : "x", gd->xf[0], gd->xf[gd->nxf - 1], gd->lonlat ? "lat" : "y", gd->yf[0],
               gd->yf[gd->nyf - 1]);
      break;
    }
    v->px[k] = px, v->py[k] = py;
    if (v->ix[k] == gd->nxf - 1) across = PETSC_TRUE;
    xlo = PetscMin(xlo, v->ix[k]), xhi = PetscMax(xhi, v->ix[k] + 1);
    ylo = PetscMin(ylo, v->iy[k]), yhi = PetscMax(yhi, v->iy[k] + 1);
  }
  PetscCall(Agree(gd->comm, PETSC_ERR_ARG_INCOMP, err));
  if (!n) xlo = ylo = 0, xhi = yhi = 0;
  if (across) xlo = 0, xhi = gd->nxf - 1; /* across the wrap: the whole circle */
  v->bx0 = xlo, v->bnx = xhi - xlo + 1, v->by0 = ylo, v->bny = yhi - ylo + 1;
  for (PetscInt k = 0; k < n; k++) v->ix[k] -= v->bx0, v->iy[k] -= v->by0;
  PetscFunctionReturn(0);
}

PetscErrorCode GriddedCheckTimes(Gridded gd, PetscReal t0, PetscReal t1)
{
  PetscFunctionBeginUser;
  if (!gd->nt) PetscFunctionReturn(0);
  PetscCheck(gd->t[0] <= t0 + 1e-6 && gd->t[gd->nt - 1] >= t1 - 1e-6, gd->comm, PETSC_ERR_FILE_UNEXPECTED,
             "%s %s: its records cover %g to %g s after -start_date %s, the run %g to %g s: the time axis must cover the run",
             gd->option, gd->file, (double)gd->t[0], (double)gd->t[gd->nt - 1], gd->date, (double)t0, (double)t1);
  PetscFunctionReturn(0);
}

/* Record r of every variable, interpolated to its points, into slot s. */
static PetscErrorCode Load(Gridded gd, PetscInt r, PetscInt s)
{
  char err[MSG_LEN] = "";

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_FORCING_READ, 0, 0, 0, 0));
  for (PetscInt q = 0; q < gd->nvar && !err[0]; q++) {
    GVar    *v = &gd->v[q];
    double  *box;
    size_t   start[3], count[3];
    int      nd  = 0, rc;
    PetscInt nbx = v->bnx, nfx = gd->nxf, nfy = gd->nyf;

    if (!v->n) continue;
    if (v->timed) start[nd] = (size_t)r, count[nd++] = 1;
    /* the box in the file's order of each axis */
    start[nd] = (size_t)(gd->yrev ? nfy - (v->by0 + v->bny) : v->by0), count[nd++] = (size_t)v->bny;
    start[nd] = (size_t)(gd->xrev ? nfx - (v->bx0 + v->bnx) : v->bx0), count[nd++] = (size_t)v->bnx;
    PetscCall(PetscMalloc1(v->bnx * v->bny, &box));
    rc = nc_get_vara_double(gd->ncid, v->varid, start, count, box);
    if (rc != NC_NOERR) {
      snprintf(err, MSG_LEN, "%s %s: cannot read record %" PetscInt_FMT " of '%s': %s", gd->option, gd->file, r, v->name,
               nc_strerror(rc));
      PetscCall(PetscFree(box));
      break;
    }
    for (PetscInt k = 0; k < v->n; k++) {
      PetscInt  i0 = v->ix[k], j0 = v->iy[k], i1 = (i0 + 1) % nbx, cx[4], cy[4];
      PetscReal w[4], sum = 0, wsum = 0;
      if (i0 + 1 == nbx && !gd->wrap) i1 = i0; /* on the last point of the axis: its weight is 0 */
      cx[0] = i0, cx[1] = i1, cx[2] = i0, cx[3] = i1;
      cy[0] = j0, cy[1] = j0, cy[2] = PetscMin(j0 + 1, v->bny - 1), cy[3] = cy[2];
      w[0] = (1 - v->wx[k]) * (1 - v->wy[k]), w[1] = v->wx[k] * (1 - v->wy[k]), w[2] = (1 - v->wx[k]) * v->wy[k],
      w[3] = v->wx[k] * v->wy[k];
      for (int c = 0; c < 4; c++) {
        PetscInt fi = gd->xrev ? nbx - 1 - cx[c] : cx[c], fj = gd->yrev ? v->bny - 1 - cy[c] : cy[c];
        double   raw = box[fj * nbx + fi];
        if (w[c] == 0 || isnan(raw) || raw == v->fill || (v->has_miss && raw == v->miss)) continue;
        sum += w[c] * (raw * v->scale + v->offset), wsum += w[c];
      }
      /* a point with missing values around it (a coarser model's coast) takes the mean of the valid ones */
      if (wsum > 0)
        v->rec[s][k] = v->si * sum / wsum;
      else {
        v->rec[s][k] = 0;
        if (v->need[k] && !err[0])
          snprintf(err, MSG_LEN,
                   "%s %s: '%s' has no valid value (missing, fill or NaN) at any of the four file points about the sea point %s "
                   "(%.6g, %.6g) of the grid, record %" PetscInt_FMT " (%g s from the start)",
                   gd->option, gd->file, v->name, gd->lonlat ? "(lon, lat)" : "(x, y) (m)", v->px[k], v->py[k], r,
                   gd->nt ? (double)gd->t[r] : 0.0);
      }
      if (!err[0] && !isfinite(v->rec[s][k]))
        snprintf(err, MSG_LEN, "%s %s: '%s' unpacks to a value that is not finite, record %" PetscInt_FMT, gd->option, gd->file,
                 v->name, r);
    }
    PetscCall(PetscFree(box));
  }
  PetscCall(PetscLogEventEnd(EV_FORCING_READ, 0, 0, 0, 0));
  PetscCall(Agree(gd->comm, PETSC_ERR_FILE_UNEXPECTED, err));
  gd->held[s] = r;
  PetscFunctionReturn(0);
}

PetscErrorCode GriddedEvaluate(Gridded gd, PetscReal t, PetscInt var, PetscReal out[])
{
  GVar     *v = &gd->v[var];
  PetscInt  k = 0;
  PetscReal w = 0;

  PetscFunctionBeginUser;
  if (gd->nt > 1) {
    PetscCall(GriddedCheckTimes(gd, t, t));
    while (k + 2 < gd->nt && gd->t[k + 1] <= t) k++;
    w = (t - gd->t[k]) / (gd->t[k + 1] - gd->t[k]);
    w = PetscMin(PetscMax(w, 0.0), 1.0);
  } else if (gd->nt == 1)
    PetscCall(GriddedCheckTimes(gd, t, t));
  /* keep the records held: the step's pair is usually the last step's, or its later record and the next */
  if (gd->held[0] != k) {
    if (gd->held[1] == k) { /* slide */
      PetscReal *s;
      for (PetscInt q = 0; q < gd->nvar; q++) s = gd->v[q].rec[0], gd->v[q].rec[0] = gd->v[q].rec[1], gd->v[q].rec[1] = s;
      gd->held[0] = k, gd->held[1] = -1;
    } else
      PetscCall(Load(gd, k, 0));
  }
  if (gd->nt > 1 && gd->held[1] != k + 1) PetscCall(Load(gd, k + 1, 1));
  for (PetscInt p = 0; p < v->n; p++) out[p] = gd->nt > 1 ? (1 - w) * v->rec[0][p] + w * v->rec[1][p] : v->rec[0][p];
  PetscFunctionReturn(0);
}

PetscErrorCode GriddedDestroy(Gridded *gd)
{
  PetscFunctionBeginUser;
  if (!*gd) PetscFunctionReturn(0);
  if ((*gd)->ncid >= 0) nc_close((*gd)->ncid);
  for (PetscInt q = 0; q < 2; q++) {
    GVar *v = &(*gd)->v[q];
    if (v->ix) PetscCall(PetscFree7(v->ix, v->iy, v->wx, v->wy, v->need, v->px, v->py));
    PetscCall(PetscFree(v->rec[0]));
    PetscCall(PetscFree(v->rec[1]));
  }
  PetscCall(PetscFree((*gd)->xf));
  PetscCall(PetscFree((*gd)->yf));
  PetscCall(PetscFree((*gd)->t));
  PetscCall(PetscFree(*gd));
  PetscFunctionReturn(0);
}

PetscErrorCode GriddedIsNetCDF(MPI_Comm comm, const char path[], PetscBool *is)
{
  PetscMPIInt   rank;
  int           yes  = 0;
  unsigned char b[4] = {0, 0, 0, 0};

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (!rank) {
    FILE *f = fopen(path, "rb");
    if (f) {
      if (fread(b, 1, 4, f) == 4)
        yes = (b[0] == 'C' && b[1] == 'D' && b[2] == 'F' && (b[3] == 1 || b[3] == 2 || b[3] == 5)) ||
              (b[0] == 0x89 && b[1] == 'H' && b[2] == 'D' && b[3] == 'F');
      fclose(f);
    }
  }
  PetscCallMPI(MPI_Bcast(&yes, 1, MPI_INT, 0, comm));
  *is = (PetscBool)yes;
  PetscFunctionReturn(0);
}

PetscErrorCode GriddedHasVariable(MPI_Comm comm, const char path[], const char var[], PetscBool *has)
{
  PetscMPIInt rank;
  int         yes = 0, ncid, vid;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (!rank && nc_open(path, NC_NOWRITE, &ncid) == NC_NOERR) {
    yes = nc_inq_varid(ncid, var, &vid) == NC_NOERR;
    nc_close(ncid);
  }
  PetscCallMPI(MPI_Bcast(&yes, 1, MPI_INT, 0, comm));
  *has = (PetscBool)yes;
  PetscFunctionReturn(0);
}
