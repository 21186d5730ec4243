/* The initial fit (-ice_init_fit): particle concentrations whose deposit reproduces a given field of cell values. */
#include "interp_impl.h"

/* The initial fit: the concentration deposit of particles that carry one value per cell, y (a vector of the 1-dof
 * DMDA), is a linear map K of y. Cells without particles map to themselves, so the system is square and their value
 * never reaches a particle. */
typedef struct {
  Interp     in;
  Grid       g;
  Particles  p;
  DM         da1;
  Vec        cell;
  PetscInt   nloc;
  PetscInt  *cellof; /* the local index, among the owned cells, of each particle's cell */
  PetscBool *has;    /* owned cells that hold particles */
} FitCtx;

static PetscErrorCode FitSetConcentration(FitCtx *f, Vec y)
{
  const PetscScalar *ya;
  PetscReal         *conc;

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(y, &ya));
  PetscCall(ParticlesGetField(f->p, PARTICLE_CONC, NULL, &conc));
  for (PetscInt k = 0; k < f->nloc; k++) conc[k] = PetscRealPart(ya[f->cellof[k]]);
  PetscCall(ParticlesRestoreField(f->p, PARTICLE_CONC, &conc));
  PetscCall(VecRestoreArrayRead(y, &ya));
  PetscFunctionReturn(0);
}

static PetscErrorCode FitMult(Mat K, Vec y, Vec out)
{
  FitCtx            *f;
  const PetscScalar *ya;
  PetscScalar       *oa;
  PetscInt           n;

  PetscFunctionBeginUser;
  PetscCall(MatShellGetContext(K, &f));
  PetscCall(FitSetConcentration(f, y));
  PetscCall(InterpP2G(f->in, f->g, f->p, PETSC_FALSE, f->cell, NULL));
  PetscCall(VecStrideGather(f->cell, 2, out, INSERT_VALUES)); /* the N slot of CellField */
  PetscCall(VecGetLocalSize(out, &n));
  PetscCall(VecGetArrayRead(y, &ya));
  PetscCall(VecGetArray(out, &oa));
  for (PetscInt c = 0; c < n; c++)
    if (!f->has[c]) oa[c] = ya[c];
  PetscCall(VecRestoreArray(out, &oa));
  PetscCall(VecRestoreArrayRead(y, &ya));
  PetscFunctionReturn(0);
}

