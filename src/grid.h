/* The Eulerian staggered grid (Arakawa C-grid, Fig. 2 of the paper).
 *
 * Three DMDAs share one process layout, so a rank's cells, faces and particles cover one patch:
 *   dac  cells, nx x ny, CellField dof: scalars at cell centres ((i+1/2) dx, (j+1/2) dy);
 *   dau  velocity nodes, (nx+1) x (ny+1), dof 2: node (i,j) holds U at the x-face (i dx, (j+1/2) dy)
 *        and V at the y-face ((i+1/2) dx, j dy); U of the top row and V of the right column are
 *        unused slots (identity rows in the solve). Stencil width 2: the momentum unknowns.
 *   dak  the same nodes with the kernel's stencil width, for gathering face velocities (G2P). */
#ifndef ICEPIC_GRID_H
#define ICEPIC_GRID_H

#include <petsc.h>

typedef struct {
  PetscScalar M;  /* ice mass per area, sum_k m_k W (kg/m^2) */
  PetscScalar hi; /* ice (floe) thickness, Eq. 8 (m) */
  PetscScalar N;  /* concentration, Eq. 9 */
  PetscScalar P;  /* ice pressure, Eq. 5 (N/m^2) */
} CellField;
#define CELL_DOF 4

typedef struct {
  PetscScalar u, v;
} FaceField;

typedef enum { SIDE_WEST, SIDE_EAST, SIDE_SOUTH, SIDE_NORTH } GridSide;
typedef enum { BOUNDARY_CLOSED, BOUNDARY_OPEN } BoundaryType;
PETSC_INTERN const char *const BoundaryTypes[];
typedef enum { PARTITION_AUTO, PARTITION_X, PARTITION_Y } GridPartition;
PETSC_INTERN const char *const GridPartitions[];

/* The grid's geometry and layout, which every module's stencils read in their inner loops: public, like PETSc's
 * DMDALocalInfo, and read-only, since the handle points to a const body. Only grid.c writes it (its life cycle), and
 * what the options set up beside it (the mask file, the land rim, the partition) is private (grid_impl.h). */
typedef const struct _n_Grid *Grid;
struct _n_Grid {
  MPI_Comm     comm;
  PetscInt     nx, ny;
  PetscReal    lx, ly, dx, dy;
  PetscReal    rdx, rdy; /* 1/dx, 1/dy: the stencils multiply by them, as a division costs a dozen multiplications */
  BoundaryType side[4];  /* west, east, south, north: closed walls or open boundaries */
  PetscBool    any_open;
  /* -grid_lonlat_box: a geographic grid in a local equirectangular projection about the middle
   * latitude phi0, x = R cos(phi0) (lon - lon_w), y = R (lat - lat_s) (angles in radians) */
  PetscBool               geographic;
  PetscReal               lon_w, lon_e, lat_s, lat_n; /* degrees, cell edges */
  PetscReal               phi0;                       /* degrees */
  const PetscBool        *land; /* nx*ny flags (-grid_mask_file, -grid_land_rim), the same on every rank; NULL
                                                without land */
  DM                      dac, dau, dak;
  PetscMPIInt             px, py;      /* process grid */
  const PetscMPIInt      *colx, *rowy; /* owning process column of each cell column, row of each cell row */
  struct _n_GridSettings *settings;    /* grid_impl.h */
};

PETSC_INTERN PetscErrorCode GridCreate(MPI_Comm, Grid *);
PETSC_INTERN PetscErrorCode GridSetFromOptions(Grid);
PETSC_INTERN PetscErrorCode GridSetUp(Grid, PetscInt kernel_width);
/* The fewest cells a rank will own across a direction its ranks split, for GridSetUp()'s layout (PETSC_MAX_INT on one
 * rank): the stencil may reach no further. */
PETSC_INTERN PetscErrorCode GridThinnestPatch(Grid, PetscInt *thinnest);
PETSC_INTERN PetscErrorCode GridDestroy(Grid *);
/* A DMDA on the (nx+1) x (ny+1) nodes with the cell DMDA's layout (the last rank in each direction
 * owns the extra node), so node (i, j) and cell (i, j) live on the same rank. */
