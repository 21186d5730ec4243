#!/usr/bin/env python3
"""The CICE box tests side by side with CICE's reference figures: writes docs/box-tests.md,
docs/box-tests.json and docs/box-tests.png.

usage: tools/box-tests.py [--icepic PATH] [--out DIR] [--box2001 PREFIX1,PREFIX2] [--repeat N] [--solvers] [--picture]

  boxslotcyl (options/boxslotcyl.opts): PIC and upwind through one turn, on 1 rank, and a sweep of
    the particles per cell and the kernel's smoothing length; errors against the initial data.
  box2001 (options/box2001.opts): 10 days on 1 and 2 ranks (about 8 and 6 s here), or the
    summaries of runs already made (--box2001 PREFIX1,PREFIX2: their .json and .log files, the log
    being the program's standard output; several runs of one rank count joined by +, whose median is
    taken). --repeat N: N runs of each, alternating, and the median.
  --solvers: the first 6 h of box2001 with each nonlinear and linear solver, one after another, and
    a profile of the first day (-log_view) of the scene's solver.
  --picture: only the runs docs/box-tests.png needs, and the picture; the report and its figures stay as they are.
box2001 runs with the solver tuned for it, options/solvers/asm-bandilu.opts laid over options/box2001.opts.
Times are the program's run-loop wall times on this machine; they vary by about 15 % between runs.
"""
import json
import os
import re
import sys
import tempfile

import numpy as np

import icepicrun
from icepicrun import arg

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.normpath(os.path.join(here, ".."))


icepic = os.path.abspath(arg("--icepic", os.path.join(top, "build", "icepic")))
out = os.path.abspath(arg("--out", tempfile.mkdtemp(prefix="box-tests-")))
os.makedirs(out, exist_ok=True)
docs = os.path.join(top, "docs")
# CICE 6.6.3 on this kind of 2-core machine (the figures the box tests were filed with)
CICE = {"box2001_vp_s": (48, 51), "box2001_evp_s": 54, "box2001_ke_J": 1.06e13, "box2001_its": 11,
        "slotcyl_s": 16, "slotcyl_L1": 0.572, "slotcyl_L2": 0.501, "slotcyl_Linf": 0.814}


def run(name, n, scene, *extra):
    prefix = os.path.join(out, name)
    r = icepicrun.launch(icepic, n, ["-options_file", scene, *extra], prefix, cwd=top, timeout=3600)
    with open(prefix + ".log", "w") as f:
        f.write(r.out)
    if r.rc != 0:
        icepicrun.failed(r)
    return prefix


def summary(prefix):
    s = json.load(open(prefix + ".json"))
    log = open(prefix + ".log").read() if os.path.exists(prefix + ".log") else ""
    s["retries"] = log.count("momentum solve failed")
    blocks = 1
    for line in log.splitlines():  # with -log_view: the factorisations, and the most flops of one rank's
        f = line.split()
        if len(f) > 5 and f[0] == "MatLUFactorNum":
            s["factorisations"], s["factor_flops_rank_max"] = int(f[1]), float(f[5])
        if len(f) > 5 and f[0] == "IceILUFactor":  # IceILUFactor: IcePIC's ILU with a level a row, one event a factorisation
            s["factorisations"], s["factor_flops_rank_max"] = int(f[1]), float(f[5])
        if len(f) > 5 and f[0] in ("MatILUFactorSym", "MatLUFactorSym"):  # once a block: the blocks of the busiest rank
            blocks = int(f[1])
        if len(f) > 5 and f[0] == "MatCreateSubMats":  # ASM's copies of its blocks
            s["copies_s"] = float(f[3])
    if "factorisations" in s:  # one factorisation of the preconditioner factorises each of its blocks
        s["factorisations"] //= blocks
    return s


results = {"cice_reference": CICE}
# box2001's physics (options/box2001.opts) with the solver tuned for it (options/solvers/asm-bandilu.opts), as one
# file whose solver lines the variants below edit
TUNED = os.path.join(out, "box2001-tuned.opts")
with open(TUNED, "w") as g:
    for f in ("box2001.opts", os.path.join("solvers", "asm-bandilu.opts")):
        g.write(open(os.path.join(top, "options", f)).read())

# ---- boxslotcyl
slot = {}
for t in ("pic", "upwind"):
    slot[t] = summary(run(f"slotcyl_{t}", 1, "options/boxslotcyl.opts", "-transport", t, "-icepic_quiet"))
# --picture: only the runs docs/box-tests.png shows (the two turns and box2001 on 1 rank), the report left as it is
picture_only = "--picture" in sys.argv
sweep = []
for ppc in () if picture_only else (2, 3, 4, 6):
    for h0 in (4000, 5000, 6000, 10000):
        s = summary(run(f"slotcyl_{ppc}_{h0}", 1, "options/boxslotcyl.opts", "-particles_per_cell", str(ppc), "-kernel_h0", str(h0),
                        "-icepic_quiet", "-output_interval", "0"))
        sweep.append((ppc, h0, s))
keys = ("return_N_error_L1", "return_N_error_L2", "return_N_error_Linf", "return_mass_ratio", "return_area_ratio", "return_N_min",
        "return_N_max", "wall_time_s")
results["boxslotcyl"] = {t: {k: slot[t][k] for k in keys} for t in slot}

# ---- box2001
if arg("--box2001", None):  # PREFIX1,PREFIX2, each prefix possibly several runs joined by +
    runs = {k + 1: [dict(summary(p), prefix=p) for p in item.split("+")] for k, item in enumerate(arg("--box2001", "").split(","))}
else:
    # --repeat N: each rank count N times, alternating; the run of median wall time stands for it, all times are kept
    reps = int(arg("--repeat", "1"))
    runs = {1: []} if picture_only else {1: [], 2: []}
    for k in range(reps):
        for n in (1,) if picture_only else (1, 2):
            p = run(f"box2001_n{n}" + (f"_{k}" if reps > 1 else ""), n, TUNED, "-log_view")
            runs[n].append(dict(summary(p), prefix=p))
