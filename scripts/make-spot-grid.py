#!/usr/bin/env python3
"""Writes benches/scenes/spots-N-SIZE.toml: an 8 x 8 grid of floor tiles, each with a sphere
(960 triangles) on it, and N spot lights (8, 16, 32 or 64) over the grid, each a narrow cone
tilted so that it crosses the border of its cell into the next: the scene where each fragment
is reached by a few of the lights, for measuring light culling (docs/results.md)."""
import math, os, sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
out_dir = os.path.join(root, "benches", "scenes")


def scene(lights, size):
    cells = 8
    lines = [
        f"# {cells} x {cells} floor tiles with a sphere on each, {lights} spot lights each crossing",
        "# into a neighbouring cell, an ambient light (scripts/make-spot-grid.py).",
        "[output]", f"width = {size}", f"height = {size}", "background = [0.05, 0.05, 0.08]", "",
        "[camera]", "eye = [0.0, 9.0, 7.5]", "target = [0.0, 0.0, 0.0]", "up = [0.0, 1.0, 0.0]",
        "fov_y = 50.0", "",
        "[shading]", 'model = "phong"', 'specular = "blinn"', "",
        "[[light]]", 'type = "ambient"', "color = [0.08, 0.08, 0.08]", "",
    ]
    for k in range(lights):
        # Light k over cell k mod 64 (cells in a spiral of rows), tilted towards the next cell.
        cell = (k * 37) % (cells * cells)
        i, j = cell % cells, cell // cells
        x, z = i - 3.5, j - 3.5
        angle = 2.0 * math.pi * k / lights
        dx, dz = 0.35 * math.cos(angle), 0.35 * math.sin(angle)
        hue = [0.5 + 0.4 * math.cos(angle + p) for p in (0.0, 2.1, 4.2)]
        lines += [
            "[[light]]", 'type = "spot"', f"position = [{x:.4f}, 2.5, {z:.4f}]",
            f"direction = [{dx:.4f}, -1.0, {dz:.4f}]", "cutoff = 14.0", "exponent = 6.0",
            "diffuse = [" + ", ".join(f"{c:.3f}" for c in hue) + "]",
            "specular = [0.5, 0.5, 0.5]", "attenuation = [1.0, 0.1, 0.02]", "",
        ]
    for j in range(cells):
        for i in range(cells):
            x, z = i - 3.5, j - 3.5
            grey = 0.35 + 0.15 * ((i + j) % 2)
            lines += [
                "[[object]]", 'shape = "plane"', "size = 1.0", "subdivisions = 4",
                f"translate = [{x:.1f}, 0.0, {z:.1f}]",
                f"material = {{ ambient = [{grey}, {grey}, {grey}], diffuse = [{grey}, {grey}, {grey}], specular = [0.1, 0.1, 0.1], shininess = 8.0 }}",
                "",
                "[[object]]", 'shape = "sphere"', "radius = 0.3", "segments = 32", "rings = 16",
                f"translate = [{x:.1f}, 0.3, {z:.1f}]",
                "material = { ambient = [0.6, 0.6, 0.65], diffuse = [0.6, 0.6, 0.65], specular = [0.6, 0.6, 0.6], shininess = 40.0 }",
                "",
            ]
    return "\n".join(lines)


os.makedirs(out_dir, exist_ok=True)
for lights in (8, 16, 32, 64):
    for size in (512, 1024):
        with open(os.path.join(out_dir, f"spots-{lights}-{size}.toml"), "w") as f:
            f.write(scene(lights, size))
