#!/usr/bin/env python3
"""box2001 beside CICE's EVP: the same box, the same steps from rest, the same machine, the runs alternated.

usage: tools/cice-side-by-side.py --cice-exe PATH --cice-in PATH [--icepic build/icepic] [--sizes 320,640]
                                  [--steps 6] [--rounds 3] [--work DIR] [--kdyn 1] [--ndte 240] [--revised-evp]
                                  [--icepic-args "-momentum_solver mevp -momentum_evp_subcycles 120"]

CICE is built outside the project (../shared/notes/cice-side-by-side.md gives every step; nothing of CICE is kept
here): --cice-exe is its executable (serial build), --cice-in the ice_in of its box2001 case at 80^2
(`cice.setup -g gbox80 -s box2001`). For each size the namelist is that one with nx_global, ny_global, the one block,
dxrect and dyrect (1280 km over n cells), npt = --steps, no history or restart files, and kdyn (1: EVP with ndte
subcycles; 3: CICE's Picard VP solver with the case's settings). IcePIC runs options/box2001.opts at -grid_n n
with its default solver for the same steps, or with --icepic-args (a solver file or options, such as mEVP's). With
--revised-evp CICE runs its revised (modified) EVP, revised_evp = .true. with the case's arlx = brlx, the scheme of
IcePIC's -momentum_solver mevp. Each round runs every size, CICE then IcePIC (IcePIC first in every other round), on 1 rank each; the
figures are medians over the rounds:
  CICE: its Dynamics timer a step (Timer 3; the whole run's Total is printed too);
  IcePIC: its run loop a step (the summary's wall_time_s, set-up excluded), which includes the particle cycle,
  the output checks and the diagnostics besides the momentum solve, so it is the larger of the two measures.
"""
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

import icepicrun  # noqa: E402

icepic = os.path.abspath(icepicrun.arg("--icepic", os.path.join(icepicrun.TOP, "build", "icepic")))
cice_exe = icepicrun.arg("--cice-exe", None)
cice_in = icepicrun.arg("--cice-in", None)
sizes = [int(s) for s in icepicrun.arg("--sizes", "320,640").split(",")]
steps = int(icepicrun.arg("--steps", "6"))
rounds = int(icepicrun.arg("--rounds", "3"))
kdyn = int(icepicrun.arg("--kdyn", "1"))
ndte = int(icepicrun.arg("--ndte", "240"))
revised = "--revised-evp" in sys.argv
icepic_args = icepicrun.arg("--icepic-args", "").split()
work = os.path.abspath(icepicrun.arg("--work", tempfile.mkdtemp(prefix="cice-side-")))
if not cice_exe or not cice_in or not os.access(cice_exe, os.X_OK) or not os.path.isfile(cice_in):
    sys.exit("cice-side-by-side: give --cice-exe (an executable CICE) and --cice-in (its box2001 ice_in)")


def namelist(n):
    text = open(cice_in).read()
    sets = {"nx_global": n, "ny_global": n, "block_size_x": n, "block_size_y": n, "max_blocks": 1,
            "dxrect": f"{1280e5 / n:.6e}", "dyrect": f"{1280e5 / n:.6e}", "npt": steps, "diagfreq": steps, "kdyn": kdyn, "ndte": ndte,
            "dumpfreq": "'x','x','x','x','x'", "histfreq": "'x','x','x','x','x'",
            "revised_evp": ".true." if revised else ".false."}
    for key, value in sets.items():
        text, k = re.subn(rf"^(\s*{key}\s*=).*$", rf"\g<1> {value}", text, flags=re.M)
        if k != 1:
            sys.exit(f"cice-side-by-side: {cice_in} has {k} lines setting {key}, not one")
    return text


