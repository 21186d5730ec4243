#!/usr/bin/env python3
"""Verification of the momentum solver against analytic solutions, through whole runs of icepic.

usage: check-momentum.py ICEPIC WORKDIR CHECK
CHECK is one of:
  freedrift  steady free drift with Coriolis: |V| solves c^2 s^4 + M^2 f^2 s^2 - |tau_a|^2 = 0 and V
             lies theta = atan(M f / (c s)) to the right of the wind stress, within 1e-6
  inertial   no drag, no stress: per-step amplitude and phase of backward Euler (1/|1 + i f dt|,
             atan(f dt)) and Crank-Nicolson (1, 2 atan(f dt / 2)), the period 2 pi / f, and the
             temporal order of each (1 and 2)
  split      the paper's two half steps (-momentum_scheme split, Sec. 3.2) on the inertial oscillation: each step is
             v' = v - (dt/2) f u, u' = u + (dt/2) f v' (U implicit, V explicit), then u'' = u' + (dt/2) f v',
             v'' = v' - (dt/2) f u'' (V implicit, U explicit); after one period u + iv matches that recurrence within
             1e-9 on 1 and 2 ranks, its temporal order is 2, and its amplitude stays within 1e-8 of u0
  jacobian   -snes_test_jacobian: the hand-written Picard matrix is the exact Jacobian of a linear problem
             and the Newton matrix agrees with finite differences for plastic ice (caps, advection,
             replacement pressure, concentration-scaled drag, the smooth Delta floor, Hibler's strength
             with snow)
  primaldual the primal-dual Newton method (-momentum_jacobian primaldual) reaches the solution Newton's
             method reaches, on 1 and 2 ranks alike, and on the first hours of box2001 in fewer iterations
             with full steps than Newton with backtracking
  storage    (the bands of ILU fill by column that the scene's rule replaced stand in for the scene below; the rule
             itself gives their Newton iterations and solution)
             the momentum matrix stored in 2 x 2 blocks (-momentum_mat_type baij, box2001's scene) and
             in points (aij) gives the same Newton iterations and solution on the first hours of box2001
             on 1 and 2 ranks,
             and the scene's solver (additive Schwarz, ILU blocks) gives it on 2 ranks too, in fewer GMRES
             iterations with the ranks in bands of columns (-grid_partition x) than in PETSc's layout, and with
             each rank's block in grid order (-momentum_asm_overlap) in less factorisation work than PETSc's
             block of the same overlap, for the same GMRES iterations; the scene's bands of ILU fill (ILU(0)
             where the ice is weak, ILU(2), ILU(4) where it is strong, -momentum_asm_band_levels) give one ILU(4)
             block's Newton iterations and solution in at most half its factorisation work; keeping a
             step's last factorisation for the next step's first iteration (-momentum_pc_carry) saves one
             factorisation a step, keeping them for iterations already below -momentum_pc_keep_rtol of the
             step's initial residual saves exactly those, and neither changes the solution; those iterations
             take the matrix's action from differences of the residual (-momentum_mf_kept), with the same
             solution and about the same iterations as when they assemble it
  mms        manufactured solutions: spatial order of the VP operator in the viscous and plastic regimes
  bounds     the speed bound and the ringing check: backward Euler stays under the bound, Crank-Nicolson is refused
             where its step cannot damp the stiffest mode, and without that check the bound cuts its steps; an
             unstable theta stops with status speed_bound_exceeded
  multigrid  geometric multigrid on the staggered grid (-pc_type mg, IcePIC's C-grid transfers with the land mask) on
             a 32 x 32 coast with an island, a headland and two open sides: on 1 and 2 ranks the solution of the
             default solver (velocities within 1e-7 of the largest, the ice that leaves within 1e-6), in at most
             1.5 GMRES iterations a Newton iteration on 1 rank and fewer than the default's and PETSc's DMDA transfers
  inner      FAS and nonlinear preconditioners (-npc_snes_type newtonls under anderson, ngs under Newton) and
             Eisenstat-Walker forcing (-snes_ksp_ew: fewer linear iterations) complete
             the basin on 1 and 2 ranks within 1e-6 of the default's kinetic energy, with their inner iterations
             counted in the summary's totals
  blocks     the default solver's blocks (IcePIC's block ILU, made at the first solve) take their -sub_pc_bandilu_*
             options on box2001's first hour, 1 and 2 ranks: -sub_pc_bandilu_level 2 and 0 give fewer and more GMRES
             iterations than the default's level 1, -sub_pc_bandilu_auto_tol alone keeps level 1 as its cap (more
             fill, so fewer iterations than level 0), the kinetic energy the same within 1e-8; -help lists them with
             the default's level; with bands of fill (-momentum_asm_band_levels) a -sub_pc_bandilu_level is refused
  mevp       the modified EVP iteration (-momentum_solver mevp) on the multigrid check's coast (land, an island, two open
             sides), one step, and the adaptive one (aevp) on that coast with strong ice and a 600 s step: each one's
             distance to the implicit step solved to 1e-12 falls as its subcycles grow (mevp 500, 2000, 5000; aevp
             1000, 5000, 20000) and is within 1e-6 of the largest velocity at the most; the step's implicit VP residual
             in the summary falls with it; 2 ranks give 1 rank's velocities within 1e-12; aEVP's largest alpha is above
             its floor and scales as ctilde sqrt(c); on the ridging test (open water beside the ice) 50 aEVP subcycles end
             every step within 1e-3 of its drive from the VP solution, beta taking the drag's bound, and the summary
             gives each step's VP residual with its end time; mEVP's steps left
             above their drive on box2001 are counted and warned of; a run restarted halfway from its checkpoint (which holds the relaxed
             stresses and the steps' VP residuals) ends bitwise where the continuous run ends on 1 rank, its summary's
             per-step series the continuous run's, and within 1e-12 on 2; bad values and the
             split scheme are refused naming the option
  guess      each step's first iterate (-momentum_initial_guess): on the ridging test at the paper's 9 s step the
             extrapolated one (auto and extrapolate) takes every step after the first from it and at most 0.8 times
             the Newton iterations of the last velocity (last, the default), on 1 and 2 ranks, ending within 1e-7 of its
             velocities (each step is solved to 1e-8 of its drive: the two differ at that level); on box2001's first
             day auto takes at most 5 % more Newton iterations than last and fewer than always extrapolating; the split scheme never extrapolates; a restart from a checkpoint continues the
             extrapolation bitwise (1 rank); a bad value is refused naming the option
  carry      a step's first Newton iteration keeps the last factorisation (-momentum_pc_carry, the default) while the
             extra GMRES iterations the kept factors cost stay below a rebuild's cost in flops: on the ridging test at the
             paper's 9 s step (one Newton iteration a step, where kept factors age) it takes fewer momentum flops than
             rebuilding at every iteration and than keeping them always, fewer GMRES iterations than keeping them
             always and fewer factorisations than never keeping them, on 1 and 2 ranks; on box2001's first 6 h it keeps
             every step's first factorisation at no extra GMRES iteration; the ridge and velocities are those of fresh
             factors within the solve's tolerance; a bad -momentum_pc_carry_cost is refused naming the option, and a
             -snes_lag_preconditioner alone turns the carry off
  retry      a step whose nonlinear solve fails is retried with a smaller step; when retries run
             out the run stops with a clear message, a non-zero exit and its last state written
The scenes are uniform with open sides all round, so the discrete solution is uniform too.
"""
import math
import os
import re
import sys

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic, work, check = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
UNIFORM = ["-grid_nx", "8", "-grid_ny", "8", "-grid_lx", "8000", "-grid_ly", "8000", "-grid_west", "open", "-grid_east", "open",
           "-grid_south", "open", "-grid_north", "open", "-transport", "none", "-ice_init_thickness", "1.0", "-output_fields", "0",
           "-snes_rtol", "1e-14", "-snes_atol", "1e-14", "-ksp_rtol", "1e-14"]


def run(n, name, *args, expect_fail=False, base=UNIFORM):
    return icepicrun.run(icepic, n, os.path.join(work, name), [*base, *args], expect_fail=expect_fail)


def coast_scene(max_time):
    """A 32 x 32 coast with an island, a headland and open east and south sides (tests/data/coast_open.txt)"""
    here = os.path.dirname(os.path.abspath(__file__))
    return ["-options_file", os.path.join(here, "..", "options", "basin.opts"), "-grid_nx", "32", "-grid_ny", "32",
            "-grid_mask_file", os.path.join(here, "data", "coast_open.txt"), "-grid_east", "open", "-grid_south", "open",
            "-ice_init_box", "0,16000,0,16000", "-wind_direction", "315", "-ts_max_time", str(max_time),
            "-output_interval", str(min(max_time, 1800))]


def fields(name):
    """The last output step's face velocities U, V of run name"""
    import icepic_read
    out = icepic_read.open_run(os.path.join(work, name))
    return out.field("U", -1), out.field("V", -1)


def box2001_tuned():
    """box2001's physics and the solver tuned for it (options/solvers/asm-bandilu.opts) as one file, whose solver
    lines the checks below edit"""
    top = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "options")
    path = os.path.join(work, "box2001-tuned.opts")
    with open(path, "w") as g:
        for f in ("box2001.opts", os.path.join("solvers", "asm-bandilu.opts")):
            g.write(open(os.path.join(top, f)).read())
    return path


