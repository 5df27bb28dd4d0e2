#!/usr/bin/env python3
"""The groove's deformation reference: scene_static.toml (the weightless groove under the
particles' weight spread evenly on its floor) on groove.geo's mesh and on two finer ones (the
element size halved, then quartered), relaxed to rest; prints the mean floor deflection of each
and its extrapolation to zero element size (Richardson with the observed order), the value
check.py holds as REFERENCE_FLOOR_DEFLECTION.

Usage: FEMDEM=path/to/femdem /usr/bin/python3 static_reference.py [WORK_DIR]
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

here = Path(__file__).resolve().parent
femdem = os.environ.get("FEMDEM", "femdem")


def floor_deflection(work, refinement):
    """(elements, mean floor deflection in m, support reaction in N) of the static scene with the
    groove's element size divided by `refinement`."""
    d = Path(work) / f"h{refinement}"
    d.mkdir(parents=True, exist_ok=True)
    geo = (here / "groove.geo").read_text()
    lc = float(re.search(r"lc = ([0-9.e-]+);", geo).group(1))
    (d / "groove.geo").write_text(geo.replace(f"lc = {lc:g};", f"lc = {lc / refinement:.6g};"))
    (d / "scene.toml").write_text((here / "scene_static.toml").read_text())
    run = subprocess.run([femdem, "run", str(d / "scene.toml"), "--out", str(d / "out"), "--quiet"],
                         capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"femdem failed ({run.returncode}): {run.stderr}")
    s = json.load(open(d / "out" / "summary.json"))
    return s["n_elements"], -s["probes"]["floor_deflection"], s["probes"]["top_reaction_y"]


def main():
    work = sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="groove-static-")
    runs = [floor_deflection(work, r) for r in (1, 2, 4)]
    for n, w, reaction in runs:
        print(f"{n:6d} Tri3: mean floor deflection {1e3 * w:.4f} mm, supports carry {reaction:.3f} N")
    (_, w1, _), (_, w2, _), (_, w4, _) = runs
    order = math.log((w2 - w1) / (w4 - w2)) / math.log(2)
    limit = w4 + (w4 - w2) / (2 ** order - 1)
    print(f"observed order {order:.2f}; extrapolated to zero element size: {1e3 * limit:.3f} mm")
    print(f"reference floor deflection: {1e3 * limit:.2f} mm")


if __name__ == "__main__":
    main()
