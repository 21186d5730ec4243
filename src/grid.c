#if !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* getline, strtok_r */
#endif
#include "grid_impl.h"
#include "options.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const BoundaryTypes[]  = {"closed", "open", "BoundaryType", "BOUNDARY_", NULL};
const char *const GridPartitions[] = {"auto", "x", "y", "GridPartition", "PARTITION_", NULL};

PetscErrorCode GridCreate(MPI_Comm comm, Grid *grid)
{
  GridBody g;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&g));
  PetscCall(PetscNew(&g->settings));
  g->comm = comm;
  g->nx   = 50;
  g->ny   = 50;
  g->lx   = 20000.0;
  g->ly   = 20000.0;
  *grid   = g;
  PetscFunctionReturn(0);
}

/* The files of cell values (masks, depths, ice) are rows of numbers separated by blanks or commas, north row first;
 * '#' starts a comment line. Lines may be of any length (getline). Every token must be a whole number: "0.9", "1e"
 * or "5junk" is an error, never a value read in part. */
static PetscBool IsBlankOrComment(const char *line)
{
  const char *c = line;
  while (*c == ' ' || *c == '\t' || *c == '\r' || *c == '\n') c++;
  return (PetscBool)(*c == 0 || *c == '#');
}

/* Rank 0 reads the mask and broadcasts it, with its verdict, so every rank fails together. */
static PetscErrorCode ReadMask(GridBody g)
{
  PetscMPIInt rank;
  PetscInt    status[4] = {0, 0, 0, 0}; /* error code, rows found, values in the bad row (or its column), bad row */
  char       *buf, bad[64] = "";

  PetscFunctionBeginUser;
  PetscCall(OptionsCheckFileReadable(g->comm, "grid_mask_file", g->settings->mask_file));
  PetscCallMPI(MPI_Comm_rank(g->comm, &rank));
  PetscCall(PetscCalloc1(g->nx * g->ny, &g->settings->land));
  g->land = g->settings->land;
  PetscCall(PetscMalloc1(g->nx * g->ny, &buf));
  if (rank == 0) {
    FILE  *fp   = fopen(g->settings->mask_file, "r");
    char  *line = NULL;
    size_t cap  = 0;
    while (fp && getline(&line, &cap, fp) > 0) {
      char    *save = NULL, *t;
      PetscInt n    = 0;
      if (IsBlankOrComment(line)) continue;
      for (t = strtok_r(line, " \t\r\n,", &save); t; t = strtok_r(NULL, " \t\r\n,", &save), n++) {
        if (strcmp(t, "0") && strcmp(t, "1")) {
          if (!status[0]) status[0] = 3, status[2] = n + 1, status[3] = status[1] + 1, snprintf(bad, sizeof(bad), "%s", t);
          continue;
        }
        if (n < g->nx && status[1] < g->ny) buf[(g->ny - 1 - status[1]) * g->nx + n] = (char)(t[0] == '1');
      }
      if (n != g->nx && !status[0]) status[0] = 1, status[2] = n, status[3] = status[1] + 1;
      status[1]++;
    }
    free(line);
    if (fp) fclose(fp);
    if (!status[0] && status[1] != g->ny) status[0] = 2;
  }
  PetscCallMPI(MPI_Bcast(status, 4, MPIU_INT, 0, g->comm));
  PetscCallMPI(MPI_Bcast(bad, sizeof(bad), MPI_CHAR, 0, g->comm));
  PetscCheck(status[0] != 1, g->comm, PETSC_ERR_FILE_UNEXPECTED,
             "Option -grid_mask_file %s: row %" PetscInt_FMT " has %" PetscInt_FMT " values, but -grid_nx is %" PetscInt_FMT,
             g->settings->mask_file, status[3], status[2], g->nx);
  PetscCheck(status[0] != 2, g->comm, PETSC_ERR_FILE_UNEXPECTED,
             "Option -grid_mask_file %s: %" PetscInt_FMT " rows, but -grid_ny is %" PetscInt_FMT, g->settings->mask_file,
             status[1], g->ny);
  PetscCheck(status[0] != 3, g->comm, PETSC_ERR_FILE_UNEXPECTED,
             "Option -grid_mask_file %s: row %" PetscInt_FMT ", column %" PetscInt_FMT
             ": '%s'; values must be 0 (sea) or 1 (land)",
             g->settings->mask_file, status[3], status[2], bad);
  PetscCallMPI(MPI_Bcast(buf, (PetscMPIInt)(g->nx * g->ny), MPI_CHAR, 0, g->comm));
  for (PetscInt k = 0; k < g->nx * g->ny; k++) g->settings->land[k] = (PetscBool)buf[k];
  PetscCall(PetscFree(buf));
  PetscFunctionReturn(0);
}

