#!/usr/bin/env python3
"""Stability suite: stiff and extreme cases, each run through icepic and checked automatically.

usage: tests/check-stability.py [ICEPIC] [--write docs/stability.md] [--quick]
Checks for every case: no NaN or Inf in the summary; mass conserved (initial = final + lost within
1e-12, grid against particles within 1e-12); 0 <= N <= N_max and M >= 0 on the grid; the ice's
speed below 1.5 times a free-drift bound; and either the run completed, or it stopped cleanly (a
exit status 91 (PETSC_ERR_NOT_CONVERGED), status solver_failure, a message naming the retries; or exit 77 naming
-check_courant_max and the step that would meet it). Exits non-zero if a check
fails. Stiff cases are also run on 1, 2 and 3 ranks and must agree.
"""
import json
import math
import os
import sys
import tempfile

import icepicrun

here = os.path.dirname(os.path.abspath(__file__))
icepic = next((a for a in sys.argv[1:] if not a.startswith("--") and not a.endswith(".md")), os.path.join(here, "..", "build", "icepic"))
out_md = sys.argv[sys.argv.index("--write") + 1] if "--write" in sys.argv else None
work = tempfile.mkdtemp(prefix="stability-")

BASE = ["-grid_nx", "20", "-grid_ny", "20", "-grid_lx", "8000", "-grid_ly", "8000", "-ice_init_box", "0,4000,0,8000", "-wind_speed", "15",
        "-ts_dt", "60", "-ts_max_time", "3600", "-output_fields", "0", "-icepic_quiet"]


MASKS = os.path.join(here, "..", "tests", "data")
CALM_WIND = "DATA:wind_calm_then_20.csv"  # tests/data: calm for an hour, then 20 m/s from the west


def mask_rows(kind):
    if kind == "channel":  # a channel two cells wide along x through land
        return [[0 if j in (9, 10) else 1 for i in range(20)] for j in range(20)]
    land = [[1 if i >= 16 else 0 for i in range(20)] for j in range(20)]  # a bay one cell wide cut into the east coast
    for i in range(16, 19):
        land[10][i] = 0
    return land


def mask_text(kind):
    return "# 0 sea, 1 land, north row first (tests/check-stability.py --harness writes this file)\n" + "".join(
        " ".join(map(str, row)) + "\n" for row in mask_rows(kind)[::-1])


