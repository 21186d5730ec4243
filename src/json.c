/* The run's JSON summary writer (output.h): one flat object of numbers and strings, written by rank 0 and checked. */
#include "output_impl.h"
#include <string.h>

PetscErrorCode OutputJSONOpen(Output o, JSONWriter *w)
{
  char name[PETSC_MAX_PATH_LEN + 8];

  PetscFunctionBeginUser;
  w->first = PETSC_TRUE;
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s.json", o->prefix));
  PetscCall(TextFileOpen(o->comm, name, PETSC_TRUE, &w->f)); /* renamed into place whole by OutputJSONClose() */
  TextFilePrintf(&w->f, "{");
  PetscFunctionReturn(0);
}

static void JSONKey(JSONWriter *w, const char key[])
{
  TextFilePrintf(&w->f, "%s\n  \"%s\": ", w->first ? "" : ",", key);
  w->first = PETSC_FALSE;
}

PetscErrorCode OutputJSONInt(JSONWriter *w, const char key[], PetscInt v)
{
  PetscFunctionBeginUser;
  JSONKey(w, key);
  TextFilePrintf(&w->f, "%" PetscInt_FMT, v);
  PetscFunctionReturn(0);
}

PetscErrorCode OutputJSONReal(JSONWriter *w, const char key[], PetscReal v)
{
  PetscFunctionBeginUser;
  JSONKey(w, key);
  if (PetscIsInfOrNanReal(v))
    TextFilePrintf(&w->f, "null");
  else
    TextFilePrintf(&w->f, "%.17g", (double)v);
  PetscFunctionReturn(0);
}

PetscErrorCode OutputJSONRealArray(JSONWriter *w, const char key[], PetscInt n, PetscInt stride, const PetscReal v[])
{
  PetscFunctionBeginUser;
  JSONKey(w, key);
  TextFilePrintf(&w->f, "[");
  for (PetscInt k = 0; k < n; k++) {
    const PetscReal x = v[k * stride];
    if (PetscIsInfOrNanReal(x))
      TextFilePrintf(&w->f, "%snull", k ? ", " : "");
    else
      TextFilePrintf(&w->f, "%s%.17g", k ? ", " : "", (double)x);
  }
  TextFilePrintf(&w->f, "]");
  PetscFunctionReturn(0);
}

PetscErrorCode OutputJSONString(JSONWriter *w, const char key[], const char v[])
{
  PetscFunctionBeginUser;
  JSONKey(w, key);
  TextFilePrintf(&w->f, "\"");
  for (const char *c = v; *c; c++) { /* a message may hold quotes, backslashes or line breaks */
    if (*c == '"' || *c == '\\')
      TextFilePrintf(&w->f, "\\%c", *c);
    else if (*c == '\n')
      TextFilePrintf(&w->f, "\\n");
    else if ((unsigned char)*c >= 0x20)
      TextFilePrintf(&w->f, "%c", *c);
  }
  TextFilePrintf(&w->f, "\"");
  PetscFunctionReturn(0);
}

PetscErrorCode OutputJSONClose(JSONWriter *w)
{
  PetscFunctionBeginUser;
  TextFilePrintf(&w->f, "\n}\n");
  PetscCall(TextFileClose(&w->f));
  PetscFunctionReturn(0);
}