if check == "freedrift":
    rho_a, Ca, rho_w, Cw, rho_i, h, f, wind = 1.29, 0.0015, 1010.0, 0.0045, 910.0, 1.0, 1.4e-4, 10.0
    tau = rho_a * Ca * wind * wind
    M, c = rho_i * h, rho_w * Cw
    s2 = (-(M * f) ** 2 + math.sqrt((M * f) ** 4 + 4 * c * c * tau * tau)) / (2 * c * c)
    s = math.sqrt(s2)
    theta = math.atan(M * f / (c * s))
    for n in (1, 2):
        for wd in (270, 200):
            r, _ = run(n, f"freedrift_n{n}_{wd}", "-wind_speed", str(wind), "-wind_direction", str(wd), "-wind_relative", "false",
                       "-coriolis_f", str(f), "-ts_dt", "3600", "-ts_max_time", str(3600 * 60))
            u, v = r["mean_u_m_s"], r["mean_v_m_s"]
            speed = math.hypot(u, v)
            a = math.radians(wd)
            tx, ty = -math.sin(a), -math.cos(a)  # where the wind stress points
            right = math.atan2(tx * v - ty * u, tx * u + ty * v)  # angle from the stress to V, counter-clockwise
            check_that(abs(speed / s - 1) <= 1e-6, f"{n} rank(s), wind from {wd}: speed {speed:.9f} m/s, analytic {s:.9f} "
                       f"(relative error {abs(speed / s - 1):.1e} <= 1e-6)")
            check_that(abs(-right / theta - 1) <= 1e-6, f"{n} rank(s), wind from {wd}: turning angle {math.degrees(-right):.6f} deg to the "
                       f"right, analytic {math.degrees(theta):.6f} (relative error {abs(-right / theta - 1):.1e} <= 1e-6)")
    # CICE's convention: the stresses scaled by the concentration A. With the wind's alone scaled the
    # balance is that of A tau_a and a mass A M; with both, A cancels and the full-cover drift returns.
    A = 0.5
    for flags, tau_s, c_s in ((["-air_drag_concentration"], A * tau, c), (["-air_drag_concentration", "-water_drag_concentration"],
                                                                          A * tau, A * c)):
        Ms = A * M
        q = (-(Ms * f) ** 2 + math.sqrt((Ms * f) ** 4 + 4 * c_s * c_s * tau_s * tau_s)) / (2 * c_s * c_s)
        r, _ = run(1, f"freedrift_conc_{len(flags)}", "-wind_speed", str(wind), "-wind_relative", "false", "-coriolis_f", str(f),
                   "-ice_init_concentration", str(A), *flags, "-ts_dt", "3600", "-ts_max_time", str(3600 * 60))
        speed = math.hypot(r["mean_u_m_s"], r["mean_v_m_s"])
        check_that(abs(speed / math.sqrt(q) - 1) <= 1e-6, f"concentration {A}, {' '.join(flags)}: speed {speed:.9f} m/s, analytic "
                   f"{math.sqrt(q):.9f} (relative error {abs(speed / math.sqrt(q) - 1):.1e} <= 1e-6)")

elif check == "inertial":
    f, u0 = 1.4e-4, 0.1
    period = 2 * math.pi / f
    common = ["-wind_speed", "0", "-air_drag", "0", "-water_drag", "0", "-coriolis_f", str(f), "-momentum_u0", str(u0), "-ice_zeta_max", "1e-20"]
    for ts, label in ((["-ts_type", "beuler"], "backward Euler"), (["-ts_type", "theta", "-ts_theta_theta", "0.5"], "Crank-Nicolson")):
        errs = []
        # backward Euler leaves its pre-asymptotic range (7 % error a period) only above 256 steps a period
        for k, nsteps in enumerate((256, 512, 1024) if ts[1] == "beuler" else (64, 128, 256)):
            dt = period / nsteps
            r, _ = run(1 + (k % 2), f"inertial_{ts[1]}_{nsteps}", *common, *ts, "-ts_dt", repr(dt), "-ts_max_time", repr(period),
                       "-ts_max_steps", str(nsteps))
            w = complex(r["mean_u_m_s"], r["mean_v_m_s"]) / u0
            if ts[1] == "beuler":
                g = 1 / complex(1, f * dt)
            else:
                g = complex(1, -f * dt / 2) / complex(1, f * dt / 2)
            exact_discrete = g ** nsteps
            amp_step = abs(w) ** (1 / nsteps)
            check_that(abs(w - exact_discrete) <= 1e-9, f"{label}, {nsteps} steps a period: after one period u + iv = {w:.9f} "
                       f"against the scheme's exact {exact_discrete:.9f}")
            check_that(abs(amp_step - abs(g)) <= 1e-10, f"{label}: amplitude factor per step {amp_step:.12f}, analytic {abs(g):.12f}")
            errs.append(abs(w - 1.0))  # the exact solution returns to u0 after one period 2 pi / f
        order = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
        want = 1 if ts[1] == "beuler" else 2
        check_that(all(abs(o - want) < 0.1 for o in order), f"{label}: temporal order {order[0]:.3f}, {order[1]:.3f} (expected {want})")
        if ts[1] != "beuler":
            # the numerical period of Crank-Nicolson: 2 pi dt / (2 atan(f dt / 2)), which tends to 2 pi / f
            dt = period / 256
            pnum = 2 * math.pi * dt / (2 * math.atan(f * dt / 2))
            check_that(abs(pnum / period - 1) < 1e-4, f"Crank-Nicolson period at 256 steps {pnum:.1f} s against 2 pi/f = {period:.1f} s")

elif check == "split":
    f, u0 = 1.4e-4, 0.1
    period = 2 * math.pi / f
    common = ["-wind_speed", "0", "-air_drag", "0", "-water_drag", "0", "-coriolis_f", str(f), "-momentum_u0", str(u0),
              "-ice_zeta_max", "1e-20", "-momentum_scheme", "split"]
    errs = []
    for k, nsteps in enumerate((64, 128, 256)):
        dt = period / nsteps
        r, _ = run(1 + (k % 2), f"split_{nsteps}", *common, "-ts_dt", repr(dt), "-ts_max_time", repr(period),
                   "-ts_max_steps", str(nsteps))
        w = complex(r["mean_u_m_s"], r["mean_v_m_s"]) / u0
        h, u, v = dt / 2, 1.0, 0.0
        for _ in range(nsteps):
            v -= h * f * u
            u += h * f * v
            u += h * f * v
            v -= h * f * u
        exact_discrete = complex(u, v)
        check_that(abs(w - exact_discrete) <= 1e-9, f"split, {nsteps} steps a period ({1 + k % 2} rank(s)): after one period "
                   f"u + iv = {w:.12f} against the scheme's exact {exact_discrete:.12f}")
        check_that(abs(abs(w) - 1) <= 1e-8, f"split, {nsteps} steps a period: amplitude {abs(w):.12f} (the scheme keeps it)")
        check_that(r["steps"] == nsteps, f"split, {nsteps} steps a period: {r['steps']} steps of two halves each")
        errs.append(abs(w - 1.0))
    order = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    check_that(all(abs(o - 2) < 0.1 for o in order), f"split: temporal order {order[0]:.3f}, {order[1]:.3f} (expected 2)")

elif check == "multigrid":
    coast = coast_scene(1800)

    ref, _ = run(1, "mg_default", base=coast)
    Ur, Vr = fields("mg_default")
    scale = max(abs(Ur).max(), abs(Vr).max())
    check_that(ref["mass_lost_open_boundary_kg"] > 0, f"the ice leaves through the open sides "
               f"({ref['mass_lost_open_boundary_kg']:.4e} kg with the default solver)")
    runs = {}
    for n, name, extra in [(1, "mg_1", []), (2, "mg_2", []), (1, "mg_dmda", ["-momentum_mg_transfer", "dmda"])]:
        s, out = run(n, name, "-pc_type", "mg", "-ksp_view", *extra, base=coast)
        runs[name] = s
        U, V = fields(name)
        d = max(abs(U - Ur).max(), abs(V - Vr).max()) / scale
        dm = abs(s["mass_lost_open_boundary_kg"] / ref["mass_lost_open_boundary_kg"] - 1)
        check_that(d <= 1e-7 and dm <= 1e-6, f"{name} ({n} rank(s)): velocities within {d:.1e} of the largest (<= 1e-7) and "
                   f"the ice that leaves within {dm:.1e} (<= 1e-6) of the default solver's")
        check_that(abs(s["mass_final_kg"] + s["mass_lost_open_boundary_kg"] - s["mass_initial_kg"]) <= 1e-12 * s["mass_initial_kg"],
                   f"{name}: the ice mass is kept, less what leaves")
        if name == "mg_1":
            check_that("type: mg" in out and "levels=4" in out and "galerkin" in out.lower() and "type: richardson" in out,
                       "mg_1: 4 levels (32, 16, 8, 4 cells a side), Galerkin coarse operators, Richardson smoothers (-ksp_view)")
    its = {k: v["ksp_iterations"] / v["snes_iterations"] for k, v in runs.items()}
    its["default"] = ref["ksp_iterations"] / ref["snes_iterations"]
    check_that(its["mg_1"] <= 1.5, f"1 rank: {its['mg_1']:.2f} GMRES iterations a Newton iteration with multigrid (<= 1.5)")
    check_that(its["mg_1"] < its["default"] and its["mg_2"] < its["default"],
               f"multigrid's GMRES iterations a Newton iteration, {its['mg_1']:.2f} (1 rank) and {its['mg_2']:.2f} (2 ranks), "
               f"below the default's {its['default']:.2f}")
    check_that(its["mg_1"] <= its["mg_dmda"], f"the C-grid transfers need at most the GMRES iterations of PETSc's DMDA "
               f"interpolation: {its['mg_1']:.2f} against {its['mg_dmda']:.2f}")
    # a level count the grid cannot coarsen to is refused, naming the option
    _, out = run(1, "mg_levels_bad", "-pc_type", "mg", "-pc_mg_levels", "5", expect_fail=True, base=coast)
    check_that("-pc_mg_levels 5" in out and "at most 4 levels" in out, "-pc_mg_levels 5 on 32 x 32 cells is refused, naming it")

