#!/usr/bin/env python3
"""Writes the Liaodong Bay inputs of options/liaodong.opts from the Bohai Sea data set.

usage: tools/liaodong-data.py [SOURCE] (default ../shared/data/bohai, beside the checkout)

For each resolution (0.1, 0.05, 0.025 deg) of the `liaodong` region (119.5-122.5 E, 38.5-41.2 N,
cell edges) it writes into options/data/liaodong/:
  mask_<d>deg.txt   the computational land mask, 0 sea / 1 land, north row first: land wherever the
                    source's bohai_region file is 0 (land, lakes, Yellow Sea water, isolated lagoons)
  ice_<d>deg.txt    IDEALISED initial ice (h_i, then N), see below
  wind_north_event.csv  an IDEALISED north-wind event (time, speed, direction)
  depth_<d>deg.txt  the ETOPO5 depth (m, positive down) at the cell centres, north row first, as in
                    the source (not masked; negative where ETOPO5 has land)
The source files were made with GMT 6.4 grdlandmask from GSHHG 2.3.7 (LGPL-3+) and from ETOPO5
(NOAA/NGDC, public domain); options/data/liaodong/README.md says how.
"""
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
src = sys.argv[1] if len(sys.argv) > 1 else os.path.normpath(os.path.join(here, "..", "..", "shared", "data", "bohai"))
dst = os.path.join(here, "..", "options", "data", "liaodong")
ICE_EDGE, ICE_HEAD = 40.3, 41.0  # degrees N: the idealised ice edge, and where the ice is thickest
os.makedirs(dst, exist_ok=True)


def rows(path):
    head, data = [], []
    for line in open(path):
        (head if line.startswith("#") else data).append(line.rstrip("\n"))
    return head, [l.split() for l in data if l.strip()]


def write_grid(name, header, lines):
    """A cell file of options/data/liaodong/: '#' header lines, then one line per row."""
    with open(os.path.join(dst, name), "w") as f:
        f.write("".join(f"# {h}\n" for h in header) + "".join(f"{l}\n" for l in lines))


for d in ("0.1", "0.05", "0.025"):
    head, reg = rows(os.path.join(src, "txt", f"liaodong_{d}deg_bohai_region.txt"))
    write_grid(f"mask_{d}deg.txt",
               [f"Liaodong Bay land mask, {d} deg cells over 119.5-122.5 E, 38.5-41.2 N (cell edges), {len(reg[0])} x {len(reg)}",
                "0 sea, 1 land, north row first. Land: not Bohai Sea proper in the source's bohai_region file",
                "(GSHHG 2.3.7 full coastline, LGPL-3+, through GMT grdlandmask; see README.md). Made by tools/liaodong-data.py"],
               [" ".join("0" if v == "1" else "1" for v in r) for r in reg])
    head, dep = rows(os.path.join(src, "bathy", f"liaodong_{d}deg_depth_etopo5.txt"))
    write_grid(f"depth_{d}deg.txt",
               [f"Liaodong Bay depth (m, positive down) at the centres of {d} deg cells over 119.5-122.5 E, 38.5-41.2 N, north row first",
                "ETOPO5 (NOAA/NGDC 1988, public domain), bilinear at the cell centres; not masked (negative: ETOPO5 land)",
                "Made by tools/liaodong-data.py from the source's bathy file"],
               [" ".join(r) for r in dep])
    # idealised initial ice (no 2004 satellite image is available offline): over the sea cells of the
    # bay north of ICE_EDGE, floes thinning from 20 cm at the bay head to 10 cm at the edge and
    # concentration from 100 % to 80 % (the paper: 80-100 %; observed 9-13 cm at JZ20-2)
    _, bay = rows(os.path.join(src, "txt", f"liaodong_{d}deg_liaodongbay_region.txt"))
    step = float(d)
    hi_rows, n_rows = [], []
    for r, row in enumerate(bay):
        lat = 41.2 - (r + 0.5) * step
        frac = min(max((lat - ICE_EDGE) / (ICE_HEAD - ICE_EDGE), 0.0), 1.0)
        ice = [lat >= ICE_EDGE and v == "1" and reg[r][c] == "1" for c, v in enumerate(row)]
        hi_rows.append(" ".join(f"{0.10 + 0.10 * frac:.4f}" if k else "0" for k in ice))
        n_rows.append(" ".join(f"{0.80 + 0.20 * frac:.4f}" if k else "0" for k in ice))
    with open(os.path.join(dst, f"ice_{d}deg.txt"), "w") as f:
        f.write(f"# IDEALISED initial ice for Liaodong Bay, {d} deg cells, north row first (no 2004 ice image is available offline).\n")
        f.write(f"# Ice on the bay's sea cells north of {ICE_EDGE} N: h_i from 0.10 m at the edge to 0.20 m at {ICE_HEAD} N and beyond,\n")
        f.write("# N from 0.80 to 1.00, linear in latitude. First block: h_i (m); second block: N. Made by tools/liaodong-data.py\n")
        f.write("\n".join(hi_rows) + "\n")
        f.write("\n".join(n_rows) + "\n")
    print(f"wrote mask_{d}deg.txt, depth_{d}deg.txt and ice_{d}deg.txt ({len(reg[0])} x {len(reg)})")

# idealised wind (no 2004 series is available offline): a north-wind event of 5-10 m/s over 72 h
WIND = ((0, 5.0), (12, 8.0), (24, 10.0), (48, 10.0), (60, 7.0), (72, 5.0))
with open(os.path.join(dst, "wind_north_event.csv"), "w") as f:
    f.write("# IDEALISED wind for the Liaodong Bay scene (no 2004 series is available offline): a north-wind event,\n")
    f.write("# 5 m/s rising to 10 m/s for a day and easing to 5 m/s, from 0 degrees (north) throughout. Made by tools/liaodong-data.py\n")
    f.write("# time (s), speed (m/s), direction the wind blows from (degrees)\n")
    for h, sp in WIND:
        f.write(f"{h * 3600},{sp},0\n")
print("wrote wind_north_event.csv")
