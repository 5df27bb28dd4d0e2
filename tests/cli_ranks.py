#!/usr/bin/env python3
"""Runs a scene, cut short, through the femdem command as one process and under mpirun on
several ranks, and checks that the ranks give the serial result: the same conversions at the same
steps (conversions.csv), the same VTU pieces and mesh byte for byte (nodes, particles, stresses,
states), history.csv's probes, displacements and forces the same bits and its energy terms within
1e-9 of their scale, summary.json alike (energies within 1e-9) with "ranks": N.

The ranks split the elements (METIS) and add the nodal forces in the serial order, so the motion
is the same bits; only the energy sums over elements are added per rank and then in rank order.

With --restart, checkpoints too: a run on the first RANKS count writes checkpoints (at 0.3, 0.6
and 0.9 of the time), and the first is restarted on every RANKS count and on one rank;
each restarted run must give the serial run's outputs as above (a checkpoint holds the whole
state, whatever the ranks that wrote it).

Usage: FEMDEM=path/to/femdem MPIRUN=mpirun /usr/bin/python3 cli_ranks.py SCENE.toml END_TIME OUT_DIR [RANKS...] [--restart]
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

args = [a for a in sys.argv[1:] if a != "--restart"]
with_restart = len(args) < len(sys.argv) - 1
if len(args) < 3:
    sys.exit(__doc__)
scene, end_time, out = Path(args[0]).resolve(), args[1], Path(args[2])
rank_counts = [int(r) for r in args[3:]] or [2, 3]
femdem = os.environ.get("FEMDEM", "femdem")
mpirun = os.environ.get("MPIRUN", "mpirun")
name = scene.parent.name + "/" + scene.name
RUN_KEYS = {"wall_seconds", "element_steps_per_second", "particle_steps_per_second", "profile", "threads", "warnings",
            "thread_pool", "ranks", "restarted_from", "n_checkpoints", "last_checkpoint"}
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


def run(ranks, scene_file=None, label=None, extra=()):
    run_dir = out / (label or f"ranks_{ranks}")
    command = [femdem, "run", str(scene_file or cut), "--out", str(run_dir), "--quiet", "--threads", "1", *extra]
    if ranks > 1:
        command = launcher + ["-np", str(ranks)] + command
    r = subprocess.run(command, capture_output=True, text=True, env=env)
    if r.returncode != 0:
        sys.exit(f"ranks {name}: FAILED: femdem on {ranks} rank(s) exited {r.returncode}: {(r.stderr or r.stdout).strip()[-2000:]}")
    files = sorted(p.relative_to(run_dir) for p in run_dir.rglob("*")
                   if p.is_file() and p.suffix != ".log" and p.parent.name != "checkpoints")
    return run_dir, files, json.loads((run_dir / "summary.json").read_text())


def close(a, b, scale):
    return a == b or abs(a - b) <= TOLERANCE * max(scale, abs(a), abs(b))


base_dir, base_files, base_summary = run(1)
failures, notes = [], []


def compare(what, ranks, run_dir, files, summary):
    """Appends to failures what differs between the serial run and this one."""
    if summary.get("ranks") != ranks:
        failures.append(f"summary.json of {what} says ranks = {summary.get('ranks')}")
    if files != base_files:
        failures.append(f"{what} wrote other files: {sorted(set(map(str, files)) ^ set(map(str, base_files)))}")
        return
    for f in files:
        if f.name in ("summary.json", "history.csv"):
            continue
        if not filecmp.cmp(base_dir / f, run_dir / f, shallow=False):
            failures.append(f"{f} differs between 1 rank and {what}")
    # history.csv: energy columns within the tolerance of the column's scale, the rest the same bits
    with open(base_dir / "history.csv") as a, open(run_dir / "history.csv") as b:
        rows_a, rows_b = list(csv.reader(a)), list(csv.reader(b))
    if len(rows_a) != len(rows_b) or rows_a[0] != rows_b[0]:
        failures.append(f"history.csv of {what} has {len(rows_b)} rows, the serial one {len(rows_a)}")
        return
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
                failures.append(f"history.csv column '{column}' differs between 1 rank and {what}: {sa} vs {sb}")
                break
            if not close(va, vb, scale):
                failures.append(f"history.csv energy '{column}' differs by more than {TOLERANCE:g} of its scale: {sa} vs {sb}")
                break
            worst = max(worst, abs(va - vb) / max(scale, 1e-300))
    cells = (len(rows_a) - 1) * len(header)
    notes.append(f"{what}: history {same_bits} of {cells} values the same bits, energies within {worst:.1e} of scale")
    for k, v in base_summary.items():
        if k in RUN_KEYS:
            continue
        w = summary.get(k)
        if k == "energy":
            for term, value in v.items():
                if not close(value, w.get(term, float("nan")), max(abs(x) for x in v.values())):
                    failures.append(f"summary.json energy '{term}' of {what}: {w.get(term)} vs {value}")
        elif k in ("unbalanced_force_ratio", "unbalanced_force_ratio_lower_quartile") and isinstance(v, float):
            if not close(v, w, abs(v)):
                failures.append(f"summary.json '{k}' of {what}: {w} vs {v}")
        elif w != v:
            failures.append(f"summary.json '{k}' differs between 1 rank and {what}: {v} vs {w}")

for ranks in rank_counts:
    compare(f"{ranks} ranks", ranks, *run(ranks))
if with_restart:
    # checkpoints at 0.3, 0.6 and 0.9 of the time, on the first ranks count; the first
    # restarted on every count and on one rank, into new directories (the earlier VTU copied)
    interval = float(end_time) * 0.3
    text = cut.read_text()
    text, n = re.subn(r"(?m)^\[output\][^\n]*\n", lambda m: m.group(0) + f"checkpoint_interval = {interval!r}\ncheckpoint_keep = 5\n", text)
    if n != 1:
        text += f"\n[output]\ncheckpoint_interval = {interval!r}\ncheckpoint_keep = 5\n"
    saving = cut.with_name("saving.toml")
    saving.write_text(text)
    writer = rank_counts[0]
    run_dir, files, summary = run(writer, saving, f"saving_{writer}")
    compare(f"{writer} ranks writing checkpoints", writer, run_dir, files, summary)
    checkpoints = sorted((run_dir / "checkpoints").glob("checkpoint_*.femdem"))
    if len(checkpoints) != 3 or summary.get("n_checkpoints") != 3:
        failures.append(f"{writer} ranks wrote checkpoints {[c.name for c in checkpoints]}, n_checkpoints "
                        f"{summary.get('n_checkpoints')}; 3 were due")
    else:
        for ranks in [*rank_counts, 1]:
            compare(f"{ranks} rank(s) restarted from {checkpoints[0].name} of {writer} ranks", ranks,
                    *run(ranks, label=f"restarted_{ranks}", extra=("--restart", str(checkpoints[0]))))
        first_step = int(checkpoints[0].stem.split("_")[1])
        after = 0
        if (base_dir / "conversions.csv").exists():
            with open(base_dir / "conversions.csv") as f:
                after = sum(1 for row in csv.DictReader(f) if int(row["step"]) > first_step)
        notes.append(f"checkpoints of {writer} ranks at steps {[int(c.stem.split('_')[1]) for c in checkpoints]}, "
                     f"the first restarted on {', '.join(map(str, [*rank_counts, 1]))} rank(s) "
                     f"({after} conversions after it)")

s = base_summary
print(f"ranks {name}: to t = {end_time} s, {s['steps']} steps, {s.get('n_conversions', 0)} conversions, "
      f"{s['n_contacts']} contacts at the end; {len(base_files)} files compared on 1 and {', '.join(map(str, rank_counts))} ranks")
for n in notes:
    print(f"ranks {name}: {n}")
if failures:
    sys.exit(f"ranks {name}: FAILED: " + "; ".join(failures[:10]))
print(f"ranks {name}: OK")