PETSC_INTERN PetscErrorCode GridCreateNodeDA(Grid, PetscInt dof, PetscInt width, DM *);
/* Collective: the largest speed at a face of U (a global vector of dau), each component with the other averaged from
 * the four faces about it; wall faces and unused slots hold zero. */
PETSC_INTERN PetscErrorCode GridFaceSpeedMax(Grid, Vec U, PetscReal *smax);
/* Not collective: the largest squared face speed over this rank's faces, from the ghosted local array of U. */
PETSC_INTERN PetscErrorCode GridFaceSpeed2MaxLocal(Grid, const FaceField **, PetscReal *smax2);
/* Reads nblocks fields of ny rows of nx values (north row first, '#' comment lines) into
 * vals[(b ny + j) nx + i] (j from the south), on rank 0, and broadcasts them; any value outside
 * [lo, hi], a NaN, or a wrong count is an error that names the option. */
PETSC_INTERN PetscErrorCode GridReadCellValues(Grid, const char *option, const char *path, PetscInt nblocks, PetscReal lo,
                                               PetscReal hi, PetscReal *vals);

#define GRID_EARTH_RADIUS 6371000.0 /* m, the mean radius */
#define GRID_EARTH_OMEGA 7.2921e-5  /* rad/s, the rotation rate */

/* The position (m) of a point given in degrees, on a geographic grid. */
static inline void GridLonLatToXY(Grid g, PetscReal lon, PetscReal lat, PetscReal *x, PetscReal *y)
{
  *x = GRID_EARTH_RADIUS * PetscCosReal(g->phi0 * PETSC_PI / 180.0) * (lon - g->lon_w) * PETSC_PI / 180.0;
  *y = GRID_EARTH_RADIUS * (lat - g->lat_s) * PETSC_PI / 180.0;
}

/* The cell (i, j) that contains the point (x, y) (m); a point on the domain's east or north edge, or past an edge by
 * rounding, belongs to the cell inside. */
static inline void GridCellOf(Grid g, PetscReal x, PetscReal y, PetscInt *i, PetscInt *j)
{
  *i = PetscMin(PetscMax((PetscInt)(x / g->dx), 0), g->nx - 1);
  *j = PetscMin(PetscMax((PetscInt)(y / g->dy), 0), g->ny - 1);
}

/* The rank that owns the cell containing (x, y); the point must lie inside the domain. */
static inline PetscMPIInt GridOwnerRank(Grid g, PetscReal x, PetscReal y)
{
  PetscInt i, j;
  GridCellOf(g, x, y, &i, &j);
  return g->colx[i] + g->px * g->rowy[j];
}

/* Whether cell (i, j) is land; false without a mask and outside the domain. */
static inline PetscBool GridLand(Grid g, PetscInt i, PetscInt j)
{
  return (PetscBool)(g->land && i >= 0 && i < g->nx && j >= 0 && j < g->ny && g->land[j * g->nx + i]);
}

/* A face inside the domain with land on either side carries no normal flow. */
static inline PetscBool GridUFaceLand(Grid g, PetscInt i, PetscInt j)
{
  return (PetscBool)(g->land && j < g->ny && (GridLand(g, i - 1, j) || GridLand(g, i, j)));
}
static inline PetscBool GridVFaceLand(Grid g, PetscInt i, PetscInt j)
{
  return (PetscBool)(g->land && i < g->nx && (GridLand(g, i, j - 1) || GridLand(g, i, j)));
}
/* A face with land on both sides (or on its one side at the domain edge) lies inside the land: its
 * velocity mirrors the sea side's for the no-slip shear at the coast. */
static inline PetscBool GridUFaceInLand(Grid g, PetscInt i, PetscInt j)
{
  return (PetscBool)(g->land && (i == 0 || GridLand(g, i - 1, j)) && (i == g->nx || GridLand(g, i, j)));
}
static inline PetscBool GridVFaceInLand(Grid g, PetscInt i, PetscInt j)
{
  return (PetscBool)(g->land && (j == 0 || GridLand(g, i, j - 1)) && (j == g->ny || GridLand(g, i, j)));
}

#endif
