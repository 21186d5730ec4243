#!/usr/bin/env python3
"""Solver files laid over scenes: each file of options/solvers/ replaces the solver in one move.

usage: check-solvers.py ICEPIC WORKDIR

The scene files of options/ hold physics only (no Krylov, preconditioner, line-search or matrix option), and every
solver file laid over a scene with a second -options_file runs under the default -options_unused error: it completes
with no failed solve and reaches the default solver's state (kinetic energy within 1e-7); mevp.opts, the explicit
family's fixed subcycles (and aevp.opts, its adaptive form), completes, reports how far its steps ended from the implicit step, and comes within 1 % of
the default's kinetic energy. The coarse ridging scene
(30 min) and the basin (10 min) take every file on 1 and 2 ranks; box2001 (3 h) every file on 1 rank, and
asm-bandilu and lu on 2. (Before the kernel kept the coast, box2001 started from a wrong state in which mg failed
the first step and jfnk needed retries; both were left out of it then.) And -snes_mf
is matrix-free with no preconditioning matrix (PC none), unlike -snes_mf_operator.
"""
import glob
import os
import re
import sys

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic, work = sys.argv[1:3]
os.makedirs(work, exist_ok=True)
opts = os.path.join(icepicrun.TOP, "options")
solvers = sorted(os.path.basename(f)[:-5] for f in glob.glob(os.path.join(opts, "solvers", "*.opts")))
SOLVER_OPTION = re.compile(r"^-(ksp_|pc_|sub_|snes_linesearch|snes_type|npc_|momentum_(mat_type|jacobian|asm|pc_|mf_))")
for scene in sorted(glob.glob(os.path.join(opts, "*.opts"))):
    lines = [line.split()[0] for line in open(scene) if line.startswith("-")]
    bad = [k for k in lines if SOLVER_OPTION.match(k)]
    check_that(not bad, f"{os.path.basename(scene)} holds physics only{': not ' + ' '.join(bad) if bad else ''}")

SCENES = {
    "ridging": ["-options_file", os.path.join(opts, "ridging.opts"), "-grid_nx", "25", "-grid_ny", "25", "-kernel_h0", "500",
                "-ts_dt", "60", "-ts_max_time", "1800"],
    "basin": ["-options_file", os.path.join(opts, "basin.opts"), "-ts_max_time", "600"],
    "box2001": ["-options_file", os.path.join(opts, "box2001.opts"), "-ts_max_time", "10800"],
}
CASES = [(s, n, solvers) for s in ("ridging", "basin") for n in (1, 2)]
CASES += [("box2001", 1, solvers), ("box2001", 2, ["asm-bandilu", "lu"])]
for scene, n, files in CASES:
    ref, _ = icepicrun.run(icepic, n, os.path.join(work, f"{scene}_{n}_default"), [*SCENES[scene], "-output_fields", "0"])
    for f in files:
        r, _ = icepicrun.run(icepic, n, os.path.join(work, f"{scene}_{n}_{f}"),
                             [*SCENES[scene], "-options_file", os.path.join(opts, "solvers", f + ".opts"), "-output_fields", "0"],
                             expect_fail=None)
        if r is None:
            check_that(False, f"{scene}, {n} rank(s), solvers/{f}.opts: no summary")
            continue
        ke = abs(r["kinetic_energy_J"] / ref["kinetic_energy_J"] - 1)
        if f in ("mevp", "aevp"):  # the explicit family: a fixed number of subcycles, not iterated to the implicit step's tolerance
            res = r.get("evp_vp_residual_rel_max", float("nan"))
            check_that(r["status"] == "completed" and res == res and ke <= 1e-2,
                       f"{scene}, {n} rank(s), solvers/{f}.opts: {r['status']}, a step's VP residual at most {res:.2e} of its "
                       f"drive, kinetic energy within {ke:.1e} of the default solver's (<= 1e-2; measured 3e-4 to 4e-3 with mevp, "
                       "1e-12 to 3e-7 with aevp)")
            continue
        check_that(r["status"] == "completed" and r["snes_failures"] == 0 and ke <= 1e-7,
                   f"{scene}, {n} rank(s), solvers/{f}.opts: {r['status']}, {r['snes_failures']} failed solves, "
                   f"{r['snes_iterations']} Newton and {r['ksp_iterations']} linear iterations (default {ref['snes_iterations']}, "
                   f"{ref['ksp_iterations']}), kinetic energy within {ke:.1e} of the default solver's")
# -snes_mf is matrix-free with no preconditioning matrix (PC none on the differenced operator), -snes_mf_operator
# keeps the assembled matrix as the preconditioner's: both reach the default's state, -snes_mf in more iterations
ref, _ = icepicrun.run(icepic, 1, os.path.join(work, "mf_default"), [*SCENES["basin"], "-output_fields", "0"])
mf = {}
for m in ("-snes_mf", "-snes_mf_operator"):
    r, out = icepicrun.run(icepic, 1, os.path.join(work, "mf" + m), [*SCENES["basin"], m, "-ts_view", "-output_fields", "0"])
    pc = re.search(r"PC Object:.*?\n\s+type: (\S+)", out, re.S)
    mats = re.findall(r"Mat Object:.*?\n\s+type: (\S+)", out, re.S)
    mf[m] = (r, pc.group(1) if pc else None, mats)
    ke = abs(r["kinetic_energy_J"] / ref["kinetic_energy_J"] - 1)
    check_that(r["status"] == "completed" and ke <= 1e-7, f"basin, {m}: completed, kinetic energy within {ke:.1e} of the default's")
(r1, pc1, m1), (r2, pc2, m2) = mf["-snes_mf"], mf["-snes_mf_operator"]
check_that(pc1 == "none" and m1[:1] == ["mffd"] and len(m1) == 1, f"-snes_mf: PC {pc1}, matrices {m1} (none, the differenced "
           "operator alone)")
check_that(pc2 != "none" and "mffd" in m2 and len(set(m2)) > 1, f"-snes_mf_operator: PC {pc2}, matrices {m2} (the assembled "
           "matrix preconditions)")
check_that(r1["ksp_iterations"] > 2 * r2["ksp_iterations"], f"-snes_mf takes {r1['ksp_iterations']} linear iterations, "
           f"-snes_mf_operator {r2['ksp_iterations']} (unpreconditioned: more than twice as many)")
icepicrun.finish()
print("all solver-file checks passed")
