#!/usr/bin/env python3
"""The Liaodong Bay scene (options/liaodong.opts): runs it, checks it, and draws its pictures.

usage: tests/check-liaodong.py [--icepic PATH] [--ranks 1,2] [--deg 0.1|0.05|0.025] [--scene OPTS] [--plots DIR] [--out DIR]

Runs the 72 h scene on each rank count (run from anywhere: the scene's data paths are relative to
the checkout), then checks, from the last run:
  - mass: initial = final + lost through the open sides (within 1e-12), and the loss is reported;
  - no ice on land: the grid mass on land cells is 0 at every output, and no particle lies in a land cell;
  - the tide at JZ20-2: M2 amplitude of the elevation within 10 % of the published 0.83 m;
  - the ice velocity at JZ20-2 oscillates with the M2 period: the largest peak of its periodogram
    between 6 h and 36 h lies within 10 % of 12.42 h;
  - the ice edge (the southernmost cell with N >= 0.15 in each column) moves south under the north wind;
and reports how much of the time the JZ20-2 thickness is within the observed 9-13 cm. --scene runs another options
file of the bay (options/liaodong-gridded.opts: the synthetic storm and ice chart from netCDF files) with the same
checks, but for the edge's direction, which only the north wind of the idealised scene fixes (reported instead).
With --plots it writes liaodong_maps.png (thickness and concentration at 0, 24, 48, 72 h),
liaodong_jz20-2.png (thickness and speed, Fig. 8) and liaodong_tide.png (elevation and current).
Exits non-zero if a check fails.
"""
import csv
import math
import os
import tempfile

import numpy as np

import icepicrun
from icepicrun import arg, check_that as check

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.normpath(os.path.join(here, ".."))


icepic = os.path.abspath(arg("--icepic", os.path.join(top, "build", "icepic")))
ranks = [int(r) for r in arg("--ranks", "2").split(",")]
deg = arg("--deg", "0.1")
scene = arg("--scene", os.path.join("options", "liaodong.opts"))
idealised = os.path.basename(scene) == "liaodong.opts"
plots = arg("--plots", None)
out = arg("--out", tempfile.mkdtemp(prefix="liaodong-"))
M2 = 44714.16
LON_W, LAT_S, LAT_N = 119.5, 38.5, 41.2
data = os.path.join("options", "data", "liaodong")
extra = [] if deg == "0.1" else ["-grid_deg", deg, "-grid_mask_file", os.path.join(data, f"mask_{deg}deg.txt"), "-ice_init_file",
                                 os.path.join(data, f"ice_{deg}deg.txt"), "-tide_depth_file", os.path.join(data, f"depth_{deg}deg.txt")]
prefix = os.path.join(out, "liaodong")
for n in ranks:
    r = icepicrun.launch(icepic, n, ["-options_file", scene, *extra, "-icepic_quiet"], prefix, cwd=top,
                         timeout=1800)
    if r.rc != 0 or r.summary is None:
        icepicrun.failed(r)
    s = r.summary
    print(f"info: {deg} deg, {n} rank(s): {s['steps']} steps in {s['wall_time_s']:.2f} s (run loop), {s['particles']} particles, "
          f"{s['snes_iterations']} Newton iterations, {s['snes_failures']} failed solves", flush=True)

m0, m1, lost = s["mass_initial_kg"], s["mass_final_kg"], s["mass_lost_open_boundary_kg"]
check(abs(m0 - m1 - lost) <= 1e-12 * m0, f"mass: initial {m0:.6e} kg = final {m1:.6e} + lost through the open sides {lost:.3e} kg "
      f"({100 * lost / m0:.3f} % of the ice, {s['particles_lost_open_boundary']} particles), within 1e-12")

import icepic_read  # noqa: E402

