/* Checkpoint and restart (checkpoint.h). A checkpoint holds what the next step reads: every particle field in each
 * rank's order (so that a restart on the same ranks sums the kernels in the same order, bitwise), the face
 * velocities, the tide model's state, the step count, time and the counters of the summary, and the options, so that
 * a restart can refuse a change of physics. Everything else (the cell fields, the force scales) is computed from
 * these exactly as the continuous run computes it. */
#include "icepic_impl.h"
#include "checkpoint_impl.h"
#include "log.h"
#include <petscviewerhdf5.h>
#include <errno.h>
#include <stdlib.h>
#include <unistd.h>
#include <stdint.h>
#include <string.h>
#include "files.h"
#include "options.h"

#define CHECKPOINT_FORMAT                                                                                                        \
  6 /* 2: the inner solvers' iterations; 3: density0 is the SPH sum at the start for SPH; 4: the run's peaks and wall time, the writing run's output prefix; 5: an EVP run's steps (evp_steps_recorded, evp_steps); 6: the
        last step's start and length for -momentum_initial_guess (guess_dt_last, guess_last) */

/* A checkpoint that writes only when asked: for a run given none that is interrupted, and the base of the others. */
/* The prefix as an absolute path, its folder resolved (links, "..") where it exists: two spellings of one prefix compare
 * equal. */
static void AbsolutePrefix(const char prefix[], char out[], size_t n)
{
  char        dir[PETSC_MAX_PATH_LEN] = ".", *real;
  const char *slash = strrchr(prefix, '/'), *base = slash ? slash + 1 : prefix;

  if (slash) snprintf(dir, sizeof(dir), "%.*s", slash == prefix ? 1 : (int)(slash - prefix), prefix);
  real = realpath(dir, NULL);
  if (real)
    snprintf(out, n, "%s/%s", strcmp(real, "/") ? real : "", base);
  else
    snprintf(out, n, "%s", prefix);
  free(real);
}

PetscErrorCode CheckpointCreateForced(MPI_Comm comm, const char prefix[], Checkpoint *ckpt)
{
  PetscFunctionBeginUser;
  PetscCall(PetscNew(ckpt));
  AbsolutePrefix(prefix, (*ckpt)->prefix, sizeof((*ckpt)->prefix));
  (*ckpt)->comm      = comm;
  (*ckpt)->next      = PETSC_MAX_REAL;
  (*ckpt)->time_last = -1;
  PetscCall(PetscSNPrintf((*ckpt)->path, sizeof((*ckpt)->path), "%s_checkpoint.h5", prefix));
  PetscFunctionReturn(0);
}

PetscErrorCode CheckpointCreate(MPI_Comm comm, const char prefix[], Checkpoint *ckpt)
{
  PetscReal interval                    = 0;
  PetscInt  keep                        = 0;
  PetscBool inexact                     = PETSC_FALSE;
  char      restart[PETSC_MAX_PATH_LEN] = "";
  PetscBool set_i, set_r;

  PetscFunctionBeginUser;
  *ckpt = NULL;
  PetscOptionsBegin(comm, NULL, "Checkpoint and restart", NULL);
  PetscCall(PetscOptionsReal("-checkpoint_interval",
                             "Simulated time between checkpoints (s), in [0, 1e10]; 0: none. The latest is kept in "
                             "<output_prefix>_checkpoint.h5, written through a temporary name, and one more at the end",
                             NULL, interval, &interval, &set_i));
  PetscCall(PetscOptionsString("-restart_file", "Continue from this checkpoint (a <output_prefix>_checkpoint.h5)", NULL, restart,
                               restart, sizeof(restart), &set_r));
  PetscCall(OptionsBool("-restart_inexact",
                        "Restart even an integrator whose state the checkpoint does not hold (-ts_type bdf, an adaptive step): "
                        "the run goes on from the saved time and velocity, not to the bit",
                        NULL, inexact, &inexact, NULL));
  PetscCall(PetscOptionsInt("-checkpoint_keep",
                            "Keep the last N checkpoints (checkpoints), each also under its simulated time, "
                            "<output_prefix>_checkpoint_t<seconds>.h5, as CICE keeps dated restarts, in [0, 10000]; 0: only "
                            "the latest, <output_prefix>_checkpoint.h5",
                            NULL, keep, &keep, NULL));
  PetscOptionsEnd();
  PetscCall(OptionsCheckReal(comm, "checkpoint_interval", "s", interval, 0.0, 1e10, RANGE_CLOSED));
  PetscCall(OptionsCheckInt(comm, "checkpoint_keep", keep, 0, 10000));
  PetscCheck(!keep || interval > 0, comm, PETSC_ERR_ARG_INCOMP,
             "Option -checkpoint_keep %" PetscInt_FMT " needs -checkpoint_interval", keep);
  if (interval == 0 && !(set_r && restart[0])) PetscFunctionReturn(0);
  if (set_r && restart[0]) PetscCall(OptionsCheckFileReadable(comm, "restart_file", restart));
  PetscCall(CheckpointCreateForced(comm, prefix, ckpt));
  (*ckpt)->interval = interval;
  (*ckpt)->keep     = keep;
  (*ckpt)->inexact  = inexact;
  if (keep) PetscCall(PetscCalloc1(keep + 1, &(*ckpt)->kept));
  if (interval > 0) (*ckpt)->next = interval;
  PetscCall(PetscStrncpy((*ckpt)->restart, restart, sizeof((*ckpt)->restart)));
  PetscFunctionReturn(0);
}

