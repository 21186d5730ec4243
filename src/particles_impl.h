/* The particles' private header: their body, for particles.c alone. */
#ifndef ICEPIC_PARTICLES_IMPL_H
#define ICEPIC_PARTICLES_IMPL_H

#include "particles.h"

struct _n_Particles {
  MPI_Comm        comm;
  DM              sw;
  PetscInt        ppc;                           /* n: n x n particles per cell at start */
  PetscReal       jitter;                        /* random displacement, as a fraction of the particle spacing */
  PetscInt        seed;                          /* seed of the jitter (the same on any rank count) */
  PetscReal       box[4];                        /* xmin, xmax, ymin, ymax of the initial ice (m) */
  PetscReal       hi0, N0;                       /* initial ice thickness (m) and concentration */
  PetscBool       ramp;                          /* -ice_init_concentration_ramp: N = (i + 1/2)/nx by cell column */
  char            init_file[PETSC_MAX_PATH_LEN]; /* -ice_init_file: gridded h_i and N instead of the box */
  PetscReal      *init_field;                    /* 2 nx ny values read from it: h_i, then N (NULL without) */
  char           *init_vars[2];                  /* -ice_init_vars: the variables of a netCDF -ice_init_file */
  char           *snow_var;                      /* -ice_init_snow_var: the snow thickness variable of that file */
  PetscReal      *snow_field;                    /* nx ny snow thicknesses on the ice read from it (m); NULL: no snow field */
  PetscBool       snow_named;                    /* -ice_init_snow_var given: the file must have it */
  PetscBool       fit;                           /* -ice_init_fit: concentrations fitted so the first deposit is the field */
  PetscReal       rho_i;                         /* ice density (kg/m^3), from the rheology */
  PetscReal       h0_init;                       /* initial smoothing length h0_k(0) (m) */
  PetscReal       h0_max_factor;                 /* cap of Eq. 17: h0_k <= factor h0_k(0) */
  PetscReal       h0_floor;                      /* floor of Eq. 17: h0_k >= min(h0_floor spacing0, h0_k(0)); 0: none */
  PetscReal       spacing0;                      /* the initial particle spacing (m) */
  PetscInt        sort_interval;                 /* steps between reorderings by cell */
  PetscInt        n_global;                      /* current global count */
  PetscReal       mass;                          /* current global mass (kg) */
  PetscReal       mass_lost;                     /* mass removed through open boundaries (kg) */
  PetscInt        n_lost;                        /* particles removed through open boundaries */
  AdvectionScheme scheme;
  PetscReal       courant_max; /* largest particle displacement per sub-step, in cells */
};

#endif
