#!/usr/bin/env python3
"""Stability suite: stiff and extreme cases, each run through icepic and checked automatically.

usage: tools/stability.py [ICEPIC] [--write docs/stability.md] [--quick]
Checks for every case: no NaN or Inf in the summary; mass conserved (initial = final + lost within
1e-12, grid against particles within 1e-12); 0 <= N <= N_max and M >= 0 on the grid; the ice's
speed below 1.5 times a free-drift bound; and either the run completed, or it stopped cleanly (a
exit status 91 (PETSC_ERR_NOT_CONVERGED), status solver_failure, a message naming the retries). Exits non-zero if a check
fails. Stiff cases are also run on 1, 2 and 3 ranks and must agree.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
icepic = next((a for a in sys.argv[1:] if not a.startswith("--") and not a.endswith(".md")), os.path.join(here, "..", "build", "icepic"))
out_md = sys.argv[sys.argv.index("--write") + 1] if "--write" in sys.argv else None
env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
work = tempfile.mkdtemp(prefix="stability-")

BASE = ["-grid_nx", "20", "-grid_ny", "20", "-grid_lx", "8000", "-grid_ly", "8000", "-ice_init_box", "0,4000,0,8000", "-wind_speed", "15",
        "-ts_dt", "60", "-ts_max_time", "3600", "-output_fields", "0", "-icepic_quiet"]


def mask(name, land):
    path = os.path.join(work, name)
    with open(path, "w") as f:
        f.write("# 0 sea, 1 land, north row first\n")
        for row in land[::-1]:
            f.write(" ".join(map(str, row)) + "\n")
    return path


def channel():  # a channel two cells wide along x through land
    return [[0 if j in (9, 10) else 1 for i in range(20)] for j in range(20)]


def bay():  # open water with a bay one cell wide cut into the east coast
    land = [[1 if i >= 16 else 0 for i in range(20)] for j in range(20)]
    for i in range(16, 19):
        land[10][i] = 0
    return land


CASES = [
    ("reference (Table 1)", []),
    ("stiff: zeta_0 1e9", ["-ice_zeta_max", "1e9"]),
    ("stiff: zeta_0 1e12", ["-ice_zeta_max", "1e12"]),
    ("stiff: eccentricity 1", ["-ice_eccentricity", "1"]),
    ("stiff: eccentricity 3", ["-ice_eccentricity", "3"]),
    ("stiff: pressure exponent 30", ["-ice_pressure_exponent", "30"]),
    ("stiff: tanh cap, zeta_0 1e12", ["-ice_zeta_max", "1e12", "-ice_viscosity_cap", "tanh"]),
    ("stiff: zeta_0 1e12, tanh cap, Newton matrix, LU", ["-ice_zeta_max", "1e12", "-ice_viscosity_cap", "tanh", "-momentum_jacobian", "newton",
                                                         "-pc_type", "lu"]),
    ("N_max wall: full cover, 40 m/s", ["-ice_init_box", "0,8000,0,8000", "-wind_speed", "40"]),
    ("thin ice: 1 mm", ["-ice_init_thickness", "0.001"]),
    ("low concentration: 0.01", ["-ice_init_concentration", "0.01"]),
    ("low concentration: 0.2", ["-ice_init_concentration", "0.2"]),
    ("one particle per cell", ["-particles_per_cell", "1"]),
    ("wind 40 m/s", ["-wind_speed", "40"]),
    ("current 2 m/s", ["-current_speed", "2", "-current_direction", "90"]),
    ("Coriolis at 80 N", ["-coriolis_f", "1.436e-4"]),
    ("strong tilt: slope 1e-4", ["-tilt_type", "uniform", "-tilt_slope_x", "-1e-4"]),
    ("dt 1 s", ["-ts_dt", "1", "-ts_max_time", "600"]),
    ("dt 600 s", ["-ts_dt", "600", "-ts_max_time", "7200"]),
    ("dt 3600 s", ["-ts_dt", "3600", "-ts_max_time", "14400"]),
    ("channel two cells wide (land mask)", ["-grid_mask_file", "CHANNEL", "-ice_init_box", "0,2000,0,8000"]),
    ("bay one cell wide (land mask)", ["-grid_mask_file", "BAY", "-ice_init_box", "2000,6400,0,8000", "-wind_direction", "270"]),
    ("corner: wind from 225", ["-ice_init_box", "0,8000,0,8000", "-wind_direction", "225"]),
    ("into the wall at speed: u0 1 m/s, 40 m/s", ["-momentum_u0", "1", "-wind_speed", "40", "-ice_init_box", "2000,8000,0,8000"]),
    ("resolution 10 m", ["-grid_lx", "200", "-grid_ly", "200", "-ice_init_box", "0,100,0,200", "-ts_dt", "2", "-ts_max_time", "120"]),
    ("resolution 10 km", ["-grid_lx", "200000", "-grid_ly", "200000", "-ice_init_box", "0,100000,0,200000", "-ts_dt", "3600",
                          "-ts_max_time", "86400"]),
]
MPI_CASES = ("stiff: zeta_0 1e9", "N_max wall: full cover, 40 m/s", "stiff: pressure exponent 30")


def opt(args, name, default):
    return float(args[args.index(name) + 1]) if name in args else default


def speed_bound(args):
    """Free drift under wind, current and tilt: sqrt((|tau_a| + M g |slope|) / (rho_w C_w)) + |current|."""
    wind = opt(args, "-wind_speed", 15)
    tau = 1.29 * 0.0015 * wind * wind
    M = 910 * opt(args, "-ice_init_thickness", 0.2) * max(opt(args, "-ice_init_concentration", 1.0), 1.0)
    # at the N_max wall the ice thickens: bound the tilt force by the thickest ice the mass allows
    tilt = M * 9.81 * abs(opt(args, "-tilt_slope_x", 0.0)) * 10
    return math.sqrt((tau + tilt) / (1010 * 0.0045)) + opt(args, "-current_speed", 0) + abs(opt(args, "-momentum_u0", 0))


def run(name, args, n=1):
    real = [mask(name.split()[0] + ".txt", channel() if a == "CHANNEL" else bay()) if a in ("CHANNEL", "BAY") else a for a in args]
    prefix = os.path.join(work, "case")
    cmd = ["mpiexec", "-n", str(n), icepic, *BASE, *real, "-output_prefix", prefix]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    s = json.load(open(prefix + ".json")) if os.path.exists(prefix + ".json") else None
    if os.path.exists(prefix + ".json"):
        os.remove(prefix + ".json")
    return r.returncode, r.stdout + r.stderr, s


FINDINGS = """
## What fails, and what holds

