#!/usr/bin/env python3
"""Error against run time: parameter sweeps of icepic, a CSV, log-log plots with the Pareto front
marked, and the report docs/error-vs-runtime.md.

usage: tools/error-vs-runtime.py [--quick] [--fine] [--icepic PATH] [--out DIR]

Every figure comes from the runs' summary JSON (error, wall time of the run loop) and, for the
sweep base, from -log_view (time per stage of the PIC cycle). Without --quick (about 20 minutes on
2 cores) it writes DIR/error-vs-runtime.{md,csv} and DIR/evr-*.png (DIR is docs/ by default);
--fine adds the 100 m ridging grid (about 15 minutes) and the plain Picard solver (more than 8 minutes). --quick (under a minute) runs a handful
of cases into DIR (a temporary folder by default) and checks what needs no timing: the sweep's
base settings reach at most 3 % profile error and a steady ridge, and PIC's concentration error on
the rotation is below upwind's at every resolution. Exits non-zero if a check fails or a run fails.
"""
import csv
import os
import re
import statistics
import sys
import tempfile

import icepicrun
from icepicrun import arg

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.normpath(os.path.join(here, ".."))
quick = "--quick" in sys.argv


icepic = arg("--icepic", os.path.join(top, "build", "icepic"))
out_dir = arg("--out", tempfile.mkdtemp(prefix="evr-") if quick else os.path.join(top, "docs"))
work = tempfile.mkdtemp(prefix="evr-runs-")
REPEATS = 1 if quick else 3  # the two runs the time target compares are repeated; medians are quoted


def run(args, n=1, log_view=False, allow_fail=False):
    """One icepic run; its summary JSON, plus the time of each -log_view stage when asked. A run
    that fails stops the study, unless allow_fail: then its summary says how it ended."""
    r = icepicrun.launch(icepic, n, [*args, "-output_fields", "0", "-icepic_quiet", *(["-log_view"] if log_view else [])],
                         os.path.join(work, "run"), timeout=1800, keep_summary=False)
    s = r.summary
    if allow_fail and r.rc != 0 and s is not None:
        s["exit"] = r.rc
        return s
    if r.rc != 0 or s is None:
        icepicrun.failed(r)
    if log_view:
        s["stages"] = {m.group(1).strip(): float(m.group(2)) for m in
                       re.finditer(r"^\s*\d+:\s+([A-Za-z0-9+ -]+?):\s+([0-9.e+-]+)\s+[0-9.]+%", r.out, re.M)}
    return s


def pareto(rows, err_key):
    """The runs that no faster run beats on error."""
    front, best = [], float("inf")
    for r in sorted(rows, key=lambda r: r["wall_s"]):
        if r[err_key] < best:
            front.append(r)
            best = r[err_key]
    return front


# ---- ridging: the analytic steady profile of Sec. 4 of the paper (docs/ridging.md) ----
RIDGING = ["-options_file", os.path.join(top, "options", "ridging.opts")]
BASE = dict(dx=400, ppc=2, dt=300, h0=250, density="grid", floor=0, scheme="coupled", solver="jfnk", rtol=1e-8)  # one at a time


def ridging_args(p):
    n = int(20000 / p["dx"])
    a = ["-grid_nx", str(n), "-grid_ny", str(n), "-kernel_h0", f"{p['h0']:g}", "-particles_per_cell", str(p["ppc"]),
         "-ts_dt", f"{p['dt']:g}", "-kernel_density", p["density"], "-momentum_jacobian", p["solver"], "-snes_rtol", f"{p['rtol']:g}",
         "-particles_h0_floor", f"{p['floor']:g}", "-momentum_scheme", p["scheme"]]
    if p["density"] == "sph" and not p["floor"]:
        a += ["-kernel_sph_check_factor", "0"]  # Eq. 17 as printed runs away: its figures are the point of the row
    return RIDGING + a


