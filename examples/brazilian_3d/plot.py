#!/usr/bin/env python3
"""Charts of the 3D Brazilian test, drawn from a run's outputs.

Usage: /usr/bin/python3 plot.py OUT_DIR
Writes OUT_DIR/load.png (the jaw load against the jaw's displacement, with the load at which
Hondros' stress at the centre reaches T0) and OUT_DIR/crack.png (the converted tetrahedra seen
along the disc's axis and from above, coloured by when they converted, and the mid-thickness
section |z − t/2| < 2 mm of the last state: e^pt, black past the limit, spheres white).
Prints the peak load, the tensile strength it gives (σ_t = 2P/(πDt), and with the arc
correction), and where the conversions lie: the share within 5 mm of the loaded diameter.
"""
import csv
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # examples/outputs.py
from outputs import tetra_section  # noqa: E402

D, T, ALPHA, T0 = 0.05, 0.025, math.radians(10), 1e6
ARC = (math.sin(2 * ALPHA) - ALPHA) / math.sin(ALPHA)  # Hondros: σ_centre = ARC × 2P/(πDt)
P_SPLIT = T0 * math.pi * D * T / (2 * ARC)


def analyse(out):
    rows = list(csv.DictReader(open(out / "history.csv")))
    u = np.array([-float(r["top_uy"]) for r in rows])
    load = np.array([-float(r["top_force_y"]) for r in rows])  # the jaw pushes down: reaction < 0
    i = int(np.argmax(load))
    events = []
    path = out / "conversions.csv"
    if path.exists():
        events = [[float(r["x"]), float(r["y"]), float(r["z"]), float(r["time"])] for r in csv.DictReader(open(path))]
    return u, load, i, np.array(events).reshape(-1, 4)


def main(out):
    u, load, i, ev = analyse(out)
    peak = load[i]
    sigma = 2 * peak / (math.pi * D * T)
    near = float((np.abs(ev[:, 0]) < 0.005).mean()) if len(ev) else 0.0
    print(f"{out.name}: peak load {peak:.1f} N at {u[i] * 1e6:.2f} µm (Hondros with the arc: {P_SPLIT:.1f} N, "
          f"{100 * (peak / P_SPLIT - 1):+.1f} %); 2P/(πDt) = {sigma / 1e6:.3f} MPa, × {ARC:.4f} (arc) = "
          f"{ARC * sigma / 1e6:.3f} MPa against T0 = {T0 / 1e6:.3f}; {len(ev)} conversions, {100 * near:.0f} % within "
          f"5 mm of the loaded diameter")
    fig, ax = plt.subplots(figsize=(6.2, 4))
    ax.plot(u * 1e6, load / 1e3, label=f"femdem: peak {peak / 1e3:.3f} kN")
    ax.axhline(P_SPLIT / 1e3, color="grey", ls="--", lw=1, label=f"σ_centre = T0 (Hondros, 2α = 20°): {P_SPLIT / 1e3:.3f} kN")
    ax.set_xlabel("jaw displacement (µm)")
    ax.set_ylabel("load (kN)")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Brazilian disc D 50 mm × t 25 mm, Tet4")
    fig.tight_layout()
    fig.savefig(out / "load.png", dpi=120)
    plt.close(fig)

    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4))
    theta = np.linspace(0, 2 * math.pi, 200)
    for ax, (a, b, title) in zip(axes[:2], [(0, 1, "conversions along the axis (x–y)"), (0, 2, "from above (x–z)")]):
        if len(ev):
            s = ax.scatter(ev[:, a] * 1e3, ev[:, b] * 1e3, c=ev[:, 3] * 1e3, s=5, cmap="plasma")
        if b == 1:
            ax.plot(25 * np.cos(theta), 25 * np.sin(theta), "k-", lw=0.6)
        else:
            ax.plot([-25, 25, 25, -25, -25], [0, 0, 25, 25, 0], "k-", lw=0.6)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel(("y" if b == 1 else "z") + " (mm)")
        ax.set_title(title)
    if len(ev):
        fig.colorbar(s, ax=axes[1], shrink=0.8, label="conversion time (ms)")
    tetra_section(axes[2], out, "plastic_tensile_strain", 2, T / 2, 0.002, (0, 1), 5e-4, "e^pt (black: past the limit)")
    axes[2].set_title("section at mid-thickness")
    axes[2].plot(25 * np.cos(theta), 25 * np.sin(theta), "k-", lw=0.6)
    axes[2].set_aspect("equal")
    axes[2].set_xlabel("x (mm)")
    fig.tight_layout()
    fig.savefig(out / "crack.png", dpi=110)
    plt.close(fig)
    print(f"wrote {out / 'load.png'} and {out / 'crack.png'}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(Path(sys.argv[1]))
