#!/usr/bin/env python3
"""The implicit (Newton) and explicit (mEVP, aEVP) solver families on the same discretisation: how the explicit
iteration converges to the implicit step as its subcycles grow, and error against run time for both families.

usage: /usr/bin/python3 tools/solver-families.py [--icepic BUILD/icepic] [--out docs] [--repeats 3] [--quick]

1. Convergence of one step: the first step from rest of box2001 (80^2, dt 1 h) and of the ridging test (the
   error-vs-runtime sweep base: 400 m cells, dt 300 s), each explicit solver at N = 50 ... 20000 subcycles against
   Newton solved to -snes_rtol 1e-10; the distance in the face velocities (L2 and max, relative to the reference's)
   and the step's VP residual over its drive (the summary's evp_vp_residual_rel_max).
2. Work-precision: box2001 at 80^2 (6 h) and 320^2 (3 h) and the whole ridging run (16 h); Newton (the default
   solver) at -snes_rtol 1e-2 to 1e-8 and mEVP/aEVP at N = 50 to 1000; the error of the final velocity and mean
   thickness (L2 and max, relative) against the same scene solved with Newton to 1e-10, and the run loop's wall time
   (the median of --repeats runs; one run at 320^2). The ridging rows add the profile's error against the paper's
   analytic ridge.
Writes OUT/solver-families.csv, OUT/solver-families-<scene>.png and the section "Solver families" of
OUT/error-vs-runtime.md (between its markers, which tools/error-vs-runtime.py keeps). --quick: two sizes of N and
one tolerance, into a temporary folder. --from-csv CSV writes the report again from a run's CSV, running nothing."""
import csv
import math
import os
import statistics
import tempfile

import numpy as np

import icepic_read
import icepicrun
from icepicrun import arg

top = icepicrun.TOP
quick = "--quick" in __import__("sys").argv
icepic = os.path.abspath(arg("--icepic", os.path.join(top, "build", "icepic")))
out = arg("--out", tempfile.mkdtemp(prefix="families-") if quick else os.path.join(top, "docs"))
repeats = int(arg("--repeats", "1" if quick else "3"))
work = tempfile.mkdtemp(prefix="families-runs-")
os.makedirs(out, exist_ok=True)

O = lambda f: ["-options_file", os.path.join(top, "options", f)]  # noqa: E731
RIDGING = O("ridging.opts") + ["-grid_nx", "50", "-grid_ny", "50", "-kernel_h0", "250", "-particles_per_cell", "2", "-ts_dt", "300",
                               "-momentum_jacobian", "jfnk"]
SCENES = {  # name: (options, end time of the work-precision runs, repeats)
    "box2001 80^2": (O("box2001.opts") + ["-grid_n", "80"], 6 * 3600, repeats),
    "box2001 320^2": (O("box2001.opts") + ["-grid_n", "320"], 3 * 3600, 1),
    "ridging": (RIDGING, None, repeats),
}
FIRST_STEP = {"box2001 80^2": 3600, "ridging": 300}
N_CONV = (50, 200) if quick else (50, 100, 200, 500, 1000, 2000, 5000, 20000)
N_WP = (50, 500) if quick else (50, 120, 500, 1000)
RTOL_WP = (1e-4,) if quick else (1e-2, 1e-4, 1e-6, 1e-8)
REF_RTOL = 1e-10
EXPLICIT = ("mevp", "aevp")


def run(name, args, end=None, allow_fail=False):
    """One run's summary and output; a run that stops early (allow_fail) gives its summary, with "exit", and no output."""
    extra = ["-ts_max_time", str(end)] if end else []
    prefix = os.path.join(work, name.replace(" ", "_").replace("^", ""))
    r = icepicrun.launch(icepic, 1, [*args, *extra, "-output_interval", "0", "-output_particles", "false",
                                     "-icepic_quiet"], prefix, cwd=top, timeout=3600)
    if allow_fail and r.rc != 0 and r.summary is not None:
        return dict(r.summary, exit=r.rc), None
    if r.rc != 0 or r.summary is None:
        icepicrun.failed(r)
    return r.summary, icepic_read.open_run(prefix)


