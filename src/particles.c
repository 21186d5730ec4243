#include "particles_impl.h"
#include "gridded.h"
#include "options.h"
#include "log.h"

/* The DMSwarm's fields: the layout of the particles, known to this file alone */
#define PF_COOR "DMSwarmPIC_coor"
#define PF_VEL "velocity"
#define PF_MASS "mass"
#define PF_DENS "density"
#define PF_DEN0 "density0"
#define PF_H0 "h0"
#define PF_H00 "h00"
#define PF_HI "hi"
#define PF_CONC "conc"
#define PF_X0 "coor0"  /* start-of-step position, registered only for RK2 advection */
#define PF_SNOW "snow" /* snow volume carried, registered only with a snow field */
static const char *const FieldNames[] = {PF_COOR, PF_VEL, PF_MASS, PF_DENS, PF_DEN0,
                                         PF_H0,   PF_HI,  PF_CONC, PF_SNOW}; /* by ParticleField */
/* Every field that outlives a step: what a checkpoint holds (the snow last, for a set that carries it) */
static const char *const StateFields[PARTICLE_STATE_FIELDS_MAX] = {PF_COOR, PF_VEL, PF_MASS, PF_DENS, PF_DEN0,
                                                                   PF_H0,   PF_H00, PF_HI,   PF_CONC, PF_SNOW};

PetscErrorCode ParticlesGetStateFields(Particles p, PetscInt *n, const char *const **names)
{
  PetscFunctionBeginUser;
  *n     = PARTICLE_STATE_FIELDS_MAX - (p->snow_field ? 0 : 1);
  *names = StateFields;
  PetscFunctionReturn(0);
}

const char *const AdvectionSchemes[] = {"euler", "rk2", "AdvectionScheme", "ADVECTION_", NULL};

PetscErrorCode ParticlesCreate(MPI_Comm comm, Particles *particles)
{
  Particles p;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&p));
  p->comm          = comm;
  p->ppc           = 2;
  p->jitter        = 0.0;
  p->seed          = 1;
  p->hi0           = 0.2;
  p->N0            = 1.0;
  p->fit           = PETSC_TRUE;
  p->scheme        = ADVECTION_EULER;
  p->courant_max   = 1.0;
  p->h0_max_factor = 2.0;
  p->h0_floor      = 1.25;
  p->sort_interval = 20;
  p->box[0] = p->box[2] = 0.0;
  p->box[1] = p->box[3] = PETSC_MAX_REAL;
  *particles            = p;
  PetscFunctionReturn(0);
}

/* The initial h_i and N at the cell centres from a netCDF file: the variables -ice_init_vars, interpolated bilinearly
 * (gridded.h), at the run's start where they vary in time. */