out = icepic_read.open_run(prefix)
nx, ny, dx, dy = out.nx, out.ny, out.dx, out.dy
mask = np.loadtxt(os.path.join(top, data, f"mask_{deg}deg.txt"), comments="#")[::-1]  # south row first
M, N, H = out.field("M"), out.field("N"), out.field("h")
land_mass = float(np.abs(M[:, mask == 1]).max())
inland = 0
for k in range(len(out.particle_steps)):
    p = out.particles(k)["position"]
    i = np.clip((p[:, 0] / dx).astype(int), 0, nx - 1)
    j = np.clip((p[:, 1] / dy).astype(int), 0, ny - 1)
    inland += int((mask[j, i] == 1).sum())
check(land_mass == 0 and inland == 0, f"no ice on land: largest grid mass on a land cell {land_mass:g} kg/m^2 over {M.shape[0]} outputs; "
      f"{inland} particles in land cells over {len(out.particle_steps)} outputs")

rows = list(csv.DictReader(l for l in open(prefix + "_probes.csv") if not l.startswith("#")))
jz = [r for r in rows if r["probe"] == "JZ20-2"]
t = np.array([float(r["time_s"]) for r in jz])
col = {k: np.array([float(r[k]) for r in jz]) for k in jz[0] if k.endswith(("_m", "_s")) or k == "N"}


def m2_amp(y):
    A = np.c_[np.cos(2 * math.pi * t / M2), np.sin(2 * math.pi * t / M2), np.ones_like(t), t]
    c = np.linalg.lstsq(A, y, rcond=None)[0]
    return math.hypot(c[0], c[1])


eta_amp = m2_amp(col["eta_m"])
check(abs(eta_amp / 0.83 - 1) <= 0.10, f"tide at JZ20-2: M2 elevation amplitude {eta_amp:.3f} m (published 0.83 m, within 10 %)")
cur = np.hypot(col["uw_m_s"], col["vw_m_s"])
print(f"info: tidal current at JZ20-2: M2 amplitudes u {m2_amp(col['uw_m_s']):.2f}, v {m2_amp(col['vw_m_s']):.2f} m/s, "
      f"speed up to {cur.max():.2f} m/s (published 0.4-0.7 m/s near JZ20-2)")
yk = [r for r in rows if r["probe"] == "Yingkou"]
if yk:
    a = m2_amp(np.array([float(r["eta_m"]) for r in yk]))
    print(f"info: M2 elevation amplitude at the bay head (Yingkou) {a:.2f} m (published about 1.1 m)")

# periodogram of the ice velocity at JZ20-2 (the component along the tidal axis carries the tide)
dt = t[1] - t[0]
best = None
for key in ("u_m_s", "v_m_s"):
    y = col[key] - np.polyval(np.polyfit(t, col[key], 1), t)
    periods = np.linspace(6 * 3600, 36 * 3600, 601)
    power = [abs(np.sum(y * np.exp(-2j * math.pi * t / P))) ** 2 for P in periods]
    k = int(np.argmax(power))
    if best is None or power[k] > best[0]:
        best = (power[k], periods[k], key)
check(abs(best[1] / M2 - 1) <= 0.10, f"ice velocity at JZ20-2 ({best[2]}) peaks at a period of {best[1] / 3600:.2f} h "
      f"(M2 12.42 h, within 10 %)")
h, hi = col["h_m"], col["hi_m"]
band = lambda y: 100 * np.mean((y >= 0.09) & (y <= 0.13))  # noqa: E731
print(f"info: JZ20-2 thickness within the observed 9-13 cm: mean thickness {band(h):.0f} % of the time "
      f"(range {h.min():.3f}-{h.max():.3f} m), floe thickness h_i {band(hi):.0f} % ({hi.min():.3f}-{hi.max():.3f} m)")


def edge_lat(Nk):
    lats = []
    for i in range(nx):
        js = np.nonzero(Nk[:, i] >= 0.15)[0]
        if len(js):
            lats.append(LAT_S + (js.min() + 0.5) * (LAT_N - LAT_S) / ny)
    return np.mean(lats) if lats else float("nan")


