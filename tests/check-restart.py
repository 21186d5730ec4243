#!/usr/bin/env python3
"""Checkpoint and restart: a run continued from a checkpoint ends where the continuous run ends.

usage: check-restart.py ICEPIC WORKDIR [SCENE ...]   (ridging, box2001, liaodong, cn; all by default)

For the coarse ridging scene, box2001, Liaodong Bay (with its tide) and an inertial oscillation under
Crank-Nicolson, each shortened: the continuous run (2 ranks,
a checkpoint half way), a run to half way, and its restart to the end on 2 ranks and on 1 rank. The restart on 2 ranks
ends on a checkpoint bitwise identical to the continuous run's (every dataset and every figure but the options it was
run with); the restart on 1 rank ends within 1e-10 (the velocities, relative to the largest; the kinetic energy and the
ice mass) with the same iterations to within a few. A restart that changes the physics is refused naming the option,
and a truncated or foreign file is refused naming it. SIGTERM mid-run (box2001, 2 ranks) ends the run with a
checkpoint, a summary marked "interrupted" (it read "running" until then) and a non-zero exit, and the checkpoint
continues the run. SIGKILL mid-run (ridging, 2 ranks, an output every 10 steps) leaves an HDF5 file that h5py opens,
holding every output step the XDMF index listed before the kill, and a summary that says "running".
"""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic, work = sys.argv[1:3]
os.makedirs(work, exist_ok=True)
top = icepicrun.TOP
opts = os.path.join(top, "options")
data = os.path.join(opts, "data", "liaodong")
# box2001 with the solver tuned for it
BOX2001 = ["-options_file", os.path.join(opts, "box2001.opts"), "-options_file", os.path.join(opts, "solvers", "asm-bandilu.opts")]
SCENES = {
    # solved to 1e-12: a restart on another rank count agrees to the solve's tolerance, not to rounding (the ASM blocks
    # are the ranks'), and at the default 1e-8 the ridge's velocities moved by 4e-9 from one rank count to the other
    "ridging": (["-options_file", os.path.join(opts, "ridging.opts"), "-grid_nx", "25", "-grid_ny", "25", "-kernel_h0", "500",
                 "-ts_dt", "60", "-snes_rtol", "1e-12"], 7200),
    "box2001": (BOX2001, 4 * 3600),
    "liaodong": (["-options_file", os.path.join(opts, "liaodong.opts"), "-tide_spinup", "43200",
                  "-grid_mask_file", os.path.join(data, "mask_0.1deg.txt"), "-ice_init_file", os.path.join(data, "ice_0.1deg.txt"),
                  "-wind_file", os.path.join(data, "wind_north_event.csv"), "-tide_depth_file", os.path.join(data, "depth_0.1deg.txt")],
                 4 * 3600),
    # the bay on gridded inputs: the wind's records read again at the restart's time
    "liaodong_gridded": (["-options_file", os.path.join(opts, "liaodong-gridded.opts"), "-tide_spinup", "43200"], 4 * 3600),
    # Crank-Nicolson on an inertial oscillation (uniform ice, open sides, no rheology to speak of): the theta method's
    # step reads only the velocities, so its restart is bitwise too
    "cn": (["-grid_nx", "8", "-grid_ny", "8", "-grid_lx", "8000", "-grid_ly", "8000", "-grid_west", "open", "-grid_east", "open",
            "-grid_south", "open", "-grid_north", "open", "-transport", "none", "-ice_init_thickness", "1.0", "-wind_speed", "0",
            "-air_drag", "0", "-water_drag", "0", "-coriolis_f", "1.4e-4", "-momentum_u0", "0.1", "-ice_zeta_max", "1e-20",
            "-ts_type", "cn", "-ts_dt", "350", "-snes_rtol", "1e-14", "-snes_atol", "1e-14", "-ksp_rtol", "1e-14"], 44800),
}


def run(n, name, args, expect_fail=False):
    return icepicrun.run(icepic, n, os.path.join(work, name), [*args, "-output_fields", "0"], expect_fail=expect_fail, cwd=top)


def datasets(path):
    """every dataset of a checkpoint, and its attributes but the options and the run's bookkeeping (its prefix, its wall
    time), which are not state"""
    out = {}
    with h5py.File(path) as f:
        f.visititems(lambda k, o: out.__setitem__(k, o[()]) if isinstance(o, h5py.Dataset) else None)
        out.update({"@" + k: v for k, v in f.attrs.items() if k not in ("options", "output_prefix", "wall_time")})
    return out


