#!/usr/bin/env python3
"""What an output step costs over a long run, and why the XDMF index grows in place.

usage: bench-output.py [--icepic build/icepic] [--outputs 1000,10000] [--work /tmp/icepic-bench-output]

Runs a small basin (8 x 8 cells, 1 rank, no particles in the file) with an output at every step, once for each count
of outputs, and reports the Output stage of -log_view per output: if the index were rewritten at each output, that
cost would grow with the run. It then times the alternative on the index the longest run wrote: the first k records
written whole to a temporary name and renamed (the atomic rewrite), against one record written over the closing tags
(what src/output.c does), each the median of 7 tries.
"""
import os
import re
import statistics
import sys
import time

import icepicrun  # noqa: E402

icepic = icepicrun.arg("--icepic", os.path.join(icepicrun.TOP, "build", "icepic"))
counts = [int(c) for c in icepicrun.arg("--outputs", "1000,10000").split(",")]
work = icepicrun.arg("--work", "/tmp/icepic-bench-output")
os.makedirs(work, exist_ok=True)
DT = 60
CLOSE = "</Grid>\n</Domain>\n</Xdmf>\n"


def output_stage(log):
    """seconds in the Output stage, from -log_view's summary of stages"""
    m = re.search(r"^\s*\d+:\s+Output:\s+(\S+)", log, re.M)
    if not m:
        sys.exit("no Output stage in -log_view")
    return float(m.group(1))


print("| outputs | run wall s | Output stage s | per output ms | index MB |")
print("|---|---|---|---|---|")
for n in counts:
    prefix = os.path.join(work, f"o{n}")
    r = icepicrun.launch(icepic, 1, ["-options_file", os.path.join(icepicrun.TOP, "options", "basin.opts"), "-grid_nx", "8",
                                     "-grid_ny", "8", "-grid_lx", "3200", "-grid_ly", "3200", "-ice_init_box", "0,1600,0,3200",
                                     "-ts_dt", str(DT), "-ts_max_time", str(DT * n), "-output_interval", str(DT),
                                     "-output_particles", "false", "-log_view", "-icepic_quiet"], prefix, timeout=3600)
    if r.rc != 0:
        icepicrun.failed(r)
    out = output_stage(r.out)
    print(f"| {n} | {r.summary['wall_time_s']:.1f} | {out:.2f} | {1e3 * out / (n + 1):.3f} | "
          f"{os.path.getsize(prefix + '.xmf') / 1e6:.1f} |", flush=True)

xmf = open(os.path.join(work, f"o{counts[-1]}.xmf")).read()
head, rest = xmf.split("<Grid Name=\"step", 1)
records = ["<Grid Name=\"step" + r for r in rest[:-len(CLOSE)].split("<Grid Name=\"step")]
records = [r for r in records if r.strip()]
tmp = os.path.join(work, "rewrite.xmf")


def median_time(f, tries=7):
    ts = []
    for _ in range(tries):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def rewrite(k):
    with open(tmp + ".tmp", "w") as f:
        f.write(head)
        f.writelines(records[:k])
        f.write(CLOSE)
    os.replace(tmp + ".tmp", tmp)


def append(k):
    with open(tmp, "r+b") as f:
        f.seek(0, os.SEEK_END)
        f.seek(f.tell() - len(CLOSE))
        f.write((records[k - 1] + CLOSE).encode())


print()
print("| records in the index | atomic rewrite ms | append in place ms |")
print("|---|---|---|")
for k in sorted({1, 10, 100, 1000, len(records)}):
    if k > len(records):
        continue
    tr = median_time(lambda: rewrite(k))
    rewrite(k - 1 if k > 1 else 1)
    ta = median_time(lambda: append(k))
    print(f"| {k} | {1e3 * tr:.3f} | {1e3 * ta:.3f} |", flush=True)
n = len(records)
print(f"\nA run of {n} outputs that rewrote its index at each would write about {n * len(xmf) / 2 / 1e9:.1f} GB in all; "
      f"appended in place it writes {len(xmf) / 1e6:.1f} MB.")
