#!/usr/bin/env python3
"""Why the SPH density (Eqs. 16-17) fails the ridging test: measurements from the particle output of two runs.

usage: sph-diagnose.py SPH.h5 GRID.h5 [PARTICLES_PER_CELL]

SPH.h5 is a ridging run with -kernel_density sph, GRID.h5 the same run with the grid-mediated density (the default),
both with particle output. At each output step, over the columns of the analytic ridge (the last 4.7 km before the
east wall) and over the level ice upwind of it, the medians of:
  h0/dx          the particles' smoothing length (Eq. 17 in the SPH run; fixed in the grid run)
  s_x/dx, s_y/dx the particle spacing along and across the wind: the ice is compressed along x only, so the spacing
                 across stays the initial dx/n (n x n particles a cell) and the spacing along is 1/(number density s_y)
  h0/s_y         the smoothing length against the spacing across the wind
  M_k/M_box      each particle's density against the box-counted density of its cell (the mass of the particles in
                 the cell over its area, which is what the kernels should estimate)
  self           the share of M_k that is the particle's own term m_k/(pi h0^2)
and the mean thickness of the ridge's wall column against the analytic 1.247 m.
"""
import sys

import numpy as np

import icepic_read

sph_file, grid_file = sys.argv[1:3]
ppc = int(sys.argv[3]) if len(sys.argv) > 3 else 2
RIDGE = 4708.2  # m, the analytic ridge length of options/ridging.opts (docs/ridging.md)


def steps(path):
    run = icepic_read.open_run(path)
    out = []
    for k in range(run.steps):
        g = run.particles(k)
        out.append(dict(t=g["time"], x=g["position"][:, 0], y=g["position"][:, 1], m=g["mass"], M=g["density"], h0=g["h0"],
                        h=run.field("h", k)))
    return run.nx, run.ny, run.dx, run.dy, out


def measure(nx, ny, dx, dy, s):
    i = np.clip((s["x"] / dx).astype(int), 0, nx - 1)
    j = np.clip((s["y"] / dy).astype(int), 0, ny - 1)
    count = np.zeros((ny, nx))
    mass = np.zeros((ny, nx))
    np.add.at(count, (j, i), 1)
    np.add.at(mass, (j, i), s["m"])
    mbox = (mass / (dx * dy))[j, i]
    sy = dy / ppc
    sx = (dx * dy / np.maximum(count[j, i], 1)) / sy
    ridge = s["x"] > nx * dx - RIDGE
    level = (s["x"] < nx * dx - RIDGE - 2 * dx) & (s["x"] > 2 * dx)
    self_share = s["m"] / (np.pi * s["h0"] ** 2) / s["M"]
    rows = {}
    for name, sel in (("ridge", ridge), ("level", level)):
        if not sel.any():
            rows[name] = None
            continue
        rows[name] = dict(h0=np.median(s["h0"][sel]) / dx, sx=np.median(sx[sel]) / dx, sy=sy / dx,
                          h0sy=np.median(s["h0"][sel]) / sy, ratio=np.median(s["M"][sel] / mbox[sel]),
                          self=np.median(self_share[sel]))
    wall = s["h"][2:-2, -1].mean()  # the east wall column, side rows left out as the ridging check does
    return rows, wall


nx, ny, dx, dy, sph = steps(sph_file)
_, _, _, _, grid = steps(grid_file)
print("| t (h) | run | region | h0/dx | s_x/dx | s_y/dx | h0/s_y | M_k/M_box | self share | wall column h (m) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for a, b in zip(sph, grid):
    for label, s in (("sph", a), ("grid", b)):
        rows, wall = measure(nx, ny, dx, dy, s)
        for region in ("ridge", "level"):
            r = rows[region]
            if r is None:
                continue
            print(f"| {s['t'] / 3600:.0f} | {label} | {region} | {r['h0']:.3f} | {r['sx']:.3f} | {r['sy']:.3f} | {r['h0sy']:.2f} | "
                  f"{r['ratio']:.3f} | {r['self']:.2f} | {wall:.3f} |")