# (slug, name, changes to the reference scene, speed bound in m/s or None for the free-drift bound)
CASES = [
    ("reference", "reference (Table 1)", [], None),
    ("zeta_1e9", "stiff: zeta_0 1e9", ["-ice_zeta_max", "1e9"], None),
    ("zeta_1e12", "stiff: zeta_0 1e12", ["-ice_zeta_max", "1e12"], None),
    ("ecc_1", "stiff: eccentricity 1", ["-ice_eccentricity", "1"], None),
    ("ecc_3", "stiff: eccentricity 3", ["-ice_eccentricity", "3"], None),
    ("jexp_30", "stiff: pressure exponent 30", ["-ice_pressure_exponent", "30"], None),
    ("zeta_1e12_tanh", "stiff: tanh cap, zeta_0 1e12", ["-ice_zeta_max", "1e12", "-ice_viscosity_cap", "tanh"], None),
    # the default solver before the primal-dual Newton method: JFNK on the Picard matrix, ILU(0), aij
    ("zeta_1e12_jfnk", "stiff: zeta_0 1e12, JFNK on the Picard matrix, ILU(0) (the default before)",
     ["-ice_zeta_max", "1e12", "-momentum_jacobian", "jfnk", "-pc_factor_levels", "0", "-momentum_mat_type", "aij"], None),
    ("zeta_1e12_tanh_newton_lu", "stiff: zeta_0 1e12, tanh cap, Newton matrix, LU",
     ["-ice_zeta_max", "1e12", "-ice_viscosity_cap", "tanh", "-momentum_jacobian", "newton", "-pc_type", "lu"], None),
    # the primal-dual Newton method with full steps: the min cap at 1e12 that Newton's own matrix cannot solve
    ("zeta_1e12_primaldual_lu", "stiff: zeta_0 1e12, primal-dual Newton, full steps, LU",
     ["-ice_zeta_max", "1e12", "-momentum_jacobian", "primaldual", "-snes_linesearch_type", "basic", "-pc_type", "lu"], None),
    ("zeta_1e12_tanh_primaldual_lu", "stiff: zeta_0 1e12, tanh cap, primal-dual Newton, full steps, LU",
     ["-ice_zeta_max", "1e12", "-ice_viscosity_cap", "tanh", "-momentum_jacobian", "primaldual", "-snes_linesearch_type", "basic",
      "-pc_type", "lu"], None),
    ("zeta_1e9_replacement", "stiff: zeta_0 1e9, replacement pressure", ["-ice_zeta_max", "1e9", "-ice_replacement_pressure"], None),
    ("zeta_1e12_replacement", "stiff: zeta_0 1e12, replacement pressure", ["-ice_zeta_max", "1e12", "-ice_replacement_pressure"], None),
    ("zeta_1e12_replacement_tanh_newton_lu", "stiff: zeta_0 1e12, replacement pressure, tanh cap, Newton matrix, LU",
     ["-ice_zeta_max", "1e12", "-ice_replacement_pressure", "-ice_viscosity_cap", "tanh", "-momentum_jacobian", "newton", "-pc_type", "lu"],
     None),
    # no wind: only the pressure gradient at the ice edge drives the ice; over one cell it is at most
    # P/dx = 0.27 N/m^2 here, a drift of sqrt(0.27 / (rho_w C_w)) = 0.24 m/s
    ("no_wind", "no wind: ice edge under its own pressure", ["-wind_speed", "0"], 0.37),
    ("no_wind_replacement", "no wind, replacement pressure: ice at rest stays at rest",
     ["-wind_speed", "0", "-ice_replacement_pressure", "-check_snes_its_max", "2"], 1e-6),
    # ice at rest and in balance is the exact solution; its residual is the rounding of a zero force, so each step must
    # converge at once on the absolute tolerance from the scene's forces (docs/momentum.md)
    ("calm", "calm: full cover at rest, no wind, no current", ["-ice_init_box", "0,8000,0,8000", "-wind_speed", "0", "-check_snes_its_max", "1"],
     1e-6),
    ("calm_replacement", "calm: full cover at rest, replacement pressure",
     ["-ice_init_box", "0,8000,0,8000", "-wind_speed", "0", "-ice_replacement_pressure", "-check_snes_its_max", "1"], 1e-6),
    ("calm_then_wind_calm", "calm hour of a wind file, full cover (then 20 m/s: the next case)",
     ["-ice_init_box", "0,8000,0,8000", "-wind_file", CALM_WIND, "-check_snes_its_max", "2"], 1e-6),
    # 20 m/s from the west: free drift sqrt(1.29 0.0015 400 / (1010 0.0045)) = 0.41 m/s
    ("calm_then_wind", "calm hour of a wind file, then 20 m/s, full cover", ["-ice_init_box", "0,8000,0,8000", "-wind_file", CALM_WIND,
                                                                              "-ts_max_time", "7200"], 1.5 * 0.412),
    ("nmax_wall", "N_max wall: full cover, 40 m/s", ["-ice_init_box", "0,8000,0,8000", "-wind_speed", "40"], None),
    ("thin_1mm", "thin ice: 1 mm", ["-ice_init_thickness", "0.001"], None),
    ("thin_1mm_mass_min_1e-3", "thin ice: 1 mm, minimum mass 1e-3 kg/m^2", ["-ice_init_thickness", "0.001", "-momentum_mass_min", "1e-3"], None),
    ("thin_1mm_dt_1_mass_min_1e-3", "thin ice: 1 mm, dt 1 s, minimum mass 1e-3 kg/m^2",
     ["-ice_init_thickness", "0.001", "-momentum_mass_min", "1e-3", "-ts_dt", "1", "-ts_max_time", "600"], None),
    ("mass_min_1e-3", "minimum mass 1e-3 kg/m^2", ["-momentum_mass_min", "1e-3"], None),
    ("mass_min_100", "minimum mass 100 kg/m^2", ["-momentum_mass_min", "100"], None),
    ("conc_0.01", "low concentration: 0.01", ["-ice_init_concentration", "0.01"], None),
    ("conc_0.2", "low concentration: 0.2", ["-ice_init_concentration", "0.2"], None),
    ("one_particle", "one particle per cell", ["-particles_per_cell", "1"], None),
    ("wind_40", "wind 40 m/s", ["-wind_speed", "40"], None),
    ("current_2", "current 2 m/s", ["-current_speed", "2", "-current_direction", "90"], None),
    ("coriolis_80n", "Coriolis at 80 N", ["-coriolis_f", "1.436e-4"], None),
    ("tilt_1e-4", "strong tilt: slope 1e-4", ["-tilt_type", "uniform", "-tilt_slope_x", "-1e-4"], None),
    ("dt_1", "dt 1 s", ["-ts_dt", "1", "-ts_max_time", "600"], None),
    ("dt_600", "dt 600 s", ["-ts_dt", "600", "-ts_max_time", "7200"], None),
    # the ice crosses 2.9 cells a step: the solver is tested without the Courant check, which refuses such a step
    ("dt_3600", "dt 3600 s (Courant check off)", ["-ts_dt", "3600", "-ts_max_time", "14400", "-check_courant_max", "0"], None),
    ("dt_3600_checked", "dt 3600 s, Courant check on", ["-ts_dt", "3600", "-ts_max_time", "14400"], None),
    ("channel", "channel two cells wide (land mask)", ["-grid_mask_file", "MASK:channel", "-ice_init_box", "0,2000,0,8000"], None),
    ("bay", "bay one cell wide (land mask)", ["-grid_mask_file", "MASK:bay", "-ice_init_box", "2000,6400,0,8000", "-wind_direction", "270"],
     None),
    ("corner_225", "corner: wind from 225", ["-ice_init_box", "0,8000,0,8000", "-wind_direction", "225"], None),
    ("wall_at_speed", "into the wall at speed: u0 1 m/s, 40 m/s", ["-momentum_u0", "1", "-wind_speed", "40", "-ice_init_box", "2000,8000,0,8000"],
     None),
    ("res_10m", "resolution 10 m", ["-grid_lx", "200", "-grid_ly", "200", "-ice_init_box", "0,100,0,200", "-ts_dt", "2", "-ts_max_time", "120"],
     None),
    ("res_10km", "resolution 10 km", ["-grid_lx", "200000", "-grid_ly", "200000", "-ice_init_box", "0,100000,0,200000", "-ts_dt", "3600",
                                      "-ts_max_time", "86400"], None),
]
MPI_CASES = ("zeta_1e9", "zeta_1e12", "zeta_1e12_replacement", "nmax_wall", "jexp_30", "calm")
# these stop by design (exit 91 after their retries): the suite requires a clean stop, the harness,
# whose scripts fail on any non-zero exit, leaves them out
STOPS = ("zeta_1e12_jfnk", "dt_3600_checked")
# the wind file's cases replace the reference's wind, which the harness's test set gives every case: tests/icepic.c
# runs them (calm_then_wind)
NO_HARNESS = ("calm_then_wind_calm", "calm_then_wind")


