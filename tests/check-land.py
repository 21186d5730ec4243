#!/usr/bin/env python3
"""Land masks (-grid_mask_file): coasts act as walls for the ice and its momentum.

usage: check-land.py ICEPIC WORKDIR
  ring    a basin drawn as a ring of land cells inside a larger grid behaves like the same basin
          bounded by the grid's walls
  island  ice driven onto an island: no ice mass on land cells, no particle inside land, no flow
          through coasts, mass conserved (1 and 2 ranks)
  bad     a mask of the wrong size is refused with a message naming the option
"""
import json
import os
import sys

import icepic_read
import numpy as np

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic, work = sys.argv[1:3]
os.makedirs(work, exist_ok=True)


def write_mask(name, land):
    return icepicrun.write_mask(os.path.join(work, name), land)


def run(n, name, *args, expect_fail=False):
    prefix = os.path.join(work, name)
    return prefix, icepicrun.run(icepic, n, prefix, args, expect_fail=expect_fail)[1]


common = ["-wind_speed", "15", "-ts_dt", "60", "-ts_max_time", "3600", "-output_particles", "1"]
# ring: 40 x 40 cells of 400 m inside walls, against 44 x 44 with two rows of land all round
p_wall, _ = run(1, "ring_walls", "-grid_nx", "40", "-grid_ny", "40", "-grid_lx", "16000", "-grid_ly", "16000", "-ice_init_box", "0,8000,0,16000",
                *common)
land = np.zeros((44, 44), dtype=int)
land[:2, :] = land[-2:, :] = land[:, :2] = land[:, -2:] = 1
mask = write_mask("ring.txt", land)
p_ring, _ = run(2, "ring_land", "-grid_nx", "44", "-grid_ny", "44", "-grid_lx", "17600", "-grid_ly", "17600", "-grid_mask_file", mask,
                "-ice_init_box", "800,8800,800,16800", *common)
wall, ring = icepic_read.open_run(p_wall), icepic_read.open_run(p_ring)
hw, uw = wall.field("h", -1), wall.field("U", -1)
hr, ur = ring.field("h", -1)[2:-2, 2:-2], ring.field("U", -1)[2:-2, 2:-2]
# walls fold the kernel's tail back; a coast keeps it in the particle's own cell instead (9.9 % of the maximum
# next to the coast, 0.31 % three cells away; it was 28 % and 1.8 % when the deposit was renormalised),
# which differs next to the coast: compare away from it, and report the coast rows
dh = np.abs(hr - hw)[3:-3, 3:-3].max() / hw.max()
du = np.abs(ur - uw)[3:-3, 3:-3].max() / np.abs(uw).max()
dc = np.abs(hr - hw).max() / hw.max()
check_that(dh <= 0.02, f"ring of land against walls: mean thickness 3 or more cells from the coast agrees within {dh:.2e} of its "
           f"maximum (<= 2 %); next to the coast within {dc:.2e}")
check_that(du <= 0.02, f"ring of land against walls: U 3 or more cells from the coast agrees within {du:.2e} of its maximum (<= 2 %)")

# island: a 6 x 4 block of land in the ice's path
land = np.zeros((30, 30), dtype=int)
land[12:18, 18:22] = 1
mask = write_mask("island.txt", land)
for n in (1, 2):
    prefix, _ = run(n, f"island_n{n}", "-grid_nx", "30", "-grid_ny", "30", "-grid_lx", "12000", "-grid_ly", "12000", "-grid_mask_file", mask,
                    "-ice_init_box", "0,6800,2000,10000", *common[:-4], "-ts_max_time", "7200", "-output_particles", "1")
    s = json.load(open(prefix + ".json"))
    out = icepic_read.open_run(prefix)
    M, U, V = out.field("M"), out.field("U", -1), out.field("V", -1)
    pos = out.particles(-1)["position"]
    dx = 12000 / 30
    ci, cj = (pos[:, 0] // dx).astype(int), (pos[:, 1] // dx).astype(int)
    check_that(np.all(M[:, land == 1] == 0.0), f"{n} rank(s): no ice mass on land cells at any output step")
    check_that(not np.any(land[cj, ci]), f"{n} rank(s): no particle inside land ({len(pos)} particles)")
    uland = np.zeros_like(U, dtype=bool)
    uland[:, 1:-1] = (land[:, :-1] == 1) | (land[:, 1:] == 1)
    vland = np.zeros_like(V, dtype=bool)
    vland[1:-1, :] = (land[:-1, :] == 1) | (land[1:, :] == 1)
    check_that(np.all(U[uland] == 0) and np.all(V[vland] == 0), f"{n} rank(s): no flow through the coast faces")
    check_that(abs(s["mass_final_kg"] / s["mass_initial_kg"] - 1) <= 1e-12 and s["mass_grid_rel_error_max"] <= 1e-12,
               f"{n} rank(s): mass conserved (grid against particles within {s['mass_grid_rel_error_max']:.1e})")
    check_that(s["max_mean_thickness_m"] > 0.25, f"{n} rank(s): ice piles up against the island (max mean thickness "
               f"{s['max_mean_thickness_m']:.3f} m from 0.2 m)")

# a mask with the wrong number of columns
bad = write_mask("bad.txt", np.zeros((30, 29), dtype=int))
for n in (1, 2, 3):
    _, out = run(n, f"bad_n{n}", "-grid_nx", "30", "-grid_ny", "30", "-grid_mask_file", bad, *common, expect_fail=True)
    check_that("Option -grid_mask_file" in out and "-grid_nx is 30" in out, f"{n} rank(s): a mask of the wrong size is refused by name")

icepicrun.finish()
print("all land checks passed")
