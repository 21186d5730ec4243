#include "output.h"
#include "options.h"
#include "log.h"
#include <petscviewerhdf5.h>

PetscErrorCode OutputCreate(MPI_Comm comm, Output *output)
{
  Output o;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&o));
  o->comm      = comm;
  o->interval  = 0.0;
  o->particles = PETSC_TRUE;
  o->enabled   = PETSC_TRUE;
  PetscCall(PetscStrcpy(o->prefix, "icepic"));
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
  PetscCall(PetscOptionsBool("-fields", "Write the HDF5 fields and XDMF index (else only the JSON summary)", NULL, o->enabled,
                             &o->enabled, NULL));
  PetscCall(PetscOptionsBool("-particles", "Write particle fields at each output step", NULL, o->particles, &o->particles, NULL));
  PetscOptionsEnd();
  PetscCall(OptionsCheckReal(o->comm, "output_interval", "s", o->interval, 0.0, 1e10, RANGE_CLOSED));
  /* a missing output directory is reported now, not after the run */
  {
    char     *slash;
    PetscBool isdir = PETSC_TRUE;
    PetscCall(PetscStrcpy(dir, o->prefix));
    PetscCall(PetscStrrchr(dir, '/', &slash));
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

PetscErrorCode OutputSetUp(Output o, Grid g)
{
  char name[PETSC_MAX_PATH_LEN + 8];

  PetscFunctionBeginUser;
  o->next_time = 0.0;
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
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s.h5", o->prefix));
  PetscCall(PetscViewerHDF5Open(o->comm, name, FILE_MODE_WRITE, &o->h5));
  PetscCall(PetscViewerHDF5WriteAttribute(o->h5, "/", "nx", PETSC_INT, &g->nx));
  PetscCall(PetscViewerHDF5WriteAttribute(o->h5, "/", "ny", PETSC_INT, &g->ny));
  PetscCall(PetscViewerHDF5WriteAttribute(o->h5, "/", "dx", PETSC_REAL, &g->dx));
  PetscCall(PetscViewerHDF5WriteAttribute(o->h5, "/", "dy", PETSC_REAL, &g->dy));
  PetscCall(PetscViewerHDF5WriteAttribute(o->h5, "/", "lx", PETSC_REAL, &g->lx));
  PetscCall(PetscViewerHDF5WriteAttribute(o->h5, "/", "ly", PETSC_REAL, &g->ly));
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteXDMF(Output o, Grid g)
{
  char        name[PETSC_MAX_PATH_LEN + 8], h5name[PETSC_MAX_PATH_LEN + 8];
  FILE       *fp;
  const char *base, *cell[] = {"h", "hi", "N", "M", "uc", "vc"};
  char       *slash;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s.xmf", o->prefix));
  PetscCall(PetscSNPrintf(h5name, sizeof(h5name), "%s.h5", o->prefix));
  PetscCall(PetscStrrchr(h5name, '/', &slash));
  base = slash; /* the XDMF file sits beside the HDF5 file */
  PetscCall(PetscFOpen(o->comm, name, "w", &fp));
  PetscCall(PetscFPrintf(o->comm, fp, "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"));
  PetscCall(PetscFPrintf(
      o->comm, fp, "<Topology Name=\"T\" TopologyType=\"2DCoRectMesh\" Dimensions=\"%" PetscInt_FMT " %" PetscInt_FMT "\"/>\n",
      g->ny + 1, g->nx + 1));
  PetscCall(PetscFPrintf(
      o->comm, fp,
      "<Geometry Name=\"G\" GeometryType=\"ORIGIN_DXDY\">\n<DataItem Dimensions=\"2\" Format=\"XML\">0 0</DataItem>\n"
      "<DataItem Dimensions=\"2\" Format=\"XML\">%.17g %.17g</DataItem>\n</Geometry>\n",
      (double)g->dy, (double)g->dx));
  PetscCall(PetscFPrintf(o->comm, fp, "<Grid Name=\"ice\" GridType=\"Collection\" CollectionType=\"Temporal\">\n"));
  for (PetscInt k = 0; k < o->count; k++) {
    PetscCall(
        PetscFPrintf(o->comm, fp, "<Grid Name=\"step%" PetscInt_FMT "\"><Time Value=\"%.17g\"/>\n", k, (double)o->times[k]));
    PetscCall(PetscFPrintf(
        o->comm, fp, "<Topology Reference=\"/Xdmf/Domain/Topology[1]\"/><Geometry Reference=\"/Xdmf/Domain/Geometry[1]\"/>\n"));
    for (PetscInt a = 0; a < 6; a++)
      PetscCall(PetscFPrintf(o->comm, fp,
                             "<Attribute Name=\"%s\" Center=\"Cell\"><DataItem ItemType=\"HyperSlab\" Dimensions=\"%" PetscInt_FMT
                             " %" PetscInt_FMT "\">"
                             "<DataItem Dimensions=\"3 3\" Format=\"XML\">%" PetscInt_FMT " 0 0 1 1 1 1 %" PetscInt_FMT
                             " %" PetscInt_FMT "</DataItem>"
                             "<DataItem Dimensions=\"%" PetscInt_FMT " %" PetscInt_FMT " %" PetscInt_FMT
                             "\" NumberType=\"Float\" Precision=\"8\" "
                             "Format=\"HDF\">%s:/fields/%s</DataItem></DataItem></Attribute>\n",
                             cell[a], g->ny, g->nx, k, g->ny, g->nx, o->count, g->ny, g->nx, base, cell[a]));
    PetscCall(PetscFPrintf(o->comm, fp, "</Grid>\n"));
  }
  PetscCall(PetscFPrintf(o->comm, fp, "</Grid>\n</Domain>\n</Xdmf>\n"));
  PetscCall(PetscFClose(o->comm, fp));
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

PetscErrorCode OutputWrite(Output o, Grid g, Particles p, Vec cell, Vec U, PetscReal rho_i, PetscReal t)
{
  const char   *names[] = {"M", "hi", "N"};
  FaceField   **u;
  Vec           lu;
  PetscScalar **su, **sv, **uc, **vc;
  PetscInt      xs, ys, xm, ym;
  char          group[64];

  PetscFunctionBeginUser;
  if (!o->enabled) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(EV_OUTPUT, 0, 0, 0, 0));
  if (o->count == o->ntimes_alloc) {
    PetscReal *nt;
    o->ntimes_alloc = 2 * o->ntimes_alloc + 16;
    PetscCall(PetscMalloc1(o->ntimes_alloc, &nt));
    if (o->count) PetscCall(PetscArraycpy(nt, o->times, o->count));
    PetscCall(PetscFree(o->times));
    o->times = nt;
  }
  o->times[o->count] = t;

  PetscCall(PetscViewerHDF5PushGroup(o->h5, "/fields"));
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
  PetscCall(PetscViewerHDF5PopTimestepping(o->h5));
  PetscCall(PetscViewerHDF5WriteAttribute(o->h5, NULL, "time_last", PETSC_REAL, &t));
  PetscCall(PetscViewerHDF5PopGroup(o->h5));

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
    PetscCall(PetscViewerHDF5WriteAttribute(o->h5, NULL, "time", PETSC_REAL, &t));
    PetscCall(PetscViewerHDF5PopGroup(o->h5));
  }
  o->count++;
  PetscCall(PetscViewerFlush(o->h5));
  PetscCall(WriteXDMF(o, g));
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
  PetscCall(PetscViewerHDF5PushGroup(o->h5, group));
  if (!steady) {
    PetscCall(PetscViewerHDF5PushTimestepping(o->h5));
    PetscCall(PetscViewerHDF5SetTimestep(o->h5, o->count - 1));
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
  PetscFunctionBeginUser;
  if (o->enabled) PetscCall(WriteRank0(o, group, name, n, 1, v, steady));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWriteTable(Output o, const char group[], const char name[], PetscInt nrows, PetscInt ncols,
                                const PetscReal v[])
{
  PetscFunctionBeginUser;
  if (o->enabled) PetscCall(WriteRank0(o, group, name, nrows * ncols, ncols, v, PETSC_TRUE));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputDestroy(Output *output)
{
  Output o = *output;

  PetscFunctionBeginUser;
  if (!o) PetscFunctionReturn(0);
  PetscCall(PetscViewerDestroy(&o->h5));
  PetscCall(VecDestroy(&o->s));
  PetscCall(VecDestroy(&o->su));
  PetscCall(VecDestroy(&o->sv));
  PetscCall(VecDestroy(&o->uc));
  PetscCall(VecDestroy(&o->vc));
  PetscCall(DMDestroy(&o->dascalar));
  PetscCall(DMDestroy(&o->daU));
  PetscCall(DMDestroy(&o->daV));
  PetscCall(PetscFree(o->times));
  PetscCall(PetscFree(o));
  *output = NULL;
  PetscFunctionReturn(0);
}

PetscErrorCode OutputJSONOpen(Output o, JSONWriter *w)
{
  char        name[PETSC_MAX_PATH_LEN + 8];
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  w->fp    = NULL;
  w->first = PETSC_TRUE;
  PetscCallMPI(MPI_Comm_rank(o->comm, &rank));
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s.json", o->prefix));
  if (rank == 0) {
    w->fp = fopen(name, "w");
    PetscCheck(w->fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot write the run summary %s", name);
    fprintf(w->fp, "{");
  }
  PetscFunctionReturn(0);
}

static void JSONKey(JSONWriter *w, const char key[])
{
  fprintf(w->fp, "%s\n  \"%s\": ", w->first ? "" : ",", key);
  w->first = PETSC_FALSE;
}

PetscErrorCode OutputJSONInt(JSONWriter *w, const char key[], PetscInt v)
{
  PetscFunctionBeginUser;
  if (w->fp) {
    JSONKey(w, key);
    fprintf(w->fp, "%" PetscInt_FMT, v);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode OutputJSONReal(JSONWriter *w, const char key[], PetscReal v)
{
  PetscFunctionBeginUser;
  if (w->fp) {
    JSONKey(w, key);
    if (PetscIsInfOrNanReal(v))
      fprintf(w->fp, "null");
    else
      fprintf(w->fp, "%.17g", (double)v);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode OutputJSONString(JSONWriter *w, const char key[], const char v[])
{
  PetscFunctionBeginUser;
  if (w->fp) {
    JSONKey(w, key);
    fprintf(w->fp, "\"%s\"", v);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode OutputJSONClose(JSONWriter *w)
{
  PetscFunctionBeginUser;
  if (w->fp) {
    fprintf(w->fp, "\n}\n");
    fclose(w->fp);
  }
  w->fp = NULL;
  PetscFunctionReturn(0);
}