elif check == "mevp":
    import numpy as np
    # mEVP on the coast; aEVP on the same coast with strong ice and a long step, where its local alpha = beta ranges
    # from the floor (5) in weak ice to about 400 in the strongest
    STIFF = ["-ts_dt", "600", "-transport", "none", "-ice_init_thickness", "1", "-ice_strength_pstar", "2.75e4", "-wind_speed", "20",
             "-ice_zeta_max", "1e20", "-ice_delta_min", "2e-7", "-snes_max_it", "100"]
    SOLVERS = {"mevp": (coast_scene(60), (500, 2000, 5000)), "aevp": (coast_scene(600) + STIFF, (1000, 5000, 20000))}
    for solver, (scene, subcycles) in SOLVERS.items():
        run(1, f"newton_{solver}", "-snes_rtol", "1e-12", base=scene)
        Ur, Vr = fields(f"newton_{solver}")
        scale = max(abs(Ur).max(), abs(Vr).max())
        dist, res = {}, {}
        for n in subcycles:
            s, _ = run(1, f"{solver}_{n}", "-momentum_solver", solver, "-momentum_evp_subcycles", str(n), base=scene)
            U, V = fields(f"{solver}_{n}")
            dist[n] = max(abs(U - Ur).max(), abs(V - Vr).max()) / scale
            res[n] = s["evp_vp_residual_rel_max"]
            print(f"info: {solver}, {n} subcycles: velocities within {dist[n]:.3e} of the implicit step's largest, its VP "
                  f"residual {res[n]:.3e} of the drive{', alpha up to %.1f' % s['aevp_alpha_max'] if solver == 'aevp' else ''}",
                  flush=True)
        a, b, c = subcycles
        check_that(dist[a] > dist[b] > dist[c] and res[a] > res[b] > res[c],
                   f"{solver}'s distance to the implicit step and its VP residual fall as the subcycles grow {subcycles}")
        check_that(dist[c] <= 1e-6, f"{solver}, {c} subcycles: velocities within {dist[c]:.2e} of the implicit step's largest (<= 1e-6)")
        run(2, f"{solver}_{c}_n2", "-momentum_solver", solver, "-momentum_evp_subcycles", str(c), base=scene)
        U1, V1 = fields(f"{solver}_{c}")
        U2, V2 = fields(f"{solver}_{c}_n2")
        d12 = max(abs(U2 - U1).max(), abs(V2 - V1).max()) / scale
        check_that(d12 <= 1e-12, f"2 ranks give 1 rank's {solver} velocities within {d12:.1e} of the largest (<= 1e-12)")
    # aEVP on the ridging test (16 h, ice against a wall beside open water): with beta at least the drag's bound
    # c_w dt / M, open water's light skin settles, and every step ends at the VP solution (before that bound: 126
    # times the drive, the skin swinging about its free drift)
    here = os.path.dirname(os.path.abspath(__file__))
    ridging = ["-options_file", os.path.join(here, "..", "options", "ridging.opts"), "-grid_nx", "50", "-grid_ny", "50", "-kernel_h0",
               "250", "-ts_dt", "300", "-momentum_jacobian", "jfnk", "-output_particles", "false", "-output_interval", "0"]
    s, _ = run(1, "aevp_ridging", "-momentum_solver", "aevp", "-momentum_evp_subcycles", "50", base=ridging)
    steps, ends = s["evp_vp_residual_rel_steps"], s["evp_step_end_time_s"]  # the summary's series, a value a step
    check_that(len(steps) == len(ends) == s["steps"] and max(steps) == s["evp_vp_residual_rel_max"] and
               steps[-1] == s["evp_vp_residual_rel_last"] and ends[-1] == s["simulated_time_s"] and all(np.diff(ends) > 0),
               f"aEVP on the ridging test: the summary gives each of its {s['steps']} steps' VP residual, the largest "
               f"{max(steps):.2e} at t = {ends[int(np.argmax(steps))]:.0f} s")
    check_that(s["evp_vp_residual_rel_max"] <= 1e-3 and s["aevp_beta_max"] > s["aevp_alpha_max"],
               f"aEVP, 50 subcycles, on the ridging test: every step's VP residual at most {s['evp_vp_residual_rel_max']:.2e} of its "
               f"drive (<= 1e-3), with beta up to {s['aevp_beta_max']:.1f} from the drag's bound (alpha up to {s['aevp_alpha_max']:.1f}); "
               f"profile error {100 * s['profile_error_L2_rel']:.2f} %")
    # a step left far from the VP solution is said: mEVP's 500 subcycles on box2001's first hour (alpha 300 below the
    # local bound) end above the drive, and the summary warns; the converged aEVP run above does not
    box = ["-options_file", os.path.join(here, "..", "options", "box2001.opts"), "-ts_max_time", "3600", "-output_fields", "0",
           "-output_interval", "0"]
    sb, outb = run(1, "mevp_box", "-momentum_solver", "mevp", "-momentum_evp_subcycles", "500", base=box)
    _, outr = run(1, "aevp_ridging_text", "-momentum_solver", "aevp", "-momentum_evp_subcycles", "50", base=ridging)
    check_that(sb["evp_steps_residual_above_drive"] == 1 and "WARNING: 1 of 1 mEVP steps" in outb and "WARNING" not in outr
               and s["evp_steps_residual_above_drive"] == 0 and sb["evp_vp_residual_rel_steps"] == [sb["evp_vp_residual_rel_max"]],
               f"mEVP on box2001's first hour ends at {sb['evp_vp_residual_rel_max']:.2f} times its drive, and the summary warns "
               "(1 step counted); the converged aEVP ridging run counts none and does not warn")
    # aEVP's alpha is the local bound's: at rest (the first subcycle, where zeta is largest) it scales as ctilde sqrt(c)
    aevp = ["-momentum_solver", "aevp", "-momentum_evp_subcycles", "5"]
    alpha = {}
    for c, ct in ((4, 0.5), (16, 0.5), (4, 1.5)):
        s, _ = run(1, f"aevp_c{c}_{ct}", *aevp, "-momentum_aevp_c", str(c), "-momentum_aevp_ctilde", str(ct),
                   base=SOLVERS["aevp"][0])
        alpha[c, ct] = s["aevp_alpha_max"]
    r1, r2 = alpha[16, 0.5] / alpha[4, 0.5], alpha[4, 1.5] / alpha[4, 0.5]
    check_that(alpha[4, 0.5] > 5 and abs(r1 - 2) <= 1e-9 and abs(r2 - 3) <= 1e-9,
               f"aEVP's largest alpha {alpha[4, 0.5]:.2f} (above the floor 5) doubles with -momentum_aevp_c 16 ({r1:.12f}) and "
               f"triples with -momentum_aevp_ctilde 1.5 ({r2:.12f})")
    for args, opt in [(["-momentum_evp_subcycles", "0"], "-momentum_evp_subcycles"), (["-momentum_evp_alpha", "1"], "-momentum_evp_alpha"),
                      (["-momentum_evp_beta", "nan"], "-momentum_evp_beta"), (["-momentum_scheme", "split"], "-momentum_scheme"),
                      (["-momentum_aevp_c", "0"], "-momentum_aevp_c"), (["-momentum_aevp_ctilde", "-1"], "-momentum_aevp_ctilde"),
                      (["-momentum_aevp_alpha_min", "1"], "-momentum_aevp_alpha_min")]:
        solver = "aevp" if "aevp" in opt else "mevp"
        _, out = run(1, "evp_bad", "-momentum_solver", solver, *args, expect_fail=True, base=coast_scene(60))
        check_that(opt in out, f"-momentum_solver {solver} with {' '.join(args)} is refused, naming {opt}")
    # restart: the relaxed stresses are in the checkpoint, so a run restarted halfway ends where the continuous run ends
    for solver, long, half in (("mevp", coast_scene(1200), coast_scene(600)), ("aevp", coast_scene(1200) + STIFF, coast_scene(600) + STIFF)):
        ev = ["-momentum_solver", solver, "-momentum_evp_subcycles", "300", "-output_interval", "600"]
        sc, _ = run(1, f"{solver}_cont", *ev, base=long)
        run(1, f"{solver}_half", *ev, "-checkpoint_interval", "600", base=half)
        ckpt = os.path.join(work, f"{solver}_half_checkpoint.h5")
        Uc, Vc = fields(f"{solver}_cont")
        for n in (1, 2):
            sr, _ = run(n, f"{solver}_restart_{n}", *ev, "-restart_file", ckpt, base=long)
            Ur2, Vr2 = fields(f"{solver}_restart_{n}")
            if n == 1:  # the summary's figures cover the whole run, the steps before the checkpoint too
                keys = ["evp_vp_residual_rel_max", "evp_vp_residual_rel_steps", "evp_step_end_time_s"] + \
                    (["aevp_alpha_max"] if solver == "aevp" else [])
                check_that(all(sr[k] == sc[k] for k in keys) and len(sc["evp_vp_residual_rel_steps"]) == sc["steps"],
                           f"{solver} restarted: the summary's {', '.join(keys)} (the largest {sr[keys[0]]:.6e}; "
                           f"{len(sr[keys[1]])} steps) the continuous run's")
            same = np.array_equal(Ur2, Uc) and np.array_equal(Vr2, Vc)
            d = max(abs(Ur2 - Uc).max(), abs(Vr2 - Vc).max()) / max(abs(Uc).max(), abs(Vc).max())
            check_that(same if n == 1 else d <= 1e-12, f"{solver} restarted at 600 s from a 1-rank checkpoint on {n} rank(s) ends "
                       f"at 1200 s {'bitwise on' if same else f'within {d:.1e} of'} the continuous run's velocities"
                       f"{'' if n == 1 else ' (<= 1e-12)'}")

