#!/usr/bin/env python3
"""Gridded forcing from netCDF files (-forcing_wind_file, -forcing_current_file, -forcing_ssh_file), checked at the
faces through -output_forcing. The files are written here with netCDF4-python:
- a storm (a Gaussian low) moving east across a lon/lat grid with descending latitude, in netCDF-4 with packed shorts
  (scale_factor, add_offset, _FillValue) as ERA5 ships its winds, at 0.25 and 0.125 degrees: the faces' wind equals
  the analytic field to the bilinear interpolation's error, which falls by about 4 when the spacing halves;
- linear fields on the model's own x/y grid (km), in netCDF-3 classic, in the noleap calendar: the current and the
  tilt force of a sea-surface height that is linear in x and y are reproduced to rounding;
- a global grid (longitudes 0..359) under a domain across the meridian, and longitudes -180..180;
- 1 and 2 ranks give the same faces; and each bad file is refused on 1 and 2 ranks, naming the file and the fault.

usage: check-forcing-files.py ICEPIC WORKDIR
"""
import datetime
import os
import shutil
import sys

import numpy as np

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

try:
    import netCDF4
    import xarray as xr
except ImportError:
    sys.exit("check-forcing-files.py needs netCDF4-python and xarray (Debian: python3-netcdf4 python3-xarray; tools/setup.sh)")

