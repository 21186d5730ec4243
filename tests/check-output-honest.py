#!/usr/bin/env python3
"""Output that never claims a success it did not have.

usage: check-output-honest.py ICEPIC WORKDIR

- A mistyped option, or -help, over an earlier run's files leaves every one of them as it was; -help alone creates none.
- On a full file system (a small tmpfs, where this machine lets one be mounted) the run exits non-zero, naming the
  file and "No space left on device", for the JSON summary alone and for the HDF5 fields.
- A run killed with SIGKILL, at several moments after it started (a kill during its set-up, before the options are
  checked, leaves the earlier run's files as they were), leaves an HDF5 file with whole steps (every field holds at least the
  @steps records), marked status "running" and complete 0, a valid XDMF index listing no step the HDF5 file
  does not hold whole, and a summary that does not say "completed", even over an earlier completed run's summary.
- A run stopped mid-way by a failed check (exit 77) marks its summary and its HDF5 file "failed", with the code and
  the message.
- A completed run's HDF5 file is marked "completed" and complete 1.
"""
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import h5py

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic, work = sys.argv[1:3]
icepic = os.path.abspath(icepic)
work = os.path.abspath(work)
# a run of this test killed before its end may have left its tmpfs mounted
subprocess.run(["umount", os.path.join(work, "full")], capture_output=True)
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
opts = os.path.join(icepicrun.TOP, "options")
GRID_RECORDS = ("time", "h", "hi", "N", "M", "U", "V", "uc", "vc")  # the datasets that grow a record an output step
RIDGING = ["-options_file", os.path.join(opts, "ridging.opts"), "-options_file", os.path.join(opts, "ridging-fast.opts")]
BASIN = ["-options_file", os.path.join(opts, "basin.opts")]


def digests(prefix):
    """every file of a run, by name, with its contents' digest"""
    d = os.path.dirname(prefix)
    return {f: hashlib.sha256(open(os.path.join(d, f), "rb").read()).hexdigest() for f in sorted(os.listdir(d))
            if f.startswith(os.path.basename(prefix))}


def xmf_steps(path):
    root = ET.parse(path).getroot()  # raises on invalid XML
    return len(root.findall(".//Grid[@CollectionType='Temporal']/Grid"))


# 1. a typo or -help never touches an earlier run's files
os.makedirs(os.path.join(work, "keep"))
prefix = os.path.join(work, "keep", "y")
s, _ = icepicrun.run(icepic, 2, prefix, RIDGING)
before = digests(prefix)
check_that(s["status"] == "completed" and {"y.h5", "y.xmf", "y.json", "y_profile.csv", "y_history.csv"} <= set(before),
           f"a completed ridging run leaves {', '.join(before)}")
with h5py.File(prefix + ".h5") as f:
    st, co, ws = f.attrs.get("status", b"(none)").decode(), f.attrs.get("complete"), f.attrs.get("steps")
    check_that(st == "completed" and co == 1 and ws == s["output_steps"],
               f"its HDF5 file says status {st}, complete {co}, {ws} whole steps ({s['output_steps']} in the summary)")
r = icepicrun.launch(icepic, 2, [*RIDGING, "-wind_sped", "10"], prefix)
check_that(r.rc != 0 and "-wind_sped" in r.out and digests(prefix) == before,
           f"a mistyped option over it: exit {r.rc}, named, and the {len(before)} files unchanged")
r = icepicrun.launch(icepic, 1, [*RIDGING, "-help"], prefix)
check_that(r.rc == 0 and digests(prefix) == before, "-help over it: the files unchanged")
empty = os.path.join(work, "help")
os.makedirs(empty)
r = subprocess.run(icepicrun.MPIEXEC + ["-n", "1", icepic, "-help"], capture_output=True, text=True, env=icepicrun.ENV,
                   cwd=empty)
check_that(r.returncode == 0 and os.listdir(empty) == [], f"-help alone creates no file ({os.listdir(empty)})")

# 2. a full file system is an error, naming the file and the reason
full = os.path.join(work, "full")
os.makedirs(full)
mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", full], capture_output=True).returncode == 0
if not mounted:
    print("note: cannot mount a tmpfs here (not root, or no permission): the full-disk checks are skipped")
