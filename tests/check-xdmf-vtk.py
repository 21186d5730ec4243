#!/usr/bin/env python3
"""The XDMF index read by VTK's XDMF reader (vtkXdmfReader, ParaView's): the grid in the x-y plane with x east, every
step at its time, every cell field and the velocity vector equal to the HDF5 file's, and the land mask where the scene
has land (none where it has none).

usage: check-xdmf-vtk.py ICEPIC WORKDIR
VTK comes from PyPI (the vtk wheel, pinned) into a virtual environment under WORKDIR, made on the first run; where it
cannot be installed the test says so and exits 77, which ctest reports as skipped.
"""
import os
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
import icepicrun  # noqa: E402

VTK = "vtk==9.3.1"
icepic, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
venv = os.path.join(work, "venv")
py = os.path.join(venv, "bin", "python")
if subprocess.run([py, "-c", "import vtk"], capture_output=True).returncode if os.path.exists(py) else True:
    made = subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", venv], capture_output=True, text=True)
    got = made.returncode == 0 and subprocess.run([py, "-m", "pip", "install", "-q", VTK], capture_output=True,
                                                  text=True).returncode == 0
    if not got:
        print(f"SKIP: {VTK} could not be installed from PyPI into {venv}; the XDMF index was not checked with VTK")
        sys.exit(77)

# the basin with a land rim 2 cells wide, so that the index carries the land mask; and without land, where it has none
prefix = os.path.join(work, "basin")
icepicrun.run(icepic, 2, prefix, ["-options_file", os.path.join(here, "..", "options", "basin.opts"), "-ts_max_time", "1800",
                                  "-output_interval", "600", "-grid_land_rim", "2"])
sea = os.path.join(work, "basin_sea")
icepicrun.run(icepic, 1, sea, ["-options_file", os.path.join(here, "..", "options", "basin.opts"), "-ts_max_time", "600",
                               "-output_interval", "600"])
CHECK = r'''
import sys
import h5py
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy
prefix, sea = sys.argv[1:3]
fails = 0
def check(ok, what):
    global fails
    print(("pass: " if ok else "FAIL: ") + what)
    fails += not ok
with h5py.File(prefix + ".h5", "r") as f:
    lx, ly, nx, ny = float(f.attrs["lx"]), float(f.attrs["ly"]), int(f.attrs["nx"]), int(f.attrs["ny"])
    times = f["/time"][:].reshape(-1)
    fields = {n: f["/" + n][:] for n in ("h", "hi", "N", "M", "uc", "vc")}
    land = f["/land"][:] if "/land" in f else None
check(land is not None and land.sum() == nx * ny - (nx - 4) * (ny - 4), "the HDF5 file holds the land rim in /land")
r = vtk.vtkXdmfReader()
r.SetFileName(prefix + ".xmf")
r.UpdateInformation()
ts = r.GetOutputInformation(0).Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS())
check(ts is not None and np.allclose(ts, times), f"VTK's steps {ts} are the records' times {list(times)} s")
for k, t in enumerate(ts or []):
    r.UpdateTimeStep(t)
    r.Update()
    d = r.GetOutputDataObject(0)
    b = d.GetBounds()
    if k == 0:
        check(np.allclose(b[:4], (0, lx, 0, ly)) and b[4] == 0 and b[5] <= 1,
              f"the grid lies in VTK's x-y plane, x east: bounds {b} (lx {lx:g} m, ly {ly:g} m)")
    cd = d.GetCellData()
    same = all(np.array_equal(vtk_to_numpy(cd.GetArray(n)), v[k].reshape(-1)) for n, v in fields.items())
    vel = vtk_to_numpy(cd.GetArray("velocity"))
    same_v = vel.shape in ((nx * ny, 2), (nx * ny, 3)) and np.array_equal(vel[:, 0], fields["uc"][k].reshape(-1)) and \
        np.array_equal(vel[:, 1], fields["vc"][k].reshape(-1)) and not vel[:, 2:].any()  # VTK pads it to 3 with 0
    check(same and same_v, f"step {k} at t = {t:g} s: h, hi, N, M, uc, vc and the velocity vector equal the HDF5 file's")
    got = cd.GetArray("land")
    check(got is not None and land is not None and np.array_equal(vtk_to_numpy(got), land.reshape(-1)),
          f"step {k}: the land mask equals the HDF5 file's /land")
r = vtk.vtkXdmfReader()
r.SetFileName(sea + ".xmf")
r.Update()
cd = r.GetOutputDataObject(0).GetCellData()
with h5py.File(sea + ".h5", "r") as f:
    check(cd.GetArray("land") is None and "land" not in f, "a scene without land has no mask, in the index or the file")
sys.exit(1 if fails else 0)
'''
sys.exit(subprocess.run([py, "-c", CHECK, prefix, sea]).returncode)
