#!/usr/bin/env python3
"""Small inputs that were accepted silently, each now refused naming the option or said in a note, on 1 and 2 ranks:
five values for -ice_init_box, two probes of one name, an output prefix without a name (empty, or a directory and a
slash), an output interval that is not a multiple of the step, a wind series shorter than the run, -pc_type mg on a
grid that does not halve (one level); a refusal that the state decides (theta's ringing check) exits as a failed
check, and a failed solve under backward Euler does not blame a theta method; a kernel wider than a rank's patch is
refused naming the largest -kernel_h0 that fits at that rank count; a restart of an integrator whose state the
checkpoint does not hold (BDF) is refused unless -restart_inexact; -help lists the
prescribed velocity's options whatever the momentum type; and tools/icepic_read.py is a program that opens a run
made with -output_fields 0 and names what it lacks when a python3 without h5py runs it.

usage: check-input-notes.py ICEPIC WORKDIR
"""
import os
import shutil
import subprocess
import sys

import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic, work = sys.argv[1:3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
B = ["-options_file", os.path.join(icepicrun.TOP, "options", "basin.opts"), "-ts_max_time", "600"]
p = os.path.join(work, "run")
for n in (1, 2):
    for what, args, want in (
            ("five values for -ice_init_box", ["-ice_init_box", "0,8000,0,8000,5"], "-ice_init_box needs 4 values"),
            ("two probes of one name", ["-probe_xy", "100,100,200,200", "-probe_names", "a,a"], "both named 'a'")):
        r = icepicrun.launch(icepic, n, [*B, *args], p, timeout=120)
        check_that(r.rc != 0 and want in r.out, f"{what}, {n} rank(s): exit {r.rc}, '{want}'")
    for prefix in ("", os.path.join(work, "")):
        r = icepicrun.launch(icepic, n, B, prefix, timeout=120)
        check_that(r.rc != 0 and "the files' name is empty" in r.out and not os.path.exists(prefix + ".h5"),
                   f"-output_prefix '{prefix}', {n} rank(s): exit {r.rc}, refused, no hidden file")
    r = icepicrun.launch(icepic, n, [*B, "-output_interval", "100"], p, timeout=120)
    check_that(r.rc == 0 and "-output_interval 100. s is not a multiple of -ts_dt 60. s" in r.out,
               f"-output_interval 100 with dt 60, {n} rank(s): the note says the records fall at step ends")
    wind = os.path.join(work, "wind.csv")
    with open(wind, "w") as f:
        f.write("0,5,270\n300,8,270\n")
    opts = os.path.join(work, "basin_nowind.opts")
    with open(B[1]) as src, open(opts, "w") as dst:
        dst.writelines(l for l in src if not l.startswith(("-wind_speed", "-wind_direction")))
    r = icepicrun.launch(icepic, n, ["-options_file", opts, "-ts_max_time", "600", "-wind_file", wind], p, timeout=120)
    check_that(r.rc == 0 and "-wind_file covers 0. to 300. s and the run 0. to 600. s" in r.out,
               f"a wind series shorter than the run, {n} rank(s): the note says the wind is held")
for n in (1, 2):
    for cells, levels in ((25, 1), (32, 4)):
        r = icepicrun.launch(icepic, n, [*B, "-ts_max_time", "120", "-grid_nx", str(cells), "-grid_ny", str(cells), "-pc_type", "mg"],
                             p, timeout=120)
        said = "the multigrid has one level" in r.out
        check_that(r.rc == 0 and said == (levels == 1), f"-pc_type mg on {cells}^2, {n} rank(s): {levels} level(s), "
                   f"{'said' if said else 'no note'}")
# refusals the state decides are failed checks (77), not bad input (75); and they name the integrator in use
for n in (1, 2):
    r = icepicrun.launch(icepic, n, [*B, "-ts_type", "theta", "-ts_theta_theta", "0.7", "-ts_dt", "600", "-ts_max_time", "1200"], p,
                         timeout=120)
    check_that(r.rc == 77 and "does not damp this scene's stiffest mode" in r.out,
               f"theta 0.7 that cannot damp the state, {n} rank(s): exit {r.rc} (a failed check)")
    r = icepicrun.launch(icepic, n, [*B, "-ice_nmax", "1e-6"], p, timeout=300)
    check_that(r.rc == 77 and "Under backward Euler" in r.out and "theta method needs" not in r.out,
               f"-ice_nmax 1e-6 under backward Euler, {n} rank(s): exit {r.rc}, the message does not blame a theta method")
# a kernel wider than a rank's patch: refused before PETSc's own error, naming the largest -kernel_h0 that fits there
r = icepicrun.launch(icepic, 1, [*B, "-ts_max_time", "60", "-kernel_h0", "4000"], p, timeout=120)
check_that(r.rc == 0, f"-kernel_h0 4000 on the basin, 1 rank: runs (exit {r.rc})")
for n, h0, ok in ((2, 4000, False), (3, 4000, False), (2, 2590, True)):
    r = icepicrun.launch(icepic, n, [*B, "-ts_max_time", "60", "-kernel_h0", str(h0)], p, timeout=120)
    said = "-kernel_h0 must be below" in r.out and "smaller than stencil width" not in r.out
    check_that((r.rc == 0) if ok else (r.rc != 0 and said),
               f"-kernel_h0 {h0} on {n} ranks: exit {r.rc}{', refused naming the largest that fits' if said else ''}")
# a restart of an integrator whose state the checkpoint does not hold (BDF's earlier steps) is refused, naming the way on
BDF = [*B, "-ts_max_time", "3600", "-checkpoint_interval", "1800", "-output_fields", "0", "-ts_type", "bdf", "-ts_adapt_type",
       "none"]
h = os.path.join(work, "bdf_half")
icepicrun.run(icepic, 2, h, [*BDF, "-ts_max_time", "1800"])
for n in (1, 2):
    r = icepicrun.launch(icepic, n, [*BDF, "-restart_file", h + "_checkpoint.h5"], os.path.join(work, "bdf_r"), timeout=120)
    check_that(r.rc != 0 and "with -ts_type bdf" in r.out and "-restart_inexact" in r.out,
               f"a BDF run's restart, {n} rank(s): exit {r.rc}, refused naming -ts_type bdf and -restart_inexact")
    r = icepicrun.launch(icepic, n, [*BDF, "-restart_file", h + "_checkpoint.h5", "-restart_inexact"], os.path.join(work, "bdf_r"),
                         timeout=120)
    check_that(r.rc == 0, f"the same with -restart_inexact, {n} rank(s): runs on (exit {r.rc})")
r = icepicrun.launch(icepic, 1, [*B, "-ts_type", "bdf"], p, timeout=120)
check_that(r.rc != 0 and "bdf with -ts_adapt_type none" in r.out and "theta or bdf)" not in r.out,
           f"BDF's adaptive start refused naming -ts_adapt_type none (exit {r.rc})")
r = subprocess.run([icepic, "-help"], capture_output=True, text=True, env=icepicrun.ENV)
check_that("-prescribed_u" in r.stdout and "-prescribed_omega" in r.stdout, "-help lists -prescribed_u and -prescribed_omega")

reader = os.path.join(icepicrun.TOP, "tools", "icepic_read.py")
check_that(os.access(reader, os.X_OK), "tools/icepic_read.py is executable")
p = os.path.join(work, "summary_only")
s, _ = icepicrun.run(icepic, 2, p, [*B, "-output_fields", "0"])
r = subprocess.run([reader, p], capture_output=True, text=True)
check_that(r.returncode == 0 and "no HDF5 fields" in r.stdout and "completed" in r.stdout,
           f"the reader opens a run with -output_fields 0: {r.stdout.strip()}")
r = subprocess.run([sys.executable, "-c", f"import sys; sys.path.insert(0, {os.path.dirname(reader)!r}); import icepic_read; "
                    f"run = icepic_read.open_run({p!r}); run.field('h')"], capture_output=True, text=True)
check_that(r.returncode != 0 and "-output_fields 0" in r.stderr, "its field() says the run wrote no fields")
r = subprocess.run([sys.executable, "-S", reader, p], capture_output=True, text=True)  # no site packages: no numpy, h5py
check_that(r.returncode != 0 and "/usr/bin/python3" in r.stderr, f"a python3 without h5py is told what to use: {r.stderr.strip()[:100]}")
icepicrun.finish()
