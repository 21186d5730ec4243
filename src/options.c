#if !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* strtok_r */
#endif
#include "options.h"
#include <string.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>

/* The value of every option the checks above see, by name, defaults included: what a restart compares. Recorded until
 * set-up ends (OptionsRecordFreeze), the last value of a name kept. */
typedef enum { RECORD_REAL, RECORD_INT, RECORD_FILE } RecordKind;
#define RECORD_MAX 512
static struct {
  char       name[64];
  RecordKind kind;
  double     v;
  uint64_t   hash; /* a file's contents */
} Records[RECORD_MAX];
static int       NRecords;
static PetscBool RecordsFrozen;

/* Whether record k is of option name: its name, or its name and "#n" for the n-th value of a list (-ice_init_box). */
static PetscBool RecordOf(int k, const char name[])
{
  size_t n = strlen(name);
  return (PetscBool)(!strncmp(Records[k].name, name, n) && (!Records[k].name[n] || Records[k].name[n] == '#'));
}

static void Record(const char name[], RecordKind kind, double v, uint64_t hash)
{
  int seen = 0;
  if (RecordsFrozen || NRecords == RECORD_MAX) return;
  for (int k = 0; k < NRecords; k++) seen += RecordOf(k, name);
  if (seen)
    (void)PetscSNPrintf(Records[NRecords].name, sizeof(Records[NRecords].name), "%s#%d", name, seen);
  else
    (void)PetscStrncpy(Records[NRecords].name, name, sizeof(Records[NRecords].name));
  Records[NRecords].kind = kind, Records[NRecords].v = v, Records[NRecords].hash = hash;
  NRecords++;
}

/* An enumerated or true/false option, recorded under its full name (the block's prefix and its own), last value kept:
 * a block's options are read more than once when -help prints them. */
static void RecordChoice(const char prefix[], const char opt[], int v)
{
  char name[64];
  int  k;
  if (RecordsFrozen) return;
  (void)PetscSNPrintf(name, sizeof(name), "%s%s", prefix ? prefix : "", opt + (opt[0] == '-'));
  for (k = 0; k < NRecords && strcmp(Records[k].name, name); k++) {}
  if (k == NRecords) {
    if (NRecords == RECORD_MAX) return;
    (void)PetscStrncpy(Records[k].name, name, sizeof(Records[k].name));
    NRecords++;
  }
  Records[k].kind = RECORD_INT, Records[k].v = v, Records[k].hash = 0;
}

PetscErrorCode OptionsEnumRecorded(PetscOptionItems *obj, const char opt[], const char text[], const char man[],
                                   const char *const *list, PetscEnum cur, PetscEnum *val, PetscBool *set)
{
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsEnum_Private(obj, opt, text, man, list, cur, val, set));
  RecordChoice(obj->prefix, opt, (int)*val);
  PetscFunctionReturn(0);
}

/* PETSc's own parse of a true/false value stops with "Unknown logical value" and no option name: the name first. */
PetscErrorCode OptionsCheckBoolValue(MPI_Comm comm, PetscOptions options, const char prefix[], const char opt[])
{
  static const char *const ok[] = {"true", "false", "yes", "no", "on", "off", "1", "0"};
  char                     v[64];
  PetscBool                given, valid = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsGetString(options, prefix, opt, v, sizeof(v), &given));
  if (!given || !v[0]) PetscFunctionReturn(0); /* the name alone is true */
  for (size_t k = 0; k < sizeof(ok) / sizeof(ok[0]) && !valid; k++) PetscCall(PetscStrcasecmp(v, ok[k], &valid));
  PetscCheck(valid, comm, PETSC_ERR_ARG_WRONG,
             "Option -%s%s: value %s is not true or false (true, false, yes, no, on, off, 1, 0)", prefix ? prefix : "",
             opt + (opt[0] == '-'), v);
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsBoolRecorded(PetscOptionItems *obj, const char opt[], const char text[], const char man[], PetscBool cur,
                                   PetscBool *val, PetscBool *set)
{
  PetscFunctionBeginUser;
  PetscCall(OptionsCheckBoolValue(obj->comm, obj->options, obj->prefix, opt));
  PetscCall(PetscOptionsBool_Private(obj, opt, text, man, cur, val, set));
  RecordChoice(obj->prefix, opt, (int)*val);
  PetscFunctionReturn(0);
}