def distances(a, b):
    """Relative L2 and max distances of the final velocity (U and V together) and mean thickness of run a from b;
    infinite for a run that stopped early."""
    if a is None:
        return dict(vel_L2=math.inf, vel_max=math.inf, h_L2=math.inf, h_max=math.inf)
    d = {}
    ua, ub = np.concatenate([a.field(k, -1).ravel() for k in "UV"]), np.concatenate([b.field(k, -1).ravel() for k in "UV"])
    ha, hb = a.field("h", -1).ravel(), b.field("h", -1).ravel()
    for key, x, y in (("vel", ua, ub), ("h", ha, hb)):
        ny = np.linalg.norm(y)
        d[key + "_L2"] = np.linalg.norm(x - y) / ny if ny > 0 else math.nan
        d[key + "_max"] = abs(x - y).max() / abs(y).max() if abs(y).max() > 0 else math.nan
    return d


def solver_args(family, value):
    if family == "newton":
        return ["-snes_rtol", f"{value:g}"]
    return ["-momentum_solver", family, "-momentum_evp_subcycles", str(value)]


def parse(v):
    for t in (int, float):
        try:
            return t(v)
        except ValueError:
            pass
    return v


from_csv = arg("--from-csv", None)
rows = []
if from_csv:
    with open(from_csv) as f:
        rows = [{k: parse(v) for k, v in r.items() if v != ""} for r in csv.DictReader(f)]
    FIRST_STEP = {k: v for k, v in FIRST_STEP.items() if any(r["scene"] == k and r["study"] == "convergence" for r in rows)}
    SCENES = {k: v for k, v in SCENES.items() if any(r["scene"] == k and r["study"] == "work-precision" for r in rows)}
    repeats = max(int(r.get("repeats", 1)) for r in rows)
# ---- 1. convergence of one step ----
for scene, step in ({} if from_csv else FIRST_STEP).items():
    base = SCENES[scene][0]
    _, ref = run(f"conv {scene} ref", base + solver_args("newton", REF_RTOL), step)
    for family in EXPLICIT:
        for n in N_CONV:
            s, r = run(f"conv {scene} {family} {n}", base + solver_args(family, n), step)
            row = dict(study="convergence", scene=scene, family=family, setting=n, wall_s=s["wall_time_s"],
                       vp_res=s["evp_vp_residual_rel_max"], alpha_max=s.get("aevp_alpha_max", math.nan), **distances(r, ref))
            rows.append(row)
            print(row, flush=True)

# ---- 2. work-precision ----
for scene, (base, end, reps) in ({} if from_csv else SCENES).items():
    _, ref = run(f"wp {scene} ref", base + solver_args("newton", REF_RTOL), end)
    cases = [("newton", t) for t in RTOL_WP] + [(f, n) for f in EXPLICIT for n in N_WP]
    walls = {c: [] for c in cases}
    last = {}
    for _ in range(reps):  # alternated: each repeat runs every case once
        for c in cases:
            s, r = run(f"wp {scene} {c[0]} {c[1]}", base + solver_args(*c), end, allow_fail=True)
            walls[c].append(s["wall_time_s"])
            last[c] = (s, r)
    for c in cases:
        s, r = last[c]
        row = dict(study="work-precision", scene=scene, family=c[0], setting=c[1], wall_s=statistics.median(walls[c]),
                   repeats=reps, steps=s["steps"], status=s["status"] if "exit" not in s else
                   f"{s['status']} at {s['simulated_time_s'] / 3600:.1f} h (exit {s['exit']})", **distances(r, ref))
        if "profile_error_L2_rel" in s and r is not None:
            row["profile_L2"] = s["profile_error_L2_rel"]
        if c[0] != "newton":
            row["vp_res"] = s["evp_vp_residual_rel_max"]
        rows.append(row)
        print(row, flush=True)

keys = []
for r in rows:
    keys += [k for k in r if k not in keys]
