#!/usr/bin/env python3
"""Runs a scene, cut short, through the femdem command on several thread counts and checks that
every output is the same bits: each file the run writes (history.csv, conversions.csv, the VTU
pieces and their .pvd, the mesh) byte for byte, and summary.json but for what measures the run
itself (wall time, speed, profile, threads and the warning that more threads than cores share them).

Usage: FEMDEM=path/to/femdem /usr/bin/python3 cli_determinism.py SCENE.toml END_TIME OUT_DIR [THREADS...]
THREADS defaults to 1 2 3 7. The scene's directory is copied (its mesh and particle files with it)
and its [time] end_time set to END_TIME. Prints "determinism NAME: OK" when all runs agree.
"""
import filecmp
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from cut_scene import cut_scene

if len(sys.argv) < 4:
    sys.exit(__doc__)
scene, end_time, out = Path(sys.argv[1]).resolve(), sys.argv[2], Path(sys.argv[3])
threads = [int(t) for t in sys.argv[4:]] or [1, 2, 3, 7]
femdem = os.environ.get("FEMDEM", "femdem")
name = scene.parent.name + "/" + scene.name
# what describes the run, not the results
RUN_KEYS = {"wall_seconds", "element_steps_per_second", "particle_steps_per_second", "profile", "threads", "warnings", "thread_pool",
            "peak_memory_bytes"}

shutil.rmtree(out, ignore_errors=True)
try:
    cut = cut_scene(scene, end_time, out / "scene")
except ValueError as e:
    sys.exit(f"determinism {name}: FAILED: {e}")

runs = {}
for t in threads:
    run_dir = out / f"threads_{t}"
    r = subprocess.run([femdem, "run", str(cut), "--out", str(run_dir), "--quiet", "--threads", str(t)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"determinism {name}: FAILED: femdem on {t} threads exited {r.returncode}: {r.stderr.strip()}")
    files = sorted(p.relative_to(run_dir) for p in run_dir.rglob("*") if p.is_file() and p.suffix != ".log")
    summary = json.loads((run_dir / "summary.json").read_text())
    runs[t] = (run_dir, files, {k: v for k, v in summary.items() if k not in RUN_KEYS})

first = threads[0]
base_dir, base_files, base_summary = runs[first]
failures = []
for t in threads[1:]:
    run_dir, files, summary = runs[t]
    if files != base_files:
        failures.append(f"{t} threads wrote other files: {sorted(set(map(str, files)) ^ set(map(str, base_files)))}")
        continue
    for f in files:
        if f.name != "summary.json" and not filecmp.cmp(base_dir / f, run_dir / f, shallow=False):
            failures.append(f"{f} differs between {first} and {t} threads")
    for k in base_summary:
        if summary.get(k) != base_summary[k]:
            failures.append(f"summary.json '{k}' differs between {first} and {t} threads: {base_summary[k]} vs {summary.get(k)}")
s = base_summary
print(f"determinism {name}: to t = {end_time} s, {s['steps']} steps, {s.get('n_conversions', 0)} conversions, "
      f"{s['n_contacts']} contacts at the end; {len(base_files)} files compared on {', '.join(map(str, threads))} threads")
if failures:
    sys.exit(f"determinism {name}: FAILED: " + "; ".join(failures[:10]))
print(f"determinism {name}: OK")