PetscErrorCode InterpFitInitial(Interp in, Grid g, Particles p)
{
  FitCtx             f = {in, g, p, NULL, NULL, 0, NULL, NULL};
  DMDALocalInfo      info;
  Mat                K;
  KSP                ksp;
  Vec                y, target, r;
  PetscReal         *x, *conc, *hi, *m, *dens, *den0, lo[2] = {PETSC_MAX_REAL, PETSC_MAX_REAL}, glo[2], rho_i;
  PetscBool          fit;
  PetscInt           n;
  KSPConvergedReason reason;

  PetscFunctionBeginUser;
  in->fit_status = INIT_FIT_NONE;
  PetscCall(ParticlesGetInitialField(p, NULL, &fit));
  PetscCall(ParticlesGetIceDensity(p, &rho_i));
  if (!fit || !ParticlesInitCellwise(p)) PetscFunctionReturn(0);
  PetscCall(DMDACreateCompatibleDMDA(g->dac, 1, &f.da1));
  PetscCall(DMDAGetLocalInfo(f.da1, &info));
  PetscCall(DMCreateGlobalVector(g->dac, &f.cell));
  PetscCall(DMCreateGlobalVector(f.da1, &y));
  PetscCall(VecDuplicate(y, &target));
  PetscCall(VecDuplicate(y, &r));
  PetscCall(ParticlesGetLocalSize(p, &f.nloc));
  PetscCall(PetscMalloc1(f.nloc, &f.cellof));
  PetscCall(PetscCalloc1(info.xm * info.ym, &f.has));
  PetscCall(ParticlesGetField(p, PARTICLE_COOR, NULL, &x));
  for (PetscInt k = 0; k < f.nloc; k++) {
    PetscInt ci, cj;
    GridCellOf(g, x[2 * k], x[2 * k + 1], &ci, &cj);
    PetscCheck(
        ci >= info.xs && ci < info.xs + info.xm && cj >= info.ys && cj < info.ys + info.ym, PETSC_COMM_SELF, PETSC_ERR_PLIB,
        "Initial particle %" PetscInt_FMT " lies in cell (%" PetscInt_FMT ", %" PetscInt_FMT "), which this rank does not own", k,
        ci, cj);
    f.cellof[k]        = (cj - info.ys) * info.xm + ci - info.xs;
    f.has[f.cellof[k]] = PETSC_TRUE;
  }
  PetscCall(ParticlesRestoreField(p, PARTICLE_COOR, &x));
  {
    PetscScalar *t;
    PetscCall(VecGetArray(target, &t));
    for (PetscInt j = info.ys; j < info.ys + info.ym; j++)
      for (PetscInt i = info.xs; i < info.xs + info.xm; i++)
        t[(j - info.ys) * info.xm + i - info.xs] = ParticlesInitConcentration(p, g, i, j);
    PetscCall(VecRestoreArray(target, &t));
  }
  /* the misfit of the cell values themselves, for the summary */
  PetscCall(MatCreateShell(in->comm, info.xm * info.ym, info.xm * info.ym, PETSC_DETERMINE, PETSC_DETERMINE, &f, &K));
  PetscCall(MatShellSetOperation(K, MATOP_MULT, (void (*)(void))FitMult));
  PetscCall(MatMult(K, target, r));
  PetscCall(VecAXPY(r, -1.0, target));
  PetscCall(VecNorm(r, NORM_INFINITY, &in->fit_misfit0));

  PetscCall(KSPCreate(in->comm, &ksp));
  PetscCall(KSPSetOptionsPrefix(ksp, "ice_init_fit_"));
  PetscCall(KSPSetOperators(ksp, K, K));
  PetscCall(KSPSetType(ksp, KSPGMRES));
  PetscCall(KSPGMRESSetRestart(ksp, 100));
  PetscCall(KSPSetTolerances(ksp, 1e-15, 0.0, PETSC_DEFAULT, 500));
  {
    PC pc;
    PetscCall(KSPGetPC(ksp, &pc));
    PetscCall(PCSetType(pc, PCNONE));
  }
  PetscCall(KSPSetInitialGuessNonzero(ksp, PETSC_TRUE));
  PetscCall(KSPSetFromOptions(ksp));
  PetscCall(VecCopy(target, y));
  PetscCall(KSPSolve(ksp, target, y));
  PetscCall(KSPGetConvergedReason(ksp, &reason));
  PetscCall(KSPGetIterationNumber(ksp, &in->fit_its));
  in->fit_converged = (PetscBool)(reason > 0);
  PetscCall(MatMult(K, y, r));
  PetscCall(VecAXPY(r, -1.0, target));
  PetscCall(VecNorm(r, NORM_INFINITY, &in->fit_misfit));

  /* the smallest fitted value, and the margin to 1, over the cells with particles */
  {
    const PetscScalar *ya;
    PetscCall(VecGetLocalSize(y, &n));
    PetscCall(VecGetArrayRead(y, &ya));
    for (PetscInt c = 0; c < n; c++)
      if (f.has[c]) {
        lo[0] = PetscMin(lo[0], PetscRealPart(ya[c]));
        lo[1] = PetscMin(lo[1], 1.0 - PetscRealPart(ya[c]));
      }
    PetscCall(VecRestoreArrayRead(y, &ya));
  }
  PetscCall(MPIU_Allreduce(lo, glo, 2, MPIU_REAL, MPIU_MIN, in->comm));
  in->fit_min = glo[0];
  in->fit_max = 1.0 - glo[1];
  if (reason > 0 && glo[0] > 0 && glo[1] >= 0 && in->fit_misfit < in->fit_misfit0) {
    in->fit_status = INIT_FIT_FITTED;
  } else {
    in->fit_status = INIT_FIT_REJECTED; /* the particles keep the cell values */
    PetscCall(PetscInfo(NULL,
                        "-ice_init_fit: not used (KSP reason %s, fitted N in [%g, %g]); the particles keep the cell values\n",
                        KSPConvergedReasons[reason], (double)in->fit_min, (double)in->fit_max));
    PetscCall(VecCopy(target, y));
    in->fit_misfit = in->fit_misfit0;
  }
  /* the particles' mass and density follow their concentration, at the area each was seeded with */
  PetscCall(FitSetConcentration(&f, y));
  PetscCall(ParticlesGetField(p, PARTICLE_CONC, NULL, &conc));
  PetscCall(ParticlesGetField(p, PARTICLE_HI, NULL, &hi));
  PetscCall(ParticlesGetField(p, PARTICLE_MASS, NULL, &m));
  PetscCall(ParticlesGetField(p, PARTICLE_DENS, NULL, &dens));
  PetscCall(ParticlesGetField(p, PARTICLE_DEN0, NULL, &den0));
  for (PetscInt k = 0; k < f.nloc; k++) {
    PetscReal area = m[k] / dens[k];
    dens[k] = den0[k] = rho_i * conc[k] * hi[k];
    m[k]              = dens[k] * area;
  }
  PetscCall(ParticlesRestoreField(p, PARTICLE_DEN0, &den0));
  PetscCall(ParticlesRestoreField(p, PARTICLE_DENS, &dens));
  PetscCall(ParticlesRestoreField(p, PARTICLE_MASS, &m));
  PetscCall(ParticlesRestoreField(p, PARTICLE_HI, &hi));
  PetscCall(ParticlesRestoreField(p, PARTICLE_CONC, &conc));
  PetscCall(ParticlesRecount(p));

  PetscCall(KSPDestroy(&ksp));
  PetscCall(MatDestroy(&K));
  PetscCall(VecDestroy(&r));
  PetscCall(VecDestroy(&target));
  PetscCall(VecDestroy(&y));
  PetscCall(VecDestroy(&f.cell));
  PetscCall(DMDestroy(&f.da1));
  PetscCall(PetscFree(f.has));
  PetscCall(PetscFree(f.cellof));
  PetscFunctionReturn(0);
}