elif check == "inner":
    # solvers inside the momentum SNES: FAS (its smoother and coarse solve are SNESes of their own, and its smoother
    # assembles a matrix of its own from the DM) and a Newton nonlinear preconditioner under Anderson mixing. Their
    # iterations are counted into the totals, and they reach the default solver's state
    basin = ["-options_file", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "options", "basin.opts"),
             "-ts_max_time", "600", "-output_fields", "0"]
    for n in (1, 2):
        ref, _ = run(n, f"inner_ref_{n}", base=basin)
        check_that(ref["snes_inner_iterations"] == 0 and ref["ksp_inner_iterations"] == 0,
                   f"{n} rank(s), the default Newton: no inner solver, no inner iterations")
        for name, extra, lin in (("fas", ["-snes_type", "fas"], True),
                                 ("anderson_npc", ["-snes_type", "anderson", "-npc_snes_type", "newtonls"], True),
                                 ("ngs_npc", ["-npc_snes_type", "ngs"], False)):
            r, out = run(n, f"inner_{name}_{n}", *extra, base=basin)
            ke = abs(r["kinetic_energy_J"] / ref["kinetic_energy_J"] - 1)
            check_that(r["status"] == "completed" and ke < 1e-6, f"{n} rank(s), {' '.join(extra)}: completed, kinetic energy "
                       f"within {ke:.1e} of the default's")
            check_that(r["snes_inner_iterations"] > 0 and (r["ksp_inner_iterations"] > 0) == lin and
                       r["ksp_iterations"] >= r["ksp_inner_iterations"] and "inside the momentum SNES" in out,
                       f"{n} rank(s), {' '.join(extra)}: {r['snes_iterations']} outer and {r['snes_inner_iterations']} inner "
                       f"nonlinear iterations, {r['ksp_iterations']} linear of which {r['ksp_inner_iterations']} inner")
        # Eisenstat-Walker is PETSc's pre-solve on the KSP, which IcePIC's own pre-solve (the blocks' ILU levels)
        # replaced: the option was read and changed nothing. It must loosen the linear solves and reach the same state
        r, _ = run(n, f"inner_ew_{n}", "-snes_ksp_ew", base=basin)
        ke = abs(r["kinetic_energy_J"] / ref["kinetic_energy_J"] - 1)
        check_that(r["status"] == "completed" and ke < 1e-6 and r["ksp_iterations"] < ref["ksp_iterations"],
                   f"{n} rank(s), -snes_ksp_ew: {r['ksp_iterations']} linear iterations against the default's "
                   f"{ref['ksp_iterations']} (fewer), kinetic energy within {ke:.1e} of the default's")
elif check == "guess":
    top = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "options")
    ridge = ["-options_file", os.path.join(top, "ridging.opts"), "-ts_max_time", "900", "-output_interval", "900"]
    res = {}
    for n in (1, 2):
        for g in ("last", "extrapolate", "auto"):
            r, _ = run(n, f"guess_ridge_{g}_n{n}", "-momentum_initial_guess", g, base=ridge)
            res[g, n] = (r, fields(f"guess_ridge_{g}_n{n}"))
        last, auto, ext = res["last", n][0], res["auto", n][0], res["extrapolate", n][0]
        steps = last["steps"]
        check_that(last["snes_steps_extrapolated"] == 0 and auto["snes_steps_extrapolated"] == steps - 1 and
                   ext["snes_steps_extrapolated"] == steps - 1,
                   f"ridging, {n} rank(s): last never extrapolates, auto and extrapolate every step after the first "
                   f"({last['snes_steps_extrapolated']}, {auto['snes_steps_extrapolated']}, {ext['snes_steps_extrapolated']} "
                   f"of {steps})")
        check_that(auto["snes_iterations"] <= 0.8 * last["snes_iterations"] and auto["snes_failures"] == 0,
                   f"ridging, {n} rank(s): {auto['snes_iterations']} Newton iterations from the extrapolated first iterate "
                   f"against {last['snes_iterations']} from the last velocity (at most 0.8 times)")
        (Ul, Vl), (Ua, Va) = res["last", n][1], res["auto", n][1]
        big = max(abs(Ul).max(), abs(Vl).max())
        d = max(abs(Ua - Ul).max(), abs(Va - Vl).max()) / big
        check_that(d <= 1e-7, f"ridging, {n} rank(s): the same velocities from either first iterate, within {d:.1e} "
                   "(<= 1e-7) of the largest")
    (U1, V1), (U2, V2) = res["auto", 1][1], res["auto", 2][1]
    d = max(abs(U2 - U1).max(), abs(V2 - V1).max()) / max(abs(U1).max(), abs(V1).max())
    check_that(d <= 1e-8, f"ridging, auto: 2 ranks within {d:.1e} (<= 1e-8) of 1 rank's velocities")
    box = ["-options_file", os.path.join(top, "box2001.opts"), "-ts_max_time", "86400", "-output_interval", "86400",
           "-output_fields", "0"]
    its = {}
    for g in ("last", "extrapolate", "auto"):
        r, _ = run(1, f"guess_box_{g}", "-momentum_initial_guess", g, base=box)
        its[g] = r["snes_iterations"]
        check_that(r["snes_failures"] == 0, f"box2001's first day, {g}: no failed solve ({r['snes_failures']})")
    check_that(its["auto"] <= 1.05 * its["last"] and its["auto"] < its["extrapolate"],
               f"box2001's first day: auto {its['auto']} Newton iterations, last {its['last']}, extrapolate "
               f"{its['extrapolate']}: auto within 5 % of last and fewer than always extrapolating")
    r, _ = run(1, "guess_split", "-momentum_scheme", "split", "-ts_dt", "30", base=ridge)
    check_that(r["status"] == "completed" and r["snes_steps_extrapolated"] == 0,
               f"the split scheme's half steps start from the last velocity ({r['snes_steps_extrapolated']} extrapolated)")
    # a restart halfway continues the extrapolation: the checkpoint holds the last step's start and length
    ck = ["-momentum_initial_guess", "auto", "-checkpoint_interval", "450"]
    c, _ = run(1, "guess_full", *ck, base=ridge)
    run(1, "guess_half", *ck, "-ts_max_time", "450", base=ridge)
    r, _ = run(1, "guess_restart", *ck, "-restart_file", os.path.join(work, "guess_half_checkpoint.h5"), base=ridge)
    check_that(c["snes_steps_extrapolated"] == c["steps"] - 1, f"the continuous run extrapolated "
               f"{c['snes_steps_extrapolated']} of its {c['steps']} steps")
    check_that(r["kinetic_energy_J"] == c["kinetic_energy_J"] and r["snes_iterations"] == c["snes_iterations"] and
               r["snes_steps_extrapolated"] == c["snes_steps_extrapolated"],
               f"restart halfway: the continuous run's kinetic energy bitwise ({r['kinetic_energy_J']!r}, "
               f"{c['kinetic_energy_J']!r}), {r['snes_iterations']} and {c['snes_iterations']} Newton iterations, "
               f"{r['snes_steps_extrapolated']} and {c['snes_steps_extrapolated']} steps extrapolated")
    r, out = run(1, "guess_bad", "-momentum_initial_guess", "previous", base=ridge, expect_fail=True)
    check_that("-momentum_initial_guess" in out and "previous" in out and r is None,
               "-momentum_initial_guess previous: refused naming the option and the value")
