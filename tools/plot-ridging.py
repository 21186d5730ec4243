#!/usr/bin/env python3
"""Pictures of a ridging run (Figs. 4 and 5 of Wang et al. 2005) from its output files.

usage: tools/plot-ridging.py PREFIX [OUTDIR]
Reads PREFIX.h5 (and, for a wind along x, PREFIX_profile.csv and PREFIX_history.csv) and writes
  PREFIX_maps.png     mean thickness with velocity vectors at four output times
  PREFIX_profile.png  cross-wind mean thickness against x at each output time, with the analytic ridge
  PREFIX_history.png  ridge height and total kinetic energy against time
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import icepic_read  # noqa: E402

prefix = sys.argv[1]
outdir = sys.argv[2] if len(sys.argv) > 2 else os.path.dirname(prefix) or "."
base = os.path.join(outdir, os.path.basename(prefix))

run = icepic_read.open_run(prefix)
h, uc, vc, N = run.field("h"), run.field("uc"), run.field("vc"), run.field("N")
nt = h.shape[0]
times = run.times if run.times is not None else np.full(nt, np.nan)  # each record's own time (s)
pick = sorted(set(np.linspace(0, nt - 1, 4).round().astype(int)))
fig, axes = plt.subplots(1, len(pick), figsize=(4.2 * len(pick), 4), constrained_layout=True)
x, y = (c / 1000 for c in run.coords("h"))
vmax = h.max()
for ax, k in zip(np.atleast_1d(axes), pick):
    im = ax.pcolormesh(x, y, h[k], vmin=0, vmax=vmax, cmap="viridis", shading="auto")
    s = max(1, run.nx // 12)
    ice = N[k][::s, ::s] >= 0.01  # no arrows over open water, which drifts as a massless skin
    q = ax.quiver(x[::s], y[::s], np.where(ice, uc[k][::s, ::s], np.nan), np.where(ice, vc[k][::s, ::s], np.nan), color="w",
                  scale=4, scale_units="width")
    ax.quiverkey(q, 0.72, 1.04, 0.2, "0.2 m/s", labelpos="E", coordinates="axes", color="k")
    ax.set_title(f"t = {times[k] / 3600:.1f} h", loc="left")
    ax.set_xlabel("x (km)")
    ax.set_aspect("equal")
np.atleast_1d(axes)[0].set_ylabel("y (km)")
fig.colorbar(im, ax=axes, label="mean thickness h (m)")
fig.savefig(base + "_maps.png", dpi=110)
print("wrote", base + "_maps.png")

if os.path.exists(prefix + "_profile.csv"):
    rows = list(csv.DictReader(open(prefix + "_profile.csv")))
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ts = sorted(set(float(r["time_s"]) for r in rows))
    norm = matplotlib.colors.Normalize(0, max(ts[-1], 1) / 3600)
    for t in ts:  # every output time, coloured by its time (the colour bar), not one legend entry each
        sel = [r for r in rows if float(r["time_s"]) == t]
        ax.plot([float(r["x_m"]) / 1000 for r in sel], [float(r["h_mean_m"]) for r in sel], color=plt.cm.plasma(norm(t / 3600)),
                lw=2.5 if t == ts[-1] else 1, label=f"model at {t / 3600:.0f} h (the last)" if t == ts[-1] else None)
    sel = [r for r in rows if float(r["time_s"]) == ts[-1]]
    ax.plot([float(r["x_m"]) / 1000 for r in sel], [float(r["h_analytic_m"]) for r in sel], "k--", lw=2, label="analytic (Eq. 2)")
    ax.set_xlabel("x (km)")
    ax.set_ylabel("cross-wind mean thickness (m)")
    ax.legend(loc="upper left")
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=plt.cm.plasma), ax=ax, label="output time (h)")
    fig.savefig(base + "_profile.png", dpi=110)
    print("wrote", base + "_profile.png")
if os.path.exists(prefix + "_history.csv"):
    rows = list(csv.DictReader(open(prefix + "_history.csv")))
    t = np.array([float(r["time_s"]) for r in rows]) / 3600
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ax.plot(t, [float(r["ridge_height_m"]) for r in rows], "b")
    ax.set_xlabel("t (h)")
    ax.set_ylabel("ridge height (m)", color="b")
    ax2 = ax.twinx()
    ax2.semilogy(t, [max(float(r["kinetic_energy_J"]), 1e-30) for r in rows], "r")
    ax2.set_ylabel("kinetic energy (J)", color="r")
    fig.savefig(base + "_history.png", dpi=110)
    print("wrote", base + "_history.png")
