#if !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* statvfs */
#endif
#include "files.h"
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/statvfs.h>
#include <sys/stat.h>
#include <fcntl.h>
#include <unistd.h>

PetscErrorCode FilesCheckErrno(MPI_Comm comm, int err, const char path[], const char what[])
{
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  PetscCheck(!err, comm, PETSC_ERR_FILE_WRITE, "Cannot %s %s: %s", what, path, strerror(err));
  PetscFunctionReturn(0);
}

PetscErrorCode TextFileOpen(MPI_Comm comm, const char path[], PetscBool atomic, TextFile *f)
{
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(f, sizeof(*f)));
  f->comm   = comm;
  f->atomic = atomic;
  PetscCall(PetscStrncpy(f->path, path, sizeof(f->path)));
  PetscCall(PetscSNPrintf(f->tmp, sizeof(f->tmp), "%s.tmp", path));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) {
    errno = 0;
    f->fp = fopen(atomic ? f->tmp : f->path, "w");
    if (!f->fp) f->err = errno ? errno : EIO;
  }
  PetscCall(FilesCheckErrno(comm, f->err, f->path, "create"));
  PetscFunctionReturn(0);
}

void TextFilePrintf(TextFile *f, const char fmt[], ...)
{
  va_list ap;

  if (!f->fp || f->err) return;
  errno = 0;
  va_start(ap, fmt);
  if (vfprintf(f->fp, fmt, ap) < 0) f->err = errno ? errno : EIO;
  va_end(ap);
}

PetscErrorCode TextFileSync(TextFile *f)
{
  PetscFunctionBeginUser;
  if (f->fp && !f->err) {
    errno = 0;
    if (fflush(f->fp) || ferror(f->fp)) f->err = errno ? errno : EIO;
  }
  PetscCall(FilesCheckErrno(f->comm, f->err, f->path, "write"));
  PetscFunctionReturn(0);
}

PetscErrorCode TextFileClose(TextFile *f)
{
  int open = f->fp != NULL;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Bcast(&open, 1, MPI_INT, 0, f->comm));
  if (!open) PetscFunctionReturn(0);
  if (f->fp) {
    errno = 0;
    if (!f->err && (fflush(f->fp) || ferror(f->fp))) f->err = errno ? errno : EIO;
    errno = 0;
    if (fclose(f->fp) && !f->err) f->err = errno ? errno : EIO;
    f->fp = NULL;
    if (f->err && f->atomic) remove(f->tmp); /* a partial file is never left in place of the last good one */
  }
  PetscCall(FilesCheckErrno(f->comm, f->err, f->path, "write"));
  if (f->atomic) {
    PetscMPIInt rank;
    PetscCallMPI(MPI_Comm_rank(f->comm, &rank));
    if (rank == 0) {
      errno = 0;
      if (rename(f->tmp, f->path)) f->err = errno ? errno : EIO;
    }
    PetscCall(FilesCheckErrno(f->comm, f->err, f->path, "rename the temporary file onto"));
  }
  PetscFunctionReturn(0);
}

void TextFileAbandon(TextFile *f)
{
  if (f->fp) fclose(f->fp);
  f->fp = NULL;
}

/* The bytes free to this user on the file system that holds path (its folder); -1 where that cannot be read. */
static PetscErrorCode FreeBytes(const char path[], double *bytes)
{
  char           dir[PETSC_MAX_PATH_LEN], *slash;
  struct statvfs fs;

  PetscFunctionBeginUser;
  *bytes = -1;
  PetscCall(PetscStrncpy(dir, path, sizeof(dir)));
  PetscCall(PetscStrrchr(dir, '/', &slash));
  if (slash != dir)
    slash[-1] = 0;
  else
    PetscCall(PetscStrcpy(dir, "."));
  if (!statvfs(dir, &fs)) *bytes = (double)fs.f_bavail * (double)fs.f_frsize;
  PetscFunctionReturn(0);
}

PetscErrorCode FilesFailed(const char path[], PetscErrorCode ierr, int err, const char what[])
{
  char       *specific = NULL;
  const char *text     = NULL;
  double      free_bytes;

  PetscFunctionBeginUser;
  PetscCall(FreeBytes(path, &free_bytes));
  PetscCall(PetscErrorMessage(ierr, &text, &specific));
  if (free_bytes == 0) err = ENOSPC;
  SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot %s %s: %s (%.0f bytes free on its file system; %s%s%s)", what, path,
          err ? strerror(err) : "the HDF5 library failed", free_bytes, text ? text : "", specific ? ": " : "",
          specific ? specific : "");
}

PetscErrorCode FilesCheckRoom(MPI_Comm comm, const char path[], double need, const char what[], const char hint[])
{
  const double summary = 16.0 * 1024; /* a failed run's summary and HDF5 status, written after the refusal */
  double       room    = -1;
  PetscMPIInt  rank;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) PetscCall(FreeBytes(path, &room));
  PetscCallMPI(MPI_Bcast(&room, 1, MPI_DOUBLE, 0, comm));
  PetscCheck(room < 0 || room >= need + summary, comm, PETSC_ERR_FILE_WRITE,
             "Cannot %s %s: No space left on device (%.0f bytes free on its file system, and it needs about %.0f with %.0f "
             "kept for the summary of a failed run): free some space, or write less (%s)",
             what, path, room, need, summary, hint);
  PetscFunctionReturn(0);
}

PetscErrorCode FilesLock(MPI_Comm comm, const char path[], int *fd)
{
  PetscMPIInt rank;
  int         state[2] = {0, 0}; /* 0 taken; 1 held by the process state[1]; 2 the system's errno state[1] */

  PetscFunctionBeginUser;
  *fd = -1;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) {
    /* The file may be removed by the run that holds it as it ends; a lock on a file no longer at path guards nothing,
     * so the lock is taken again on the file that is. */
    for (int attempt = 0; attempt < 5; attempt++) {
      struct flock fl = {0};
      struct stat  a, b;
      int          f = open(path, O_RDWR | O_CREAT, 0644);
      if (f < 0) {
        state[0] = 2, state[1] = errno;
        break;
      }
      fl.l_type   = F_WRLCK;
      fl.l_whence = SEEK_SET;
      if (fcntl(f, F_SETLK, &fl) < 0) {
        state[0] = 1;
        state[1] = -1;
        if (fcntl(f, F_GETLK, &fl) == 0 && fl.l_type != F_UNLCK) state[1] = (int)fl.l_pid;
        close(f);
        break;
      }
      if (fstat(f, &a) == 0 && stat(path, &b) == 0 && a.st_ino == b.st_ino && a.st_dev == b.st_dev) {
        *fd = f; /* the file stays empty: it takes no space on a full disk, and F_GETLK names the holder */
        break;
      }
      close(f);
      state[0] = 2, state[1] = EAGAIN;
    }
  }
  PetscCallMPI(MPI_Bcast(state, 2, MPI_INT, 0, comm));
  PetscCheck(state[0] != 1, comm, PETSC_ERR_FILE_OPEN,
             "Option -output_prefix: another run (process %d) is writing to this prefix now (it holds %s); give this run "
             "another -output_prefix, or wait for that one to end",
             state[1], path);
  PetscCheck(state[0] != 2, comm, PETSC_ERR_FILE_OPEN, "Option -output_prefix: cannot take the lock %s: %s", path,
             strerror(state[1]));
  PetscFunctionReturn(0);
}

void FilesUnlock(const char path[], int *fd)
{
  if (*fd < 0) return;
  unlink(path); /* before the lock goes, so that a run that waits finds no file to share */
  close(*fd);
  *fd = -1;
}