elif check == "carry":
    top = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "options")
    ridge = ["-options_file", os.path.join(top, "ridging.opts"), "-ts_max_time", "5760", "-output_interval", "5760",
             "-log_view"]

    def event_count(log, name):
        """calls of a -log_view event, over every stage"""
        return sum(int(l.split()[1]) for l in log.splitlines() if l.split()[:1] == [name] and len(l.split()) > 2)

    def stage_flops(log):
        """the flops -log_view gives the momentum stage"""
        for l in log.splitlines():
            m = re.match(r"\s*\d+:\s+Momentum solve:\s+\S+\s+\S+\s+(\S+)", l)
            if m:
                return float(m.group(1))
        raise SystemExit("no momentum stage in -log_view's summary")

    for n in (1, 2):
        res = {}
        for name, extra in (("guarded", []), ("never", ["-momentum_pc_carry", "false"]),
                            ("always", ["-momentum_pc_carry_cost", "1e9"])):
            r, log = run(n, f"carry_{name}_n{n}", *extra, base=ridge)
            res[name] = (r, event_count(log, "IceILUFactor"), stage_flops(log), fields(f"carry_{name}_n{n}"))
        (rg, fg, flg, (Ug, Vg)), (rn, fn, fln, (Un, Vn)), (ra, fa, fla, _) = res["guarded"], res["never"], res["always"]
        print(f"ridging, {n} rank(s), 640 steps: factorisations {fg} / {fn} / {fa}, GMRES {rg['ksp_iterations']} / "
              f"{rn['ksp_iterations']} / {ra['ksp_iterations']}, momentum flops {flg:.3e} / {fln:.3e} / {fla:.3e} "
              "(guarded / never kept / always kept)")
        check_that(flg < fln and flg < fla, f"ridging, {n} rank(s): the guarded carry's momentum flops {flg:.3e} below "
                   f"those of a rebuild every iteration ({fln:.3e}) and of factors always kept ({fla:.3e})")
        check_that(fg < fn and rg["ksp_iterations"] < ra["ksp_iterations"], f"ridging, {n} rank(s): {fg} factorisations "
                   f"(fewer than {fn} without carry) and {rg['ksp_iterations']} GMRES iterations (fewer than "
                   f"{ra['ksp_iterations']} with factors always kept)")
        check_that(all(r["snes_failures"] == 0 for r in (rg, rn, ra)), f"ridging, {n} rank(s): no failed solve")
        big = max(abs(Un).max(), abs(Vn).max())
        d = max(abs(Ug - Un).max(), abs(Vg - Vn).max()) / big
        check_that(d <= 1e-7, f"ridging, {n} rank(s): the velocities of fresh factors within {d:.1e} (<= 1e-7) of the largest")
    box = ["-options_file", os.path.join(top, "box2001.opts"), "-ts_max_time", "21600", "-output_interval", "21600",
           "-output_fields", "0", "-log_view"]
    rg, logg = run(1, "carry_box", base=box)
    rn, logn = run(1, "carry_box_never", "-momentum_pc_carry", "false", base=box)
    fg, fn = event_count(logg, "IceILUFactor"), event_count(logn, "IceILUFactor")
    check_that(fg == fn - (rg["steps"] - 1) and rg["ksp_iterations"] == rn["ksp_iterations"] and
               rg["snes_iterations"] == rn["snes_iterations"],
               f"box2001, 6 h: {fg} factorisations against {fn} (one fewer a step after the first: {rg['steps'] - 1}), "
               f"{rg['ksp_iterations']} GMRES and {rg['snes_iterations']} Newton iterations against {rn['ksp_iterations']} "
               f"and {rn['snes_iterations']}")
    d = abs(rg["kinetic_energy_J"] / rn["kinetic_energy_J"] - 1)
    check_that(d <= 1e-9, f"box2001, 6 h: the same kinetic energy within {d:.1e} (<= 1e-9)")
    _, out = run(1, "carry_bad", "-momentum_pc_carry_cost", "-2", expect_fail=True, base=box)
    check_that("-momentum_pc_carry_cost" in out and ">= 0" in out, "a negative -momentum_pc_carry_cost is refused naming "
               "the option and its range")
    rl, logl = run(1, "carry_lag", "-snes_lag_preconditioner", "2", base=box)
    fl = event_count(logl, "IceILUFactor")
    check_that(fl < fn and rl["snes_failures"] == 0, f"box2001, 6 h, -snes_lag_preconditioner 2 alone: runs with the carry "
               f"off and the lag's own {fl} factorisations (fewer than {fn})")
elif check == "retry":
    # an absurdly small iteration limit makes the solve fail: the step is cut, then the run stops
    r, out = run(2, "retry", "-wind_speed", "15", "-ts_dt", "600", "-ts_max_time", "1200", "-snes_max_it", "1", "-snes_rtol", "1e-14",
                 "-momentum_retry_max", "2", "-momentum_retry_factor", "0.5", expect_fail=True)
    check_that(out.count("retrying with a smaller step") == 2, "the failed step was retried twice with a smaller step")
    check_that("after 2 retries" in out and "last state" in out, "the run stopped with a clear message naming the retries")
    check_that(r["status"] == "solver_failure" and r["snes_failures"] == 3, f"the summary says solver_failure with 3 failed solves "
               f"({r['status']}, {r['snes_failures']})")
elif check == "tests":
    # a step the SNES ended on another test than the residual's is a failed solve unless -momentum_accept_other_tests;
    # a time integrator that picks its own step is refused; the summary's figures are the measured ones
    ridge = ["-options_file", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "options", "ridging.opts"),
             "-grid_nx", "25", "-grid_ny", "25", "-kernel_h0", "500", "-ts_dt", "60", "-ts_max_time", "3600",
             "-output_fields", "0"]
    for n in (1, 2):
        for name, args, reason in (("ksponly", ["-snes_type", "ksponly"], "CONVERGED_ITS"),
                                   ("stol", ["-snes_stol", "0.5"], "CONVERGED_SNORM_RELATIVE")):
            r, out = run(n, f"tests_{name}_n{n}", *args, "-momentum_retry_max", "2", base=ridge, expect_fail=True)
            check_that(r["status"] == "solver_failure" and r["steps"] == 0 and r["snes_failures"] == 3 and
                       out.count(f"ended on {reason}") == 3, f"{name}, {n} rank(s): each try of the first step ended on "
                       f"{reason} above the residual test is a failed solve, then the run stops ({r['status']}, "
                       f"{r['snes_failures']} failed solves)")
        # from the last velocity no step's one linear step reaches -snes_rtol, so each of the 60 is kept unsolved (from
        # the extrapolated one, the default's choice, 27 of them)
        r, out = run(n, f"tests_ksponly_kept_n{n}", "-snes_type", "ksponly", "-momentum_accept_other_tests",
                     "-momentum_initial_guess", "last", base=ridge)
        red = r["snes_residual_reduction_max"]
        check_that(r["status"] == "completed" and r["snes_steps_accepted_unsolved"] == 60 and 0.1 < red < 1,
                   f"ksponly with -momentum_accept_other_tests, {n} rank(s): completed, 60 steps kept above the residual test "
                   f"and counted, the worst reduction measured ({red:.3g}, not 0)")
        # ksponly's own monitor prints the residual before and after its one linear step, inside the stage; the
        # summary's worst reduction must be the largest of those ratios (measured after the step, the TS's residual
        # took its rate against the new velocity: 0.40 here against the stage's 0.20)
        r, out = run(n, f"tests_ksponly_monitor_n{n}", "-snes_type", "ksponly", "-momentum_accept_other_tests",
                     "-snes_monitor", "-ts_max_time", "600", base=ridge)
        norms = [float(v) for v in re.findall(r"^\s*[01] SNES Function norm (\S+)", out, re.M)]
        ratios = [norms[k + 1] / norms[k] for k in range(0, len(norms) - 1, 2)]
        red = r["snes_residual_reduction_max"]
        check_that(len(ratios) == 10 and abs(red - max(ratios)) <= 1e-9 * max(ratios),
                   f"ksponly, {n} rank(s): the summary's worst reduction {red:.10g} is the largest of the stages' own "
                   f"(-snes_monitor: {max(ratios) if ratios else float('nan'):.10g} over {len(ratios)} steps)")
        stale = os.path.join(work, f"tests_pseudo_n{n}.json")
        if os.path.exists(stale):
            os.remove(stale)  # an earlier check's: a refusal at set-up writes none
        r, out = run(n, f"tests_pseudo_n{n}", "-ts_type", "pseudo", base=ridge, expect_fail=True)
        check_that("Option -ts_type pseudo" in out and "grows its own step" in out and r is None,
                   f"-ts_type pseudo, {n} rank(s): refused at set-up, before a step or a file, since it lengthens its steps "
                   "itself")
elif check == "bounds":
    # the defaults' guards against wrong physics with exit 0: the speed bound and the theta method's ringing check
    opts = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "options")
    scene = ["-options_file", os.path.join(opts, "ridging.opts"), "-options_file", os.path.join(opts, "ridging-fast.opts"), "-output_fields", "0"]
    r, out = run(1, "bounds_beuler", base=scene)
    check_that(r["status"] == "completed" and r["speed_bound_cuts"] == 0 and 0 < r["max_speed_m_s"] <= r["speed_bound_m_s"],
               f"ridging-fast, backward Euler: no step cut, face speed {r['max_speed_m_s']:.3f} below the bound {r['speed_bound_m_s']:.3f} m/s")
    for ts in (["-ts_type", "cn"], ["-ts_type", "theta", "-ts_theta_theta", "0.5"]):
        r, out = run(2, "bounds_cn", *ts, base=scene, expect_fail=True)
        check_that("does not damp this scene's stiffest mode" in out and "Use -ts_type beuler" in out,
                   f"ridging-fast, {' '.join(ts)}: refused before the first step, with the reason and the remedy")
    r, out = run(1, "bounds_cn_unchecked", "-ts_type", "cn", "-check_ringing", "false", base=scene)
    check_that(r["status"] == "completed" and r["speed_bound_cuts"] > 0 and r["max_speed_m_s"] <= r["speed_bound_m_s"],
               f"ridging-fast, Crank-Nicolson without the ringing check: {r['speed_bound_cuts']} steps cut by the speed bound, face "
               f"speed {r['max_speed_m_s']:.3f} below {r['speed_bound_m_s']:.3f} m/s (36 m/s without it)")
    # theta < 1/2 amplifies the stiff modes; with no retry left the run stops as a failed check
    r, out = run(1, "bounds_unstable", "-ts_type", "theta", "-ts_theta_theta", "0.3", "-check_ringing", "false", "-ts_max_time", "3600", "-momentum_retry_max", "0",
                 base=scene, expect_fail=True)
    check_that(r is not None and r["status"] == "speed_bound_exceeded" and "moved the ice faster than" in out,
               f"theta 0.3: the run stops with status {r['status'] if r else None} and a message naming the bound")
    # a user's -snes_atol replaces the tolerance from the forces: at 1e-50 ice at rest cannot converge, as before it
    calm = ["-grid_nx", "25", "-grid_ny", "20", "-grid_lx", "10000", "-grid_ly", "8000", "-ice_init_box", "0,10000,0,8000",
            "-ice_init_thickness", "0.3", "-ice_init_concentration", "0.9", "-wind_speed", "0", "-ts_dt", "60", "-ts_max_time", "120",
            "-output_fields", "0"]
    r, out = run(1, "bounds_calm", base=calm)
    check_that(r["snes_iterations"] == 0 and r["snes_steps_converged_absolute"] == r["steps"] == 2,
               f"calm start: {r['snes_iterations']} nonlinear iterations in {r['steps']} steps, each on the absolute test")
    r, out = run(1, "bounds_calm_atol", "-snes_atol", "1e-50", "-momentum_retry_max", "0", base=calm, expect_fail=True)
    check_that(r is not None and r["status"] == "solver_failure", f"calm start with -snes_atol 1e-50: the user's tolerance holds, and "
               f"the solve fails ({r['status'] if r else None})")
