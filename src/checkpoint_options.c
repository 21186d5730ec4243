/* What a restart may change: the options of the run against those its checkpoint kept (checkpoint.c). */
#include "checkpoint.h"
#include "options.h"
#include <string.h>

/* Options that may differ between a run and its restart: solvers, the end, the output, checks and logging. */
PetscBool CheckpointOptionMayChange(const char *name)
{
  static const char *const free_prefixes[] = {"ts_max_time",
                                              "ts_max_steps",
                                              "ts_monitor",
                                              "ts_view",
                                              "snes_",
                                              "ksp_",
                                              "pc_",
                                              "sub_",
                                              "mg_",
                                              "mat_",
                                              "momentum_mat_type",
                                              "momentum_pc_",
                                              "momentum_asm_",
                                              "momentum_mf_kept",
                                              "momentum_mg_",
                                              "momentum_retry_",
                                              "momentum_accept_other_tests",
                                              "kernel_sph_check_factor",
                                              "kernel_sph_check_mean",
                                              "output_",
                                              "log",
                                              "checkpoint_",
                                              "restart_file",
                                              "restart_inexact",
                                              "icepic_",
                                              "help",
                                              "options_",
                                              "malloc",
                                              "memory_view",
                                              "check_",
                                              "probe_",
                                              "ridging_",
                                              "info",
                                              "history",
                                              "viewer",
                                              "on_error",
                                              "fp_trap",
                                              "objects_dump",
                                              "grid_partition",
                                              "vecscatter",
                                              "use_gpu_aware_mpi",
                                              "no_signal_handler",
                                              "ts_adapt_monitor",
                                              "ts_theta_initial_guess"};
  for (size_t k = 0; k < sizeof(free_prefixes) / sizeof(free_prefixes[0]); k++)
    if (!strncmp(name, free_prefixes[k], strlen(free_prefixes[k]))) return PETSC_TRUE;
  return PETSC_FALSE;
}

/* The options as name/value pairs from PetscOptionsGetAll()'s "-a 1 -b -c x" (a token after a name that does not look
 * like another option is its value; a negative number is a value). */
typedef struct {
  PetscInt n;
  char   **name, **value;
  char    *buf;
} OptionList;

static PetscBool LooksLikeOption(const char *t)
{
  return (PetscBool)(t[0] == '-' && t[1] && !(t[1] >= '0' && t[1] <= '9') && t[1] != '.');
}

static PetscErrorCode OptionListParse(const char *all, OptionList *L)
{
  size_t len;
  char  *s, *tok[4096];
  int    nt = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscStrlen(all, &len));
  PetscCall(PetscMalloc1(len + 1, &L->buf));
  PetscCall(PetscArraycpy(L->buf, all, len + 1));
  for (s = strtok(L->buf, " \t\n"); s && nt < 4096; s = strtok(NULL, " \t\n")) tok[nt++] = s;
  PetscCall(PetscMalloc2(nt, &L->name, nt, &L->value));
  L->n = 0;
  for (int k = 0; k < nt; k++) {
    if (!LooksLikeOption(tok[k])) continue;
    L->name[L->n]  = tok[k] + 1;
    L->value[L->n] = (k + 1 < nt && !LooksLikeOption(tok[k + 1])) ? tok[k + 1] : (char *)"";
    L->n++;
  }
  PetscFunctionReturn(0);
}

static void OptionListFree(OptionList *L)
{
  (void)PetscFree2(L->name, L->value);
  (void)PetscFree(L->buf);
}

static const char *OptionListFind(const OptionList *L, const char *name)
{
  const char *v = NULL;
  for (PetscInt k = 0; k < L->n; k++)
    if (!strcmp(L->name[k], name)) v = L->value[k]; /* the last one given wins, as in PETSc */
  return v;
}

/* Refuses a restart whose options change the physics: the first option, in either run, whose value differs. */
PetscErrorCode CheckpointOptionsCompare(MPI_Comm comm, const char file[], const char *saved)
{
  char      *now;
  OptionList a, b;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsGetAll(NULL, &now));
  PetscCall(OptionListParse(saved, &a));
  PetscCall(OptionListParse(now, &b));
  for (int pass = 0; pass < 2; pass++) {
    const OptionList *L = pass ? &b : &a;
    for (PetscInt k = 0; k < L->n; k++) {
      const char *n = L->name[k], *va = OptionListFind(&a, n), *vb = OptionListFind(&b, n);
      PetscBool   same;
      if (CheckpointOptionMayChange(n) || OptionsRecorded(n)) continue; /* a recorded value is compared by value, below */
      PetscCall(PetscStrcmp(va ? va : "(not given)", vb ? vb : "(not given)", &same));
      PetscCheck(same, comm, PETSC_ERR_ARG_INCOMP,
                 "Option -%s changes the physics of the run in -restart_file %s: it was %s%s%s there and is %s%s%s now. "
                 "A restart may change only the solvers, the end time, the output and the checks (README)",
                 n, file, va ? "\"" : "", va ? va : "not given", va ? "\"" : "", vb ? "\"" : "", vb ? vb : "not given",
                 vb ? "\"" : "");
    }
  }
  OptionListFree(&a);
  OptionListFree(&b);
  PetscCall(PetscFree(now));
  PetscFunctionReturn(0);
}
