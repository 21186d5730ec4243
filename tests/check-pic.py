#!/usr/bin/env python3
"""Verification of the PIC core (Sec. 3.1, 3.3, 3.4 of the paper) through whole runs of icepic.

usage: check-pic.py ICEPIC OPTIONS_DIR WORKDIR CHECK
CHECK is one of:
  unity     a uniform cover gives grid h_i and N equal to the particle values within 1e-3,
            walls included, for 1 to 5 particles per cell (SPH from 2), on 1, 2 and 3 ranks
  ranks     the same rotation run on 1, 2 and 3 ranks gives the same fields within 1e-12 (the ridges solved to -snes_rtol 1e-12)
  rotation  one full solid-body turn: PIC keeps the ice edge, upwind smears it (figures printed)
  open      ice leaving through an open side is removed and counted: initial = final + lost
  boxslotcyl  CICE's slotted cylinder through one turn (options/boxslotcyl.opts), against the
            initial data: PIC's concentration L1 error <= 0.1 and at least 5 times below CICE's
            remapping (0.572), mass exact, 0 <= N <= 1, the same on 1 and 2 ranks; upwind printed
  sph_rest  ice at rest under the SPH density (h0 from 2 to 0.35 particle spacings): h_i and N unchanged to 1e-12;
            one particle a cell refused before anything is written
  sph_guard Eq. 17 as printed on the coarse ridge stops naming a check (the mean's, now first); with the h0 floor it completes;
            a tenfold ridge on 800 m cells stops naming -kernel_sph_check_mean, and is wrong without it; a threefold
            ridge on 800 m cells against its free edge holds (5 %, 5 %), the same on 1 and 2 ranks
  edge_pile the G2P weighted by the faces' ice mass (-kernel_g2p mass) piles fewer particles into the pack at a ridge's
            up-wind edge than the kernel's weights, neither more than 3 times the analytic count
Every run also enforces grid mass = particle mass within 1e-12 at every step (-check_mass_tol).
"""
import os
import sys

import icepic_read
import numpy as np

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic, optdir, work, check = sys.argv[1:5]
os.makedirs(work, exist_ok=True)


def run(n, name, *args):
    prefix = os.path.join(work, name)
    # from the repository root, where the scenes' data paths start
    return prefix, icepicrun.run(icepic, n, prefix, args, cwd=os.path.dirname(os.path.abspath(optdir)))[0]




def full_turns(scene):
    """One full turn of options/<scene>.opts with PIC and upwind on 1 and 2 ranks: prints the
    figures, checks that the mass is unchanged, and returns the summaries by (transport, ranks)."""
    res = {}
    for t in ("pic", "upwind"):
        for n in (1, 2):
            _, s = run(n, f"{scene}_{t}_n{n}", "-options_file", os.path.join(optdir, f"{scene}.opts"), "-transport", t,
                       "-output_interval", "0")
            res[(t, n)] = s
            print(f"{t:6s} {n} rank(s): N error L1 {s['return_N_error_L1']:.4f} L2 {s['return_N_error_L2']:.4f} "
                  f"Linf {s['return_N_error_Linf']:.4f}; edge displacement {s['return_edge_error_m']:.1f} m; "
                  f"area ratio {s['return_area_ratio']:.6f}; mass ratio {s['return_mass_ratio']:.15f}; "
                  f"N in [{s['return_N_min']:.4f}, {s['return_N_max']:.4f}]; wall {s['wall_time_s']:.3f} s")
            check_that(abs(s["return_mass_ratio"] - 1) <= 1e-12, f"{t}, {n} rank(s): mass unchanged after a turn (within 1e-12)")
    return res


if check == "unity":
    # one full cycle at rest (P2G, G2P, advection, density, Eqs. 17-18, P2G): the fields must stay uniform
    for density in ("grid", "sph"):
        for n in (1, 2, 3):
            for ppc in (1, 2, 3, 4, 5) if density == "grid" else (2, 3, 4, 5):  # SPH refuses one particle a cell
                prefix, _ = run(n, f"unity_{density}_n{n}_p{ppc}", "-grid_nx", "24", "-grid_ny", "18", "-grid_lx", "9600", "-grid_ly",
                                "7200", "-ice_init_thickness", "0.3", "-ice_init_concentration", "0.8", "-particles_per_cell", str(ppc),
                                "-kernel_density", density, "-momentum_type", "prescribed", "-ts_dt", "1", "-ts_max_time", "1",
                                "-output_particles", "0")
                out = icepic_read.open_run(prefix)
                hi, N = out.field("hi", -1), out.field("N", -1)
                e_hi = np.abs(hi / 0.3 - 1).max()
                e_n = np.abs(N / 0.8 - 1).max()
                check_that(max(e_hi, e_n) <= 1e-3, f"{density} density, {n} rank(s), {ppc}x{ppc} per cell: max relative deviation "
                           f"h_i {e_hi:.1e}, N {e_n:.1e} (<= 1e-3, walls included)")