def opt(args, name, default):
    return float(args[args.index(name) + 1]) if name in args else default


def speed_bound(args, explicit):
    """1.5 times the free drift under wind, current and tilt, sqrt((|tau_a| + M g |slope|) / (rho_w C_w))
    + |current| + |u0|, unless the case gives its own bound."""
    if explicit is not None:
        return explicit
    wind = opt(args, "-wind_speed", 15)
    tau = 1.29 * 0.0015 * wind * wind
    M = 910 * opt(args, "-ice_init_thickness", 0.2) * max(opt(args, "-ice_init_concentration", 1.0), 1.0)
    # at the N_max wall the ice thickens: bound the tilt force by the thickest ice the mass allows
    tilt = M * 9.81 * abs(opt(args, "-tilt_slope_x", 0.0)) * 10
    return 1.5 * (math.sqrt((tau + tilt) / (1010 * 0.0045)) + opt(args, "-current_speed", 0) + abs(opt(args, "-momentum_u0", 0)))


def case_args(args, bound, maskdir):
    base = BASE
    if "-wind_file" in args:  # the file replaces the uniform wind
        k = BASE.index("-wind_speed")
        base = BASE[:k] + BASE[k + 2:]
    real = [os.path.join(maskdir, a[5:] + ".txt") if a.startswith("MASK:") else os.path.join(maskdir, a[5:]) if a.startswith("DATA:") else a
            for a in args]
    return [*base, *real, "-check_speed_max", f"{bound:.4g}"]