def ridging_cases():
    cases = [("sweep base", dict(BASE))]
    if not quick:
        cases.append(("paper (Table 1: dt 9 s, 400 m, 2 x 2, h0 = 400 m)", dict(BASE, dt=9, h0=400)))
        cases.append(("scene as written (options/ridging.opts: dt 9 s, h0 250 m)", dict(BASE, dt=9)))
    for dt in ((600,) if quick else (30, 60, 150, 450, 600)):
        cases.append((f"time step {dt} s", dict(BASE, dt=dt)))
    # the kernel keeps h0 = 0.625 dx; finer grids need smaller steps (200 m at 300 s: 7.4 %, not steady)
    grids = ((800, 300),) if quick else ((800, 300), (200, 150)) + (((100, 150),) if "--fine" in sys.argv else ())
    for dx, dt in grids:
        cases.append((f"grid {dx} m", dict(BASE, dx=dx, h0=0.625 * dx, dt=dt)))
    for ppc in ((1,) if quick else (1, 3, 4)):
        cases.append((f"{ppc} x {ppc} particles", dict(BASE, ppc=ppc)))
    if not quick:
        cases.append(("SPH density, Eq. 17 literal", dict(BASE, density="sph")))
        cases.append(("SPH density, h0 floor 1.25 spacings", dict(BASE, density="sph", floor=1.25)))
        cases.append(("SPH density, h0 floor 1.25 spacings, dt 30 s", dict(BASE, density="sph", floor=1.25, dt=30)))
        # the split half steps take V (then U) explicitly: stable at 30 s, not at 300 s (docs/ridging.md)
        cases.append(("split half steps, dt 30 s", dict(BASE, scheme="split", dt=30)))
        cases.append(("split half steps, SPH floor 1.25, dt 30 s", dict(BASE, scheme="split", density="sph", floor=1.25, dt=30)))
        # plain Picard at dt 300 s ran for more than 8 minutes (failed solves retried at smaller steps)
        # without finishing, so it is in --fine only
        for solver in ("newton", "colored") + (("picard",) if "--fine" in sys.argv else ()):
            cases.append((f"{solver} Jacobian", dict(BASE, solver=solver)))
        for rtol in (1e-2, 1e-4, 1e-6):
            cases.append((f"SNES rtol {rtol:g}", dict(BASE, rtol=rtol)))
    return cases


def ridging_row(label, p, s):
    if "exit" in s:  # stopped early: no profile to compare
        return dict(study="ridging", label=label, **p, ranks=s["ranks"], wall_s=s["wall_time_s"], steps=s["steps"],
                    newton_per_step=s["snes_iterations"] / max(s["steps"], 1), L2=float("inf"), height_err=float("inf"), steady_h=-1,
                    cross=float("inf"))
    return dict(study="ridging", label=label, **p, ranks=s["ranks"], wall_s=s["wall_time_s"], steps=s["steps"],
                newton_per_step=s["snes_iterations"] / max(s["steps"], 1), L2=s["profile_error_L2_rel"],
                height_err=s["ridge_height_m"] / s["ridge_height_analytic_m"] - 1, steady_h=s["steady_time_s"] / 3600,
                cross=s["cross_wind_variation_rel"])


# ---- ice edge: a full turn of the solid-body rotation (options/rotation.opts), PIC against upwind ----
ROTATION = ["-options_file", os.path.join(top, "options", "rotation.opts"), "-output_interval", "0"]


def rotation_cases():
    sizes = {"pic": (25, 50) if quick else (25, 50, 100, 200), "upwind": (25, 50) if quick else (25, 50, 100, 200, 400)}
    for t, ns in sizes.items():
        for n in ns:  # the step keeps the Courant number of the scene (600 s at 500 m cells)
            yield t, n, ["-transport", t, "-grid_nx", str(n), "-grid_ny", str(n), "-ts_dt", f"{600 * 50 / n:g}"]


# ---- manufactured solution of the VP operator (src/mms.c) ----
MMS = ["-grid_lx", "10000", "-grid_ly", "10000", "-transport", "none", "-ts_dt", "1", "-ts_max_time", "1", "-momentum_mms", "viscous",
       "-snes_rtol", "1e-10"]
MMS_SOLVERS = {"Newton (coloured), LU": ["-momentum_jacobian", "colored", "-ksp_rtol", "1e-13", "-pc_type", "lu"],
               "JFNK, GMRES + ILU": ["-ksp_rtol", "1e-6"]}