if not from_csv:
    with open(os.path.join(out, "solver-families.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)


# ---- the report ----
def g(v, f=".2e"):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, f)


def pareto(rs, key):
    front, best = [], math.inf
    for r in sorted(rs, key=lambda r: r["wall_s"]):
        if r[key] < best:
            front.append(r)
            best = r[key]
    return front


def label(r):
    return f"Newton rtol {r['setting']:g}" if r["family"] == "newton" else f"{r['family']} N = {r['setting']}"


import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

L = ["<!-- families: written by tools/solver-families.py; tools/error-vs-runtime.py keeps this block -->",
     "## Solver families: Newton against mEVP and aEVP", "",
     "`tools/solver-families.py` (development machine, 1 rank, "
     f"{__import__('datetime').date.today()}; wall time of the run loop, the median of {repeats} alternated runs, one run "
     "at 320^2). Both families solve the same discretisation (docs/momentum.md, \"mEVP\"); the errors are relative, "
     f"against the same scene solved with Newton to -snes_rtol {REF_RTOL:g}. mEVP has alpha = beta = 300; aEVP sets "
     "alpha = beta in each cell from its stability bound (c = 4, ctilde = 0.5, at least 5).", "",
     "### One step: the explicit iteration against the implicit step", "",
     "| scene | solver | N | velocity L2 | velocity max | VP residual / drive | largest alpha | wall (s) |", "|---|---|---|---|---|---|---|---|"]
for r in rows:
    if r["study"] == "convergence":
        L.append(f"| {r['scene']} | {r['family']} | {r['setting']} | {g(r['vel_L2'])} | {g(r['vel_max'])} | {g(r['vp_res'])} | "
                 f"{g(r['alpha_max'], '.0f')} | {r['wall_s']:.3f} |")
L.append("")
for scene in FIRST_STEP:
    for family in EXPLICIT:
        rs = [r for r in rows if r["study"] == "convergence" and r["scene"] == scene and r["family"] == family]
        within = next((r["setting"] for r in rs if r["vel_max"] <= 0.01), None)
        L.append(f"- {scene}, {family}: the first step's velocity within 1 % (max) of the implicit step's "
                 + (f"from N = {within}" if within else f"at no N up to {rs[-1]['setting']}") + ".")
L += ["", "### Work against precision", ""]
for scene in SCENES:
    rs = [r for r in rows if r["study"] == "work-precision" and r["scene"] == scene]
    prof = any("profile_L2" in r for r in rs)
    L += [f"{scene}" + ("" if any(r["h_L2"] > 0 for r in rs if math.isfinite(r["h_L2"])) else
                         " (no transport: the thickness does not move, so its error is 0 for every solver)") + ":", "", "| solver | wall (s) | velocity L2 | velocity max | thickness L2 | thickness max |"
          + (" profile error (analytic) |" if prof else "") + " how it ended |", "|---|---|---|---|---|---|" + ("---|" if prof else "") + "---|"]
    for r in rs:
        L.append(f"| {label(r)} | {r['wall_s']:.2f} | {g(r['vel_L2'])} | {g(r['vel_max'])} | {g(r['h_L2'])} | {g(r['h_max'])} |"
                 + ((f" {100 * r['profile_L2']:.2f} % |" if "profile_L2" in r else " - |") if prof else "") + f" {r['status']} |")
    front = pareto(rs, "vel_L2")
    L += ["", "Pareto front in the velocity's L2 error (fastest first): " + "; ".join(
        f"{label(r)} ({r['wall_s']:.2f} s, {r['vel_L2']:.1e})" for r in front) + ".", ""]
    moved = any(math.isfinite(r["h_L2"]) and r["h_L2"] > 0 for r in rs)  # box2001 has no transport: h stays put
    fig, ax = plt.subplots(1, 2 if moved else 1, figsize=(10 if moved else 5.5, 4), squeeze=False)
    ax = ax[0]
    for family, mk in (("newton", "o-"), ("mevp", "s-"), ("aevp", "^-")):
        f = [r for r in rs if r["family"] == family and math.isfinite(r["vel_L2"])]
        for a, key in ((ax[0], "vel_L2"), (ax[1], "h_L2")) if moved else ((ax[0], "vel_L2"),):
            a.loglog([r["wall_s"] for r in f], [max(r[key], 1e-17) for r in f], mk, label=family)
            for r in f:
                a.annotate(f"{r['setting']:g}", (r["wall_s"], max(r[key], 1e-17)), fontsize=6)
    ax[0].set_ylabel("velocity error (L2, relative)")
    if moved:
        ax[1].set_ylabel("thickness error (L2, relative)")
    for a in ax:
        a.set_xlabel("wall time of the run loop (s)")
        a.legend(fontsize=7)
    fig.suptitle(scene)
    fig.tight_layout()
    png = "solver-families-" + scene.replace(" ", "-").replace("^", "") + ".png"
    fig.savefig(os.path.join(out, png), dpi=110)
    plt.close(fig)
    L += [f"![{scene}: error against wall time, both families]({png})", ""]
L.append("<!-- /families -->")
block = "\n".join(L) + "\n"

md = os.path.join(out, "error-vs-runtime.md")
text = open(md).read() if os.path.exists(md) else ""
a, b = text.find("<!-- families"), text.find("<!-- /families -->")
text = (text[:a] + block + text[b + len("<!-- /families -->\n"):]) if a >= 0 and b >= 0 else text + "\n" + block
with open(md, "w") as f:
    f.write(text)
print("wrote", md, "" if from_csv else "and " + os.path.join(out, "solver-families.csv"))
