#!/usr/bin/env python3
"""The ridging check (-ridging_check) with the wind from each side: the analytic ridge lies against the down-wind wall.

usage: check-ridging.py ICEPIC WORKDIR
The coarse ridging scene (25 x 25 cells, h0 500 m, dt 60 s, 16 h) with the wind from 270, 90, 0 and 180 degrees on 1 rank,
and from 90 degrees on 2 ranks: the basin is square and symmetric, so every direction must give the ridge height, length
and profile errors of 270 degrees, and those within the coarse run's tolerances (8 % and 6 %); a wind off the grid axes
is refused naming the option; a ridge that misses -ridging_height_tol is a failed check (exit 77, status "failed"). The mirror images along x agree within 4e-10; a wind along y orders the same equations
another way, and its iterative solves stop elsewhere within their tolerances (measured 5.5e-9): 1e-7 is asked.
A threefold ridge on 800 m cells against the steady state of a free up-wind edge (-ridging_free_edge) on 1 and 2 ranks,
and against the paper's profile, which misses it.
"""
import os
import sys

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic, work = sys.argv[1:3]
os.makedirs(work, exist_ok=True)
scene = ["-options_file", os.path.join(icepicrun.TOP, "options", "ridging.opts"), "-grid_nx", "25", "-grid_ny", "25",
         "-kernel_h0", "500", "-ts_dt", "60", "-output_fields", "0"]
keys = ("ridge_height_m", "ridge_length_m", "profile_error_L2_rel", "cross_wind_variation_rel")
ref, _ = icepicrun.run(icepic, 1, os.path.join(work, "wind270"), [*scene, "-wind_direction", "270"])
h = ref["ridge_height_m"] / ref["ridge_height_analytic_m"] - 1
check_that(abs(h) <= 0.08 and ref["profile_error_L2_rel"] <= 0.06, f"270 degrees: ridge {100 * h:+.2f} %, profile L2 "
           f"{100 * ref['profile_error_L2_rel']:.2f} % (within 8 % and 6 %)")
for d, n in (("90", 1), ("0", 1), ("180", 1), ("90", 2)):
    s, _ = icepicrun.run(icepic, n, os.path.join(work, f"wind{d}_n{n}"), [*scene, "-wind_direction", d])
    diff = max(abs(s[k] - ref[k]) / max(abs(ref[k]), 1e-300) for k in keys)
    check_that(diff <= 1e-7, f"{d} degrees, {n} rank(s): ridge {s['ridge_height_m']:.6f} m, length {s['ridge_length_m']:.1f} m, "
               f"L2 {100 * s['profile_error_L2_rel']:.3f} %, across {100 * s['cross_wind_variation_rel']:.3f} %: those of 270 "
               f"degrees within {diff:.1e} (<= 1e-7)")
for n in (1, 2):
    r = icepicrun.launch(icepic, n, [*scene, "-wind_direction", "225", "-icepic_quiet"], os.path.join(work, f"wind225_n{n}"))
    check_that(r.rc != 0 and "-wind_direction" in r.out and "-ridging_check" in r.out,
               f"225 degrees, {n} rank(s): refused naming -ridging_check and -wind_direction (exit {r.rc})")
# a tolerance the ridge misses: a failed check (exit 77), and the summary and the HDF5 file say so, not "completed"
import icepic_read  # noqa: E402
for n in (1, 2):
    prefix = os.path.join(work, f"tol_n{n}")
    r = icepicrun.launch(icepic, n, [*scene, "-output_fields", "1", "-ts_max_time", "3600", "-ridging_height_tol", "0.01", "-icepic_quiet"], prefix)
    st = icepic_read.open_run(prefix).status or "(none)"
    s = r.summary or {}
    check_that(r.rc == 77 and s.get("status") == "failed" and "-ridging_height_tol" in s.get("error", "") and st == "failed",
               f"-ridging_height_tol 0.01 missed, {n} rank(s): exit {r.rc}, summary {s.get('status')} naming the option, "
               f"HDF5 file {st}")

# A free up-wind edge (-ridging_free_edge): at a compression of 3 the level ice before the ridge, where the stress
# rises from 0 to the yield of level ice, is K_p t0^2 / (4 tau_a) = 1/8 of the ridge, and the paper's profile, which
# starts the ridge at the edge, misses the steady state by that (L2 7.6 % on 800 m cells, 12-13 % on 100-400 m cells).
# Solved to the default -snes_rtol 1e-8: 1 and 2 ranks agree to the solve's tolerance (1e-9 here), and solved to 1e-2
# the ridge height itself moved by 0.6 % with the first iterate of each step
import math  # noqa: E402
TAU, KP = icepicrun.RIDGE_TAU, icepicrun.RIDGE_KP
t0 = float(f"{math.sqrt(6 * TAU * 20000 / (KP * 26)):.6g}")  # compression 3 by the paper's profile, c^3 = 1 + 6 tau_a L / (K_p t0^2)
edge = ["-options_file", os.path.join(icepicrun.TOP, "options", "ridging.opts"), "-grid_nx", "25", "-grid_ny", "25",
        "-ice_init_thickness", f"{t0:.6g}", "-kernel_h0", "500", "-ts_dt", "120", "-ts_max_time", "52200",
        "-output_fields", "0", "-output_interval", "0"]
free = {}
for n in (1, 2):
    free[n], _ = icepicrun.run(icepic, n, os.path.join(work, f"free_edge_n{n}"), [*edge, "-ridging_free_edge"])
paper, _ = icepicrun.run(icepic, 1, os.path.join(work, "paper_edge"), edge)
s = free[1]
check_that(abs(s["ridge_level_ice_analytic_m"] / (KP * t0 ** 2 / (4 * TAU)) - 1) <= 1e-12 and paper["ridge_level_ice_analytic_m"] == 0,
           f"free edge: level ice {s['ridge_level_ice_analytic_m']:.1f} m before the ridge, K_p t0^2/(4 tau_a) (0 for the paper's profile)")
h = s["ridge_height_m"] / s["ridge_height_analytic_m"] - 1
check_that(abs(h) <= 0.05 and s["profile_error_L2_rel"] <= 0.05 and abs(s["ridge_length_m"] - s["ridge_length_analytic_m"]) <= 800,
           f"free edge, the 3x ridge on 800 m cells: ridge {100 * h:+.2f} %, profile L2 {100 * s['profile_error_L2_rel']:.2f} % "
           f"(within 5 %), length {s['ridge_length_m']:.0f} m against {s['ridge_length_analytic_m']:.0f} m (within a cell)")
diff = max(abs(free[2][k] - s[k]) / max(abs(s[k]), 1e-300) for k in keys)
check_that(diff <= 1e-7, f"free edge, 2 ranks: the figures of 1 rank within {diff:.1e} (<= 1e-7)")
check_that(paper["profile_error_L2_rel"] > 0.05 and paper["ridge_length_m"] > paper["ridge_length_analytic_m"] + 400,
           f"the paper's profile on the same ridge: L2 {100 * paper['profile_error_L2_rel']:.2f} % (> 5 %), length "
           f"{paper['ridge_length_m']:.0f} m against {paper['ridge_length_analytic_m']:.0f} m: the level ice it leaves out")
icepicrun.finish()