elif check == "ranks":
  # the rotation with each density, and the paper's SPH density on the coarse ridge (with Eq. 17's h0 floor, the coupled
  # solve and the split half steps), where the momentum solve and the SPH sum's ghosts meet at the ranks' boundaries
  ridge = ["-options_file", os.path.join(optdir, "ridging.opts"), "-grid_nx", "25", "-grid_ny", "25", "-kernel_h0", "500",
           "-ts_dt", "60", "-ts_max_time", "21600", "-output_interval", "0", "-kernel_density", "sph", "-particles_h0_floor", "1.25",
           "-snes_rtol", "1e-12"]
  cases = {density: ["-options_file", os.path.join(optdir, "rotation.opts"), "-ts_max_time", "21600", "-particles_jitter", "0.6",
                     "-output_interval", "0", "-kernel_density", density] for density in ("grid", "sph")}
  cases["sph ridge, coupled"] = ridge
  cases["sph ridge, split"] = ridge + ["-momentum_scheme", "split"]
  for density, args in cases.items():
    ref = None
    print(f"{density} density:")
    for n in (1, 2, 3):
        prefix, s = run(n, f"ranks_{density.replace(' ', '_').replace(',', '')}_n{n}", *args)
        out = icepic_read.open_run(prefix)
        fields = {k: out.field(k, -1) for k in ("M", "hi", "N", "U", "V")}
        check_that(s["mass_grid_rel_error_max"] <= 1e-12, f"{n} rank(s): grid mass equals particle mass within 1e-12 at every step "
                   f"(worst {s['mass_grid_rel_error_max']:.1e})")
        if ref is None:
            ref = fields
            continue
        # the velocity components against the velocity's scale: on the ridge V is 60 times smaller than U, and a
        # component compared with its own maximum would measure rounding in the cross-wind drift as rank dependence
        speed = max(np.abs(ref["U"]).max(), np.abs(ref["V"]).max())
        # The preconditioner's blocks are the ranks' (ASM), so the Newton iterates of different rank counts differ,
        # and their solutions agree to the solve's tolerance, not to rounding: solved to -snes_rtol 1e-8 the ridge's
        # velocities differed by up to 2.4e-10 over the 360 steps, by how far each step's last Newton step happened to
        # over-solve. The ridges are solved to 1e-12 here, so that what remains is rank dependence of the method itself
        # (the momentum solve's and the SPH sum's ghosts): 5e-15 on 2 and 3 ranks (2026-12-25), held to 1e-12.
        tol = 1e-12
        for k, v in fields.items():
            scale = speed if k in ("U", "V") else np.abs(ref[k]).max()
            d = np.abs(v - ref[k]).max() / scale if scale > 0 else np.abs(v).max()
            check_that(d <= tol, f"{n} ranks against 1 rank: {k} agrees within {d:.1e} (<= {tol:g} relative"
                       f"{' to the largest velocity component' if k in ('U', 'V') else ''})")

elif check == "rotation":
    res = full_turns("rotation")
    for n in (1, 2):
        p, u = res[("pic", n)], res[("upwind", n)]
        check_that(p["return_N_error_L1"] <= 0.01, f"PIC, {n} rank(s): concentration L1 error after a turn {p['return_N_error_L1']:.4f} <= 0.01")
        check_that(p["return_N_error_L1"] * 10 <= u["return_N_error_L1"],
                   f"PIC's L1 error is at least 10 times below upwind's ({p['return_N_error_L1']:.4f} against {u['return_N_error_L1']:.4f})")
        check_that(p["return_edge_error_m"] * 5 <= u["return_edge_error_m"] or p["return_edge_error_m"] == 0,
                   f"PIC's edge stays markedly sharper: displacement {p['return_edge_error_m']:.1f} m against {u['return_edge_error_m']:.1f} m")
        check_that(p["return_N_max"] <= 1 + 1e-12 and p["return_N_min"] >= 0, "PIC keeps 0 <= N <= N_max")
