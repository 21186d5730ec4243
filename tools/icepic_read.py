#!/usr/bin/python3
"""A small reader of IcePIC's output: the fields of P.h5 as numpy arrays with their coordinates and times, the
particles of each step, and the summary P.json.

    import icepic_read                            # tools/ on PYTHONPATH (ctest sets it)
    run = icepic_read.open_run("out/ridging")     # P.h5 (and P.json when there is one)
    h = run.field("h")                            # (steps, ny, nx), mean thickness (m), whole steps only
    x, y = run.coords("h")                        # cell centres (m): x (nx,), y (ny,)
    t = run.times                                 # (steps,) seconds
    p = run.particles(-1)                         # dict of arrays of the last step's particles, and its "time"
    land = run.land                               # (ny, nx) booleans, True on land; None for a scene without land

Only whole output steps are returned: a run killed while writing leaves records beyond the root's `steps`
attribute, which belong to a step it did not finish. Files written before 2026-12-24 kept the grid fields in /fields;
they read the same. xarray reads the file too (`xarray.open_dataset("P.h5")`, netCDF-4 conventions), but sees every
record, whole or not. The layout is the README's ("Output (HDF5 layout)").

As a script, `tools/icepic_read.py PREFIX` prints what the file holds.
"""
import json
import os
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:  # a python3 other than the system's, earlier on the PATH
    sys.exit(f"icepic_read.py needs numpy and h5py, which {sys.executable} lacks ({e}): run it with Debian's "
             "/usr/bin/python3 (python3-numpy, python3-h5py: tools/setup.sh installs them), or pip install them into this Python")

CELL_FIELDS = ("h", "hi", "N", "M", "uc", "vc")


class Run:
    def __init__(self, prefix):
        self.prefix = prefix
        self.path = prefix + ".h5"
        self.summary = None
        if os.path.exists(prefix + ".json"):
            with open(prefix + ".json") as s:
                self.summary = json.load(s)
        if not os.path.exists(self.path) and self.summary is not None:  # a run with -output_fields 0: the summary only
            self.path = None
            self.nx = self.ny = None
            self.status, self.complete = self.summary.get("status"), self.summary.get("status") == "completed"
            self.steps, self.names, self.times, self.particle_steps, self.land = 0, [], None, [], None
            return
        with h5py.File(self.path, "r") as f:
            a = f.attrs
            self.nx, self.ny = int(a["nx"]), int(a["ny"])
            self.dx, self.dy = float(a["dx"]), float(a["dy"])
            self.lx, self.ly = float(a["lx"]), float(a["ly"])
            self.status = a["status"].decode() if "status" in a else None
            self.complete = bool(a.get("complete", 0))
            self.group = "fields" if "fields" in f else "/"  # the grid fields sat in /fields before 2026-12-24
            g = f[self.group]
            self.steps = int(g.attrs.get("steps", 0))
            self.names = sorted(n for n in g if isinstance(g[n], h5py.Dataset) and g[n].ndim == 3)
            if "time" in g:
                self.times = g["time"][: self.steps].reshape(-1).astype(float)
            else:  # files written before the records carried their times: the particle groups', if any
                groups = sorted(f["particles"].keys())[: self.steps] if "particles" in f else []
                self.times = np.array([float(f["particles"][g].attrs["time"]) for g in groups]) if groups else None
            self.particle_steps = sorted(f["particles"].keys())[: self.steps] if "particles" in f else []
            mask = f["land"] if "land" in f else f["grid"]["land"] if "grid" in f and "land" in f["grid"] else None
            self.land = mask[:] > 0.5 if mask is not None else None

    def _fields(self):
        if self.path is None:
            raise KeyError(f"{self.prefix} has no HDF5 fields (the run had -output_fields 0): only its summary, run.summary")

    def field(self, name, step=None):
        """The whole steps of field name, (steps, rows, columns); or one step (negative from the end)."""
        self._fields()
        with h5py.File(self.path, "r") as f:
            d = f[self.group][name]
            if step is None:
                return d[: self.steps]
            k = step if step >= 0 else self.steps + step
            if not 0 <= k < self.steps:
                raise IndexError(f"step {step} of {self.steps} whole steps in {self.path}")
            return d[k]

    def coords(self, name):
        """x (columns) and y (rows) of field name's points (m): cell centres, x-faces (U) or y-faces (V)."""
        xc = (np.arange(self.nx) + 0.5) * self.dx
        yc = (np.arange(self.ny) + 0.5) * self.dy
        if name == "U":
            return np.arange(self.nx + 1) * self.dx, yc
        if name == "V":
            return xc, np.arange(self.ny + 1) * self.dy
        return xc, yc

    def velocity(self, step=-1):
        """The cell-centred velocity (u, v) of one step (m/s), each (ny, nx)."""
        return self.field("uc", step), self.field("vc", step)

    def particles(self, step=-1):
        """The particles of one whole step: position (np, 2), velocity (np, 2), mass, density, h0, hi, N, and time."""
        if not self.particle_steps:
            raise KeyError(f"{self.path} holds no particles (the run had -output_particles false)")
        g = self.particle_steps[step]
        with h5py.File(self.path, "r") as f:
            grp = f["particles"][g]
            out = {k: grp[k][:] for k in grp}
            out["time"] = float(grp.attrs["time"])
        return out


def open_run(prefix):
    """Opens the output of the run with -output_prefix prefix (P.h5 and, if there is one, P.json)."""
    if prefix.endswith(".h5"):
        prefix = prefix[:-3]
    return Run(prefix)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    r = open_run(sys.argv[1])
    if r.path is None:
        print(f"{r.prefix}: no HDF5 fields (-output_fields 0); summary: status {r.status}, {r.summary.get('steps')} steps")
        sys.exit(0)
    print(f"{r.path}: {r.nx} x {r.ny} cells of {r.dx:g} x {r.dy:g} m, status {r.status}, {r.steps} whole steps")
    if r.times is not None and len(r.times):
        print(f"  times {r.times[0]:g} to {r.times[-1]:g} s")
    print(f"  fields: {', '.join(r.names)}; particles at {len(r.particle_steps)} steps")