for scene, (args, end) in [s for s in SCENES.items() if len(sys.argv) < 4 or s[0] in sys.argv[3:]]:
    half = end // 2
    base = [*args, "-ts_max_time", str(end), "-checkpoint_interval", str(half)]
    c, _ = run(2, f"{scene}_C", base)
    run(2, f"{scene}_H", [*base, "-ts_max_time", str(half)])
    ckpt = os.path.join(work, f"{scene}_H_checkpoint.h5")
    check_that(os.path.exists(ckpt) and not os.path.exists(ckpt + ".tmp"), f"{scene}: the run to t = {half} s leaves its checkpoint "
               "and no temporary file")
    r, _ = run(2, f"{scene}_R", [*base, "-restart_file", ckpt])
    a, b = datasets(os.path.join(work, f"{scene}_C_checkpoint.h5")), datasets(os.path.join(work, f"{scene}_R_checkpoint.h5"))
    differ = [k for k in a if k not in b or np.shape(a[k]) != np.shape(b[k]) or not np.array_equal(a[k], b[k])]
    check_that(not differ and a.keys() == b.keys(), f"{scene}, 2 ranks: continuous and restarted at t = {half} s end on the same "
               f"checkpoint at t = {end} s, bitwise ({len(a)} datasets and figures; differing: {differ[:5]})")
    check_that(r["snes_iterations"] == c["snes_iterations"] and r["ksp_iterations"] == c["ksp_iterations"] and
               r["kinetic_energy_J"] == c["kinetic_energy_J"], f"{scene}, 2 ranks: the summaries agree: {r['snes_iterations']} and "
               f"{c['snes_iterations']} Newton, {r['ksp_iterations']} and {c['ksp_iterations']} GMRES iterations, kinetic energy "
               f"{r['kinetic_energy_J']:.12e} and {c['kinetic_energy_J']:.12e} J")
    # the run's peaks cover the whole run, the part before the restart included, and the summary says where it restarted
    span = ("ice_courant_max", "max_mean_thickness_m", "max_mean_thickness_time_s", "mass_grid_rel_error_max")
    differ = [k for k in span if r.get(k) != c.get(k)]
    check_that(not differ and r.get("restart_time_s") == half and "restart_time_s" not in c and
               r["wall_time_s"] >= r["wall_time_since_restart_s"] > 0,
               f"{scene}, 2 ranks: the restarted run's peaks are the continuous run's ({', '.join(span)}; differing: {differ}); "
               f"restart_time_s {r.get('restart_time_s')}, wall time {r['wall_time_s']:.3g} s of which "
               f"{r.get('wall_time_since_restart_s', 0):.3g} s since the restart")
    r1, _ = run(1, f"{scene}_R1", [*base, "-restart_file", ckpt])
    b1 = datasets(os.path.join(work, f"{scene}_R1_checkpoint.h5"))
    du = np.abs(b1["U"] - a["U"]).max() / np.abs(a["U"]).max()
    dk = abs(r1["kinetic_energy_J"] / c["kinetic_energy_J"] - 1)
    dm = abs(r1["mass_final_kg"] / c["mass_final_kg"] - 1)
    check_that(du <= 1e-10 and dk <= 1e-10 and dm <= 1e-12 and abs(r1["snes_iterations"] - c["snes_iterations"]) <= 3,
               f"{scene}: restarted on 1 rank from the 2 ranks' checkpoint: velocities within {du:.1e} of the largest, kinetic "
               f"energy within {dk:.1e} (<= 1e-10), mass within {dm:.1e} (<= 1e-12), {r1['snes_iterations']} Newton iterations "
               f"against {c['snes_iterations']}")