elif check == "boxslotcyl":
    CICE_L1 = 0.572  # CICE 6 incremental remapping after one turn, the reference figure of the box tests
    res = full_turns("boxslotcyl")
    for (t, n), r in res.items():
        check_that(r["return_reference"] == "initial_data", f"{t}, {n} rank(s): errors against the initial data")
        check_that(r["return_N_max"] <= 1 + 1e-12 and r["return_N_min"] >= 0, f"{t}, {n} rank(s): 0 <= A <= 1")
    for n in (1, 2):
        e = res[("pic", n)]["return_N_error_L1"]
        check_that(e <= 0.1 and 5 * e <= CICE_L1, f"PIC, {n} rank(s): L1 {e:.4f} <= 0.1 and 5 times below CICE's {CICE_L1}")
        check_that(e < res[("upwind", n)]["return_N_error_L1"], "PIC below upwind")
    for t in ("pic", "upwind"):
        d = max(abs(res[(t, 1)][k] - res[(t, 2)][k]) for k in ("return_N_error_L1", "return_N_error_L2", "return_N_error_Linf"))
        check_that(d <= 1e-10, f"{t}: 1 and 2 ranks agree within {d:.1e} (<= 1e-10)")
elif check == "open":
    # ice drifting out through an open east side: every kilogram that leaves is counted
    for t in ("pic", "upwind"):
        for n in (1, 2, 3):
            _, s = run(n, f"open_{t}_n{n}", "-grid_nx", "30", "-grid_ny", "12", "-grid_lx", "12000", "-grid_ly", "4800", "-grid_east", "open",
                       "-ice_init_box", "3000,9000,0,4800", "-transport", t, "-momentum_type", "prescribed", "-prescribed_u", "0.5",
                       "-prescribed_v", "0.1", "-ts_dt", "400", "-ts_max_time", "12000", "-output_fields", "0")
            lost, m0, m1 = s["mass_lost_open_boundary_kg"], s["mass_initial_kg"], s["mass_final_kg"]
            bal = abs(m0 - m1 - lost) / m0
            check_that(lost > 0.4 * m0 and bal <= 1e-12, f"{t}, {n} rank(s): {lost / m0:.3f} of the mass left through the open side, "
                       f"{s['particles_lost_open_boundary']} particles; initial = final + lost within {bal:.1e} (<= 1e-12)")
elif check == "sph_rest":
    # ice at rest under the SPH density: no wind, the whole basin covered, smoothing lengths from twice the particle
    # spacing to a third of it (the sum then runs 1.37 and 10 times the density on the lattice): nothing moves, so
    # the particles' and the grid's h_i and N must stay as they started
    basin = os.path.join(optdir, "basin.opts")
    for n in (1, 2):
        # one particle a cell is refused before anything is written (its ridges miss where no check can tell, and at
        # rest it ran away: N 3e-31 with h0 70 m before the start's normalisation)
        prefix = os.path.join(work, f"sph_rest_1_70_n{n}")
        for f in os.listdir(work):
            if f.startswith(f"sph_rest_1_70_n{n}"):
                os.remove(os.path.join(work, f))
        r = icepicrun.launch(icepic, n, ["-options_file", basin, "-ice_init_box", "0,16000,0,16000", "-wind_speed", "0",
                                         "-particles_per_cell", "1", "-kernel_h0", "70", "-kernel_density", "sph",
                                         "-ts_max_time", "1800"], prefix)
        left = [f for f in os.listdir(work) if f.startswith(f"sph_rest_1_70_n{n}")]
        check_that(r.rc == 75 and "-particles_per_cell 2 or more" in r.out and not left,
                   f"SPH with one particle a cell, {n} rank(s): refused with exit {r.rc} naming -particles_per_cell, files "
                   f"left {left}")
        for ppc, h0 in ((2, 400), (2, 100), (2, 70)):
            prefix, s = run(n, f"sph_rest_{ppc}_{h0}_n{n}", "-options_file", basin, "-ice_init_box", "0,16000,0,16000",
                            "-wind_speed", "0", "-particles_per_cell", str(ppc), "-kernel_h0", str(h0), "-kernel_density",
                            "sph", "-ts_max_time", "1800", "-output_interval", "1800", "-output_particles", "1")
            out = icepic_read.open_run(prefix)
            last = out.particles(-1)
            phi, pN = last["hi"], last["N"]
            ghi, gN = out.field("hi", -1), out.field("N", -1)
            what = f"SPH at rest, {ppc} x {ppc} particles a cell, h0 {h0} m, {n} rank(s)"
            dp = max(np.abs(phi - 0.2).max() / 0.2, np.abs(pN - 1).max())
            dg = max(np.abs(ghi - 0.2).max() / 0.2, np.abs(gN - 1).max())
            check_that(dp <= 1e-12, f"{what}: the particles' h_i and N as they started within {dp:.2e} (<= 1e-12)")
            check_that(dg <= 1e-12, f"{what}: the grid's h_i and N as they started within {dg:.2e} (<= 1e-12)")
            check_that(s["kinetic_energy_J"] == 0 and s["status"] == "completed", f"{what}: completed, kinetic energy "
                       f"{s['kinetic_energy_J']:.3g} J")