PetscErrorCode GridReadCellValues(Grid g, const char *option, const char *path, PetscInt nblocks, PetscReal lo, PetscReal hi,
                                  PetscReal *vals)
{
  PetscMPIInt    rank;
  PetscInt       status[4] = {0, 0, 0, 0}; /* error code, rows found, values in the bad row (or its column), bad row */
  PetscReal      badv      = 0;
  char           bad[64]   = "";
  const PetscInt nrows     = nblocks * g->ny;

  PetscFunctionBeginUser;
  PetscCall(OptionsCheckFileReadable(g->comm, option, path));
  PetscCallMPI(MPI_Comm_rank(g->comm, &rank));
  if (rank == 0) {
    FILE  *fp   = fopen(path, "r");
    char  *line = NULL;
    size_t cap  = 0;
    while (fp && getline(&line, &cap, fp) > 0) {
      char    *save = NULL, *t, *end;
      PetscInt n = 0, b = status[1] / g->ny, r = status[1] % g->ny;
      if (IsBlankOrComment(line)) continue;
      for (t = strtok_r(line, " \t\r\n,", &save); t; t = strtok_r(NULL, " \t\r\n,", &save), n++) {
        double v = strtod(t, &end);
        if (end == t || *end) { /* not a number, or one followed by anything */
          if (!status[0]) status[0] = 4, status[2] = n + 1, status[3] = status[1] + 1, snprintf(bad, sizeof(bad), "%s", t);
          continue;
        }
        if (n < g->nx && status[1] < nrows) vals[(b * g->ny + g->ny - 1 - r) * g->nx + n] = v;
        if (!(v >= lo && v <= hi) && !status[0]) status[0] = 3, badv = v; /* NaN fails too */
      }
      if (n != g->nx && !status[0]) status[0] = 1, status[2] = n, status[3] = status[1] + 1;
      status[1]++; /* every row is counted, so that a file with too many says how many */
    }
    free(line);
    if (fp) fclose(fp);
    if (!status[0] && status[1] != nrows) status[0] = 2;
  }
  PetscCallMPI(MPI_Bcast(status, 4, MPIU_INT, 0, g->comm));
  PetscCallMPI(MPI_Bcast(&badv, 1, MPIU_REAL, 0, g->comm));
  PetscCallMPI(MPI_Bcast(bad, sizeof(bad), MPI_CHAR, 0, g->comm));
  PetscCheck(status[0] != 1, g->comm, PETSC_ERR_FILE_UNEXPECTED,
             "Option -%s %s: row %" PetscInt_FMT " has %" PetscInt_FMT " values, but -grid_nx is %" PetscInt_FMT, option, path,
             status[3], status[2], g->nx);
  PetscCheck(status[0] != 2, g->comm, PETSC_ERR_FILE_UNEXPECTED,
             "Option -%s %s: %" PetscInt_FMT " rows of values, but it needs %" PetscInt_FMT " (%" PetscInt_FMT
             " blocks of -grid_ny %" PetscInt_FMT ")",
             option, path, status[1], nrows, nblocks, g->ny);
  PetscCheck(status[0] != 3, g->comm, PETSC_ERR_FILE_UNEXPECTED, "Option -%s %s: value %g is outside [%g, %g]", option, path,
             (double)badv, (double)lo, (double)hi);
  PetscCheck(status[0] != 4, g->comm, PETSC_ERR_FILE_UNEXPECTED,
             "Option -%s %s: row %" PetscInt_FMT ", column %" PetscInt_FMT ": '%s' is not a number", option, path, status[3],
             status[2], bad);
  PetscCallMPI(MPI_Bcast(vals, (PetscMPIInt)(nrows * g->nx), MPIU_REAL, 0, g->comm));
  PetscFunctionReturn(0);
}