# a restart that changes the physics, and files that are no checkpoint
args, end = SCENES["ridging"]
base = [*args, "-ts_max_time", str(end), "-checkpoint_interval", str(end // 2)]
ckpt = os.path.join(work, "ridging_H_checkpoint.h5")
# a restart into the prefix of the run that wrote its checkpoint would overwrite that run's series and the checkpoint
for n in (1, 2):
    before = [open(os.path.join(work, "ridging_H" + e), "rb").read() for e in (".json", "_checkpoint.h5")]
    r = icepicrun.launch(icepic, n, [*base, "-restart_file", ckpt, "-output_fields", "0", "-icepic_quiet"],
                         os.path.join(work, "..", os.path.basename(work), "ridging_H"), cwd=top)
    kept = before == [open(os.path.join(work, "ridging_H" + e), "rb").read() for e in (".json", "_checkpoint.h5")]
    check_that(r.rc != 0 and "would overwrite" in r.out and "ridging_H_restart" in r.out and kept,
               f"{n} rank(s): a restart into the prefix that wrote its checkpoint (spelt another way) is refused naming an "
               f"alternative, exit {r.rc}; that run's summary and checkpoint untouched: {kept}")
_, out = run(2, "ridging_changed", [*base, "-restart_file", ckpt, "-ice_density", "900"], expect_fail=True)
check_that("-ice_density" in out and "changes the physics" in out, "a restart with -ice_density 900 is refused, naming the option")
# the same physics written otherwise is the same physics: 15.0 for 15, an explicit default
for name, extra in (("wind 15.0", ["-wind_speed", "15.0"]), ("explicit default", ["-ice_density", "910"]),
                    ("explicit default", ["-kernel_density", "grid"]), ("explicit default", ["-momentum_scheme", "coupled"])):
    r, _ = run(2, "ridging_same_" + name.split()[-1], [*base, "-restart_file", ckpt, *extra])
    check_that(r["status"] == "completed", f"a restart with {' '.join(extra)} ({name}; the run had "
               f"{'-wind_speed 15' if 'wind' in name else 'no ' + extra[0]}) is accepted and completes")
_, out = run(2, "ridging_strength", [*base, "-restart_file", ckpt, "-ice_strength", "hibler"], expect_fail=True)
check_that("-ice_strength" in out and "changes the physics" in out, "a restart with another enumerated value (-ice_strength "
           "hibler) is refused, naming the option")
# a checkpoint edited after it was written: every particle's mass doubled; a negative time
for what, edit in (("every particle's mass doubled", lambda f: f["/particles/mass"].__setitem__(..., 2 * f["/particles/mass"][()])),
                   ("a negative time", lambda f: f.attrs.__setitem__("time", -100.0)),
                   ("a negative mass, its checksum rewritten", None)):
    bad = os.path.join(work, "edited_checkpoint.h5")
    shutil.copy(ckpt, bad)
    with h5py.File(bad, "r+") as f:
        if edit:
            edit(f)
        else:  # an editor that also mends the checksum: the physical ranges still refuse it
            m = f["/particles/mass"][()]
            m[0] = -m[0]
            f["/particles/mass"][...] = m
    if not edit:
        probe, _ = run(2, "ridging_edited_probe", [*base, "-restart_file", bad], expect_fail=True)
        import re
        got = re.search(r"checksum written with it \(([0-9a-f]+), read back ([0-9a-f]+)\)", _)
        with h5py.File(bad, "r+") as f:
            f.attrs["checksum_mass"] = np.bytes_(got.group(2)) if got else f.attrs["checksum_mass"]
    _, out = run(2, "ridging_edited", [*base, "-restart_file", bad], expect_fail=True)
    check_that(bad in out and ("checksum" in out or "not a run's state" in out or "particles have" in out),
               f"a checkpoint with {what} is refused, naming the file ({out.strip().splitlines()[-1][:150] if out.strip() else ''})")
# an input file whose contents changed under the same path
wind = os.path.join(work, "wind.csv")
with open(wind, "w") as f:
    f.write("# time (s), speed (m/s), direction (degrees)\n0,5,0\n7200,10,0\n")
wbase = ["-grid_nx", "20", "-grid_ny", "20", "-grid_lx", "8000", "-grid_ly", "8000", "-ts_dt", "60", "-wind_file", wind,
         "-ts_max_time", "1200", "-checkpoint_interval", "600"]
run(2, "wind_H", [*wbase, "-ts_max_time", "600"])
with open(wind, "w") as f:
    f.write("# time (s), speed (m/s), direction (degrees)\n0,30,180\n7200,30,180\n")
_, out = run(2, "wind_R", [*wbase, "-restart_file", os.path.join(work, "wind_H_checkpoint.h5")], expect_fail=True)
check_that("-wind_file" in out and "contents" in out, "a restart whose -wind_file was edited under the same path is refused, "
           "naming the option and its contents")
_, out = run(2, "ridging_grid", [*base, "-restart_file", ckpt, "-grid_nx", "20"], expect_fail=True)
check_that("-grid_nx" in out, "a restart on another grid (-grid_nx 20) is refused, naming the option")
cut = os.path.join(work, "truncated_checkpoint.h5")
with open(ckpt, "rb") as f, open(cut, "wb") as g:
    g.write(f.read()[: os.path.getsize(ckpt) // 2])
_, out = run(2, "ridging_truncated", [*base, "-restart_file", cut], expect_fail=True)
check_that(cut in out, f"a checkpoint cut to half its size is refused, naming the file ({out.strip().splitlines()[-1][:120] if out.strip() else ''})")
other = os.path.join(work, "not_a_checkpoint.h5")
shutil.copy(os.path.join(opts, "ridging.opts"), other)
_, out = run(2, "ridging_foreign", [*base, "-restart_file", other], expect_fail=True)
check_that(other in out and "not an IcePIC checkpoint" in out, "a file that is no checkpoint is refused, naming it")
_, out = run(1, "ridging_missing", [*base, "-restart_file", os.path.join(work, "none.h5")], expect_fail=True)
check_that("-restart_file" in out, "a missing checkpoint is refused, naming -restart_file")
# a dataset of another size (U cut to half its rows): refused on every rank count before it is read, with no hang
bad = os.path.join(work, "ridging_cut_U.h5")
shutil.copy(ckpt, bad)
with h5py.File(bad, "r+") as f:
    data, attrs = f["U"][:], dict(f["U"].attrs)
    del f["U"]
    f.create_dataset("U", data=data[: data.shape[0] // 2])
    for k, v in attrs.items():
        f["U"].attrs[k] = v
for n in (1, 2):
    r = icepicrun.launch(icepic, n, [*base, "-restart_file", bad, "-output_fields", "0", "-icepic_quiet"],
                         os.path.join(work, f"ridging_cut_{n}"), cwd=top, timeout=120)
    check_that(r.rc not in (0, 124) and "its dataset /U is of another size" in r.out,
               f"a checkpoint whose U has half its rows, {n} rank(s): exit {r.rc}, refused naming /U, no hang")
# SIGTERM mid-run: the step finishes, a checkpoint and a summary marked "interrupted" are written, the exit is non-zero,
# and the checkpoint continues the run
prefix = os.path.join(work, "box2001_term")
for f in (prefix + ".json", prefix + "_checkpoint.h5"):
    if os.path.exists(f):
        os.remove(f)
cmd = icepicrun.MPIEXEC + ["-n", "2", icepic, *BOX2001, "-output_fields", "0",
                           "-icepic_quiet", "-output_prefix", prefix]
proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=icepicrun.ENV, cwd=top,
                        start_new_session=True)
status = None
for _ in range(300):  # the summary says "running" once the run loop has started
    time.sleep(0.1)
    try:
        status = json.load(open(prefix + ".json"))["status"]
        break
    except (OSError, ValueError, KeyError):
        pass
check_that(status == "running", f"box2001 on 2 ranks: the summary says \"running\" while the run is under way ({status})")
time.sleep(2)
# to the ranks, as a batch system's time limit sends it (Open MPI's mpiexec, when it is the one signalled, reports 1)
ranks = [p for p in subprocess.run(["pgrep", "-f", "-s", str(proc.pid), "box2001_term"], capture_output=True,
                                   text=True).stdout.split() if p != str(proc.pid)]
for p in ranks:
    os.kill(int(p), signal.SIGTERM)
out, _ = proc.communicate(timeout=300)
s = json.load(open(prefix + ".json"))
check_that(proc.returncode == 100 and s["status"] == "interrupted" and 0 < s["simulated_time_s"] < 864000,
           f"SIGTERM: exit {proc.returncode} (100, the interrupted status's own), status {s['status']} at t = "
           f"{s['simulated_time_s']:.0f} s")
end = s["simulated_time_s"] + 7200
r, _ = run(2, "box2001_term_R", [*BOX2001, "-ts_max_time", str(end),
                                 "-restart_file", prefix + "_checkpoint.h5"])
check_that(r["status"] == "completed" and r["simulated_time_s"] == end and r["steps"] == s["steps"] + 2,
           f"the interrupted run's checkpoint continues it: {r['steps']} steps to t = {r['simulated_time_s']:.0f} s")
# a crash is not an interruption: SIGSEGV ends the run with PETSc's PETSC_ERR_SIG (59), never 100, and its summary still
# says "running" (no checkpoint is claimed); a refused option ends with its own code (62, an unused option)
prefix = os.path.join(work, "box2001_segv")
if os.path.exists(prefix + ".json"):
    os.remove(prefix + ".json")
proc = subprocess.Popen(icepicrun.MPIEXEC + ["-n", "2", icepic, *BOX2001, "-output_fields", "0", "-icepic_quiet", "-output_prefix",
                                             prefix], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                        env=icepicrun.ENV, cwd=top, start_new_session=True)
for _ in range(300):
    time.sleep(0.1)
    try:
        if json.load(open(prefix + ".json"))["status"] == "running":
            break
    except (OSError, ValueError, KeyError):
        pass
time.sleep(1)
ranks = [p for p in subprocess.run(["pgrep", "-f", "-s", str(proc.pid), "box2001_segv"], capture_output=True,
                                   text=True).stdout.split() if p != str(proc.pid)]
if ranks:
    os.kill(int(ranks[0]), signal.SIGSEGV)
out, _ = proc.communicate(timeout=300)
s = json.load(open(prefix + ".json"))
check_that(len(ranks) == 2 and proc.returncode == 59 and s["status"] == "running",
           f"SIGSEGV to a rank: exit {proc.returncode} (PETSC_ERR_SIG, a crash, not 100), the summary still says {s['status']}")
_, out = run(2, "box2001_typo", [*BOX2001, "-ts_max_time", "3600", "-wind_sped", "1"], expect_fail=True)
check_that("-wind_sped" in out, "a misspelt option ends with its own exit status")

# SIGKILL mid-run, at two moments: the output flushed at each step survives it
for k, wait in enumerate((1.5, 4.0)):
    prefix = os.path.join(work, f"ridging_kill{k}")
    for f in (prefix + ".json", prefix + ".h5", prefix + ".xmf"):
        if os.path.exists(f):
            os.remove(f)
    cmd = icepicrun.MPIEXEC + ["-n", "2", icepic, "-options_file", os.path.join(opts, "ridging.opts"), "-grid_nx", "50", "-grid_ny",
                               "50", "-ts_dt", "60", "-ts_max_time", "86400", "-output_interval", "600", "-icepic_quiet",
                               "-output_prefix", prefix]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=icepicrun.ENV, cwd=top,
                            start_new_session=True)
    time.sleep(wait)
    listed = 0
    for _ in range(50):  # the index is rewritten after each step's flush; a read during the rewrite sees it short
        try:
            listed = max(listed, len(re.findall("<Time ", open(prefix + ".xmf").read())))
        except OSError:
            pass
        if listed:
            break
        time.sleep(0.1)
    icepicrun.kill_session(proc, signal.SIGKILL)
    with h5py.File(prefix + ".h5", "r") as f:
        fields = {n: f[n].shape[0] for n in ("time", "h", "hi", "N", "M", "U", "V", "uc", "vc") if n in f}
        whole = min(fields.values(), default=0)
        for n in fields:
            f[n][:whole]
        groups = [g for g in f["particles"] if all(n in f["particles"][g] for n in ("position", "mass", "h0", "N"))]
        for g in groups:
            f["particles"][g]["mass"][()]
    s = json.load(open(prefix + ".json"))
    check_that(listed >= 1 and whole >= listed and len(groups) >= listed and s["status"] == "running",
               f"SIGKILL after {wait} s: the HDF5 file opens and holds {whole} whole field steps and {len(groups)} particle steps, "
               f"at least the {listed} the index listed before the kill; the summary says {s['status']}")

# -checkpoint_keep: the last N checkpoints kept under their times, the latest also under the fixed name; a restart from a
# kept one ends where the continuous run does, bitwise
BASIN = ["-options_file", os.path.join(opts, "basin.opts"), "-ts_max_time", "7200", "-checkpoint_interval", "1800"]
for n in (1, 2):
    pre = os.path.join(work, f"keep{n}")
    for f in [f for f in os.listdir(work) if f.startswith(f"keep{n}_")]:
        os.remove(os.path.join(work, f))
    run(n, f"keep{n}", [*BASIN, "-checkpoint_keep", "2"])
    kept = sorted(f for f in os.listdir(work) if f.startswith(f"keep{n}_checkpoint_t"))
    latest = os.path.join(work, f"keep{n}_checkpoint.h5")
    check_that(kept == [f"keep{n}_checkpoint_t00000005400.h5", f"keep{n}_checkpoint_t00000007200.h5"] and
               os.path.samefile(latest, os.path.join(work, kept[-1])),
               f"{n} rank(s): -checkpoint_keep 2 keeps {kept}, the latest also as {os.path.basename(latest)}")
    run(n, f"keep{n}_R", [*BASIN, "-restart_file", os.path.join(work, kept[0])])
    a, b = datasets(latest), datasets(os.path.join(work, f"keep{n}_R_checkpoint.h5"))
    differ = [k for k in a if k not in b or not np.array_equal(a[k], b[k])]
    check_that(not differ, f"{n} rank(s): restarted from the kept {kept[0]}, the end's checkpoint is the continuous run's, "
               f"bitwise (differing: {differ[:5]})")
icepicrun.finish()
print("all restart checks passed")