elif check == "mms":
    # steady manufactured solutions of the VP operator (src/mms.c), solved with Newton (coloured Jacobian) and LU
    common = ["-grid_lx", "10000", "-grid_ly", "10000", "-transport", "none", "-momentum_jacobian", "colored", "-ts_dt", "1",
              "-ts_max_time", "1", "-snes_rtol", "1e-10", "-ksp_rtol", "1e-13", "-pc_type", "lu", "-pc_factor_mat_solver_type", "mumps"]
    cases = (("viscous", ["-momentum_mms", "viscous"], 1.95, (0.0, 0.0)),
             ("viscous with the advection terms", ["-momentum_mms", "viscous", "-momentum_advection"], 1.95, (0.0, 0.0)),
             ("plastic (tanh cap, zeta_0 1e8)", ["-momentum_mms", "plastic", "-ice_zeta_max", "1e8", "-ice_viscosity_cap", "tanh"], 1.5,
              (0.9, 1.0)))
    for label, args, want, frac in cases:
        errs = []
        for n in (16, 32, 64):
            r, _ = run(1, f"mms_{args[1]}{len(args)}_{n}", *common, *args, "-grid_nx", str(n), "-grid_ny", str(n), base=["-output_fields", "0"])
            errs.append(r["mms_error_L2"])
            pf = r["mms_plastic_fraction"]
            print(f"{label}, {n} x {n}: relative L2 error {r['mms_error_L2']:.4e}, plastic in {100 * pf:.1f} % of the cells, "
                  f"{r['snes_iterations']} Newton iterations")
        check_that(frac[0] <= pf <= frac[1], f"{label}: the exact state is plastic in {100 * pf:.1f} % of the cells")
        order = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
        check_that(min(order) >= want, f"{label}: spatial order {order[0]:.3f}, {order[1]:.3f} (>= {want})")
        r2, _ = run(2, f"mms_{args[1]}{len(args)}_32_n2", *common, *args, "-grid_nx", "32", "-grid_ny", "32", base=["-output_fields", "0"])
        d = abs(r2["mms_error_L2"] / errs[1] - 1)
        check_that(d <= 1e-6, f"{label}: 2 ranks give the same error as 1 rank (relative difference {d:.1e})")
elif check == "jacobian":
    # where the ice is linear viscous and the drag linear, the Picard matrix is the exact Jacobian; in the
    # plastic regime with quadratic drag it leaves out the derivatives of the viscosities and drag magnitudes
    import re
    base = ["-grid_nx", "20", "-grid_ny", "20", "-grid_lx", "8000", "-grid_ly", "8000", "-ice_init_box", "0,4000,0,8000",
            "-wind_speed", "15", "-ts_dt", "60", "-ts_max_time", "180", "-output_fields", "0", "-snes_test_jacobian",
            "-momentum_jacobian", "picard", "-snes_max_it", "5", "-momentum_retry_max", "0"]
    for n in (1, 2):
        # a full cover keeps every cell viscous (an ice edge, where P falls as N^15, is plastic)
        _, out = run(n, f"jac_linear_n{n}", "-water_drag", "0", "-wind_relative", "false", "-ice_zeta_max", "1e3", "-coriolis_f", "1.4e-4",
                     "-ice_init_box", "0,8000,0,8000", base=base)
        ratios = [float(x) for x in re.findall(r"\|\|J - Jfd\|\|_F/\|\|J\|\|_F = ([0-9.eE+-]+)", out)]
        check_that(len(ratios) > 0 and max(ratios) < 1e-6, f"{n} rank(s), linear viscous ice, linear drag, Coriolis: "
                   f"||J - J_fd|| / ||J|| <= {max(ratios):.1e} over {len(ratios)} solves (< 1e-6)")
        # the full Newton matrix (-momentum_jacobian newton) in the plastic regime, with both caps, the advection
        # terms and the replacement pressure (which, unlike P, depends on Delta near rest, where
        # Delta = |eps| is not differentiable: a floor of 1e-4 1/s keeps the differences off that point;
        # with the default 1e-20 they reach 1e-3); the first solve starts from rest, where |V| and Delta are not differentiable, so it is left out
        for k, extra in enumerate(([], ["-ice_viscosity_cap", "tanh", "-momentum_advection"], ["-ice_replacement_pressure", "-ice_delta_min", "1e-4"],
                                   ["-ice_replacement_pressure", "-ice_viscosity_cap", "tanh", "-ice_delta_min", "1e-4"],
                                   ["-air_drag_concentration", "-water_drag_concentration"],
                                   # the smooth floor matters where Delta is near Delta_min: a floor of 1e-6 1/s
                                   ["-ice_delta_floor", "smooth", "-ice_delta_min", "1e-6"],
                                   # with the replacement pressure, 1e-4 as above (at 1e-6 the differences reach 1e-5)
                                   ["-ice_delta_floor", "smooth", "-ice_delta_min", "1e-4", "-ice_replacement_pressure"],
                                   ["-ice_strength", "hibler", "-snow_thickness", "0.3", "-coriolis_f", "1.4e-4"])):
            _, out = run(n, f"jac_newton_n{n}_{k}", *base[:-6], "-snes_test_jacobian", "-momentum_jacobian", "newton", *extra, base=[])
            ratios = [float(x) for x in re.findall(r"\|\|J - Jfd\|\|_F/\|\|J\|\|_F = ([0-9.eE+-]+)", out)]
            check_that(len(ratios) > 2 and max(ratios[1:]) < 1e-6, f"{n} rank(s), plastic ice, quadratic drag {' '.join(extra)}: the Newton "
                       f"matrix agrees, ||J - J_fd|| / ||J|| <= {max(ratios[1:]):.1e} over {len(ratios) - 1} solves after the first (< 1e-6)")
        _, out = run(n, f"jac_plastic_n{n}", base=base, expect_fail=None)  # plain Picard may not converge in 5 iterations: no matter
        ratios = [float(x) for x in re.findall(r"\|\|J - Jfd\|\|_F/\|\|J\|\|_F = ([0-9.eE+-]+)", out)]
        print(f"info: {n} rank(s), plastic ice, quadratic drag: the Picard matrix differs from the Jacobian by "
              f"{min(ratios):.2f} to {max(ratios):.2f} (relative Frobenius norm), as it leaves out the Newton terms")
elif check == "primaldual":
    # plastic ice with an edge and quadratic drag, each step solved far below the default tolerance
    base = ["-grid_nx", "20", "-grid_ny", "20", "-grid_lx", "8000", "-grid_ly", "8000", "-ice_init_box", "0,4000,0,8000",
            "-wind_speed", "15", "-wind_direction", "240", "-ts_dt", "60", "-ts_max_time", "600", "-output_fields", "0", "-snes_rtol", "1e-11",
            "-ksp_rtol", "1e-13", "-momentum_retry_max", "0"]
    ref, _ = run(1, "pd_newton_n1", "-momentum_jacobian", "newton", base=base)
    for n in (1, 2):
        r, _ = run(n, f"pd_n{n}", "-momentum_jacobian", "primaldual", "-snes_linesearch_type", "basic", base=base)
        for key in ("kinetic_energy_J", "mean_u_m_s", "mean_v_m_s", "max_ice_speed_m_s"):
            d = abs(r[key] / ref[key] - 1)
            check_that(d <= 1e-8, f"{n} rank(s): primal-dual Newton's {key} {r[key]:.10g} equals Newton's {ref[key]:.10g} "
                       f"(relative difference {d:.1e} <= 1e-8)")
        check_that(r["snes_residual_reduction_max"] <= 1e-11, f"{n} rank(s): every step's residual reduced by "
                   f"{r['snes_residual_reduction_max']:.1e} (<= 1e-11)")
    # the CICE box test, 3 hours: the scene's own settings against Newton's matrix with backtracking
    box = ["-options_file", box2001_tuned(), "-ts_max_time", "10800", "-output_fields", "0"]
    rn, _ = run(1, "pd_box_newton", "-momentum_jacobian", "newton", "-snes_linesearch_type", "bt", base=box)
    rp, _ = run(1, "pd_box_primaldual", base=box)
    d = abs(rp["kinetic_energy_J"] / rn["kinetic_energy_J"] - 1)
    check_that(d <= 1e-6, f"box2001, 3 h: the same kinetic energy, {rp['kinetic_energy_J']:.6e} J against {rn['kinetic_energy_J']:.6e} J "
               f"(relative difference {d:.1e} <= 1e-6)")
    check_that(rp["snes_iterations"] < rn["snes_iterations"], f"box2001, 3 h: primal-dual Newton with full steps takes "
               f"{rp['snes_iterations']} nonlinear iterations, Newton with backtracking {rn['snes_iterations']} (fewer)")
    check_that(max(rp["snes_residual_reduction_max"], rn["snes_residual_reduction_max"]) <= 1e-8, "box2001, 3 h: both reduce every "
               f"step's residual below 1e-8 ({rp['snes_residual_reduction_max']:.1e}, {rn['snes_residual_reduction_max']:.1e})")
    check_that(rp["snes_steps_stopped_other_test"] == 0 and rn["snes_steps_stopped_other_test"] == 0, "box2001, 3 h: every step "
               f"stopped on -snes_rtol ({rp['snes_steps_stopped_other_test']} and {rn['snes_steps_stopped_other_test']} on another test)")
