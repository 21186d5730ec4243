#if !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* pwrite, statvfs */
#endif
#include "output_impl.h"
#include "options.h"
#include "log.h"
#include <petscviewerhdf5.h>
#include <hdf5_hl.h>
#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <unistd.h>

PetscErrorCode OutputCreate(MPI_Comm comm, Output *output)
{
  Output o;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&o));
  o->comm      = comm;
  o->interval  = 0.0;
  o->particles = PETSC_TRUE;
  o->enabled   = PETSC_TRUE;
  o->xmf_fd    = -1;
  PetscCall(PetscStrcpy(o->prefix, "icepic"));
  PetscCall(PetscStrcpy(o->time_units, "s"));
  *output = o;
  PetscFunctionReturn(0);
}

PetscErrorCode OutputSetFromOptions(Output o)
{
  char dir[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscOptionsBegin(o->comm, "output_", "Output: HDF5 fields, XDMF index and JSON summary", NULL);
  PetscCall(PetscOptionsString("-prefix", "Path prefix P of the output files P.h5, P.xmf, P.json (path)", NULL, o->prefix,
                               o->prefix, sizeof(o->prefix), NULL));
  PetscCall(PetscOptionsReal("-interval", "Simulated time between field outputs (s), in [0, 1e10]; 0 writes start and end only",
                             NULL, o->interval, &o->interval, NULL));
  PetscCall(OptionsBool("-fields", "Write the HDF5 fields and XDMF index (else only the JSON summary)", NULL, o->enabled,
                        &o->enabled, NULL));
  PetscCall(OptionsBool("-particles", "Write particle fields at each output step", NULL, o->particles, &o->particles, NULL));
  PetscCall(OptionsBool("-forcing",
                        "Write the prescribed forcing at the faces at each output step (wind_u, wind_v, current_u, current_v, "
                        "tilt_u, tilt_v; those the scene has as fields)",
                        NULL, o->write_forcing, &o->write_forcing, NULL));
  PetscOptionsEnd();
  PetscCall(OptionsCheckReal(o->comm, "output_interval", "s", o->interval, 0.0, 1e10, RANGE_CLOSED));
  /* a missing output directory is reported now, not after the run */
  {
    char     *slash;
    PetscBool isdir = PETSC_TRUE;
    PetscCall(PetscStrcpy(dir, o->prefix));
    PetscCall(PetscStrrchr(dir, '/', &slash));
    PetscCheck(
        slash[0], o->comm, PETSC_ERR_ARG_WRONG,
        "Option -output_prefix '%s': the files' name is empty (it would write the hidden files '%s.h5' and '%s.json'); give a "
        "name, for example out/run",
        o->prefix, o->prefix, o->prefix);
    if (slash != dir) {
      slash[-1] = 0;
      PetscCall(PetscTestDirectory(dir, 'w', &isdir));
    }
    PetscCheck(isdir, o->comm, PETSC_ERR_FILE_OPEN, "Option -output_prefix %s: directory '%s' does not exist or is not writable",
               o->prefix, dir);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode CreateFaceDA(Grid g, PetscBool xface, DM *da)
{
  const PetscInt *lx, *ly;
  PetscInt       *nlx, *nly;

  PetscFunctionBeginUser;
  PetscCall(DMDAGetOwnershipRanges(g->dac, &lx, &ly, NULL));
  PetscCall(PetscMalloc2(g->px, &nlx, g->py, &nly));
  for (PetscMPIInt p = 0; p < g->px; p++) nlx[p] = lx[p] + (xface && p == g->px - 1);
  for (PetscMPIInt p = 0; p < g->py; p++) nly[p] = ly[p] + (!xface && p == g->py - 1);
  PetscCall(DMDACreate2d(g->comm, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_STAR, g->nx + xface, g->ny + !xface, g->px,
                         g->py, 1, 0, nlx, nly, da));
  PetscCall(DMSetUp(*da));
  PetscCall(PetscFree2(nlx, nly));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputSetForcing(Output o, Vec air, Vec water, Vec tilt)
{
  PetscFunctionBeginUser;
  if (!o->write_forcing) PetscFunctionReturn(0);
  o->forcing[0] = air, o->forcing[1] = water, o->forcing[2] = tilt;
  PetscFunctionReturn(0);
}

PetscErrorCode OutputSetSnow(Output o, Vec snow)
{
  PetscFunctionBeginUser;
  o->snow = snow;
  PetscFunctionReturn(0);
}

PetscErrorCode OutputSetDates(Output o, const char start_date[], const char calendar[])
{
  PetscFunctionBeginUser;
  if (start_date) {
    PetscCall(PetscSNPrintf(o->time_units, sizeof(o->time_units), "seconds since %s", start_date));
    PetscCall(PetscStrncpy(o->calendar, calendar, sizeof(o->calendar)));
  } else {
    PetscCall(PetscStrncpy(o->time_units, "s", sizeof(o->time_units)));
    o->calendar[0] = 0;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode OutputSetUp(Output o, Grid g)
{
  PetscFunctionBeginUser;
  o->geographic = g->geographic;
  o->next_time  = 0.0;
  if (!o->enabled) PetscFunctionReturn(0);
  PetscCall(DMDACreateCompatibleDMDA(g->dac, 1, &o->dascalar));
  PetscCall(CreateFaceDA(g, PETSC_TRUE, &o->daU));
  PetscCall(CreateFaceDA(g, PETSC_FALSE, &o->daV));
  PetscCall(DMCreateGlobalVector(o->dascalar, &o->s));
  PetscCall(DMCreateGlobalVector(o->dascalar, &o->uc));
  PetscCall(DMCreateGlobalVector(o->dascalar, &o->vc));
  PetscCall(DMCreateGlobalVector(o->daU, &o->su));
  PetscCall(DMCreateGlobalVector(o->daV, &o->sv));
  PetscCall(PetscObjectSetName((PetscObject)o->su, "U"));
  PetscCall(PetscObjectSetName((PetscObject)o->sv, "V"));
  PetscCall(PetscObjectSetName((PetscObject)o->uc, "uc"));
  PetscCall(PetscObjectSetName((PetscObject)o->vc, "vc"));
  PetscFunctionReturn(0);
}

/* A failed HDF5 call on the run's HDF5 file (FilesFailed). */
static PetscErrorCode HDF5Failed(Output o, PetscErrorCode ierr, int err, const char what[])
{
  char        name[PETSC_MAX_PATH_LEN + 8];
  PetscMPIInt rank;
  PetscBool   part;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s.h5", o->prefix));
  PetscCall(PetscStrcmp(name, o->h5path, &part)); /* the final name, or the temporary one of a file not yet whole */
  part = (PetscBool)!part;
  PetscCallMPI(MPI_Comm_rank(o->comm, &rank));
  if (part && rank == 0) unlink(o->h5path); /* a new file not yet whole is no output */
  PetscCall(FilesFailed(part ? o->h5path : name, ierr, err, what));
  PetscFunctionReturn(0);
}

#define H5Call(call, what) PetscCheck((call) >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5 could not %s", what)

/* The HDF5 file is opened for each output step and closed after its flush, so that between outputs it is whole on
 * disk: HDF5 without SWMR keeps no order among the metadata it writes, and a kill while it is open can leave the
 * file unreadable. Kept open between OutputWrite() and OutputEndStep(). */
static PetscErrorCode H5Reopen(Output o)
{
  hid_t fid;

  PetscFunctionBeginUser;
  if (o->h5) PetscFunctionReturn(0);
  PetscCall(PetscViewerHDF5Open(o->comm, o->h5path, FILE_MODE_APPEND, &o->h5));
  /* HDF5 1.10's formats: a dataset that grows along one unlimited dimension then indexes its chunks with an extensible
   * array, whose append costs the same at any length, where the 1.8 format's B-tree grew with the records */
  PetscCall(PetscViewerHDF5GetFileId(o->h5, &fid));
  H5Call(H5Fset_libver_bounds(fid, H5F_LIBVER_V110, H5F_LIBVER_V110), "choose the 1.10 file format");
  PetscFunctionReturn(0);
}

static PetscErrorCode XDMFCreate(Output, Grid);
static PetscErrorCode WriteRank0(Output, const char[], const char[], PetscInt, PetscInt, const PetscReal[], PetscBool);

/* The grid's variables follow netCDF-4's conventions, so that netCDF readers (xarray, ncdump, Panoply) see them with
 * their dimensions and CF attributes: each dimension is an HDF5 dimension scale of its name (x, y, x_face, y_face and
 * the unlimited time), attached to the datasets that vary along it. */
typedef struct {
  const char *name, *units, *long_name, *standard_name; /* standard_name NULL where CF has none */
  const char *dims[3];                                  /* the dimension scales, outermost first */
} CFVariable;

static const CFVariable CF_FIELDS[] = {
    {"h", "m", "mean ice thickness M / rho_i (ice volume per area of cell)", NULL, {"time", "y", "x"}},
    {"hi", "m", "ice thickness where there is ice (Eq. 8)", "sea_ice_thickness", {"time", "y", "x"}},
    {"N", "1", "ice concentration (Eq. 9)", "sea_ice_area_fraction", {"time", "y", "x"}},
    {"M", "kg m-2", "ice mass per area of cell", "sea_ice_amount", {"time", "y", "x"}},
    {"U", "m s-1", "ice velocity along x at the x-faces", "sea_ice_x_velocity", {"time", "y", "x_face"}},
    {"V", "m s-1", "ice velocity along y at the y-faces", "sea_ice_y_velocity", {"time", "y_face", "x"}},
    {"uc", "m s-1", "ice velocity along x, the mean of the cell's two x-faces", "sea_ice_x_velocity", {"time", "y", "x"}},
    {"vc", "m s-1", "ice velocity along y, the mean of the cell's two y-faces", "sea_ice_y_velocity", {"time", "y", "x"}},
};
/* the prescribed forcing at the faces (-output_forcing): wind, current, tilt, each its u at the x-faces and v at the y-faces */
static const CFVariable CF_FORCING[3][2] = {
    {{"wind_u", "m s-1", "wind along x at the x-faces", "x_wind", {"time", "y", "x_face"}},
     {"wind_v", "m s-1", "wind along y at the y-faces", "y_wind", {"time", "y_face", "x"}}},
    {{"current_u", "m s-1", "ocean current along x at the x-faces", "sea_water_x_velocity", {"time", "y", "x_face"}},
     {"current_v", "m s-1", "ocean current along y at the y-faces", "sea_water_y_velocity", {"time", "y_face", "x"}}},
    {{"tilt_u", "m s-2", "sea-surface tilt force per ice mass -g d(xi_w)/dx at the x-faces", NULL, {"time", "y", "x_face"}},
     {"tilt_v", "m s-2", "sea-surface tilt force per ice mass -g d(xi_w)/dy at the y-faces", NULL, {"time", "y_face", "x"}}},
};
static const CFVariable CF_LAND = {"land", "1", "land mask: 1 on land, 0 at sea", NULL, {"y", "x", NULL}};
static const CFVariable CF_SNOW = {"hs",
                                   "m",
                                   "snow thickness on the ice (snow volume per area of ice; 0 without ice)",
                                   "surface_snow_thickness",
                                   {"time", "y", "x"}};

/* A text attribute of a dataset, replaced if there is one (a fixed-length string: netCDF's text) */
static PetscErrorCode TextAttribute(Output o, const char path[], const char name[], const char value[])
{
  hid_t fid;

  PetscFunctionBeginUser;
  PetscCall(PetscViewerHDF5GetFileId(o->h5, &fid));
  if (H5Aexists_by_name(fid, path, name, H5P_DEFAULT) > 0)
    H5Call(H5Adelete_by_name(fid, path, name, H5P_DEFAULT), "replace an attribute");
  PetscCall(PetscViewerHDF5WriteAttribute(o->h5, path, name, PETSC_STRING, value));
  PetscFunctionReturn(0);
}

/* The variable's CF attributes, and its dimension scales attached in order (collective: HDF5 metadata). */
static PetscErrorCode DescribeVariable(Output o, const char path[], const CFVariable *v)
{
  hid_t fid, did;

  PetscFunctionBeginUser;
  PetscCall(TextAttribute(o, path, "units", v->units));
  PetscCall(TextAttribute(o, path, "long_name", v->long_name));
  if (v->standard_name) PetscCall(TextAttribute(o, path, "standard_name", v->standard_name));
  { /* a field at the cell centres of a geographic grid has its longitudes and latitudes */
    PetscInt nd = 0;
    while (nd < 3 && v->dims[nd]) nd++;
    if (o->geographic && nd >= 2 && !strcmp(v->dims[nd - 1], "x") && !strcmp(v->dims[nd - 2], "y"))
      PetscCall(TextAttribute(o, path, "coordinates", "lat lon"));
  }
  PetscCall(PetscViewerHDF5GetFileId(o->h5, &fid));
  H5Call(did = H5Dopen2(fid, path, H5P_DEFAULT), "open a dataset");
  for (PetscInt k = 0; k < 3 && v->dims[k]; k++) {
    hid_t sid = H5Dopen2(fid, v->dims[k], H5P_DEFAULT);
    H5Call(sid, "open a dimension scale");
    H5Call(H5DSattach_scale(did, sid, (unsigned)k), "attach a dimension scale");
    H5Call(H5Dclose(sid), "close a dimension scale");
  }
  H5Call(H5Dclose(did), "close a dataset");
  PetscFunctionReturn(0);
}

/* A 1D dataset of rank 0's n values, left open (did). Written by HDF5 directly, not by VecView(), which flushes the
 * file after each dataset: a flush that fails on one rank (a full disk) can leave the others waiting inside HDF5. */
static PetscErrorCode WriteVector(Output o, const char name[], PetscInt n, const PetscReal v[], hid_t *did)
{
  hid_t       fid, fs, ms;
  hsize_t     len = (hsize_t)n;
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(o->comm, &rank));
  PetscCall(PetscViewerHDF5GetFileId(o->h5, &fid));
  H5Call(fs = H5Screate_simple(1, &len, NULL), "make a dataspace");
  H5Call(ms = H5Screate_simple(1, &len, NULL), "make a dataspace");
  H5Call(*did = H5Dcreate2(fid, name, H5T_NATIVE_DOUBLE, fs, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create a dataset");
  if (rank) {
    H5Call(H5Sselect_none(fs), "select nothing");
    H5Call(H5Sselect_none(ms), "select nothing");
  }
  H5Call(H5Dwrite(*did, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, v), "write a dataset");
  H5Call(H5Sclose(ms), "close a dataspace");
  H5Call(H5Sclose(fs), "close a dataspace");
  PetscFunctionReturn(0);
}

/* A 1D coordinate variable on rank 0's values, made the dimension scale of its name. */
static PetscErrorCode WriteAxis(Output o, const char name[], PetscInt n, const PetscReal v[], const char units[],
                                const char long_name[], const char standard_name[], const char axis[])
{
  hid_t did;

  PetscFunctionBeginUser;
  PetscCall(WriteVector(o, name, n, v, &did));
  H5Call(H5DSset_scale(did, name), "make a dimension scale");
  H5Call(H5Dclose(did), "close a coordinate");
  PetscCall(TextAttribute(o, name, "units", units));
  PetscCall(TextAttribute(o, name, "long_name", long_name));
  if (standard_name) PetscCall(TextAttribute(o, name, "standard_name", standard_name));
  if (axis) PetscCall(TextAttribute(o, name, "axis", axis));
  PetscFunctionReturn(0);
}

/* The coordinates of the cell centres and faces (m), the empty unlimited time axis, the geographic grid's longitude
 * and latitude (which its local projection makes functions of x and y alone), and the file's CF attributes. */
static PetscErrorCode WriteCoordinates(Output o, Grid g)
{
  const PetscInt n = PetscMax(g->nx, g->ny) + 1;
  PetscReal     *c;
  hid_t          fid, sp, dcpl, did;
  hsize_t        zero = 0, unlim = H5S_UNLIMITED, chunk = 512;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(n, &c));
  for (PetscInt i = 0; i < g->nx; i++) c[i] = (i + 0.5) * g->dx;
  PetscCall(WriteAxis(o, "x", g->nx, c, "m", "x of the cell centres (east)", "projection_x_coordinate", "X"));
  for (PetscInt j = 0; j < g->ny; j++) c[j] = (j + 0.5) * g->dy;
  PetscCall(WriteAxis(o, "y", g->ny, c, "m", "y of the cell centres (north)", "projection_y_coordinate", "Y"));
  for (PetscInt i = 0; i <= g->nx; i++) c[i] = i * g->dx;
  PetscCall(WriteAxis(o, "x_face", g->nx + 1, c, "m", "x of the x-faces (the points of U)", "projection_x_coordinate", NULL));
  for (PetscInt j = 0; j <= g->ny; j++) c[j] = j * g->dy;
  PetscCall(WriteAxis(o, "y_face", g->ny + 1, c, "m", "y of the y-faces (the points of V)", "projection_y_coordinate", NULL));
  if (g->geographic) { /* x = R cos(phi0) (lon - lon_w), y = R (lat - lat_s) */
    const CFVariable lon = {"lon", "degrees_east", "longitude of the cell centres", "longitude", {"x", NULL, NULL}};
    const CFVariable lat = {"lat", "degrees_north", "latitude of the cell centres", "latitude", {"y", NULL, NULL}};
    for (PetscInt i = 0; i < g->nx; i++) c[i] = g->lon_w + (g->lon_e - g->lon_w) * (i + 0.5) / g->nx;
    PetscCall(WriteVector(o, "lon", g->nx, c, &did));
    H5Call(H5Dclose(did), "close a coordinate");
    PetscCall(DescribeVariable(o, "lon", &lon));
    for (PetscInt j = 0; j < g->ny; j++) c[j] = g->lat_s + (g->lat_n - g->lat_s) * (j + 0.5) / g->ny;
    PetscCall(WriteVector(o, "lat", g->ny, c, &did));
    H5Call(H5Dclose(did), "close a coordinate");
    PetscCall(DescribeVariable(o, "lat", &lat));
  }
  PetscCall(PetscFree(c));
  PetscCall(PetscViewerHDF5GetFileId(o->h5, &fid));
  H5Call(sp = H5Screate_simple(1, &zero, &unlim), "make a dataspace");
  H5Call(dcpl = H5Pcreate(H5P_DATASET_CREATE), "make a property list");
  H5Call(H5Pset_chunk(dcpl, 1, &chunk), "set a chunk size");
  H5Call(did = H5Dcreate2(fid, "time", H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT), "create the time axis");
  H5Call(H5DSset_scale(did, "time"), "make a dimension scale");
  H5Call(H5Dclose(did), "close the time axis");
  H5Call(H5Pclose(dcpl), "close a property list");
  H5Call(H5Sclose(sp), "close a dataspace");
  PetscCall(TextAttribute(o, "time", "units", o->time_units));
  PetscCall(TextAttribute(o, "time", "long_name", "simulated time of the record"));
  PetscCall(TextAttribute(o, "time", "standard_name", "time"));
  PetscCall(TextAttribute(o, "time", "axis", "T"));
  if (o->calendar[0]) PetscCall(TextAttribute(o, "time", "calendar", o->calendar));
  PetscCall(TextAttribute(o, "/", "Conventions", "CF-1.8"));
  PetscCall(TextAttribute(o, "/", "title", "IcePIC sea-ice dynamics: grid fields at the output times"));
  PetscCall(TextAttribute(o, "/", "source",
                          "IcePIC " ICEPIC_VERSION_STRING
                          ", the modified particle-in-cell method of Wang, Ji, Shen and Yue (2005)"));
  PetscFunctionReturn(0);
}

/* The record's time appended to the time axis (rank 0 writes the value; the extent is collective). */
static PetscErrorCode WriteTime(Output o, PetscReal t)
{
  hid_t       fid, did, fs, ms;
  hsize_t     n = (hsize_t)o->count + 1, at = (hsize_t)o->count, one = 1;
  PetscMPIInt rank;
  double      v = (double)t;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(o->comm, &rank));
  PetscCall(PetscViewerHDF5GetFileId(o->h5, &fid));
  H5Call(did = H5Dopen2(fid, "time", H5P_DEFAULT), "open the time axis");
  H5Call(H5Dset_extent(did, &n), "extend the time axis");
  H5Call(fs = H5Dget_space(did), "get a dataspace");
  H5Call(ms = H5Screate_simple(1, &one, NULL), "make a dataspace");
  if (rank == 0)
    H5Call(H5Sselect_hyperslab(fs, H5S_SELECT_SET, &at, NULL, &one, NULL), "select a record");
  else {
    H5Call(H5Sselect_none(fs), "select nothing");
    H5Call(H5Sselect_none(ms), "select nothing");
  }
  H5Call(H5Dwrite(did, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, &v), "write a time");
  H5Call(H5Sclose(ms), "close a dataspace");
  H5Call(H5Sclose(fs), "close a dataspace");
  H5Call(H5Dclose(did), "close the time axis");
  PetscFunctionReturn(0);
}

PetscErrorCode OutputOpen(Output o, Grid g)
{
  char           name[PETSC_MAX_PATH_LEN + 8];
  PetscErrorCode ierr;
  PetscMPIInt    rank;
  int            err = 0;

  PetscFunctionBeginUser;
  if (!o->enabled) PetscFunctionReturn(0);
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s.h5", o->prefix));
  PetscCall(PetscSNPrintf(o->h5path, sizeof(o->h5path), "%s.h5.part", o->prefix));
  PetscCallMPI(MPI_Comm_rank(o->comm, &rank));
  if (rank == 0) { /* the earlier run's files: this run's summary already says "running" */
    char xmf[PETSC_MAX_PATH_LEN + 8];
    PetscCall(PetscSNPrintf(xmf, sizeof(xmf), "%s.xmf", o->prefix));
    if (unlink(xmf) && errno != ENOENT) err = errno; /* the index first: none ever lists a file that is gone */
    if (!err && unlink(name) && errno != ENOENT) err = errno;
  }
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, o->comm));
  PetscCall(FilesCheckErrno(o->comm, err, name, "remove the earlier run's output"));
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  errno = 0;
  ierr  = PetscViewerHDF5Open(o->comm, o->h5path, FILE_MODE_WRITE, &o->h5);
  if (!ierr) ierr = PetscViewerHDF5WriteAttribute(o->h5, "/", "nx", PETSC_INT, &g->nx);
  if (!ierr) ierr = PetscViewerHDF5WriteAttribute(o->h5, "/", "ny", PETSC_INT, &g->ny);
  if (!ierr) ierr = PetscViewerHDF5WriteAttribute(o->h5, "/", "dx", PETSC_REAL, &g->dx);
  if (!ierr) ierr = PetscViewerHDF5WriteAttribute(o->h5, "/", "dy", PETSC_REAL, &g->dy);
  if (!ierr) ierr = PetscViewerHDF5WriteAttribute(o->h5, "/", "lx", PETSC_REAL, &g->lx);
  if (!ierr) ierr = PetscViewerHDF5WriteAttribute(o->h5, "/", "ly", PETSC_REAL, &g->ly);
  if (!ierr) ierr = PetscViewerHDF5WriteAttribute(o->h5, "/", "steps", PETSC_INT, &o->count);
  if (!ierr && g->land) { /* a scene without land writes no mask */
    PetscReal *land = NULL;
    ierr            = PetscMalloc1(g->nx * g->ny, &land);
    for (PetscInt c = 0; !ierr && c < g->nx * g->ny; c++) land[c] = g->land[c] ? 1.0 : 0.0;
    if (!ierr) ierr = WriteRank0(o, "/", "land", g->nx * g->ny, g->nx, land, PETSC_TRUE);
    {
      PetscErrorCode freed = PetscFree(land); /* on the failure path too; the error handler pushed above stays */
      if (!ierr) ierr = freed;
    }
  }
  if (!ierr) ierr = PetscViewerDestroy(&o->h5); /* closes the file */
  PetscCall(PetscPopErrorHandler());
  if (ierr) {
    err = errno;
    PetscCall(PetscViewerDestroy(&o->h5));
    PetscCall(HDF5Failed(o, ierr, err, "create")); /* which removes it: no empty or broken file is left */
  }
  o->created = PETSC_TRUE;
  PetscCall(OutputSetStatus(o, "running"));
  if (rank == 0 && rename(o->h5path, name)) err = errno;
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, o->comm)); /* and no rank reopens it before it has its name */
  PetscCall(FilesCheckErrno(o->comm, err, name, "rename the new HDF5 file to"));
  PetscCall(PetscStrncpy(o->h5path, name, sizeof(o->h5path)));
  PetscCall(XDMFCreate(o, g));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputSetStatus(Output o, const char status[])
{
  PetscErrorCode ierr;
  PetscInt       complete;
  hid_t          fid;

  PetscFunctionBeginUser;
  if (!o->created) PetscFunctionReturn(0);
  PetscCall(PetscStrcmp(status, "completed", (PetscBool *)&complete));
  complete = !!complete;
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  errno = 0;
  /* a string attribute keeps the length it was created with: replace it */
  ierr = H5Reopen(o);
  if (!ierr) ierr = PetscViewerHDF5GetFileId(o->h5, &fid);
  if (!ierr && H5Aexists_by_name(fid, "/", "status", H5P_DEFAULT) > 0 && H5Adelete_by_name(fid, "/", "status", H5P_DEFAULT) < 0)
    ierr = PETSC_ERR_LIB;
  if (!ierr) ierr = PetscViewerHDF5WriteAttribute(o->h5, "/", "status", PETSC_STRING, status);
  if (!ierr) ierr = PetscViewerHDF5WriteAttribute(o->h5, "/", "complete", PETSC_INT, &complete);
  if (!ierr) ierr = PetscViewerDestroy(&o->h5);
  PetscCall(PetscPopErrorHandler());
  if (ierr) PetscCall(HDF5Failed(o, ierr, errno, "mark the status of"));
  PetscFunctionReturn(0);
}

/* The XDMF index for ParaView. It is created whole (through a temporary name) with no step, and each step is then
 * appended in place: its record and the closing tags overwrite the old closing tags in one write(), so that the file
 * is valid XML before and after, and the append costs the same at the 10^4th step as at the first (tools/bench-output.py:
 * 0.016 ms, where a whole rewrite costs 51 ms at 10^4 records). The dataset
 * dimensions a record gives are those of the file when the step was written; the datasets only grow. */
static const char XDMF_CLOSE[] = "</Grid>\n</Domain>\n</Xdmf>\n";

static PetscErrorCode XDMFCreate(Output o, Grid g)
{
  char        name[PETSC_MAX_PATH_LEN + 8];
  TextFile    f;
  PetscMPIInt rank;
  int         err = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s.xmf", o->prefix));
  PetscCall(TextFileOpen(o->comm, name, PETSC_TRUE, &f));
  TextFilePrintf(&f, "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n");
  /* one layer of cells, 1 m thick, in a 3D mesh (z, y, x): VTK's XDMF reader (ParaView's) puts a 2D mesh in its y-z
   * plane, this one in the x-y plane with x east */
  TextFilePrintf(&f,
                 "<Topology Name=\"T\" TopologyType=\"3DCoRectMesh\" Dimensions=\"2 %" PetscInt_FMT " %" PetscInt_FMT "\"/>\n",
                 g->ny + 1, g->nx + 1);
  TextFilePrintf(
      &f,
      "<Geometry Name=\"G\" GeometryType=\"ORIGIN_DXDYDZ\">\n<DataItem Dimensions=\"3\" Format=\"XML\">0 0 0</DataItem>\n"
      "<DataItem Dimensions=\"3\" Format=\"XML\">1 %.17g %.17g</DataItem>\n</Geometry>\n",
      (double)g->dy, (double)g->dx);
  TextFilePrintf(&f, "<Grid Name=\"ice\" GridType=\"Collection\" CollectionType=\"Temporal\">\n%s", XDMF_CLOSE);
  PetscCall(TextFileClose(&f));
  PetscCallMPI(MPI_Comm_rank(o->comm, &rank));
  if (rank == 0) {
    errno      = 0;
    o->xmf_fd  = open(name, O_WRONLY);
    o->xmf_end = o->xmf_fd < 0 ? 0 : (long)lseek(o->xmf_fd, 0, SEEK_END) - (long)strlen(XDMF_CLOSE);
    if (o->xmf_fd < 0 || o->xmf_end < 0) err = errno ? errno : EIO;
  }
  PetscCall(FilesCheckErrno(o->comm, err, name, "open"));
  PetscFunctionReturn(0);
}

static PetscErrorCode XDMFAppend(Output o, Grid g, PetscInt k, PetscReal t)
{
  const char *cell[] = {"h", "hi", "N", "M", "uc", "vc"};
  char        name[PETSC_MAX_PATH_LEN + 8], h5name[PETSC_MAX_PATH_LEN + 8], *base, rec[8192];
  size_t      len = 0;
  PetscMPIInt rank;
  int         err = 0;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(o->comm, &rank));
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s.xmf", o->prefix));
  if (rank == 0) {
    PetscCall(PetscSNPrintf(h5name, sizeof(h5name), "%s.h5", o->prefix));
    PetscCall(PetscStrrchr(h5name, '/', &base)); /* the index sits beside the HDF5 file */
    len += snprintf(rec + len, sizeof(rec) - len,
                    "<Grid Name=\"step%" PetscInt_FMT "\"><Time Value=\"%.17g\"/>\n"
                    "<Topology Reference=\"/Xdmf/Domain/Topology[1]\"/><Geometry Reference=\"/Xdmf/Domain/Geometry[1]\"/>\n",
                    k, (double)t);
    for (PetscInt a = 0; a < 7 && len < sizeof(rec); a++) { /* the six cell fields, then (uc, vc) as one vector */
      PetscBool vec = (PetscBool)(a == 6);
      if (vec)
        len += snprintf(rec + len, sizeof(rec) - len,
                        "<Attribute Name=\"velocity\" Center=\"Cell\" AttributeType=\"Vector\"><DataItem ItemType=\"Function\" "
                        "Function=\"JOIN($0, $1)\" Dimensions=\"1 %" PetscInt_FMT " %" PetscInt_FMT " 2\">",
                        g->ny, g->nx);
      else
        len += snprintf(rec + len, sizeof(rec) - len, "<Attribute Name=\"%s\" Center=\"Cell\">", cell[a]);
      for (PetscInt c = 0; c < (vec ? 2 : 1) && len < sizeof(rec); c++)
        len += snprintf(rec + len, sizeof(rec) - len,
                        "<DataItem ItemType=\"HyperSlab\" Dimensions=\"1 %" PetscInt_FMT " %" PetscInt_FMT
                        "\"><DataItem Dimensions=\"3 3\" Format=\"XML\">%" PetscInt_FMT " 0 0 1 1 1 1 %" PetscInt_FMT
                        " %" PetscInt_FMT "</DataItem><DataItem Dimensions=\"%" PetscInt_FMT " %" PetscInt_FMT " %" PetscInt_FMT
                        "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/%s</DataItem></DataItem>",
                        g->ny, g->nx, k, g->ny, g->nx, k + 1, g->ny, g->nx, base, vec ? cell[4 + c] : cell[a]);
      if (len < sizeof(rec)) len += snprintf(rec + len, sizeof(rec) - len, "%s</Attribute>\n", vec ? "</DataItem>" : "");
    }
    if (g->land && len < sizeof(rec)) /* the mask, written once: every step names it */
      len += snprintf(rec + len, sizeof(rec) - len,
                      "<Attribute Name=\"land\" Center=\"Cell\"><DataItem Dimensions=\"1 %" PetscInt_FMT " %" PetscInt_FMT
                      "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/land</DataItem></Attribute>\n",
                      g->ny, g->nx, base);
    if (len < sizeof(rec)) len += snprintf(rec + len, sizeof(rec) - len, "</Grid>\n");
    PetscCheck(len + sizeof(XDMF_CLOSE) < sizeof(rec), PETSC_COMM_SELF, PETSC_ERR_PLIB, "XDMF record of %zu bytes too long", len);
    memcpy(rec + len, XDMF_CLOSE, sizeof(XDMF_CLOSE) - 1);
    errno = 0;
    if (pwrite(o->xmf_fd, rec, len + sizeof(XDMF_CLOSE) - 1, (off_t)o->xmf_end) != (ssize_t)(len + sizeof(XDMF_CLOSE) - 1))
      err = errno ? errno : ENOSPC; /* a short write to a regular file means the disk is full */
    else
      o->xmf_end += (long)len;
  }
  PetscCall(FilesCheckErrno(o->comm, err, name, "append a step to"));
  PetscFunctionReturn(0);
}

/* A particle field as a named parallel Vec over the field's own storage (no copy). */
static PetscErrorCode WriteParticleField(Output o, Particles p, ParticleField field, const char name[])
{
  PetscInt   nloc, bs;
  PetscReal *a;
  Vec        v;

  PetscFunctionBeginUser;
  PetscCall(ParticlesGetLocalSize(p, &nloc));
  PetscCall(ParticlesGetField(p, field, &bs, &a));
  PetscCall(VecCreateMPIWithArray(o->comm, bs, bs * nloc, PETSC_DECIDE, a, &v));
  PetscCall(PetscObjectSetName((PetscObject)v, name));
  PetscCall(VecView(v, o->h5));
  PetscCall(VecDestroy(&v));
  PetscCall(ParticlesRestoreField(p, field, &a));
  PetscFunctionReturn(0);
}

/* A face field's u at the x-faces and v at the y-faces, as the datasets nu and nv of the current step. */
static PetscErrorCode WriteFaceField(Output o, Grid g, Vec F, const char nu[], const char nv[])
{
  const FaceField **f;
  PetscScalar     **a;
  PetscInt          xs, ys, xm, ym;

  PetscFunctionBeginUser;
  PetscCall(DMDAVecGetArrayRead(g->dau, F, &f));
  for (PetscInt c = 0; c < 2; c++) {
    DM  da = c ? o->daV : o->daU;
    Vec v  = c ? o->sv : o->su;
    PetscCall(DMDAGetCorners(da, &xs, &ys, NULL, &xm, &ym, NULL));
    PetscCall(DMDAVecGetArray(da, v, &a));
    for (PetscInt j = ys; j < ys + ym; j++)
      for (PetscInt i = xs; i < xs + xm; i++) a[j][i] = c ? f[j][i].v : f[j][i].u;
    PetscCall(DMDAVecRestoreArray(da, v, &a));
    PetscCall(PetscObjectSetName((PetscObject)v, c ? nv : nu));
    PetscCall(VecView(v, o->h5));
    PetscCall(PetscObjectSetName((PetscObject)v, c ? "V" : "U"));
  }
  PetscCall(DMDAVecRestoreArrayRead(g->dau, F, &f));
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteStep(Output o, Grid g, Particles p, Vec cell, Vec U, PetscReal rho_i, PetscReal t)
{
  const char   *names[] = {"M", "hi", "N"};
  FaceField   **u;
  Vec           lu;
  PetscScalar **su, **sv, **uc, **vc;
  PetscInt      xs, ys, xm, ym;
  char          group[64];

  PetscFunctionBeginUser;

  PetscCall(H5Reopen(o));
  PetscCall(PetscViewerHDF5PushGroup(o->h5, "/"));
  PetscCall(PetscViewerHDF5PushTimestepping(o->h5));
  PetscCall(PetscViewerHDF5SetTimestep(o->h5, o->count));
  for (PetscInt k = 0; k < 3; k++) {
    PetscCall(VecStrideGather(cell, k, o->s, INSERT_VALUES));
    PetscCall(PetscObjectSetName((PetscObject)o->s, names[k]));
    PetscCall(VecView(o->s, o->h5));
  }
  PetscCall(VecStrideGather(cell, 0, o->s, INSERT_VALUES));
  PetscCall(VecScale(o->s, 1.0 / rho_i));
  PetscCall(PetscObjectSetName((PetscObject)o->s, "h"));
  PetscCall(VecView(o->s, o->h5));
  if (o->snow) { /* h_s = V_s / N: the same layout as the cells, so rank-local */
    PetscInt           n;
    PetscScalar       *hs;
    const PetscScalar *vs;
    PetscCall(VecStrideGather(cell, 2, o->s, INSERT_VALUES));
    PetscCall(VecGetLocalSize(o->s, &n));
    PetscCall(VecGetArray(o->s, &hs));
    PetscCall(VecGetArrayRead(o->snow, &vs));
    for (PetscInt k = 0; k < n; k++) hs[k] = hs[k] > 0 ? vs[k] / hs[k] : 0.0;
    PetscCall(VecRestoreArrayRead(o->snow, &vs));
    PetscCall(VecRestoreArray(o->s, &hs));
    PetscCall(PetscObjectSetName((PetscObject)o->s, "hs"));
    PetscCall(VecView(o->s, o->h5));
  }

  /* the face DMDAs share the velocity layout, so the copy is rank-local but for the ghosts the
   * cell-centred velocity needs */
  PetscCall(DMGetLocalVector(g->dau, &lu));
  PetscCall(DMGlobalToLocal(g->dau, U, INSERT_VALUES, lu));
  PetscCall(DMDAVecGetArrayRead(g->dau, lu, &u));
  PetscCall(DMDAGetCorners(o->daU, &xs, &ys, NULL, &xm, &ym, NULL));
  PetscCall(DMDAVecGetArray(o->daU, o->su, &su));
  for (PetscInt j = ys; j < ys + ym; j++)
    for (PetscInt i = xs; i < xs + xm; i++) su[j][i] = u[j][i].u;
  PetscCall(DMDAVecRestoreArray(o->daU, o->su, &su));
  PetscCall(DMDAGetCorners(o->daV, &xs, &ys, NULL, &xm, &ym, NULL));
  PetscCall(DMDAVecGetArray(o->daV, o->sv, &sv));
  for (PetscInt j = ys; j < ys + ym; j++)
    for (PetscInt i = xs; i < xs + xm; i++) sv[j][i] = u[j][i].v;
  PetscCall(DMDAVecRestoreArray(o->daV, o->sv, &sv));
  /* cell-centred velocity for viewing: the mean of the two faces of the cell */
  PetscCall(DMDAGetCorners(o->dascalar, &xs, &ys, NULL, &xm, &ym, NULL));
  PetscCall(DMDAVecGetArray(o->dascalar, o->uc, &uc));
  PetscCall(DMDAVecGetArray(o->dascalar, o->vc, &vc));
  for (PetscInt j = ys; j < ys + ym; j++)
    for (PetscInt i = xs; i < xs + xm; i++) {
      uc[j][i] = 0.5 * (u[j][i].u + u[j][i + 1].u);
      vc[j][i] = 0.5 * (u[j][i].v + u[j + 1][i].v);
    }
  PetscCall(DMDAVecRestoreArray(o->dascalar, o->uc, &uc));
  PetscCall(DMDAVecRestoreArray(o->dascalar, o->vc, &vc));
  PetscCall(DMDAVecRestoreArrayRead(g->dau, lu, &u));
  PetscCall(DMRestoreLocalVector(g->dau, &lu));
  PetscCall(VecView(o->su, o->h5));
  PetscCall(VecView(o->sv, o->h5));
  PetscCall(VecView(o->uc, o->h5));
  PetscCall(VecView(o->vc, o->h5));
  for (PetscInt k = 0; k < 3; k++)
    if (o->forcing[k]) PetscCall(WriteFaceField(o, g, o->forcing[k], CF_FORCING[k][0].name, CF_FORCING[k][1].name));
  PetscCall(PetscViewerHDF5PopTimestepping(o->h5));
  PetscCall(PetscViewerHDF5PopGroup(o->h5));
  /* The coordinates and the CF description come with the first step, after its fields, not at the file's creation:
   * on a nearly full disk the fields' data, which every rank writes, is then what fails first, on every rank. */
  if (o->count == 0) PetscCall(WriteCoordinates(o, g));
  PetscCall(WriteTime(o, t)); /* each record's own time */
  if (o->count == 0) {        /* the datasets exist now: their dimensions and attributes, once */
    for (size_t k = 0; k < sizeof(CF_FIELDS) / sizeof(CF_FIELDS[0]); k++)
      PetscCall(DescribeVariable(o, CF_FIELDS[k].name, &CF_FIELDS[k]));
    if (g->land) PetscCall(DescribeVariable(o, "land", &CF_LAND));
    if (o->snow) PetscCall(DescribeVariable(o, "hs", &CF_SNOW));
    for (PetscInt k = 0; k < 3; k++)
      for (PetscInt c = 0; c < 2 && o->forcing[k]; c++) PetscCall(DescribeVariable(o, CF_FORCING[k][c].name, &CF_FORCING[k][c]));
  }

  if (o->particles) {
    PetscCall(PetscSNPrintf(group, sizeof(group), "/particles/step%04" PetscInt_FMT, o->count));
    PetscCall(PetscViewerHDF5PushGroup(o->h5, group));
    PetscCall(WriteParticleField(o, p, PARTICLE_COOR, "position"));
    PetscCall(WriteParticleField(o, p, PARTICLE_VEL, "velocity"));
    PetscCall(WriteParticleField(o, p, PARTICLE_MASS, "mass"));
    PetscCall(WriteParticleField(o, p, PARTICLE_DENS, "density"));
    PetscCall(WriteParticleField(o, p, PARTICLE_H0, "h0"));
    PetscCall(WriteParticleField(o, p, PARTICLE_HI, "hi"));
    PetscCall(WriteParticleField(o, p, PARTICLE_CONC, "N"));
    if (o->snow) PetscCall(WriteParticleField(o, p, PARTICLE_SNOW, "snow"));
    PetscCall(PetscViewerHDF5WriteAttribute(o->h5, NULL, "time", PETSC_REAL, &t));
    PetscCall(PetscViewerHDF5PopGroup(o->h5));
  }
  PetscFunctionReturn(0);
}

/* Before a step's write: the room it needs, on every rank alike (FilesCheckRoom()): its fields, its particles and a
 * margin for HDF5's chunk indexes and attributes. */
static PetscErrorCode CheckRoom(Output o, Grid g, Particles p)
{
  char     name[PETSC_MAX_PATH_LEN + 8];
  PetscInt np = 0, nforcing = 0;
  double   need;

  PetscFunctionBeginUser;
  if (o->particles) PetscCall(ParticlesGetCounts(p, &np, NULL));
  for (PetscInt k = 0; k < 3; k++) nforcing += o->forcing[k] ? 1 : 0;
  need = 8.0 * ((7 + (o->snow ? 1 : 0)) * g->nx * g->ny + 2.0 * (1 + nforcing) * (g->nx + 1) * (g->ny + 1) + 10.0 * np) +
         64.0 * 1024;
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s.h5", o->prefix));
  PetscCall(FilesCheckRoom(o->comm, name, need, "write a step to", "-output_interval, -output_particles false"));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWrite(Output o, Grid g, Particles p, Vec cell, Vec U, PetscReal rho_i, PetscReal t)
{
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  if (!o->enabled) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(EV_OUTPUT, 0, 0, 0, 0));
  PetscCall(CheckRoom(o, g, p));
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  errno = 0;
  ierr  = WriteStep(o, g, p, cell, U, rho_i, t);
  PetscCall(PetscPopErrorHandler());
  if (ierr) PetscCall(HDF5Failed(o, ierr, errno, "write a step to"));
  PetscCall(PetscLogEventEnd(EV_OUTPUT, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputEndStep(Output o, Grid g, PetscReal t)
{
  PetscErrorCode ierr;
  PetscInt       steps = o->count + 1;

  PetscFunctionBeginUser;
  if (!o->enabled) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(EV_OUTPUT, 0, 0, 0, 0));
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  errno = 0;
  ierr  = H5Reopen(o);
  if (!ierr) ierr = PetscViewerHDF5WriteAttribute(o->h5, "/", "time_last", PETSC_REAL, &t);
  if (!ierr) ierr = PetscViewerHDF5WriteAttribute(o->h5, "/", "steps", PETSC_INT, &steps);
  if (!ierr) ierr = PetscViewerDestroy(&o->h5); /* flushes and closes: whole on disk until the next output */
  PetscCall(PetscPopErrorHandler());
  if (ierr) PetscCall(HDF5Failed(o, ierr, errno, "write a step to"));
  PetscCall(XDMFAppend(o, g, o->count, t));
  o->count = steps;
  PetscCall(PetscLogEventEnd(EV_OUTPUT, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* n values held on rank 0, as rows of bs, into group/name: at the latest output step, or once. */
static PetscErrorCode WriteRank0(Output o, const char group[], const char name[], PetscInt n, PetscInt bs, const PetscReal v[],
                                 PetscBool steady)
{
  Vec          p;
  PetscMPIInt  rank;
  PetscScalar *a;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(o->comm, &rank));
  PetscCall(VecCreate(o->comm, &p));
  PetscCall(VecSetSizes(p, rank ? 0 : n, n));
  PetscCall(VecSetBlockSize(p, bs)); /* the HDF5 dataset is (n / bs, bs) for bs > 1 */
  PetscCall(VecSetType(p, VECMPI));
  PetscCall(PetscObjectSetName((PetscObject)p, name));
  PetscCall(VecGetArray(p, &a));
  if (!rank) PetscCall(PetscArraycpy(a, v, n));
  PetscCall(VecRestoreArray(p, &a));
  PetscCall(H5Reopen(o));
  PetscCall(PetscViewerHDF5PushGroup(o->h5, group));
  if (!steady) {
    PetscCall(PetscViewerHDF5PushTimestepping(o->h5));
    PetscCall(PetscViewerHDF5SetTimestep(o->h5, o->count)); /* the step OutputWrite() began */
  }
  PetscCall(VecView(p, o->h5));
  if (!steady) PetscCall(PetscViewerHDF5PopTimestepping(o->h5));
  PetscCall(PetscViewerHDF5PopGroup(o->h5));
  PetscCall(VecDestroy(&p));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWriteProfile(Output o, const char group[], const char name[], PetscInt n, const PetscReal v[],
                                  PetscBool steady)
{
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  if (!o->enabled) PetscFunctionReturn(0);
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  errno = 0;
  ierr  = WriteRank0(o, group, name, n, 1, v, steady);
  PetscCall(PetscPopErrorHandler());
  if (ierr) PetscCall(HDF5Failed(o, ierr, errno, "write a profile to"));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWriteTable(Output o, const char group[], const char name[], PetscInt nrows, PetscInt ncols,
                                const PetscReal v[])
{
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  if (!o->enabled) PetscFunctionReturn(0);
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  errno = 0;
  ierr  = WriteRank0(o, group, name, nrows * ncols, ncols, v, PETSC_TRUE);
  if (!ierr) ierr = PetscViewerDestroy(&o->h5);
  PetscCall(PetscPopErrorHandler());
  if (ierr) PetscCall(HDF5Failed(o, ierr, errno, "write a table to"));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputDestroy(Output *output)
{
  Output o = *output;

  PetscFunctionBeginUser;
  if (!o) PetscFunctionReturn(0);
  PetscCall(PetscViewerDestroy(&o->h5));
  if (o->xmf_fd >= 0) close(o->xmf_fd);
  PetscCall(VecDestroy(&o->s));
  PetscCall(VecDestroy(&o->su));
  PetscCall(VecDestroy(&o->sv));
  PetscCall(VecDestroy(&o->uc));
  PetscCall(VecDestroy(&o->vc));
  PetscCall(DMDestroy(&o->dascalar));
  PetscCall(DMDestroy(&o->daU));
  PetscCall(DMDestroy(&o->daV));
  PetscCall(PetscFree(o));
  *output = NULL;
  PetscFunctionReturn(0);
}

PetscErrorCode OutputGetPrefix(Output out, const char **prefix)
{
  PetscFunctionBeginUser;
  *prefix = out->prefix;
  PetscFunctionReturn(0);
}

PetscErrorCode OutputGetInterval(Output out, PetscReal *interval)
{
  PetscFunctionBeginUser;
  *interval = out->interval;
  PetscFunctionReturn(0);
}

PetscErrorCode OutputGetCount(Output out, PetscInt *count)
{
  PetscFunctionBeginUser;
  *count = out->count;
  PetscFunctionReturn(0);
}

PetscErrorCode OutputView(Output out)
{
  PetscFunctionBeginUser;
  if (out->enabled)
    PetscCall(PetscPrintf(out->comm, "  output: %s.h5, %s.xmf, %s.json\n", out->prefix, out->prefix, out->prefix));
  else
    PetscCall(PetscPrintf(out->comm, "  output: %s.json\n", out->prefix));
  PetscFunctionReturn(0);
}
