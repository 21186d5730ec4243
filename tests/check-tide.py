#!/usr/bin/env python3
"""The tide model (src/tide.c) against the analytic standing wave of a flat channel.

usage: tests/check-tide.py ICEPIC
A channel 70 km long and 10 m deep, closed at its east end, is forced at its open west end by an
M2 elevation of 0.5 m, without friction or rotation. The forced response is the standing wave
eta(x) = A cos(k (L - x)) / cos(k (L - x0)) cos(omega t), k = omega / sqrt(g H), with x0 the centre of
the forced boundary cell. Without friction the free mode the start excites (the quarter-wave seiche,
period 4 (L - x0) / sqrt(g H)) never decays, so the probe records are fitted with both frequencies.
On 1 and 2 ranks the fitted M2 amplitude at three points must lie within 1 % of the analytic one.
"""
import csv
import math
import os
import sys
import tempfile

import numpy as np

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic = sys.argv[1]
work = tempfile.mkdtemp(prefix="tide-")
L, H, A, x0, M2 = 70000.0, 10.0, 0.5, 500.0, 44714.16
for n in (1, 2):
    prefix = os.path.join(work, f"channel{n}")
    args = ["-grid_nx", "70", "-grid_ny", "7", "-grid_lx", str(L), "-grid_ly", "7000", "-grid_west", "open",
           "-tide_constituents", "M2", "-tide_amplitudes", str(A), "-tide_depth", str(H), "-tide_bottom_drag", "0", "-wind_speed", "0",
           "-ice_init_box", "60000,70000,0,7000", "-ice_init_thickness", "0.01", "-ts_dt", "600", "-ts_max_time", str(6 * M2),
           "-probe_xy", "69500,3500,35500,3500,10500,3500", "-probe_names", "end,middle,near", "-output_fields", "0"]
    icepicrun.run(icepic, n, prefix, args)
    rows = list(csv.DictReader(l for l in open(prefix + "_probes.csv") if not l.startswith("#")))
    w, c = 2 * math.pi / M2, math.sqrt(9.81 * H)
    ws = 2 * math.pi * c / (4 * (L - x0))
    for name in ("end", "middle", "near"):
        pr = [q for q in rows if q["probe"] == name]
        t = np.array([float(q["time_s"]) for q in pr])
        e = np.array([float(q["eta_m"]) for q in pr])
        x = float(pr[0]["x_m"])
        co = np.linalg.lstsq(np.c_[np.cos(w * t), np.sin(w * t), np.cos(ws * t), np.sin(ws * t), np.ones_like(t)], e, rcond=None)[0]
        amp, exact = math.hypot(co[0], co[1]), A * math.cos(w / c * (L - x)) / math.cos(w / c * (L - x0))
        check_that(abs(amp / exact - 1) <= 0.01, f"{n} rank(s), x = {x / 1000:.1f} km: M2 amplitude {amp:.4f} m against the standing wave's "
              f"{exact:.4f} m ({100 * (amp / exact - 1):+.3f} %, within 1 %); free seiche {math.hypot(co[2], co[3]):.3f} m")
icepicrun.finish()
