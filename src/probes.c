#include "probes_impl.h"
#include "options.h"

PetscErrorCode ProbesCreate(MPI_Comm comm, Grid g, PetscBool tide, Probes *probes)
{
  Probes p;
  /* one more slot than the most probes allowed: a list that fills it was too long, not cut short in silence */
  PetscReal ll[2 * PROBE_MAX + 2] = {0}, xy[2 * PROBE_MAX + 2] = {0};
  PetscInt  nll = 2 * PROBE_MAX + 2, nxy = 2 * PROBE_MAX + 2, nnames = PROBE_MAX + 1;
  char     *names[PROBE_MAX + 1] = {NULL};
  PetscBool setll, setxy, setn;

  PetscFunctionBeginUser;
  *probes = NULL;
  PetscOptionsBegin(comm, "probe_", "Probes: time series of the ice at named points", NULL);
  PetscCall(PetscOptionsRealArray("-lonlat", "Probe points lon,lat,lon,lat,... (degrees), on a geographic grid; default: none",
                                  NULL, ll, &nll, &setll));
  PetscCall(PetscOptionsRealArray("-xy", "Probe points x,y,x,y,... (m); default: none", NULL, xy, &nxy, &setxy));
  PetscCall(PetscOptionsStringArray("-names", "Names of the probe points (text), one per point, no commas", NULL, names, &nnames,
                                    &setn));
  PetscOptionsEnd();
  if (!setll && !setxy) {
    PetscCheck(!setn, comm, PETSC_ERR_ARG_INCOMP, "Option -probe_names needs -probe_lonlat or -probe_xy");
    PetscFunctionReturn(0);
  }
  PetscCheck(!(setll && setxy), comm, PETSC_ERR_ARG_INCOMP, "Options -probe_lonlat and -probe_xy are incompatible: give one");
  PetscCheck((setll ? nll : nxy) <= 2 * PROBE_MAX && (!setn || nnames <= PROBE_MAX), comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Option -probe_%s: at most %d probes (and -probe_names), but more were given", setll ? "lonlat" : "xy", PROBE_MAX);
  PetscCheck(!setll || g->geographic, comm, PETSC_ERR_ARG_INCOMP,
             "Option -probe_lonlat needs a geographic grid (-grid_lonlat_box)");
  PetscCheck((setll ? nll : nxy) % 2 == 0, comm, PETSC_ERR_ARG_SIZ, "Option -probe_%s needs pairs of values, got %" PetscInt_FMT,
             setll ? "lonlat" : "xy", setll ? nll : nxy);
  PetscCall(PetscNew(&p));
  p->comm = comm;
  p->tide = tide;
  p->n    = (setll ? nll : nxy) / 2;
  PetscCheck(!setn || nnames == p->n, comm, PETSC_ERR_ARG_SIZ,
             "Option -probe_names gives %" PetscInt_FMT " names for %" PetscInt_FMT " points", nnames, p->n);
  for (PetscInt k = 0; k < p->n; k++) {
    if (setll) {
      PetscCheck(ll[2 * k] >= g->lon_w && ll[2 * k] <= g->lon_e && ll[2 * k + 1] >= g->lat_s && ll[2 * k + 1] <= g->lat_n, comm,
                 PETSC_ERR_ARG_OUTOFRANGE, "Option -probe_lonlat: point %g E, %g N lies outside the grid %g-%g E, %g-%g N",
                 (double)ll[2 * k], (double)ll[2 * k + 1], (double)g->lon_w, (double)g->lon_e, (double)g->lat_s,
                 (double)g->lat_n);
      GridLonLatToXY(g, ll[2 * k], ll[2 * k + 1], &p->x[k], &p->y[k]);
    } else {
      p->x[k] = xy[2 * k], p->y[k] = xy[2 * k + 1];
      PetscCheck(p->x[k] >= 0 && p->x[k] <= g->lx && p->y[k] >= 0 && p->y[k] <= g->ly, comm, PETSC_ERR_ARG_OUTOFRANGE,
                 "Option -probe_xy: point (%g, %g) m lies outside [0, %g] x [0, %g] m", (double)p->x[k], (double)p->y[k],
                 (double)g->lx, (double)g->ly);
    }
    if (setn) {
      p->names[k] = names[k];
      for (PetscInt q = 0; q < k; q++) {
        PetscBool same;
        PetscCall(PetscStrcmp(names[q], names[k], &same));
        PetscCheck(!same, comm, PETSC_ERR_ARG_WRONG,
                   "Option -probe_names: points %" PetscInt_FMT " and %" PetscInt_FMT
                   " are both named '%s': each probe needs a name of "
                   "its own (its dataset and CSV rows go by it)",
                   q, k, names[k]);
      }
    } else {
      char buf[32];
      PetscCall(PetscSNPrintf(buf, sizeof(buf), "probe%" PetscInt_FMT, k));
      PetscCall(PetscStrallocpy(buf, &p->names[k]));
    }
  }
  *probes = p;
  PetscFunctionReturn(0);
}

PetscErrorCode ProbesOpen(Probes p, const char prefix[])
{
  char path[PETSC_MAX_PATH_LEN + 16];

  PetscFunctionBeginUser;
  if (!p) PetscFunctionReturn(0);
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s_probes.csv", prefix));
  PetscCall(TextFileOpen(p->comm, path, PETSC_FALSE, &p->csv));
  TextFilePrintf(&p->csv,
                 "# IcePIC probes: mean thickness h = M/rho_i, concentration N, floe thickness h_i, velocity; bilinear over the "
                 "sea cells around each point\n");
  TextFilePrintf(&p->csv, "time_s,probe,x_m,y_m,h_m,N,hi_m,u_m_s,v_m_s,speed_m_s%s\n", p->tide ? ",eta_m,uw_m_s,vw_m_s" : "");
  PetscCall(TextFileSync(&p->csv));
  PetscFunctionReturn(0);
}

PetscErrorCode ProbesClose(Probes p)
{
  PetscFunctionBeginUser;
  if (p) PetscCall(TextFileClose(&p->csv));
  PetscFunctionReturn(0);
}

PetscErrorCode ProbesRecord(Probes p, Grid g, PetscReal t, Vec cell, Vec U, PetscReal rho_i, DM tda, Vec tX)
{
  Vec               lc, lu;
  const CellField **c;
  const FaceField **u;
  const TideField **tf = NULL;
  Vec               lt = NULL;
  DMDALocalInfo     info;
  PetscReal         loc[PROBE_MAX][PROBE_FIELDS] = {{0}};
  PetscMPIInt       rank;

  PetscFunctionBeginUser;
  if (!p) PetscFunctionReturn(0);
  PetscCall(DMGetLocalVector(g->dac, &lc));
  PetscCall(DMGlobalToLocal(g->dac, cell, INSERT_VALUES, lc));
  PetscCall(DMGetLocalVector(g->dau, &lu));
  PetscCall(DMGlobalToLocal(g->dau, U, INSERT_VALUES, lu));
  PetscCall(DMDAVecGetArrayRead(g->dac, lc, &c));
  PetscCall(DMDAVecGetArrayRead(g->dau, lu, &u));
  PetscCall(DMDAGetLocalInfo(g->dac, &info));
  if (tda) {
    PetscCall(DMGetLocalVector(tda, &lt));
    PetscCall(DMGlobalToLocal(tda, tX, INSERT_VALUES, lt));
    PetscCall(DMDAVecGetArrayRead(tda, lt, &tf));
  }
  PetscCallMPI(MPI_Comm_rank(p->comm, &rank));
  for (PetscInt k = 0; k < p->n; k++) {
    /* the owner of the cell that holds the point interpolates between the four nearest centres */
    PetscInt ci, cj;
    GridCellOf(g, p->x[k], p->y[k], &ci, &cj);
    if (ci < info.xs || ci >= info.xs + info.xm || cj < info.ys || cj >= info.ys + info.ym) continue;
    PetscReal fx = p->x[k] / g->dx - 0.5, fy = p->y[k] / g->dy - 0.5, wsum = 0;
    PetscInt  i0 = (PetscInt)PetscFloorReal(fx), j0 = (PetscInt)PetscFloorReal(fy);
    fx -= i0, fy -= j0;
    for (PetscInt b = 0; b < 2; b++)
      for (PetscInt a = 0; a < 2; a++) {
        PetscInt  i = PetscMin(PetscMax(i0 + a, 0), g->nx - 1), j = PetscMin(PetscMax(j0 + b, 0), g->ny - 1);
        PetscReal w = (a ? fx : 1 - fx) * (b ? fy : 1 - fy), uc, vc;
        if (GridLand(g, i, j) || w == 0) continue; /* land cells carry no ice: they do not dilute the figures */
        uc = 0.5 * (u[j][i].u + u[j][i + 1].u);
        vc = 0.5 * (u[j][i].v + u[j + 1][i].v);
        loc[k][0] += w * c[j][i].M / rho_i;
        loc[k][1] += w * c[j][i].N;
        loc[k][2] += w * c[j][i].hi;
        loc[k][3] += w * uc;
        loc[k][4] += w * vc;
        if (tf) {
          loc[k][6] += w * tf[j][i].eta;
          loc[k][7] += w * 0.5 * (tf[j][i].u + tf[j][i + 1].u);
          loc[k][8] += w * 0.5 * (tf[j][i].v + tf[j + 1][i].v);
        }
        wsum += w;
      }
    if (wsum > 0)
      for (PetscInt f = 0; f < PROBE_FIELDS; f++)
        if (f != 5) loc[k][f] /= wsum;
    loc[k][5] = PetscSqrtReal(loc[k][3] * loc[k][3] + loc[k][4] * loc[k][4]);
  }
  if (tda) {
    PetscCall(DMDAVecRestoreArrayRead(tda, lt, &tf));
    PetscCall(DMRestoreLocalVector(tda, &lt));
  }
  PetscCall(DMDAVecRestoreArrayRead(g->dau, lu, &u));
  PetscCall(DMDAVecRestoreArrayRead(g->dac, lc, &c));
  PetscCall(DMRestoreLocalVector(g->dau, &lu));
  PetscCall(DMRestoreLocalVector(g->dac, &lc));
  /* exactly one rank holds each probe */
  PetscCall(MPIU_Allreduce(loc, p->last, PROBE_MAX * PROBE_FIELDS, MPIU_REAL, MPIU_SUM, p->comm));
  for (PetscInt k = 0; k < p->n; k++) {
    TextFilePrintf(&p->csv, "%.1f,%s,%.1f,%.1f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g", (double)t, p->names[k], (double)p->x[k],
                   (double)p->y[k], (double)p->last[k][0], (double)p->last[k][1], (double)p->last[k][2], (double)p->last[k][3],
                   (double)p->last[k][4], (double)p->last[k][5]);
    if (p->tide) TextFilePrintf(&p->csv, ",%.6g,%.6g,%.6g", (double)p->last[k][6], (double)p->last[k][7], (double)p->last[k][8]);
    TextFilePrintf(&p->csv, "\n");
  }
  PetscCall(TextFileSync(&p->csv));
  if (rank == 0) {
    if (p->nrec == p->cap) {
      p->cap = p->cap ? 2 * p->cap : 256;
      PetscCall(PetscRealloc(p->cap * (1 + p->n * PROBE_FIELDS) * sizeof(PetscReal), &p->hist));
    }
    {
      PetscReal *row = p->hist + p->nrec * (1 + p->n * PROBE_FIELDS);
      row[0]         = t;
      for (PetscInt k = 0; k < p->n; k++)
        for (PetscInt f = 0; f < PROBE_FIELDS; f++) row[1 + k * PROBE_FIELDS + f] = p->last[k][f];
      p->nrec++;
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ProbesWriteHDF5(Probes p, Output o)
{
  PetscReal  *tab = NULL;
  PetscInt    nrec;
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  if (!p) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_rank(p->comm, &rank));
  nrec = p->nrec;
  PetscCallMPI(MPI_Bcast(&nrec, 1, MPIU_INT, 0, p->comm));
  if (!rank) PetscCall(PetscMalloc1(nrec * (1 + PROBE_FIELDS), &tab));
  for (PetscInt k = 0; k < p->n; k++) {
    if (!rank)
      for (PetscInt r = 0; r < nrec; r++) {
        const PetscReal *row        = p->hist + r * (1 + p->n * PROBE_FIELDS);
        tab[r * (1 + PROBE_FIELDS)] = row[0];
        for (PetscInt f = 0; f < PROBE_FIELDS; f++) tab[r * (1 + PROBE_FIELDS) + 1 + f] = row[1 + k * PROBE_FIELDS + f];
      }
    PetscCall(OutputWriteTable(o, "/probes", p->names[k], nrec, 1 + PROBE_FIELDS, tab));
  }
  PetscCall(PetscFree(tab));
  PetscFunctionReturn(0);
}

PetscErrorCode ProbesDestroy(Probes *probes)
{
  PetscFunctionBeginUser;
  if (!*probes) PetscFunctionReturn(0);
  for (PetscInt k = 0; k < (*probes)->n; k++) PetscCall(PetscFree((*probes)->names[k]));
  TextFileAbandon(&(*probes)->csv); /* closed and checked by ProbesClose() in a run that ends normally */
  PetscCall(PetscFree((*probes)->hist));
  PetscCall(PetscFree(*probes));
  PetscFunctionReturn(0);
}