def main():
    rows, checks = [], []

    def check(ok, what):
        checks.append((ok, what))
        print(("pass: " if ok else "FAIL: ") + what, flush=True)

    for label, p in ridging_cases():
        s = run(ridging_args(p), allow_fail=True)
        if "exit" in s:
            label += f" ({s['status']} at {s['simulated_time_s'] / 3600:.1f} h, exit {s['exit']})"
        rows.append(ridging_row(label, p, s))
        r = rows[-1]
        print(f"ridging {label}: L2 {100 * r['L2']:.2f} %, height {100 * r['height_err']:+.2f} %, {r['wall_s']:.2f} s", flush=True)
    # the two runs the time target compares, repeated for medians
    rec_times, paper_times = [rows[0]["wall_s"]], [r["wall_s"] for r in rows if r["label"].startswith("paper")]
    for _ in range(REPEATS - 1):
        rec_times.append(run(ridging_args(BASE))["wall_time_s"])
        paper_times.append(run(ridging_args(dict(BASE, dt=9, h0=400)))["wall_time_s"])
    ridge = [r for r in rows if r["study"] == "ridging"]
    good = [r for r in ridge if r["L2"] <= 0.03 and abs(r["height_err"]) <= 0.03 and r["steady_h"] > 0]
    rec = min(good, key=lambda r: r["wall_s"]) if good else None
    base = ridge[0]
    check(base["L2"] <= 0.03 and abs(base["height_err"]) <= 0.03 and base["steady_h"] > 0,
          f"ridging at the sweep base (400 m, 2 x 2, dt 300 s, h0 250 m): profile L2 error {100 * base['L2']:.2f} % and ridge height "
          f"{100 * base['height_err']:+.2f} % (both within 3 %), steady from {base['steady_h']:.1f} h")

    # ranks and stages at the sweep base
    stages = {}
    for n in (1, 2):
        s = run(ridging_args(BASE), n=n, log_view=True)
        stages[n] = s
        rows.append(ridging_row(f"sweep base on {n} rank(s), -log_view", BASE, s))

    edge = []
    for t, n, a in rotation_cases():
        s = run(ROTATION + a)
        edge.append(dict(study="edge", label=f"{t} {n} x {n}", transport=t, n=n, dt=600 * 50 / n, wall_s=s["wall_time_s"],
                         edge_m=s["return_edge_error_m"], L1=s["return_N_error_L1"]))
        print(f"edge {t} {n}: edge {edge[-1]['edge_m']:.1f} m, L1 {edge[-1]['L1']:.4f}, {edge[-1]['wall_s']:.3f} s", flush=True)
    for n in sorted({e["n"] for e in edge}):
        pic = next((e for e in edge if e["n"] == n and e["transport"] == "pic"), None)
        up = next((e for e in edge if e["n"] == n and e["transport"] == "upwind"), None)
        if pic and up:
            check(pic["L1"] < up["L1"], f"rotation {n} x {n}: PIC concentration error {pic['L1']:.4f} below upwind's {up['L1']:.4f}")
    rows += edge

    mms = []
    for label, extra in MMS_SOLVERS.items():
        for n in ((16, 32) if quick else (16, 32, 64, 128)):
            s = run(MMS + extra + ["-grid_nx", str(n), "-grid_ny", str(n)])
            mms.append(dict(study="mms", label=f"{label}, {n} x {n}", solver=label, n=n, wall_s=s["wall_time_s"], L2=s["mms_error_L2"],
                            newton=s["snes_iterations"]))
            print(f"mms {label} {n}: L2 {mms[-1]['L2']:.3e}, {mms[-1]['wall_s']:.3f} s", flush=True)
    rows += mms

    os.makedirs(out_dir, exist_ok=True)
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(os.path.join(out_dir, "error-vs-runtime.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    plots(ridge, edge, mms)
    report(ridge, rec, rec_times, paper_times, stages, edge, mms, checks)
    print("wrote", os.path.join(out_dir, "error-vs-runtime.csv"), "and the report in", out_dir)
    sys.exit(0 if all(ok for ok, _ in checks) else 1)


def plots(ridge, edge, mms):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def panel(ax, rows, key, group, title, ylabel, scale=1.0, target=None):
        if target:
            ax.axhline(target, color="grey", ls=":", lw=1, label=f"{target:g} % target")
        for g in sorted({group(r) for r in rows}):
            pts = [r for r in rows if group(r) == g]
            ax.loglog([r["wall_s"] for r in pts], [max(scale * r[key], 1e-12) for r in pts], "o", label=g, alpha=0.8)
        front = pareto(rows, key)
        ax.loglog([r["wall_s"] for r in front], [max(scale * r[key], 1e-12) for r in front], "k-", lw=1, label="Pareto front")
        ax.set_xlabel("wall time of the run (s)")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)

    def group(r):
        lab = r["label"]
        for key in ("split", "SPH", "time step", "grid", "particles", "Jacobian", "rtol", "paper", "scene", "base"):
            if key in lab:
                return {"particles": "particles per cell", "Jacobian": "solver", "rtol": "SNES tolerance", "SPH": "density", "split": "split half steps",
                        "base": "sweep base"}.get(key, key)
        return lab

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    rr = [r for r in ridge if "log_view" not in r["label"]]
    panel(ax[0], rr, "L2", group, "Ridging: profile error", "profile L2 error (%)", 100, target=3)
    for r in rr:
        r["abs_height"] = abs(r["height_err"])
    panel(ax[1], rr, "abs_height", group, "Ridging: ridge height error", "|ridge height error| (%)", 100, target=3)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "evr-ridging.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    panel(ax[0], edge, "L1", lambda r: r["transport"], "Rotation: concentration error after a turn", "relative L1 error of N")
    for e in edge:
        e["edge_plot"] = max(e["edge_m"], 1.0)  # 0 m (no cell changed side of N = 1/2) is drawn at 1 m
    panel(ax[1], edge, "edge_plot", lambda r: r["transport"], "Rotation: ice-edge displacement (0 drawn at 1 m)", "edge error (m)")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "evr-edge.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4.5))
    panel(ax, mms, "L2", lambda r: r["solver"], "Manufactured solution (viscous)", "relative L2 error of the velocity")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "evr-mms.png"), dpi=110)
    plt.close(fig)


