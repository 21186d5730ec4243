#!/usr/bin/env python3
"""Where each solver design's time and memory go on box2001 from rest (docs/solver-designs.md, "Set-up, solve and
memory"): for each design still selectable by options, one run of 1 rank, its iterations, the momentum stage's
-log_view events (PCSetUp: the factorisations; KSPSolve: the linear solves; SNESJacobianEval: the matrix assembly;
SNESFunctionEval: the residuals), the run loop's time and the process's peak resident memory (/usr/bin/time).

usage: solver-designs.py N[:SECONDS] DESIGN ... [--icepic build/icepic] [--work /tmp/solver-designs]
  N cells a side, SECONDS of simulated time (10800: the first 3 h); DESIGN from the names in DESIGNS below.
Run the designs one after another on an otherwise idle machine, and the default first and last, to see the drift."""
import json
import os
import re
import subprocess
import sys

import icepicrun  # noqa: E402

O = lambda f: ["-options_file", os.path.join(icepicrun.TOP, "options", f)]  # noqa: E731
DESIGNS = {
    "default": [],
    "double": ["-sub_pc_bandilu_single", "false"],
    "asm-bandilu": O("solvers/asm-bandilu.opts"),
    "rule3": ["-sub_pc_bandilu_auto_tol", "0.3", "-sub_pc_bandilu_level", "3"],
    "rule5": ["-sub_pc_bandilu_auto_tol", "0.3", "-sub_pc_bandilu_level", "5"],
    "ew": ["-snes_ksp_ew"],
    "bt": ["-snes_linesearch_type", "bt"],
    "cp": ["-snes_linesearch_type", "cp"],
    "gamg": ["-pc_type", "gamg"],
    "mg": O("solvers/mg.opts"),
    "mg-ilu5": O("solvers/mg.opts") + ["-mg_levels_pc_type", "ilu", "-mg_levels_pc_factor_levels", "5"],
}
pos = [a for i, a in enumerate(sys.argv[1:], 1) if not a.startswith("--") and not sys.argv[i - 1].startswith("--")]
if not pos or any(d not in DESIGNS for d in pos[1:]):
    sys.exit(__doc__)
N, _, T = pos[0].partition(":")
icepic = icepicrun.arg("--icepic", os.path.join(icepicrun.TOP, "build", "icepic"))
work = icepicrun.arg("--work", "/tmp/solver-designs")
os.makedirs(work, exist_ok=True)


def event(log, name):
    i = log.find("--- Event Stage 3: Momentum solve")
    stage = log[i:log.find("--- Event Stage", i + 10)] if i >= 0 else ""
    m = re.search(r"^%s\s+\d+\s+\S+\s+(\S+)" % re.escape(name), stage, re.M)
    return float(m.group(1)) if m else 0.0


for d in pos[1:]:
    pre = os.path.join(work, f"{d}_{N}")
    cmd = ["/usr/bin/time", "-f", "MAXRSS %M", icepic, *O("box2001.opts"), "-grid_n", N, "-ts_max_time", T or "10800",
           "-output_fields", "0", "-output_interval", "0", "-icepic_quiet", "-log_view", *DESIGNS[d], "-output_prefix", pre]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=3600, env=icepicrun.ENV)
    log = p.stdout + p.stderr
    s = json.load(open(pre + ".json")) if os.path.exists(pre + ".json") else {}
    rss = re.search(r"MAXRSS (\d+)", log)
    print(json.dumps(dict(design=d, N=int(N), rc=p.returncode, status=s.get("status"), newton=s.get("snes_iterations"),
                          gmres=s.get("ksp_iterations"), failures=s.get("snes_failures"), loop_s=s.get("wall_time_s"),
                          factor_s=event(log, "PCSetUp"), solve_s=event(log, "KSPSolve"),
                          assembly_s=event(log, "SNESJacobianEval"), residual_s=event(log, "SNESFunctionEval"),
                          peak_mb=int(rss.group(1)) // 1024 if rss else None, kinetic_energy_J=s.get("kinetic_energy_J"))),
          flush=True)
