"""What the check scripts of tests/ share: running icepic under mpiexec, and named checks that fail the test."""
import json
import os
import subprocess
import sys

MPIEXEC = os.environ.get("MPIEXEC", "mpiexec --oversubscribe").split()
fails = []


def check_that(ok, what):
    """Records a named check; the test fails at finish() if any did."""
    print(("pass: " if ok else "FAIL: ") + what)
    if not ok:
        fails.append(what)


def finish():
    """Exits non-zero, with the count, if a check failed."""
    if fails:
        sys.exit(f"{len(fails)} check(s) failed")


def run(icepic, n, prefix, args, expect_fail=False, cwd=None, timeout=600):
    """Runs icepic on n ranks with args, its output files named by prefix. expect_fail: whether the run must fail
    (None: either). An unexpected outcome ends the test, naming the command. Returns the run's JSON summary (None
    without one) and its output."""
    cmd = MPIEXEC + ["-n", str(n), icepic, *args, "-icepic_quiet", "-output_prefix", prefix]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=cwd)
    if expect_fail is not None and (r.returncode != 0) != expect_fail:
        print(r.stdout[-3000:], r.stderr[-3000:])
        sys.exit(f"run {'succeeded' if expect_fail else 'failed'} unexpectedly: {' '.join(cmd)}")
    summary = json.load(open(prefix + ".json")) if os.path.exists(prefix + ".json") else None
    return summary, r.stdout + r.stderr
