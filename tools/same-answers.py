#!/usr/bin/env python3
"""Two builds give the same answers: every scene's final HDF5 file and JSON summary bitwise, and the same -help.

usage: same-answers.py --before OLD/icepic [--after build/icepic] [--ranks 1,2] [--work /tmp/same-answers]

Run before and after a change that must not change a result (a refactor, a move of code between files): each scene
runs with both programs on each rank count; every dataset and attribute of the HDF5 files and every field of the JSON
summaries must match to the bit, apart from the wall-clock figures (fields named wall_*, elapsed or *_seconds_wall).
-help's option lines must be the same. Exit 1 on any difference, naming it."""
import json
import os
import re
import subprocess
import sys

import h5py
import numpy as np

import icepicrun  # noqa: E402

before = icepicrun.arg("--before", None)
after = icepicrun.arg("--after", os.path.join(icepicrun.TOP, "build", "icepic"))
ranks = [int(r) for r in icepicrun.arg("--ranks", "1,2").split(",")]
work = icepicrun.arg("--work", "/tmp/same-answers")
if not before:
    sys.exit("same-answers.py: --before OLD/icepic is required")
O = lambda f: ["-options_file", os.path.join(icepicrun.TOP, "options", f)]  # noqa: E731
SCENES = {
    "ridging-fast": O("ridging.opts") + O("ridging-fast.opts"),
    "ridging-sph": O("ridging.opts") + O("ridging-fast.opts") + ["-kernel_density", "sph"],
    "box2001-2d": O("box2001.opts") + O("solvers/asm-bandilu.opts") + ["-ts_max_time", "172800"],
    "liaodong-12h": O("liaodong.opts") + ["-ts_max_time", "43200"],
    "basin": O("basin.opts"),
    "rotation": O("rotation.opts"),
    # the law's other branches (the tanh cap, the smooth floor, the replacement pressure) under Newton and primal-dual
    "ridging-stiff": O("ridging.opts") + O("ridging-fast.opts") + ["-ice_viscosity_cap", "tanh", "-ice_delta_floor", "smooth",
                                                                 "-ice_replacement_pressure", "-ts_max_time", "14400"],
    "ridging-newton": O("ridging.opts") + O("ridging-fast.opts") + ["-momentum_jacobian", "newton", "-ts_max_time", "14400"],
    # the advection terms, and the paper's split half steps
    "ridging-advection-split": O("ridging.opts") + ["-grid_nx", "25", "-grid_ny", "25", "-kernel_h0", "500", "-ts_dt", "30",
                                                    "-ts_max_time", "3600", "-momentum_advection", "-momentum_scheme", "split"],
}
WALL = re.compile(r"wall|elapsed|seconds_wall|_time_run")


def run(exe, n, name, args, tag):
    pre = os.path.join(work, f"{name}_{n}_{tag}")
    for suf in (".h5", ".json", ".xmf"):
        if os.path.exists(pre + suf):
            os.remove(pre + suf)
    cmd = (["mpiexec", "-n", str(n)] if n > 1 else []) + [exe, *args, "-output_prefix", pre, "-icepic_quiet"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=1800, env=icepicrun.ENV)
    return p.returncode, pre, p.stdout + p.stderr


def h5_items(path):
    items = {}

    def visit(name, obj):
        for k, v in obj.attrs.items():
            items[f"{name}@{k}"] = v
        if isinstance(obj, h5py.Dataset):
            items[name] = obj[()]
    with h5py.File(path, "r") as f:
        for k, v in f.attrs.items():
            items[f"/@{k}"] = v
        f.visititems(visit)
    return items


# The grid fields moved from /fields to the root on 2026-12-24, with netCDF-4 dimension scales and CF attributes: a
# file of either layout is compared by its fields, and the description that only the new one has is left out.
CF_ONLY = re.compile(r"^(x|y|x_face|y_face|lon|lat)$|@(units|long_name|standard_name|axis|calendar|coordinates|CLASS|NAME|"
                     r"REFERENCE_LIST|DIMENSION_LIST|Conventions|title|source)$")


def normalise(items):
    out = {}
    for k, v in items.items():
        if k.startswith("fields/") or k.startswith("fields@"):
            k = k[len("fields"):].lstrip("/")
            k = "/" + k if k.startswith("@") else k
            if k == "time":
                v = np.asarray(v).reshape(-1)
        elif k.startswith("grid/"):
            k = k[len("grid/"):]
        elif k in ("fields", "grid"):
            continue
        if CF_ONLY.search(k) or k == "time@timestepping":
            continue
        out[k] = v
    return out


def same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.kind in "fc":
        return a.tobytes() == b.tobytes()
    return bool(np.all(a == b))


diffs = []
os.makedirs(work, exist_ok=True)
for name, args in SCENES.items():
    for n in ranks:
        r0, p0, out0 = run(before, n, name, args, "before")
        r1, p1, out1 = run(after, n, name, args, "after")
        what = f"{name} on {n} rank{'s' if n > 1 else ''}"
        if r0 != r1:
            diffs.append(f"{what}: exit {r0} before, {r1} after\n{out1[-2000:]}")
            continue
        j0, j1 = json.load(open(p0 + ".json")), json.load(open(p1 + ".json"))
        bad = [k for k in sorted(set(j0) | set(j1)) if not WALL.search(k) and j0.get(k) != j1.get(k)]
        h0, h1 = normalise(h5_items(p0 + ".h5")), normalise(h5_items(p1 + ".h5"))
        badh = [k for k in sorted(set(h0) | set(h1)) if not WALL.search(k) and (k not in h0 or k not in h1 or not same(h0[k], h1[k]))]
        print(f"{what}: exit {r1}, {len(j1)} JSON fields, {len(h1)} HDF5 datasets and attributes: "
              f"{'the same' if not bad and not badh else 'DIFFER'}", flush=True)
        for k in bad:
            diffs.append(f"{what}: JSON {k}: {j0.get(k)!r} before, {j1.get(k)!r} after")
        for k in badh[:20]:
            diffs.append(f"{what}: HDF5 {k} differs")


def help_lines(exe):
    p = subprocess.run([exe, "-help", *O("ridging.opts")], capture_output=True, text=True, timeout=300, env=icepicrun.ENV)
    return sorted(set(m.group(1) for m in re.finditer(r"^\s+(-\w+)", p.stdout + p.stderr, re.M)))


hb, ha = help_lines(before), help_lines(after)
print(f"-help: {len(ha)} options after, {len(hb)} before: {'the same' if ha == hb else 'DIFFER'}")
if ha != hb:
    diffs.append(f"-help: only before {sorted(set(hb) - set(ha))}, only after {sorted(set(ha) - set(hb))}")
for d in diffs:
    print("DIFFERS:", d)
sys.exit(1 if diffs else 0)
