#!/usr/bin/env python3
"""Charts of the cantilever example: tip deflection against beam theory, and the energy ledger.

Usage: /usr/bin/python3 plot.py OUT_DIR   (OUT_DIR holds history.csv; writes tip_deflection.png)
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

out = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).parent / "out")
rows = list(csv.DictReader(open(out / "history.csv")))
t = [float(r["time"]) for r in rows]
tip = [-1e3 * float(r["tip_deflection"]) for r in rows]

# Timoshenko beam: P L^3 / (3 E I) + P L / (k G A), plane stress, unit thickness
P, L, H, E, nu = 1e4, 1.0, 0.1, 10e9, 0.3
I, G = H**3 / 12, E / (2 * (1 + nu))
beam = 1e3 * (P * L**3 / (3 * E * I) + P * L / (5 / 6 * G * H))

fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
a.plot(t, tip, label="femdem (Quad4, 100 x 10)")
a.axhline(beam, color="k", ls="--", label=f"Timoshenko beam {beam:.3f} mm")
a.set_xlabel("time (s)")
a.set_ylabel("tip deflection (mm)")
a.set_title(f"final {tip[-1]:.3f} mm ({100 * (tip[-1] - beam) / beam:+.1f} % against beam theory)")
a.legend(loc="lower right")
a.grid(alpha=0.3)
for key, label in [("external_work", "work in"), ("strain", "strain"), ("damping", "damping"), ("kinetic", "kinetic")]:
    b.plot(t, [float(r[key]) for r in rows], label=label)
b.set_xlabel("time (s)")
b.set_ylabel("energy (J)")
b.set_title(f"energy ledger, balance error {float(rows[-1]['balance_error']):.1e}")
b.legend()
b.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(out / "tip_deflection.png", dpi=120)
print(f"wrote {out / 'tip_deflection.png'}: tip {tip[-1]:.4f} mm, beam theory {beam:.4f} mm")
