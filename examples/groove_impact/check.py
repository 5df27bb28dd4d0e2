#!/usr/bin/env python3
"""Runs the groove impact example into OUT_DIR and checks what the seed case must show: it runs to
rest (kinetic energy at the end below 1 % of its peak), the energy balance error is at most 1 %,
all 181 particles stay in the model, and the groove deflects. Then the deformation at rest,
against numbers: the groove is weightless (the seed: "no gravity load on groove"), so its
supports carry the particles' weight alone (within 3 %); the mean floor deflection at rest is that
of the same groove under the particles' weight spread evenly on the floor (scene_static.toml,
within 3 %), which on this mesh of 470 Tri3 is 0.86 of the deflection extrapolated to zero element
size (REFERENCE_FLOOR_DEFLECTION, static_reference.py: linear triangles are too stiff in bending).
Then draws the charts (plot.py).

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
# the deformation at rest
REFERENCE_FLOOR_DEFLECTION = 4.40e-3  # m, static_reference.py (470, 1857, 6991 Tri3, Richardson)
weight = s["particle_mass"] * 9.81
reaction = s["probes"]["top_reaction_y"]
rest = -s["probes"]["floor_deflection"]
static_run = subprocess.run([femdem, "run", str(here / "scene_static.toml"), "--out", str(out / "static"), "--quiet"],
                            capture_output=True, text=True)
if static_run.returncode != 0:
    sys.exit(f"femdem failed on scene_static.toml ({static_run.returncode}): {static_run.stderr}")
static = -json.load(open(out / "static" / "summary.json"))["probes"]["floor_deflection"]
print(f"at rest the supports carry {reaction:.3f} N, the particles weigh {weight:.3f} N ({100 * (reaction / weight - 1):+.2f} %); "
      f"mean floor deflection {1e3 * rest:.3f} mm, under the weight spread on the floor {1e3 * static:.3f} mm "
      f"({100 * (rest / static - 1):+.2f} %), {static / REFERENCE_FLOOR_DEFLECTION:.3f} of the converged "
      f"{1e3 * REFERENCE_FLOOR_DEFLECTION:.2f} mm")
if not abs(reaction - weight) <= 0.03 * weight:
    failures.append(f"the supports carry {reaction:.4g} N, not the particles' weight {weight:.4g} N (the groove must be weightless)")
if not abs(rest - static) <= 0.03 * static:
    failures.append(f"the floor deflects {1e3 * rest:.4g} mm at rest, not the {1e3 * static:.4g} mm of the weight spread on it")
if not abs(static / REFERENCE_FLOOR_DEFLECTION - 0.86) <= 0.02:
    failures.append(f"the static floor deflection {1e3 * static:.4g} mm is not 0.86 of the converged "
                    f"{1e3 * REFERENCE_FLOOR_DEFLECTION:.3g} mm")
subprocess.run([sys.executable, str(here / "plot.py"), str(out)], check=True)
deflection = [float(r["max_deflection"]) for r in csv.DictReader(open(out / "deflection.csv"))]
if not max(deflection) > 0:
    failures.append("the groove did not deflect")
if failures:
    sys.exit("groove impact: FAILED: " + "; ".join(failures))
print("groove impact: OK")