- zeta_0 = 1e12 (Hibler-like) with the default solver (JFNK, GMRES, ILU on the Picard matrix): the
  very first step fails (DIVERGED_LINEAR_SOLVE), at dt = 60 s and at each of four halvings, and the
  run stops cleanly. Neither LU on the Picard matrix, nor a larger Delta_min (2e-9 1/s), nor
  GAMG made it hold: the Picard matrix is too far from the Jacobian when the viscosity spans
  twelve orders of magnitude. The tanh cap alone gets nine steps further. The tanh cap with the
  hand-written Newton matrix and LU completes the hour, with its failed solves retried at
  smaller steps (the row above).
- zeta_0 = 1e9 completes, with two failed solves retried at smaller steps. Every other case
  completes with no failed solve and passes every check: the 10 km grid at dt = 3600 s, the 1 s
  step, Coriolis at 80 N, a 2 m/s current, a 40 m/s wind and a 1 mm thin ice cover among them.
- A time step at which particles would cross more than a cell is sub-stepped
  (-particles_courant_max, default one cell): at dt = 3600 s the ice drifts at up to 0.31 m/s, 2.8 cells
  of 400 m a step, and the case holds.
- Not yet measured here: the replacement pressure of the literature, other minimum masses
  (-momentum_mass_min), and per-case harness tests (the suite runs as one ctest test).
