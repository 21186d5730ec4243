#!/usr/bin/env python3
"""The output as netCDF readers see it: xarray.open_dataset("P.h5") gives every grid field with its dimensions,
coordinates and times, equal to what the file holds, with CF attributes; on 1 and 2 ranks, for a dated run with land
(times decoded to dates of -start_date in its calendar), an undated one (plain seconds) and a geographic grid (its
longitudes and latitudes). ncdump (netCDF-C itself) reads the same dimensions.

usage: check-cf-output.py ICEPIC WORKDIR
"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

try:
    import xarray as xr
except ImportError:
    sys.exit("check-cf-output.py needs xarray with netCDF4 (Debian: python3-xarray python3-netcdf4; tools/setup.sh)")

icepic, work = sys.argv[1:3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
opts = os.path.join(icepicrun.TOP, "options")
BASIN = ["-options_file", os.path.join(opts, "basin.opts"), "-ts_max_time", "1800", "-output_interval", "600"]
CELL = {"h": None, "hi": "sea_ice_thickness", "N": "sea_ice_area_fraction", "M": "sea_ice_amount",
        "uc": "sea_ice_x_velocity", "vc": "sea_ice_y_velocity"}
FACE = {"U": ("y", "x_face", "sea_ice_x_velocity"), "V": ("y_face", "x", "sea_ice_y_velocity")}


def compare(prefix, label, dated=None, calendar=None, geographic=False, land=False):
    ds = xr.open_dataset(prefix + ".h5")
    with h5py.File(prefix + ".h5", "r") as f:
        nx, ny, dx, dy = int(f.attrs["nx"]), int(f.attrs["ny"]), float(f.attrs["dx"]), float(f.attrs["dy"])
        steps = int(f.attrs["steps"])
        t = f["time"][:]
        check_that(ds.sizes.get("time") == steps == len(t) and ds.sizes.get("x") == nx and ds.sizes.get("y") == ny and
                   ds.sizes.get("x_face") == nx + 1 and ds.sizes.get("y_face") == ny + 1,
                   f"{label}: dimensions {dict(ds.sizes)} ({steps} steps, {nx} x {ny} cells)")
        check_that(np.allclose(ds.x.values, (np.arange(nx) + 0.5) * dx, rtol=1e-14) and
                   np.allclose(ds.y.values, (np.arange(ny) + 0.5) * dy, rtol=1e-14) and
                   np.allclose(ds.x_face.values, np.arange(nx + 1) * dx, rtol=1e-14) and
                   np.allclose(ds.y_face.values, np.arange(ny + 1) * dy, rtol=1e-14) and ds.x.attrs.get("units") == "m",
                   f"{label}: x, y at the cell centres and x_face, y_face at the faces (m)")
        if dated:
            want = np.datetime64(dated) + (t * 1e9).astype("timedelta64[ns]")
            got = ds.time.values  # cftime dates in a calendar other than the standard one (no leap day in the run)
            if got.dtype == object:
                got = np.array([np.datetime64(d.isoformat()) for d in got]).astype("datetime64[ns]")
            check_that(np.issubdtype(got.dtype, np.datetime64) and np.array_equal(got, want) and
                       ds.time.encoding.get("calendar") == (calendar or "standard"),
                       f"{label}: times decoded to dates from {dated} ({ds.time.encoding.get('calendar')}): {got[0]} .. {got[-1]}")
        else:
            check_that(ds.time.dtype.kind == "f" and np.array_equal(ds.time.values, t) and ds.time.attrs["units"] == "s",
                       f"{label}: an undated run's times are seconds {list(ds.time.values)}")
        for name, std in CELL.items():
            v = ds[name]
            check_that(v.dims == ("time", "y", "x") and np.array_equal(v.values, f[name][:]) and "units" in v.attrs and
                       "long_name" in v.attrs and v.attrs.get("standard_name") == std,
                       f"{label}: {name}{v.dims} equals the file, units {v.attrs.get('units')}, standard_name {std}")
        for name, (ydim, xdim, std) in FACE.items():
            v = ds[name]
            check_that(v.dims == ("time", ydim, xdim) and np.array_equal(v.values, f[name][:]) and
                       v.attrs.get("standard_name") == std and v.attrs.get("units") == "m s-1",
                       f"{label}: {name}{v.dims} equals the file")
        if land:
            check_that("land" in ds and ds.land.dims == ("y", "x") and np.array_equal(ds.land.values, f["land"][:]),
                       f"{label}: the land mask on (y, x)")
        if geographic:
            lon, lat = ds["lon"], ds["lat"]
            check_that(lon.dims == ("x",) and lat.dims == ("y",) and "lon" in ds.hi.coords and "lat" in ds.hi.coords and
                       lon.attrs.get("units") == "degrees_east" and np.all(np.diff(lon.values) > 0) and
                       np.all(np.diff(lat.values) > 0),
                       f"{label}: longitudes {lon.values[0]:.3f}..{lon.values[-1]:.3f}, latitudes "
                       f"{lat.values[0]:.3f}..{lat.values[-1]:.3f} as coordinates of the cell fields")
    check_that(ds.attrs.get("Conventions") == "CF-1.8" and ds.attrs.get("status") == "completed",
               f"{label}: Conventions {ds.attrs.get('Conventions')}, status {ds.attrs.get('status')}")
    ds.close()
    if shutil.which("ncdump"):
        head = subprocess.run(["ncdump", "-h", prefix + ".h5"], capture_output=True, text=True).stdout
        check_that("time = UNLIMITED" in head and "double hi(time, y, x)" in head and "phony_dim" not in head.split("group:")[0],
                   f"{label}: ncdump sees time, y, x (no phony dimensions at the root)")


for n in (1, 2):
    p = os.path.join(work, f"dated{n}")
    icepicrun.run(icepic, n, p, [*BASIN, "-grid_land_rim", "2", "-start_date", "2025-01-20T06:00:00", "-calendar", "noleap"])
    compare(p, f"dated basin with land, {n} rank(s)", dated="2025-01-20T06:00:00", calendar="noleap", land=True)
p = os.path.join(work, "undated")
icepicrun.run(icepic, 2, p, BASIN)
compare(p, "undated basin, 2 ranks")
p = os.path.join(work, "geo")
icepicrun.run(icepic, 2, p, ["-options_file", os.path.join(opts, "liaodong.opts"), "-ts_max_time", "3600",
                             "-output_interval", "1800", "-start_date", "2025-01-20"], cwd=icepicrun.TOP)
compare(p, "Liaodong Bay (geographic, land), 2 ranks", dated="2025-01-20", geographic=True, land=True)
icepicrun.finish()
