#!/usr/bin/env python3
"""Writes the input of the CICE slotted-cylinder box test into options/data/:

box2001 (options/box2001.opts, Hunke 2001) needs no data: its land rim (-grid_land_rim), its ramp of
concentration (-ice_init_concentration_ramp) and its forcing fields are analytic, at any -grid_n.

boxslotcyl/ (options/boxslotcyl.opts, Zalesak's slotted cylinder): ice.txt, 80 x 80 cells, A = 1
and h_i = 1 m inside the slotted cylinder, no ice elsewhere. The geometry is CICE's, in its cell
coordinates x = dx (i - 1): centre (0.5, 0.75) dx (n - 1), diameter 0.3 dx (n - 1), a slot of a
sixth of the diameter wide and five sixths long from the bottom of the disc; 366 cells."""
import math
import os

n = 80
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "options", "data")
HEADER = "north row first. Made by tools/box-data.py\n"


def write_blocks(path, title, blocks):
    """Cell blocks (lists of rows, south row first) written north row first, one block after another."""
    with open(path, "w") as f:
        f.write(f"# {title}\n# {len(blocks)} blocks of {n} x {n} cells, " + HEADER)
        for rows in blocks:
            for row in rows[::-1]:
                f.write(" ".join(row) + "\n")


def slotted_cylinder(i, j):
    d = 0.3 * (n - 1)
    cx, cy, r = 0.5 * (n - 1), 0.75 * (n - 1), 0.15 * (n - 1)
    w, length = d / 6, 5 * d / 6
    in_slot = cx - w / 2 <= i <= cx + w / 2 and cy - r <= j <= cy + (length - r)
    return math.hypot(i - cx, j - cy) <= r and not in_slot


def boxslotcyl():
    dst = os.path.join(root, "boxslotcyl")
    os.makedirs(dst, exist_ok=True)
    inside = [[slotted_cylinder(i, j) for i in range(n)] for j in range(n)]
    cells = sum(map(sum, inside))
    assert cells == 366, cells  # the count CICE's definition gives
    hi = [["1" if c else "0" for c in row] for row in inside]
    write_blocks(os.path.join(dst, "ice.txt"), f"boxslotcyl initial ice: h_i = 1 m (first block) and A = 1 (second) in "
                 f"{cells} cells", [hi, hi])
    return dst


if __name__ == "__main__":
    for d in (boxslotcyl(),):
        print("wrote", os.path.normpath(d))
