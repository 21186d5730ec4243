#!/usr/bin/env python3
"""Writes the SYNTHETIC gridded inputs of options/liaodong-gridded.opts, in the format real ones come in:

- options/data/liaodong/storm_wind.nc: the 10 m wind of a winter storm over the Bohai on ERA5's 0.25 degree lon/lat
  grid (117-125 E, 36-43 N, latitude descending), every 6 h for 78 h from 2025-01-20 00:00 UTC, as packed shorts with
  scale_factor and add_offset, as ERA5 ships it. The storm is a moving low, not a reanalysis: its centre goes from
  (116.0 E, 42.5 N) to (127.0 E, 38.5 N) in 78 h (about 15 km/h to the east-south-east), its tangential wind is
  v(r) = 14 m/s (r/R) exp(1 - r/R) with R = 350 km (counter-clockwise), turned 20 degrees in toward the centre
  (surface inflow), over a background north-westerly of 4 m/s, which is the cold-air outbreak behind such lows.
- options/data/liaodong/ice_chart.nc: an initial ice field on a 0.05 degree grid from the bay's head southward, as an
  ice chart gives it: thickness (sithick, m) 0.25 m at 41.0 N thinning to 0.08 m at the edge, 40.2 N, concentration
  (siconc, %) 95 % to 60 %, no ice south of the edge; given over land too, where the run's own mask leaves it out.

Both fields are made up from the stated parameters; they are not observations of any winter.

usage: tools/liaodong-gridded.py [OUTDIR]   (default options/data/liaodong)
"""
import datetime
import os
import sys

import numpy as np

try:
    import netCDF4
except ImportError:
    sys.exit("needs netCDF4-python (Debian: python3-netcdf4)")

here = os.path.dirname(os.path.abspath(__file__))
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "options", "data", "liaodong")
START = datetime.datetime(2025, 1, 20)
HOURS = np.arange(0, 78 + 1, 6)
TRACK = ((116.0, 42.5), (127.0, 38.5))  # the low's centre at 0 and 78 h (degrees)
VMAX, RMAX, INFLOW = 14.0, 350.0, 20.0  # m/s, km, degrees
BACKGROUND = (4.0, 315.0)  # m/s, the direction it blows from (degrees): a north-westerly


def storm(lon, lat, h):
    f = h / 78.0
    lc = TRACK[0][0] + f * (TRACK[1][0] - TRACK[0][0])
    pc = TRACK[0][1] + f * (TRACK[1][1] - TRACK[0][1])
    dx = (lon - lc) * np.cos(np.radians(pc)) * 111.2  # km east of the centre
    dy = (lat - pc) * 111.2
    r = np.hypot(dx, dy) + 1e-9
    vt = VMAX * (r / RMAX) * np.exp(1 - r / RMAX)
    a = np.radians(INFLOW)
    # counter-clockwise tangent (-dy, dx)/r turned toward the centre by the inflow angle
    ue = vt * (-dy / r * np.cos(a) - dx / r * np.sin(a))
    ve = vt * (dx / r * np.cos(a) - dy / r * np.sin(a))
    sp, d = BACKGROUND
    return ue - sp * np.sin(np.radians(d)), ve - sp * np.cos(np.radians(d))


def pack(v, a):
    """v into shorts as ERA5 packs a field: scale and offset from its range."""
    lo, hi = float(np.nanmin(a)), float(np.nanmax(a))
    v.scale_factor = (hi - lo) / (2 ** 16 - 4) or 1.0  # the extremes at +-32766: -32767 is the fill
    v.add_offset = 0.5 * (hi + lo)
    v[:] = a


def write_wind(path):
    lon = np.arange(117.0, 125.0 + 1e-9, 0.25)
    lat = np.arange(43.0, 36.0 - 1e-9, -0.25)
    L, P = np.meshgrid(lon, lat)
    u = np.array([storm(L, P, h)[0] for h in HOURS])
    v = np.array([storm(L, P, h)[1] for h in HOURS])
    with netCDF4.Dataset(path, "w", format="NETCDF4") as d:
        d.title = "SYNTHETIC 10 m wind of a moving winter low over the Bohai (tools/liaodong-gridded.py); not a reanalysis"
        d.Conventions = "CF-1.8"
        d.createDimension("time", None)
        d.createDimension("latitude", len(lat))
        d.createDimension("longitude", len(lon))
        t = d.createVariable("time", "i4", ("time",))
        t.units, t.calendar, t.standard_name = "hours since 1900-01-01 00:00:00.0", "gregorian", "time"
        t[:] = netCDF4.date2num([START + datetime.timedelta(hours=int(h)) for h in HOURS], t.units, t.calendar)
        x = d.createVariable("longitude", "f4", ("longitude",))
        x.units, x.standard_name, x[:] = "degrees_east", "longitude", lon
        y = d.createVariable("latitude", "f4", ("latitude",))
        y.units, y.standard_name, y[:] = "degrees_north", "latitude", lat
        for name, a, std in (("u10", u, "eastward_wind"), ("v10", v, "northward_wind")):
            var = d.createVariable(name, "i2", ("time", "latitude", "longitude"), fill_value=-32767)
            var.units, var.standard_name = "m s**-1", std
            var.long_name = f"10 metre {'U' if name == 'u10' else 'V'} wind component"
            pack(var, a)


def write_ice(path):
    # values everywhere, land included: the run's own mask decides which cells are sea (a chart on another coastline
    # would leave sea cells of the run without a value)
    lon = np.arange(119.0, 123.0 + 1e-9, 0.05)
    lat = np.arange(38.0, 41.5 + 1e-9, 0.05)
    ny, nx = len(lat), len(lon)
    L, P = np.meshgrid(lon, lat)
    s = np.clip((P - 40.2) / (41.0 - 40.2), 0, 1)
    ice = P >= 40.2
    hi = np.where(ice, 0.08 + (0.25 - 0.08) * s, 0.0)
    ci = np.where(ice, 60 + (95 - 60) * s, 0.0)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as d:
        d.title = "SYNTHETIC initial ice of Liaodong Bay, from the bay's head to an edge at 40.2 N (tools/liaodong-gridded.py)"
        d.Conventions = "CF-1.8"
        d.createDimension("lat", ny)
        d.createDimension("lon", nx)
        x = d.createVariable("lon", "f8", ("lon",))
        x.units, x[:] = "degrees_east", lon
        y = d.createVariable("lat", "f8", ("lat",))
        y.units, y[:] = "degrees_north", lat
        v = d.createVariable("sithick", "f4", ("lat", "lon"), fill_value=np.float32(-9999))
        v.units, v.standard_name, v.long_name = "m", "sea_ice_thickness", "ice thickness where there is ice"
        v[:] = hi
        v = d.createVariable("siconc", "f4", ("lat", "lon"), fill_value=np.float32(-9999))
        v.units, v.standard_name, v.long_name = "%", "sea_ice_area_fraction", "ice concentration"
        v[:] = ci


os.makedirs(out, exist_ok=True)
write_wind(os.path.join(out, "storm_wind.nc"))
write_ice(os.path.join(out, "ice_chart.nc"))
print(f"wrote {out}/storm_wind.nc and {out}/ice_chart.nc (SYNTHETIC)")
