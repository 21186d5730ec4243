#!/usr/bin/env python3
"""How the cost of a step grows with the grid: box2001 (options/box2001.opts at -grid_n 80 to 1280) and the basin
(options/basin.opts at 128^2 to 1024^2), on 1 and 2 ranks, into docs/scaling.md and docs/scaling.png.

usage: /usr/bin/python3 tools/scaling.py [--icepic BUILD/icepic] [--quick] [--out DIR] [--limit SECONDS] [--from-log LOG] [--scenes box2001,basin,basin-mg]
--quick runs the two smallest sizes of each scene for a few steps (a minute), into a temporary folder unless --out
says where. Each run's figures are its JSON summary's and its -memory_view's: Newton iterations a step and the most
in one step, linear iterations a Newton iteration, wall time a step (the run loop, set-up excluded), the largest
resident size of a rank and the most PetscMalloc()ed on a rank. A run that passes --limit seconds is stopped and
reported as such. --from-log LOG writes the report again from the rows a run printed; with --scenes it measures those
scenes again and keeps LOG's rows of the others. Scenes: box2001 and basin (each with its own options at every size),
and basin-mg (the basin with -pc_type mg: geometric multigrid on the staggered grid)."""
import math
import os
import re
import subprocess
import sys
import tempfile

import icepicrun
from icepicrun import arg

top = icepicrun.TOP
quick = "--quick" in sys.argv
icepic = os.path.abspath(arg("--icepic", os.path.join(top, "build", "icepic")))
out = arg("--out", tempfile.mkdtemp(prefix="scaling-") if quick else os.path.join(top, "docs"))
limit = float(arg("--limit", "900"))
ranks = [1] if quick else [1, 2]
work = tempfile.mkdtemp(prefix="scaling-runs-")
os.makedirs(out, exist_ok=True)

# (cells a side, steps): fewer steps where a step costs more
BOX = [(80, 3), (160, 2)] if quick else [(80, 24), (160, 12), (320, 6), (640, 3), (1280, 1)]
BASIN = [(128, 3), (256, 2)] if quick else [(128, 10), (256, 10), (512, 5), (1024, 3)]


def memory(text):
    """The largest resident size and PetscMalloc maximum of a rank, from -memory_view (bytes)."""
    rss = re.search(r"Maximum \(over computational time\) process memory:\s+total \S+ max (\S+)", text)
    mal = re.search(r"Maximum \(over computational time\) space PetscMalloc\(\)ed:\s+total \S+ max (\S+)", text)
    return (float(rss.group(1)) if rss else math.nan), (float(mal.group(1)) if mal else math.nan)


def measure(scene, n, steps, nranks):
    if scene == "box2001":
        dt = 3600
        args = ["-options_file", os.path.join(top, "options", "box2001.opts"), "-grid_n", str(n)]  # the default solver
    else:
        # 30 s, not the scene's 60 s: at 1024^2 (15.6 m cells) 60 s carries the ice 1.09 cells a step, which the
        # Courant check refuses; one step at every size keeps the rows comparable
        dt = 30
        args = ["-options_file", os.path.join(top, "options", "basin.opts"), "-grid_nx", str(n), "-grid_ny", str(n),
                "-ts_dt", str(dt)]
        if scene == "basin-mg":
            args += ["-pc_type", "mg"]
    args += ["-ts_max_time", str(dt * steps), "-output_fields", "0", "-icepic_quiet", "-memory_view", "-malloc"]
    row = {"scene": scene, "n": n, "cells": n * n, "unknowns": 2 * (n + 1) * (n + 1), "ranks": nranks}
    try:
        r = icepicrun.launch(icepic, nranks, args, os.path.join(work, f"{scene}_{n}_{nranks}"), cwd=top, timeout=limit,
                             keep_summary=False)
    except subprocess.TimeoutExpired:
        row["status"] = f"stopped after {limit:.0f} s"
        return row
    s = r.summary
    if r.rc != 0 or s is None:
        row["status"] = f"failed (exit {r.rc})"
        return row
    k, newton = max(s["steps"], 1), max(s["snes_iterations"], 1)
    row.update(status=s["status"], steps=s["steps"], newton=s["snes_iterations"] / k, newton_max=s["snes_iterations_step_max"],
               linear=s["ksp_iterations"] / newton, time=s["wall_time_s"] / k, failures=s["snes_failures"])
    row["rss"], row["malloc"] = memory(r.out)
    return row