PetscErrorCode CheckpointDestroy(Checkpoint *ckpt)
{
  PetscFunctionBeginUser;
  if (*ckpt && (*ckpt)->kept) {
    for (PetscInt k = 0; k < (*ckpt)->nkept; k++) PetscCall(PetscFree((*ckpt)->kept[k]));
    PetscCall(PetscFree((*ckpt)->kept));
  }
  PetscCall(PetscFree(*ckpt));
  PetscFunctionReturn(0);
}

/* Writes a particle field through a plain vector over the swarm's own storage (a swarm's vectors would be written
 * as a time series). */
static PetscErrorCode WriteParticleField(MPI_Comm comm, Particles p, const char name[], PetscViewer h5)
{
  PetscInt   nloc, bs;
  PetscReal *a;
  Vec        v;

  PetscFunctionBeginUser;
  PetscCall(ParticlesGetLocalSize(p, &nloc));
  PetscCall(ParticlesGetFieldByName(p, name, &bs, &a));
  PetscCall(VecCreateMPIWithArray(comm, bs, bs * nloc, PETSC_DECIDE, a, &v));
  PetscCall(PetscObjectSetName((PetscObject)v, name));
  PetscCall(VecView(v, h5));
  PetscCall(VecDestroy(&v));
  PetscCall(ParticlesRestoreFieldByName(p, name, &a));
  PetscFunctionReturn(0);
}

/* The run's scalar state that a checkpoint carries: one list, for writing and for reading, which each module makes of
 * its own (its StateItems()); the driver's are the step count, the time, the wall time so far and the upwind
 * transport's loss. */
static PetscErrorCode StateScalars(IcePIC ip, StateItem s[STATE_ITEMS_MAX], PetscInt *n)
{
  PetscFunctionBeginUser;
  *n = 0;
  PetscCall(StateItemAdd(s, n, "steps", PETSC_INT, &ip->steps));
  PetscCall(StateItemAdd(s, n, "time", PETSC_REAL, &ip->time));
  PetscCall(StateItemAdd(s, n, "wall_time", PETSC_REAL, &ip->wall_ckpt));
  PetscCall(MomentumStateItems(ip->momentum, s, n));
  PetscCall(DiagnosticsStateItems(ip->diag, s, n));
  PetscCall(ParticlesStateItems(ip->particles, s, n));
  PetscCall(StateItemAdd(s, n, "upwind_lost", PETSC_REAL, &ip->upwind_lost));
  PetscCall(RidgingStateItems(ip->ridging, s, n));
  PetscCall(TideStateItems(ip->tide, s, n));
  PetscFunctionReturn(0);
}

/* A checksum of a dataset that does not depend on the order of its values or the ranks that hold them: the sum, modulo
 * 2^64, of a hash of each value's bits with its place in its block (x or y of a position). */
