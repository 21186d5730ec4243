#!/usr/bin/env python3
"""The snow of the initial ice file (-ice_init_file's sisnthick, -ice_init_snow_var): carried by the particles,
deposited with their ice's weights, and moved with as mass.

  1. a file of uniform snow gives the first step of the uniform load (-snow_thickness) to rounding, on 1 and 2 ranks;
  2. its snow is conserved as the ice converges, and thickens on the ice it rides (h_s above the file's where the
     ice ridged), the grid's snow volume equal to the particles';
  3. snow over half a basin with a land rim: the deposit holds the file's snow, interpolated to the cells, exactly;
     1 and 2 ranks agree;
  4. a restart carries the snow bitwise;
  5. a file without snow leaves it out: no snow in the summary, the output or the checkpoint;
  6. bad snow is refused naming it, on 1 and 2 ranks.

Usage: check-snow-field.py ICEPIC WORKDIR"""
import os
import shutil
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

try:
    import h5py
    import netCDF4
except ImportError:
    sys.exit("check-snow-field.py needs h5py and netCDF4-python (Debian: python3-h5py python3-netcdf4; tools/setup.sh)")

icepic, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
NX, L = 20, 20000.0
DX = L / NX
XK = np.arange(-1.0, 22.0)  # the file's grid (km): nodes 1 km apart over the 20 km basin
BASE = ["-grid_nx", str(NX), "-grid_ny", str(NX), "-grid_lx", str(L), "-grid_ly", str(L), "-wind_speed", "15",
        "-wind_direction", "270", "-coriolis_f", "1.46e-4", "-ts_dt", "300", "-output_interval", "1800",
        "-particles_per_cell", "2"]


def ice_file(name, snow):
    """0.2 m of ice at full cover over the basin, with snow(X km) on it (None: no snow variable)"""
    path = os.path.join(work, name + ".nc")
    with netCDF4.Dataset(path, "w") as d:
        d.createDimension("y", len(XK))
        d.createDimension("x", len(XK))
        for a in ("x", "y"):
            d.createVariable(a, "f8", (a,))[:] = XK
            d[a].units = "km"
        X, _ = np.meshgrid(XK, XK)
        d.createVariable("sithick", "f8", ("y", "x"))[:] = np.full(X.shape, 0.2)
        d["sithick"].units = "m"
        d.createVariable("siconc", "f8", ("y", "x"))[:] = np.ones(X.shape)
        d["siconc"].units = "1"
        if snow is not None:
            d.createVariable("sisnthick", "f8", ("y", "x"))[:] = snow(X)
            d["sisnthick"].units = "m"
    return path


def run(n, name, args, fail=False):
    s, out = icepicrun.run(icepic, n, os.path.join(work, name), [*BASE, *args], expect_fail=fail)
    return s, out


def fields(name):
    with h5py.File(os.path.join(work, name + ".h5")) as f:
        return {k: f[k][()] for k in f if isinstance(f[k], h5py.Dataset)}


uniform = ice_file("uniform", lambda X: np.full(X.shape, 0.3))
bare = ice_file("bare", None)

# 1. uniform snow from the file against the uniform load, over the first step (before any ice has moved, the two are
# the same snow: rho_s h_s N on every cell)
for n in (1, 2):
    run(n, f"u_step_{n}", ["-ice_init_file", uniform, "-ts_max_time", "300", "-output_interval", "300"])
    run(n, f"l_step_{n}", ["-ice_init_file", bare, "-snow_thickness", "0.3", "-ts_max_time", "300",
                                  "-output_interval", "300"])
    run(n, f"z_step_{n}", ["-ice_init_file", bare, "-ts_max_time", "300", "-output_interval", "300"])
    fa, fb, fz = fields(f"u_step_{n}"), fields(f"l_step_{n}"), fields(f"z_step_{n}")
    du = max(np.abs(fa[k][-1] - fb[k][-1]).max() for k in ("U", "V")) / np.abs(fb["U"][-1]).max()
    snowless = max(np.abs(fz[k][-1] - fb[k][-1]).max() for k in ("U", "V")) / np.abs(fb["U"][-1]).max()
    check_that(du < 1e-12 and snowless > 1e-2,
               f"{n} rank(s): 0.3 m of snow from the file moves as -snow_thickness 0.3 over the first step: velocities "
               f"within {du:.1e} of the largest (< 1e-12); without snow they differ by {snowless:.2f}")