elif check == "sph_guard":
    # Eq. 17 as printed (no h0 floor) on the coarse ridge: the SPH density runs away from the grid's (+258 % at the
    # end); the run must stop naming one of the two checks, with the failed status, not complete
    ridging = os.path.join(optdir, "ridging.opts")
    common = ["-options_file", ridging, "-grid_nx", "25", "-grid_ny", "25", "-kernel_h0", "500", "-ts_dt", "60",
              "-output_fields", "0", "-kernel_density", "sph"]
    for n in (1, 2):
        prefix = os.path.join(work, f"sph_guard_n{n}")
        r = icepicrun.launch(icepic, n, [*common, "-particles_h0_floor", "0", "-icepic_quiet"], prefix)
        named = [o for o in ("-kernel_sph_check_factor", "-kernel_sph_check_mean") if o in r.out]
        check_that(r.rc == 77 and named and r.summary and r.summary["status"] == "failed",
                   f"Eq. 17 literal, {n} rank(s): stopped with exit {r.rc} naming {named}, status "
                   f"{r.summary and r.summary['status']}")
    prefix = os.path.join(work, "sph_guard_floor")
    r = icepicrun.launch(icepic, 2, [*common, "-particles_h0_floor", "1.25", "-icepic_quiet"], prefix)
    f = r.summary and r.summary.get("sph_grid_density_factor_max")
    m = r.summary and r.summary.get("sph_grid_density_mean_log_max")
    check_that(r.rc == 0 and f is not None and f < 2 and m is not None and m < 0.05, f"h0 floor 1.25: completed, the "
               f"densities within a factor {f} of each other (< 2, the default) and {m} apart on average (< 0.05)")
    # A ridge ten times its ice thick on 800 m cells (tools/sph-family.py), 3.7 cells long: with the h0 floor the SPH
    # sum is off by a little everywhere (the ridge 16 % high), and its largest factor (1.68) never reaches 2; the mean
    # check must stop it, and without that check it must complete wrong, so that the stop is not a false alarm
    tenfold = ["-options_file", ridging, "-grid_nx", "25", "-grid_ny", "25", "-kernel_h0", "500", "-ts_dt", "120",
               "-ice_init_thickness", "0.0982776", "-ts_max_time", "80640", "-snes_rtol", "1e-2", "-output_fields", "0",
               "-output_interval", "0", "-kernel_density", "sph", "-particles_h0_floor", "1.25", "-icepic_quiet"]
    for n in (1, 2):
        r = icepicrun.launch(icepic, n, tenfold, os.path.join(work, f"sph_guard_tenfold_n{n}"))
        check_that(r.rc == 77 and "-kernel_sph_check_mean" in r.out and r.summary and r.summary["status"] == "failed",
                   f"tenfold ridge on 800 m cells, {n} rank(s): stopped with exit {r.rc} naming -kernel_sph_check_mean, "
                   f"status {r.summary and r.summary['status']}")
    r = icepicrun.launch(icepic, 1, [*tenfold, "-kernel_sph_check_mean", "0"], os.path.join(work, "sph_guard_tenfold_off"))
    s = r.summary or {}
    err = s.get("ridge_height_m", 0) / s.get("ridge_height_analytic_m", 1) - 1
    check_that(r.rc == 0 and abs(err) > 0.05 and s.get("sph_grid_density_factor_max", 9) < 2,
               f"the same without the mean check: exit {r.rc}, the ridge {100 * err:+.1f} % off (> 5 %), the largest "
               f"factor {s.get('sph_grid_density_factor_max')} (< 2: the factor check alone misses it)")
    # and a threefold ridge on 800 m cells (the family's), against the steady state of its free up-wind edge: both checks
    # let it complete within 5 % of the analytic ridge in height and profile, on 1 and 2 ranks alike. Solved to the
    # default -snes_rtol 1e-8: rank counts agree to the solve's tolerance, and at 1e-2 that is what they differed by
    threefold = ["-options_file", ridging, "-grid_nx", "25", "-grid_ny", "25", "-kernel_h0", "500", "-ts_dt", "120",
                 "-ice_init_thickness", "0.609187", "-ts_max_time", "52320", "-output_fields", "0",
                 "-output_interval", "0", "-kernel_density", "sph", "-ridging_free_edge", "-icepic_quiet"]
    res = {}
    for n in (1, 2):
        r = icepicrun.launch(icepic, n, threefold, os.path.join(work, f"sph_guard_threefold_n{n}"))
        s = r.summary or {}
        err = s.get("ridge_height_m", 0) / s.get("ridge_height_analytic_m", 1) - 1
        res[n] = s
        check_that(r.rc == 0 and abs(err) <= 0.05 and s.get("profile_error_L2_rel", 1) <= 0.05 and
                   s.get("g2p_weights") == "mass", f"threefold ridge on 800 m cells, {n} rank(s): exit {r.rc}, the ridge "
                   f"{100 * err:+.2f} % and its profile {100 * s.get('profile_error_L2_rel', 1):.2f} % off (<= 5 %), "
                   f"mean {s.get('sph_grid_density_mean_log_max')}, G2P weights {s.get('g2p_weights')}")
    d = max(abs(res[2][k] / res[1][k] - 1) for k in ("ridge_height_m", "kinetic_energy_J", "profile_error_L2_rel"))
    check_that(d <= 1e-8, f"threefold ridge: 2 ranks give 1 rank's ridge height, kinetic energy and profile error within "
               f"{d:.1e} (<= 1e-8)")