elif check == "storage":
    scene = box2001_tuned()
    # the scene's fill levels come from each row's coupling (-sub_pc_bandilu_auto_tol); the checks of the bands of
    # fill placed by column (-momentum_asm_band_*) run on the scene with the bands that rule replaced
    banded = os.path.join(work, "box2001-bands.opts")
    with open(scene) as f, open(banded, "w") as g:
        g.writelines(l for l in f if not l.startswith("-sub_pc_"))
        g.write("-sub_pc_type ilu\n-momentum_asm_band_edges 48,66\n-momentum_asm_band_levels 0,2,5\n-momentum_asm_band_split rows\n")
    box = ["-options_file", banded, "-ts_max_time", "10800", "-output_fields", "0"]
    # without the bands of ILU fill: one ILU(4) block a rank
    one = os.path.join(work, "box2001-one-block.opts")
    with open(banded) as f, open(one, "w") as g:
        g.writelines(l for l in f if not l.startswith("-momentum_asm_band_"))
    box1 = ["-options_file", one] + box[2:] + ["-sub_pc_factor_levels", "4"]
    rr, logr = run(1, "st_rule", "-log_view", "-options_file", scene, *box[2:], base=[])
    rb, logb = run(1, "st_baij", "-log_view", base=box)
    # IcePIC's ILU with a level a row takes 2 x 2 blocks only: storage compares with a block a band (PETSc's ILU)
    blocks = ["-momentum_asm_band_split", "blocks"]
    rk, logk = run(1, "st_baij_blocks", "-log_view", *blocks, base=box)
    ra, _ = run(1, "st_aij", "-momentum_mat_type", "aij", *blocks, base=box)
    r2, _ = run(2, "st_baij_n2", base=box)
    d = abs(ra["kinetic_energy_J"] / rk["kinetic_energy_J"] - 1)
    check_that(d <= 1e-10, f"box2001, 3 h: aij and baij storage give the same kinetic energy, {ra['kinetic_energy_J']:.10e} J "
               f"against {rk['kinetic_energy_J']:.10e} J (relative difference {d:.1e} <= 1e-10)")
    check_that(ra["snes_iterations"] == rk["snes_iterations"], f"box2001, 3 h: the same Newton iterations, {ra['snes_iterations']} "
               f"(aij) and {rk['snes_iterations']} (baij)")
    d = abs(r2["kinetic_energy_J"] / rb["kinetic_energy_J"] - 1)
    check_that(d <= 1e-6, f"box2001, 3 h, 2 ranks (additive Schwarz): kinetic energy {r2['kinetic_energy_J']:.10e} J against 1 rank's "
               f"(relative difference {d:.1e} <= 1e-6)")
    # on 2 ranks baij is written in place into its two value arrays, aij through MatSetValuesBlockedLocal
    r2k, _ = run(2, "st_baij_n2_blocks", *blocks, base=box)
    r2x, _ = run(2, "st_aij_n2", "-momentum_mat_type", "aij", *blocks, base=box)
    d = abs(r2x["kinetic_energy_J"] / r2k["kinetic_energy_J"] - 1)
    check_that(d <= 1e-10 and r2x["snes_iterations"] == r2k["snes_iterations"], f"box2001, 3 h, 2 ranks: aij and baij storage give "
               f"the same kinetic energy (relative difference {d:.1e} <= 1e-10) and Newton iterations ({r2x['snes_iterations']} and "
               f"{r2k['snes_iterations']})")
    # the scene gives each rank a band of columns (-grid_partition x): the blocks' interface crosses weak ice
    r2a, _ = run(2, "st_baij_n2_auto", "-grid_partition", "auto", base=box)
    d = abs(r2a["kinetic_energy_J"] / rb["kinetic_energy_J"] - 1)
    check_that(d <= 1e-6 and r2a["snes_iterations"] == r2["snes_iterations"], f"box2001, 3 h, 2 ranks in PETSc's own layout: kinetic "
               f"energy within {d:.1e} (<= 1e-6) of 1 rank's, {r2a['snes_iterations']} Newton iterations against {r2['snes_iterations']}")
    check_that(r2["ksp_iterations"] < r2a["ksp_iterations"], f"box2001, 3 h, 2 ranks: {r2['ksp_iterations']} GMRES iterations with "
               f"bands of columns against {r2a['ksp_iterations']} in PETSc's layout (fewer)")
    # the scene's blocks, 4 nodes about each rank's band in grid order, against PETSc's of 2 graph layers (the
    # same nodes: the stencil reaches 2 nodes), whose overlap rows come after all the rank's own
    r2s, log2s = run(2, "st_asm_grid", "-log_view", base=box1)
    r2p, log2p = run(2, "st_asm_petsc", "-momentum_asm_overlap", "-1", "-pc_asm_overlap", "2", "-log_view", base=box1)

    def factor_flops(log):
        """the most floating-point operations of one rank's factorisations, PETSc's or IcePIC's ILU"""
        return next(float(l.split()[5]) for l in log.splitlines() if l.split()[:1] in (["MatLUFactorNum"], ["IceILUFactor"]))

    fs, fp = factor_flops(log2s), factor_flops(log2p)
    check_that(fs < 0.9 * fp, f"box2001, 3 h, 2 ranks: {fs:.3e} flops of factorisation on a rank with blocks in grid order against "
               f"{fp:.3e} in PETSc's order (at least 10 % fewer)")
    check_that(r2s["ksp_iterations"] <= r2p["ksp_iterations"], f"box2001, 3 h, 2 ranks: {r2s['ksp_iterations']} GMRES iterations "
               f"with blocks in grid order against {r2p['ksp_iterations']} in PETSc's order (no more)")
    d = abs(r2s["kinetic_energy_J"] / r2p["kinetic_energy_J"] - 1)
    check_that(d <= 1e-6, f"box2001, 3 h, 2 ranks: the two orders give the same kinetic energy (relative difference {d:.1e} <= 1e-6)")
    # on 1 rank the scene's one block is the whole matrix: factored in place (block Jacobi), not copied as ASM does
    r1s, log1s = run(1, "st_one_block", "-log_view", "-ksp_view", base=box1)
    r1p, log1p = run(1, "st_one_block_asm", "-momentum_asm_overlap", "-1", "-log_view", base=box1)
    copies = lambda log: sum(1 for l in log.splitlines() if l.startswith("MatCreateSubMats"))
    check_that("type: bjacobi" in log1s and copies(log1s) == 0 and copies(log1p) == 1, "box2001, 3 h, 1 rank: the scene's "
               f"preconditioner is block Jacobi without a copy of the matrix (MatCreateSubMats events: {copies(log1s)}; PETSc's "
               f"ASM: {copies(log1p)})")
    d = abs(r1s["kinetic_energy_J"] / r1p["kinetic_energy_J"] - 1)
    check_that(d <= 1e-12 and r1s["snes_iterations"] == r1p["snes_iterations"] and r1s["ksp_iterations"] == r1p["ksp_iterations"],
               f"box2001, 3 h, 1 rank: block Jacobi and ASM give the same kinetic energy (relative difference {d:.1e} <= 1e-12), "
               f"Newton iterations ({r1s['snes_iterations']}, {r1p['snes_iterations']}) and GMRES iterations "
               f"({r1s['ksp_iterations']}, {r1p['ksp_iterations']})")
    # the scene's bands: ILU(0) where the ice is weak, ILU(2) and ILU(5) where it is strong
    fb, f1 = factor_flops(logb), factor_flops(log1s)
    d = abs(rb["kinetic_energy_J"] / r1s["kinetic_energy_J"] - 1)
    check_that(rb["snes_iterations"] == r1s["snes_iterations"] and d <= 1e-7, f"box2001, 3 h, 1 rank: the scene's bands of ILU fill "
               f"give the Newton iterations ({rb['snes_iterations']}) and kinetic energy (relative difference {d:.1e} <= 1e-7) of one "
               f"ILU(4) block ({r1s['snes_iterations']})")
    check_that(fb <= 0.5 * f1 and rb["ksp_iterations"] <= 1.2 * r1s["ksp_iterations"], f"box2001, 3 h, 1 rank: the bands take "
               f"{fb:.3e} flops of factorisation against one block's {f1:.3e} (at most half) and {rb['ksp_iterations']} GMRES "
               f"iterations against {r1s['ksp_iterations']} (at most 1.2 times)")
    # the scene factors each rank's one block with a level a row; a block a band is what it replaced
    fk = factor_flops(logk)
    d = abs(rb["kinetic_energy_J"] / rk["kinetic_energy_J"] - 1)
    check_that(rb["snes_iterations"] == rk["snes_iterations"] and d <= 1e-7 and fb < 0.95 * fk and
               rb["ksp_iterations"] <= 1.2 * rk["ksp_iterations"], f"box2001, 3 h, 1 rank: a level a row (the scene) against a block "
               f"a band: {rb['snes_iterations']} and {rk['snes_iterations']} Newton iterations, kinetic energies within {d:.1e} "
               f"(<= 1e-7), {fb:.3e} against {fk:.3e} flops of factorisation (at least 5 % fewer), {rb['ksp_iterations']} against "
               f"{rk['ksp_iterations']} GMRES iterations (at most 1.2 times)")
    check_that(copies(logb) == 0 and copies(logk) == 1, f"box2001, 3 h, 1 rank: a level a row copies no block out of the matrix "
               f"(MatCreateSubMats events: {copies(logb)}; a block a band: {copies(logk)})")
    # the scene's rule: each row's level from its coupling, with no column named
    fr = factor_flops(logr)
    d = abs(rr["kinetic_energy_J"] / rb["kinetic_energy_J"] - 1)
    check_that(rr["snes_iterations"] == rb["snes_iterations"] and d <= 1e-7 and rr["ksp_iterations"] <= 1.2 * rb["ksp_iterations"]
               and fr <= 0.7 * f1, f"box2001, 3 h, 1 rank: the scene's levels from the coupling against the bands placed by column: "
               f"{rr['snes_iterations']} and {rb['snes_iterations']} Newton iterations, kinetic energies within {d:.1e} (<= 1e-7), "
               f"{rr['ksp_iterations']} against {rb['ksp_iterations']} GMRES iterations (at most 1.2 times), {fr:.3e} flops of "
               f"factorisation against {fb:.3e} (bands) and one ILU(4) block's {f1:.3e} (at most 0.7 times that)")
    check_that(r2["snes_iterations"] == rb["snes_iterations"] and r2["ksp_iterations"] <= 1.2 * rb["ksp_iterations"],
               f"box2001, 3 h, 2 ranks with the bands: {r2['snes_iterations']} Newton iterations ({rb['snes_iterations']} on 1 rank) "
               f"and {r2['ksp_iterations']} GMRES iterations (at most 1.2 times 1 rank's {rb['ksp_iterations']})")
    # the scene keeps a step's last factorisation for the next step's first Newton iteration, and keeps
    # the factors for iterations already below -momentum_pc_keep_rtol of the step's initial residual
    # (with one block, so that each factorisation is one MatLUFactorNum event)
    rc, logc = run(1, "st_carry", "-log_view", "-snes_monitor", base=box1)
    rk, logk = run(1, "st_carryonly", "-momentum_pc_keep_rtol", "0", "-log_view", base=box1)
    rn, logn = run(1, "st_nocarry", "-momentum_pc_carry", "false", "-momentum_pc_keep_rtol", "0", "-momentum_mf_kept", "false",
                   "-log_view", base=box1)
    # the scene's kept iterations difference the residual instead of assembling the matrix
    ra2, loga2 = run(1, "st_assembled", "-momentum_mf_kept", "false", "-log_view", "-snes_monitor", base=box1)

    def mf_products(log):
        """products by differences of the residual (PETSc's MatMult MF event)"""
        return next((int(l.split()[2]) for l in log.splitlines() if l.startswith("MatMult MF")), 0)

    def factorisations(log):
        return next(int(l.split()[1]) for l in log.splitlines() if l.startswith("MatLUFactorNum"))

    def kept(log, rtol):
        """Newton iterations (a Jacobian each) after the first whose residual is below rtol of the solve's first"""
        n, norms = 0, []
        for l in log.splitlines() + ["    0 SNES Function norm 0"]:
            w = l.split()
            if len(w) >= 5 and w[1:4] == ["SNES", "Function", "norm"]:
                if w[0] == "0" and norms:
                    n += sum(1 for f in norms[1:-1] if f < rtol * norms[0])  # the last norm gets no Jacobian
                    norms = []
                norms.append(float(w[4]))
        return n

    fc, fk, fn = factorisations(logc), factorisations(logk), factorisations(logn)
    check_that(fn == rn["snes_iterations"], f"box2001, 3 h: {fn} factorisations without kept factors, one for each of the "
               f"{rn['snes_iterations']} Newton iterations")
    check_that(fk == fn - (rk["steps"] - 1), f"box2001, 3 h: {fk} factorisations with -momentum_pc_carry, {fn} without "
               f"(one fewer for each step after the first, {rk['steps'] - 1})")
    nk = kept(logc, 1e-3)
    check_that(nk > 0 and fc == rc["snes_iterations"] - (rc["steps"] - 1) - nk, f"box2001, 3 h: {fc} factorisations with the "
               f"scene's -momentum_pc_keep_rtol 1e-3 for {rc['snes_iterations']} Newton iterations: {rc['steps'] - 1} carried and "
               f"{nk} (> 0) below 1e-3 of their step's initial residual kept")
    fa = factorisations(loga2)
    check_that(fa == ra2["snes_iterations"] - (ra2["steps"] - 1) - kept(loga2, 1e-3),
               f"box2001, 3 h: with the kept iterations assembled (-momentum_mf_kept false) {fa} factorisations for "
               f"{ra2['snes_iterations']} Newton iterations, by the same count")
    check_that(mf_products(logc) > 0 and mf_products(loga2) == 0, f"box2001, 3 h: {mf_products(logc)} products by differences of "
               f"the residual in the scene's kept iterations (> 0), {mf_products(loga2)} with them assembled")
    d = abs(ra2["kinetic_energy_J"] / rc["kinetic_energy_J"] - 1)
    check_that(d <= 1e-7 and abs(ra2["snes_iterations"] - rc["snes_iterations"]) <= 2, f"box2001, 3 h: the kept iterations "
               f"differenced or assembled give the same kinetic energy (relative difference {d:.1e} <= 1e-7) and Newton iterations "
               f"within 2 ({rc['snes_iterations']} and {ra2['snes_iterations']})")
    for name, r in (("-momentum_pc_carry", rk), ("the scene", rc)):
        d = abs(r["kinetic_energy_J"] / rn["kinetic_energy_J"] - 1)
        check_that(d <= 1e-7, f"box2001, 3 h: the same kinetic energy with {name} as with a factorisation at every Newton "
                   f"iteration (relative difference {d:.1e} <= 1e-7)")
    for name, r in (("aij", ra), ("baij", rb), ("baij, 2 ranks", r2), ("without kept factors", rn), ("carried only", rk)):
        check_that(r["snes_residual_reduction_max"] <= 1e-8 and r["snes_failures"] == 0, f"box2001, 3 h, {name}: every step reduced "
                   f"below 1e-8 ({r['snes_residual_reduction_max']:.1e}), {r['snes_failures']} failed solves")
        most = 15 if r is r2 else 5  # the 2 overlapping blocks lose some coupling
        check_that(r["ksp_iterations"] <= most * r["snes_iterations"], f"box2001, 3 h, {name}: {r['ksp_iterations']} GMRES iterations "
                   f"for {r['snes_iterations']} Newton iterations (at most {most} each: ILU(4) is close to exact factors here)")
    check_that(rc["ksp_iterations"] <= 5 * rc["snes_iterations"], f"box2001, 3 h, the scene with kept factors: {rc['ksp_iterations']} "
               f"GMRES iterations for {rc['snes_iterations']} Newton iterations (at most 5 each)")