void OptionsRecordFreeze(void)
{
  RecordsFrozen = PETSC_TRUE;
}

PetscBool OptionsRecorded(const char name[])
{
  for (int k = 0; k < NRecords; k++)
    if (RecordOf(k, name)) return PETSC_TRUE;
  return PETSC_FALSE;
}

PetscErrorCode OptionsRecordString(char **out, PetscBool (*skip)(const char[]))
{
  size_t len = 1, at = 0;
  char  *s;

  PetscFunctionBeginUser;
  for (int k = 0; k < NRecords; k++) len += strlen(Records[k].name) + 48;
  PetscCall(PetscMalloc1(len, &s));
  s[0] = 0;
  for (int k = 0; k < NRecords; k++) {
    if (skip && skip(Records[k].name)) continue;
    if (Records[k].kind == RECORD_FILE)
      at += (size_t)snprintf(s + at, len - at, "%s f %016llx\n", Records[k].name, (unsigned long long)Records[k].hash);
    else
      at += (size_t)snprintf(s + at, len - at, "%s %c %.17g\n", Records[k].name, Records[k].kind == RECORD_INT ? 'i' : 'r',
                             Records[k].v);
  }
  *out = s;
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsRecordCompare(MPI_Comm comm, const char file[], const char saved[], PetscBool (*may_change)(const char[]))
{
  char *buf, *line, *save = NULL;

  PetscFunctionBeginUser;
  PetscCall(PetscStrallocpy(saved, &buf));
  for (line = strtok_r(buf, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
    char name[64], kind;
    char value[64];
    int  k;
    if (sscanf(line, "%63s %c %63s", name, &kind, value) != 3 || may_change(name)) continue;
    for (k = 0; k < NRecords && strcmp(Records[k].name, name); k++) {}
    if (k == NRecords) continue; /* a value this run does not use */
    if (kind == 'f') {
      unsigned long long h = strtoull(value, NULL, 16);
      PetscCheck(h == Records[k].hash, comm, PETSC_ERR_ARG_INCOMP,
                 "Option -%s: the contents of its file differ from those the run in -restart_file %s read (content hash "
                 "%016llx there, %016llx now): a restart may not change the physics' input files",
                 name, file, h, (unsigned long long)Records[k].hash);
    } else {
      double v = strtod(value, NULL);
      PetscCheck(v == Records[k].v, comm, PETSC_ERR_ARG_INCOMP,
                 "Option -%s changes the physics of the run in -restart_file %s: it was %.17g there and is %.17g now. A "
                 "restart may change only the solvers, the end time, the output and the checks (README)",
                 name, file, v, Records[k].v);
    }
  }
  PetscCall(PetscFree(buf));
  PetscFunctionReturn(0);
}

/* FNV-1a over a file's bytes (64 bits): rank 0 reads it, every rank gets the hash. */
static PetscErrorCode FileHash(MPI_Comm comm, const char path[], uint64_t *hash)
{
  PetscMPIInt        rank;
  unsigned long long h = 0xcbf29ce484222325ull;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) {
    FILE         *fp = fopen(path, "rb");
    unsigned char b[65536];
    size_t        n;
    while (fp && (n = fread(b, 1, sizeof(b), fp)) > 0)
      for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 0x100000001b3ull;
    if (fp) fclose(fp);
  }
  PetscCallMPI(MPI_Bcast(&h, 1, MPI_UNSIGNED_LONG_LONG, 0, comm));
  *hash = h;
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsCheckReal(MPI_Comm comm, const char opt[], const char unit[], PetscReal v, PetscReal lo, PetscReal hi,
                                RangeKind kind)
{
  PetscBool lo_ok = (kind & RANGE_LO_OPEN) ? (PetscBool)(v > lo) : (PetscBool)(v >= lo);
  PetscBool hi_ok = (kind & RANGE_HI_OPEN) ? (PetscBool)(v < hi) : (PetscBool)(v <= hi);

  PetscFunctionBeginUser;
  PetscCheck(!PetscIsInfOrNanReal(v) || (PetscIsInfReal(v) && lo_ok && hi_ok), comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Option -%s: value %g is not a finite number (unit: %s)", opt, (double)v, unit);
  PetscCheck(lo_ok && hi_ok, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Option -%s: value %g %s is out of range; valid range is %s%g, %g%s %s", opt, (double)v, unit,
             (kind & RANGE_LO_OPEN) ? "(" : "[", (double)lo, (double)hi, (kind & RANGE_HI_OPEN) ? ")" : "]", unit);
  Record(opt, RECORD_REAL, (double)v, 0);
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsCheckInt(MPI_Comm comm, const char opt[], PetscInt v, PetscInt lo, PetscInt hi)
{
  PetscFunctionBeginUser;
  PetscCheck(v >= lo && v <= hi, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Option -%s: value %" PetscInt_FMT " is out of range; valid range is [%" PetscInt_FMT ", %" PetscInt_FMT "]", opt, v,
             lo, hi);
  Record(opt, RECORD_INT, (double)v, 0);
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsCheckFileReadable(MPI_Comm comm, const char opt[], const char path[])
{
  PetscBool exists = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(PetscTestFile(path, 'r', &exists));
  PetscCheck(exists, comm, PETSC_ERR_FILE_OPEN, "Option -%s: cannot read file '%s'", opt, path);
  if (!RecordsFrozen) {
    uint64_t h;
    PetscCall(FileHash(comm, path, &h));
    Record(opt, RECORD_FILE, 0, h);
  }
  PetscFunctionReturn(0);
}

/* PETSc reads a few options only in PetscFinalize(); they are never reported. */
static PetscBool OptionReadAtFinalize(const char name[])
{
  static const char *const exact[] = {"help",
                                      "options_left",
                                      "petsc_ci",
                                      "malloc_view",
                                      "malloc_dump",
                                      "memory_view",
                                      "log_view_memory",
                                      "log_view_gpu_time",
                                      "objects_dump",
                                      "malloc_debug",
                                      "log_trace",
                                      "info",
                                      "check_pointer_intensity",
                                      "options_view",
                                      "log_all",
                                      "log",
                                      "options_monitor",
                                      NULL};

  for (PetscInt i = 0; exact[i]; i++) {
    PetscBool eq;
    PetscStrcmp(name, exact[i], &eq);
    if (eq) return PETSC_TRUE;
  }
  return (PetscBool)!strncmp(name, "log_view", 8);
}

/* When an option is read: at set-up, at the first preconditioner set-up (the inner solvers of block
 * Jacobi, additive Schwarz, multigrid and field split exist only then, and so do the objects the
 * preconditioner makes for itself), or at the end of a solve
 * (viewers and reasons). Each is checked once it must have been read. */
typedef enum { OPTION_AT_SETUP, OPTION_AT_FIRST_STEP, OPTION_AT_SOLVE_END } OptionTime;

static OptionTime OptionReadAt(const char name[])
{
  static const char *const suffix[] = {"_view", "_converged_reason", "_monitor_short", NULL};
  /* read at the first solve: inner solvers; GAMG's coarsening, repartitioning and eigenvalue estimate;
   * JFNK's differenced matrix, which SNES makes then; external factorisations, when they first factor */
  static const char *const inner[] = {
      "sub_",      "mg_levels_",   "mg_coarse_", "fieldsplit_",  "pc_gamg_esteig_", "mat_coarsen_", "mat_partitioning_",
      "mat_mffd_", "mat_superlu_", "mat_mumps_", "mat_umfpack_", "mat_klu_",        "mat_cholmod_", NULL};
  size_t len = strlen(name);

  for (PetscInt i = 0; inner[i]; i++)
    if (!strncmp(name, inner[i], strlen(inner[i]))) return OPTION_AT_FIRST_STEP;
  for (PetscInt i = 0; suffix[i]; i++) {
    size_t n = strlen(suffix[i]);
    if (len >= n && !strcmp(name + len - n, suffix[i])) return OPTION_AT_SOLVE_END;
  }
  /* -snes_view_pre, -ksp_view_mat and such: a viewer option read at solve time; and the Jacobian test */
  if (strstr(name, "_view_") || strstr(name, "_test_jacobian")) return OPTION_AT_SOLVE_END;
  return OPTION_AT_SETUP;
}

static const char *const UnusedModes[] = {"error", "warn", "UnusedMode", "UNUSED_", NULL};
static PetscInt          unused_warn   = 0; /* -options_unused: 0 error, 1 warn */

PetscErrorCode OptionsUnusedFromOptions(MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, NULL, "Options given but never read", NULL);
  PetscCall(PetscOptionsEList("-options_unused",
                              "What an option given but never read (misspelt, or not valid for the scene) does: error (exit 62, "
                              "before anything is written; after the run for the viewers read at its end) or warn (listed, and "
                              "the run goes on)",
                              NULL, UnusedModes, 2, UnusedModes[unused_warn], &unused_warn, NULL));
  PetscOptionsEnd();
  PetscFunctionReturn(0);
}

/* Errors out (or with -options_unused warn, warns) on the options of the given read times that are still unused. */
static PetscErrorCode CheckUsed(MPI_Comm comm, PetscBool setup, PetscBool first_step, PetscBool solve_end)
{
  PetscInt n, bad = 0;
  char   **names, **values;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsLeftGet(NULL, &n, &names, &values));
  for (PetscInt i = 0; i < n; i++) {
    OptionTime at = OptionReadAt(names[i]);
    if (OptionReadAtFinalize(names[i])) continue;
    if (!(at == OPTION_AT_SETUP ? setup : at == OPTION_AT_FIRST_STEP ? first_step : solve_end)) continue;
    PetscCall(PetscPrintf(comm, "%s: option -%s%s%s was given but never used (misspelt, or not valid for this scene)\n",
                          unused_warn ? "Warning" : "Error", names[i], values[i] ? " " : "", values[i] ? values[i] : ""));
    if (unused_warn) { /* warned once */
      char dashed[256];
      PetscCall(PetscSNPrintf(dashed, sizeof(dashed), "-%s", names[i]));
      PetscCall(PetscOptionsClearValue(NULL, dashed));
    }
    bad++;
  }
  PetscCall(PetscOptionsLeftRestore(NULL, &n, &names, &values));
  PetscCheck(!bad || unused_warn, comm, PETSC_ERR_ARG_WRONG,
             "%" PetscInt_FMT " option(s) given but never used; see the list above, or run with -help", bad);
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsCheckUsed(MPI_Comm comm, PetscBool after_run)
{
  PetscFunctionBeginUser;
  PetscCall(CheckUsed(comm, (PetscBool)!after_run, after_run, after_run));
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsCheckInnerSolversUsed(MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscCall(CheckUsed(comm, PETSC_FALSE, PETSC_TRUE, PETSC_FALSE));
  PetscFunctionReturn(0);
}

static PetscBool error_verbose = PETSC_FALSE;

void OptionsSetErrorVerbose(PetscBool verbose)
{
  error_verbose = verbose;
}

/* The errors a user makes and can mend from IcePIC's message alone. */
static PetscBool UserError(PetscErrorCode n)
{
  switch (n) {
  case PETSC_ERR_ARG_SIZ:
  case PETSC_ERR_ARG_IDN:
  case PETSC_ERR_ARG_WRONG:
  case PETSC_ERR_ARG_OUTOFRANGE:
  case PETSC_ERR_ARG_WRONGSTATE:
  case PETSC_ERR_ARG_INCOMP:
  case PETSC_ERR_ARG_NULL:
  case PETSC_ERR_ARG_UNKNOWN_TYPE:
  case PETSC_ERR_ARG_NOTSAMETYPE:
  case PETSC_ERR_ARG_TYPENOTSET:
  case PETSC_ERR_FILE_OPEN:
  case PETSC_ERR_FILE_READ:
  case PETSC_ERR_FILE_WRITE:
  case PETSC_ERR_FILE_UNEXPECTED:
  case PETSC_ERR_NOT_CONVERGED:
    return PETSC_TRUE;
  default:
    return PETSC_FALSE;
  }
}

PetscErrorCode OptionsErrorReport(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p,
                                  const char *mess, void *ctx)
{
  static PetscBool short_form = PETSC_FALSE; /* the error being reported took the short form: its frames print nothing */
  PetscMPIInt      rank = 0, size = 1;

  if (p == PETSC_ERROR_INITIAL) short_form = (PetscBool)(!error_verbose && UserError(n));
  if (!short_form) return PetscTraceBackErrorHandler(comm, line, fun, file, n, p, mess, ctx);
  if (p != PETSC_ERROR_INITIAL) return n;
  if (comm != PETSC_COMM_SELF && comm != MPI_COMM_NULL) MPI_Comm_rank(comm, &rank);
  if (rank) { /* a collective error: the first rank says it; wait, as PETSc does, so that its abort ends the job */
    PetscSleep(10.0);
    exit(0);
  }
  {
    const char *text    = NULL;
    char        who[16] = "";
    MPI_Comm_size(PETSC_COMM_WORLD, &size);
    if (size > 1 && comm == PETSC_COMM_SELF) snprintf(who, sizeof(who), "[%d] ", PetscGlobalRank);
    PetscErrorMessage(n, &text, NULL);
    fprintf(stderr, "%sIcePIC error: %s\n%s  (%s; PETSc's full report with its trace: -icepic_error_verbose)\n", who,
            mess && mess[0] ? mess : (text ? text : "unknown"), who, text ? text : "error");
    fflush(stderr);
  }
  return n;
}

/* PETSc refuses an integer option given "nan", "2.5" or "1e308" with "Input string X has no integer value", which
 * does not say which option. This handler, pushed while the options are read, names each given option whose value is
 * X, then hands the message to PETSc's traceback handler. */
PetscErrorCode OptionsErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p,
                                   const char *mess, void *ctx)
{
  const char *key = "Input string ", *tail = " has no integer value";
  char        msg[1024], value[256], *all = NULL, *save = NULL, *tok, *prev = NULL;
  size_t      klen = strlen(key);
  const char *end;

  if (p != PETSC_ERROR_INITIAL || !mess || strncmp(mess, key, klen) || !(end = strstr(mess, tail)) ||
      (size_t)(end - mess - klen) >= sizeof(value))
    return OptionsErrorReport(comm, line, fun, file, n, p, mess, ctx);
  memcpy(value, mess + klen, (size_t)(end - mess - klen));
  value[end - mess - klen] = 0;
  snprintf(msg, sizeof(msg), "Option");
  if (!PetscOptionsGetAll(NULL, &all) && all) {
    int found = 0;
    for (tok = strtok_r(all, " ", &save); tok; prev = tok, tok = strtok_r(NULL, " ", &save))
      if (prev && prev[0] == '-' && !strcmp(tok, value) && strlen(msg) + strlen(prev) + 8 < sizeof(msg)) {
        strcat(msg, found++ ? " or " : " ");
        strcat(msg, prev);
      }
    PetscFree(all);
  }
  snprintf(msg + strlen(msg), sizeof(msg) - strlen(msg), ": value %s is not an integer (%s)", value, mess);
  return OptionsErrorReport(comm, line, fun, file, n, p, msg, ctx);
}
