#!/usr/bin/env python3
"""Writes the shipped textured scene's files into assets/: globe.obj (a UV sphere with texture
coordinates, its seam and poles split as a modelling tool writes them), globe.mtl (map_Kd a
latitude-longitude pattern, map_Ks a mask that keeps the oceans shiny) and their PNGs, and
checker.png for the floor; bumps.png, a tangent-space normal map of rounded studs (x along u,
y along v, each texel 127.5 x (n + 1) rounded). Plain Python (zlib), no image library."""
import math, os, struct, zlib

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "assets")

def png(name, w, h, texel):
    rows = []
    for y in range(h):
        row = bytearray([0])
        for x in range(w):
            row.extend(texel(x, y))
        rows.append(bytes(row))
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    data += chunk(b"IDAT", zlib.compress(b"".join(rows), 9)) + chunk(b"IEND", b"")
    with open(os.path.join(root, name), "wb") as f:
        f.write(data)

def land(u, v):
    # Continents: a few smooth blobs on the sphere, by longitude u and latitude v (0..1).
    lon, lat = 2 * math.pi * u, math.pi * (v - 0.5)
    s = math.sin(3 * lon) * math.cos(2 * lat) + 0.6 * math.sin(5 * lon + 1.3) * math.sin(3 * lat + 0.4)
    return s > 0.35

def globe(x, y):
    u, v = (x + 0.5) / 256, 1 - (y + 0.5) / 128
    if abs(v - 0.5) > 0.42:
        return (235, 240, 245)  # ice caps
    if (x % 32 == 0) or (y % 16 == 0):
        return (250, 220, 90)  # the graticule: every 45 and 22.5 degrees
    return (70, 150, 60) if land(u, v) else (30, 70, 170)

def shine(x, y):
    u, v = (x + 0.5) / 256, 1 - (y + 0.5) / 128
    return (40, 40, 40) if land(u, v) or abs(v - 0.5) > 0.42 else (255, 255, 255)

png("globe.png", 256, 128, globe)
png("globe_shine.png", 256, 128, shine)
def bumps(x, y, size=128, cells=4):
    # Domes of radius 0.4 of a cell, their height h = sqrt(r^2 - d^2) / 2 over the cell's
    # centre; the normal (-dh/du, -dh/dv, 1) normalized, with v up the image (rows go down).
    cell = size / cells
    cx, cy = (x % cell + 0.5) / cell - 0.5, (y % cell + 0.5) / cell - 0.5
    du, dv = cx, -cy
    r2, d2 = 0.4 ** 2, du * du + dv * dv
    if d2 >= r2:
        n = (0.0, 0.0, 1.0)
    else:
        h = math.sqrt(r2 - d2)
        gx, gy = -du / h / 2, -dv / h / 2
        n = (-gx, -gy, 1.0)
    length = math.sqrt(sum(c * c for c in n))
    return tuple(round(127.5 * (c / length + 1)) for c in n)

png("bumps.png", 128, 128, bumps)
png("checker.png", 256, 256, lambda x, y: (225, 220, 205) if ((x // 8) + (y // 8)) % 2 else (60, 70, 90))

segments, rings = 48, 24
lines = ["# A UV sphere of radius 1 with texture coordinates (scripts/make-textures.py).", "mtllib globe.mtl"]
for i in range(rings + 1):
    theta = math.pi * i / rings
    for j in range(segments + 1):
        phi = 2 * math.pi * j / segments
        lines.append("v %.6f %.6f %.6f" % (math.sin(theta) * math.cos(phi), math.cos(theta), -math.sin(theta) * math.sin(phi)))
for i in range(rings + 1):
    for j in range(segments + 1):
        lines.append("vt %.6f %.6f" % (j / segments, 1 - i / rings))
lines.append("usemtl globe")
at = lambda i, j: i * (segments + 1) + j + 1
for i in range(rings):
    for j in range(segments):
        a, b, c, d = at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)
        if i > 0:
            lines.append("f %d/%d %d/%d %d/%d" % (a, a, b, b, c, c))
        if i < rings - 1:
            lines.append("f %d/%d %d/%d %d/%d" % (c, c, b, b, d, d))
with open(os.path.join(root, "globe.obj"), "w") as f:
    f.write("\n".join(lines) + "\n")
with open(os.path.join(root, "globe.mtl"), "w") as f:
    f.write("# The globe's material (scripts/make-textures.py).\nnewmtl globe\nKa 0.15 0.15 0.15\nKd 1 1 1\nKs 0.6 0.6 0.6\nNs 40\nmap_Ka globe.png\nmap_Kd globe.png\nmap_Ks globe_shine.png\n")
