"""What IcePIC's check scripts (tests/) and studies (tools/) share: mpiexec with the environment it needs, one run of
icepic with its summary, command-line values, and named checks that fail the script."""
import json
import math
import os
import subprocess
import sys
from collections import namedtuple

TOP = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
# root in a container, and more ranks than cores on a small machine
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
MPIEXEC = os.environ.get("MPIEXEC", "mpiexec").split()
Run = namedtuple("Run", "rc out summary cmd")
# The ridging scene's (options/ridging.opts: Table 1's ice, a 15 m/s wind) wind stress tau_a (N/m^2) and K_p of Eq. 5
# (N/m^3), from the paper's figures here rather than from the code under test
RIDGE_TAU = 1.29 * 0.0015 * 15 ** 2
RIDGE_KP = math.tan(math.pi / 4 + math.radians(46) / 2) ** 2 * (1 - 910 / 1010) * 910 * 9.81
fails = []


def arg(name, default):
    """The value after name on the command line, or default."""
    return sys.argv[sys.argv.index(name) + 1] if name in sys.argv else default


def check_that(ok, what):
    """Records a named check; the script fails at finish() if any did."""
    print(("pass: " if ok else "FAIL: ") + what, flush=True)
    if not ok:
        fails.append(what)


def finish():
    """Exits non-zero, with the count, if a check failed."""
    if fails:
        sys.exit(f"{len(fails)} check(s) failed")


def launch(icepic, n, args, prefix, cwd=None, timeout=600, keep_summary=True):
    """Runs icepic on n ranks with args, its files named by prefix. Returns its exit status, its output, its JSON
    summary (None without one; removed after reading unless keep_summary) and the command."""
    cmd = MPIEXEC + ["-n", str(n), icepic, *args, "-output_prefix", prefix]
    r = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=timeout, cwd=cwd)
    summary = None
    if os.path.exists(prefix + ".json"):
        with open(prefix + ".json") as f:
            summary = json.load(f)
        if not keep_summary:
            os.remove(prefix + ".json")
    return Run(r.returncode, r.stdout + r.stderr, summary, cmd)


def failed(r, why="run failed"):
    """Ends the script with the command and the tail of its output."""
    sys.exit(f"{why} (exit {r.rc}): {' '.join(r.cmd)}\n{r.out[-4000:]}")


def run(icepic, n, prefix, args, expect_fail=False, cwd=None, timeout=600):
    """The check scripts' run, quiet: expect_fail says whether it must fail (None: either), and an unexpected outcome
    ends the script. Returns the summary (None without one) and the output."""
    r = launch(icepic, n, [*args, "-icepic_quiet"], prefix, cwd=cwd, timeout=timeout)
    if expect_fail is not None and (r.rc != 0) != expect_fail:
        failed(r, "run succeeded unexpectedly" if expect_fail else "run failed unexpectedly")
    return r.summary, r.out


def write_mask(path, land):
    """Writes a land mask (-grid_mask_file) from land[j, i] (1 land, 0 sea; row 0 the south row), north row first;
    returns path."""
    with open(path, "w") as f:
        f.write("# test mask: 0 sea, 1 land, north row first\n")
        for row in land[::-1]:
            f.write(" ".join(str(int(v)) for v in row) + "\n")
    return path


def kill_session(proc, sig=9):
    """Sends sig to every process of the session proc leads (started with start_new_session=True): the ranks that
    mpiexec starts have process groups of their own, so killing mpiexec's group would leave them running."""
    pids = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                if os.getsid(int(d)) == proc.pid:
                    pids.append(int(d))
            except OSError:
                pass
    for pid in sorted(pids, key=lambda p: p == proc.pid):  # the ranks first, mpiexec last
        try:
            os.kill(pid, sig)
        except OSError:
            pass
    proc.wait()
