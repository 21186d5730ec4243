/* Text files written by rank 0 (the JSON summary, the XDMF index, the CSV series) whose every write is checked:
 * a failed write stops the run on every rank with a non-zero exit naming the file and the system's reason. A file
 * opened atomic is written under <path>.tmp and renamed over <path> on close, so that a reader, or a kill, never
 * sees it half written. */
#ifndef ICEPIC_FILES_H
#define ICEPIC_FILES_H

#include <petscsys.h>

typedef struct {
  MPI_Comm  comm;
  FILE     *fp; /* rank 0 */
  char      path[PETSC_MAX_PATH_LEN + 16];
  char      tmp[PETSC_MAX_PATH_LEN + 24];
  int       err; /* rank 0: errno of the first failed write, 0 while none */
  PetscBool atomic;
} TextFile;

/* Collective: opens (truncates) path on rank 0, or with atomic its temporary. */
PETSC_INTERN PetscErrorCode TextFileOpen(MPI_Comm, const char path[], PetscBool atomic, TextFile *);
/* Rank 0 writes; other ranks do nothing. A failure is kept and reported by the next TextFileSync or TextFileClose. */
PETSC_INTERN void TextFilePrintf(TextFile *, const char fmt[], ...) PETSC_ATTRIBUTE_FORMAT(2, 3);
/* Collective: flushes what was written to the system, and stops the run if any write failed. */
PETSC_INTERN PetscErrorCode TextFileSync(TextFile *);
/* Collective: flushes, closes and, for an atomic file, renames it into place; stops the run if anything failed. A
 * file never opened (fp NULL on every rank) is left alone. */
PETSC_INTERN PetscErrorCode TextFileClose(TextFile *);
/* Closes without checking, for a run already stopping on an error: nothing is renamed. */
PETSC_INTERN void TextFileAbandon(TextFile *);

/* Collective: stops the run if rank 0's err is set, naming path and strerror(err). */
PETSC_INTERN PetscErrorCode FilesCheckErrno(MPI_Comm, int err, const char path[], const char what[]);

/* Stops the run on this rank after a failed library write (HDF5), naming path, the system's reason and the free space
 * of its file system (HDF5 keeps no errno of its own: 0 bytes free is a full disk), and the library's message. This
 * rank's error: a write may fail on one rank only, and the run then ends through MPI_Abort from main. */
PETSC_INTERN PetscErrorCode FilesFailed(const char path[], PetscErrorCode ierr, int err, const char what[]);

/* Collective: refuses, on every rank at once, a write of about need bytes to path on a file system without room for it
 * and for the summary a failed run still writes (16 KB), naming what would be written and how to write less (hint).
 * HDF5 writes its metadata from the first rank alone, so a disk that fills during a write fails there while the
 * other ranks wait in HDF5's next collective call: the run could neither agree on the failure nor say it in its files.
 * A disk another process fills in between still fails inside HDF5 (the first rank's message, the others stopped after
 * 10 s). */
PETSC_INTERN PetscErrorCode FilesCheckRoom(MPI_Comm, const char path[], double need, const char what[], const char hint[]);

/* Collective: takes the lock path for this run (rank 0 holds it, an fcntl lock, so a killed run leaves none) or stops the
 * run naming the process that holds it. Two runs never write the same files at once. */
PETSC_INTERN PetscErrorCode FilesLock(MPI_Comm, const char path[], int *fd);
/* Rank 0: removes the lock file and lets the lock go (fd -1 on other ranks, and after it). */
PETSC_INTERN void FilesUnlock(const char path[], int *fd);

#endif
