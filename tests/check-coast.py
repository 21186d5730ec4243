#!/usr/bin/env python3
"""The kernel at coasts: no ice weight across land, a uniform cover at rest stays uniform and at rest up to every
coast, and box2001's initial fields against Hunke's (2001) analytic ones.

usage: check-coast.py ICEPIC WORKDIR [case ...]
  calm    uniform ice at rest beside land (a one-cell wall, a cell reached only through a diagonal gap, an island,
          a land rim), no wind, 1 and 2 ranks: N and h_i uniform to 1e-12 on every sea cell, speeds at rounding
  wall    ice on the west of a one-cell wall that spans the basin: the grid holds no mass east of it, and the
          velocity gathered by the particles comes from their own side only (1 and 2 ranks)
  box2001 box2001's first record, 1 and 2 ranks: h_i = 2 m, A = (i + 1/2)/n and M = rho_i h_i A on every sea cell to
          1e-12, coasts included, through the fitted initial concentrations (-ice_init_fit); without the fit the
          deposit misses the ramp next to the coast by more than 1e-3 (a conservative smoothing deposit cannot
          reproduce a ramp there: docs/pic-core.md)
  reject  a field the fit cannot reproduce with concentrations in (0, 1] (the slotted cylinder's sharp edge): the
          summary says so, and the particles and the deposit are those of the cell values, bitwise
"""
import os
import sys

import icepic_read
import numpy as np

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic, work = sys.argv[1:3]
cases = sys.argv[3:] or ["calm", "wall", "box2001", "reject"]
top = icepicrun.TOP
os.makedirs(work, exist_ok=True)
NX = 40


def write_mask(name, land):
    return icepicrun.write_mask(os.path.join(work, name), land)


def run(n, name, *args):
    prefix = os.path.join(work, name)
    # from the top, where the scenes' data paths (options/data/...) are relative to
    summary, _ = icepicrun.run(icepic, n, prefix, args, cwd=top)
    return prefix, summary


basin = ["-options_file", os.path.join(top, "options", "basin.opts"), "-ice_init_box", f"0,16000,0,16000"]

if "calm" in cases:
    # a coast of every kind in one basin, indices [j, i]
    land = np.zeros((NX, NX), dtype=int)
    land[:, 0] = land[0, :] = 1                   # a land rim on the west and south sides only
    land[5:35, 20] = 1                            # a one-cell wall with sea round its ends
    land[10:14, 28:32] = 1                        # an island
    land[30, 9] = land[30, 11] = land[29, 10] = land[31, 10] = 1  # sea cell (10, 30) reached only diagonally
    land[20, 33] = land[21, 34] = 1               # a diagonal gap between two sea cells
    mask = write_mask("calm.txt", land)
    sea = land == 0
    for n in (1, 2):
        prefix, s = run(n, f"calm_{n}", *basin, "-grid_mask_file", mask, "-wind_speed", "0", "-ice_init_thickness", "0.2",
                        "-ice_init_concentration", "0.8", "-ts_max_time", "1800", "-output_interval", "600")
        out = icepic_read.open_run(prefix)
        N, hi, M, U, V = (out.field(k) for k in ("N", "hi", "M", "U", "V"))
        dN = np.abs(N[:, sea] - 0.8).max()
        dh = np.abs(hi[:, sea] - 0.2).max()
        dM = np.abs(M[:, sea] / (910 * 0.8 * 0.2) - 1).max()
        speed = max(np.abs(U).max(), np.abs(V).max())
        onland = np.abs(M[:, ~sea]).max()
        check_that(dN <= 1e-12, f"calm coast, {n} rank(s): N = 0.8 on every sea cell at every output within {dN:.2e} (<= 1e-12)")
        check_that(dh <= 1e-12, f"calm coast, {n} rank(s): h_i = 0.2 m on every sea cell within {dh:.2e} m (<= 1e-12)")
        check_that(dM <= 1e-12, f"calm coast, {n} rank(s): M uniform on every sea cell within {dM:.2e} of its value (<= 1e-12)")
        check_that(speed <= 1e-10, f"calm coast, {n} rank(s): at rest, the largest face speed {speed:.2e} m/s (<= 1e-10)")
        check_that(onland == 0, f"calm coast, {n} rank(s): no mass on land cells (largest {onland:.2e} kg/m^2)")
        check_that(s["status"] == "completed", f"calm coast, {n} rank(s): the run completed")

