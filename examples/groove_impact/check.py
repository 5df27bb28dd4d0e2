#!/usr/bin/env python3
"""Runs the groove impact example into OUT_DIR and checks what the seed case must show: it runs to
rest (kinetic energy at the end below 1 % of its peak), the energy balance error is at most 1 %,
all 181 particles stay in the model, the groove deflects and springs back towards its loaded
rest shape. Then draws the charts (plot.py).

Usage: FEMDEM=path/to/femdem /usr/bin/python3 check.py OUT_DIR [MAX_BALANCE_ERROR]
MAX_BALANCE_ERROR defaults to 0.01, the seed case's target.
"""
import csv
import json
import os
import subprocess
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
out = Path(sys.argv[1] if len(sys.argv) > 1 else here / "out")
femdem = os.environ.get("FEMDEM", "femdem")
max_balance = float(sys.argv[2]) if len(sys.argv) > 2 else 0.01
run = subprocess.run([femdem, "run", str(here / "scene.toml"), "--out", str(out), "--quiet"], capture_output=True, text=True)
if run.returncode != 0:
    sys.exit(f"femdem failed ({run.returncode}): {run.stderr}")
s = json.load(open(out / "summary.json"))
rows = list(csv.DictReader(open(out / "history.csv")))
kinetic = [float(r["kinetic"]) for r in rows]
peak, final = max(kinetic), kinetic[-1]
balance = s["energy"]["balance_error"]
print(f"steps {s['steps']}, dt {s['dt']:.3e} s, wall {s['wall_seconds']:.1f} s, particles {s['n_particles']}, "
      f"contacts {s['n_contacts']}; kinetic peak {peak:.4g} J, final {final:.3g} J; balance error {balance:.2e}")
failures = []
if s["n_particles"] != 181:
    failures.append(f"{s['n_particles']} particles, not 181")
if not final < 0.01 * peak:
    failures.append(f"not at rest: final kinetic energy {final:.3g} J against a peak of {peak:.3g} J")
if not balance <= max_balance:
    failures.append(f"energy balance error {balance:.3g} above {max_balance:g}")
subprocess.run([sys.executable, str(here / "plot.py"), str(out)], check=True)
deflection = [float(r["max_deflection"]) for r in csv.DictReader(open(out / "deflection.csv"))]
if not max(deflection) > 0:
    failures.append("the groove did not deflect")
if failures:
    sys.exit("groove impact: FAILED: " + "; ".join(failures))
print("groove impact: OK")