def run_cice(n, r):
    d = os.path.join(work, f"cice_{n}_{r}")
    os.makedirs(os.path.join(d, "history"), exist_ok=True)
    os.makedirs(os.path.join(d, "restart"), exist_ok=True)
    with open(os.path.join(d, "ice_in"), "w") as f:
        f.write(namelist(n))
    shutil.copy(cice_exe, os.path.join(d, "cice"))
    p = subprocess.run(["bash", "-c", "ulimit -s unlimited; ./cice"], cwd=d, capture_output=True, text=True)
    log = p.stdout + p.stderr
    with open(os.path.join(d, "log.txt"), "w") as f:
        f.write(log)
    total = re.search(r"Timer\s+1:\s+Total\s+([0-9.]+)", log)
    dyn = re.search(r"Timer\s+3:\s+Dynamics\s+([0-9.]+)", log)
    ke = re.findall(r"tot kinetic energy \(J\)\s*=\s*([0-9.Ee+-]+)", log)
    if p.returncode != 0 or not total or not dyn or "CICE COMPLETED SUCCESSFULLY" not in log:
        sys.exit(f"cice-side-by-side: CICE at {n}^2 failed (exit {p.returncode}); see {d}/log.txt")
    return float(dyn.group(1)) / steps, float(total.group(1)), float(ke[-1]) if ke else None


def run_icepic(n, r):
    prefix = os.path.join(work, f"icepic_{n}_{r}")
    args = ["-options_file", os.path.join(icepicrun.TOP, "options", "box2001.opts"), "-grid_n", str(n), "-ts_max_time",
            str(3600 * steps), "-output_fields", "0", "-output_interval", "0", "-icepic_quiet", *icepic_args]
    res = icepicrun.launch(icepic, 1, args, prefix, timeout=3600)
    s = res.summary or {}
    if res.rc != 0 or s.get("status") != "completed" or s.get("steps") != steps:
        sys.exit(f"cice-side-by-side: IcePIC at {n}^2 failed (exit {res.rc}, status {s.get('status')}); see {prefix}")
    return s["wall_time_s"] / steps, s


rows = {n: {"cice": [], "cice_total": [], "icepic": [], "s": None, "ke": None} for n in sizes}
for r in range(rounds):
    for n in sizes:
        # the order swapped each round (ABBA): on the development machine the second run of a pair often ran faster
        if r % 2 == 0:
            c, tot, ke = run_cice(n, r)
            t, s = run_icepic(n, r)
        else:
            t, s = run_icepic(n, r)
            c, tot, ke = run_cice(n, r)
        rows[n]["cice"].append(c)
        rows[n]["cice_total"].append(tot)
        rows[n]["icepic"].append(t)
        rows[n]["s"], rows[n]["ke"] = s, ke
        print(f"round {r + 1}, {n}^2: CICE {c:.3f} s a step (total {tot:.2f} s), IcePIC {t:.3f} s a step", flush=True)

solver = ("revised EVP" if revised else "EVP") + f", ndte {ndte}" if kdyn == 1 else f"kdyn {kdyn}"
mine = " ".join(icepic_args) or "default"
print(f"\nbox2001, the first {steps} steps of 1 h from rest, 1 rank each, medians of {rounds} alternated rounds")
print(f"| cells | CICE ({solver}): dynamics s a step | IcePIC ({mine}): run loop s a step | CICE / IcePIC | "
      "IcePIC Newton a step, GMRES a Newton it | kinetic energy at the end: CICE, IcePIC (J) |")
print("|---|---|---|---|---|---|")
for n in sizes:
    c, t, s = statistics.median(rows[n]["cice"]), statistics.median(rows[n]["icepic"]), rows[n]["s"]
    newton = s["snes_iterations"] / steps
    its = f"{newton:.1f}, {s['ksp_iterations'] / s['snes_iterations']:.1f}" if s["snes_iterations"] else "-"
    print(f"| {n}^2 | {c:.3f} | {t:.3f} | {c / t:.2f} | {its} | "
          f"{rows[n]['ke']:.4e}, {s['kinetic_energy_J']:.4e} |")
print(f"\nruns in {work}")
print(json.dumps({str(n): {k: v for k, v in rows[n].items() if k != "s"} for n in sizes}))