static uint64_t ValueHash(const PetscReal *a, PetscInt n, PetscInt bs)
{
  uint64_t s = 0;
  for (PetscInt k = 0; k < n; k++) {
    uint64_t z;
    memcpy(&z, &a[k], sizeof(z));
    z += 0x9E3779B97F4A7C15ull * (uint64_t)(k % bs + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    s += z ^ (z >> 31);
  }
  return s;
}

/* The checksums of the particle fields (in ParticlesGetStateFields()' order) and of the face velocities, as hex text;
 * the name of each (the velocities' last, "U"). */
static PetscErrorCode StateChecksums(IcePIC ip, PetscInt *nf, const char *names[], char sums[][24])
{
  Particles          p = ip->particles;
  unsigned long long loc[PARTICLE_STATE_FIELDS_MAX + 1], glob[PARTICLE_STATE_FIELDS_MAX + 1];
  PetscInt           nloc, nu, n;
  const char *const *fields;
  const PetscScalar *u;
  Vec                U;

  PetscFunctionBeginUser;
  PetscCall(ParticlesGetLocalSize(p, &nloc));
  PetscCall(ParticlesGetStateFields(p, &n, &fields));
  for (PetscInt f = 0; f < n; f++) {
    PetscInt   bs;
    PetscReal *a;
    PetscCall(ParticlesGetFieldByName(p, fields[f], &bs, &a));
    loc[f] = ip->transport == TRANSPORT_UPWIND ? 0 : (unsigned long long)ValueHash(a, bs * nloc, bs);
    PetscCall(ParticlesRestoreFieldByName(p, fields[f], &a));
    names[f] = fields[f];
  }
  PetscCall(MomentumGetVelocity(ip->momentum, &U));
  PetscCall(VecGetLocalSize(U, &nu));
  PetscCall(VecGetArrayRead(U, &u));
  loc[n]   = (unsigned long long)ValueHash(u, nu, 1);
  names[n] = "U";
  PetscCall(VecRestoreArrayRead(U, &u));
  PetscCallMPI(MPI_Allreduce(loc, glob, (PetscMPIInt)(n + 1), MPI_UNSIGNED_LONG_LONG, MPI_SUM, ip->comm));
  for (PetscInt f = 0; f <= n; f++) PetscCall(PetscSNPrintf(sums[f], 24, "%016llx", glob[f]));
  *nf = n + 1;
  PetscFunctionReturn(0);
}

/* A checkpoint read back must be the one written: its datasets' checksums, and the state in its physical ranges. */
static PetscErrorCode CheckConsistent(IcePIC ip, PetscViewer h5)
{
  const char *file = ip->checkpoint->restart;
  char        sums[PARTICLE_STATE_FIELDS_MAX + 1][24];
  const char *names[PARTICLE_STATE_FIELDS_MAX + 1];
  PetscInt    nsums;
  Particles   p = ip->particles;
  PetscReal   mass0;

  PetscFunctionBeginUser;
  PetscCall(DiagnosticsGetMass(ip->diag, &mass0, NULL));
  PetscCheck(ip->time >= 0 && ip->steps >= 0 && mass0 > 0, ip->comm, PETSC_ERR_FILE_UNEXPECTED,
             "Option -restart_file %s: time %g s, %" PetscInt_FMT " steps and initial mass %g kg are not a run's state", file,
             (double)ip->time, ip->steps, (double)mass0);
  PetscCall(StateChecksums(ip, &nsums, names, sums));
  for (PetscInt f = 0; f < nsums; f++) {
    char      name[64], *saved = NULL;
    PetscBool same;
    PetscCall(PetscSNPrintf(name, sizeof(name), "checksum_%s", names[f]));
    PetscCall(PetscViewerHDF5ReadAttribute(h5, "/", name, PETSC_STRING, NULL, &saved));
    PetscCall(PetscStrcmp(saved, sums[f], &same));
    PetscCheck(same, ip->comm, PETSC_ERR_FILE_UNEXPECTED,
               "Option -restart_file %s: its dataset %s does not match the checksum written with it (%s, read back %s): the "
               "file was changed or damaged after it was written",
               file, names[f], saved, sums[f]);
    PetscCall(PetscFree(saved));
  }
  if (ip->transport != TRANSPORT_UPWIND) {
    PetscInt   nloc, bad = 0, gbad;
    PetscReal *x, *m, *d, *h, *hi, *N, mass = 0, gmass, lost;
    PetscCall(ParticlesGetMass(p, NULL, &lost));
    PetscCall(ParticlesGetLocalSize(p, &nloc));
    PetscCall(ParticlesGetField(p, PARTICLE_COOR, NULL, &x));
    PetscCall(ParticlesGetField(p, PARTICLE_MASS, NULL, &m));
    PetscCall(ParticlesGetField(p, PARTICLE_DENS, NULL, &d));
    PetscCall(ParticlesGetField(p, PARTICLE_H0, NULL, &h));
    PetscCall(ParticlesGetField(p, PARTICLE_HI, NULL, &hi));
    PetscCall(ParticlesGetField(p, PARTICLE_CONC, NULL, &N));
    for (PetscInt k = 0; k < nloc; k++) {
      bad += !(m[k] > 0 && d[k] > 0 && h[k] > 0 && hi[k] > 0 && N[k] >= 0 && N[k] <= 1 + 1e-12 && x[2 * k] >= 0 &&
               x[2 * k] <= ip->grid->lx && x[2 * k + 1] >= 0 && x[2 * k + 1] <= ip->grid->ly && !PetscIsInfOrNanReal(m[k]));
      mass += m[k];
    }
    PetscCall(ParticlesRestoreField(p, PARTICLE_CONC, &N));
    PetscCall(ParticlesRestoreField(p, PARTICLE_HI, &hi));
    PetscCall(ParticlesRestoreField(p, PARTICLE_H0, &h));
    PetscCall(ParticlesRestoreField(p, PARTICLE_DENS, &d));
    PetscCall(ParticlesRestoreField(p, PARTICLE_MASS, &m));
    PetscCall(ParticlesRestoreField(p, PARTICLE_COOR, &x));
    PetscCall(MPIU_Allreduce(&bad, &gbad, 1, MPIU_INT, MPI_SUM, ip->comm));
    PetscCall(MPIU_Allreduce(&mass, &gmass, 1, MPIU_REAL, MPIU_SUM, ip->comm));
    PetscCheck(!gbad, ip->comm, PETSC_ERR_FILE_UNEXPECTED,
               "Option -restart_file %s: %" PetscInt_FMT " particles have a mass, density, smoothing length or thickness not "
               "above 0, a concentration outside [0, 1] or a place outside the domain",
               file, gbad);
    /* the ice the checkpoint's run held: its initial mass less what left through open sides */
    PetscCheck(PetscAbsReal(gmass - (mass0 - lost)) <= 1e-10 * mass0, ip->comm, PETSC_ERR_FILE_UNEXPECTED,
               "Option -restart_file %s: its particles hold %.10g kg where its run held %.10g kg (initial %.10g kg less %.10g "
               "kg through open sides)",
               file, (double)gmass, (double)(mass0 - lost), (double)mass0, (double)lost);
  }
  PetscFunctionReturn(0);
}

#define ATTR_INT(name, v) PetscCall(PetscViewerHDF5WriteAttribute(h5, "/", name, PETSC_INT, &(v)))
#define ATTR_REAL(name, v) PetscCall(PetscViewerHDF5WriteAttribute(h5, "/", name, PETSC_REAL, &(v)))

/* The checkpoint's contents, into the file tmp. */
static PetscErrorCode WriteFile(IcePIC ip, const char tmp[])
{
  Momentum    m = ip->momentum;
  PetscViewer h5;
  char       *opts;
  PetscMPIInt size, rank;
  PetscInt    format = CHECKPOINT_FORMAT, nloc, ranks, snes_its, ksp_its;
  Vec         counts, U, cell0;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(ip->comm, &size));
  PetscCallMPI(MPI_Comm_rank(ip->comm, &rank));
  PetscCall(PetscViewerHDF5Open(ip->comm, tmp, FILE_MODE_WRITE, &h5));
  ranks = size;
  PetscCall(MomentumIterations(m, PETSC_FALSE, &snes_its, &ksp_its)); /* the inner solvers' are a state scalar */
  ip->wall_ckpt = ip->wall_prior + (MPI_Wtime() - ip->wall0);
  ATTR_INT("format", format);
  ATTR_INT("ranks", ranks);
  PetscCall(PetscViewerHDF5WriteAttribute(h5, "/", "output_prefix", PETSC_STRING, ip->checkpoint->prefix));
  {
    StateItem st[STATE_ITEMS_MAX];
    PetscInt  n;
    PetscReal ts_time = ip->time; /* the integrator's own sum of its steps, which may differ from the run's in the last bit */
    PetscCall(StateScalars(ip, st, &n));
    for (PetscInt k = 0; k < n; k++) PetscCall(PetscViewerHDF5WriteAttribute(h5, "/", st[k].name, st[k].type, st[k].v));
    PetscCall(MomentumGetTSTime(m, &ts_time));
    ATTR_REAL("ts_time", ts_time);
  }
  ATTR_INT("snes_iterations", snes_its);
  ATTR_INT("ksp_iterations", ksp_its);
  PetscCall(PetscOptionsGetAll(NULL, &opts));
  PetscCall(PetscViewerHDF5WriteAttribute(h5, "/", "options", PETSC_STRING, opts));
  PetscCall(PetscFree(opts));
  PetscCall(OptionsRecordString(&opts, CheckpointOptionMayChange)); /* what a restart may change is not kept */
  PetscCall(PetscViewerHDF5WriteAttribute(h5, "/", "option_values", PETSC_STRING, opts));
  PetscCall(PetscFree(opts));
  {
    char        sums[PARTICLE_STATE_FIELDS_MAX + 1][24];
    const char *names[PARTICLE_STATE_FIELDS_MAX + 1];
    PetscInt    nsums;
    PetscCall(StateChecksums(ip, &nsums, names, sums));
    for (PetscInt f = 0; f < nsums; f++) {
      char name[64];
      PetscCall(PetscSNPrintf(name, sizeof(name), "checksum_%s", names[f]));
      PetscCall(PetscViewerHDF5WriteAttribute(h5, "/", name, PETSC_STRING, sums[f]));
    }
  }
  PetscCall(MomentumGetVelocity(m, &U));
  PetscCall(PetscObjectSetName((PetscObject)U, "U"));
  PetscCall(VecView(U, h5));
  {
    Vec sc, sk, steps; /* -momentum_solver mevp's relaxed stresses, and its steps' VP residuals */
    PetscCall(MomentumEVPStressVectors(m, &sc, &sk));
    if (sc) PetscCall(VecView(sc, h5));
    if (sk) PetscCall(VecView(sk, h5));
    PetscCall(MomentumEVPSeriesVector(m, &steps)); /* for the summary of the whole run */
    if (steps) PetscCall(VecView(steps, h5));
    PetscCall(VecDestroy(&steps));
  }
  {
    Vec last; /* the next step's extrapolation reads it */
    PetscCall(MomentumGuessVector(m, &last));
    if (last) PetscCall(VecView(last, h5));
  }
  if (ip->tide) {
    Vec X;
    PetscCall(TideGetState(ip->tide, NULL, &X));
    PetscCall(PetscObjectSetName((PetscObject)X, "tide_X"));
    PetscCall(VecView(X, h5));
  }
  PetscCall(DiagnosticsGetStart(ip->diag, &cell0));
  if (cell0) {
    PetscCall(PetscObjectSetName((PetscObject)cell0, "cell0"));
    PetscCall(VecView(cell0, h5));
  }
  if (ip->transport == TRANSPORT_UPWIND) { /* the Eulerian baseline's state is its cell fields */
    PetscCall(PetscObjectSetName((PetscObject)ip->cell, "cell"));
    PetscCall(VecView(ip->cell, h5));
  }
  /* each rank's particle count, then every field in each rank's order */
  PetscCall(ParticlesGetLocalSize(ip->particles, &nloc));
  PetscCall(VecCreateMPI(ip->comm, 1, PETSC_DETERMINE, &counts));
  PetscCall(VecSetValue(counts, rank, (PetscScalar)nloc, INSERT_VALUES));
  PetscCall(VecAssemblyBegin(counts));
  PetscCall(VecAssemblyEnd(counts));
  PetscCall(PetscObjectSetName((PetscObject)counts, "counts"));
  PetscCall(PetscViewerHDF5PushGroup(h5, "/particles"));
  PetscCall(VecView(counts, h5));
  PetscCall(VecDestroy(&counts));
  {
    const char *const *fields;
    PetscInt           nf;
    PetscCall(ParticlesGetStateFields(ip->particles, &nf, &fields));
    for (PetscInt f = 0; f < nf; f++) PetscCall(WriteParticleField(ip->comm, ip->particles, fields[f], h5));
  }
  PetscCall(PetscViewerHDF5PopGroup(h5));
  PetscCall(PetscViewerDestroy(&h5)); /* closes the file on every rank */
  PetscFunctionReturn(0);
}