e0, e1 = edge_lat(N[0]), edge_lat(N[-1])
if idealised:
    check(e1 < e0, f"the ice edge (mean over columns of the southernmost cell with N >= 0.15) moves south under the north wind: "
          f"from {e0:.3f} N to {e1:.3f} N, {111.2 * (e0 - e1):.1f} km")
else:
    print(f"info: the ice edge (mean over columns of the southernmost cell with N >= 0.15) from {e0:.3f} N to {e1:.3f} N, "
          f"{111.2 * (e0 - e1):.1f} km south")

if plots:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(plots, exist_ok=True)
    lon = LON_W + (np.arange(nx) + 0.5) * 3.0 / nx
    lat = LAT_S + (np.arange(ny) + 0.5) * (LAT_N - LAT_S) / ny
    idx = [min(int(round(hh / 6)), M.shape[0] - 1) for hh in (0, 24, 48, 72)]
    fig, ax = plt.subplots(2, 4, figsize=(16, 8), sharex=True, sharey=True, constrained_layout=True)
    for r, (fld, lab, vmax) in enumerate(((H, "mean thickness (m)", 0.25), (N, "concentration", 1.0))):
        for c, k in enumerate(idx):
            a = ax[r, c]
            im = a.pcolormesh(lon, lat, np.ma.masked_where(mask == 1, fld[k]), vmin=0, vmax=vmax, cmap="Blues_r" if r else "viridis",
                              shading="nearest")
            a.contour(lon, lat, mask, levels=[0.5], colors="k", linewidths=0.8)
            a.plot(121.35, 40.5, "r^", ms=6)
            a.set_title(f"{lab}, {6 * k} h")
            a.set_aspect(1 / math.cos(math.radians(39.85)))
            if r == 1:
                a.set_xlabel("longitude (deg E)")
            if c == 0:
                a.set_ylabel("latitude (deg N)")
        fig.colorbar(im, ax=ax[r, :].tolist(), shrink=0.8, label=lab)
    fig.suptitle("Liaodong Bay, idealised north-wind event and ice (see options/liaodong.opts); JZ20-2 marked")
    fig.savefig(os.path.join(plots, "liaodong_maps.png"), dpi=90)
    plt.close(fig)
    def series(top, top_label, bottom, bottom_label):
        """Two stacked time series at JZ20-2: top and bottom are lists of (values, legend label or None)."""
        fig, ax = plt.subplots(2, 1, figsize=(11, 6), sharex=True, constrained_layout=True)
        for a, curves, label in ((ax[0], top, top_label), (ax[1], bottom, bottom_label)):
            for y, lab in curves:
                a.plot(t / 3600, y, label=lab)
            a.set_ylabel(label)
        ax[1].set_xlabel("hours from the start")
        return fig, ax

    def save(fig, name, title):
        fig.suptitle(title)
        fig.savefig(os.path.join(plots, name), dpi=90)
        plt.close(fig)

    fig, ax = series([(100 * h, "mean thickness h"), (100 * hi, "floe thickness h_i")], "cm", [(col["speed_m_s"], "ice speed")], "m/s")
    ax[0].axhspan(9, 13, color="grey", alpha=0.2, label="observed 9-13 cm")
    for a in ax:  # beside the curves, not over them
        a.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save(fig, "liaodong_jz20-2.png", "JZ20-2 (121.35 E, 40.5 N): ice thickness and speed (cf. Fig. 8 of the paper)")
    fig, ax = series([(col["eta_m"], None)], "elevation (m)", [(col["uw_m_s"], "u (east)"), (col["vw_m_s"], "v (north)")],
                     "tidal current (m/s)")
    ax[1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save(fig, "liaodong_tide.png", "JZ20-2: tidal elevation and current of the shallow-water model (M2)")
    print("wrote the pictures in", plots)

icepicrun.finish()
print("all Liaodong Bay checks passed")
