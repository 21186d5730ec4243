/* Checks shared by every module's PetscOptionsBegin/End block: a bad value is an error that names
 * the option, the value, its unit and the valid range, on every rank at once (so no rank hangs). */
#ifndef ICEPIC_OPTIONS_H
#define ICEPIC_OPTIONS_H

#include <petsc.h>

typedef enum { RANGE_CLOSED = 0, RANGE_LO_OPEN = 1, RANGE_HI_OPEN = 2, RANGE_OPEN = 3 } RangeKind;

PETSC_INTERN PetscErrorCode OptionsCheckReal(MPI_Comm, const char opt[], const char unit[], PetscReal v, PetscReal lo,
                                             PetscReal hi, RangeKind);
PETSC_INTERN PetscErrorCode OptionsCheckInt(MPI_Comm, const char opt[], PetscInt v, PetscInt lo, PetscInt hi);
/* Errors out, naming each option that was given but never read (a misspelling, say); after_run: at the end of a run. */
/* -options_unused error|warn: what OptionsCheckUsed() does with an option never read. */
PETSC_INTERN PetscErrorCode OptionsUnusedFromOptions(MPI_Comm);
PETSC_INTERN PetscErrorCode OptionsCheckUsed(MPI_Comm, PetscBool after_run);
/* After the first solved step: errors out on unused options of inner solvers (-sub_, -mg_levels_...). */
PETSC_INTERN PetscErrorCode OptionsCheckInnerSolversUsed(MPI_Comm);
/* Errors out on a file that cannot be opened for reading. */
PETSC_INTERN PetscErrorCode OptionsCheckFileReadable(MPI_Comm, const char opt[], const char path[]);

/* The checks above record each value they see (a file: the hash of its contents), so that a restart can compare the
 * physics by value: 15 and 15.0 are one wind, an explicit default is the default. Recorded until OptionsRecordFreeze(). */
PETSC_INTERN void OptionsRecordFreeze(void);
/* PetscOptionsEnum and PetscOptionsBool inside a PetscOptionsBegin/End block, their values recorded as well */
PETSC_INTERN PetscErrorCode OptionsEnumRecorded(PetscOptionItems *, const char[], const char[], const char[], const char *const *,
                                                PetscEnum, PetscEnum *, PetscBool *);
PETSC_INTERN PetscErrorCode OptionsBoolRecorded(PetscOptionItems *, const char[], const char[], const char[], PetscBool,
                                                PetscBool *, PetscBool *);
/* Errors out, naming the option, when opt (under prefix) has a value that is not a true/false one */
PETSC_INTERN PetscErrorCode OptionsCheckBoolValue(MPI_Comm, PetscOptions, const char prefix[], const char opt[]);
#define OptionsEnum(a, b, c, d, e, f, g) OptionsEnumRecorded(PetscOptionsObject, a, b, c, d, e, f, g)
#define OptionsBool(a, b, c, d, e, f) OptionsBoolRecorded(PetscOptionsObject, a, b, c, d, e, f)
PETSC_INTERN PetscBool OptionsRecorded(const char name[]);
/* The record as text (name, kind, value a line) but the names skip() gives, to keep in a checkpoint; free with PetscFree(). */
PETSC_INTERN PetscErrorCode OptionsRecordString(char **, PetscBool (*skip)(const char[]));
/* Errors out on the first value of saved (an OptionsRecordString() of an earlier run) that differs from this run's,
 * except those may_change() allows. */
PETSC_INTERN PetscErrorCode OptionsRecordCompare(MPI_Comm, const char file[], const char saved[],
                                                 PetscBool (*may_change)(const char[]));

/* What an error prints: a user's error (a bad option or value, a refused combination, a bad file, a solve that failed)
 * IcePIC's message in a line or two, once; anything else, or every error under -icepic_error_verbose, PETSc's whole
 * report with its trace (PetscTraceBackErrorHandler()). The handlers below end with it. */
PETSC_INTERN void           OptionsSetErrorVerbose(PetscBool);
PETSC_INTERN PetscErrorCode OptionsErrorReport(MPI_Comm, int, const char *, const char *, PetscErrorCode, PetscErrorType,
                                               const char *, void *);
/* An error handler for the reading of the options: it names the option of an integer value PETSc cannot read. */
PETSC_INTERN PetscErrorCode OptionsErrorHandler(MPI_Comm, int, const char *, const char *, PetscErrorCode, PetscErrorType,
                                                const char *, void *);

#endif