def run(args, bound, n=1):
    r = icepicrun.launch(icepic, n, case_args(args, bound, MASKS), os.path.join(work, "case"), keep_summary=False)
    return r.rc, r.out, r.summary


def wrap(prefix, words, indent):
    """Option lines of a TEST block, an option and its value kept together."""
    groups, lines, line = [], [], prefix
    for w in words:
        if w.startswith("-") and not w[1:2].isdigit() or not groups:
            groups.append(w)
        else:
            groups[-1] += " " + w
    for g in groups:
        if len(line) + len(g) + 1 > 110 and line != prefix:
            lines.append(line)
            line = prefix
        line += " " + g
    return lines + [line]


def harness_text():
    """tests/stability.c: one harness test per case that completes, its checks enforced by the program."""
    out = ["/* Harness runs of the stability suite, one per case (no code: the executable is src/main.c).",
           " * Written by tests/check-stability.py --harness; edit the cases there. Each run enforces its checks itself:",
           " * mass to 1e-12 and the grid bounds every step (exit 77), finite fields (exit 72), the ice speed",
           " * below -check_speed_max (exit 77), and a momentum solve that converges or is retried (exit 91).",
           " * The cases that stop by design (" + ", ".join(STOPS) + ") are checked by the suite only. */",
           "", "/*TEST", "", "  testset:", *wrap("    args:", BASE, 4), ""]
    for slug, name, args, bound in CASES:
        if slug in STOPS or slug in NO_HARNESS:
            continue
        words = case_args(args, speed_bound(args, bound), "${srcdir}/data")[len(BASE):]
        out += ["    # " + name, "    test:", f"      suffix: {slug.replace('.', '_').replace('-', '_')}"]
        if slug in MPI_CASES:
            out.append("      nsize: {{1 2 3}separate output}")
        out += wrap("      args:", words + ["-output_prefix", f"stability_{slug}"], 6) + [""]
    out += ["TEST*/", ""]
    return "\n".join(out)


if "--harness" in sys.argv or "--harness-check" in sys.argv:
    files = {os.path.join(here, "..", "tests", "stability.c"): harness_text(),
             **{os.path.join(MASKS, k + ".txt"): mask_text(k) for k in ("channel", "bay")}}
    stale = [f for f, t in files.items() if not os.path.exists(f) or open(f).read() != t]
    if "--harness-check" in sys.argv:
        for f in stale:
            print(f"stale: {os.path.relpath(f)} differs from what tests/check-stability.py --harness writes")
        sys.exit(1 if stale else 0)
    os.makedirs(MASKS, exist_ok=True)
    for f in stale:
        open(f, "w").write(files[f])
        print("wrote", os.path.relpath(f))
    sys.exit(0)

