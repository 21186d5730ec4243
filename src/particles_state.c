/* What the other modules read of the particles (particles.h): their counts and mass, the initial set's parameters,
 * the advection's settings, and the state fields by name with the checkpoint's scalars. */
#include "particles_impl.h"

PetscErrorCode ParticlesStateItems(Particles p, StateItem s[], PetscInt *n)
{
  PetscFunctionBeginUser;
  PetscCall(StateItemAdd(s, n, "mass_lost", PETSC_REAL, &p->mass_lost));
  PetscCall(StateItemAdd(s, n, "particles_lost", PETSC_INT, &p->n_lost));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesRecount(Particles p)
{
  PetscFunctionBeginUser;
  PetscCall(ParticlesTotals(p, &p->n_global, &p->mass));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesGetCounts(Particles p, PetscInt *n_global, PetscInt *n_lost)
{
  PetscFunctionBeginUser;
  if (n_global) *n_global = p->n_global;
  if (n_lost) *n_lost = p->n_lost;
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesGetMass(Particles p, PetscReal *mass, PetscReal *mass_lost)
{
  PetscFunctionBeginUser;
  if (mass) *mass = p->mass;
  if (mass_lost) *mass_lost = p->mass_lost;
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesHasSnow(Particles p, PetscBool *has)
{
  PetscFunctionBeginUser;
  *has = (PetscBool) !!p->snow_field;
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesSnowVolume(Particles p, PetscReal *volume)
{
  PetscInt   nloc;
  PetscReal *vs, loc = 0;

  PetscFunctionBeginUser;
  *volume = 0;
  if (!p->snow_field) PetscFunctionReturn(0);
  PetscCall(DMSwarmGetLocalSize(p->sw, &nloc));
  PetscCall(ParticlesGetField(p, PARTICLE_SNOW, NULL, &vs));
  for (PetscInt k = 0; k < nloc; k++) loc += vs[k];
  PetscCall(ParticlesRestoreField(p, PARTICLE_SNOW, &vs));
  PetscCall(MPIU_Allreduce(&loc, volume, 1, MPIU_REAL, MPIU_SUM, p->comm));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesGetSpacing(Particles p, PetscReal *spacing0)
{
  PetscFunctionBeginUser;
  *spacing0 = p->spacing0;
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesGetIceDensity(Particles p, PetscReal *rho_i)
{
  PetscFunctionBeginUser;
  *rho_i = p->rho_i;
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesGetInitialThickness(Particles p, PetscReal *hi0)
{
  PetscFunctionBeginUser;
  *hi0 = p->hi0;
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesGetInitialField(Particles p, const PetscReal **field, PetscBool *fit)
{
  PetscFunctionBeginUser;
  if (field) *field = p->init_field;
  if (fit) *fit = p->fit;
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesGetPerCell(Particles p, PetscInt *ppc)
{
  PetscFunctionBeginUser;
  *ppc = p->ppc;
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesGetAdvection(Particles p, AdvectionScheme *scheme, PetscReal *courant_max)
{
  PetscFunctionBeginUser;
  if (scheme) *scheme = p->scheme;
  if (courant_max) *courant_max = p->courant_max;
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesSortDue(Particles p, PetscInt step, PetscBool *due)
{
  PetscFunctionBeginUser;
  *due = (PetscBool)(p->sort_interval && step % p->sort_interval == 0);
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesGetFieldByName(Particles p, const char name[], PetscInt *bs, PetscReal **a)
{
  PetscFunctionBeginUser;
  PetscCall(DMSwarmGetField(p->sw, name, bs, NULL, (void **)a));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesRestoreFieldByName(Particles p, const char name[], PetscReal **a)
{
  PetscFunctionBeginUser;
  PetscCall(DMSwarmRestoreField(p->sw, name, NULL, NULL, (void **)a));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticlesSetLocalSize(Particles p, PetscInt nloc)
{
  PetscFunctionBeginUser;
  PetscCall(DMSwarmSetLocalSizes(p->sw, nloc, 4));
  PetscFunctionReturn(0);
}
