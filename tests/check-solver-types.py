#!/usr/bin/env python3
"""Every time integrator (-ts_type) and nonlinear solver (-snes_type) PETSc 3.18 offers either runs on the momentum
equation, ending with its status (completed, or a solve that failed, said so), or is refused at set-up naming why;
none crashes, hangs or ends with a message that is PETSc's alone. And what a user's error prints: IcePIC's message in
a few lines, PETSc's whole report under -icepic_error_verbose and for an internal error.

Usage: check-solver-types.py ICEPIC WORKDIR"""
import os
import re
import shutil
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
import icepicrun  # noqa: E402
from icepicrun import check_that  # noqa: E402

icepic, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
BASIN = ["-options_file", os.path.join(icepicrun.TOP, "options", "basin.opts"), "-grid_nx", "16", "-grid_ny", "16",
         "-ts_max_time", "120", "-output_fields", "0", "-icepic_quiet"]
TS = ("euler beuler basicsymplectic pseudo cn sundials rk python theta alpha alpha2 glle glee ssp arkimex rosw eimex mimex "
      "bdf radau5 mprk discgrad irk").split()
SNES = ("newtonls newtontr newtontrdc python nrichardson ksponly ksptransposeonly vinewtonrsls vinewtonssls ngmres qn shell "
        "ngs ncg fas ms nasm anderson aspin composite patch").split()
# the types this PETSc was built without: refused by PETSc's own set-up, which names the type
MISSING = {"sundials", "python", "radau5"}

for kind, types in (("ts", TS), ("snes", SNES)):
    for t in types:
        for n in (1, 2):
            prefix = os.path.join(work, f"{kind}_{t}_{n}")
            r = icepicrun.launch(icepic, n, [*BASIN, f"-{kind}_type", t], prefix, timeout=240)
            status = r.summary["status"] if r.summary else None
            ran = r.rc == 0 and status == "completed"
            # a run that stopped on its own status: a failed solve (91) or a failed check (77), said in the summary
            stopped = r.rc in (77, 91) and status in ("solver_failure", "failed", "speed_bound_exceeded")
            named = f"Option -{kind}_type {t}" in r.out or (t in MISSING and t in r.out and "type" in r.out.lower())
            refused = r.rc not in (0, 1, 59) and named and "IcePIC error" in r.out and status is None
            check_that(ran or stopped or refused,
                       f"-{kind}_type {t}, {n} rank(s): exit {r.rc}, "
                       + ("runs" if ran else f"stops with status {status}" if stopped else
                          "refused at set-up naming it" if refused else f"neither runs nor is refused: {r.out[-400:]}"))
# the adaptive default of an integrator that would choose its own steps, and the same with the step fixed
r = icepicrun.launch(icepic, 2, [*BASIN, "-ts_type", "bdf"], os.path.join(work, "bdf"), timeout=120)
check_that(r.rc == 75 and "-ts_adapt_type basic" in r.out and "bdf with -ts_adapt_type none" in r.out,
           f"-ts_type bdf with its adaptor, 2 ranks: refused at set-up naming -ts_adapt_type none (exit {r.rc})")
r = icepicrun.launch(icepic, 2, [*BASIN, "-ts_type", "bdf", "-ts_adapt_type", "none"], os.path.join(work, "bdf_none"))
check_that(r.rc == 0, f"-ts_type bdf -ts_adapt_type none, 2 ranks: runs (exit {r.rc})")
r = icepicrun.launch(icepic, 1, [*BASIN, "-snes_type", "composite", "-snes_composite_sneses", "newtonls"],
                     os.path.join(work, "composite"))
check_that(r.rc == 0, f"-snes_type composite with -snes_composite_sneses newtonls: runs (exit {r.rc})")


def report_lines(out):
    """the lines a run printed, less Open MPI's own: its notice of the abort (the block between its dashed lines) and
    its runtime's log lines ("[host:pid] ...", such as an ORTE_ERROR_LOG under load)"""
    keep, inside = [], False
    for line in out.splitlines():
        if line.strip() and set(line.strip()) == {"-"}:
            inside = not inside
            continue
        if not inside and line.strip() and not re.match(r"^\[[\w.-]+:\d+\] ", line):
            keep.append(line)
    return keep


# what a user's error prints, and what an internal one does
for n in (1, 2):
    r = icepicrun.launch(icepic, n, [*BASIN, "-ice_density", "-5"], os.path.join(work, f"short_{n}"))
    lines = report_lines(r.out)
    check_that(r.rc == 63 and len(lines) <= 2 * n and any("IcePIC error" in x and "-ice_density" in x for x in lines)
               and "Configure options" not in r.out,
               f"{n} rank(s): a value out of range prints IcePIC's message in {len(lines)} line(s) (at most {2 * n}), exit "
               f"{r.rc}: {lines[:3]}")
    r = icepicrun.launch(icepic, n, [*BASIN, "-ice_density", "-5", "-icepic_error_verbose"], os.path.join(work, f"long_{n}"))
    check_that(r.rc == 63 and "Configure options" in r.out and "-ice_density" in r.out and "#1 " in r.out,
               f"{n} rank(s): the same with -icepic_error_verbose prints PETSc's report with its trace, exit {r.rc}")
    r = icepicrun.launch(icepic, n, [*BASIN, "-check_speed_max", "0.01"], os.path.join(work, f"check_{n}"))
    check_that(r.rc == 77 and "Configure options" in r.out and "-check_speed_max" in r.out,
               f"{n} rank(s): a failed internal check keeps PETSc's whole report, exit {r.rc}")
icepicrun.finish()