elif check == "edge_pile":
    # A sixfold ridge on 400 m cells, 2 x 2 particles a cell, the grid density. Under the kernel's G2P weights the
    # particles at the compact ice's up-wind edge gather part of the free drift of the open water beside them and pile
    # into the pack; weighted by the faces' ice mass (-kernel_g2p mass) no velocity comes from open water. Counted over
    # the interior rows (80 particle rows at the start's 200 m spacing), in the strips from the first particle to 1 km
    # downwind, against the count of the analytic cell's mean thickness (40 h / t0 in a strip). Solved to the default
    # -snes_rtol 1e-8 the largest strip holds 2.69 times the analytic count with the kernel's weights and 2.42 with the
    # mass's (the same to the printed digits at 1e-11, and from either first iterate). Solved to 1e-2 from the last
    # velocity, as this check was first made, they read 4.9 and 2.4: most of that pile was the loose solve's lag behind
    # the ice, not the weights. The checks: the mass weights pile fewer particles than the kernel's (the mechanism),
    # and neither more than 3 times the analytic count.
    ridging = os.path.join(optdir, "ridging.opts")
    t0 = 0.211845
    common = ["-options_file", ridging, "-kernel_h0", "250", "-ts_dt", "60", "-ice_init_thickness", str(t0),
              "-particles_per_cell", "2", "-ts_max_time", "72000", "-output_interval", "72000",
              "-output_particles", "1", "-ridging_free_edge"]
    worst = {}
    for g2p in ("paper", "mass"):
        prefix, s = run(2, f"edge_pile_{g2p}", *common, "-kernel_g2p", g2p)
        out = icepic_read.open_run(prefix)
        last = out.particles(-1)
        x, y = last["position"][:, 0], last["position"][:, 1]
        inner = (y > 2000) & (y < 18000)
        edge = x[inner].min()
        # the analytic mean thickness of each 400 m cell, from the profile's CSV
        rows = [ln.split(",") for ln in open(prefix + "_profile.csv").read().split("\n")[1:] if ln]
        tlast = rows[-1][0]
        ha = {float(r[1]): float(r[3]) for r in rows if r[0] == tlast}
        ratios = []
        for a in np.arange(edge, edge + 1000, 100):
            count = np.count_nonzero(inner & (x >= a) & (x < a + 100))
            centre = 400 * np.floor((a + 50) / 400) + 200
            expect = 40 * max(ha.get(centre, 0), t0) / t0
            ratios.append(count / expect)
        worst[g2p] = max(ratios)
        print(f"-kernel_g2p {g2p}: up-wind edge at {edge:.0f} m; particles in its 100 m strips against the analytic "
              f"count, largest {worst[g2p]:.2f}; ridge {100 * (s['ridge_height_m'] / s['ridge_height_analytic_m'] - 1):+.2f} %, "
              f"profile L2 {100 * s['profile_error_L2_rel']:.2f} %")
    check_that(worst["mass"] < worst["paper"], f"the mass-weighted G2P piles fewer particles at the up-wind edge than the "
               f"kernel's weights: {worst['mass']:.2f} against {worst['paper']:.2f} times the analytic count")
    check_that(max(worst.values()) <= 3, f"neither weighting piles more than 3 times the analytic count "
               f"({worst['paper']:.2f}, {worst['mass']:.2f})")
else:
    sys.exit(f"unknown check {check}")

icepicrun.finish()
print(f"all {check} checks passed")