PetscErrorCode GridSetFromOptions(Grid grid)
{
  GridBody                g = (GridBody)grid;
  struct _n_GridSettings *s = g->settings;

  PetscFunctionBeginUser;
  PetscOptionsBegin(g->comm, "grid_", "Grid: uniform Arakawa C-grid over [0, lx] x [0, ly]", NULL);
  PetscCall(PetscOptionsInt("-nx", "Number of cells in x (cells), in [1, 1e6]", NULL, g->nx, &g->nx, NULL));
  PetscCall(PetscOptionsInt("-ny", "Number of cells in y (cells), in [1, 1e6]", NULL, g->ny, &g->ny, NULL));
  {
    PetscInt  n = 0;
    PetscBool set, setx, sety;
    PetscCall(PetscOptionsInt("-n", "Cells a side of a square grid (cells), in [1, 1e6]: sets -grid_nx and -grid_ny", NULL, n, &n,
                              &set));
    if (set) {
      PetscCall(PetscOptionsHasName(NULL, NULL, "-grid_nx", &setx));
      PetscCall(PetscOptionsHasName(NULL, NULL, "-grid_ny", &sety));
      PetscCheck(!setx && !sety, g->comm, PETSC_ERR_ARG_INCOMP,
                 "Options -grid_n and -grid_nx/-grid_ny are incompatible: -grid_n sets both cell counts");
      PetscCall(OptionsCheckInt(g->comm, "grid_n", n, 1, 1000000));
      g->nx = g->ny = n;
    }
  }
  PetscCall(PetscOptionsReal("-lx", "Domain length in x (m), in (0, 1e8]", NULL, g->lx, &g->lx, NULL));
  PetscCall(PetscOptionsReal("-ly", "Domain length in y (m), in (0, 1e8]", NULL, g->ly, &g->ly, NULL));
  {
    PetscReal box[4] = {0, 0, 0, 0};
    PetscInt  nb     = 4;
    PetscBool set, setx, sety, setd;
    PetscReal deg = 0;
    PetscCall(PetscOptionsRealArray(
        "-lonlat_box",
        "Geographic grid: lon_w,lon_e,lat_s,lat_n of the cell edges (degrees), in a local "
        "equirectangular projection about the middle latitude; sets -grid_lx and -grid_ly; default: none, a "
        "Cartesian grid",
        NULL, box, &nb, &set));
    PetscCall(PetscOptionsReal("-deg", "Cell size of a geographic grid (degrees), in (0, 10]; sets -grid_nx and -grid_ny", NULL,
                               deg, &deg, &setd));
    if (set) {
      PetscCheck(nb == 4, g->comm, PETSC_ERR_ARG_SIZ,
                 "Option -grid_lonlat_box needs 4 values lon_w,lon_e,lat_s,lat_n (degrees), got %" PetscInt_FMT, nb);
      for (PetscInt k = 0; k < 4; k++)
        PetscCheck(!PetscIsInfOrNanReal(box[k]), g->comm, PETSC_ERR_ARG_OUTOFRANGE,
                   "Option -grid_lonlat_box: value %g is not a finite number", (double)box[k]);
      PetscCheck(box[0] >= -180 && box[1] <= 360 && box[0] < box[1], g->comm, PETSC_ERR_ARG_OUTOFRANGE,
                 "Option -grid_lonlat_box: longitudes %g, %g must satisfy -180 <= lon_w < lon_e <= 360 (degrees)", (double)box[0],
                 (double)box[1]);
      PetscCheck(box[2] >= -85 && box[3] <= 85 && box[2] < box[3], g->comm, PETSC_ERR_ARG_OUTOFRANGE,
                 "Option -grid_lonlat_box: latitudes %g, %g must satisfy -85 <= lat_s < lat_n <= 85 (degrees)", (double)box[2],
                 (double)box[3]);
      PetscCall(PetscOptionsHasName(NULL, NULL, "-grid_lx", &setx));
      PetscCall(PetscOptionsHasName(NULL, NULL, "-grid_ly", &sety));
      PetscCheck(!setx && !sety, g->comm, PETSC_ERR_ARG_INCOMP,
                 "Options -grid_lonlat_box and -grid_lx/-grid_ly are incompatible: a geographic grid sets its own lengths");
      g->geographic = PETSC_TRUE;
      g->lon_w = box[0], g->lon_e = box[1], g->lat_s = box[2], g->lat_n = box[3];
      g->phi0 = 0.5 * (box[2] + box[3]);
      GridLonLatToXY(g, g->lon_e, g->lat_n, &g->lx, &g->ly);
      if (setd) {
        PetscBool setnx, setny;
        PetscCall(PetscOptionsHasName(NULL, NULL, "-grid_nx", &setnx));
        PetscCall(PetscOptionsHasName(NULL, NULL, "-grid_ny", &setny));
        PetscCheck(!setnx && !setny, g->comm, PETSC_ERR_ARG_INCOMP,
                   "Options -grid_deg and -grid_nx/-grid_ny are incompatible: -grid_deg sets the cell counts");
        PetscCall(OptionsCheckReal(g->comm, "grid_deg", "degrees", deg, 0.0, 10.0, RANGE_LO_OPEN));
        g->nx = (PetscInt)PetscFloorReal((box[1] - box[0]) / deg + 0.5);
        g->ny = (PetscInt)PetscFloorReal((box[3] - box[2]) / deg + 0.5);
        PetscCheck(PetscAbsReal(g->nx * deg - (box[1] - box[0])) < 1e-6 * deg &&
                       PetscAbsReal(g->ny * deg - (box[3] - box[2])) < 1e-6 * deg,
                   g->comm, PETSC_ERR_ARG_INCOMP, "Option -grid_deg %g does not divide the -grid_lonlat_box %g x %g degrees",
                   (double)deg, (double)(box[1] - box[0]), (double)(box[3] - box[2]));
      }
    } else
      PetscCheck(!setd, g->comm, PETSC_ERR_ARG_INCOMP, "Option -grid_deg needs -grid_lonlat_box");
  }
  PetscCall(PetscOptionsString(
      "-mask_file", "Land mask (path): '#' comment lines, then ny rows of nx values 0 (sea) or 1 (land), north row first", NULL,
      s->mask_file, s->mask_file, sizeof(s->mask_file), NULL));
  PetscCall(PetscOptionsInt("-land_rim",
                            "Land on the outer rows and columns of cells (cells), in [0, min(nx, ny)/2); with a mask file, "
                            "land where either says so (CICE's box tests: 2)",
                            NULL, s->land_rim, &s->land_rim, NULL));
  {
    const char *name[4] = {"-west", "-east", "-south", "-north"};
    for (PetscInt k = 0; k < 4; k++)
      PetscCall(OptionsEnum(name[k], "Boundary on this side: closed (a wall) or open (ice may leave; it is counted)", NULL,
                            BoundaryTypes, (PetscEnum)g->side[k], (PetscEnum *)&g->side[k], NULL));
  }
  PetscCall(OptionsEnum("-partition",
                        "How the ranks share the cells: auto (PETSc's near-square layout), x (all ranks along x, each "
                        "owning a band of columns) or y (bands of rows)",
                        NULL, GridPartitions, (PetscEnum)s->partition, (PetscEnum *)&s->partition, NULL));
  PetscOptionsEnd();
  PetscCall(OptionsCheckInt(g->comm, "grid_nx", g->nx, 1, 1000000));
  PetscCall(OptionsCheckInt(g->comm, "grid_ny", g->ny, 1, 1000000));
  PetscCall(OptionsCheckReal(g->comm, "grid_lx", "m", g->lx, 0.0, 1e8, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(g->comm, "grid_ly", "m", g->ly, 0.0, 1e8, RANGE_LO_OPEN));
  if (s->mask_file[0]) PetscCall(ReadMask(g));
  PetscCall(OptionsCheckInt(g->comm, "grid_land_rim", s->land_rim, 0, (PetscMin(g->nx, g->ny) - 1) / 2));
  if (s->land_rim > 0) {
    if (!s->land) PetscCall(PetscCalloc1(g->nx * g->ny, &s->land));
    g->land = s->land;
    for (PetscInt j = 0; j < g->ny; j++)
      for (PetscInt i = 0; i < g->nx; i++)
        if (PetscMin(PetscMin(i, j), PetscMin(g->nx - 1 - i, g->ny - 1 - j)) < s->land_rim) s->land[j * g->nx + i] = PETSC_TRUE;
  }
  g->any_open = (PetscBool)(g->side[0] || g->side[1] || g->side[2] || g->side[3]);
  g->dx       = g->lx / g->nx;
  g->dy       = g->ly / g->ny;
  g->rdx      = 1.0 / g->dx;
  g->rdy      = 1.0 / g->dy;
  PetscFunctionReturn(0);
}

/* A node DMDA with the cell DMDA's layout: the last rank in each direction owns the extra node. */
PetscErrorCode GridCreateNodeDA(Grid g, PetscInt dof, PetscInt width, DM *da)
{
  const PetscInt *lx, *ly;
  PetscInt       *nlx, *nly;

  PetscFunctionBeginUser;
  PetscCall(DMDAGetOwnershipRanges(g->dac, &lx, &ly, NULL));
  PetscCall(PetscMalloc2(g->px, &nlx, g->py, &nly));
  for (PetscMPIInt p = 0; p < g->px; p++) nlx[p] = lx[p] + (p == g->px - 1);
  for (PetscMPIInt p = 0; p < g->py; p++) nly[p] = ly[p] + (p == g->py - 1);
  PetscCall(DMDACreate2d(g->comm, DM_BOUNDARY_GHOSTED, DM_BOUNDARY_GHOSTED, DMDA_STENCIL_BOX, g->nx + 1, g->ny + 1, g->px, g->py,
                         dof, width, nlx, nly, da));
  PetscCall(DMSetUp(*da));
  PetscCall(DMDASetUniformCoordinates(*da, 0.0, g->lx, 0.0, g->ly, 0.0, 0.0));
  PetscCall(PetscFree2(nlx, nly));
  PetscFunctionReturn(0);
}

/* The fewest cells a rank will own across a split direction, for the layout GridSetUp() makes: the -grid_partition
 * band, or PETSc's near-square process grid (DMSetUp_DA_2D's choice and its even split); PETSC_MAX_INT on one rank. */
PetscErrorCode GridThinnestPatch(Grid g, PetscInt *thinnest)
{
  PetscMPIInt size;
  PetscInt    m, n, M = g->nx, N = g->ny;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(g->comm, &size));
  n = size;
  if (g->settings->partition == PARTITION_X)
    m = size, n = 1;
  else if (g->settings->partition == PARTITION_Y)
    m = 1, n = size;
  else {
    m = (PetscInt)(0.5 + PetscSqrtReal((PetscReal)M * (PetscReal)size / (PetscReal)N));
    if (!m) m = 1;
    while (m > 0) {
      n = size / m;
      if (m * n == size) break;
      m--;
    }
    if (M > N && m < n) {
      PetscInt t = m;
      m = n, n = t;
    }
  }
  *thinnest = PETSC_MAX_INT;
  if (m > 1) *thinnest = M / m;
  if (n > 1) *thinnest = PetscMin(*thinnest, N / n);
  PetscFunctionReturn(0);
}

