/* The numeric factorisation and the triangular solves of bandilu.c for one type of the stored factors L and U:
 * bandilu.c includes this file once with FACTOR double and once with FACTOR float, KERNEL(name) naming each copy.
 * The work row, the pivots' inverses and every sum are double in both. */

static PetscErrorCode KERNEL(Numeric)(PC pc, BandILU *f, const MatScalar *aa)
{
  const PetscInt n  = f->n;
  MatScalar     *w  = f->w;
  FACTOR        *lv = (FACTOR *)f->lv, *uv = (FACTOR *)f->uv;
  PetscLogDouble flops = 0;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < n; i++) {
    MatScalar *d = &w[4 * i], det;
    for (PetscInt p = f->li[i]; p < f->li[i + 1]; p++) PetscArrayzero(&w[4 * f->lj[p]], 4);
    for (PetscInt p = f->ui[i]; p < f->ui[i + 1]; p++) PetscArrayzero(&w[4 * f->uj[p]], 4);
    d[0] = d[1] = d[2] = d[3] = 0;
    for (PetscInt p = f->ai[i]; p < f->ai[i + 1]; p++) { /* SeqBAIJ's blocks are column-major */
      MatScalar       *t = &w[4 * f->aj[p]];
      const MatScalar *v = &aa[4 * p];
      t[0] = v[0], t[1] = v[2], t[2] = v[1], t[3] = v[3];
    }
    for (PetscInt p = f->li[i]; p < f->li[i + 1]; p++) {
      const PetscInt   k = f->lj[p], *uj = f->uj;
      const MatScalar *a = &w[4 * k], *q = &f->dv[4 * k];
      MatScalar        l0, l1, l2, l3;
      if (a[0] == 0 && a[1] == 0 && a[2] == 0 && a[3] == 0) {
        PetscArrayzero(&lv[4 * p], 4);
        continue;
      }
      /* in locals: w, L and U are separate arrays, but the compiler cannot know it */
      l0 = a[0] * q[0] + a[1] * q[2], l1 = a[0] * q[1] + a[1] * q[3];
      l2 = a[2] * q[0] + a[3] * q[2], l3 = a[2] * q[1] + a[3] * q[3];
      lv[4 * p] = (FACTOR)l0, lv[4 * p + 1] = (FACTOR)l1, lv[4 * p + 2] = (FACTOR)l2, lv[4 * p + 3] = (FACTOR)l3;
      {
        const Pair L0 = {l0, l0}, L1 = {l1, l1}, L2 = {l2, l2}, L3 = {l3, l3};
        for (PetscInt r = f->ui[k]; r < f->ui[k + 1]; r++) {
          Pair         *t  = (Pair *)&w[4 * uj[r]];
          const FACTOR *v  = &uv[4 * r];
          const Pair    u0 = {v[0], v[1]}, u1 = {v[2], v[3]};
          t[0] -= L0 * u0 + L1 * u1;
          t[1] -= L2 * u0 + L3 * u1;
        }
      }
      flops += 12 + 16.0 * (f->ui[k + 1] - f->ui[k]);
    }
    det = d[0] * d[3] - d[1] * d[2];
    if (det == 0 || PetscIsInfOrNanScalar(det)) { /* a zero or undefined pivot: the solve fails and the step is retried */
      PetscCall(PetscInfo(pc, "Zero pivot in block row %" PetscInt_FMT " (determinant %g)\n", i, (double)det));
      PetscCall(PCSetFailedReason(pc, PC_FACTOR_NUMERIC_ZEROPIVOT));
      PetscFunctionReturn(0);
    }
    {
      MatScalar *v = &f->dv[4 * i];
      v[0] = d[3] / det, v[1] = -d[1] / det, v[2] = -d[2] / det, v[3] = d[0] / det;
    }
    for (PetscInt p = f->ui[i]; p < f->ui[i + 1]; p++)
      for (PetscInt k = 0; k < 4; k++) uv[4 * p + k] = (FACTOR)w[4 * f->uj[p] + k];
  }
  PetscCall(PetscLogFlops(flops + 10.0 * n));
  PetscFunctionReturn(0);
}

/* t = (L U)^-1 b */
static void KERNEL(Solve)(const BandILU *f, const PetscScalar *b, PetscScalar *t)
{
  const PetscInt n  = f->n;
  const FACTOR  *lv = (const FACTOR *)f->lv, *uv = (const FACTOR *)f->uv;

  for (PetscInt i = 0; i < n; i++) { /* L t = b */
    PetscScalar s0 = b[2 * i], s1 = b[2 * i + 1];
    for (PetscInt p = f->li[i]; p < f->li[i + 1]; p++) {
      const FACTOR      *l = &lv[4 * p];
      const PetscScalar *z = &t[2 * f->lj[p]];
      s0 -= l[0] * z[0] + l[1] * z[1], s1 -= l[2] * z[0] + l[3] * z[1];
    }
    t[2 * i] = s0, t[2 * i + 1] = s1;
  }
  for (PetscInt i = n - 1; i >= 0; i--) { /* U y = t, in place */
    PetscScalar      s0 = t[2 * i], s1 = t[2 * i + 1];
    const MatScalar *d = &f->dv[4 * i];
    for (PetscInt p = f->ui[i]; p < f->ui[i + 1]; p++) {
      const FACTOR      *u = &uv[4 * p];
      const PetscScalar *z = &t[2 * f->uj[p]];
      s0 -= u[0] * z[0] + u[1] * z[1], s1 -= u[2] * z[0] + u[3] * z[1];
    }
    t[2 * i] = d[0] * s0 + d[1] * s1, t[2 * i + 1] = d[2] * s0 + d[3] * s1;
  }
}