/* Writes the checkpoint at the current step: to <path>.tmp, renamed once every rank has closed it. A failed write
 * removes the temporary file and stops the run naming the reason; the previous checkpoint stays. */
PetscErrorCode CheckpointWrite(IcePIC ip)
{
  Checkpoint     c = ip->checkpoint;
  Momentum       m = ip->momentum;
  char           tmp[PETSC_MAX_PATH_LEN + 8];
  PetscMPIInt    rank;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscLogStagePush(IcePICStages[STAGE_OUTPUT]));
  PetscCallMPI(MPI_Comm_rank(ip->comm, &rank));
  PetscCall(PetscSNPrintf(tmp, sizeof(tmp), "%s.tmp", c->path));
  { /* the particle fields, the velocities and the start's cell fields, with a margin for HDF5's metadata */
    PetscInt  np;
    const int nf = 10 + 3; /* the state fields' values a particle, and its count's share */
    PetscCall(ParticlesGetCounts(ip->particles, &np, NULL));
    PetscCall(FilesCheckRoom(ip->comm, c->path,
                             8.0 * (nf * np + 2.0 * (ip->grid->nx + 1) * (ip->grid->ny + 1) + 4.0 * ip->grid->nx * ip->grid->ny) +
                                 64.0 * 1024,
                             "write the checkpoint", "a longer -checkpoint_interval"));
  }
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  errno = 0;
  ierr  = WriteFile(ip, tmp);
  PetscCall(PetscPopErrorHandler());
  if (ierr) {
    int err = errno;
    if (rank == 0) unlink(tmp);
    PetscCall(FilesFailed(c->path, ierr, err, "write the checkpoint"));
  }
  PetscCallMPI(MPI_Barrier(ip->comm));
  if (rank == 0)
    PetscCheck(!rename(tmp, c->path), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Checkpoint: cannot rename %s to %s: %s", tmp,
               c->path, strerror(errno));
  if (c->keep) { /* the new checkpoint under its time too (a second name of the same file), the oldest beyond keep gone */
    int  err = 0;
    char timed[PETSC_MAX_PATH_LEN + 32], *dot;
    PetscCall(PetscStrncpy(timed, c->path, sizeof(timed)));
    PetscCall(PetscStrrstr(timed, ".h5", &dot));
    if (dot) *dot = 0;
    PetscCall(PetscSNPrintf(timed + strlen(timed), sizeof(timed) - strlen(timed), "_t%011.0f.h5", (double)ip->time));
    if (rank == 0) {
      unlink(timed); /* an earlier run's of the same time */
      if (link(c->path, timed)) err = errno;
      PetscBool again = PETSC_FALSE; /* the end's checkpoint at an interval's time: the same name, kept once */
      if (c->nkept) PetscCall(PetscStrcmp(c->kept[c->nkept - 1], timed, &again));
      if (!err && !again) {
        PetscCall(PetscStrallocpy(timed, &c->kept[c->nkept++]));
        if (c->nkept > c->keep) {
          if (unlink(c->kept[0]) && errno != ENOENT) err = errno;
          PetscCall(PetscFree(c->kept[0]));
          for (PetscInt k = 1; k < c->nkept; k++) c->kept[k - 1] = c->kept[k];
          c->nkept--;
        }
      }
    }
    PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, ip->comm));
    PetscCall(FilesCheckErrno(ip->comm, err, timed, "keep the checkpoint as"));
  }
  PetscCallMPI(MPI_Barrier(ip->comm));
  c->written++;
  c->time_last = ip->time;
  /* The factors kept from this step are not in the file: drop them, so that the step after a checkpoint is solved as
   * the restarted run solves it */
  PetscCall(MomentumDropKept(m));
  /* and so is the tide model's: a first-same-as-last Runge-Kutta step would reuse the last stage's derivative, which
   * the file does not hold */
  PetscCall(TideRestartStep(ip->tide));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

