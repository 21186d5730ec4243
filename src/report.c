/* The run's files and its record: the summary (text and JSON, each module writing its own part), the lock and the files
 * opened when the run starts, and a failure recorded in them before the run exits. */
#if !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* nanosleep */
#endif
#include "icepic_impl.h"
#include "options.h"
#include <time.h>
#include "files.h"

PetscErrorCode IcePICWriteSummaryJSON(IcePIC ip)
{
  JSONWriter  w;
  PetscMPIInt size;
  PetscReal   ke, rms, mass, lost;
  PetscInt    count, n_global, n_lost;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(ip->comm, &size));
  PetscCall(OutputJSONOpen(ip->output, &w));
  PetscCall(OutputJSONString(&w, "status", ip->status));
  if (ip->error_code) {
    PetscCall(OutputJSONInt(&w, "error_code", ip->error_code));
    PetscCall(OutputJSONString(&w, "error", ip->error));
  }
  PetscCall(OutputJSONInt(&w, "steps", ip->steps));
  PetscCall(OutputJSONReal(&w, "simulated_time_s", ip->time));
  PetscCall(OutputJSONReal(&w, "wall_time_s", ip->wall_prior + ip->wall)); /* the whole run's, as every figure */
  if (ip->restart_time >= 0) {
    PetscCall(OutputJSONReal(&w, "restart_time_s", ip->restart_time));
    PetscCall(OutputJSONReal(&w, "wall_time_since_restart_s", ip->wall));
  }
  PetscCall(OutputJSONInt(&w, "ranks", size));
  PetscCall(OutputJSONInt(&w, "grid_nx", ip->grid->nx));
  PetscCall(OutputJSONInt(&w, "grid_ny", ip->grid->ny));
  PetscCall(ParticlesGetCounts(ip->particles, &n_global, &n_lost));
  PetscCall(IcePICMassLost(ip, &lost));
  PetscCall(OutputJSONInt(&w, "particles", n_global));
  PetscCall(OutputJSONString(&w, "transport", TransportTypes[ip->transport]));
  PetscCall(IcePICExpectedMass(ip, &mass));
  PetscCall(OutputJSONReal(&w, "mass_final_kg", mass));
  PetscCall(OutputJSONReal(&w, "mass_lost_open_boundary_kg", lost));
  PetscCall(OutputJSONInt(&w, "particles_lost_open_boundary", n_lost));
  PetscCall(OutputJSONReal(&w, "ice_density_kg_m3", ip->rheo.rho_i));
  if (ip->snow) { /* the snow the particles carry: its volume, conserved as their mass is */
    PetscReal vs;
    PetscCall(ParticlesSnowVolume(ip->particles, &vs));
    PetscCall(OutputJSONString(&w, "snow", "field"));
    PetscCall(OutputJSONReal(&w, "snow_volume_m3", vs));
  }
  PetscCall(OutputGetCount(ip->output, &count));
  PetscCall(OutputJSONInt(&w, "output_steps", count));
  PetscCall(InterpView(ip->interp, &w));
  /* each module's own figures */
  PetscCall(DiagnosticsView(ip->diag, &w));
  PetscCall(RidgingWriteSummary(ip->ridging, &w));
  PetscCall(DiagnosticsGetEnergy(ip->diag, &ke, &rms));
  PetscCall(MomentumView(ip->momentum, ip->steps, ke, rms, &w));
  PetscCall(OutputJSONClose(&w));
  PetscFunctionReturn(0);
}

PetscErrorCode IcePICWriteSummary(IcePIC ip)
{
  PetscMPIInt size;
  PetscReal   ke, rms, mass0, mass_err, mass, lost;
  PetscInt    n_global, n_lost;

  PetscFunctionBeginUser;
  PetscCall(IcePICWriteSummaryJSON(ip));
  PetscCallMPI(MPI_Comm_size(ip->comm, &size));
  PetscCall(PetscPrintf(ip->comm, "IcePIC run summary\n"));
  PetscCall(PetscPrintf(ip->comm, "  status: %s\n", ip->status));
  PetscCall(PetscPrintf(ip->comm, "  ranks: %d\n", size));
  PetscCall(PetscPrintf(ip->comm, "  grid: %" PetscInt_FMT " x %" PetscInt_FMT " cells\n", ip->grid->nx, ip->grid->ny));
  PetscCall(ParticlesGetCounts(ip->particles, &n_global, &n_lost));
  PetscCall(IcePICMassLost(ip, &lost));
  PetscCall(PetscPrintf(ip->comm, "  particles: %" PetscInt_FMT "\n", n_global));
  PetscCall(PetscPrintf(ip->comm, "  steps: %" PetscInt_FMT ", simulated time %g s, wall time %g s\n", ip->steps,
                        (double)ip->time, (double)(ip->wall_prior + ip->wall)));
  if (ip->restart_time >= 0)
    PetscCall(PetscPrintf(ip->comm,
                          "  restarted at t = %g s: %g s of the wall time since; every figure here covers the whole run from "
                          "its start\n",
                          (double)ip->restart_time, (double)ip->wall));
  PetscCall(DiagnosticsGetEnergy(ip->diag, &ke, &rms));
  PetscCall(MomentumView(ip->momentum, ip->steps, ke, rms, NULL));
  PetscCall(PetscPrintf(ip->comm, "  transport: %s\n", TransportTypes[ip->transport]));
  PetscCall(InterpView(ip->interp, NULL));
  PetscCall(DiagnosticsGetMass(ip->diag, &mass0, &mass_err));
  PetscCall(IcePICExpectedMass(ip, &mass));
  PetscCall(PetscPrintf(ip->comm, "  ice mass: initial %.6e kg, final %.6e kg; grid against ice within %.1e (relative)\n",
                        (double)mass0, (double)mass, (double)mass_err));
  if (ip->grid->any_open)
    PetscCall(
        PetscPrintf(ip->comm, "  left through open boundaries: %.6e kg (%" PetscInt_FMT " particles)\n", (double)lost, n_lost));
  PetscCall(DiagnosticsView(ip->diag, NULL));
  PetscCall(OutputView(ip->output));
  PetscFunctionReturn(0);
}

