#!/usr/bin/env python3
"""What reading and interpolating gridded forcing costs: the basin at N^2 cells on R ranks, driven by a wind file on a
grid four times coarser than the model's (x/y, netCDF-4, a record every hour, a moving pattern), and the share of the
"Forcing" stage of -log_view in the time of the steps (every stage but set-up). Each size runs twice, alternating
with the same run without the file (uniform wind), and the medians are reported.

usage: tools/bench-forcing.py [--icepic build/icepic] [--sizes 128,1024] [--ranks 2] [--steps 6] [--out docs/bench-forcing.md]
"""
import os
import re
import statistics
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import icepicrun  # noqa: E402
from icepicrun import arg  # noqa: E402

import netCDF4  # noqa: E402

icepic = os.path.abspath(arg("--icepic", os.path.join(icepicrun.TOP, "build", "icepic")))
sizes = [int(s) for s in arg("--sizes", "128,1024").split(",")]
ranks = int(arg("--ranks", "2"))
steps = int(arg("--steps", "6"))
report = arg("--out", None)
work = tempfile.mkdtemp(prefix="bench-forcing-")
DT = 600.0


def write_wind(path, n, L):
    nf = max(n // 4, 8) + 3
    x = np.linspace(-L / (nf - 3), L + L / (nf - 3), nf)
    with netCDF4.Dataset(path, "w") as d:
        d.createDimension("time", None)
        d.createDimension("y", nf)
        d.createDimension("x", nf)
        t = d.createVariable("time", "f8", ("time",))
        t.units = "hours since 2025-01-20 00:00:00"
        d.createVariable("x", "f8", ("x",))[:] = x
        d.createVariable("y", "f8", ("y",))[:] = x
        d["x"].units = d["y"].units = "m"
        X, Y = np.meshgrid(x, x)
        u = d.createVariable("u10", "f4", ("time", "y", "x"))
        v = d.createVariable("v10", "f4", ("time", "y", "x"))
        u.units = v.units = "m s-1"
        for k in range(int(steps * DT / 3600) + 2):
            t[k] = k
            ph = 2 * np.pi * (X / L - 0.1 * k)
            u[k] = 8 + 3 * np.sin(ph) * np.cos(2 * np.pi * Y / L)
            v[k] = 2 * np.cos(ph)


def stages(log):
    """Seconds in each stage of -log_view's summary of stages."""
    out = {}
    part = log.split("Summary of Stages:")[1] if "Summary of Stages:" in log else ""
    for line in part.splitlines()[3:]:
        m = re.match(r"\s*\d+:\s+(.+?):\s+([0-9.e+-]+)", line)
        if not m:
            break
        out[m.group(1).strip()] = float(m.group(2))
    return out


rows = []
for n in sizes:
    L = 400.0 * n
    f = os.path.join(work, f"wind_{n}.nc")
    write_wind(f, n, L)
    base = ["-options_file", os.path.join(icepicrun.TOP, "options", "basin.opts"), "-grid_nx", str(n), "-grid_ny", str(n),
            "-grid_lx", str(L), "-grid_ly", str(L), "-ice_init_box", f"0,{L},0,{L}", "-ts_dt", str(DT), "-ts_max_time",
            str(steps * DT), "-output_fields", "0", "-log_view", "-icepic_quiet"]
    with_file = [*base, "-start_date", "2025-01-20", "-forcing_wind_file", f]
    fr, step, plain = [], [], []
    for rep in range(2):
        for kind, args in (("file", with_file), ("uniform", base)):
            if kind == "file":  # the basin's uniform wind, which the file replaces, left out
                opts = os.path.join(work, "basin_nowind.opts")
                with open(os.path.join(icepicrun.TOP, "options", "basin.opts")) as src, open(opts, "w") as dst:
                    dst.writelines(l for l in src if not l.startswith(("-wind_speed", "-wind_direction")))
                args = [opts if a.endswith("basin.opts") else a for a in args]
            r = subprocess.run(icepicrun.MPIEXEC + ["-n", str(ranks), icepic, *args, "-output_prefix",
                                                    os.path.join(work, f"b{n}")], capture_output=True, text=True,
                               env=icepicrun.ENV, timeout=3600)
            if r.returncode:
                sys.exit(f"{kind} at {n}^2 failed (exit {r.returncode}):\n{r.stdout[-3000:]}{r.stderr[-2000:]}")
            st = stages(r.stdout)
            total = sum(v for k, v in st.items() if k not in ("Main Stage", "Set-up"))
            if kind == "file":
                fr.append(st.get("Forcing", 0.0))
                step.append(total)
            else:
                plain.append(total)
            print(f"{n}^2, {ranks} ranks, {kind}: steps {total:.3f} s, forcing {st.get('Forcing', 0.0):.4f} s", flush=True)
    mf, ms, mp = statistics.median(fr), statistics.median(step), statistics.median(plain)
    rows.append((n, mf, ms, mp, 100 * mf / ms))

lines = ["| cells | ranks | steps | Forcing stage (s) | all steps with the file (s) | share | steps with the uniform wind (s) |",
         "|---|---|---|---|---|---|---|"]
for n, mf, ms, mp, share in rows:
    lines.append(f"| {n}^2 | {ranks} | {steps} | {mf:.4f} | {ms:.3f} | {share:.2f} % | {mp:.3f} |")
print("\n".join(lines))
if report:
    with open(report, "w") as f:
        f.write("# The cost of gridded forcing (tools/bench-forcing.py)\n\n")
        f.write("The basin at N^2 cells of 400 m, driven by a wind file on a grid 4 times coarser than the model's (x/y, a "
                "record an hour, a moving pattern), dt 600 s; the Forcing stage of -log_view (reading the records, "
                "interpolating to the faces, setting the field) against the time of all the steps' stages (set-up left "
                "out); medians of 2 runs, alternated with the same scene under the uniform wind.\n\n")
        f.write("\n".join(lines) + "\n")
