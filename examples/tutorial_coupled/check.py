#!/usr/bin/env python3
"""Runs the tutorial's scene into OUT_DIR and checks what main.cpp checks: the peak platen stress
within 10 % of the plane-strain UCS, elements converted, the energy balance error at most 1 %.

Usage: FEMDEM=path/to/femdem /usr/bin/python3 check.py OUT_DIR
"""
import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
out = Path(sys.argv[1] if len(sys.argv) > 1 else here / "out")
femdem = os.environ.get("FEMDEM", "femdem")
WIDTH, COHESION, PHI = 0.05, 3e6, math.radians(40)

r = subprocess.run([femdem, "run", str(here / "scene.toml"), "--out", str(out), "--quiet"], capture_output=True, text=True)
if r.returncode != 0:
    sys.exit(f"femdem failed ({r.returncode}): {r.stderr}")
summary = json.load(open(out / "summary.json"))
rows = list(csv.DictReader(open(out / "history.csv")))
peak = max(-float(row["top_force_y"]) / WIDTH for row in rows)
ucs = 2 * COHESION * math.cos(PHI) / (1 - math.sin(PHI))
error = (peak - ucs) / ucs
balance = summary["energy"]["balance_error"]
print(f"tutorial scene: peak {peak / 1e6:.3f} MPa (plane-strain UCS {ucs / 1e6:.3f} MPa, {100 * error:+.1f} %), "
      f"{summary['n_conversions']} conversions, energy balance error {balance:.1e}")
failures = []
if abs(error) > 0.1:
    failures.append("the peak lies more than 10 % from the UCS")
if summary["n_conversions"] == 0:
    failures.append("no element converted")
if balance > 0.01:
    failures.append("the energy balance error exceeds 1 %")
if failures:
    sys.exit("tutorial scene: FAILED: " + "; ".join(failures))
print("tutorial scene: OK")