/* Creates the run's files. They are created here, when the run starts, and not at set-up: a mistyped option, a refused
 * restart or -help leaves an earlier run's files as they were. The summary comes first and says "running" until the
 * end, and the HDF5 file says so too, so that a killed run is never taken for a completed one. */
PetscErrorCode IcePICOpenOutputs(IcePIC ip)
{
  const char *prefix;

  PetscFunctionBeginUser;
  /* before anything of an earlier run is removed or written: a prefix another run writes now is refused */
  PetscCall(OutputGetPrefix(ip->output, &prefix));
  PetscCall(PetscSNPrintf(ip->lock, sizeof(ip->lock), "%s.lock", prefix));
  PetscCall(FilesLock(ip->comm, ip->lock, &ip->lock_fd));
  ip->files_open = PETSC_TRUE;
  ip->status     = "running";
  PetscCall(IcePICWriteSummaryJSON(ip));
  PetscCall(OutputOpen(ip->output, ip->grid));
  PetscCall(ProbesOpen(ip->probes, prefix));
  PetscCall(RidgingOpen(ip->ridging, prefix));
  PetscFunctionReturn(0);
}

/* A run stopped by an error (a non-finite or vanished mass, a full disk, a solver library's failure) records it in its
 * summary and its HDF5 file before it exits. That takes every rank: they first agree, within a grace period, that all
 * of them stopped. An error seen by one rank only leaves the others inside a collective call; the files then keep
 * "running", and main's MPI_Abort ends the job, so nothing waits for ever. */
PetscErrorCode IcePICRecordFailure(IcePIC ip, PetscErrorCode code, PetscReal wall0)
{
  MPI_Request    req;
  int            done     = 0;
  double         t0       = MPI_Wtime();
  const char    *text     = NULL;
  char          *specific = NULL;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  if (!ip->files_open) PetscFunctionReturn(0); /* refused before its files were its own: they are another run's */
  PetscCallMPI(MPI_Ibarrier(ip->comm_stop, &req));
  while (!done && MPI_Wtime() - t0 < 10.0) {
    PetscCallMPI(MPI_Test(&req, &done, MPI_STATUS_IGNORE));
    if (!done) {
      struct timespec ms = {0, 1000000};
      nanosleep(&ms, NULL);
    }
  }
  if (!done) {
    PetscCall(PetscFPrintf(PETSC_COMM_SELF, stderr,
                           "IcePIC: the other ranks did not stop within 10 s; the summary and the HDF5 file still say "
                           "\"running\"\n"));
    PetscFunctionReturn(0);
  }
  PetscCall(PetscErrorMessage(code, &text, &specific));
  ip->status     = "failed";
  ip->error_code = code;
  PetscCall(PetscSNPrintf(ip->error, sizeof(ip->error), "%s%s%s", text ? text : "", specific && specific[0] ? ": " : "",
                          specific ? specific : ""));
  ip->wall = MPI_Wtime() - wall0;
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = OutputSetStatus(ip->output, ip->status);
  if (!ierr) ierr = IcePICWriteSummaryJSON(ip);
  PetscCall(PetscPopErrorHandler());
  if (ierr)
    PetscCall(PetscPrintf(ip->comm, "IcePIC: could not record the failure in the output files either (error %d)\n", (int)ierr));
  FilesUnlock(ip->lock, &ip->lock_fd);
  PetscFunctionReturn(0);
}

/* PETSc's traceback handler, except on the ranks other than the first of a communicator that fails together: they
 * return the error (instead of sleeping and exiting, the default), so that every rank reaches RecordFailure(). */
PetscErrorCode IcePICRunErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n,
                                     PetscErrorType p, const char *mess, void *ctx)
{
  static PetscBool quiet = PETSC_FALSE; /* this rank's error is printed by the first rank */
  PetscMPIInt      rank  = 0;

  if (comm != PETSC_COMM_SELF && comm != MPI_COMM_NULL) MPI_Comm_rank(comm, &rank);
  if (p == PETSC_ERROR_INITIAL) quiet = (PetscBool)(rank != 0);
  if (rank == 0 && !quiet) return OptionsErrorReport(comm, line, fun, file, n, p, mess, ctx);
  return n;
}