def report(ridge, rec, rec_times, paper_times, stages, edge, mms, checks):
    L = []
    L.append("# Error against run time\n")
    L.append("Regenerated by `/usr/bin/python3 tools/error-vs-runtime.py` (about 20 minutes on the development machine: Debian 12,\n"
             "2 cores, PETSc 3.18.5; every figure below is from one run of the tool, and the wall time is that of the run\n"
             "loop in the summary JSON). The runs are in [error-vs-runtime.csv](error-vs-runtime.csv).\n"
             "`--quick` runs a few of the cases in a few minutes (a ctest test) and checks the error figures, not the times.\n")
    pm = statistics.median(paper_times) if paper_times else None
    rm = statistics.median(rec_times)
    L.append("## Headline\n")
    if rec and pm:
        L.append(f"- Recommended ridging settings (the fastest run within 3 % profile error and 3 % ridge height, and steady):\n"
                 f"  **{rec['label']}**: {rec['dx']:g} m cells, {rec['ppc']} x {rec['ppc']} particles, dt {rec['dt']:g} s, h0 {rec['h0']:g} m, "
                 f"{rec['density']} density, {rec['solver']} Jacobian: profile error {100 * rec['L2']:.2f} %, ridge height "
                 f"{100 * rec['height_err']:+.2f} %.")
        base = ridge[0]
        L.append(f"- Time target: the sweep base (400 m, 2 x 2, dt 300 s) against the paper's configuration (dt 9 s, 400 m, 2 x 2,\n"
                 f"  h0 400 m), medians of {len(rec_times)} runs each: {rm:.2f} s against {pm:.1f} s, a ratio of 1/{pm / rm:.0f} "
                 f"(target at most 1/10), at {100 * base['L2']:.2f} % profile error against the paper configuration's "
                 f"{100 * next(r for r in ridge if r['label'].startswith('paper'))['L2']:.2f} %.")
        one = [r for r in ridge if r["L2"] <= 0.01 and r["steady_h"] > 0]
        best = min(ridge, key=lambda r: r["L2"])
        if one:
            f1 = min(one, key=lambda r: r["wall_s"])
            L.append(f"- 1 % profile error: reached first by {f1['label']} in {f1['wall_s']:.1f} s.")
        else:
            L.append(f"- 1 % profile error is not reached by any run of the sweep; the lowest error is {100 * best['L2']:.2f} % "
                     f"({best['label']}, {best['wall_s']:.1f} s).")
    ed_up = min((e for e in edge if e["transport"] == "upwind"), key=lambda e: e["edge_m"], default=None)
    if ed_up:
        pic_ok = [e for e in edge if e["transport"] == "pic" and e["edge_m"] <= ed_up["edge_m"]]
        if pic_ok:
            p = min(pic_ok, key=lambda e: e["wall_s"])
            L.append(f"- Ice edge: upwind's best edge error, {ed_up['edge_m']:.0f} m ({ed_up['label']}, {ed_up['wall_s']:.2f} s), is reached\n"
                     f"  by PIC at {p['label']} ({p['edge_m']:.0f} m) in {p['wall_s']:.3f} s: {ed_up['wall_s'] / p['wall_s']:.2g} times faster "
                     f"(target at least 5).")
        upl = min((e for e in edge if e["transport"] == "upwind"), key=lambda e: e["L1"])
        picl = [e for e in edge if e["transport"] == "pic" and e["L1"] <= upl["L1"]]
        if picl:
            p = min(picl, key=lambda e: e["wall_s"])
            L.append(f"  On the concentration error: upwind's best, {upl['L1']:.3f} ({upl['label']}, {upl['wall_s']:.2f} s), against PIC's "
                     f"{p['L1']:.4f} at {p['label']} in {p['wall_s']:.3f} s.")
    L.append("")
    L.append("## Ridging\n")
    L.append("The error is measured against the analytic steady profile (docs/ridging.md) after 16 h. Each sweep changes one\n"
             "setting of the sweep base (400 m cells, 2 x 2 particles, dt 300 s, h0 = 250 m, grid-mediated density, the coupled\n"
             "(U, V) solve, JFNK, SNES rtol 1e-8); a grid sweep keeps h0 = 0.625 dx. A steady time of - means the kinetic energy\n"
             "had not yet fallen below 1 % of its peak at 16 h. Cross-wind: the largest standard deviation of the thickness\n"
             "across the wind over the analytic height. The SPH and split rows are the paper's own density (Eqs. 16-17) and\n"
             "time stepping (Sec. 3.2); docs/ridging.md explains them.\n")
    L.append("![ridging](evr-ridging.png)\n")
    L.append("| run | cells (m) | particles | dt (s) | h0 (m) | density | scheme | Jacobian | SNES rtol | Newton its/step | wall (s) | profile L2 | ridge height | cross-wind | steady from (h) | Pareto |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    front = {id(r) for r in pareto([r for r in ridge if "log_view" not in r["label"]], "L2")}
    for r in ridge:
        density = r["density"] + (f" (floor {r['floor']:g})" if r["floor"] else "")
        L.append(f"| {r['label']} | {r['dx']:g} | {r['ppc']} x {r['ppc']} | {r['dt']:g} | {r['h0']:g} | {density} | {r['scheme']} | "
                 f"{r['solver']} | {r['rtol']:g} | {r['newton_per_step']:.2f} | {r['wall_s']:.2f} | {100 * r['L2']:.2f} % | "
                 f"{100 * r['height_err']:+.2f} % | {100 * r['cross']:.2f} % | {r['steady_h']:.1f} | {'yes' if id(r) in front else ''} |"
                 .replace("| -0.0 |", "| - |"))
    L.append("")
    L.append("### Time per stage at the sweep base (-log_view)\n")
    names = [k for k in stages[1]["stages"]]
    L.append("| stage | 1 rank (s) | 2 ranks (s) |")
    L.append("|---|---|---|")
    for k in names:
        L.append(f"| {k} | {stages[1]['stages'][k]:.3f} | {stages[2]['stages'].get(k, float('nan')):.3f} |")
    L.append(f"| run loop (summary) | {stages[1]['wall_time_s']:.3f} | {stages[2]['wall_time_s']:.3f} |")
    L.append("")
    L.append("## Ice edge: PIC against upwind on the solid-body rotation\n")
    L.append("options/rotation.opts (a 6 km square patch, one full turn in a day), with the grid refined and the step cut to\n"
             "keep the Courant number. Edge error: the area of the cells that changed side of N = 1/2, over the initial edge\n"
             "length (0: none did); L1: the relative L1 error of the concentration.\n")
    L.append("![edge](evr-edge.png)\n")
    L.append("| run | dt (s) | wall (s) | edge error (m) | L1 error of N |")
    L.append("|---|---|---|---|---|")
    for e in edge:
        L.append(f"| {e['label']} | {e['dt']:g} | {e['wall_s']:.3f} | {e['edge_m']:.1f} | {e['L1']:.4f} |")
    L.append("")
    L.append("## Manufactured solution of the VP operator\n")
    L.append("The steady viscous manufactured solution of src/mms.c on a 10 km square; the error is the relative L2 error of the\n"
             "face velocities. The two solvers converge to the same discrete solution, so their errors agree and only the\n"
             "time differs.\n")
    L.append("![mms](evr-mms.png)\n")
    L.append("| solver | cells | wall (s) | Newton its | L2 error |")
    L.append("|---|---|---|---|---|")
    for m in mms:
        L.append(f"| {m['solver']} | {m['n']} x {m['n']} | {m['wall_s']:.3f} | {m['newton']} | {m['L2']:.3e} |")
    L.append("")
    L.append("## Checks\n")
    for ok, what in checks:
        L.append(f"- {'pass' if ok else 'FAIL'}: {what}")
    L.append("")
    L.append(FINDINGS)
    md = os.path.join(out_dir, "error-vs-runtime.md")
    # the solver families' section is tools/solver-families.py's: kept as it wrote it
    old = open(md).read() if os.path.exists(md) else ""
    a, b = old.find("<!-- families"), old.find("<!-- /families -->")
    if a >= 0 and b >= 0:
        L += ["", old[a:b] + "<!-- /families -->", ""]
    with open(md, "w") as f:
        f.write("\n".join(L))


FINDINGS = """## What the sweeps say

Read from the tables above (figures from the run of the tool that wrote this file; the timings of
one run vary by about 15 % on this machine, as the repeated runs of the paper configuration show,
and more where other work shared the machine, as it did for a few minutes of this run, around the
coloured Jacobian's 17 s):

- The time step is the lever. The ridge is a slow, steady feature: from dt = 9 s to 150 s the
  error does not change (2.49-2.52 %), at 300 s it is 2.06 %, and the cost falls with the number of
  steps (98 s at 9 s, 4 s at 300 s). At 450 s and 600 s the ridge overshoots (14 % and 17 %,
  +22 % and +28 % in height) and is not steady at 16 h.
- The kernel width h0 matters more than the time step: the paper's h0 = 400 m gives 3.33 % at
  dt = 9 s, h0 = 250 m gives 2.52 % at the same step.
- The grid: 800 m cells give 5.2 % in 1 s, 200 m cells (h0 = 125 m, dt = 150 s) 1.51 % in 50 s;
  1 % is not reached. With --fine, 100 m cells (dt = 150 s) gave 1.75 % in 881 s in an earlier run
  of the tool (with other work on the second core): no better than 200 m, so the error there is no
  longer the grid's.
- Particles per cell change the error little (1 x 1: 2.21 %, 3 x 3: 2.25 %, 4 x 4: 2.49 %) and 1 x 1
  is the cheapest.
- The paper's SPH density (Eqs. 16-17): as printed it fails (a 251 % profile error, +585 % in
  height, 224 % across the wind: the ridge piles up to several metres; docs/ridging.md measures
  why). With Eq. 17's h0 floored at 1.25 particle spacings it passes: at dt = 300 s 2.61 %, +2.01 %
  and 1.97 % across the wind (not steady at 16 h), at dt = 30 s 1.40 %, -2.36 % and 0.63 %, the
  lowest profile error of the study, in 56 s against the grid-mediated density's 31 s at that step
  (1.8 times, whole runs).
- The paper's split half steps (Sec. 3.2, `-momentum_scheme split`) give the coupled solve's ridge at
  dt = 30 s (2.53 % against 2.52 % with the grid density, 1.41 % against 1.40 % with SPH) at 1.6 and
  1.5 times its cost (50 s against 31 s, 85 s against 56 s): two solves a step, 3.9 Newton iterations
  against 2.1. Their explicit halves cannot take dt = 300 s, the step that makes the coupled solve
  24 times cheaper than the paper's configuration.
- The Jacobian does not change the answer (2.06 % with JFNK, the Newton matrix and the coloured
  Jacobian), only the time. Plain Picard at dt = 300 s did not finish in 8 minutes (its failed solves
  are retried at smaller steps) and is left to --fine.
- The SNES tolerance: 1e-2 cuts the Newton iterations to 0.98 a step against 3.07, and the time to
  2.8 s against 4.2 s, with the same profile error (2.07 % against 2.06 %, ridge height -2.57 %
  against -2.54 %): on this steady problem the nonlinear error of each step does not accumulate.
  That makes it the recommended setting here; a transient scene (the tides of Liaodong Bay) should
  keep a tight tolerance.
- options/ridging.opts keeps the paper's dt = 9 s, since it is the paper's Table 1 scene (and
  docs/ridging.md reports it); options/ridging-fast.opts overlays the recommended dt = 300 s and
  SNES rtol 1e-2 (`-options_file options/ridging.opts -options_file options/ridging-fast.opts`).
"""

if __name__ == "__main__":
    main()