else:
    try:
        fill = os.path.join(full, "fill")
        # whichever file first finds the disk full is named: the summary, the HDF5 file or the index
        for free_kb, args, want in ((0, ["-output_fields", "false"], ("j.json",)), (8, [], ("j.h5", "j.xmf")),
                                    (48, [], ("j.h5", "j.xmf"))):
            with open(fill, "wb") as f:
                f.write(b"\0" * ((300 - free_kb) * 1024))
            r = icepicrun.launch(icepic, 2, [*BASIN, "-ts_max_time", "600", *args, "-icepic_quiet"], os.path.join(full, "j"))
            named = "Cannot " in r.out and any(w in r.out for w in want) and "No space left on device" in r.out
            left = sorted(os.listdir(full))
            xmf_ok = True
            if "j.xmf" in left:
                try:
                    xmf_steps(os.path.join(full, "j.xmf"))
                except ET.ParseError:
                    xmf_ok = False
            empty_h5 = "j.h5" in left and os.path.getsize(os.path.join(full, "j.h5")) == 0
            check_that(r.rc != 0 and named and xmf_ok and not empty_h5 and (r.summary is None or r.summary["status"] != "completed"),
                       f"{free_kb} KB free, {' '.join(args) or 'fields on'}: exit {r.rc}, the message names {' or '.join(want)} and says "
                       f"'No space left on device' ({named}); left {left}, any XDMF valid, no empty HDF5 file")
            for f in os.listdir(full):
                os.remove(os.path.join(full, f))
        # a disk that fills after some steps: refused before the write that would not fit, by every rank at once, so
        # that both files say the run failed and no rank waits for another stuck in HDF5 (it waited 10 s on 2 ranks)
        for n in (1, 2):
            with open(fill, "wb") as f:
                f.write(b"\0" * (40 * 1024))
            t0 = time.time()
            r = icepicrun.launch(icepic, n, [*BASIN, "-ts_max_time", "3600", "-output_interval", "60", "-output_particles",
                                             "false", "-icepic_quiet"], os.path.join(full, "j"))
            wall = time.time() - t0
            with h5py.File(os.path.join(full, "j.h5"), "r") as f:
                status, steps = f.attrs.get("status", b"(none)").decode(), int(f.attrs.get("steps", -1))
            named = "Cannot write a step to" in r.out and "j.h5" in r.out and "No space left on device" in r.out
            check_that(r.rc == 67 and named and wall < 8 and r.summary is not None and r.summary["status"] == "failed" and
                       status == "failed" and steps >= 1 and xmf_steps(os.path.join(full, "j.xmf")) == steps,
                       f"a disk that fills after {steps} steps, {n} rank(s): exit {r.rc} in {wall:.1f} s, named ({named}); the "
                       f"summary says {r.summary['status'] if r.summary else None}, the HDF5 file {status}, its index "
                       f"{steps} whole steps")
            for f in os.listdir(full):
                os.remove(os.path.join(full, f))
    finally:
        subprocess.run(["umount", full])

