#!/usr/bin/env python3
"""The two studies' quick modes as tests: their runs complete and their figures hold, each figure asserted here
from what the study wrote, beside the study's own exit status.

usage: tests/check-studies.py error-vs-runtime|scaling ICEPIC

error-vs-runtime: tools/error-vs-runtime.py --quick, then from its error-vs-runtime.csv: the ridging sweep base
  within 3 % of the analytic profile (L2) and ridge height and steady; PIC's concentration error below upwind's
  on the rotation at every size; the manufactured solution's error falling at second order (a ratio of at least
  3.5 from 16^2 to 32^2) with both solvers, which agree to 1e-6.
scaling: tools/scaling.py --quick, then from the rows it printed: every run completed, no failed momentum solve,
  at least one Newton iteration a step, finite linear iterations and a resident size that -memory_view reported.
No timing is asserted: the machines are noisy."""
import ast
import csv
import math
import os
import subprocess
import sys
import tempfile

import icepicrun
from icepicrun import check_that as check

study, icepic = sys.argv[1], os.path.abspath(sys.argv[2])
out = tempfile.mkdtemp(prefix=f"{study}-")
tool = os.path.join(icepicrun.TOP, "tools", f"{study}.py")
r = subprocess.run([sys.executable, tool, "--quick", "--icepic", icepic, "--out", out], capture_output=True, text=True)
print(r.stdout[-4000:], r.stderr[-4000:], sep="\n")
check(r.returncode == 0, f"{study} --quick exits 0 (exit {r.returncode})")

if study == "error-vs-runtime":
    with open(os.path.join(out, "error-vs-runtime.csv")) as f:
        rows = list(csv.DictReader(f))
    base = next(x for x in rows if x["study"] == "ridging" and x["label"] == "sweep base")
    L2, height, steady = float(base["L2"]), float(base["height_err"]), float(base["steady_h"])
    check(L2 <= 0.03 and abs(height) <= 0.03 and steady > 0,
          f"ridging sweep base: profile L2 {100 * L2:.2f} %, height {100 * height:+.2f} % (within 3 %), steady from {steady:.1f} h")
    edge = [x for x in rows if x["study"] == "edge"]
    sizes = sorted({int(x["n"]) for x in edge})
    check(len(sizes) >= 2, f"the rotation ran at two sizes at least ({sizes})")
    for n in sizes:
        L1 = {x["transport"]: float(x["L1"]) for x in edge if int(x["n"]) == n}
        check(L1["pic"] < L1["upwind"], f"rotation {n}^2: PIC concentration error {L1['pic']:.4f} below upwind's {L1['upwind']:.4f}")
    mms = [x for x in rows if x["study"] == "mms"]
    by = {}
    for x in mms:
        by.setdefault(x["solver"], {})[int(x["n"])] = float(x["L2"])
    check(len(by) == 2, f"the manufactured solution with two solvers ({list(by)})")
    for solver, e in by.items():
        ratio = e[16] / e[32]
        check(ratio >= 3.5, f"MMS, {solver}: error {e[16]:.3e} at 16^2, {e[32]:.3e} at 32^2, ratio {ratio:.2f} (second order: 4)")
    a, b = by.values()
    for n in a:
        check(abs(a[n] - b[n]) <= 1e-6 * a[n], f"MMS {n}^2: the two solvers' errors {a[n]:.9e} and {b[n]:.9e} agree to 1e-6")
elif study == "scaling":
    rows = [ast.literal_eval(line) for line in r.stdout.splitlines() if line.startswith("{")]
    check(len(rows) >= 4, f"scaling printed {len(rows)} rows (two sizes of each scene)")
    for x in rows:
        what = f"{x['scene']} {x['n']}^2 on {x['ranks']} rank(s)"
        check(x["status"] == "completed", f"{what}: {x['status']}")
        check(x["failures"] == 0 and x["newton"] >= 1 and math.isfinite(x["linear"]),
              f"{what}: {x['failures']} failed solves, {x['newton']:.2f} Newton its a step, {x['linear']:.2f} linear its a Newton it")
        check(math.isfinite(x["rss"]) and x["rss"] > 0, f"{what}: resident size {x['rss'] / 1e6:.1f} MB reported by -memory_view")
else:
    sys.exit(f"check-studies.py: unknown study '{study}', not among error-vs-runtime, scaling")
icepicrun.finish()
