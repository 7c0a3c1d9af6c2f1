#!/usr/bin/env python3
"""scripts/bench-compare.py OLD_BINARY NEW_BINARY [ROUNDS]: the performance issue's table.

For each scene of ../shared/bench-scenes (or $VKSHADE_BENCH_SCENES) and each variant the issue
measures, runs `vkshade bench` with that one point (20 timed frames after 2 warm-up frames, the
scene's own tessellation and size, RGBA8) with the old and the new binary, alternating, in fresh
processes, ROUNDS times (default 3); takes each point's median wall time and the floor's (the
same size), then the median over rounds. Also the set-up: process start to the PNG written for
the 1M-triangle Phong scene at 512 x 512; and the floor at 1024 x 1024 with an RGBA32F target
(`--format exr`), the issue's first row. Prints a Markdown table of old, new and new / old."""
import csv, os, statistics, subprocess, sys, tempfile, time

old, new = sys.argv[1], sys.argv[2]
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 3
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
scenes = os.environ.get("VKSHADE_BENCH_SCENES", os.path.join(root, "..", "shared", "bench-scenes"))
points = [
    ("sphere-16-1024", "phong"), ("sphere-16-1024", "gouraud"),
    ("sphere-64-1024", "phong"), ("sphere-64-1024", "gouraud"),
    ("sphere-256-1024", "phong"),
    ("sphere-1024-512", "phong"), ("sphere-1024-1024", "phong"),
    ("sphere-1024-512", "gouraud"), ("sphere-1024-1024", "gouraud"),
    ("sphere-1024-512", "flat"), ("sphere-1024-1024", "flat"),
    ("lights8-256-512", "phong"), ("lights8-256-1024", "phong"),
]
if os.environ.get("VKSHADE_BENCH_POINTS"):
    # SCENE/MODEL each; a scene beyond the issue's list (benches/scenes' spots-N-SIZE, say)
    # is measured at its own first shape's tessellation.
    wanted = [tuple(p.split("/")) for p in os.environ["VKSHADE_BENCH_POINTS"].split(",")]
    points = wanted
own_tessellation = not all(p[0].startswith(("sphere-", "lights8-")) for p in points)

def segments(name):
    return name.split("-")[1]

def own_segments(name):
    """The segments of the scene's first tessellated shape (the bench's --tessellation sets
    every shape's)."""
    with open(os.path.join(scenes, name + ".toml")) as f:
        for line in f:
            if line.startswith("segments"):
                return line.split("=")[1].strip()
    return "32"

def size(name):
    n = name.split("-")[2]
    return f"{n}x{n}"

def bench(binary, scene, model, out, fmt="png"):
    tessellation = ["--tessellation", own_segments(scene) if own_tessellation else segments(scene)]
    args = [binary, "bench", os.path.join(scenes, scene + ".toml"), "--shading", model,
            "--specular", "phong", *tessellation, "--samples", "1",
            "--sizes", size(scene), "--frames", "20", "--warmup", "2",
            "--reference-samples", "1", "--format", fmt, "--out", out]
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "bench.csv")) as f:
        row = next(csv.DictReader(f))
    return float(row["wall_ms_median"]), float(row["floor_wall_ms"])

def setup(binary, work):
    scene = os.path.join(scenes, "sphere-1024-512.toml")
    start = time.perf_counter()
    subprocess.run([binary, "render", scene, "-o", os.path.join(work, "setup.png"),
                    "--no-pipeline-cache"], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    return 1e3 * (time.perf_counter() - start)

results = {}
with tempfile.TemporaryDirectory() as work:
    for r in range(rounds):
        for side, binary in (("old", old), ("new", new)) if r % 2 == 0 else (("new", new), ("old", old)):
            for scene, model in points:
                ms, floor = bench(binary, scene, model, os.path.join(work, side))
                results.setdefault((scene, model, side), []).append(ms)
                results.setdefault((size(scene) + " floor", "", side), []).append(floor)
            if os.path.exists(os.path.join(scenes, "sphere-16-1024.toml")):
                _, floor = bench(binary, "sphere-16-1024", "gouraud", os.path.join(work, side), "exr")
                results.setdefault(("1024x1024 floor RGBA32F", "", side), []).append(floor)
            if os.path.exists(os.path.join(scenes, "sphere-1024-512.toml")):
                results.setdefault(("set-up, 1M Phong 512", "", side), []).append(setup(binary, work))
        print(f"round {r + 1} of {rounds} done", file=sys.stderr)

print("| point | old ms | new ms | new / old |")
print("|---|---:|---:|---:|")
keys = sorted({k[:2] for k in results}, key=lambda k: (not k[0].endswith("floor"), k))
for key in keys:
    o = statistics.median(results[key + ("old",)])
    n = statistics.median(results[key + ("new",)])
    name = f"{key[0]} {key[1]}".strip()
    print(f"| {name} | {o:.2f} | {n:.2f} | {n / o:.3f} |")