static PetscErrorCode ReadInitialNetCDF(Particles p, Grid g, const RunClock *clock)
{
  const PetscInt  n = g->nx * g->ny;
  PetscReal      *x, *y;
  PetscBool      *need;
  GriddedQuantity q[2] = {GRIDDED_LENGTH, GRIDDED_FRACTION};

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc3(n, &x, n, &y, n, &need));
  for (PetscInt j = 0; j < g->ny; j++)
    for (PetscInt i = 0; i < g->nx; i++) {
      x[j * g->nx + i]    = (i + 0.5) * g->dx;
      y[j * g->nx + i]    = (j + 0.5) * g->dy;
      need[j * g->nx + i] = (PetscBool)!GridLand(g, i, j);
    }
  for (PetscInt k = 0; k < 2; k++) { /* every rank holds the whole field, as from a text file */
    Gridded gd;
    PetscCall(GriddedOpen(p->comm, "-ice_init_file", p->init_file, 1, &p->init_vars[k], q[k], clock, g, &gd));
    PetscCall(GriddedSetPoints(gd, 0, n, x, y, need));
    PetscCall(GriddedEvaluate(gd, 0.0, 0, p->init_field + k * n));
    PetscCall(GriddedDestroy(&gd));
  }
  if (p->snow_field) { /* snow thickness on the ice, as -snow_thickness but cell by cell */
    Gridded gd;
    PetscCall(GriddedOpen(p->comm, "-ice_init_file", p->init_file, 1, &p->snow_var, GRIDDED_LENGTH, clock, g, &gd));
    PetscCall(GriddedSetPoints(gd, 0, n, x, y, need));
    PetscCall(GriddedEvaluate(gd, 0.0, 0, p->snow_field));
    PetscCall(GriddedDestroy(&gd));
    for (PetscInt c = 0; c < n; c++) {
      if (GridLand(g, c % g->nx, c / g->nx)) {
        p->snow_field[c] = 0;
        continue;
      }
      PetscCheck(p->snow_field[c] >= 0 && p->snow_field[c] <= 10, p->comm, PETSC_ERR_FILE_UNEXPECTED,
                 "Option -ice_init_file %s: '%s' gives cell (%" PetscInt_FMT ", %" PetscInt_FMT
                 ") a snow thickness of %g m, outside [0, 10] (the range of -snow_thickness)",
                 p->init_file, p->snow_var, c % g->nx, c / g->nx, (double)p->snow_field[c]);
    }
  }
  for (PetscInt c = 0; c < n; c++) {
    PetscCheck(p->init_field[c] >= 0 && p->init_field[c] <= 100, p->comm, PETSC_ERR_FILE_UNEXPECTED,
               "Option -ice_init_file %s: '%s' gives cell (%" PetscInt_FMT ", %" PetscInt_FMT
               ") a thickness of %g m, outside [0, 100]",
               p->init_file, p->init_vars[0], c % g->nx, c / g->nx, (double)p->init_field[c]);
    if (GridLand(g, c % g->nx, c / g->nx))
      p->init_field[c] = p->init_field[n + c] = 0; /* a file's values over land do not count */
  }
  PetscCall(PetscFree3(x, y, need));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesSetFromOptions(Particles p, Grid g, const RunClock *clock)
{
  PetscInt  nbox = 5; /* one more than wanted: a fifth value is seen, not dropped */
  PetscReal box[5];
  PetscBool set;

  PetscFunctionBeginUser;
  p->box[1] = g->lx;
  p->box[3] = g->ly;
  PetscOptionsBegin(p->comm, "particles_", "Particles: the Lagrangian ice", NULL);
  PetscCall(PetscOptionsInt("-per_cell", "n: n x n particles per cell at start (1), in [1, 20]", NULL, p->ppc, &p->ppc, NULL));
  PetscCall(PetscOptionsReal("-jitter",
                             "Random displacement of the start positions, as a fraction of the particle spacing (1), in [0, 1]",
                             NULL, p->jitter, &p->jitter, NULL));
  PetscCall(PetscOptionsInt("-seed", "Seed of the jitter (1), in [0, 2^31); the same on any rank count", NULL, p->seed, &p->seed,
                            NULL));
  PetscCall(PetscOptionsReal("-h0_max_factor",
                             "Cap of the smoothing length of Eq. 17, as a multiple of its initial value (1), in [1, 10]; "
                             "an isolated particle's h0 would otherwise grow without bound",
                             NULL, p->h0_max_factor, &p->h0_max_factor, NULL));
  PetscCall(PetscOptionsReal("-h0_floor",
                             "Floor of the smoothing length of Eq. 17, in units of the initial particle spacing (1), in [0, 10], "
                             "and never above the particle's initial h0; default 1.25, 0: Eq. 17 as the paper gives it. A "
                             "one-dimensional compression leaves the spacing across it as it was, while Eq. 17 shrinks h0 below "
                             "it, and the SPH sum (-kernel_density sph) then overestimates the density (docs/ridging.md)",
                             NULL, p->h0_floor, &p->h0_floor, NULL));
  PetscCall(PetscOptionsInt(
      "-sort_interval", "Steps between reorderings of the particles by cell, for memory locality (steps), in [0, 1e9]; 0 never",
      NULL, p->sort_interval, &p->sort_interval, NULL));
  PetscCall(OptionsEnum("-advection", "Time integration of Eq. 15: euler (as in the paper) or rk2 (midpoint)", NULL,
                        AdvectionSchemes, (PetscEnum)p->scheme, (PetscEnum *)&p->scheme, NULL));
  PetscCall(PetscOptionsReal("-courant_max",
                             "Largest particle displacement per sub-step (cells), in (0, 1]; longer steps are sub-stepped", NULL,
                             p->courant_max, &p->courant_max, NULL));
  PetscOptionsEnd();
  PetscOptionsBegin(p->comm, "ice_init_", "Initial ice", NULL);
  PetscCall(PetscOptionsRealArray(
      "-box",
      "Region of the initial ice: xmin,xmax,ymin,ymax (m), inside [0, lx] x [0, ly]; default: the whole domain "
      "(-help shows only its first value)",
      NULL, box, &nbox, &set));
  if (set && nbox == 4)
    for (PetscInt k = 0; k < 4; k++) p->box[k] = box[k];
  PetscCall(PetscOptionsReal("-thickness", "Initial ice thickness h_i (m), in (0, 100]", NULL, p->hi0, &p->hi0, NULL));
  PetscCall(PetscOptionsReal("-concentration", "Initial concentration N (1), in (0, 1]", NULL, p->N0, &p->N0, NULL));
  PetscCall(OptionsBool("-concentration_ramp",
                        "Initial concentration rising linearly from west to east, N = (i + 1/2)/nx in cell column i "
                        "(Hunke 2001's box test); replaces -ice_init_concentration",
                        NULL, p->ramp, &p->ramp, NULL));
  PetscCall(PetscOptionsString("-file",
                               "Initial ice from a file (path) instead of the box: a netCDF file (its variables -ice_init_vars "
                               "on a lon/lat or x/y grid, interpolated to the cells), or text: '#' comment lines, ny rows of nx "
                               "ice thicknesses h_i (m), then ny rows of nx concentrations N (1), north row first; cells with "
                               "h_i or N of 0 start ice-free",
                               NULL, p->init_file, p->init_file, sizeof(p->init_file), NULL));
  {
    char     *given[3] = {NULL, NULL, NULL}; /* one more than wanted: a name too many is seen, not dropped */
    PetscInt  ng       = 3;
    PetscBool vset;
    PetscCall(PetscOptionsStringArray("-vars",
                                      "The variables of a netCDF -ice_init_file: the ice thickness h_i where there is ice (m), "
                                      "the concentration (1 or %), comma-separated (default sithick,siconc, CMIP's names)",
                                      NULL, given, &ng, &vset));
    PetscCheck(!vset || ng == 2, p->comm, PETSC_ERR_ARG_WRONG, "Option -ice_init_vars needs 2 variable names, got %" PetscInt_FMT,
               ng);
    for (PetscInt k = 0; k < 2; k++) {
      if (vset) {
        PetscCall(PetscFree(p->init_vars[k]));
        p->init_vars[k] = given[k];
      } else if (!p->init_vars[k])
        PetscCall(PetscStrallocpy(k ? "siconc" : "sithick", &p->init_vars[k]));
    }
  }
  {
    char      name[256] = "sisnthick";
    PetscBool named;
    PetscCall(PetscOptionsString("-snow_var",
                                 "The snow thickness on the ice (m) of a netCDF -ice_init_file, read where the file has it "
                                 "(default sisnthick, CMIP's name): the particles then carry their snow, which replaces the "
                                 "uniform -snow_thickness; a name given here must be in the file",
                                 NULL, name, name, sizeof(name), &named));
    PetscCall(PetscFree(p->snow_var));
    PetscCall(PetscStrallocpy(name, &p->snow_var));
    p->snow_named = named;
  }
  PetscCall(OptionsBool("-fit",
                        "With a concentration given cell by cell (the ramp or -ice_init_file): choose the particles' "
                        "concentrations so that their first deposit is that field on every sea cell, coasts included "
                        "(a linear solve of the kernel's deposit); where the solution would leave (0, 1], as behind a "
                        "sharp ice edge, the particles keep the cell values (the summary's init_fit says which)",
                        NULL, p->fit, &p->fit, NULL));
  PetscOptionsEnd();
  if (p->ramp) {
    PetscBool conc;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-ice_init_concentration", &conc));
    PetscCheck(
        !conc, p->comm, PETSC_ERR_ARG_INCOMP,
        "Options -ice_init_concentration and -ice_init_concentration_ramp are incompatible: the ramp sets the concentration");
  }
  if (!p->init_file[0]) {
    PetscBool named;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-ice_init_snow_var", &named));
    PetscCheck(!named, p->comm, PETSC_ERR_ARG_INCOMP, "Option -ice_init_snow_var needs -ice_init_file");
  }
  if (p->init_file[0]) {
    PetscBool other;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-ice_init_thickness", &other));
    if (!other) PetscCall(PetscOptionsHasName(NULL, NULL, "-ice_init_concentration", &other));
    PetscCheck(!other && !set && !p->ramp, p->comm, PETSC_ERR_ARG_INCOMP,
               "Option -ice_init_file is incompatible with -ice_init_box, -ice_init_thickness, -ice_init_concentration and "
               "-ice_init_concentration_ramp");
    PetscBool nc;
    PetscCall(PetscMalloc1(2 * g->nx * g->ny, &p->init_field));
    PetscCall(OptionsCheckFileReadable(p->comm, "ice_init_file", p->init_file));
    PetscCall(GriddedIsNetCDF(p->comm, p->init_file, &nc));
    if (nc) {
      PetscBool has;
      PetscCall(GriddedHasVariable(p->comm, p->init_file, p->snow_var, &has));
      PetscCheck(has || !p->snow_named, p->comm, PETSC_ERR_FILE_UNEXPECTED,
                 "Option -ice_init_snow_var %s: the file %s (-ice_init_file) has no variable '%s'", p->snow_var, p->init_file,
                 p->snow_var);
      if (has) PetscCall(PetscMalloc1(g->nx * g->ny, &p->snow_field));
      PetscCall(ReadInitialNetCDF(p, g, clock));
    } else {
      PetscCheck(!p->snow_named, p->comm, PETSC_ERR_ARG_INCOMP,
                 "Option -ice_init_snow_var needs a netCDF -ice_init_file; %s is text, which holds h_i and N only", p->init_file);
      PetscCall(GridReadCellValues(g, "ice_init_file", p->init_file, 2, 0.0, 100.0, p->init_field));
    }
    for (PetscInt k = 0; k < g->nx * g->ny; k++)
      PetscCheck(p->init_field[g->nx * g->ny + k] <= 1.0, p->comm, PETSC_ERR_FILE_UNEXPECTED,
                 "Option -ice_init_file %s: concentration %g of cell (%" PetscInt_FMT ", %" PetscInt_FMT ") is outside [0, 1]",
                 p->init_file, (double)p->init_field[g->nx * g->ny + k], k % g->nx, k / g->nx);
  }
  PetscCheck(!set || nbox == 4, p->comm, PETSC_ERR_ARG_SIZ,
             "Option -ice_init_box needs 4 values xmin,xmax,ymin,ymax (m); got %" PetscInt_FMT, nbox);
  for (PetscInt k = 0; k < 4; k++)
    PetscCall(OptionsCheckReal(p->comm, "ice_init_box", "m", p->box[k], 0.0, k < 2 ? g->lx : g->ly, RANGE_CLOSED));
  PetscCheck(p->box[0] < p->box[1] && p->box[2] < p->box[3], p->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Option -ice_init_box %g,%g,%g,%g: needs xmin < xmax and ymin < ymax (m)", (double)p->box[0], (double)p->box[1],
             (double)p->box[2], (double)p->box[3]);
  PetscCall(OptionsCheckInt(p->comm, "particles_per_cell", p->ppc, 1, 20));
  PetscCall(
      OptionsCheckReal(p->comm, "particles_jitter", "(fraction of the particle spacing)", p->jitter, 0.0, 1.0, RANGE_CLOSED));
  PetscCall(OptionsCheckInt(p->comm, "particles_seed", p->seed, 0, 2147483647));
  PetscCall(OptionsCheckInt(p->comm, "particles_sort_interval", p->sort_interval, 0, 1000000000));
  PetscCall(OptionsCheckReal(p->comm, "particles_courant_max", "cells", p->courant_max, 0.0, 1.0, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(p->comm, "particles_h0_max_factor", "(dimensionless)", p->h0_max_factor, 1.0, 10.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(p->comm, "particles_h0_floor", "(particle spacings)", p->h0_floor, 0.0, 10.0, RANGE_CLOSED));
  PetscCall(OptionsCheckReal(p->comm, "ice_init_thickness", "m", p->hi0, 0.0, 100.0, RANGE_LO_OPEN));
  PetscCall(OptionsCheckReal(p->comm, "ice_init_concentration", "(dimensionless)", p->N0, 0.0, 1.0, RANGE_LO_OPEN));
  PetscFunctionReturn(0);
}

/* splitmix64: a stateless hash, so a particle's jitter depends on its global cell and slot only. */
static PetscReal Uniform01(uint64_t key)
{
  uint64_t z = key + 0x9E3779B97F4A7C15ull;
  z          = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z          = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z          = z ^ (z >> 31);
  return (PetscReal)(z >> 11) * (1.0 / 9007199254740992.0);
}

PetscErrorCode ParticlesSetUp(Particles p, Grid g, PetscReal rho_i, PetscReal h0)
{
  DMDALocalInfo info;
  PetscInt      n = p->ppc, nloc = 0, k = 0;
  PetscReal     area = g->dx * g->dy / (n * n), *coor, *vel, *mass, *dens, *den0, *h0k, *h00, *hi, *conc;

  PetscFunctionBeginUser;
  p->rho_i    = rho_i;
  p->h0_init  = h0;
  p->spacing0 = PetscSqrtReal(area); /* the n x n particles of a cell start this far apart */
  PetscCall(DMCreate(p->comm, &p->sw));
  PetscCall(DMSetType(p->sw, DMSWARM));
  PetscCall(DMSetDimension(p->sw, 2));
  /* BASIC migration sends each particle straight to the rank we compute, however far it moved;
   * PIC migration in PETSc 3.18 only reaches neighbouring ranks and drops the rest silently. */
  PetscCall(DMSwarmSetType(p->sw, DMSWARM_BASIC));
  PetscCall(DMSwarmRegisterPetscDatatypeField(p->sw, PF_COOR, 2, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(p->sw, PF_VEL, 2, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(p->sw, PF_MASS, 1, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(p->sw, PF_DENS, 1, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(p->sw, PF_DEN0, 1, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(p->sw, PF_H0, 1, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(p->sw, PF_H00, 1, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(p->sw, PF_HI, 1, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(p->sw, PF_CONC, 1, PETSC_REAL));
  if (p->scheme == ADVECTION_RK2) PetscCall(DMSwarmRegisterPetscDatatypeField(p->sw, PF_X0, 2, PETSC_REAL));
  if (p->snow_field) PetscCall(DMSwarmRegisterPetscDatatypeField(p->sw, PF_SNOW, 1, PETSC_REAL));
  PetscCall(DMSwarmFinalizeFieldRegister(p->sw));

  /* Each rank seeds the cells it owns, so no particle starts on the wrong rank. Two passes: count, fill. */
  PetscCall(DMDAGetLocalInfo(g->dac, &info));
  for (PetscInt pass = 0; pass < 2; pass++) {
    if (pass == 1) {
      PetscCall(DMSwarmSetLocalSizes(p->sw, nloc, 16));
      PetscCall(DMSwarmGetField(p->sw, PF_COOR, NULL, NULL, (void **)&coor));
      PetscCall(DMSwarmGetField(p->sw, PF_VEL, NULL, NULL, (void **)&vel));
      PetscCall(DMSwarmGetField(p->sw, PF_MASS, NULL, NULL, (void **)&mass));
      PetscCall(DMSwarmGetField(p->sw, PF_DENS, NULL, NULL, (void **)&dens));
      PetscCall(DMSwarmGetField(p->sw, PF_DEN0, NULL, NULL, (void **)&den0));
      PetscCall(DMSwarmGetField(p->sw, PF_H0, NULL, NULL, (void **)&h0k));
      PetscCall(DMSwarmGetField(p->sw, PF_H00, NULL, NULL, (void **)&h00));
      PetscCall(DMSwarmGetField(p->sw, PF_HI, NULL, NULL, (void **)&hi));
      PetscCall(DMSwarmGetField(p->sw, PF_CONC, NULL, NULL, (void **)&conc));
    }
    for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
      for (PetscInt i = info.xs; i < info.xs + info.xm; i++)
        for (PetscInt b = 0; b < n; b++)
          for (PetscInt a = 0; a < n; a++) {
            uint64_t key = ((((uint64_t)p->seed * 1000003ull + (uint64_t)j) * (uint64_t)g->nx + (uint64_t)i) * (uint64_t)(n * n) +
                            b * n + a) *
                           2;
            PetscReal ox = 0.5, oy = 0.5, x, y, cell_hi = p->hi0, cell_N = p->N0;
            if (p->jitter > 0) {
              ox += p->jitter * (Uniform01(key) - 0.5);
              oy += p->jitter * (Uniform01(key + 1) - 0.5);
            }
            x = (i + (a + ox) / n) * g->dx;
            y = (j + (b + oy) / n) * g->dy;
            if (x < p->box[0] || x >= p->box[1] || y < p->box[2] || y >= p->box[3]) continue;
            if (GridLand(g, i, j)) continue; /* no ice starts on land */
            if (p->ramp) cell_N = (i + 0.5) / g->nx;
            if (p->init_field) {
              cell_hi = p->init_field[j * g->nx + i];
              cell_N  = p->init_field[(g->ny + j) * g->nx + i];
              if (cell_hi <= 0 || cell_N <= 0) continue;
            }
            if (pass == 0) {
              nloc++;
              continue;
            }
            coor[2 * k]     = x;
            coor[2 * k + 1] = y;
            vel[2 * k] = vel[2 * k + 1] = 0.0;
            hi[k]                       = cell_hi;
            conc[k]                     = cell_N;
            dens[k] = den0[k] = rho_i * cell_N * cell_hi;
            mass[k]           = dens[k] * area;
            h0k[k] = h00[k] = h0;
            k++;
          }
  }
  PetscCall(DMSwarmRestoreField(p->sw, PF_CONC, NULL, NULL, (void **)&conc));
  PetscCall(DMSwarmRestoreField(p->sw, PF_HI, NULL, NULL, (void **)&hi));
  PetscCall(DMSwarmRestoreField(p->sw, PF_H00, NULL, NULL, (void **)&h00));
  PetscCall(DMSwarmRestoreField(p->sw, PF_H0, NULL, NULL, (void **)&h0k));
  PetscCall(DMSwarmRestoreField(p->sw, PF_DEN0, NULL, NULL, (void **)&den0));
  PetscCall(DMSwarmRestoreField(p->sw, PF_DENS, NULL, NULL, (void **)&dens));
  PetscCall(DMSwarmRestoreField(p->sw, PF_MASS, NULL, NULL, (void **)&mass));
  PetscCall(DMSwarmRestoreField(p->sw, PF_VEL, NULL, NULL, (void **)&vel));
  PetscCall(DMSwarmRestoreField(p->sw, PF_COOR, NULL, NULL, (void **)&coor));
  PetscCall(ParticlesTotals(p, &p->n_global, &p->mass));
  PetscCheck(p->n_global > 0 || !p->init_field, p->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "No particle starts: -ice_init_file %s has no ice on sea cells", p->init_file);
  PetscCheck(p->n_global > 0, p->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "No particle lies inside -ice_init_box %g,%g,%g,%g (m): the box is smaller than the particle spacing",
             (double)p->box[0], (double)p->box[1], (double)p->box[2], (double)p->box[3]);
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesSetUpSnow(Particles p, Grid g)
{
  PetscInt   nloc;
  PetscReal *x, *m, *hi, *vs;

  PetscFunctionBeginUser;
  if (!p->snow_field) PetscFunctionReturn(0);
  PetscCall(DMSwarmGetLocalSize(p->sw, &nloc));
  PetscCall(DMSwarmGetField(p->sw, PF_COOR, NULL, NULL, (void **)&x));
  PetscCall(DMSwarmGetField(p->sw, PF_MASS, NULL, NULL, (void **)&m));
  PetscCall(DMSwarmGetField(p->sw, PF_HI, NULL, NULL, (void **)&hi));
  PetscCall(DMSwarmGetField(p->sw, PF_SNOW, NULL, NULL, (void **)&vs));
  for (PetscInt k = 0; k < nloc; k++) {
    PetscInt i, j;
    GridCellOf(g, x[2 * k], x[2 * k + 1], &i, &j);
    vs[k] = p->snow_field[j * g->nx + i] * m[k] / (p->rho_i * hi[k]); /* h_s over the particle's ice area */
  }
  PetscCall(DMSwarmRestoreField(p->sw, PF_SNOW, NULL, NULL, (void **)&vs));
  PetscCall(DMSwarmRestoreField(p->sw, PF_HI, NULL, NULL, (void **)&hi));
  PetscCall(DMSwarmRestoreField(p->sw, PF_MASS, NULL, NULL, (void **)&m));
  PetscCall(DMSwarmRestoreField(p->sw, PF_COOR, NULL, NULL, (void **)&x));
  PetscFunctionReturn(0);
}

PetscBool ParticlesInitCellwise(Particles p)
{
  return (PetscBool)(p->ramp || p->init_field);
}

PetscReal ParticlesInitConcentration(Particles p, Grid g, PetscInt i, PetscInt j)
{
  if (GridLand(g, i, j)) return 0.0;
  if (p->init_field) return p->init_field[j * g->nx + i] > 0 ? p->init_field[(g->ny + j) * g->nx + i] : 0.0;
  return p->ramp ? (i + 0.5) / g->nx : p->N0;
}

PetscErrorCode ParticlesTotals(Particles p, PetscInt *n, PetscReal *mass)
{
  PetscInt   nloc;
  PetscReal *m, loc[2] = {0, 0}, glob[2];

  PetscFunctionBeginUser;
  PetscCall(DMSwarmGetLocalSize(p->sw, &nloc));
  PetscCall(DMSwarmGetField(p->sw, PF_MASS, NULL, NULL, (void **)&m));
  for (PetscInt k = 0; k < nloc; k++) loc[1] += m[k];
  PetscCall(DMSwarmRestoreField(p->sw, PF_MASS, NULL, NULL, (void **)&m));
  loc[0] = (PetscReal)nloc;
  PetscCall(MPIU_Allreduce(loc, glob, 2, MPIU_REAL, MPIU_SUM, p->comm));
  if (n) *n = (PetscInt)(glob[0] + 0.5);
  if (mass) *mass = glob[1];
  PetscFunctionReturn(0);
}

/* Reflection keeps the particle a mirror-image distance inside a closed wall, so the particle
 * spacing near the wall is not compressed onto the wall line as clamping would do. Returns false for
 * a particle that crossed an open side. */
static inline PetscBool Wall(PetscReal *x, PetscReal L, PetscBool open_lo, PetscBool open_hi)
{
  if (*x < 0) {
    if (open_lo) return PETSC_FALSE;
    *x = -*x;
  }
  if (*x > L) {
    if (open_hi) return PETSC_FALSE;
    *x = 2 * L - *x;
  }
  *x = PetscMin(PetscMax(*x, 0.0), L * (1 - PETSC_MACHINE_EPSILON)); /* a jump of more than L is clamped */
  return PETSC_TRUE;
}

PetscErrorCode ParticlesSaveStart(Particles p)
{
  PetscInt   nloc;
  PetscReal *x, *x0;

  PetscFunctionBeginUser;
  PetscCall(DMSwarmGetLocalSize(p->sw, &nloc));
  PetscCall(DMSwarmGetField(p->sw, PF_COOR, NULL, NULL, (void **)&x));
  PetscCall(DMSwarmGetField(p->sw, PF_X0, NULL, NULL, (void **)&x0));
  PetscCall(PetscArraycpy(x0, x, 2 * nloc));
  PetscCall(DMSwarmRestoreField(p->sw, PF_X0, NULL, NULL, (void **)&x0));
  PetscCall(DMSwarmRestoreField(p->sw, PF_COOR, NULL, NULL, (void **)&x));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesMove(Particles p, Grid g, PetscReal h, PetscBool from_start, PetscBool final)
{
  PetscInt   nloc, nout = 0, *out = NULL;
  PetscReal *x, *x0, *v, *m, lost[2] = {0, 0}, glost[2];

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_ADVECT, 0, 0, 0, 0));
  PetscCall(DMSwarmGetLocalSize(p->sw, &nloc));
  PetscCall(DMSwarmGetField(p->sw, PF_COOR, NULL, NULL, (void **)&x));
  PetscCall(DMSwarmGetField(p->sw, PF_VEL, NULL, NULL, (void **)&v));
  PetscCall(DMSwarmGetField(p->sw, PF_MASS, NULL, NULL, (void **)&m));
  x0 = x;
  if (from_start) PetscCall(DMSwarmGetField(p->sw, PF_X0, NULL, NULL, (void **)&x0));
  if (g->any_open) PetscCall(PetscMalloc1(nloc, &out));
  for (PetscInt k = 0; k < nloc; k++) {
    PetscReal xn = x0[2 * k] + h * v[2 * k], yn = x0[2 * k + 1] + h * v[2 * k + 1];
    PetscInt  ci = 0, cj = 0;
    PetscBool in = (PetscBool)(Wall(&xn, g->lx, (PetscBool)g->side[SIDE_WEST], (PetscBool)g->side[SIDE_EAST]) &&
                               Wall(&yn, g->ly, (PetscBool)g->side[SIDE_SOUTH], (PetscBool)g->side[SIDE_NORTH]));
    if (!in) {
      if (final) {
        out[nout++] = k;
        lost[0] += 1;
        lost[1] += m[k];
      }
      xn = PetscMin(PetscMax(xn, 0.0), g->lx * (1 - PETSC_MACHINE_EPSILON));
      yn = PetscMin(PetscMax(yn, 0.0), g->ly * (1 - PETSC_MACHINE_EPSILON));
    }
    /* a particle that would enter land stops where it was: coasts hold the ice like walls */
    if (g->land) GridCellOf(g, xn, yn, &ci, &cj);
    if (g->land && GridLand(g, ci, cj)) {
      xn = x[2 * k];
      yn = x[2 * k + 1];
    }
    x[2 * k]     = xn;
    x[2 * k + 1] = yn;
  }
  if (from_start) PetscCall(DMSwarmRestoreField(p->sw, PF_X0, NULL, NULL, (void **)&x0));
  PetscCall(DMSwarmRestoreField(p->sw, PF_MASS, NULL, NULL, (void **)&m));
  PetscCall(DMSwarmRestoreField(p->sw, PF_VEL, NULL, NULL, (void **)&v));
  PetscCall(DMSwarmRestoreField(p->sw, PF_COOR, NULL, NULL, (void **)&x));
  /* removal moves the last particle into the freed slot: go from the highest index down */
  for (PetscInt k = nout - 1; k >= 0; k--) PetscCall(DMSwarmRemovePointAtIndex(p->sw, out[k]));
  PetscCall(PetscFree(out));
  if (g->any_open && final) {
    PetscCall(MPIU_Allreduce(lost, glost, 2, MPIU_REAL, MPIU_SUM, p->comm));
    p->n_lost += (PetscInt)(glost[0] + 0.5);
    p->n_global -= (PetscInt)(glost[0] + 0.5);
    p->mass_lost += glost[1];
    p->mass -= glost[1];
  }
  PetscCall(PetscLogEventEnd(EV_ADVECT, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesMigrate(Particles p, Grid g)
{
  PetscInt   nloc, *rank, n_after;
  PetscReal *x, mass_after;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_MIGRATE, 0, 0, 0, 0));
  PetscCall(DMSwarmGetLocalSize(p->sw, &nloc));
  PetscCall(DMSwarmGetField(p->sw, PF_COOR, NULL, NULL, (void **)&x));
  PetscCall(DMSwarmGetField(p->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
  for (PetscInt k = 0; k < nloc; k++) rank[k] = GridOwnerRank(g, x[2 * k], x[2 * k + 1]);
  PetscCall(DMSwarmRestoreField(p->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
  PetscCall(DMSwarmRestoreField(p->sw, PF_COOR, NULL, NULL, (void **)&x));
  PetscCall(DMSwarmMigrate(p->sw, PETSC_TRUE));
  PetscCall(ParticlesTotals(p, &n_after, &mass_after));
  PetscCheck(n_after == p->n_global, p->comm, PETSC_ERR_PLIB,
             "Migration changed the particle count from %" PetscInt_FMT " to %" PetscInt_FMT, p->n_global, n_after);
  PetscCheck(PetscAbsReal(mass_after - p->mass) <= 1e-12 * p->mass, p->comm, PETSC_ERR_PLIB,
             "Migration changed the ice mass from %.15g to %.15g kg", (double)p->mass, (double)mass_after);
  p->mass = mass_after; /* so that round-off in the lost-mass bookkeeping never accumulates */
  PetscCall(PetscLogEventEnd(EV_MIGRATE, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesUpdateThickness(Particles p, PetscReal nmax)
{
  PetscInt   nloc;
  PetscReal *dens, *m, *h0, *h00, *hi, *conc, inv_area0 = 1.0 / (p->spacing0 * p->spacing0);

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_THICKNESS, 0, 0, 0, 0));
  PetscCall(DMSwarmGetLocalSize(p->sw, &nloc));
  PetscCall(DMSwarmGetField(p->sw, PF_DENS, NULL, NULL, (void **)&dens));
  PetscCall(DMSwarmGetField(p->sw, PF_MASS, NULL, NULL, (void **)&m));
  PetscCall(DMSwarmGetField(p->sw, PF_H0, NULL, NULL, (void **)&h0));
  PetscCall(DMSwarmGetField(p->sw, PF_H00, NULL, NULL, (void **)&h00));
  PetscCall(DMSwarmGetField(p->sw, PF_HI, NULL, NULL, (void **)&hi));
  PetscCall(DMSwarmGetField(p->sw, PF_CONC, NULL, NULL, (void **)&conc));
  for (PetscInt k = 0; k < nloc; k++) {
    PetscReal M0 = m[k] * inv_area0, M = PetscMax(dens[k], PETSC_SMALL * M0);
    h0[k]   = PetscMin(h00[k] * PetscSqrtReal(M0 / M), p->h0_max_factor * h00[k]); /* Eq. 17, capped */
    h0[k]   = PetscMax(h0[k], PetscMin(p->h0_floor * p->spacing0, h00[k]));        /* a floor, not a widening */
    conc[k] = M / (p->rho_i * hi[k]);                                              /* Eq. 18: divergence opens water, h_i stays */
    if (conc[k] > nmax) { /* convergence beyond N_max ridges: h_i grows */
      conc[k] = nmax;
      hi[k]   = M / (p->rho_i * nmax);
    }
  }
  PetscCall(DMSwarmRestoreField(p->sw, PF_CONC, NULL, NULL, (void **)&conc));
  PetscCall(DMSwarmRestoreField(p->sw, PF_HI, NULL, NULL, (void **)&hi));
  PetscCall(DMSwarmRestoreField(p->sw, PF_H00, NULL, NULL, (void **)&h00));
  PetscCall(DMSwarmRestoreField(p->sw, PF_H0, NULL, NULL, (void **)&h0));
  PetscCall(DMSwarmRestoreField(p->sw, PF_MASS, NULL, NULL, (void **)&m));
  PetscCall(DMSwarmRestoreField(p->sw, PF_DENS, NULL, NULL, (void **)&dens));
  PetscCall(PetscLogEventEnd(EV_THICKNESS, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesDestroy(Particles *particles)
{
  PetscFunctionBeginUser;
  if (!*particles) PetscFunctionReturn(0);
  PetscCall(DMDestroy(&(*particles)->sw));
  PetscCall(PetscFree((*particles)->init_field));
  PetscCall(PetscFree((*particles)->init_vars[0]));
  PetscCall(PetscFree((*particles)->init_vars[1]));
  PetscCall(PetscFree((*particles)->snow_var));
  PetscCall(PetscFree((*particles)->snow_field));
  PetscCall(PetscFree(*particles));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesSortByCell(Particles p, Grid g, const PetscInt *perm_in)
{
  const char *const *names;
  PetscInt           nloc, nf, *perm, *count, ncell = g->nx * g->ny;
  PetscReal         *x, *tmp;

  PetscFunctionBeginUser;
  PetscCall(DMSwarmGetLocalSize(p->sw, &nloc));
  PetscCall(PetscMalloc2(nloc, &perm, 2 * nloc, &tmp));
  if (perm_in)
    PetscCall(PetscArraycpy(perm, perm_in, nloc));
  else {
    /* counting sort on the global cell index (cells of other ranks never occur after migration) */
    PetscCall(PetscCalloc1(ncell + 1, &count));
    PetscCall(DMSwarmGetField(p->sw, PF_COOR, NULL, NULL, (void **)&x));
    for (PetscInt k = 0; k < nloc; k++) {
      PetscInt ci, cj;
      GridCellOf(g, x[2 * k], x[2 * k + 1], &ci, &cj);
      count[cj * g->nx + ci + 1]++;
    }
    for (PetscInt c = 0; c < ncell; c++) count[c + 1] += count[c];
    for (PetscInt k = 0; k < nloc; k++) {
      PetscInt ci, cj;
      GridCellOf(g, x[2 * k], x[2 * k + 1], &ci, &cj);
      perm[count[cj * g->nx + ci]++] = k;
    }
    PetscCall(DMSwarmRestoreField(p->sw, PF_COOR, NULL, NULL, (void **)&x));
    PetscCall(PetscFree(count));
  }
  PetscCall(ParticlesGetStateFields(p, &nf, &names));
  for (PetscInt f = 0; f < nf; f++) {
    PetscInt   bs;
    PetscReal *a;
    PetscCall(DMSwarmGetField(p->sw, names[f], &bs, NULL, (void **)&a));
    for (PetscInt k = 0; k < nloc; k++)
      for (PetscInt b = 0; b < bs; b++) tmp[bs * k + b] = a[bs * perm[k] + b];
    PetscCall(PetscArraycpy(a, tmp, bs * nloc));
    PetscCall(DMSwarmRestoreField(p->sw, names[f], &bs, NULL, (void **)&a));
  }
  PetscCall(PetscFree2(perm, tmp));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesGetLocalSize(Particles p, PetscInt *n)
{
  PetscFunctionBeginUser;
  PetscCall(DMSwarmGetLocalSize(p->sw, n));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesGetField(Particles p, ParticleField f, PetscInt *bs, PetscReal **a)
{
  PetscFunctionBeginUser;
  PetscCall(DMSwarmGetField(p->sw, FieldNames[f], bs, NULL, (void **)a));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesRestoreField(Particles p, ParticleField f, PetscReal **a)
{
  PetscFunctionBeginUser;
  PetscCall(DMSwarmRestoreField(p->sw, FieldNames[f], NULL, NULL, (void **)a));
  PetscFunctionReturn(0);
}