#define READ_INT(name, v) PetscCall(PetscViewerHDF5ReadAttribute(h5, "/", name, PETSC_INT, NULL, &(v)))
#define READ_REAL(name, v) PetscCall(PetscViewerHDF5ReadAttribute(h5, "/", name, PETSC_REAL, NULL, &(v)))

static PetscErrorCode OpenForReading(MPI_Comm comm, const char file[], PetscViewer *h5)
{
  PetscErrorCode ierr;
  PetscBool      has = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = PetscViewerHDF5Open(comm, file, FILE_MODE_READ, h5);
  if (!ierr) ierr = PetscViewerHDF5HasAttribute(*h5, "/", "format", &has);
  PetscCall(PetscPopErrorHandler());
  PetscCheck(!ierr && has, comm, PETSC_ERR_FILE_READ,
             "Option -restart_file %s: not an IcePIC checkpoint, or a truncated or corrupt one (HDF5 cannot read its header)",
             file);
  PetscFunctionReturn(0);
}

/* Loads a dataset, naming the file when it is missing or cut short. */
static PetscErrorCode LoadVec(PetscViewer h5, const char file[], const char group[], const char name[], Vec v)
{
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  { /* the dataset's size first, from its metadata, which every rank reads alike: a dataset of another size would fail
     * VecLoad() on some ranks only, and leave the others waiting */
    char     path[PETSC_MAX_PATH_LEN];
    hid_t    fid, did, sp;
    hssize_t n = -1;
    PetscInt N;
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s", group ? group : "", name));
    PetscCall(PetscViewerHDF5GetFileId(h5, &fid));
    if (H5Lexists(fid, path, H5P_DEFAULT) > 0 && (did = H5Dopen2(fid, path, H5P_DEFAULT)) >= 0) {
      if ((sp = H5Dget_space(did)) >= 0) {
        n = H5Sget_simple_extent_npoints(sp);
        H5Sclose(sp);
      }
      H5Dclose(did);
    }
    PetscCall(VecGetSize(v, &N));
    PetscCheck(n == (hssize_t)N, PetscObjectComm((PetscObject)v), PETSC_ERR_FILE_READ,
               "Option -restart_file %s: its dataset %s %s (%lld values where this run has %" PetscInt_FMT
               "): a checkpoint of another grid or particle count, or an edited file",
               file, path, n < 0 ? "is missing or unreadable" : "is of another size", (long long)n, N);
  }
  PetscCall(PetscObjectSetName((PetscObject)v, name));
  if (group) PetscCall(PetscViewerHDF5PushGroup(h5, group));
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = VecLoad(v, h5);
  PetscCall(PetscPopErrorHandler());
  if (group) PetscCall(PetscViewerHDF5PopGroup(h5));
  PetscCheck(!ierr, PetscObjectComm((PetscObject)v), PETSC_ERR_FILE_READ,
             "Option -restart_file %s: its dataset %s%s%s is missing, of another size or unreadable (a checkpoint of another "
             "grid, or a truncated file)",
             file, group ? group : "", group ? "/" : "", name);
  PetscFunctionReturn(0);
}