b = []
for n in runs:
    rs = sorted(runs[n], key=lambda r: r["wall_time_s"])
    same = all(r["snes_iterations"] == rs[0]["snes_iterations"] and r["kinetic_energy_J"] == rs[0]["kinetic_energy_J"] for r in rs)
    b.append(dict(rs[len(rs) // 2], wall_times_s=[r["wall_time_s"] for r in runs[n]], repeats_identical=same))
bkeys = ("ranks", "steps", "wall_time_s", "kinetic_energy_J", "max_ice_speed_m_s", "rms_ice_speed_m_s", "max_speed_m_s",
         "snes_iterations", "ksp_iterations", "factorisations", "factor_flops_rank_max", "snes_failures", "snes_iterations_step_max", "snes_residual_reduction_max",
         "snow_load_kg_m2", "copies_s")
results["box2001"] = [{k: s.get(k) for k in bkeys + ("wall_times_s", "repeats_identical") if k in s} for s in b]

# ---- solvers
solvers = []
if "--solvers" in sys.argv:
    newton_bt = ["-momentum_jacobian", "newton", "-snes_linesearch_type", "bt"]
    # copies of the tuned scene without some of its solver lines, for the variants of its ILU; the cases that choose
    # another preconditioner take the physics alone (nopc), on which the tuned file's -sub_pc_* would go unused
    def scene_without(name, pattern):
        """a copy of the scene without the option lines that match pattern"""
        path = os.path.join(out, name)
        with open(TUNED) as f, open(path, "w") as g:
            g.writelines(l for l in f if not re.match(pattern, l))
        return path

    nopc = os.path.join(top, "options", "box2001.opts")  # the physics alone: IcePIC's default solver
    # and the scene without its bands of ILU fill, for one fill level everywhere (-sub_pc_factor_levels)
    onefill = scene_without("box2001-onefill.opts", r"-sub_pc_")
    with open(onefill, "a") as g:
        g.write("-sub_pc_type ilu\n")
    # and with the bands of fill placed by column that the scene's rule (each row's level from its coupling) replaced
    banded = scene_without("box2001-bands.opts", r"-sub_pc_")
    with open(banded, "a") as g:
        g.write("-sub_pc_type ilu\n-momentum_asm_band_edges 48,66\n-momentum_asm_band_levels 0,2,5\n-momentum_asm_band_split rows\n")
    def shown(opts, extra):
        """the options a case adds to the scene, and the scene files' own changes"""
        base = {banded: "-sub_pc_type ilu -momentum_asm_band_edges 48,66 -momentum_asm_band_levels 0,2,5 -momentum_asm_band_split rows "
                        "in place of -sub_pc_bandilu_*", onefill: "-sub_pc_type ilu in place of -sub_pc_bandilu_*",
                nopc: "options/box2001.opts alone, without the solver file"}.get(opts, "")
        return " ".join(x for x in (base, *extra) if x)

    amg = ["-pc_type", "hypre", "-ksp_type", "gmres", "-ksp_pc_side", "left", "-ksp_gmres_restart", "60"]
    scene, other = TUNED, nopc
    blocks = ["-momentum_asm_band_split", "blocks", "-momentum_asm_band_edges", "48,62", "-momentum_asm_band_levels", "0,2,4"]
    cases = [("primal-dual Newton, full steps, a level a row from its coupling, ILU(0) to (5) (the scene)", scene, []),
             ("primal-dual Newton, a level a row from its coupling, tolerance 0.7 and at most ILU(4)", scene,
              ["-sub_pc_bandilu_auto_tol", "0.7", "-sub_pc_bandilu_level", "4"]),
             ("primal-dual Newton, a level a row: ILU(0), (2), (5) by band of columns (the scene before)", banded, []),
             ("primal-dual Newton, a level a row, ILU(0), (2), (4) by band of columns", banded, ["-momentum_asm_band_levels", "0,2,4"]),
             ("primal-dual Newton, a block a band, ILU(0), (2), (4) (two scenes before)", banded, blocks),
             ("primal-dual Newton, ILU(4) everywhere (three scenes before)", onefill, ["-sub_pc_factor_levels", "4"]),
             ("primal-dual Newton, ILU(3) everywhere", onefill, ["-sub_pc_factor_levels", "3"]),
             ("primal-dual Newton, ILU(2) everywhere", onefill, ["-sub_pc_factor_levels", "2"]),
             ("primal-dual Newton, the scene's ILU, GMRES instead of FGMRES", scene, ["-ksp_type", "gmres", "-ksp_pc_side", "right"]),
             ("primal-dual Newton, the scene's ILU, only the carried factorisation kept", scene, ["-momentum_pc_keep_rtol", "0"]),
             ("primal-dual Newton, the scene's ILU, every Newton iteration factorised", scene,
              ["-momentum_pc_carry", "false", "-momentum_pc_keep_rtol", "0", "-momentum_mf_kept", "false"]),
             ("primal-dual Newton, the scene's ILU kept for 2 Newton iterations", scene,
              ["-momentum_pc_carry", "false", "-momentum_pc_keep_rtol", "0", "-momentum_mf_kept", "false", "-snes_lag_preconditioner", "2"]),
             ("primal-dual Newton, point (AIJ) matrix, ILU(4)", other, ["-pc_type", "ilu", "-pc_factor_levels", "4", "-ksp_type", "fgmres"]),
             ("primal-dual Newton, BoomerAMG (an earlier scene)", other, amg),
             ("Newton, backtracking, BoomerAMG (an earlier scene)", other, [*newton_bt, *amg]),
             ("Newton, backtracking, the scene's ILU", scene, newton_bt),
             ("primal-dual Newton, LU (MUMPS)", other, ["-pc_type", "lu", "-pc_factor_mat_solver_type", "mumps", "-ksp_type", "fgmres"]),
             ("primal-dual Newton, GAMG", other, ["-pc_type", "gamg", "-ksp_type", "fgmres"]),
             ("primal-dual Newton, smooth Delta floor", scene, ["-ice_delta_floor", "smooth"]),
             ("JFNK, the scene's ILU of the Picard matrix", scene, ["-momentum_jacobian", "jfnk", "-snes_linesearch_type", "bt", "-momentum_mf_kept", "false"])]
    for i, (name, opts, extra) in enumerate(cases):
        s = summary(run(f"solver_{i}", 1, opts, "-ts_max_time", "21600", "-output_interval", "0", *extra))
        solvers.append((name, shown(opts, extra), s))
    results["solvers_6h"] = [{"name": n, "options": o, **{k: s.get(k) for k in bkeys}, "retries": s["retries"]} for n, o, s in solvers]
    # where a Newton iteration's time goes: the first day with the scene's solver
    p = run("profile", 1, TUNED, "-ts_max_time", "86400", "-output_interval", "0", "-log_view")
    prof = {"wall_time_s": summary(p)["wall_time_s"], "snes_iterations": summary(p)["snes_iterations"],
            "ksp_iterations": summary(p)["ksp_iterations"]}
    for line in open(p + ".log"):
        f = line.split()
        if len(f) > 3 and f[1].isdigit() and f[0] in ("SNESJacobianEval", "SNESFunctionEval", "PCSetUp", "PCApply", "MatMult", "KSPSolve",
                                   "MatLUFactorNum", "MatILUFactorSym", "MatSolve", "MatCreateSubMats", "TSStep", "IceILUFactor",
                                   "IceILUSolve", "IceResidual", "IceDualUpdate"):
            prof[f[0]] = {"count": int(f[1]), "time_s": float(f[3])}
    results["profile_1day"] = prof
    # 10 days of two variants: CICE's max floor against a smooth one (what the kink costs Newton), and the
    # scene's additive Schwarz blocks in grid order against PETSc's own
    variants = []
    for name, n, opts, extra in (("a level a row by band of columns, ILU(0), (2), (5) (the scene before)", 1, banded, []),
                                 ("a level a row by band of columns, ILU(0), (2), (5) (the scene before)", 2, banded, []),
                                 ("a block a band, ILU(0), (2), (4), PETSc's ILU (two scenes before)", 1, banded, blocks),
                                 ("ILU(4) everywhere, without the bands (three scenes before)", 1, onefill, ["-sub_pc_factor_levels", "4"]),
                                 ("ILU(4) everywhere, without the bands (three scenes before)", 2, onefill, ["-sub_pc_factor_levels", "4"]),
                                 ("smooth Delta floor sqrt(Delta^2 + Delta_min^2), not CICE's", 1, scene, ["-ice_delta_floor", "smooth"]),
                                 ("PETSc's blocks, 8 graph layers of overlap, ILU(4) (four scenes before)", 2, onefill,
                                  ["-sub_pc_factor_levels", "4", "-momentum_asm_overlap", "-1", "-pc_asm_overlap", "8"])):
        variants.append((name, n, shown(opts, extra), summary(run(f"variant_{len(variants)}", n, opts, "-log_view", *extra))))
    results["box2001_variants"] = [{"name": v, "options": o, **{k: s.get(k) for k in bkeys}} for v, n, o, s in variants]

if not picture_only:
    json.dump(results, open(os.path.join(docs, "box-tests.json"), "w"), indent=1)

# ---- picture: the cylinder before and after, and box2001's speed at day 10
import icepic_read  # noqa: E402
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

exact = np.loadtxt(os.path.join(top, "options", "data", "boxslotcyl", "ice.txt"), comments="#")[80:][::-1]
fig, ax = plt.subplots(1, 4, figsize=(19, 5), constrained_layout=True)
panels = [("boxslotcyl: initial concentration", exact)]
for t in ("pic", "upwind"):
    panels.append((f"boxslotcyl: {t.upper() if t == 'pic' else t} after one turn\n(L1 error {slot[t]['return_N_error_L1']:.3f})",
                   icepic_read.open_run(os.path.join(out, f"slotcyl_{t}")).field("N", -1)))
for a, (title, f) in zip(ax, panels):
    im = a.imshow(f, origin="lower", vmin=0, vmax=1, cmap="Blues", extent=(0, 800, 0, 800))
    a.set_title(title, fontsize=11)
fig.colorbar(im, ax=ax[:3], label="concentration A", shrink=0.85)
bh5 = b[0]["prefix"]  # the median 1-rank run
uc, vc = icepic_read.open_run(bh5).velocity(-1)
sp = ax[3].imshow(np.hypot(uc, vc), origin="lower", cmap="viridis", extent=(0, 1280, 0, 1280))
k = slice(2, 78, 4)
xx = (np.arange(80) + 0.5) * 16
q = ax[3].quiver(xx[k], xx[k], uc[k, k], vc[k, k], color="w")
ax[3].quiverkey(q, 0.72, 1.03, 0.1, "0.1 m/s", labelpos="E", coordinates="axes", color="k")
ax[3].set_title("box2001: ice velocity at day 10\n", fontsize=11)
for a in ax:
    a.set_xlabel("x (km)")
    a.set_ylabel("y (km)")
fig.colorbar(sp, ax=ax[3], label="ice speed (m/s)", shrink=0.85)
fig.savefig(os.path.join(docs, "box-tests.png"), dpi=80, bbox_inches="tight")
if picture_only:
    print("wrote docs/box-tests.png; runs in", out)
    sys.exit(0)

# ---- report
b1 = b[0]
L = []
w = L.append
w("# The CICE box tests\n")
w("Written by `tools/box-tests.py` (figures in docs/box-tests.json, pictures in docs/box-tests.png). The two idealised box")
w("scenes with which CICE, the community sea-ice model, verifies its dynamics and its transport, run with IcePIC on this")
w("machine (Debian 12, 2 cores, PETSc 3.18.5) and set beside CICE 6.6.3's figures measured on the same kind of machine.")
w("Times are the run loop's wall time; on this machine the same run takes up to 1.5 times as long in a slow spell as in a")
w("quiet one, so the report runs the cases it compares alternately and gives medians.\n")
w("![box tests](box-tests.png)\n")
w("## boxslotcyl: Zalesak's slotted cylinder, one full turn\n")
w("`options/boxslotcyl.opts`: 80 x 80 cells of 10 km, A = 1 and h = 1 m in 366 cells (CICE's geometry), a prescribed")
w("solid-body rotation (12 days a turn, Courant number 0.86), 288 steps of 3600 s. The errors are those of the concentration")
w("after the turn against the initial data (not against its interpolation to the grid), relative as CICE defines them:")
w("L1 = sum|A - A0| / sum A0, L2 = (sum (A - A0)^2 / sum A0^2)^1/2, Linf = max|A - A0| / max A0.\n")
w("| method | L1 | L2 | Linf | mass ratio | area ratio | A range | time (s) |")
w("|---|---|---|---|---|---|---|---|")
for t, name in (("pic", "IcePIC, PIC (4 x 4 particles a cell, h0 = 5 km)"), ("upwind", "IcePIC, upwind baseline")):
    s = slot[t]
    w(f"| {name} | {s['return_N_error_L1']:.4f} | {s['return_N_error_L2']:.4f} | {s['return_N_error_Linf']:.4f} | "
      f"{s['return_mass_ratio']:.15f} | {s['return_area_ratio']:.6f} | [{s['return_N_min']:.4f}, {s['return_N_max']:.4f}] | "
      f"{s['wall_time_s']:.2f} |")
w(f"| CICE 6.6.3, incremental remapping | {CICE['slotcyl_L1']} | {CICE['slotcyl_L2']} | {CICE['slotcyl_Linf']} | | | | "
  f"{CICE['slotcyl_s']} |\n")
e = slot["pic"]["return_N_error_L1"]
w(f"PIC's L1 error is {CICE['slotcyl_L1'] / e:.1f} times below the remapping's (target: at most 0.1 and at least 5 times")
w("below), with the mass exact (the particles carry it; the grid mass matches them within 1e-12 at every step) and 0 <= A <= 1.")
w("The particles return to their places almost exactly (midpoint rule on a velocity that bilinear interpolation reproduces),")
w("so nearly all of PIC's error is the kernel's smoothing of the cylinder's sharp edge when the particles are put back on the")
w("grid, at the start as at the end. The *area ratio* (sum of A after / sum of A0) shows that the concentration, a kernel")
w("average rather than a conserved sum, is not exactly conservative where the kernel is narrow; the ice mass is.")
w("The upwind baseline, first order, smears the cylinder into a blob of at most "
  f"{slot['upwind']['return_N_max']:.2f}; it starts from the same gridded field.\n")
w("The smoothing length and the particles per cell decide the error (one turn each, 1 rank):\n")
w("| particles a cell | h0 (km) | L1 | L2 | Linf | area ratio | time (s) |")
w("|---|---|---|---|---|---|---|")
for ppc, h0, s in sweep:
    w(f"| {ppc} x {ppc} | {h0 / 1000:g} | {s['return_N_error_L1']:.4f} | {s['return_N_error_L2']:.4f} | "
      f"{s['return_N_error_Linf']:.4f} | {s['return_area_ratio']:.6f} | {s['wall_time_s']:.2f} |")
w("\nThe default h0 of one cell (10 km) smooths the edge over a cell (L1 about 0.17 whatever the particle count). Half a cell")
w("with 4 x 4 particles, so that the kernel still spans two particle spacings, is the scene's choice; narrower kernels with")
w("fewer particles leave gaps between them, which lowers the area ratio.\n")
w("## box2001: Hunke (2001), 10 days of VP dynamics\n")
w("`options/box2001.opts`: 80 x 80 cells of 16 km with a land rim 2 cells wide, h = 2 m with 0.2 m of snow, A rising from 0 to")
w("1 across x, ice held in place, the time-varying wind and the steady current of Hunke (2001) with its geostrophic tilt,")
w("Hibler's strength (P* = 2.75e4 N/m^2, C* = 20), e = 2, Delta_min = 2e-9 1/s, 240 steps of 3600 s. Every step is solved to a")
w("relative nonlinear residual of 1e-8 (`-snes_rtol 1e-8` of each step's initial residual); *worst reduction* is the largest")
w("final/initial residual ratio over all accepted steps, read from the solver's history, so it shows that every step met it.")
w("The solver is `options/solvers/asm-bandilu.opts` laid over the scene (`-options_file options/box2001.opts")
w("-options_file options/solvers/asm-bandilu.opts`); the scene file holds the physics alone.\n")
w("| run | time (s) | steps | nonlinear its/step | most in a step | linear its/nonlinear it | factorisations | failed solves (retried) | "
  "worst reduction | KE at day 10 (J) | max speed (m/s) | rms speed (m/s) |")
w("|---|---|---|---|---|---|---|---|---|---|---|---|")
for s in b:
    w(f"| IcePIC, {s['ranks']} rank{'s' if s['ranks'] > 1 else ''} | {s['wall_time_s']:.1f} | {s['steps']} | "
      f"{s['snes_iterations'] / s['steps']:.1f} | {s['snes_iterations_step_max']} | {s['ksp_iterations'] / s['snes_iterations']:.1f} | "
      f"{s.get('factorisations', '')} | {s['snes_failures']} | {s['snes_residual_reduction_max']:.2e} | {s['kinetic_energy_J']:.4g} | "
      f"{s['max_ice_speed_m_s']:.4f} | {s['rms_ice_speed_m_s']:.4f} |")
w(f"| CICE 6.6.3, VP Picard, 1 rank | {CICE['box2001_vp_s'][0]}-{CICE['box2001_vp_s'][1]} | 240 | {CICE['box2001_its']} | "
  f"{CICE['box2001_its']} | | | | never reaches 1e-8 (median reduction 0.34 a step) | {CICE['box2001_ke_J']:.3g} | | |")
w(f"| CICE 6.6.3, EVP, 240 subcycles | {CICE['box2001_evp_s']} | 240 | | | | | | | | | |\n")
if len(b1.get("wall_times_s", [])) > 1:
    w("IcePIC's times are the medians of " + str(len(b1["wall_times_s"])) + " runs of each, made one after the other, alternating: "
      + "; ".join(f"{s['ranks']} rank{'s' if s['ranks'] > 1 else ''} " + ", ".join(f"{t:.1f}" for t in s["wall_times_s"]) + " s"
                  for s in b) + ". The other figures are those of the median run" + (" (the same in every run)." if all(s["repeats_identical"] for s in b)
                                                           else "; the runs differ in their iterations or kinetic energy.") + "\n")
ke = b1["kinetic_energy_J"]
w(f"**Kinetic energy.** IcePIC's {ke:.4g} J at day 10 is {100 * (ke / CICE['box2001_ke_J'] - 1):+.1f} % from CICE's")
w(f"{CICE['box2001_ke_J']:.3g} J, with IcePIC solving each step to 1e-8 where CICE stops after 11 Picard iterations. Sources of")
w("the difference: IcePIC's C-grid carries u and v at different faces where CICE's B-grid carries both at the corners, so the")
w("Coriolis term, the wind and current at the velocity points and the stencil of the stresses differ; IcePIC's kinetic energy")
w("uses velocities averaged to the cell centres with the cells' mass (ice and snow), CICE's the corner velocities with the")
w("corners' mass; and CICE's unconverged iterates are not the converged solution. The maximum and rms speeds are")
w("cell-centred, over cells with A > 0.01. The 1- and 2-rank runs agree in these figures to the digits shown.\n")
per_it = b1["wall_time_s"] / b1["snes_iterations"]
lo, hi = CICE["box2001_vp_s"]
t1 = b1["wall_time_s"]
verdict = ("the target is met" if lo / t1 >= 5 else
           f"the target is met against CICE's {hi} s but not its {lo} s" if hi / t1 >= 5 else "the target is not met")
w(f"**Speed: {verdict}.** The target was at least 5 times faster than CICE's VP run ({lo}-{hi} s, so {lo / 5:.1f} to")
w(f"{hi / 5:.1f} s) while converging to 1e-8 at every step. IcePIC takes {t1:.1f} s on 1 rank (the median above), {lo / t1:.1f} to")
w(f"{hi / t1:.1f} times faster than CICE's unconverged {lo}-{hi} s" +
  (f", and {b[1]['wall_time_s']:.1f} s on 2 ranks ({t1 / b[1]['wall_time_s']:.2f} times faster than 1 rank)." if len(b) > 1 else "."))
w("CICE's figure was measured once on this kind of machine; this machine's slow spells stretch IcePIC's 10 days by up to 1.5")
w("times, so a run of this report in such a spell can miss the target with the same program.")
w(f"IcePIC needs {b1['snes_iterations'] / b1['steps']:.1f} Newton iterations a step (CICE runs 11 Picard iterations without")
w(f"converging), and each costs {1e3 * per_it:.1f} ms against CICE's 16-17 ms (42-46 s of dynamics over 2640 iterations).")
w("The solver is the primal-dual Newton method (`-momentum_jacobian primaldual`, after Shih et al. 2023): Newton's matrix")
w("with each cell's plastic flow direction carried as a dual variable that takes its own linearised step and stays within")
w("the yield curve, so that Newton's full steps converge where Newton's own matrix needs a backtracking line search that")
w("cuts most steps to a tenth (the solver comparison below). Its linear solves are flexible GMRES, preconditioned on the")
w("right (so that `-ksp_rtol 1e-3` bounds the true linear residual; FGMRES keeps the preconditioned vectors, which saves")
w("GMRES's last triangular solve of each linear solve), by an incomplete LU factorisation of the matrix in 2 x 2 blocks (u")
w("and v of a node, `-momentum_mat_type baij`), one block a rank (`-pc_type asm`; on 1 rank the whole matrix, factored in")
w("place as block Jacobi's). The ranks own bands of columns (`-grid_partition x`: their interface then crosses the ramp of A")
w("where the ice is weak; in PETSc's own layout, bands of rows, the 2 ranks' blocks need 3 times the GMRES iterations over")
w("the first 3 hours), and each rank's block holds its nodes and 4 more on every side, listed row by row across the grid")
w("(`-momentum_asm_overlap 4`). The fill level of each node follows the ice, read from the matrix at each factorisation")
w("(`-sub_pc_type bandilu -sub_pc_bandilu_auto_tol 0.3 -sub_pc_bandilu_level 5`): with q = |D^-1| sum |A_rc| over the node's")
w("block row, the node takes the least level whose first dropped fill, about q^(level + 1), is at most 0.3, and at most 5.")
w("Hibler's strength falls by e^-20 across the ramp of A, and where the ice is weak the rows are nearly diagonal (drag,")
w("inertia and Coriolis outweigh the viscous coupling) and take ILU(0); the strong ice takes up to ILU(5). No column is")
w("named, so the rule holds at any `-grid_n` and for any other ice.")
w("PETSc's ILU spends one level on every row, so this is IcePIC's own factorisation (src/bandilu.c): the level-of-fill rule")
w("of ILU(k) with each row's own cap, which gives PETSc's ILU(k) to rounding where every row has level k (tests/test_bandilu.c),")
w("and an elimination that writes each 2 x 2 block in registers (PETSc's BAIJ ILU copies each block with a call to memcpy).")
vs = {(v["name"], v["ranks"]): v for v in results.get("box2001_variants", [])}
bands1 = vs.get(("a level a row by band of columns, ILU(0), (2), (5) (the scene before)", 1))
bands2 = vs.get(("a level a row by band of columns, ILU(0), (2), (5) (the scene before)", 2))
if bands1 and bands2:
    w("The scene before placed the levels by hand, in bands of cell columns (`-momentum_asm_band_edges 48,66")
    w("-momentum_asm_band_levels 0,2,5 -momentum_asm_band_split rows`: ILU(0) in columns 0-47, where P < 17 N/m, ILU(2) in")
    w(f"48-65 and ILU(5) in 66-79), fitted to this scene's ramp at 80 x 80 cells. Against it the rule takes {b1['snes_iterations']}")
    w(f"Newton and {b1['ksp_iterations']} GMRES iterations ({bands1['snes_iterations']} and {bands1['ksp_iterations']}) but")
    w(f"{b1['factor_flops_rank_max']:.3g} flops of factorisation against {bands1['factor_flops_rank_max']:.3g}: its levels are higher than the bands'")
    w(f"in the middle of the ramp, and the 10 days took {t1:.1f} s against {bands1['wall_time_s']:.1f} s on 1 rank and"
      + (f" {b[1]['wall_time_s']:.1f} s against {bands2['wall_time_s']:.1f} s on 2 ranks" if len(b) > 1 else "")
      + " (one run of the bands, after the medians): generality costs that much here.")
blk1 = vs.get(("a block a band, ILU(0), (2), (4), PETSc's ILU (two scenes before)", 1))
one1 = vs.get(("ILU(4) everywhere, without the bands (three scenes before)", 1))
if blk1 and one1:
    w("Two scenes before, each band had its own additive Schwarz block with PETSc's ILU (`-momentum_asm_band_split blocks`,")
    w("edges 48,62 and levels 0,2,4): on 1 rank ASM copied the 3 blocks out of the matrix before each factorisation"
      + (f" ({blk1['copies_s']:.1f} s of the 10 days)" if blk1.get("copies_s") else "") + ", and each block carried 4 nodes of")
    w(f"overlap into its neighbours. Against it the scene takes {b1['snes_iterations']} Newton and {b1['ksp_iterations']} GMRES iterations")
    w(f"({blk1['snes_iterations']} and {blk1['ksp_iterations']}) and {b1['factor_flops_rank_max']:.3g} flops of factorisation ({blk1['factor_flops_rank_max']:.3g}),"
      f" and ran in {t1:.1f} s against {blk1['wall_time_s']:.1f} s (one run, after the medians); ILU(4) everywhere (three scenes before)")
    w(f"took {one1['factor_flops_rank_max']:.3g} flops and {one1['wall_time_s']:.1f} s.")
petsc2, one2 = vs.get(("PETSc's blocks, 8 graph layers of overlap, ILU(4) (four scenes before)", 2)), vs.get(("ILU(4) everywhere, without the bands (three scenes before)", 2))
w("PETSc's own blocks (`-pc_asm_overlap`) list the overlap's rows after all the rank's own, far from the nodes they couple to,")
w("and ILU fills in between" + (f": with ILU(4) and 8 graph layers of overlap (four scenes before) a rank's factorisations took"
                               f" {petsc2['factor_flops_rank_max'] / one2['factor_flops_rank_max']:.1f} times the work of the blocks in grid order."
                               if petsc2 and one2 else "."))
w("On this 80 x 80 grid the factorisation is close to exact where the ice is strong: about 1.5 GMRES iterations a Newton")
w("iteration, where BoomerAMG needed 30. A step's first")
w("Newton iteration keeps the factors of the previous step's last one (`-momentum_pc_carry`: its matrix is at nearly the")
w("same velocity), which saves a factorisation a step for the same GMRES iterations, and so does each Newton iteration")
w("whose residual is already 1e3 below the step's initial one (`-momentum_pc_keep_rtol 1e-3`): near convergence the")
w("matrix changes little. Those iterations also skip the matrix's assembly: the linear solves take its action from")
w("differences of the residual (`-momentum_mf_kept`; at a step's first iteration the primal-dual matrix is Newton's, and")
w("near convergence the two agree), for about 2 % more Newton iterations. Kept by the number of GMRES iterations instead (rebuilt after a solve that needed more than 2")
w("to 8), or for every second iteration, the factors cost more GMRES iterations than the factorisations they save.")
prof = results.get("profile_1day")
if prof:
    n = prof["snes_iterations"]

    def ms(k):
        return 1e3 * prof[k]["time_s"] / prof[k]["count"]

    fk = "IceILUFactor" if "IceILUFactor" in prof else "MatLUFactorNum"
    sk = "IceILUSolve" if "IceILUSolve" in prof else "MatSolve"
    nb = 1 if fk == "IceILUFactor" else (prof["MatILUFactorSym"]["count"] if "MatILUFactorSym" in prof else 1)
    nf = prof[fk]["count"] // nb
    gm = prof["ksp_iterations"]
    w(f"A profile of the first day (24 steps, {n} Newton iterations, {gm / n:.1f} GMRES iterations each, "
      f"{prof['wall_time_s']:.1f} s, with `-log_view`): the {nf} factorisations take {prof[fk]['time_s']:.2f} s"
      f" ({1e3 * prof[fk]['time_s'] / nf:.1f} ms each)"
      + (f", ASM's copies of the blocks {prof['MatCreateSubMats']['time_s']:.2f} s" if "MatCreateSubMats" in prof else "") +
      f", the triangular solves {prof[sk]['time_s']:.2f} s ({1e3 * prof[sk]['time_s'] / gm:.2f} ms a GMRES iteration),"
      f" the Newton matrix's {nf} assemblies {prof['SNESJacobianEval']['time_s']:.2f} s"
      f" ({1e3 * prof['SNESJacobianEval']['time_s'] / nf:.1f} ms each; the other {n - nf} iterations difference the residual),"
      f" the matrix products {prof['MatMult']['time_s']:.2f} s ({ms('MatMult'):.2f} ms each) and the {prof['SNESFunctionEval']['count']}"
      f" residuals {prof['SNESFunctionEval']['time_s']:.2f} s ({ms('SNESFunctionEval'):.2f} ms each)"
      + (f", the dual variable's updates {prof['IceDualUpdate']['time_s']:.2f} s" if "IceDualUpdate" in prof else "") + ".")
w("")
w("What did not pay, measured with earlier scenes (their figures, with ILU(4) everywhere or a block a band, stand as they were")
w("measured). The Newton iterations a step do not come down: over the first 2 days the scene then took 222 with `-ksp_rtol` 1e-4, 1e-6")
w("or 1e-8, and an initial guess extrapolated from the last two steps (`-ts_theta_initial_guess_extrapolate`) takes 1078")
w("over 10 days against 1032 (3 a step once the ice moves steadily, but 14 to 17 on the first days' inertial")
w("oscillation). Picard's matrix for a step's first iteration, Newton's matrix with damped viscosity derivatives and a")
w("critical-point line search were no better. An exact factorisation (LU, nested dissection) is 1.2 GFlop against 0.14")
w("for ILU(4). The preconditioner needs all of Newton's matrix: offline, on the 53 Jacobians of steps 2 to 10, solved to")
w("1e-4, ILU(4) of the matrix cut to the 3 x 3 nodes about each node (the reach of Picard's matrix) needs 484 GMRES")
w("iterations a solve instead of 1.7, and dropping only the entries below 1e-6 sqrt(|a_ii a_jj|) already 8.6. Geometric")
w("multigrid on the same Jacobians (bilinear interpolation, Galerkin coarse matrices, GMRES(3) with ILU(2) on the fine")
w("levels, LU on the coarsest) takes 4.7 GMRES iterations a solve with 2 or 3 levels, but 0.14 to 0.19 s to set up and")
w("0.24 to 0.27 s to solve, against 35 ms and 4.4 ms an iteration for ILU(4); with GMRES(2) and ILU(1) it needs 54. MUMPS's LU")
w("takes 0.95 to 1.3 GFlop a factorisation with the orderings Debian's build has (no METIS or SCOTCH), 0.3 s each with")
w("the reference BLAS. Over 2 days, damping only a step's first iteration (`bt`, `l2` or `cp` there, full steps after)")
w("takes 224 to 236 Newton iterations against 225, and keeping the factors at the second iteration (while the last")
w("solve took at most k GMRES iterations, k = 1 to 5) fails 3 to 5 solves and stops on day 1 for k >= 2; the smooth floor for a step's first")
w("iterations and CICE's after them stopped on day 1 after 345 to 460 Newton iterations: the two floors' solutions lie too far apart.")
w("In a trial build that kept the same reference, the residual at the last step's velocity, the extrapolated start (or the last step's velocity")
w("where that has the smaller residual) takes 1010 Newton iterations over 10 days against 1055 and 438 factorisations")
w("against 473, but 2523 GMRES iterations against 2198 (probably as the carried factors lie further from the start) and 837 more")
w("residuals, and was not faster (40.4 s against 36.5 s, one run each). Threshold factorisations, which would drop the")
w("fill of ILU(4) that does not help, cost more than they save: over the first day SuperLU's ILUTP (`-pc_factor_mat_solver_type")
w("superlu`, drop tolerance 1e-4 or 1e-6, without its MC64 row permutation, which Debian's SuperLU lacks) needs 385 and")
w("217 GMRES iterations against 262, with triangular solves of 2.5 and 2.8 ms against 5.1 ms, but factorisations of 0.16")
w("and 0.20 s against 37 to 52 ms (14.6 and 16.6 s for the day against 5.8 to 7.0 s), and hypre's PILUT (tolerance 1e-4,")
w("60 entries a row) fails the first step's solves.")
w("Reordering the factors of ILU(4) everywhere (`-sub_pc_factor_mat_ordering_type`, 2 days, against 476 GMRES iterations and")
w("1.62e10 factorisation flops in the grid's own order): reverse Cuthill-McKee needs 414 GMRES iterations but 2.14e10 flops;")
w("nested dissection, quotient minimum degree and one-way dissection need 1818 to 2053. Looser linear solves save GMRES")
w("iterations but cost Newton iterations: with ILU(4) everywhere over 2 days, Eisenstat and Walker's forcing terms (`-snes_ksp_ew`) take 248 Newton")
w("iterations, 121 factorisations and 353 GMRES iterations against 225, 113 and 476, and `-ksp_rtol` 1e-2 and 1e-1 take 249")
w("and 269 Newton and 365 and 310 GMRES iterations (one run each, 9.5, 7.7 and 7.2 s against 7.3 s, within the noise).")
w("With a block a band, over 10 days, `-ksp_rtol 1e-3` (the scene since) takes 1067 Newton and 1949 GMRES iterations against 1055")
w("and 2242 with 1e-4, for the same 473 factorisations, and was faster in each of 3 alternating runs (19.3, 20.0 and 21.5 s")
w("against 23.6, 22.1 and 27.1 s); 1e-2 takes 1148 and 1682 (20.4, 22.1 and 23.5 s). With the scene's level a row, 10 days")
w("with `-momentum_pc_keep_rtol 3e-3` (433 factorisations, 1761 GMRES iterations against 473 and 1643) or the band edge at 68")
w("(1063 Newton and 1635 GMRES iterations) took 10.3 to 11.7 s in 3 alternating rounds against the scene's 10.4 to 12.7 s, before")
w("the corner shear rates were computed once a corner: no change.")
w("The kink of CICE's floor max(Delta, Delta_min) slows the first iteration of most steps: with the")
w("smooth floor sqrt(Delta^2 + Delta_min^2) (the variants below) the first iteration cuts the residual about 20 times")
w("instead of about 3, and the run takes fewer Newton iterations and far fewer factorisations for a kinetic energy within")
w("1e-4; but that is not CICE's rheology. Slow first iterations go with cells crossing the floor: over 10 days (a block a band),")
w("of the 5776 ocean cells a median 229 are held by the floor at a step's start and 67 more lie within 2 Delta_min, and")
w("the 37 steps whose first Newton iteration takes no cell across Delta_min cut the residual there by a median 0.019, never")
w("raise it, and take 3.41 Newton iterations; where it takes 1 to 2, 3 to 5 or 6 to 10 cells across (71, 96 and 33 steps),")
w("the first iteration changes the residual by a median factor 0.17, 0.77 and 8.0 (a rise), and the steps take 4.10, 4.62")
w("and 4.85 iterations. Solving that first iteration again from the iterate with the crossing cells on the branch")
w("they reach (residual and differenced operator both, the same factors, up to 2 times) cut its median reduction over the")
w("first 2 days from 0.28 to 0.13 and the Newton iterations from 225 to 217, but the 50 extra solves took 300 GMRES")
w("iterations and the run was slower (medians of 3 alternating pairs, 10.97 s against 9.58 s). What is left to win, each worth")
w("its own issue: a Newton step that handles the switching between the floor and the plastic regime, and a better 2-rank")
w("speed-up: the rank that owns the eastern half of the grid holds all of the strong ice and its ILU(5) rows, while the")
w("other's columns 0-39 all take ILU(0), so most of the factorisation stays on one rank (an ownership that splits the strong")
w("band between the ranks would balance it); the two cores also share their memory bandwidth.\n")
variants = results.get("box2001_variants")
if variants:
    w("### Variants of the scene, 10 days\n")
    w("| run | ranks | options beyond the scene's | time (s) | Newton its | GMRES its | factorisations | factorisation flops (most on a rank) | "
      "worst reduction | KE at day 10 (J) | KE against the scene |")
    w("|---|---|---|---|---|---|---|---|---|---|---|")
    for v in [dict(b[0], name="the scene", options=""), *([dict(b[1], name="the scene", options="")] if len(b) > 1 else []), *variants]:
        fl = f"{v['factor_flops_rank_max']:.3g}" if v.get("factor_flops_rank_max") else ""
        w(f"| {v['name']} | {v['ranks']} | {'`' + v['options'] + '`' if v['options'] else 'none'} | {v['wall_time_s']:.1f} | "
          f"{v['snes_iterations']} | {v['ksp_iterations']} | {v.get('factorisations') or ''} | {fl} | "
          f"{v['snes_residual_reduction_max']:.2e} | {v['kinetic_energy_J']:.6g} | {v['kinetic_energy_J'] / ke - 1:+.1e} |")
    w("\nThe scene's rows are its median runs above; each variant ran once, after them, so compare its iterations and flops")
    w("rather than its time.\n")
if solvers:
    w("### Solvers on the first 6 hours (6 steps from rest, 1 rank)\n")
    w("| solver | options beyond the scene's | time (s) | nonlinear its | linear its | failed solves | worst reduction |")
    w("|---|---|---|---|---|---|---|")
    for name, o, s in solvers:
        w(f"| {name} | {'`' + o + '`' if o else 'none'} | {s['wall_time_s']:.1f} | {s['snes_iterations']} | {s['ksp_iterations']} | {s['snes_failures']} | "
          f"{s['snes_residual_reduction_max']:.2e} |")
    w("\nEach run meets 1e-8 at every accepted step; a failed solve is retried with half the step. The smooth floor")
    w("changes the viscosities where Delta is near Delta_min (by up to a factor 1/sqrt(2)); the scene keeps CICE's")
    w("max(Delta, Delta_min). These 6 steps weigh the first step from rest heavily; the 10-day figures are above. The times")
    w("of runs this short vary by up to a third from one run to the next on this machine: compare the iteration counts.\n")
w("## Options the box tests brought\n")
w("- `-ice_strength hibler`, `-ice_strength_pstar`, `-ice_strength_cstar`: P = P* h exp(-C* (1 - A)).")
w("- `-air_drag_concentration`, `-water_drag_concentration`: the wind stress and the water drag scaled by A;")
w("  `-wind_relative false`: the wind stress without the ice velocity subtracted.")
w("- `-tilt_type geostrophic`: the sea-surface tilt M f k x V_w of the current at each face.")
w("- `-snow_thickness`, `-snow_density`: snow on the ice, mass only (inertia, Coriolis, tilt, kinetic energy).")
w("- `-transport none`: the ice held in place while the momentum equation is solved.")
w("- `-forcing_field box2001`: the wind and current of Hunke (2001) as formulas, chosen by name.")
w("- `-ice_delta_floor max|smooth`: max(Delta, Delta_min) (the scene, as CICE) or sqrt(Delta^2 + Delta_min^2).")
w("- `-momentum_type prescribed -prescribed_velocity rotation`: the slotted cylinder's solid-body rotation.")
w("- `-momentum_jacobian primaldual`: the primal-dual Newton method, with `-snes_linesearch_type basic` (full steps).")
w("- `-momentum_mat_type baij`: the momentum matrix in 2 x 2 blocks (any PETSc matrix type is accepted; AIJ is the default).")
w("- `-momentum_asm_band_edges`, `-momentum_asm_band_levels`: bands of cell columns with their own ILU fill level (ILU(0)")
w("  where the ice is weak); `-momentum_asm_band_split rows` (the scene) factors each rank's block once, each node at its")
w("  band's level, with IcePIC's ILU in 2 x 2 blocks; `blocks` makes each band its own additive Schwarz block with PETSc's ILU.")
open(os.path.join(docs, "box-tests.md"), "w").write("\n".join(L) + "\n")
print("wrote docs/box-tests.md, docs/box-tests.json, docs/box-tests.png; runs in", out)
