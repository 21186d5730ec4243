#!/usr/bin/env python3
"""Checks a run's output files against the documented layout and against each other.

usage: check-output.py PREFIX
Reads PREFIX.h5, PREFIX.xmf and PREFIX.json. Exits non-zero, saying why, on the first mismatch.
"""
import json
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

import icepicrun  # noqa: E402
from icepicrun import check_that as check  # noqa: E402

prefix = sys.argv[1]
summary = json.load(open(prefix + ".json"))
for key in ["steps", "simulated_time_s", "wall_time_s", "ranks", "particles", "mass_initial_kg", "mass_final_kg",
            "max_mean_thickness_m", "snes_iterations", "ksp_iterations", "snes_failures"]:
    check(key in summary, f"summary has {key}")

with h5py.File(prefix + ".h5", "r") as f:
    nx, ny = int(f.attrs["nx"]), int(f.attrs["ny"])
    dx, dy = float(f.attrs["dx"]), float(f.attrs["dy"])
    nt = f["/h"].shape[0]
    check(nt == summary["output_steps"], f"{nt} output steps in HDF5, as the summary says")
    for name in ["h", "hi", "N", "M", "uc", "vc"]:
        check(f["/" + name].shape == (nt, ny, nx), f"/{name} has shape (steps, ny, nx)")
    check(f["/U"].shape == (nt, ny, nx + 1), "/U has shape (steps, ny, nx+1)")
    check(f["/V"].shape == (nt, ny + 1, nx), "/V has shape (steps, ny+1, nx)")
    times = f["/time"][:].reshape(-1)
    check(times.shape == (nt,) and times[0] == 0 and np.all(np.diff(times) > 0), "/time holds each record's time, rising")
    check(abs(times[-1] - summary["simulated_time_s"]) <= 1e-9 * summary["simulated_time_s"], "the last record is at the end time")
    check(float(f.attrs["time_last"]) == times[-1], "@time_last is the last record's time")
    M = f["/M"][-1]
    mass = M.sum() * dx * dy
    rel = abs(mass - summary["mass_final_kg"]) / summary["mass_final_kg"]
    check(rel < 1e-12, f"grid mass of the last step equals the particle mass (relative difference {rel:.1e} < 1e-12)")
    h = f["/h"][-1]
    check(np.allclose(h, M / summary["ice_density_kg_m3"], rtol=1e-14, atol=0), "h = M / rho_i")
    check(abs(h.max() - summary["max_mean_thickness_final_m"]) <= 1e-12 * h.max(),
          "the final max mean thickness is the last record's")
    # the run's largest: every record is one of the states it covers, and the basin's ice thins from its start
    peaks = [f["/h"][k].max() for k in range(nt)]
    at = int(np.argmin(np.abs(times - summary["max_mean_thickness_time_s"])))
    check(abs(summary["max_mean_thickness_m"] - max(peaks)) <= 1e-12 * max(peaks) and
          abs(peaks[at] - summary["max_mean_thickness_m"]) <= 1e-12 * peaks[at] and
          summary["max_mean_thickness_m"] > summary["max_mean_thickness_final_m"],
          f"max mean thickness over the run {summary['max_mean_thickness_m']:.6f} m, at t = "
          f"{summary['max_mean_thickness_time_s']:g} s, is the records' largest ({max(peaks):.6f} m), above the final "
          f"{summary['max_mean_thickness_final_m']:.6f} m")
    # the ice's mean velocity: its momentum over its mass where there is ice, so no faster than its fastest cell
    Mi, Ni = f["/M"][-1], f["/N"][-1]
    ice = Ni > 0.01
    mu = (Mi[ice] * f["/uc"][-1][ice]).sum() / Mi[ice].sum()
    mv = (Mi[ice] * f["/vc"][-1][ice]).sum() / Mi[ice].sum()
    err = np.hypot(mu - summary["mean_u_m_s"], mv - summary["mean_v_m_s"]) / np.hypot(mu, mv)
    check(err <= 1e-12 and np.hypot(mu, mv) <= summary["max_ice_speed_m_s"],
          f"mean ice velocity ({summary['mean_u_m_s']:.6f}, {summary['mean_v_m_s']:.2e}) m/s, mass-weighted over the ice "
          f"(the last record's within {err:.1e}), "
          f"within the largest ice speed {summary['max_ice_speed_m_s']:.6f} m/s")
    check(np.all(np.isfinite(f["/U"][-1])) and np.all(np.isfinite(f["/V"][-1])), "velocities are finite")
    U = f["/U"][-1]
    V = f["/V"][-1]
    check(np.all(U[:, 0] == 0) and np.all(U[:, -1] == 0), "U is zero on the closed west and east walls")
    check(np.all(V[0, :] == 0) and np.all(V[-1, :] == 0), "V is zero on the closed south and north walls")
    steps = sorted(k for k in f["/particles"].keys())
    check(len(steps) == nt, "one particle group per output step")
    last = f["/particles/" + steps[-1]]
    pos = last["position"][:]
    check(pos.shape == (summary["particles"], 2), "particle positions have shape (np, 2)")
    check(abs(last["mass"][:].sum() - summary["mass_final_kg"]) <= 1e-12 * summary["mass_final_kg"], "particle mass matches the summary")
    lx, ly = nx * dx, ny * dy
    check(np.all((pos[:, 0] >= 0) & (pos[:, 0] <= lx) & (pos[:, 1] >= 0) & (pos[:, 1] <= ly)), "every particle is inside the domain")
    N = last["N"][:]
    check(np.all((N > 0) & (N <= 1.0 + 1e-15)), "particle concentration within (0, N_max]")

root = ET.parse(prefix + ".xmf").getroot()
grids = root.findall(".//Grid[@CollectionType='Temporal']/Grid")
check(len(grids) == nt, "the XDMF index lists every output step")

icepicrun.finish()
print("all output checks passed")
