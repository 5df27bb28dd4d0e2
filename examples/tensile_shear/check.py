#!/usr/bin/env python3
"""Runs the tensile & shear example into OUT_DIR and checks what the seed case must show:
the run finishes with an energy balance error of at most 1 %; the first elements to convert lie
within two element sizes of an initial crack tip; at the end the failed elements (now particles)
form a band that connects the two initial cracks; the halves slide (the shear force falls from
its peak). Then draws the charts (plot.py). With --determinism it also runs the first 12 ms twice,
on 1 and on 2 threads, and checks that the same elements convert in the same order at the same steps.

Usage: FEMDEM=path/to/femdem /usr/bin/python3 check.py OUT_DIR [--determinism]
"""
import csv
import json
import math
import os
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import meshio

here = Path(__file__).resolve().parent
args = [a for a in sys.argv[1:] if not a.startswith("--")]
out = Path(args[0] if args else here / "out")
femdem = os.environ.get("FEMDEM", "femdem")
H_ELEMENT = 0.003  # the mesh size of specimen.geo
TIPS = [(0.025, 0.1), (0.175, 0.1)]
CRACKS = [((0.0, 0.1), (0.025, 0.1)), ((0.175, 0.1), (0.2, 0.1))]


def run(scene, out_dir, *extra):
    r = subprocess.run([femdem, "run", str(scene), "--out", str(out_dir), "--quiet", *extra], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"femdem failed ({r.returncode}): {r.stderr}")
    return json.load(open(Path(out_dir) / "summary.json"))


def conversions(out_dir):
    return list(csv.DictReader(open(Path(out_dir) / "conversions.csv")))


def distance_to_segment(p, a, b):
    ax, ay = a
    bx, by = b
    t = max(0.0, min(1.0, ((p[0] - ax) * (bx - ax) + (p[1] - ay) * (by - ay)) / ((bx - ax) ** 2 + (by - ay) ** 2)))
    return math.hypot(p[0] - ax - t * (bx - ax), p[1] - ay - t * (by - ay))


def band_connects(out_dir, converted_tags):
    """Whether the converted elements, joined through shared nodes, link the two cracks (the first
    VTU frame holds every element with its tag)."""
    m = meshio.read(Path(out_dir) / "vtk" / "blocks_000000.vtu")
    triangles = m.cells_dict["triangle"]
    tags = [int(t) for t in m.cell_data_dict["element_tag"]["triangle"]]
    by_tag = dict(zip(tags, triangles))
    failed = [by_tag[t] for t in converted_tags]
    node_elements = defaultdict(list)
    for k, tri in enumerate(failed):
        for n in tri:
            node_elements[int(n)].append(k)
    centroid = [m.points[tri, :2].mean(axis=0) for tri in failed]
    near = [[distance_to_segment(c, a, b) < 1.5 * H_ELEMENT for c in centroid] for a, b in CRACKS]
    seen = set(k for k, n in enumerate(near[0]) if n)
    stack = list(seen)
    while stack:
        k = stack.pop()
        for n in failed[k]:
            for j in node_elements[int(n)]:
                if j not in seen:
                    seen.add(j)
                    stack.append(j)
    return any(near[1][k] for k in seen)


s = run(here / "scene.toml", out)
rows = conversions(out)
hist = list(csv.DictReader(open(out / "history.csv")))
force = [float(r["frame_force_side"]) + float(r["frame_force_top"]) for r in hist]
peak, final = max(force), force[-1]
first = rows[:3]
first_distance = [min(math.hypot(float(r["x"]) - tx, float(r["y"]) - ty) for tx, ty in TIPS) for r in first]
connected = band_connects(out, [int(r["element_tag"]) for r in rows])
balance = s["energy"]["balance_error"]
prof = s["profile"]
print(f"steps {s['steps']}, wall {s['wall_seconds']:.1f} s (fem {prof['fem']:.1f}, contact detection "
      f"{prof['contact_detection']:.2f}, contact forces {prof['contact_forces']:.2f}, conversion {prof['conversion']:.2f}, "
      f"time step {prof['time_step']:.2f}, output {prof['output']:.2f}); {s['n_conversions']} conversions "
      f"({s['n_conversions_limited']} limited), {s['n_contacts']} contacts; first conversions at "
      f"{', '.join(f'{d * 1e3:.1f}' for d in first_distance)} mm from a tip; shear force peak {peak / 1e3:.1f} kN/m, "
      f"final {final / 1e3:.1f} kN/m; band connects the cracks: {connected}; balance error {balance:.2e}")
failures = []
if s["status"] != "finished":
    failures.append(f"the run failed: {s['message']}")
if not balance <= 0.01:
    failures.append(f"energy balance error {balance:.3g} above 0.01")
if not rows:
    failures.append("no element converted")
elif first_distance[0] > 2 * H_ELEMENT:
    failures.append(f"the first conversion is {first_distance[0] * 1e3:.1f} mm from the nearest crack tip (> 2 h)")
if not connected:
    failures.append("the failed elements do not connect the two cracks")
if not final < 0.8 * peak:
    failures.append(f"no slip: the shear force ends at {final / peak:.2f} of its peak")

if "--determinism" in sys.argv:
    text = (here / "scene.toml").read_text()
    text = text.replace('file = "specimen.geo"', f'file = "{here / "specimen.geo"}"').replace("end_time = 0.04", "end_time = 0.012")
    short = out / "short.toml"
    short.write_text(text)
    runs = {}
    for threads in (1, 2, 3):
        run_dir = out / f"short_{threads}"
        run(short, run_dir, "--threads", str(threads))
        runs[threads] = (conversions(run_dir), (run_dir / "history.csv").read_bytes())
    a = runs[1][0]
    same = all(runs[t] == runs[1] for t in (2, 3))
    print(f"determinism: {len(a)} conversions in 12 ms on 1 thread, {len(runs[2][0])} on 2, {len(runs[3][0])} on 3; "
          f"conversions and history identical: {same}")
    if not same or not a:
        failures.append("the conversions or the history differ between the 1-, 2- and 3-thread runs")

subprocess.run([sys.executable, str(here / "plot.py"), str(out)], check=True)
if failures:
    sys.exit("tensile & shear: FAILED: " + "; ".join(failures))
print("tensile & shear: OK")