SCENES = ("box2001", "basin", "basin-mg")
rows = []
again = SCENES
if arg("--from-log", None):
    import ast
    with open(arg("--from-log", None)) as f:
        rows = [ast.literal_eval(line) for line in f if line.startswith("{")]
    ranks = sorted({r["ranks"] for r in rows})
    again = ()
if arg("--scenes", None):
    again = arg("--scenes", None).split(",")
    bad = [a for a in again if a not in SCENES]
    if bad:
        sys.exit(f"--scenes: unknown scene(s) {bad}, not among {SCENES}")
    rows = [r for r in rows if r["scene"] not in again]
    for r in rows:
        print(r, flush=True)
for scene, sizes in (("box2001", BOX), ("basin", BASIN), ("basin-mg", BASIN)):
    if scene in again:
        for n, steps in sizes:
            for nr in ranks:
                row = measure(scene, n, steps, nr)
                rows.append(row)
                print(row, flush=True)


def fmt(v, f):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, f)


def growth(scene, key, nr):
    """Each column's factor per 4 times the cells, between consecutive sizes."""
    rs = [r for r in rows if r["scene"] == scene and r["ranks"] == nr and "time" in r]
    return [(a["n"], b["n"], b[key] / a[key]) for a, b in zip(rs, rs[1:]) if a[key] and b["cells"] == 4 * a["cells"]]


lines = ["# The solver at scale", "",
         "Made by `tools/scaling.py` on the development machine (2 cores, PETSc 3.18.5, one run a row, other work not",
         "running). Each scene runs its own options at each size, box2001 with the default solver and the basin at dt =",
         "30 s (60 s carries the ice more than a cell a step at 1024²); basin-mg is the basin with `-pc_type mg` (geometric",
         "multigrid on the staggered grid, docs/momentum.md). Time a step is the run loop's (set-up excluded), memory the",
         "largest of a rank: its resident size and what PETSc's malloc holds at most (-memory_view). The designs tried",
         "on box2001 beside the default, a row each, are in docs/solver-designs.md.", ""]
