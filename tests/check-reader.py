#!/usr/bin/env python3
"""tools/icepic_read.py against the file it reads: a basin run killed at no point, then the same file with a ragged
last step (records beyond the root's steps, as a killed run leaves them), which the reader must leave out.

usage: check-reader.py ICEPIC WORKDIR
"""
import os
import shutil
import sys

import h5py
import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
import icepic_read  # noqa: E402
import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
prefix = os.path.join(work, "basin")
s, _ = icepicrun.run(icepic, 2, prefix, ["-options_file", os.path.join(here, "..", "options", "basin.opts"), "-ts_max_time",
                                         "1800", "-output_interval", "600"])
run = icepic_read.open_run(prefix)
check_that(run.steps == 4 and run.status == "completed" and run.complete, f"{run.steps} whole steps, status {run.status}")
check_that(np.allclose(run.times, [0, 600, 1200, 1800]), f"the records' times {list(run.times)} s")
h = run.field("h")
with h5py.File(prefix + ".h5", "r") as f:
    check_that(np.array_equal(h, f["/h"][:]) and h.shape == (4, run.ny, run.nx), f"h as stored, shape {h.shape}")
    check_that(np.array_equal(run.field("U", -1), f["/U"][-1]), "the last step's U as stored")
x, y = run.coords("U")
check_that(len(x) == run.nx + 1 and x[0] == 0 and x[-1] == run.lx and np.isclose(y[0], run.dy / 2),
           "U's points: x-faces from 0 to lx, rows at the cell centres")
x, y = run.coords("h")
check_that(len(x) == run.nx and np.isclose(x[0], run.dx / 2) and np.isclose(y[-1], run.ly - run.dy / 2), "cell centres")
p = run.particles(-1)
check_that(p["position"].shape == (s["particles"], 2) and p["time"] == 1800.0,
           f"the last step's {p['position'].shape[0]} particles at t = {p['time']} s")
check_that(abs(p["mass"].sum() - s["mass_final_kg"]) <= 1e-12 * s["mass_final_kg"], "their mass is the summary's")
check_that(run.summary is not None and run.summary["status"] == "completed", "the summary comes with it")
check_that(run.land is None, "the basin has no land, and no mask")

# a ragged last step: one more record of every field than the root's steps says is whole
ragged = os.path.join(work, "ragged")
shutil.copy(prefix + ".h5", ragged + ".h5")
with h5py.File(ragged + ".h5", "r+") as f:
    f.attrs["steps"] = 3
r2 = icepic_read.open_run(ragged)
check_that(r2.steps == 3 and r2.field("h").shape[0] == 3 and len(r2.times) == 3 and len(r2.particle_steps) == 3,
           "records beyond the root's steps are left out (3 whole of 4 written)")
try:
    r2.field("h", 3)
    check_that(False, "step 3 of 3 whole steps is refused")
except IndexError as e:
    check_that("3 whole steps" in str(e), f"step 3 of 3 whole steps is refused: {e}")

# a land rim 2 cells wide: the mask, True on land, row j = 0 in the south
rim = os.path.join(work, "basin_rim")
icepicrun.run(icepic, 1, rim, ["-options_file", os.path.join(here, "..", "options", "basin.opts"), "-ts_max_time", "600",
                               "-grid_land_rim", "2"])
r3 = icepic_read.open_run(rim)
want = np.ones((r3.ny, r3.nx), bool)
want[2:-2, 2:-2] = False
check_that(r3.land is not None and np.array_equal(r3.land, want), "the land rim is the mask, True on land")
icepicrun.finish()
print("all reader checks passed")