# 3. SIGKILL at several moments: whole steps, a valid index, a summary that is not "completed" (over a completed one)
prefix = os.path.join(work, "keep", "y")  # the completed run's prefix: its summary says "completed" until the rerun starts
# Each kill but the first waits for the run's progress line of a given step (each step is an output step here, written
# before its progress line), then a little longer, to land inside a write; so the moment does not depend on how fast the
# machine is. The first kill comes as soon as the summary says "running": it may find no whole step yet.
for listed_before, extra in ((0, 0.0), (1, 0.15), (8, 0.3)):
    cmd = icepicrun.MPIEXEC + ["-n", "2", icepic, *RIDGING, "-ts_max_time", "86400", "-output_interval", "60", "-icepic_progress",
                               "1", "-output_prefix", prefix]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE if listed_before else subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env=icepicrun.ENV, start_new_session=True, text=True)
    # the rerun's own files exist once its set-up has checked the options (until then the earlier run's stay): its
    # summary is a new file, renamed into place
    old_inode, started = os.stat(prefix + ".json").st_ino, None
    earlier_h5 = os.stat(prefix + ".h5").st_ino if os.path.exists(prefix + ".h5") else None
    for _ in range(600):
        try:
            if os.stat(prefix + ".json").st_ino != old_inode:
                started = json.load(open(prefix + ".json"))["status"]
                break
        except (OSError, ValueError, KeyError):
            pass
        time.sleep(0.05)
    check_that(started == "running", f"the rerun over the completed run's prefix says \"running\" once started ({started})")
    seen = 0
    while listed_before and seen < listed_before:
        line = proc.stdout.readline()
        if not line:
            break
        if line.split()[:1] == ["step"]:
            seen = int(line.split()[1])
    time.sleep(extra)
    icepicrun.kill_session(proc, signal.SIGKILL)
    s = json.load(open(prefix + ".json"))
    if listed_before == 0 and not os.path.exists(prefix + ".h5"):
        # killed between the summary and the new HDF5 file taking its name: the earlier run's file and index are gone
        # (they would say "completed"), the new ones not there yet, and no partial file is taken for output
        check_that(s["status"] == "running" and not os.path.exists(prefix + ".xmf"),
                   f"SIGKILL at once: summary {s['status']}, no HDF5 file yet and no index "
                   f"(the earlier run's removed): {sorted(os.listdir(os.path.dirname(prefix)))}")
        continue
    def h5_status():
        with h5py.File(prefix + ".h5", "r") as f:
            return f.attrs.get("status", b"(none)").decode()

    # the earlier run's file is told by what it says, not by its inode: a new file may take the inode of the one it
    # replaces, and that file then says "running"
    if listed_before == 0 and os.path.exists(prefix + ".xmf") and h5_status() == "completed":
        # killed after the summary said "running" and before the earlier run's files were removed: they are that run's,
        # whole and consistent (its index lists its whole steps), and the summary does not call the new run completed
        with h5py.File(prefix + ".h5", "r") as f:
            steps, status = int(f.attrs.get("steps", -1)), f.attrs.get("status", b"(none)").decode()
        same = os.stat(prefix + ".h5").st_ino == earlier_h5
        check_that(s["status"] == "running" and status == "completed" and xmf_steps(prefix + ".xmf") == steps and same,
                   f"SIGKILL at once, before the earlier run's files were removed: summary {s['status']}, its HDF5 file "
                   f"({steps} whole steps, {status}, the same inode: {same}) and index untouched")
        continue
    if listed_before == 0 and not os.path.exists(prefix + ".xmf"):
        # killed between removing the earlier run's index and its HDF5 file: that file is whole and says what it is
        with h5py.File(prefix + ".h5", "r") as f:
            steps, status = int(f.attrs.get("steps", -1)), f.attrs.get("status", b"(none)").decode()
        check_that(s["status"] == "running" and status in ("running", "completed") and steps >= 0,
                   f"SIGKILL at once: summary {s['status']}, no index, and an HDF5 file of {steps} whole steps marked {status}")
        continue
    with h5py.File(prefix + ".h5", "r") as f:
        steps = int(f.attrs.get("steps", -1))
        lengths = {n: f[n].shape[0] for n in GRID_RECORDS if n in f}  # the time axis and the fields, by record
        for n in lengths:
            f[n][:steps]
        status, complete = f.attrs.get("status", b"(none)").decode(), f.attrs.get("complete")
    try:
        listed = xmf_steps(prefix + ".xmf")
    except (OSError, ET.ParseError):
        listed = -1
    check_that(s["status"] == "running" and status == "running" and complete == 0 and steps >= listed_before and
               min(lengths.values(), default=0) >= steps and max(0, steps - 1) <= listed <= steps,
               f"SIGKILL after step {seen} (waited for {listed_before}) and {extra} s more: summary "
               f"{s['status']}, HDF5 status {status}, complete {complete}; {steps} whole steps (fields hold "
               f"{min(lengths.values(), default=0)} to {max(lengths.values(), default=0)} records); the valid index lists {listed}")

# 4. a run stopped by a failed check mid-way records it. The check is the speed bound, below the basin's first step
# (face speed 0.30 m/s against -check_speed_max 0.25): a mass tolerance would have to sit in the rounding of the
# mass sums (3.3e-16 at the first deposit, up to 1.1e-15 later), where which step fails, if any, depends on the
# rounding of the solves' last iterates
prefix = os.path.join(work, "speed")
r = icepicrun.launch(icepic, 2, [*BASIN, "-check_speed_max", "0.25", "-icepic_quiet"], prefix)
s = r.summary
with h5py.File(prefix + ".h5", "r") as f:
    status = f.attrs.get("status", b"(none)").decode()
check_that(r.rc != 0 and s is not None and s["status"] == "failed" and s.get("error_code") == 77 and
           "-check_speed_max" in s["error"] and s["steps"] > 0 and status == "failed",
           f"-check_speed_max 0.25, failing at step {s['steps'] if s else None}: exit {r.rc}, summary "
           f"{s['status'] if s else None} with code {s.get('error_code') if s else None}, HDF5 status {status}")
icepicrun.finish()
print("all output honesty checks passed")
