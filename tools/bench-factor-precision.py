#!/usr/bin/env python3
"""The default solver's block ILU with its factors in single precision (-sub_pc_bandilu_single, the default) against
double, on the scenes and sizes users run: runs alternated, single and double in turn (the order swapped each round), --repeat times each.

usage: bench-factor-precision.py [--icepic build/icepic] [--repeat 3] [--cases box80,box320,...] [--out FILE]

Prints a markdown table: for each case the median wall time of each precision and their ratio, the Newton and GMRES
iterations (the same in every repeat of a precision: the runs are deterministic) and the solver failures."""
import os
import statistics
import sys

import icepicrun  # noqa: E402

icepic = icepicrun.arg("--icepic", os.path.join(icepicrun.TOP, "build", "icepic"))
repeat = int(icepicrun.arg("--repeat", "3"))
work = icepicrun.arg("--work", "/tmp/bench-factor-precision")
out = icepicrun.arg("--out", None)
os.makedirs(work, exist_ok=True)
opts = os.path.join(icepicrun.TOP, "options")
box = ["-options_file", os.path.join(opts, "box2001.opts")]
quiet = ["-output_fields", "0", "-output_interval", "0", "-icepic_quiet"]
# name: (description, ranks, arguments)
CASES = {
    "box80": ("box2001 80^2, 10 days", 1, [*box]),
    "box160": ("box2001 160^2, 1 day", 1, [*box, "-grid_n", "160", "-ts_max_time", "86400"]),
    "box320": ("box2001 320^2, 3 h", 1, [*box, "-grid_n", "320", "-ts_max_time", "10800"]),
    "box320x2": ("box2001 320^2, 3 h, 2 ranks", 2, [*box, "-grid_n", "320", "-ts_max_time", "10800"]),
    "box640": ("box2001 640^2, 2 h", 1, [*box, "-grid_n", "640", "-ts_max_time", "7200"]),
    "basin512": ("basin 512^2, dt 30 s, 3 steps, 2 ranks", 2,
                 ["-options_file", os.path.join(opts, "basin.opts"), "-grid_nx", "512", "-grid_ny", "512", "-ts_dt", "30",
                  "-ts_max_time", "90"]),
    "liaodong": ("Liaodong Bay, 72 h", 1, ["-options_file", os.path.join(opts, "liaodong.opts")]),
    "ridging": ("ridging-fast (50^2, dt 300 s)", 1,
                ["-options_file", os.path.join(opts, "ridging.opts"), "-options_file", os.path.join(opts, "ridging-fast.opts")]),
}
names = icepicrun.arg("--cases", ",".join(CASES)).split(",")
rows = ["| case | ranks | single: s (median) | double: s (median) | single / double | Newton, GMRES, failures: single | "
        "double |", "|---|---|---|---|---|---|---|"]
for name in names:
    what, n, args = CASES[name]
    times, its = {"true": [], "false": []}, {}
    for k in range(repeat):
        # the order swapped each round (ABBA): on the development machine the second run of a pair often ran faster
        for single in (("true", "false") if k % 2 == 0 else ("false", "true")):
            r = icepicrun.launch(icepic, n, [*args, *quiet, "-sub_pc_bandilu_single", single],
                                 os.path.join(work, f"{name}_{single}"), cwd=icepicrun.TOP, timeout=3000)
            s = r.summary or {}
            if r.rc != 0 or s.get("status") != "completed":
                icepicrun.failed(r, f"{name}, single {single}")
            times[single].append(s["wall_time_s"])
            its[single] = (s["snes_iterations"], s["ksp_iterations"], s["snes_failures"])
            print(name, single, f"{s['wall_time_s']:.2f} s", its[single], flush=True)
    ms, md = statistics.median(times["true"]), statistics.median(times["false"])
    rows.append(f"| {what} | {n} | {ms:.2f} | {md:.2f} | {ms / md:.2f} | {', '.join(map(str, its['true']))} | "
                f"{', '.join(map(str, its['false']))} |")
print("\n".join(rows))
if out:
    with open(out, "w") as f:
        f.write("\n".join(rows) + "\n")
