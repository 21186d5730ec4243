#!/usr/bin/env python3
"""A family of ridges for the SPH density (docs/ridging.md, "The SPH ridge family"): compression 3x to 10x, cells of
100 m to 800 m, 1 to 4 particles a cell, each with the grid-mediated density and the SPH density.

usage: sph-family.py [--icepic build/icepic] [--jobs 2] [--floor 1.25] [--out docs/sph-family.md]
                     [--held-out] [--h0-spacings 1.25] [--only dx,n,c,ppc] [--extra "options for every run"]

--held-out runs the five ridges with one particle a cell that are not in the family (docs/ridging.md, "One particle
a cell, held out"); --h0-spacings sets the kernel's least width in particle spacings (1.25, the family's).

Each ridge is the ridging test of Sec. 4 (wind 15 m/s from 270 degrees, Table 1's ice) on a square basin of side L and
n x n cells; its compression c = h_wall / t0 follows from the analytic ridge of docs/ridging.md, c^3 = 1 + 6 tau_a L /
(K_p t0^2), so t0 is chosen for the compression asked. The kernel is h0 = 0.625 dx (the ridging scene's), or 1.25
particle spacings where that is wider (one particle a cell), the step dt = 0.15 s per metre of cell (60 s at 400 m,
the harness's), -snes_rtol 1e-2 (ridging-fast.opts), and the run
lasts until the up-wind edge has crossed L - (ridge length) at the free drift, and 40 % more.
The analytic ridge is that of a free up-wind edge (-ridging_free_edge): level ice of K_p t0^2 / (4 tau_a) before the
ridge, which the paper's profile leaves out, 1/(c^2 - 1) of the ridge's length (docs/ridging.md).
A row passes when the run completes with the ridge height and the profile L2 within 5 % of the analytic ones, or
stops with exit 77 naming -kernel_sph_check_factor or -kernel_sph_check_mean, or is refused at set-up naming
-particles_per_cell (SPH with one particle a cell): it says why it cannot."""
import concurrent.futures
import math
import os
import sys

import icepicrun  # noqa: E402

icepic = icepicrun.arg("--icepic", os.path.join(icepicrun.TOP, "build", "icepic"))
jobs = int(icepicrun.arg("--jobs", "2"))
floor = icepicrun.arg("--floor", "1.25")
out = icepicrun.arg("--out", None)
work = icepicrun.arg("--work", "/tmp/sph-family")
spacings = float(icepicrun.arg("--h0-spacings", "1.25"))
os.makedirs(work, exist_ok=True)
TAU, KP = icepicrun.RIDGE_TAU, icepicrun.RIDGE_KP
UFREE = math.sqrt(TAU / (1010 * 0.0045))

# (cell m, cells a side, compression, particles a cell)
CASES = [(800, 25, 3, 2), (800, 25, 6, 2), (800, 25, 10, 2),
         (400, 50, 3, 2), (400, 50, 6, 1), (400, 50, 6, 4), (400, 50, 10, 2),
         (200, 50, 3, 2), (200, 50, 7, 2), (200, 50, 10, 2),
         (100, 50, 3, 2), (100, 50, 7, 2)]
if "--held-out" in sys.argv:
    CASES = [(400, 50, 6, 1), (800, 25, 6, 1), (400, 50, 3, 1), (400, 50, 10, 1), (200, 50, 7, 1), (100, 50, 7, 1)]
if icepicrun.arg("--only", None):  # one case, "dx,n,c,ppc"
    CASES = [tuple(int(v) for v in icepicrun.arg("--only", None).split(","))]
extra_args = icepicrun.arg("--extra", "").split()  # more options for every run


def case_args(dx, n, c, ppc):
    L = dx * n
    t0 = math.sqrt(6 * TAU * L / (KP * (c ** 3 - 1)))
    length = (c ** 2 - 1) * KP * t0 ** 2 / (4 * TAU)
    T = 1.4 * (L - length) / UFREE + 3600
    dt = 0.15 * dx
    T = math.ceil(T / dt) * dt
    return t0, ["-options_file", os.path.join(icepicrun.TOP, "options", "ridging.opts"), "-grid_nx", str(n), "-grid_ny", str(n),
                "-grid_lx", f"{L:g}", "-grid_ly", f"{L:g}", "-ice_init_thickness", f"{t0:.6g}", "-kernel_h0", f"{max(0.625 * dx, spacings * dx / ppc):g}",
                "-particles_per_cell", str(ppc), "-ts_dt", f"{dt:g}", "-ts_max_time", f"{T:g}", "-snes_rtol", "1e-2",
                "-output_fields", "0", "-output_interval", "0", "-icepic_quiet", "-ridging_free_edge"]


def one(case, density):
    dx, n, c, ppc = case
    t0, args = case_args(*case)
    extra = ["-kernel_density", density] + (["-particles_h0_floor", floor] if density == "sph" else [])
    name = f"{density}_{dx}_{c}_{ppc}"
    r = icepicrun.launch(icepic, 1, [*args, *extra, *extra_args], os.path.join(work, name), timeout=3000)
    s = r.summary or {}
    named = [o for o in ("-kernel_sph_check_factor", "-kernel_sph_check_mean") if o in r.out]
    refused = r.rc == 75 and "-particles_per_cell 2 or more" in r.out  # SPH refuses one particle a cell at set-up
    return case, density, t0, r.rc, s, named[0][len("-kernel_sph_check_"):] if named else None, refused


rows = []
with concurrent.futures.ThreadPoolExecutor(jobs) as ex:
    for res in ex.map(lambda a: one(*a), [(c, d) for c in CASES for d in ("grid", "sph")]):
        rows.append(res)
        case, density, t0, rc, s, named, refused = res
        print(case, density, rc, s.get("status"), s.get("ridge_height_m"), s.get("profile_error_L2_rel"), flush=True)

lines = ["| cell (m) | cells | compression | particles a cell | t0 (m) | density | status | ridge | profile L2 | across | "
         "SPH/grid factor | SPH/grid mean | wall (s) | holds |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
for (dx, n, c, ppc), density, t0, rc, s, named, refused in rows:
    if s.get("status") == "completed":
        h = s["ridge_height_m"] / s["ridge_height_analytic_m"] - 1
        l2 = s["profile_error_L2_rel"]
        ok = abs(h) <= 0.05 and l2 <= 0.05
        fig = f"{100 * h:+.2f} % | {100 * l2:.2f} % | {100 * s['cross_wind_variation_rel']:.2f} %"
    elif refused:
        ok, named = True, "-particles_per_cell"
        fig = "- | - | -"
        s = dict(s, status="refused")
    else:
        ok = rc == 77 and named is not None
        fig = "- | - | -"
    fac, mean = s.get("sph_grid_density_factor_max"), s.get("sph_grid_density_mean_log_max")
    status = s.get("status", f"exit {rc}") + (f" ({named})" if named else "")
    lines.append(f"| {dx} | {n} | {c} | {ppc} | {t0:.3f} | {density} | {status} | {fig} | "
                 f"{f'{fac:.3f}' if fac else '-'} | {f'{mean:.3f}' if mean is not None else '-'} | "
                 f"{s.get('wall_time_s', 0):.1f} | {'yes' if ok else 'NO'} |")
print("\n".join(lines))
if out:
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
