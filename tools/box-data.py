#!/usr/bin/env python3
"""Writes the inputs of options/box2001.opts (the box test of Hunke 2001, as CICE defines it) into
options/data/box2001/: mask.txt, 80 x 80 cells with the outer 2 rows and columns land; ice.txt,
h_i = 2 m everywhere and the concentration A = (i - 1/2)/80 of the global cell column i = 1..80."""
import os

n, rim = 80, 2
dst = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "options", "data", "box2001")
os.makedirs(dst, exist_ok=True)
land = [[1 if min(i, j, n - 1 - i, n - 1 - j) < rim else 0 for i in range(n)] for j in range(n)]
with open(os.path.join(dst, "mask.txt"), "w") as f:
    f.write("# box2001 land mask: 80 x 80 cells, the outer 2 rows and columns land; 0 sea, 1 land, north row first\n")
    f.write("# Made by tools/box2001-data.py\n")
    for row in land[::-1]:
        f.write(" ".join(map(str, row)) + "\n")
with open(os.path.join(dst, "ice.txt"), "w") as f:
    f.write("# box2001 initial ice: h_i = 2 m, concentration A = (i - 1/2)/80 (i = 1..80 from the west), north row first\n")
    f.write("# First block h_i (m), second block N. Made by tools/box2001-data.py\n")
    for _ in range(n):
        f.write(" ".join("2" for i in range(n)) + "\n")
    for _ in range(n):
        f.write(" ".join(f"{(i + 0.5) / n:.6f}" for i in range(n)) + "\n")
print("wrote", dst)