for scene in SCENES:
    if not any(r["scene"] == scene for r in rows):
        continue
    lines += [f"## {scene}", "", "| cells | unknowns | ranks | steps | Newton its a step (most) | linear its a Newton it | s a step | "
              "max resident MB | PetscMalloc max MB | status |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["scene"] != scene:
            continue
        lines.append(f"| {r['n']}² | {r['unknowns']:,} | {r['ranks']} | {r.get('steps', '-')} | "
                     f"{fmt(r.get('newton'), '.1f')} ({r.get('newton_max', '-')}) | {fmt(r.get('linear'), '.1f')} | "
                     f"{fmt(r.get('time'), '.3f')} | {fmt(r.get('rss', math.nan) / 1e6, '.0f')} | "
                     f"{fmt(r.get('malloc', math.nan) / 1e6, '.0f')} | {r['status']} |")
    lines += ["", "Growth per 4 times the cells (1 rank):", ""]
    for key, name in (("newton", "Newton its a step"), ("linear", "linear its a Newton it"), ("time", "time a step"),
                      ("rss", "max resident size"), ("malloc", "PetscMalloc max")):
        g = growth(scene, key, 1)
        lines.append(f"- {name}: " + (", ".join(f"{a}² to {b}²: {f:.2f}" for a, b, f in g) if g else "-"))
    done = [r for r in rows if r["scene"] == scene and r["ranks"] == 1 and "time" in r]
    if len(done) > 1:  # the targets of the solver at scale, checked on what completed
        lin = done[-1]["linear"] / done[0]["linear"]
        worst = max(g for _, _, g in growth(scene, "time", 1)) if growth(scene, "time", 1) else math.nan
        lines += ["", "Against the targets (1 rank, the sizes that completed):", "",
                  f"- linear iterations a Newton iteration grow {lin:.2f} times from {done[0]['n']}² to {done[-1]['n']}² "
                  f"(target: at most 1.5): {'met' if lin <= 1.5 else 'not met'}",
                  f"- Newton iterations a step at most {max(r['newton'] for r in done):.1f} on average at any size (target: at "
                  f"most 10): {'met' if max(r['newton'] for r in done) <= 10 else 'not met'}",
                  f"- time a step grows at most {worst:.2f} times per 4 times the cells (target: at most 5): "
                  f"{'met' if worst <= 5 else 'not met'}"]
    lines.append("")

# On paper: what a step exchanges at many ranks, from the layout (the counts the code makes, not measured)
lines += ["## 64 to 1024 ranks, on paper", "",
          "For a 1024² grid split into near-square patches, per rank and per Newton iteration: the residual's ghost",
          "exchange of the velocity (2 doubles a node, a halo as deep as the grid's stencil width, 3 nodes with the default",
          "kernel's reach of 3 h0, corners included); the matrix-vector products of the Krylov solve exchange a halo 2 nodes",
          "deep (the stencil's reach); each Krylov iteration adds one global",
          "reduction per orthogonalisation (GMRES: k + 1 at its k-th iteration), and each Newton iteration about four",
          "more (norms and the line search). Particles cross a patch edge at |V| dt / dx of the edge cells a step.", "",
          "| ranks | patch (cells) | velocity halo per exchange (kB) | Krylov halo (kB) | particles leaving a step (at 0.3 m/s, dt 60 s, 16 m cells, 4 a cell) |",
          "|---|---|---|---|---|"]
n, dx, speed, dt, ppc = 1024, 16.0, 0.3, 60.0, 4
for p in (64, 256, 1024):
    side = n / math.sqrt(p)
    halo2 = (4 * side * 3 + 4 * 9) * 2 * 8 / 1e3  # 4 sides, 3 deep, corners, 2 doubles a node
    halo1 = (4 * side * 2 + 4 * 4) * 2 * 8 / 1e3
    leave = 4 * side * ppc * speed * dt / dx
    lines.append(f"| {p} | {side:.0f} x {side:.0f} | {halo2:.1f} | {halo1:.1f} | {leave:.0f} |")
lines.append("")

if not quick:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for scene, mk in (("box2001", "o-"), ("basin", "s-"), ("basin-mg", "^-")):
        rs = [r for r in rows if r["scene"] == scene and r["ranks"] == 1 and "time" in r]
        ax[0].loglog([r["cells"] for r in rs], [r["time"] for r in rs], mk, label=scene)
        ax[1].semilogx([r["cells"] for r in rs], [r["linear"] for r in rs], mk, label=f"{scene}: linear its a Newton it")
        ax[1].semilogx([r["cells"] for r in rs], [r["newton"] for r in rs], mk, alpha=0.4, label=f"{scene}: Newton its a step")
    c = [r["cells"] for r in rows if r["ranks"] == 1 and "time" in r]
    if c:
        ax[0].loglog([min(c), max(c)], [rows[0].get("time", 1), rows[0].get("time", 1) * max(c) / min(c)], "k:", label="linear in cells")
    ax[0].set_xlabel("cells")
    ax[0].set_ylabel("s a step (1 rank)")
    ax[1].set_xlabel("cells")
    ax[1].set_ylabel("iterations")
    for a in ax:
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "scaling.png"), dpi=120)
    lines += ["![time a step and iterations against cells](scaling.png)", ""]

with open(os.path.join(out, "scaling.md"), "w") as f:
    f.write("\n".join(lines))
print("wrote", os.path.join(out, "scaling.md"))
bad = [r for r in rows if quick and r["status"] != "completed"]
if bad:
    sys.exit(f"{len(bad)} run(s) did not complete: {bad}")