PetscErrorCode GridSetUp(Grid grid, PetscInt kernel_width)
{
  GridBody                g = (GridBody)grid;
  struct _n_GridSettings *s = g->settings;
  PetscInt                m, n, width;
  const PetscInt         *lx, *ly;

  PetscFunctionBeginUser;
  /* The momentum residual reaches two cells out (viscosities of the neighbouring cells), the
   * kernel reaches kernel_width cells. Walls are GHOSTED: the kernel folds its tails back itself. */
  width = PetscMax(2, kernel_width);
  {
    PetscMPIInt size;
    PetscInt    m0 = PETSC_DECIDE, n0 = PETSC_DECIDE;
    PetscCallMPI(MPI_Comm_size(g->comm, &size));
    if (s->partition == PARTITION_X) m0 = size, n0 = 1;
    if (s->partition == PARTITION_Y) m0 = 1, n0 = size;
    if (s->partition != PARTITION_AUTO) { /* every rank of the band needs a stencil width of cells */
      const char *d = GridPartitions[s->partition];
      PetscInt    n = s->partition == PARTITION_X ? g->nx : g->ny;
      PetscCheck(n >= size * width, g->comm, PETSC_ERR_ARG_OUTOFRANGE,
                 "Option -grid_partition %s: %d ranks along %s need at least %" PetscInt_FMT
                 " cells (the stencil width %" PetscInt_FMT " each), -grid_n%s is %" PetscInt_FMT,
                 d, size, d, size * width, width, d, n);
    }
    PetscCall(DMDACreate2d(g->comm, DM_BOUNDARY_GHOSTED, DM_BOUNDARY_GHOSTED, DMDA_STENCIL_BOX, g->nx, g->ny, m0, n0, CELL_DOF,
                           width, NULL, NULL, &g->dac));
  }
  PetscCall(DMSetUp(g->dac));
  PetscCall(DMDASetFieldName(g->dac, 0, "M"));
  PetscCall(DMDASetFieldName(g->dac, 1, "hi"));
  PetscCall(DMDASetFieldName(g->dac, 2, "N"));
  PetscCall(DMDASetFieldName(g->dac, 3, "P"));
  PetscCall(DMDASetUniformCoordinates(g->dac, 0.5 * g->dx, g->lx - 0.5 * g->dx, 0.5 * g->dy, g->ly - 0.5 * g->dy, 0.0, 0.0));
  PetscCall(DMDAGetInfo(g->dac, NULL, NULL, NULL, NULL, &m, &n, NULL, NULL, NULL, NULL, NULL, NULL, NULL));
  g->px = (PetscMPIInt)m;
  g->py = (PetscMPIInt)n;
  /* A rank that owns fewer cells than the kernel reaches would need ghosts from beyond its neighbour. */
  PetscCall(DMDAGetOwnershipRanges(g->dac, &lx, &ly, NULL));
  for (PetscInt p = 0; p < m; p++)
    PetscCheck(lx[p] >= width || m == 1, g->comm, PETSC_ERR_ARG_OUTOFRANGE,
               "Process column %" PetscInt_FMT " owns %" PetscInt_FMT " cell columns, fewer than the stencil width %" PetscInt_FMT
               ": use fewer ranks or a larger -grid_nx",
               p, lx[p], width);
  for (PetscInt p = 0; p < n; p++)
    PetscCheck(ly[p] >= width || n == 1, g->comm, PETSC_ERR_ARG_OUTOFRANGE,
               "Process row %" PetscInt_FMT " owns %" PetscInt_FMT " cell rows, fewer than the stencil width %" PetscInt_FMT
               ": use fewer ranks or a larger -grid_ny",
               p, ly[p], width);
  PetscCall(PetscMalloc2(g->nx, &s->colx, g->ny, &s->rowy));
  g->colx = s->colx;
  g->rowy = s->rowy;
  for (PetscInt p = 0, i = 0; p < m; p++)
    for (PetscInt k = 0; k < lx[p]; k++) s->colx[i++] = (PetscMPIInt)p;
  for (PetscInt p = 0, j = 0; p < n; p++)
    for (PetscInt k = 0; k < ly[p]; k++) s->rowy[j++] = (PetscMPIInt)p;
  PetscCall(GridCreateNodeDA(g, 2, 2, &g->dau));
  PetscCall(GridCreateNodeDA(g, 2, kernel_width + 1, &g->dak));
  for (PetscInt k = 0; k < 2; k++) {
    PetscCall(DMDASetFieldName(k ? g->dak : g->dau, 0, "U"));
    PetscCall(DMDASetFieldName(k ? g->dak : g->dau, 1, "V"));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode GridDestroy(Grid *grid)
{
  GridBody g = (GridBody)*grid;

  PetscFunctionBeginUser;
  if (!g) PetscFunctionReturn(0);
  PetscCall(DMDestroy(&g->dac));
  PetscCall(DMDestroy(&g->dau));
  PetscCall(DMDestroy(&g->dak));
  PetscCall(PetscFree2(g->settings->colx, g->settings->rowy));
  PetscCall(PetscFree(g->settings->land));
  PetscCall(PetscFree(g->settings));
  PetscCall(PetscFree(g));
  *grid = NULL;
  PetscFunctionReturn(0);
}

PetscErrorCode GridFaceSpeed2MaxLocal(Grid g, const FaceField **x, PetscReal *smax2)
{
  const PetscInt nx = g->nx, ny = g->ny;
  DMDALocalInfo  info;
  PetscReal      s2 = 0;

  PetscFunctionBeginUser;
  PetscCall(DMDAGetLocalInfo(g->dau, &info));
  for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
    for (PetscInt i = info.xs; i < info.xs + info.xm; i++) {
      if (j < ny) {
        PetscReal u = x[j][i].u, v = 0;
        if (i > 0 && i < nx) v = 0.25 * (x[j][i - 1].v + x[j][i].v + x[j + 1][i - 1].v + x[j + 1][i].v);
        s2 = PetscMax(s2, u * u + v * v);
      }
      if (i < nx) {
        PetscReal v = x[j][i].v, u = 0;
        if (j > 0 && j < ny) u = 0.25 * (x[j - 1][i].u + x[j - 1][i + 1].u + x[j][i].u + x[j][i + 1].u);
        s2 = PetscMax(s2, u * u + v * v);
      }
    }
  *smax2 = s2;
  PetscFunctionReturn(0);
}

PetscErrorCode GridFaceSpeedMax(Grid g, Vec U, PetscReal *smax)
{
  const FaceField **x;
  Vec               lu;
  PetscReal         s2;

  PetscFunctionBeginUser;
  PetscCall(DMGetLocalVector(g->dau, &lu));
  PetscCall(DMGlobalToLocal(g->dau, U, INSERT_VALUES, lu));
  PetscCall(DMDAVecGetArrayRead(g->dau, lu, &x));
  PetscCall(GridFaceSpeed2MaxLocal(g, x, &s2));
  PetscCall(DMDAVecRestoreArrayRead(g->dau, lu, &x));
  PetscCall(DMRestoreLocalVector(g->dau, &lu));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &s2, 1, MPIU_REAL, MPIU_MAX, g->comm));
  *smax = PetscSqrtReal(s2);
  PetscFunctionReturn(0);
}