elif check == "blocks":
    top = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "options")
    box = ["-options_file", os.path.join(top, "box2001.opts"), "-ts_max_time", "3600", "-output_fields", "0", "-output_interval", "0"]
    for n in (1, 2):
        r = {k: run(n, f"blocks_{k}_n{n}", *a, base=box)[0] for k, a in
             (("default", []), ("level2", ["-sub_pc_bandilu_level", "2"]), ("level0", ["-sub_pc_bandilu_level", "0"]),
              ("auto", ["-sub_pc_bandilu_auto_tol", "0.3"]))}
        its = {k: v["ksp_iterations"] for k, v in r.items()}
        check_that(its["level2"] < its["default"] < its["level0"], f"{n} rank(s): GMRES iterations with -sub_pc_bandilu_level "
                   f"2, 1 (the default) and 0: {its['level2']} < {its['default']} < {its['level0']} (before 2026-12-24 the "
                   "option was read and did nothing in the default's blocks)")
        check_that(its["auto"] < its["level0"], f"{n} rank(s): -sub_pc_bandilu_auto_tol 0.3 alone, {its['auto']} GMRES iterations, "
                   f"fewer than level 0's {its['level0']} (its cap is the default's level 1; before, 0)")
        ke = r["default"]["kinetic_energy_J"]
        d = max(abs(v["kinetic_energy_J"] / ke - 1) for v in r.values())
        check_that(d <= 1e-8, f"{n} rank(s): the kinetic energy the same with each, within {d:.1e} (<= 1e-8)")
    out = icepicrun.launch(icepic, 1, ["-help"], os.path.join(work, "blocks_help")).out
    line = next((l for l in out.splitlines() if l.strip().startswith("-sub_pc_bandilu_level ")), "")
    check_that("<now 1 " in line, f"-help lists the default's blocks' -sub_pc_bandilu_level with its level 1: {line.strip()!r}")
    check_that(any(l.strip().startswith("-sub_pc_bandilu_single") for l in out.splitlines()), "-help lists -sub_pc_bandilu_single")
    _, log = run(2, "blocks_bands", "-momentum_asm_band_levels", "1,3", "-momentum_asm_band_edges", "40", "-sub_pc_bandilu_level", "2",
                 base=box, expect_fail=True)
    check_that("-momentum_asm_band_levels and -sub_pc_bandilu_level both set" in log, "bands of fill with -sub_pc_bandilu_level: "
               "refused, naming both")
else:
    sys.exit(f"unknown check {check}")

icepicrun.finish()
print(f"all {check} checks passed")