/* The particles of the checkpoint: on the same rank count each rank's own, in their order; on another, shared out
 * evenly and migrated to the ranks that own them. */
static PetscErrorCode ReadParticles(IcePIC ip, PetscViewer h5, PetscInt ranks_file)
{
  Particles          p    = ip->particles;
  const char        *file = ip->checkpoint->restart;
  PetscMPIInt        size, rank;
  PetscInt           nloc, nglobal, nf;
  const char *const *fields;
  Vec                counts;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(ip->comm, &size));
  PetscCallMPI(MPI_Comm_rank(ip->comm, &rank));
  PetscCall(VecCreateMPI(ip->comm, rank == 0 ? ranks_file : 0, ranks_file, &counts));
  PetscCall(LoadVec(h5, file, "/particles", "counts", counts));
  {
    PetscReal sum;
    PetscCall(VecSum(counts, &sum));
    nglobal = (PetscInt)sum;
    if (size == ranks_file) {
      VecScatter sc;
      Vec        mine;
      PetscCall(VecScatterCreateToAll(counts, &sc, &mine));
      PetscCall(VecScatterBegin(sc, counts, mine, INSERT_VALUES, SCATTER_FORWARD));
      PetscCall(VecScatterEnd(sc, counts, mine, INSERT_VALUES, SCATTER_FORWARD));
      {
        const PetscScalar *a;
        PetscCall(VecGetArrayRead(mine, &a));
        nloc = (PetscInt)PetscRealPart(a[rank]);
        PetscCall(VecRestoreArrayRead(mine, &a));
      }
      PetscCall(VecScatterDestroy(&sc));
      PetscCall(VecDestroy(&mine));
    } else
      nloc = nglobal / size + (rank < nglobal % size);
  }
  PetscCall(VecDestroy(&counts));
  PetscCall(ParticlesSetLocalSize(p, nloc));
  PetscCall(ParticlesGetStateFields(p, &nf, &fields));
  for (PetscInt f = 0; f < nf; f++) {
    Vec                v;
    PetscInt           bs;
    PetscReal         *a;
    const PetscScalar *x;
    PetscCall(ParticlesGetFieldByName(p, fields[f], &bs, &a));
    PetscCall(VecCreate(ip->comm, &v)); /* VecLoad replaces a vector's array: load, then copy into the swarm's */
    PetscCall(VecSetSizes(v, bs * nloc, PETSC_DETERMINE));
    PetscCall(VecSetBlockSize(v, bs));
    PetscCall(VecSetType(v, VECMPI));
    PetscCall(LoadVec(h5, file, "/particles", fields[f], v));
    PetscCall(VecGetArrayRead(v, &x));
    PetscCall(PetscArraycpy(a, x, bs * nloc));
    PetscCall(VecRestoreArrayRead(v, &x));
    PetscCall(VecDestroy(&v));
    PetscCall(ParticlesRestoreFieldByName(p, fields[f], &a));
  }
  PetscCall(ParticlesRecount(p));
  if (size != ranks_file) PetscCall(ParticlesMigrate(p, ip->grid));
  PetscFunctionReturn(0);
}

