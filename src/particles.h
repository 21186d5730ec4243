/* The Lagrangian ice particles: a DMSwarm (Sec. 3.3-3.4 of the paper).
 * Each particle carries its position, velocity, constant mass m_k, mass density M_k and its initial
 * value, smoothing length h0_k and its initial value, ice thickness h_i,k and concentration N_k; with a snow field
 * from the initial ice file, also the volume of snow V_s,k it carries (snow rides on its floe: V_s,k stays as it is). */
#ifndef ICEPIC_PARTICLES_H
#define ICEPIC_PARTICLES_H

#include "grid.h"
#include "clock.h"
#include "checkpoint.h"

typedef struct _n_Particles *Particles; /* the body: src/particles_impl.h */

/* Field names, registered once; DMSwarmPIC_coor is the name DMSwarm's sort and location use. */
/* The per-particle fields other modules read or write (their storage lives in particles.c). */
typedef enum {
  PARTICLE_COOR,
  PARTICLE_VEL,
  PARTICLE_MASS,
  PARTICLE_DENS,
  PARTICLE_DEN0, /* the density as the density method measured it at the start (see InterpDensityStart()) */
  PARTICLE_H0,
  PARTICLE_HI,
  PARTICLE_CONC,
  PARTICLE_SNOW /* snow volume on the particle's ice (m^3); registered only with a snow field (ParticlesHasSnow()) */
} ParticleField;

/* The DMSwarm names of every field that outlives a step (position, velocity, mass, density and its initial value,
 * smoothing length and its initial value, thickness, concentration, and the snow where it is carried): what a
 * checkpoint holds. ParticlesGetStateFields() gives those of a set, at most PARTICLE_STATE_FIELDS_MAX. */
#define PARTICLE_STATE_FIELDS_MAX 10
PETSC_INTERN PetscErrorCode ParticlesGetStateFields(Particles, PetscInt *n, const char *const **names);

typedef enum { ADVECTION_EULER, ADVECTION_RK2 } AdvectionScheme;
PETSC_INTERN const char *const AdvectionSchemes[];

PETSC_INTERN PetscErrorCode ParticlesCreate(MPI_Comm, Particles *);
PETSC_INTERN PetscErrorCode ParticlesSetFromOptions(Particles, Grid, const RunClock *);
PETSC_INTERN PetscErrorCode ParticlesSetUp(Particles, Grid, PetscReal rho_i, PetscReal h0);
PETSC_INTERN PetscErrorCode ParticlesDestroy(Particles *);
/* The scalars a checkpoint carries: the mass and the count of particles that left through open sides. */
PETSC_INTERN PetscErrorCode ParticlesStateItems(Particles, StateItem s[], PetscInt *n);
/* Whether the initial concentration is given cell by cell (the ramp or -ice_init_file) rather than uniform, and its
 * value in cell (i, j) (0 where no ice starts). */
PETSC_INTERN PetscBool ParticlesInitCellwise(Particles);
PETSC_INTERN PetscReal ParticlesInitConcentration(Particles, Grid, PetscInt i, PetscInt j);
/* This rank's particles, and one field's values (bs per particle: 2 for the position and velocity, else 1; bs may be
 * NULL); a field is taken once at a time and given back before the particles move. */
PETSC_INTERN PetscErrorCode ParticlesGetLocalSize(Particles, PetscInt *);
PETSC_INTERN PetscErrorCode ParticlesGetField(Particles, ParticleField, PetscInt *bs, PetscReal **);
PETSC_INTERN PetscErrorCode ParticlesRestoreField(Particles, ParticleField, PetscReal **);

/* Eq. 15: x = (from_start ? x0 : x) + h v, reflected at closed walls. With final, particles beyond an
 * open side are removed and their mass counted as lost; otherwise (a midpoint) they stay inside. */
PETSC_INTERN PetscErrorCode ParticlesSaveStart(Particles);
PETSC_INTERN PetscErrorCode ParticlesMove(Particles, Grid, PetscReal h, PetscBool from_start, PetscBool final);
PETSC_INTERN PetscErrorCode ParticlesMigrate(Particles, Grid);
/* Eqs. 17-18 from the current density: smoothing length, concentration and thickness. Eq. 17's M_k(0) is the particle's
 * mass over its initial area, the density it started with. */
PETSC_INTERN PetscErrorCode ParticlesUpdateThickness(Particles, PetscReal nmax);
/* Reorders the local particles by cell (row-major), or by perm when given (perm[new] = old), for
 * memory locality in the kernel loops. */
PETSC_INTERN PetscErrorCode ParticlesSortByCell(Particles, Grid, const PetscInt *perm);
/* Global count and mass. */
PETSC_INTERN PetscErrorCode ParticlesTotals(Particles, PetscInt *n, PetscReal *mass);
/* Recounts the global count and mass the set holds (after its fields were replaced: a fit, a restart). */
PETSC_INTERN PetscErrorCode ParticlesRecount(Particles);
/* The snow: whether the particles carry a snow field (read from -ice_init_file at ParticlesSetFromOptions()); after the
 * set-up and any fit of the concentrations, ParticlesSetUpSnow() gives each particle the snow of its cell, h_s times
 * its ice area m_k / (rho_i h_i,k); ParticlesSnowVolume() is the global volume carried (m^3). */
PETSC_INTERN PetscErrorCode ParticlesHasSnow(Particles, PetscBool *);
PETSC_INTERN PetscErrorCode ParticlesSetUpSnow(Particles, Grid);
PETSC_INTERN PetscErrorCode ParticlesSnowVolume(Particles, PetscReal *volume);

/* What the others read: the global count and those that left through open sides; the global mass (kg) and what left;
 * the initial spacing (m), ice density (kg/m^3) and thickness (m); the gridded initial field (2 nx ny values, h_i then
 * N; NULL without -ice_init_file) and whether its concentrations are to be fitted (-ice_init_fit); the particles
 * per cell side; the advection's scheme and its largest move a sub-step (cells); whether the set is reordered by cell
 * after step `step`. */
PETSC_INTERN PetscErrorCode ParticlesGetCounts(Particles, PetscInt *n_global, PetscInt *n_lost);
PETSC_INTERN PetscErrorCode ParticlesGetMass(Particles, PetscReal *mass, PetscReal *mass_lost);
PETSC_INTERN PetscErrorCode ParticlesGetSpacing(Particles, PetscReal *spacing0);
PETSC_INTERN PetscErrorCode ParticlesGetIceDensity(Particles, PetscReal *rho_i);
PETSC_INTERN PetscErrorCode ParticlesGetInitialThickness(Particles, PetscReal *hi0);
PETSC_INTERN PetscErrorCode ParticlesGetInitialField(Particles, const PetscReal **field, PetscBool *fit);
PETSC_INTERN PetscErrorCode ParticlesGetPerCell(Particles, PetscInt *ppc);
PETSC_INTERN PetscErrorCode ParticlesGetAdvection(Particles, AdvectionScheme *, PetscReal *courant_max);
PETSC_INTERN PetscErrorCode ParticlesSortDue(Particles, PetscInt step, PetscBool *due);
/* A state field by its swarm name (ParticlesGetStateFields()), for the checkpoint; and the local count it is to hold. */
PETSC_INTERN PetscErrorCode ParticlesGetFieldByName(Particles, const char name[], PetscInt *bs, PetscReal **);
PETSC_INTERN PetscErrorCode ParticlesRestoreFieldByName(Particles, const char name[], PetscReal **);
PETSC_INTERN PetscErrorCode ParticlesSetLocalSize(Particles, PetscInt nloc);

#endif