"""

rows, fails = [], 0
for name, args in CASES:
    rc, out, s = run(name, args)
    problems = []
    if s is None:
        problems.append("no summary written")
        outcome = f"exit {rc}: " + next((l for l in out.splitlines() if "ERROR" in l and "----" not in l), "no message")[:80]
    else:
        vals = [v for v in s.values() if isinstance(v, (int, float))]
        if any(v is None or (isinstance(v, float) and not math.isfinite(v)) for v in vals) or "null" in json.dumps(s):
            problems.append("a non-finite figure")
        m0, m1, lost = s["mass_initial_kg"], s["mass_final_kg"], s["mass_lost_open_boundary_kg"]
        if abs(m0 - m1 - lost) > 1e-12 * m0 or s["mass_grid_rel_error_max"] > 1e-12:
            problems.append("mass not conserved")
        if s["grid_N_min"] < 0 or s["grid_N_max"] > 1 + 1e-12 or s["grid_M_min_kg_m2"] < 0:
            problems.append("N or M out of bounds")
        bound = speed_bound(args)
        if s["max_ice_speed_m_s"] > 1.5 * bound:
            problems.append(f"ice speed {s['max_ice_speed_m_s']:.3f} above 1.5 x {bound:.3f} m/s")
        if s["status"] == "completed":
            outcome = "completed" if rc == 0 else f"completed but exit {rc}"
            if rc != 0:
                problems.append("non-zero exit after completing")
        else:
            outcome = "stopped cleanly" if rc == 91 and "retries" in out else f"stopped without a clear message (exit {rc})"
            if outcome != "stopped cleanly":
                problems.append(outcome)
    if problems:
        fails += 1
    steps = max(s["steps"], 1) if s else 1
    rows.append((name, outcome, s, steps, problems))
    print(f"{'FAIL' if problems else 'pass'}: {name}: {outcome}" + (f" ({'; '.join(problems)})" if problems else ""), flush=True)

mpi_lines = []
for name in MPI_CASES:
    args = dict(CASES)[name]
    ref = None
    for n in (1, 2, 3):
        rc, out, s = run(name, args, n)
        if s is None or s["status"] != "completed":
            mpi_lines.append(f"| {name} | {n} | did not complete | |")
            fails += 1
            continue
        figs = (s["max_mean_thickness_m"], s["kinetic_energy_J"], s["mean_u_m_s"])
        if ref is None:
            ref = figs
        d = max(abs(a - b) / max(abs(b), 1e-30) for a, b in zip(figs, ref))
        ok = d <= 1e-5
        fails += not ok
        mpi_lines.append(f"| {name} | {n} | {figs[0]:.6f} m, {figs[1]:.6e} J | {d:.1e} {'' if ok else '(FAIL: > 1e-5)'} |")
        print(f"{'pass' if ok else 'FAIL'}: {name} on {n} rank(s): max h, KE, mean u within {d:.1e} of 1 rank (<= 1e-5)", flush=True)

if out_md:
    with open(out_md, "w") as f:
        f.write("# Numerical stability on stiff and extreme cases\n\n")
        f.write("Regenerated by `/usr/bin/python3 tools/stability.py --write docs/stability.md` (about a minute on the development\n"
                "machine: Debian 12, 2 cores). Every case starts from the reference scene: a 8 km basin of 20 x 20 cells with closed\n"
                "walls, ice 0.2 m thick on its west half, a 15 m/s west wind, dt = 60 s, 1 h, JFNK, then changes what its name says.\n"
                "Checks: no NaN or Inf; mass conserved within 1e-12; 0 <= N <= N_max and M >= 0; the ice's speed (cells with\n"
                "N > 0.01) below 1.5 times the free-drift bound sqrt((|tau_a| + M g |slope|) / (rho_w C_w)) + |current| + |u0|;\n"
                "and the run either completed or stopped with a clear message and a non-zero exit.\n\n")
        f.write("| case | outcome | steps | Newton its/step | linear its/step | failed solves | mass error | max speed (m/s) | max h (m) | N range | checks |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|\n")
        for name, outcome, s, steps, problems in rows:
            if s is None:
                f.write(f"| {name} | {outcome} | | | | | | | | | {'; '.join(problems)} |\n")
                continue
            merr = max(abs(s['mass_initial_kg'] - s['mass_final_kg'] - s['mass_lost_open_boundary_kg']) / s['mass_initial_kg'],
                       s['mass_grid_rel_error_max'])
            f.write(f"| {name} | {outcome} | {s['steps']} | {s['snes_iterations'] / steps:.2f} | {s['ksp_iterations'] / steps:.1f} | "
                    f"{s['snes_failures']} | {merr:.1e} | {s['max_ice_speed_m_s']:.3f} | {s['max_mean_thickness_m']:.3f} | "
                    f"[{s['grid_N_min']:.3f}, {s['grid_N_max']:.3f}] | {'pass' if not problems else 'FAIL: ' + '; '.join(problems)} |\n")
        f.write("\n## The same stiff cases on 1, 2 and 3 ranks\n\n| case | ranks | max h, kinetic energy | largest relative difference from 1 rank |\n|---|---|---|---|\n")
        f.write("\n".join(mpi_lines) + "\n")
        f.write(FINDINGS)
    print("wrote", out_md)
print(f"{len(rows) - sum(1 for r in rows if r[4])} passed, {sum(1 for r in rows if r[4])} failed")
sys.exit(1 if fails else 0)
