#!/usr/bin/env python3
"""Nonlinear solver comparison: the primal-dual default, JFNK (the default before), plain Picard and coloured Newton, on the ridging scene
and on a 512 x 512 grid, at two time steps. Prints a markdown table of nonlinear and linear iterations
per step and wall time per step, each from the run's JSON summary.

usage: tools/bench-momentum.py [ICEPIC] [--quick]
"""
import json
import os
import subprocess
import sys
import tempfile

import icepicrun

here = os.path.dirname(os.path.abspath(__file__))
icepic = next((a for a in sys.argv[1:] if not a.startswith("--")), os.path.join(here, "..", "build", "icepic"))
quick = "--quick" in sys.argv
opts = os.path.join(here, "..", "options", "ridging.opts")
work = tempfile.mkdtemp(prefix="bench-momentum-")
limit = 60 if quick else 240  # seconds a run may take

cases = []
for dt, steps in ((9, 40 if quick else 400), (300, 12 if quick else 48)):
    cases.append(("ridging 50 x 50", dt, steps, []))
for dt, steps in ((9, 3 if quick else 5), (300, 3 if quick else 5)):
    cases.append(("ridging 512 x 512", dt, steps, ["-grid_nx", "512", "-grid_ny", "512", "-particles_per_cell", "1"]))
solvers = (("primal-dual (default)", []),
           ("JFNK, ILU(0) (the default before)", ["-momentum_jacobian", "jfnk", "-pc_type", "ilu", "-pc_factor_levels", "0",
                                                  "-momentum_mat_type", "aij"]),
           ("Picard", ["-momentum_jacobian", "picard", "-snes_max_it", "100"]),
           ("Newton, coloured FD Jacobian", ["-momentum_jacobian", "colored"]))
print("| scene | dt (s) | solver | steps | nonlinear its/step | linear its/step | wall s/step | status |")
print("|---|---|---|---|---|---|---|---|")
for scene, dt, steps, extra in cases:
    for name, sargs in solvers:
        if "512" in scene and ("coloured" in name or ("Picard" in name and dt > 9)):
            continue  # coloured: 50 residuals of 525,000 unknowns per Jacobian; Picard at dt 300: 100 iterations a step, minutes
        prefix = os.path.join(work, "run")
        cmd = [*icepicrun.MPIEXEC, "-n", "1", icepic, "-options_file", opts, *extra, *sargs, "-ts_dt", str(dt), "-ts_max_time", str(dt * steps),
               "-snes_rtol", "1e-8", "-output_fields", "0", "-icepic_quiet", "-output_prefix", prefix, "-momentum_retry_max", "0"]
        try:
            subprocess.run(cmd, capture_output=True, text=True, env=icepicrun.ENV, timeout=limit)
        except subprocess.TimeoutExpired:
            print(f"| {scene} | {dt} | {name} | - | - | - | > {limit / steps:.0f} | stopped after {limit} s |", flush=True)
            continue
        s = json.load(open(prefix + ".json"))
        n = max(s["steps"], 1)
        print(f"| {scene} | {dt} | {name} | {s['steps']} | {s['snes_iterations'] / n:.2f} | {s['ksp_iterations'] / n:.1f} | "
              f"{s['wall_time_s'] / n:.4f} | {s['status']} |", flush=True)
