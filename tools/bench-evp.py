#!/usr/bin/env python3
"""The cost of an explicit subcycle (mEVP and aEVP) on box2001 against the memory traffic it needs.

usage: /usr/bin/python3 tools/bench-evp.py [--icepic BUILD/icepic] [--sizes 80,160,320,640,1280] [--ranks 1,2]
       [--repeats 3] [--out docs/bench-evp.md]

Each size runs box2001's first hour (one step from rest, dt 1 h, transport none; the particles' masses not fitted to the
grid's initial thickness, -ice_init_fit false, a set-up of a minute at 1280^2 that a subcycle's cost does not depend
on) with N = 20 and N = 120 subcycles, the runs alternated, --repeats times; the time of a subcycle is the difference
of the medians of the run loop's wall time over the 100 extra subcycles, per cell (so the step's fixed work, its force
scales and its final residual, drops out). The step's time at CICE's 120 subcycles is the median of the N = 120 runs. The floor: a subcycle must at least
read the face velocities (16 bytes a cell), the cell fields M, h, N, P (32), the wind and the current (32) and the
relaxed stresses (24), and write the stresses and the velocities back (40): 144 bytes a cell, over the memory
bandwidth that numpy's streaming add (a = b + c on 2^25 doubles, 24 bytes an element) reaches on as many processes
as ranks, measured in the same run."""
import multiprocessing
import os
import statistics
import sys
import time

import numpy as np

import icepicrun
from icepicrun import arg

top = icepicrun.TOP
icepic = os.path.abspath(arg("--icepic", os.path.join(top, "build", "icepic")))
sizes = [int(s) for s in arg("--sizes", "80,160,320,640,1280").split(",")]
ranks = [int(r) for r in arg("--ranks", "1,2").split(",")]
repeats = int(arg("--repeats", "3"))
out_md = arg("--out", None)
work = "/tmp/bench-evp"
os.makedirs(work, exist_ok=True)
FLOOR_BYTES = 144
N1, N2 = 20, 120


def stream(_=None):
    """GB/s of a = b + c on 2^25 doubles, the best of 5."""
    n = 1 << 25
    b, c = np.random.rand(n), np.random.rand(n)
    a = np.empty(n)
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        np.add(b, c, out=a)
        best = min(best, time.perf_counter() - t0)
    return 24 * n / best / 1e9


def bandwidth(p):
    if p == 1:
        return stream()
    with multiprocessing.Pool(p) as pool:
        return sum(pool.map(stream, range(p)))


def step_time(solver, n, nr, sub):
    args = ["-options_file", os.path.join(top, "options", "box2001.opts"), "-grid_n", str(n), "-ts_max_time", "3600",
            "-output_fields", "0", "-output_interval", "0", "-momentum_solver", solver, "-momentum_evp_subcycles", str(sub),
            "-ice_init_fit", "false", "-icepic_quiet"]
    r = icepicrun.launch(icepic, nr, args, os.path.join(work, f"{solver}_{n}_{nr}_{sub}"), cwd=top, timeout=1800, keep_summary=False)
    if r.rc != 0 or r.summary is None:
        icepicrun.failed(r)
    return r.summary["wall_time_s"]


bw = {p: bandwidth(p) for p in ranks}
print("bandwidth (GB/s):", {p: round(v, 2) for p, v in bw.items()}, flush=True)
rows = []
for n in sizes:
    for nr in ranks:
        for solver in ("mevp", "aevp"):
            t = {N1: [], N2: []}
            for _ in range(repeats):
                for sub in (N1, N2):
                    t[sub].append(step_time(solver, n, nr, sub))
            m1, m2 = statistics.median(t[N1]), statistics.median(t[N2])
            per = (m2 - m1) / (N2 - N1) / (n * n) * 1e6
            floor = FLOOR_BYTES / (bw[nr] * 1e9) * 1e6
            row = dict(n=n, ranks=nr, solver=solver, step_120_s=m2, us_per_cell_subcycle=per, floor_us=floor, over_floor=per / floor)
            rows.append(row)
            print(row, flush=True)

L = [f"Machine: the development machine; {time.strftime('%Y-%m-%d')}; medians of {repeats} alternated runs; streaming "
     f"bandwidth {', '.join(f'{v:.1f} GB/s on {p} process(es)' for p, v in bw.items())}; the floor is {FLOOR_BYTES} bytes a "
     "cell and subcycle over it.", "",
     "| cells | ranks | solver | step at 120 subcycles (s) | us per cell and subcycle | floor (us) | times the floor |",
     "|---|---|---|---|---|---|---|"]
for r in rows:
    L.append(f"| {r['n']}^2 | {r['ranks']} | {r['solver']} | {r['step_120_s']:.3f} | {r['us_per_cell_subcycle']:.4f} | "
             f"{r['floor_us']:.4f} | {r['over_floor']:.1f} |")
L.append("")
for solver in ("mevp", "aevp"):
    for nr in ranks:
        rs = [r for r in rows if r["solver"] == solver and r["ranks"] == nr]
        g = [f"{b['step_120_s'] / a['step_120_s']:.2f}" for a, b in zip(rs, rs[1:])]
        L.append(f"- {solver}, {nr} rank(s): the step at 120 subcycles grows {', '.join(g)} times per 4 times the cells.")
    if len(ranks) > 1:
        sp = [f"{r1['n']}^2 {r1['step_120_s'] / r2['step_120_s']:.2f}" for r1 in rows for r2 in rows
              if r1["solver"] == solver == r2["solver"] and r1["n"] == r2["n"] and r1["ranks"] == 1 and r2["ranks"] == 2]
        L.append(f"- {solver}: 2 ranks against 1, the step's speed-up: {', '.join(sp)}.")
text = "\n".join(L) + "\n"
print(text)
if out_md:
    with open(out_md, "w") as f:
        f.write(text)
