#!/usr/bin/env python3
"""Charts of the groove impact example, drawn from a run's outputs.

Usage: /usr/bin/python3 plot.py OUT_DIR
Writes OUT_DIR/deflection.csv and OUT_DIR/deflection.png (the groove's largest downward
displacement over time, from the VTU series), OUT_DIR/frames/frame_NNN.png (the particles and the
deformed groove, displacements magnified, like the seed's Fig. 3) and OUT_DIR/energy.png (the
energy ledger and its balance error).
"""
import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import meshio
import numpy as np
from matplotlib.collections import EllipseCollection, PolyCollection

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # examples/outputs.py
from outputs import frames, line_chart  # noqa: E402

MAGNIFY = 2.0


def main(out):
    out = Path(out)
    blocks = frames(out, "blocks")
    particles = dict(frames(out, "particles"))
    times, deflection = [], []
    (out / "frames").mkdir(exist_ok=True)
    for k, (t, f) in enumerate(blocks):
        m = meshio.read(f)
        uy = m.point_data["displacement"][:, 1]
        times.append(t)
        deflection.append(-uy.min())
        if k % 5 == 0 or k == len(blocks) - 1:
            x = m.points[:, :2] + MAGNIFY * m.point_data["displacement"][:, :2]
            tri = m.cells_dict["triangle"]
            fig, ax = plt.subplots(figsize=(7, 4.2))
            ax.add_collection(PolyCollection(x[tri], facecolor="#c9d6e3", edgecolor="#557", linewidth=0.3))
            if t in particles:
                p = meshio.read(particles[t])
                d = 2 * p.point_data["radius"]
                ax.add_collection(EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=p.points[:, :2],
                                                    transOffset=ax.transData, facecolor="#d9822b", edgecolor="k",
                                                    linewidth=0.3))
            ax.set_xlim(-0.05, 1.05)
            ax.set_ylim(-0.15, 0.6)
            ax.set_aspect("equal")
            ax.set_title(f"t = {t:.3f} s (groove displacement × {MAGNIFY:g})")
            fig.savefig(out / "frames" / f"frame_{k:03d}.png", dpi=110)
            plt.close(fig)
    with open(out / "deflection.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time", "max_deflection"])
        w.writerows(zip(times, deflection))
    line_chart(out / "deflection.png", times, 1e3 * np.array(deflection), "time (s)",
               "largest downward displacement (mm)", "groove deflection under the particles")

    rows = list(csv.DictReader(open(out / "history.csv")))
    t = np.array([float(r["time"]) for r in rows])
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for key in ["external_work", "kinetic", "strain", "contact", "friction", "damping"]:
        ax.plot(t, [float(r[key]) for r in rows], label=key)
    s = json.load(open(out / "summary.json"))
    ax.set_title(f"energy ledger (balance error {s['energy']['balance_error']:.1e})")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("J")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "energy.png", dpi=120)
    plt.close(fig)
    print(f"max deflection {1e3 * max(deflection):.3f} mm at t = {times[int(np.argmax(deflection))]:.3f} s; "
          f"final {1e3 * deflection[-1]:.3f} mm; balance error {s['energy']['balance_error']:.2e}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out")