if "wall" in cases:
    land = np.zeros((NX, NX), dtype=int)
    land[:, 20] = 1  # a wall one cell wide from the south wall to the north wall
    mask = write_mask("wall.txt", land)
    # the last on 2 ranks with the mass-weighted gather (-kernel_g2p mass, the SPH density's): the same coast rule
    for n, g2p in ((1, "paper"), (2, "paper"), (2, "mass")):
        prefix, s = run(n, f"wall_{n}_{g2p}", *basin, "-grid_mask_file", mask, "-ice_init_box", "0,8000,0,16000",
                        "-ts_max_time", "1800", "-output_interval", "600", "-output_particles", "1", "-kernel_g2p", g2p)
        out = icepic_read.open_run(prefix)
        M, U, last = out.field("M"), out.field("U", -1), out.particles(-1)
        x, v = last["position"], last["velocity"]
        east = M[:, :, 21:].max()
        total = M.sum(axis=(1, 2)) * 400.0 * 400.0
        what = f"{n} rank(s)" + ("" if g2p == "paper" else f", -kernel_g2p {g2p}")
        check_that(east == 0, f"one-cell wall, {what}: no mass east of the wall at any output (largest {east:.2e} kg/m^2)")
        check_that(np.abs(total / total[0] - 1).max() <= 1e-12, f"one-cell wall, {what}: the grid's mass constant within "
                   f"{np.abs(total / total[0] - 1).max():.2e} (<= 1e-12)")
        # G2P beside the wall: the open water east of it drifts at about 0.3 m/s while the ice packs against it. Each
        # particle's u of the last step is the normalised Gaussian gather (h0 = dx = 400 m, support 3 h0) of the faces
        # west of the wall alone (face 20 is the wall's own, U = 0), taken where the particle was at the step's start:
        # x - dt u, or x itself for one that stopped at the coast.
        fx, cy = np.arange(U.shape[1]) * 400.0, (np.arange(U.shape[0]) + 0.5) * 400.0

        def gather(px, py):
            wx = np.exp(-((fx - px) / 400.0) ** 2) * (np.abs(fx - px) <= 1200.0) * (np.arange(U.shape[1]) <= 20)
            wy = np.exp(-((cy - py) / 400.0) ** 2) * (np.abs(cy - py) <= 1200.0)
            w = np.outer(wy, wx)
            return (w * U).sum() / w.sum()

        if g2p != "paper":
            check_that(s["status"] == "completed" and np.abs(v[:, 0]).max() < 0.5,
                       f"one-cell wall, {n} rank(s), -kernel_g2p {g2p}: completed, particle speeds below 0.5 m/s")
            continue
        near = np.nonzero(x[:, 0] > 8000.0 - 4 * 400.0)[0]
        err = [min(abs(gather(*(x[k] - 60.0 * v[k])) - v[k, 0]), abs(gather(*x[k]) - v[k, 0])) for k in near]
        check_that(len(near) > 100 and max(err) <= 1e-12, f"one-cell wall, {n} rank(s): the {len(near)} particles within 4 "
                   f"cells west of the wall gather u from the west side alone, within {max(err):.2e} m/s (<= 1e-12)")

if "box2001" in cases:
    box = ["-options_file", os.path.join(top, "options", "box2001.opts"), "-options_file",
           os.path.join(top, "options", "solvers", "asm-bandilu.opts"), "-ts_max_time", "3600"]
    for n, fit in ((1, "true"), (2, "true"), (1, "false")):
        prefix, s = run(n, f"box2001_{n}_{fit}", *box, "-ice_init_fit", fit)
        out = icepic_read.open_run(prefix)
        A, hi, M = out.field("N", 0), out.field("hi", 0), out.field("M", 0)
        nb = A.shape[1]
        i = np.arange(nb)
        ramp = np.broadcast_to((i + 0.5) / nb, A.shape)
        sea = np.zeros(A.shape, dtype=bool)
        sea[2:-2, 2:-2] = True
        dh = np.abs(hi[sea] - 2.0).max()
        dA = np.abs(A[sea] - ramp[sea]).max()
        dM = np.abs(M[sea] / (917.0 * 2.0 * ramp[sea]) - 1).max()
        worst = np.unravel_index(np.argmax(np.where(sea, np.abs(A - ramp), 0)), A.shape)
        where = f"largest at cell (i, j) = ({worst[1]}, {worst[0]}), A {A[worst]:.6f} against {ramp[worst]:.6f}"
        check_that(dh <= 1e-12, f"box2001, {n} rank(s), fit {fit}: initial h_i = 2 m on every sea cell within {dh:.2e} m "
                   "(<= 1e-12)")
        if fit == "true":
            check_that(s.get("init_fit") == "fitted", f"box2001, {n} rank(s): the summary says the initial concentration "
                       f"was fitted ({s.get('init_fit')}, {s.get('init_fit_iterations')} iterations)")
            check_that(dA <= 1e-12, f"box2001, {n} rank(s): initial A on the ramp on every sea cell within {dA:.2e} "
                       f"(<= 1e-12), {where}")
            check_that(dM <= 1e-12, f"box2001, {n} rank(s): initial M = rho_i h_i A on every sea cell within {dM:.2e} "
                       "relative (<= 1e-12)")
        else:
            check_that(dA > 1e-3, f"box2001 without the fit: the deposit of the cell values misses the ramp by {dA:.2e} "
                       f"(> 1e-3), {where}: the fit is what closes it")

if "reject" in cases:
    cyl = ["-options_file", os.path.join(top, "options", "boxslotcyl.opts"), "-ts_max_time", "3600"]
    p1, s1 = run(1, "reject_fit", *cyl)
    p0, s0 = run(1, "reject_nofit", *cyl, "-ice_init_fit", "false")
    check_that(s1.get("init_fit") == "rejected" and s1.get("init_fit_max", 0) > 1,
               f"slotted cylinder: the fit is rejected ({s1.get('init_fit')}): it would need concentrations up to "
               f"{s1.get('init_fit_max', 0):.3f}")
    o1, o0 = icepic_read.open_run(p1), icepic_read.open_run(p0)
    same = all(np.array_equal(o1.field(k), o0.field(k)) for k in ("M", "N", "hi")) and \
        all(np.array_equal(o1.particles(0)[k], o0.particles(0)[k]) for k in ("N", "mass"))
    check_that(same, "slotted cylinder: with the fit rejected the fields and particles equal those of -ice_init_fit false, "
               "bitwise")

icepicrun.finish()