# 2. conserved and carried: 2 h of a west wind piles the ice against the east wall
s, _ = run(2, "u_run", ["-ice_init_file", uniform, "-ts_max_time", "7200", "-output_particles", "true"])
f = fields("u_run")
want = 0.3 * L * L
vol_grid = [float((f["hs"][k] * f["N"][k]).sum() * DX * DX) for k in range(len(f["time"]))]
rel0 = abs(vol_grid[0] / want - 1)
relg = max(abs(v / want - 1) for v in vol_grid)
relp = abs(s["snow_volume_m3"] / want - 1)
ice = f["N"][0] > 0
h0 = np.abs(f["hs"][0][ice] - 0.3).max()
ridged = f["hi"][-1] > 0.25
hs_ridge = float(f["hs"][-1][ridged].min()) if ridged.any() else 0.0
# every particle carries snow in proportion to its ice, and both deposit with the same weights: V_s / M is the file's
# rho-free ratio 0.3 / (910 0.2) on every cell with ice, wherever the ice went
last = f["M"][-1] > 0
ratio = float(np.abs(f["hs"][-1][last] * f["N"][-1][last] / f["M"][-1][last] / (0.3 / (910 * 0.2)) - 1).max())
check_that(s.get("snow") == "field" and h0 < 1e-12 and rel0 < 1e-12 and relg < 1e-12 and relp < 1e-12,
           f"2 ranks, 2 h: the snow starts at 0.3 m on the ice within {h0:.1e} and its volume "
           f"({want:.4e} m^3) is kept by the grid within {relg:.1e} at every record and by the particles within {relp:.1e}")
check_that(ridged.sum() > 0 and hs_ridge > 0.32 and ratio < 1e-12,
           f"where the ice ridged ({int(ridged.sum())} cells of h_i above 0.25 m) its snow thickened with it (h_s at least "
           f"{hs_ridge:.3f} m); snow volume over ice mass is the file's on every cell with ice within {ratio:.1e}")
with h5py.File(os.path.join(work, "u_run.h5")) as h:
    last = sorted(h["particles"])[-1]
    pv = float(h["particles"][last]["snow"][()].sum())
    units = h["hs"].attrs["units"]
    units = units.decode() if isinstance(units, bytes) else str(units)
check_that(abs(pv / want - 1) < 1e-12 and units == "m",
           f"the particles' records hold their snow ({pv:.6e} m^3), and h_s has units '{units}'")

# 3. snow over the east half, a land rim of one cell: the deposit is the file's snow, bilinear at the cell centres
half = ice_file("half", lambda X: np.where(X < 10, 0.0, 0.5))
xc = (np.arange(NX) + 0.5) * DX / 1e3
cell_snow = np.interp(xc, XK, np.where(XK < 10, 0.0, 0.5))
sea = np.ones((NX, NX), bool)
sea[0, :] = sea[-1, :] = sea[:, 0] = sea[:, -1] = False
want = float((np.tile(cell_snow, (NX, 1)) * sea).sum() * DX * DX)
res = {}
for n in (1, 2):
    s, _ = run(n, f"half_{n}", ["-ice_init_file", half, "-grid_land_rim", "1", "-ts_max_time", "3600"])
    f = fields(f"half_{n}")
    v0 = float((f["hs"][0] * f["N"][0]).sum() * DX * DX)
    far = sea.copy()
    far[:, 6:14] = False  # the kernel's tails reach 4 cells: the cells farther from the snow's edge hold the file's value
    e = np.abs(f["hs"][0][far] - np.tile(cell_snow, (NX, 1))[far]).max()
    res[n] = (s, f)
    check_that(abs(v0 / want - 1) < 1e-12 and abs(s["snow_volume_m3"] / want - 1) < 1e-12 and e < 1e-12,
               f"{n} rank(s), snow over the east half, a land rim: the deposit's volume {v0:.6e} m^3 and the particles' "
               f"{s['snow_volume_m3']:.6e} against the file's {want:.6e}; h_s away from the snow's edge within {e:.1e}")