FINDINGS = """
## What fails, and what holds

- Every case completes with the default solver (the primal-dual Newton method with full steps, GMRES,
  additive Schwarz with IcePIC's blocks of 4 nodes of overlap and ILU(1), the matrix in 2 x 2 blocks;
  docs/momentum.md), zeta_0 = 1e12 with the min cap, the tanh cap and the replacement pressure
  included, on 1, 2 and 3 ranks, with no failed solve. The default before (JFNK on the Picard matrix,
  ILU(0)) stops at the first step there, at dt = 60 s and at each of four halvings (the row "the
  default before"): the Picard matrix is too far from the Jacobian when the viscosity spans twelve
  orders of magnitude.
- Hand-chosen solvers: the tanh cap with the hand-written Newton matrix and LU completes with 3 failed
  solves retried at smaller steps; the primal-dual method with LU completes with none, and 47 of the
  60 steps of its min-cap case used to end on the step-length test near round-off; they now end on
  the absolute tolerance from the scene's forces.
- Ice at rest converges at once. A step is solved when its residual is below -snes_rtol times its
  initial residual or times the force on the ice at rest, or below the rounding of its terms
  (docs/momentum.md): a full cover at rest takes 0 nonlinear iterations a step, with or without the
  replacement pressure, as does the ice edge held at rest by the replacement pressure (32.4 a step
  before) and the calm hour of a wind file; when the wind then blows 20 m/s the solve follows it.
- A time step at which particles would cross more than a cell is sub-stepped
  (-particles_courant_max, default one cell): at dt = 3600 s the ice drifts at up to 0.31 m/s, 2.8 cells
  of 400 m a step, and with the Courant check off the case holds. By default such a step is refused
  (-check_courant_max 1): the momentum step uses the pressure of the step's start, so ice crossing
  more than a cell in one step piles up unopposed; the refusal names the step that would meet the
  bound (1260 s here).
- Replacement pressure (-ice_replacement_pressure, P_r = 2 zeta Delta in the stress; Kreyscher et
  al. 2000): with no wind the ice edge creeps outwards at 0.059 m/s under P and stays at rest under
  P_r. With the primal-dual method it costs little more than P (zeta_0 = 1e12: 6.55 against 5.97
  Newton iterations a step); with the tanh cap, the Newton matrix and LU it costs 16.0 instead of
  11.2 and 8 failed solves instead of 3. It stays an option, off by default, as the paper does not
  use it.
- Minimum mass (-momentum_mass_min, default 1 kg/m^2): from 1e-3 to 100 kg/m^2 it changes neither
  the outcome nor the maximum speed (0.315 m/s) of the reference scene, nor the 1 mm ice at dt = 60 s
  or 1 s: with water drag rho_w C_w |u| of about 1.4 kg/(m^2 s) against M/dt = 0.9 kg/(m^2 s) for
  1 mm ice at dt = 1 s, the drag, not the inertia, keeps open-water faces well posed.
- At concentration 0.01 no cell holds more than 1 % ice, so the ice speed (cells with N > 0.01)
  is 0 and the face speed (0.303 m/s, the free drift) carries the speed check.
- Every run also holds its own speed bound (-check_speed_factor, 2 free drifts of the run's forcing
  by default) and refuses a theta method whose step cannot damp the stiffest mode (-check_ringing);
  no case here needed either.
"""

rows, fails = [], 0
for slug, name, args, explicit in CASES:
    bound = speed_bound(args, explicit)
    rc, out, s = run(args, bound)
    problems = []
    if s is None:
        problems.append("no summary written")
        outcome = f"exit {rc}: " + next((l for l in out.splitlines() if "ERROR" in l and "----" not in l and "Error Message" not in l), "no message")[:100]
    else:
        vals = [v for v in s.values() if isinstance(v, (int, float))]
        if any(v is None or (isinstance(v, float) and not math.isfinite(v)) for v in vals) or "null" in json.dumps(s):
            problems.append("a non-finite figure")
        m0, m1, lost = s["mass_initial_kg"], s["mass_final_kg"], s["mass_lost_open_boundary_kg"]
        if abs(m0 - m1 - lost) > 1e-12 * m0 or s["mass_grid_rel_error_max"] > 1e-12:
            problems.append("mass not conserved")
        if s["grid_N_min"] < 0 or s["grid_N_max"] > 1 + 1e-12 or s["grid_M_min_kg_m2"] < 0:
            problems.append("N or M out of bounds")
        if max(s["max_ice_speed_m_s"], s["max_speed_m_s"]) > bound:
            problems.append(f"speed {s['max_speed_m_s']:.3f} above {bound:.3g} m/s")
        if s["status"] == "completed":
            outcome = "completed" if rc == 0 else f"completed but exit {rc}"
            if rc != 0:
                problems.append("non-zero exit after completing")
        else:
            if rc == 91 and "retries" in out:
                outcome = "stopped cleanly"
            elif rc == 77 and "-check_courant_max" in out and "Shorten -ts_dt" in out:
                outcome = "stopped cleanly: the ice Courant number exceeds -check_courant_max"
            else:
                outcome = f"stopped without a clear message (exit {rc})"
            if not outcome.startswith("stopped cleanly"):
                problems.append(outcome)
    if problems:
        fails += 1
    steps = max(s["steps"], 1) if s else 1
    rows.append((name, outcome, s, steps, problems, bound))
    print(f"{'FAIL' if problems else 'pass'}: {name}: {outcome}" + (f" ({'; '.join(problems)})" if problems else ""), flush=True)

