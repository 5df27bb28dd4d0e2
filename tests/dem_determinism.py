#!/usr/bin/env python3
"""Beds of 1e5 spheres (benchmarks/peers/make_scene.py: the settled bed of 183,000 contacts, and
spheres poured into the box, whose lists are rebuilt) stepped by femdem_dem_box on 1, 2, 3 and 7
threads: the particles' state at the end (positions, velocities, spins, forces, moments) must be
the same bits, compared through femdem_dem_box --checksum.

Usage: /usr/bin/python3 dem_determinism.py FEMDEM_DEM_BOX OUT_DIR
Prints "dem determinism: OK" when every thread count agrees.
"""
import re
import subprocess
import sys
from pathlib import Path

if len(sys.argv) != 3:
    sys.exit(__doc__)
dem_box, out = sys.argv[1], Path(sys.argv[2])
make_scene = Path(__file__).resolve().parent.parent / "benchmarks" / "peers" / "make_scene.py"
failures = []
for kind, steps in (("settled", 200), ("poured", 300)):
    scene = out / kind
    subprocess.run([sys.executable, str(make_scene), kind, "100000", str(scene), str(steps)], check=True, capture_output=True)
    args = (scene / "femdem.args").read_text().split()
    sums = {}
    for threads in (1, 2, 3, 7):
        r = subprocess.run([dem_box, *args, "--threads", str(threads), "--checksum"], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"dem determinism: FAILED: {kind} on {threads} threads: {r.stderr.strip()}")
        line = r.stdout.splitlines()[0]
        sums[threads] = re.search(r"state checksum: ([0-9a-f]+)", r.stdout).group(1)
        contacts = re.search(r"(\d+) contacts, (\d+) list builds", line).groups()
    print(f"dem determinism: {kind} bed of 1e5 spheres, {steps} steps, {contacts[0]} contacts, {contacts[1]} list builds; "
          f"checksums on 1, 2, 3, 7 threads: {', '.join(sums[t] for t in (1, 2, 3, 7))}")
    if len(set(sums.values())) != 1:
        failures.append(f"the {kind} bed's state differs between thread counts")
if failures:
    sys.exit("dem determinism: FAILED: " + "; ".join(failures))
print("dem determinism: OK")