dk = abs(res[1][0]["kinetic_energy_J"] / res[2][0]["kinetic_energy_J"] - 1)
dh = np.abs(res[1][1]["hs"][-1] - res[2][1]["hs"][-1]).max()
check_that(dk < 1e-9 and dh < 1e-9, f"1 and 2 ranks agree: kinetic energy within {dk:.1e}, h_s within {dh:.1e} m")

# 4. a restart carries the snow bitwise (2 ranks)
ck = ["-ice_init_file", half, "-ts_max_time", "3600", "-checkpoint_interval", "1800"]
run(2, "ck_C", ck)
run(2, "ck_H", [*ck, "-ts_max_time", "1800"])
run(2, "ck_R", [*ck, "-restart_file", os.path.join(work, "ck_H_checkpoint.h5")])
with h5py.File(os.path.join(work, "ck_C_checkpoint.h5")) as a, h5py.File(os.path.join(work, "ck_R_checkpoint.h5")) as b:
    same = "snow" in a["particles"] and all(np.array_equal(a["particles"][k][()], b["particles"][k][()])
                                            for k in a["particles"]) and np.array_equal(a["U"][()], b["U"][()])
check_that(same, "2 ranks: continuous and restarted at t = 1800 s end with the same particles (their snow among them) "
           "and velocities, bitwise")

# 5. no snow in the file: none allocated, none written
s, _ = run(2, "bare_run", ["-ice_init_file", bare, "-ts_max_time", "600", "-checkpoint_interval", "600",
                           "-output_particles", "true"])
with h5py.File(os.path.join(work, "bare_run.h5")) as h, h5py.File(os.path.join(work, "bare_run_checkpoint.h5")) as c:
    first = sorted(h["particles"])[0]
    left_out = "hs" not in h and "snow" not in h["particles"][first] and "snow" not in c["particles"]
check_that("snow" not in s and "snow_volume_m3" not in s and left_out,
           "a file without snow: no snow in the summary, the output fields, the particles' records or the checkpoint")

# 6. refused, naming what is wrong
deep = ice_file("deep", lambda X: np.where(X < 10, 0.3, 12.0))
text = os.path.join(work, "ice.txt")
with open(text, "w") as t:
    t.write("# h_i, then N\n" + ("0.2 " * NX + "\n") * NX + ("1 " * NX + "\n") * NX)
bad = [
    ("snow deeper than 10 m", ["-ice_init_file", deep], ["'sisnthick'", "snow thickness of 12", "[0, 10]"]),
    ("the uniform load beside the field", ["-ice_init_file", uniform, "-snow_thickness", "0.1"],
     ["replaces the uniform -snow_thickness"]),
    ("a snow variable the file has not", ["-ice_init_file", uniform, "-ice_init_snow_var", "snowdepth"],
     ["-ice_init_snow_var snowdepth", "no variable 'snowdepth'"]),
    ("a text file", ["-ice_init_file", text, "-ice_init_snow_var", "sisnthick"], ["needs a netCDF -ice_init_file"]),
    ("Eulerian transport", ["-ice_init_file", uniform, "-transport", "upwind"], ["needs -transport pic"]),
]
for what, args, words in bad:
    for n in (1, 2):
        r = icepicrun.launch(icepic, n, [*BASE, *args, "-ts_max_time", "300", "-icepic_quiet"],
                             os.path.join(work, "bad"), timeout=120)
        missing = [w for w in words if w not in r.out]
        check_that(r.rc != 0 and not missing, f"{what}, {n} rank(s): exit {r.rc}, the message names it"
                   + (f" (missing {missing}: {r.out[-600:]})" if missing else ""))

icepicrun.finish()