mpi_lines = []
for slug, name, args, explicit in CASES:
    if slug not in MPI_CASES:
        continue
    ref = None
    for n in (1, 2, 3):
        rc, out, s = run(args, speed_bound(args, explicit), n)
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
        f.write("Regenerated by `/usr/bin/python3 tests/check-stability.py --write docs/stability.md` (about a minute on the development\n"
                "machine: Debian 12, 2 cores). Every case starts from the reference scene: a 8 km basin of 20 x 20 cells with closed\n"
                "walls, ice 0.2 m thick on its west half, a 15 m/s west wind, dt = 60 s, 1 h, the default solver, then changes what its\n"
                "name says. Newton its/step are nonlinear iterations a step, linear its/step GMRES iterations a step.\n"
                "Checks: no NaN or Inf; mass conserved within 1e-12; 0 <= N <= N_max and M >= 0; the ice's speed (cells with\n"
                "N > 0.01) and every face's speed below the case's bound, 1.5 times the free drift sqrt((|tau_a| + M g |slope|) / (rho_w C_w)) + |current|\n"
                "+ |u0| unless the case names its own; and the run either completed or stopped with a clear message and exit\n"
                "status 91 (or 77 for a step refused by -check_courant_max). The program enforces these itself (mass and bounds every step, -check_speed_max, and for the calm\n"
                "cases at most 1 or 2 nonlinear iterations a step, -check_snes_its_max), so each case that completes is also a\n"
                "harness test (tests/stability.c, written by `tests/check-stability.py --harness`; the wind file's cases are\n"
                "tests/icepic.c's calm_then_wind); the case that stops by design, the default before on zeta_0 = 1e12, is\n"
                "checked here only.\n\n")
        f.write("| case | outcome | steps | Newton its/step | linear its/step | failed solves | mass error | max speed, ice and any face (m/s) | speed bound (m/s) | max h (m) | N range | checks |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for name, outcome, s, steps, problems, bound in rows:
            if s is None:
                f.write(f"| {name} | {outcome} | | | | | | | {bound:.3g} | | | {'; '.join(problems)} |\n")
                continue
            merr = max(abs(s['mass_initial_kg'] - s['mass_final_kg'] - s['mass_lost_open_boundary_kg']) / s['mass_initial_kg'],
                       s['mass_grid_rel_error_max'])
            f.write(f"| {name} | {outcome} | {s['steps']} | {s['snes_iterations'] / steps:.2f} | {s['ksp_iterations'] / steps:.1f} | "
                    f"{s['snes_failures']} | {merr:.1e} | {s['max_ice_speed_m_s']:.3g}, {s['max_speed_m_s']:.3g} | {bound:.3g} | {s['max_mean_thickness_m']:.3f} | "
                    f"[{s['grid_N_min']:.3f}, {s['grid_N_max']:.3f}] | {'pass' if not problems else 'FAIL: ' + '; '.join(problems)} |\n")
        f.write("\n## The same stiff cases on 1, 2 and 3 ranks\n\n| case | ranks | max h, kinetic energy | largest relative difference from 1 rank |\n|---|---|---|---|\n")
        f.write("\n".join(mpi_lines) + "\n")
        f.write(FINDINGS)
    print("wrote", out_md)
print(f"{len(rows) - sum(1 for r in rows if r[4])} passed, {sum(1 for r in rows if r[4])} failed")
sys.exit(1 if fails else 0)
