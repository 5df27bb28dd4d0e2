#!/usr/bin/env python3
"""Runs a scene, cut short, through the femdem command as one process and under mpirun on
several ranks, and checks that the ranks give the serial result: the same conversions at the same
steps (conversions.csv), the same VTU pieces and mesh byte for byte (nodes, particles, stresses,
states), history.csv's probes, displacements and forces the same bits and its energy terms within
1e-9 of their scale, summary.json alike (energies within 1e-9) with "ranks": N.

The ranks split the elements (METIS) and add the nodal forces in the serial order, so the motion
is the same bits; only the energy sums over elements are added per rank and then in rank order.

Usage: FEMDEM=path/to/femdem MPIRUN=mpirun /usr/bin/python3 cli_ranks.py SCENE.toml END_TIME OUT_DIR [RANKS...]
RANKS defaults to 2 3. Prints "ranks NAME: OK" when every run agrees with the serial one.
"""
import csv
import filecmp
import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from cut_scene import cut_scene

if len(sys.argv) < 4:
    sys.exit(__doc__)
scene, end_time, out = Path(sys.argv[1]).resolve(), sys.argv[2], Path(sys.argv[3])
rank_counts = [int(r) for r in sys.argv[4:]] or [2, 3]
femdem = os.environ.get("FEMDEM", "femdem")
mpirun = os.environ.get("MPIRUN", "mpirun")
name = scene.parent.name + "/" + scene.name
RUN_KEYS = {"wall_seconds", "element_steps_per_second", "particle_steps_per_second", "profile", "threads", "warnings",
            "thread_pool", "ranks"}
TOLERANCE = 1e-9

shutil.rmtree(out, ignore_errors=True)
try:
    cut = cut_scene(scene, end_time, out / "scene")
except ValueError as e:
    sys.exit(f"ranks {name}: FAILED: {e}")

launcher = [mpirun, "--oversubscribe", "--bind-to", "none"]
if hasattr(os, "geteuid") and os.geteuid() == 0:
    launcher.append("--allow-run-as-root")
env = dict(os.environ, OMPI_MCA_btl_vader_single_copy_mechanism="none")


def run(ranks):
    run_dir = out / f"ranks_{ranks}"
    command = [femdem, "run", str(cut), "--out", str(run_dir), "--quiet", "--threads", "1"]
    if ranks > 1:
        command = launcher + ["-np", str(ranks)] + command
    r = subprocess.run(command, capture_output=True, text=True, env=env)
    if r.returncode != 0:
        sys.exit(f"ranks {name}: FAILED: femdem on {ranks} rank(s) exited {r.returncode}: {(r.stderr or r.stdout).strip()[-2000:]}")
    files = sorted(p.relative_to(run_dir) for p in run_dir.rglob("*") if p.is_file() and p.suffix != ".log")
    return run_dir, files, json.loads((run_dir / "summary.json").read_text())


def close(a, b, scale):
    return a == b or abs(a - b) <= TOLERANCE * max(scale, abs(a), abs(b))


base_dir, base_files, base_summary = run(1)
failures, notes = [], []
for ranks in rank_counts:
    run_dir, files, summary = run(ranks)
    if summary.get("ranks") != ranks:
        failures.append(f"summary.json of {ranks} ranks says ranks = {summary.get('ranks')}")
    if files != base_files:
        failures.append(f"{ranks} ranks wrote other files: {sorted(set(map(str, files)) ^ set(map(str, base_files)))}")
        continue
    for f in files:
        if f.name in ("summary.json", "history.csv"):
            continue
        if not filecmp.cmp(base_dir / f, run_dir / f, shallow=False):
            failures.append(f"{f} differs between 1 and {ranks} ranks")
    # history.csv: energy columns within the tolerance of the column's scale, the rest the same bits
    with open(base_dir / "history.csv") as a, open(run_dir / "history.csv") as b:
        rows_a, rows_b = list(csv.reader(a)), list(csv.reader(b))
    if len(rows_a) != len(rows_b) or rows_a[0] != rows_b[0]:
        failures.append(f"history.csv of {ranks} ranks has {len(rows_b)} rows, the serial one {len(rows_a)}")
        continue
    header = rows_a[0]
    energy_columns = {j for j, h in enumerate(header) if re.search(r"energy|work|strain_e|kinetic|plastic|damping|contact_e|friction|conversion|balance|hourglass|internal|initial", h)}
    same_bits = 0
    worst = 0.0
    for j, column in enumerate(header):
        values_a = [float(r[j]) for r in rows_a[1:]]
        values_b = [float(r[j]) for r in rows_b[1:]]
        scale = max((abs(v) for v in values_a if math.isfinite(v)), default=0.0)
        for va, vb, sa, sb in zip(values_a, values_b, (r[j] for r in rows_a[1:]), (r[j] for r in rows_b[1:])):
            if sa == sb:
                same_bits += 1
                continue
            if j not in energy_columns:
                failures.append(f"history.csv column '{column}' differs between 1 and {ranks} ranks: {sa} vs {sb}")
                break
            if not close(va, vb, scale):
                failures.append(f"history.csv energy '{column}' differs by more than {TOLERANCE:g} of its scale: {sa} vs {sb}")
                break
            worst = max(worst, abs(va - vb) / max(scale, 1e-300))
    cells = (len(rows_a) - 1) * len(header)
    notes.append(f"{ranks} ranks: history {same_bits} of {cells} values the same bits, energies within {worst:.1e} of scale")
    for k, v in base_summary.items():
        if k in RUN_KEYS:
            continue
        w = summary.get(k)
        if k == "energy":
            for term, value in v.items():
                if not close(value, w.get(term, float("nan")), max(abs(x) for x in v.values())):
                    failures.append(f"summary.json energy '{term}' of {ranks} ranks: {w.get(term)} vs {value}")
        elif k in ("unbalanced_force_ratio", "unbalanced_force_ratio_lower_quartile") and isinstance(v, float):
            if not close(v, w, abs(v)):
                failures.append(f"summary.json '{k}' of {ranks} ranks: {w} vs {v}")
        elif w != v:
            failures.append(f"summary.json '{k}' differs between 1 and {ranks} ranks: {v} vs {w}")

s = base_summary
print(f"ranks {name}: to t = {end_time} s, {s['steps']} steps, {s.get('n_conversions', 0)} conversions, "
      f"{s['n_contacts']} contacts at the end; {len(base_files)} files compared on 1 and {', '.join(map(str, rank_counts))} ranks")
for n in notes:
    print(f"ranks {name}: {n}")
if failures:
    sys.exit(f"ranks {name}: FAILED: " + "; ".join(failures[:10]))
print(f"ranks {name}: OK")
