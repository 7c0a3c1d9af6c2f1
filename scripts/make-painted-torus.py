#!/usr/bin/env python3
"""Writes assets/painted_torus.obj: a torus with a colour per vertex (`v x y z r g b`, as
MeshLab writes them), the shipped vertex-colour model. The hue runs once around the ring
from red through yellow, green and cyan to blue, so the ring's first and last columns of
vertices lie at one place with two colours: a seam where the colour jumps and the smooth
normals do not (vkshade welds the position for the normals and keeps the two colours apart).
Bands of white around the tube show the colour multiplying k_a and k_d, not replacing them."""
import colorsys
import math
import sys

R, r = 1.0, 0.38          # major and minor radius
SEGMENTS, RINGS = 64, 24  # around the ring, around the tube

out = sys.argv[1] if len(sys.argv) > 1 else "assets/painted_torus.obj"
lines = ["# A vertex-coloured torus (scripts/make-painted-torus.py): v x y z r g b, linear RGB"]
for i in range(SEGMENTS + 1):  # the last column repeats the first's positions
    u = 2 * math.pi * (i % SEGMENTS) / SEGMENTS
    hue = 0.66 * i / SEGMENTS
    for j in range(RINGS):
        w = 2 * math.pi * j / RINGS
        x = (R + r * math.cos(w)) * math.cos(u)
        z = -(R + r * math.cos(w)) * math.sin(u)
        y = r * math.sin(w)
        band = (j // 3) % 4 == 3
        c = (1.0, 1.0, 1.0) if band else colorsys.hsv_to_rgb(hue, 0.85, 1.0)
        lines.append("v %.6f %.6f %.6f %.4f %.4f %.4f" % (x, y, z, *c))
for i in range(SEGMENTS):
    for j in range(RINGS):
        a = i * RINGS + j + 1
        b = (i + 1) * RINGS + j + 1
        c = (i + 1) * RINGS + (j + 1) % RINGS + 1
        d = i * RINGS + (j + 1) % RINGS + 1
        lines.append("f %d %d %d %d" % (a, b, c, d))
with open(out, "w") as f:
    f.write("\n".join(lines) + "\n")
