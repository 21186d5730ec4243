#!/usr/bin/env python3
"""Two runs never write the same output prefix at once.

usage: check-prefix-lock.py ICEPIC WORKDIR
A run (the basin, 4 h in 6 s steps, an output every 30 min) holds <prefix>.lock from the start of its writing. While it runs, a second
run with the same -output_prefix, on 1 and then 2 ranks, is refused (exit 65, naming -output_prefix and the process that
holds it) before it removes or writes anything; the first run completes with its own records only and leaves no lock.
A run killed with SIGKILL leaves its lock file but not its lock: the next run with that prefix goes ahead.
"""
import json
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic, work = sys.argv[1:3]
os.makedirs(work, exist_ok=True)
prefix = os.path.join(work, "shared")
for ext in (".h5", ".xmf", ".json", ".lock"):
    if os.path.exists(prefix + ext):
        os.remove(prefix + ext)
scene = ["-options_file", os.path.join(icepicrun.TOP, "options", "basin.opts"), "-output_particles", "1",
         "-ts_dt", "30", "-icepic_progress", "1"]


def start(n, extra=()):
    cmd = icepicrun.MPIEXEC + ["-n", str(n), icepic, *scene, *extra, "-output_prefix", prefix]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=icepicrun.ENV,
                            start_new_session=True)


# 2400 steps of 6 s (about 8 s): on a fast machine 480 steps of 30 s ended before the second runs had been checked
first = start(1, ["-ts_max_time", "14400", "-ts_dt", "6"])
# wait for its second progress line: its files are open and it is writing
seen = 0
for line in first.stdout:
    seen += line.startswith("  step")
    if seen >= 2:
        break
for n in (1, 2):
    r = icepicrun.launch(icepic, n, [*scene, "-icepic_quiet"], prefix, keep_summary=True)
    check_that(r.rc == 65 and "-output_prefix" in r.out and "another run" in r.out,
               f"a second run on {n} rank(s) with the prefix in use: refused with exit {r.rc} naming -output_prefix")
    alive = first.poll() is None
    check_that(alive and r.summary is not None and r.summary["status"] == "running", "the first run's summary was left "
               f"alone ({r.summary and r.summary['status']}; the first run {'still running' if alive else 'had ended'})")
rest = first.communicate()[0]
check_that(first.returncode == 0, f"the first run completed (exit {first.returncode})")
with h5py.File(prefix + ".h5") as f:
    times = f["/time"][:].ravel()
    groups = len(f["particles"].keys())
    st = f.attrs["status"].decode()
check_that(np.array_equal(times, np.arange(0, 14401, 1800)) and groups == 9 and st == "completed",
           f"its HDF5 file holds its own 9 records (times {times.tolist()}), 9 particle groups ({groups}), status {st}")
check_that(not os.path.exists(prefix + ".lock"), "no lock file is left after it")
# a killed run: its lock goes with it
killed = start(2, ["-ts_max_time", "72000"])
for line in killed.stdout:
    if line.startswith("  step"):
        break
time.sleep(0.5)
icepicrun.kill_session(killed, signal.SIGKILL)
left = os.path.exists(prefix + ".lock")
s, _ = icepicrun.run(icepic, 2, prefix, [*scene, "-ts_max_time", "600"])
check_that(s["status"] == "completed", f"after a SIGKILL (lock file left: {left}) the next run with the prefix completes")
icepicrun.finish()