/* Replaces the set-up's initial state with the checkpoint's (after IcePICSetUp() has built every object). */
PetscErrorCode CheckpointRead(IcePIC ip)
{
  Checkpoint  c = ip->checkpoint;
  Momentum    m = ip->momentum;
  PetscViewer h5;
  PetscInt    format, ranks, snes_its, ksp_its;
  char       *saved = NULL;
  Vec         U, cell0;

  PetscFunctionBeginUser;
  if (ip->clock.ts && !c->inexact) { /* an integrator whose state is more than (t, U): the file does not hold it */
    TSType      type;
    TSAdapt     adapt;
    TSAdaptType atype;
    PetscBool   multistep, adaptive;
    PetscCall(TSGetType(ip->clock.ts, &type));
    PetscCall(PetscStrInList(type, TSBDF "," TSALPHA "," TSALPHA2 "," TSGLLE "," TSGLEE "," TSMIMEX, ',', &multistep));
    PetscCall(TSGetAdapt(ip->clock.ts, &adapt));
    PetscCall(TSAdaptGetType(adapt, &atype));
    PetscCall(PetscStrcmp(atype, TSADAPTNONE, &adaptive));
    adaptive = (PetscBool)!adaptive;
    PetscCheck(!multistep && !adaptive, ip->comm, PETSC_ERR_ARG_INCOMP,
               "Option -restart_file %s with %s %s: the checkpoint holds the time and the velocity, not %s, so the restarted "
               "run would not continue this one to the bit. Give -restart_inexact to continue from the saved state anyway, "
               "or run with a one-step integrator at a fixed step (-ts_type beuler, theta; -ts_adapt_type none)",
               c->restart, multistep ? "-ts_type" : "-ts_adapt_type", multistep ? type : atype,
               multistep ? "the integrator's earlier steps" : "the step adaptor's state");
  }
  PetscCall(OpenForReading(ip->comm, c->restart, &h5));
  READ_INT("format", format);
  PetscCheck(format == CHECKPOINT_FORMAT, ip->comm, PETSC_ERR_FILE_UNEXPECTED,
             "Option -restart_file %s: checkpoint format %" PetscInt_FMT ", this program reads format %d", c->restart, format,
             CHECKPOINT_FORMAT);
  PetscCall(PetscViewerHDF5ReadAttribute(h5, "/", "output_prefix", PETSC_STRING, NULL, &saved));
  {
    PetscBool same;
    PetscCall(PetscStrcmp(saved, c->prefix, &same));
    PetscCheck(!same, ip->comm, PETSC_ERR_ARG_INCOMP,
               "Option -restart_file %s was written by the run of -output_prefix %s, which this run would overwrite: that "
               "run's series from its start (%s.h5, .xmf, .json) and the checkpoint itself. Give the restart a prefix of "
               "its own, for example -output_prefix %s_restart",
               c->restart, saved, saved, saved);
  }
  PetscCall(PetscFree(saved));
  PetscCall(PetscViewerHDF5ReadAttribute(h5, "/", "options", PETSC_STRING, NULL, &saved));
  PetscCall(CheckpointOptionsCompare(ip->comm, c->restart, saved));
  PetscCall(PetscFree(saved));
  PetscCall(PetscViewerHDF5ReadAttribute(h5, "/", "option_values", PETSC_STRING, NULL, &saved));
  PetscCall(OptionsRecordCompare(ip->comm, c->restart, saved, CheckpointOptionMayChange));
  PetscCall(PetscFree(saved));
  READ_INT("ranks", ranks);
  {
    StateItem st[STATE_ITEMS_MAX];
    PetscInt  n;
    PetscCall(StateScalars(ip, st, &n));
    for (PetscInt k = 0; k < n; k++) PetscCall(PetscViewerHDF5ReadAttribute(h5, "/", st[k].name, st[k].type, NULL, st[k].v));
  }
  ip->wall_prior   = ip->wall_ckpt;
  ip->restart_time = ip->time;
  READ_INT("snes_iterations", snes_its);
  READ_INT("ksp_iterations", ksp_its);
  PetscCheck(ip->time < ip->clock.max_time, ip->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Option -restart_file %s: the checkpoint is at t = %g s, not before -ts_max_time %g s", c->restart, (double)ip->time,
             (double)ip->clock.max_time);
  PetscCall(MomentumGetVelocity(m, &U));
  PetscCall(LoadVec(h5, c->restart, NULL, "U", U));
  {
    Vec sc, sk, steps;
    PetscCall(MomentumEVPStressVectors(m, &sc, &sk)); /* their layouts; the values are the file's */
    if (sc) {
      PetscCall(LoadVec(h5, c->restart, NULL, "evp_stress_cells", sc));
      PetscCall(LoadVec(h5, c->restart, NULL, "evp_stress_corners", sk));
      PetscCall(MomentumEVPStressLoaded(m));
    }
    PetscCall(MomentumEVPSeriesVector(m, &steps)); /* of the length the state scalars gave */
    if (steps) {
      PetscCall(LoadVec(h5, c->restart, NULL, "evp_steps", steps));
      PetscCall(MomentumEVPSeriesLoaded(m, steps));
      PetscCall(VecDestroy(&steps));
    }
  }
  {
    Vec last; /* where guess_dt_last says the writing run would have extrapolated */
    PetscCall(MomentumGuessVector(m, &last));
    if (last) PetscCall(LoadVec(h5, c->restart, NULL, "guess_last", last));
  }
  {
    PetscReal ts_time; /* written by every checkpoint, read by a run with a TS */
    READ_REAL("ts_time", ts_time);
    PetscCall(MomentumRestart(m, snes_its, ksp_its, ts_time, ip->steps));
  }
  if (ip->tide) {
    Vec X;
    PetscCall(TideGetState(ip->tide, NULL, &X));
    PetscCall(LoadVec(h5, c->restart, NULL, "tide_X", X));
    PetscCall(TideRestart(ip->tide));
  }
  PetscCall(DiagnosticsGetStart(ip->diag, &cell0));
  if (cell0) PetscCall(LoadVec(h5, c->restart, NULL, "cell0", cell0));
  if (ip->transport == TRANSPORT_UPWIND)
    PetscCall(LoadVec(h5, c->restart, NULL, "cell", ip->cell));
  else
    PetscCall(ReadParticles(ip, h5, ranks));
  PetscCall(CheckConsistent(ip, h5));
  PetscCall(PetscViewerDestroy(&h5));
  if (c->interval > 0) c->next = NextMultiple(ip->time, c->interval);
  PetscFunctionReturn(0);
}

PetscErrorCode CheckpointIsRestart(Checkpoint c, PetscBool *restart)
{
  PetscFunctionBeginUser;
  *restart = (PetscBool)(c && c->restart[0]);
  PetscFunctionReturn(0);
}

PetscErrorCode CheckpointGetPath(Checkpoint c, const char **path)
{
  PetscFunctionBeginUser;
  *path = c ? c->path : "(none)";
  PetscFunctionReturn(0);
}

PetscErrorCode CheckpointWriteDue(IcePIC ip, PetscReal eps)
{
  Checkpoint c = ip->checkpoint;

  PetscFunctionBeginUser;
  if (!c || ip->time < c->next - eps) PetscFunctionReturn(0);
  PetscCall(CheckpointWrite(ip));
  while (c->next <= ip->time + eps) c->next += c->interval;
  PetscFunctionReturn(0);
}

PetscErrorCode CheckpointWriteFinal(IcePIC ip, PetscBool ok, PetscBool interrupted)
{
  Checkpoint c = ip->checkpoint;

  PetscFunctionBeginUser;
  if (c && ok && (interrupted || c->interval > 0) && c->time_last < ip->time) PetscCall(CheckpointWrite(ip));
  PetscFunctionReturn(0);
}