icepic, work = sys.argv[1:3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
R = 6371000.0
BOX = (119.5, 122.5, 38.5, 41.2)  # Liaodong Bay's grid, 0.1 degree cells
START = datetime.datetime(2025, 1, 20)
GEO = ["-grid_lonlat_box", ",".join(map(str, BOX)), "-grid_deg", "0.1", "-ts_dt", "3600", "-ts_max_time", "43200",
       "-output_interval", "21600", "-output_forcing", "-start_date", "2025-01-20", "-output_particles", "false"]


def storm(lon, lat, hours):
    """A low of 15 m/s at 60 km from its centre, moving east at 4 degrees a day across the bay: the wind (u, v)."""
    lc, pc = 118.5 + 4.0 * hours / 24.0, 39.8
    dx = (lon - lc) * np.cos(np.radians(pc)) * 111.2
    dy = (lat - pc) * 111.2
    r2 = (dx * dx + dy * dy) / 60.0 ** 2
    s = 15.0 * np.exp(0.5 * (1 - r2)) / 60.0  # a Rankine-like vortex, counter-clockwise
    return 3.0 - s * dy, s * dx


def write_storm(path, step, fmt="NETCDF4", packed=True, hours=(0, 6, 12, 18)):
    lon = np.arange(118.0, 124.0 + 1e-9, step)
    lat = np.arange(42.0, 37.0 - 1e-9, -step)  # descending, as ERA5
    with netCDF4.Dataset(path, "w", format=fmt) as d:
        d.createDimension("time", None)
        d.createDimension("latitude", len(lat))
        d.createDimension("longitude", len(lon))
        t = d.createVariable("time", "f8", ("time",))
        t.units, t.calendar = "hours since 1900-01-01 00:00:00", "gregorian"
        d.createVariable("longitude", "f4", ("longitude",))[:] = lon
        d["longitude"].units = "degrees_east"
        d.createVariable("latitude", "f4", ("latitude",))[:] = lat
        d["latitude"].units = "degrees_north"
        L, P = np.meshgrid(lon, lat)
        for name in ("u10", "v10"):
            if packed:
                v = d.createVariable(name, "i2", ("time", "latitude", "longitude"), fill_value=-32767)
                v.scale_factor, v.add_offset = 0.001, 2.0  # -30.8 to 34.8 m/s in steps of 1 mm/s
            else:
                v = d.createVariable(name, "f4", ("time", "latitude", "longitude"))
            v.units = "m s**-1"
        for k, h in enumerate(hours):
            t[k] = netCDF4.date2num(START + datetime.timedelta(hours=h), t.units, t.calendar)
            u, v = storm(L, P, h)
            d["u10"][k], d["v10"][k] = u, v


def faces_lonlat(ds, name):
    """Longitudes and latitudes of a face field's points on the geographic grid (its local projection)."""
    phi0 = 0.5 * (BOX[2] + BOX[3])
    xs = ds["x_face" if name.endswith("_u") else "x"].values
    ys = ds["y" if name.endswith("_u") else "y_face"].values
    lon = BOX[0] + xs / (R * np.cos(np.radians(phi0))) * 180 / np.pi
    lat = BOX[2] + ys / R * 180 / np.pi
    return np.meshgrid(lon, lat)


# 1. the moving storm at two resolutions, packed in netCDF-4, 1 and 2 ranks
errors = {}
for step in (0.25, 0.125):
    f = os.path.join(work, f"storm_{step}.nc")
    write_storm(f, step)
    runs = {}
    for n in (1, 2):
        p = os.path.join(work, f"storm_{step}_{n}")
        icepicrun.run(icepic, n, p, [*GEO, "-forcing_wind_file", f])
        runs[n] = xr.open_dataset(p + ".h5")
    a, b = runs[1], runs[2]
    check_that(np.array_equal(a.wind_u.values, b.wind_u.values) and np.array_equal(a.wind_v.values, b.wind_v.values),
               f"{step} degrees: 1 and 2 ranks give the same faces")
    err = 0.0
    for k in range(a.sizes["time"]):
        hours = float((a.time.values[k] - np.datetime64("2025-01-20")) / np.timedelta64(1, "h"))
        for name, c in (("wind_u", 0), ("wind_v", 1)):
            L, P = faces_lonlat(a, name)
            err = max(err, float(np.abs(a[name].values[k] - storm(L, P, hours)[c]).max()))
    errors[step] = err
    # the bilinear bound (h_lon^2 max|f_lon lon| + h_lat^2 max|f_lat lat|) / 8 over the domain, at 0, 6 and 12 h, and half
    # the packing's step
    fl, fp = np.linspace(BOX[0], BOX[1], 601), np.linspace(BOX[2], BOX[3], 541)
    L, P = np.meshgrid(fl, fp)
    bound = 0.0
    for h in (0, 6, 12):
        for c in (0, 1):
            f2 = storm(L, P, h)[c]
            fxx = np.abs(np.diff(f2, 2, axis=1)).max() / (fl[1] - fl[0]) ** 2
            fyy = np.abs(np.diff(f2, 2, axis=0)).max() / (fp[1] - fp[0]) ** 2
            bound = max(bound, step ** 2 * (fxx + fyy) / 8)
    bound += 0.0005
    check_that(a.sizes["time"] == 3 and err <= bound, f"{step} degrees: the faces' wind within {err:.4f} m/s of the storm at 0, "
               f"6 and 12 h (peak 15 m/s; the bilinear bound {bound:.4f})")
ratio = errors[0.25] / errors[0.125]
check_that(3.0 < ratio < 5.5, f"halving the file's spacing divides the error by {ratio:.2f} (second order: 4)")

# time: between two records the faces are the linear blend of the records' interpolants
f = os.path.join(work, "storm_0.25.nc")
p = os.path.join(work, "storm_mid")
icepicrun.run(icepic, 1, p, [*GEO[:-9], "-output_interval", "10800", "-output_forcing", "-start_date", "2025-01-20",
                             "-ts_max_time", "21600", "-forcing_wind_file", f])
m = xr.open_dataset(p + ".h5")
mid = m.wind_u.values[1]  # 3 h: halfway between the records of 0 and 6 h
blend = 0.5 * (m.wind_u.values[0] + m.wind_u.values[2])
check_that(np.abs(mid - blend).max() < 1e-12, f"at 3 h the faces are the mean of 0 h and 6 h (to {np.abs(mid - blend).max():.1e})")

# 2. linear fields on the model's x/y grid, netCDF-3 classic, noleap calendar, days since
XY = ["-grid_nx", "20", "-grid_ny", "16", "-grid_lx", "200000", "-grid_ly", "160000", "-ts_dt", "3600", "-ts_max_time", "7200",
      "-output_interval", "3600", "-output_forcing", "-start_date", "2030-03-01 00:00:00", "-calendar", "noleap",
      "-output_particles", "false"]
fx = os.path.join(work, "linear_xy.nc")
xk = np.linspace(-10, 210, 23)  # km, beyond the domain on each side
yk = np.linspace(-10, 170, 19)
with netCDF4.Dataset(fx, "w", format="NETCDF3_CLASSIC") as d:
    d.createDimension("time", None)
    d.createDimension("y", len(yk))
    d.createDimension("x", len(xk))
    t = d.createVariable("time", "f8", ("time",))
    t.units, t.calendar = "days since 2030-02-28", "noleap"
    d.createVariable("x", "f8", ("x",))[:] = xk
    d["x"].units = "km"
    d.createVariable("y", "f8", ("y",))[:] = yk
    d["y"].units = "km"
    X, Y = np.meshgrid(xk * 1e3, yk * 1e3)
    for name, units in (("uo", "m s-1"), ("vo", "m/s"), ("zos", "m")):
        d.createVariable(name, "f8", ("time", "y", "x")).units = units
    for k in range(3):
        t[k] = k  # 2030-02-28, -03-01, -03-02 (noleap: no 29 February)
        d["uo"][k] = 0.1 + 1e-6 * X - 2e-7 * Y + 0.01 * k
        d["vo"][k] = -0.05 + 3e-7 * X
        d["zos"][k] = 0.2 + 2e-6 * X - 1e-6 * Y
for n in (1, 2):
    p = os.path.join(work, f"linear_{n}")
    icepicrun.run(icepic, n, p, [*XY, "-forcing_current_file", fx, "-forcing_ssh_file", fx])
    ds = xr.open_dataset(p + ".h5")
    Xu, Yu = np.meshgrid(ds.x_face.values, ds.y.values)
    Xv, Yv = np.meshgrid(ds.x.values, ds.y_face.values)
    eu = ev = et = 0.0
    for k in range(ds.sizes["time"]):
        days = 1 + float(ds.time.values[k]) / 86400.0 if ds.time.dtype.kind == "f" else None
        if days is None:  # cftime dates in noleap
            d0 = ds.time.values[k]
            days = 1 + (d0.hour * 3600 + d0.minute * 60 + d0.second) / 86400.0
        eu = max(eu, float(np.abs(ds.current_u.values[k] - (0.1 + 1e-6 * Xu - 2e-7 * Yu + 0.01 * days)).max()))
        ev = max(ev, float(np.abs(ds.current_v.values[k] - (-0.05 + 3e-7 * Xv)).max()))
        tu = ds.tilt_u.values[k][:, 1:-1]  # inside: the domain's edge faces carry no tilt
        tv = ds.tilt_v.values[k][1:-1, :]
        et = max(et, float(np.abs(tu + 9.81 * 2e-6).max()), float(np.abs(tv - 9.81 * 1e-6).max()))
    check_that(eu < 1e-9 and ev < 1e-9, f"{n} rank(s): the current on the x/y grid (km, netCDF-3, noleap) to {max(eu, ev):.1e} m/s")
    check_that(et < 1e-12, f"{n} rank(s): the tilt force -g grad(xi) of a linear height to {et:.1e} m/s^2")

# NaN over land is no fault, where the land rim hides it; NaN over the sea is refused
def linear_variant(name, where):
    path = os.path.join(work, name + ".nc")
    shutil.copy(fx, path)
    with netCDF4.Dataset(path, "a") as d:
        a = d["uo"][:]
        a[:, where(yk)[:, None] | where(xk)[None, :]] = np.nan
        d["uo"][:] = a
    return path


nan_land = linear_variant("nan_land", lambda c: (c < 15) | (c > 185 - 40 * (len(c) == 19)))
for n in (1, 2):
    p = os.path.join(work, f"nan_land_{n}")
    icepicrun.run(icepic, n, p, [*XY, "-grid_land_rim", "2", "-forcing_current_file", nan_land])
    ds = xr.open_dataset(p + ".h5")
    Xu, Yu = np.meshgrid(ds.x_face.values, ds.y.values)
    sea = (Xu > 25e3) & (Xu < 175e3) & (Yu > 25e3) & (Yu < 135e3)  # faces whose four file points are all valid
    e = float(np.abs(ds.current_u.values[0] - (0.1 + 1e-6 * Xu - 2e-7 * Yu + 0.01))[sea].max())
    check_that(np.isfinite(ds.current_u.values).all() and e < 1e-9,
               f"{n} rank(s): NaN in the file over the land rim only: the run goes on, the sea's faces to {e:.1e} m/s")
nan_sea = linear_variant("nan_sea", lambda c: (c > 80) & (c < 120))
for n in (1, 2):
    r = icepicrun.launch(icepic, n, [*XY, "-forcing_current_file", nan_sea], os.path.join(work, "bad"), timeout=120)
    check_that(r.rc != 0 and "no valid value" in r.out and "-forcing_current_file" in r.out,
               f"NaN over the sea, {n} rank(s): exit {r.rc}, refused naming -forcing_current_file and 'no valid value'")

# 3. a global grid across the meridian, and longitudes -180..180
for lon0, label in ((0.0, "0..359"), (-180.0, "-180..179")):
    f = os.path.join(work, f"global_{lon0:g}.nc")
    lon = np.arange(lon0, lon0 + 360, 1.0)
    lat = np.arange(50.0, 70.01, 1.0)
    with netCDF4.Dataset(f, "w") as d:
        d.createDimension("lat", len(lat))
        d.createDimension("lon", len(lon))
        d.createVariable("lon", "f8", ("lon",))[:] = lon
        d["lon"].units = "degrees_east"
        d.createVariable("lat", "f8", ("lat",))[:] = lat
        d["lat"].units = "degrees_north"
        L, P = np.meshgrid(lon, lat)
        for name in ("u10", "v10"):
            d.createVariable(name, "f8", ("lat", "lon"))[:] = 2 + np.cos(np.radians(L)) + 0.01 * P  # constant in time
            d[name].units = "m s-1"
    p = os.path.join(work, f"global_{lon0:g}")
    icepicrun.run(icepic, 2, p, ["-grid_lonlat_box", "-1.5,1.5,60,61", "-grid_deg", "0.1", "-ts_dt", "3600", "-ts_max_time",
                                 "3600", "-output_forcing", "-output_particles", "false", "-forcing_wind_file", f])
    ds = xr.open_dataset(p + ".h5")
    phi0 = 60.5
    lonf = -1.5 + ds.x_face.values / (R * np.cos(np.radians(phi0))) * 180 / np.pi
    latc = 60 + ds.y.values / R * 180 / np.pi
    L, P = np.meshgrid(lonf, latc)
    e = float(np.abs(ds.wind_u.values[-1] - (2 + np.cos(np.radians(L)) + 0.01 * P)).max())
    check_that(e < 2e-4, f"longitudes {label} under a domain across 0: the faces' wind to {e:.1e} m/s (bilinear, 1 degree)")

# 5. the initial ice from a netCDF file: linear fields (bilinear reproduces them), the concentration in %, a land rim
fi = os.path.join(work, "ice_xy.nc")
with netCDF4.Dataset(fi, "w", format="NETCDF4_CLASSIC") as d:
    d.createDimension("y", len(yk))
    d.createDimension("x", len(xk))
    d.createVariable("x", "f8", ("x",))[:] = xk
    d["x"].units = "km"
    d.createVariable("y", "f8", ("y",))[:] = yk
    d["y"].units = "km"
    X, Y = np.meshgrid(xk * 1e3, yk * 1e3)
    d.createVariable("sithick", "f8", ("y", "x"))[:] = 0.25 + 1e-6 * X
    d["sithick"].units = "m"
    d.createVariable("siconc", "f8", ("y", "x"))[:] = 50 + 2e-4 * Y
    d["siconc"].units = "%"
ICE = [a for a in XY if a != "-output_forcing"] + ["-output_particles", "true", "-particles_per_cell", "3"]
for rim in (0, 2):
    for n in (1, 2):
        p = os.path.join(work, f"ice_{rim}_{n}")
        s, _ = icepicrun.run(icepic, n, p, [*ICE, "-grid_land_rim", str(rim), "-ice_init_file", fi])
        dx = dy = 10e3
        xc, yc = (np.arange(20) + 0.5) * dx, (np.arange(16) + 0.5) * dy
        Xc, Yc = np.meshgrid(xc, yc)
        sea = np.ones((16, 20), bool)
        if rim:
            sea[:rim, :] = sea[-rim:, :] = sea[:, :rim] = sea[:, -rim:] = False
        want = (910.0 * (0.25 + 1e-6 * Xc) * (0.5 + 2e-6 * Yc) * dx * dy)[sea].sum()
        rel = abs(s["mass_initial_kg"] - want) / want
        count = 9 * int(sea.sum())
        check_that(rel < 1e-12 and s["particles"] == count,
                   f"initial ice from netCDF, land rim {rim}, {n} rank(s): mass {s['mass_initial_kg']:.6e} kg against "
                   f"{want:.6e} (relative {rel:.1e}), {s['particles']} particles = 3 x 3 x {int(sea.sum())} sea cells")
r = icepicrun.launch(icepic, 2, [*ICE, "-ice_init_file", fi, "-ice_init_vars", "sithick,aice"], os.path.join(work, "bad"))
check_that(r.rc != 0 and "no variable 'aice'" in r.out and "-ice_init_file" in r.out,
           f"a missing initial-ice variable on 2 ranks: exit {r.rc}, named")

# 4. bad files, refused on 1 and 2 ranks, naming the file and the fault
good = os.path.join(work, "storm_0.25.nc")


def variant(name, edit):
    path = os.path.join(work, name + ".nc")
    shutil.copy(good, path)
    with netCDF4.Dataset(path, "a") as d:
        edit(d)
    return path


def nan_at_sea(d):
    d["u10"].set_auto_maskandscale(False)
    a = d["u10"][1]
    a[:] = -32767  # every point of record 1 filled
    d["u10"][1] = a


cases = [
    ("a missing file", os.path.join(work, "none.nc"), [], "none.nc"),
    ("a missing variable", good, ["-forcing_wind_vars", "u10,vwind"], "no variable 'vwind'"),
    ("a grid that does not cover the domain", good, ["-grid_lonlat_box", "123.5,125,38.5,40", "-grid_deg", "0.1"],
     "outside the file's grid"),
    ("a time axis that does not cover the run", good, ["-ts_max_time", "172800", "-output_interval", "86400"],
     "must cover the run"),
    ("times that do not increase", variant("backwards", lambda d: d["time"].__setitem__(2, d["time"][0])), [],
     "do not increase"),
    ("time units it does not know", variant("fortnights", lambda d: setattr(d["time"], "units", "fortnights since 1900-01-01")),
     [], "units 'fortnights since 1900-01-01'"),
    ("wind units it does not know", variant("knots", lambda d: setattr(d["u10"], "units", "knots")), [], "units 'knots'"),
    ("fill values over the sea", variant("filled", nan_at_sea), [], "no valid value"),
    ("a run without a start date", good, ["-start_date_none"], "-start_date"),
    ("another calendar", good, ["-calendar", "360_day"], "calendar"),
]
for what, f, extra, want in cases:
    for n in (1, 2):
        args = [a for a in GEO if a not in ("-start_date", "2025-01-20")] if "-start_date_none" in extra else list(GEO)
        extra2 = [a for a in extra if a != "-start_date_none"]
        if extra2[:1] == ["-grid_lonlat_box"]:
            k = args.index("-grid_lonlat_box")
            del args[k:k + 4]
        r = icepicrun.launch(icepic, n, [*args, *extra2, "-forcing_wind_file", f], os.path.join(work, "bad"), timeout=120)
        named = want in r.out and ("-forcing_wind_file" in r.out or "forcing_wind_file" in r.out)
        check_that(r.rc != 0 and named,
                   f"{what}, {n} rank(s): exit {r.rc}, the message names the option and says '{want}'")
icepicrun.finish()
