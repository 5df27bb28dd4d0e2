#!/usr/bin/env python3
"""Charts of the 3D uniaxial compression example, drawn from runs' outputs.

Usage: /usr/bin/python3 plot.py OUT_DIR [OUT_DIR ...]
Writes FIRST_OUT_DIR/stress_strain.png (every run given on one chart, against the analytic UCS
and the slope E) and, for each run, OUT_DIR/failure_surface.png: the centroids of the converted
tetrahedra seen from the front (x–z) and the side (y–z), coloured by when they converted, in 3D,
and a section through the axis (the slab |y| < 3 mm): the tetrahedra coloured by e^ps at the end,
those past their limit in black, the spheres of converted ones in white. Prints per run the peak,
the slope, the conversions and the plane fitted to them (its dip from the horizontal and the
share of conversions within 10 mm of it).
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

R, H = 0.025, 0.1
E, C0, PHI = 30e9, 3e6, math.radians(40)
UCS = 2 * C0 * math.cos(PHI) / (1 - math.sin(PHI))  # 12.867 MPa


def curve(out):
    rows = list(csv.DictReader(open(out / "history.csv")))
    strain = np.array([(float(r["bottom_uz"]) - float(r["top_uz"])) / H for r in rows])
    stress = np.array([-float(r["top_force_z"]) / (math.pi * R * R) for r in rows])  # compression > 0
    return strain, stress


def peak_and_slope(strain, stress):
    i = int(np.argmax(stress))
    pre = (strain > 0.1 * strain[i]) & (strain < 0.5 * strain[i]) & (np.arange(len(strain)) < i)
    return stress[i], strain[i], np.polyfit(strain[pre], stress[pre], 1)[0]


def conversions(out):
    """[(x, y, z, time)] of the converted tetrahedra (empty without conversions)."""
    path = out / "conversions.csv"
    if not path.exists():
        return np.zeros((0, 4))
    rows = list(csv.DictReader(open(path)))
    return np.array([[float(r["x"]), float(r["y"]), float(r["z"]), float(r["time"])] for r in rows]).reshape(-1, 4)


def fitted_plane(p):
    """The plane through the conversions (refitted to the 70 % nearest it, a few rounds): its dip
    from the horizontal in degrees and the share of all conversions within 10 mm of it."""
    inner = np.ones(len(p), bool)
    for _ in range(5):
        centre = p[inner].mean(0)
        normal = np.linalg.svd(p[inner] - centre)[2][2]
        distance = np.abs((p - centre) @ normal)
        inner = distance <= np.quantile(distance, 0.7)
    dip = math.degrees(math.acos(min(1.0, abs(normal[2]))))
    return dip, float((distance <= 0.01).mean())


def failure_surface(out, label):
    p = conversions(out)
    fig = plt.figure(figsize=(13, 4.6))
    views = [(0, "x (mm)"), (1, "y (mm)")]
    for k, (axis, name) in enumerate(views):
        ax = fig.add_subplot(1, 4, k + 1)
        if len(p):
            ax.scatter(p[:, axis] * 1e3, p[:, 2] * 1e3, c=p[:, 3] * 1e3, s=4, cmap="plasma")
        ax.set_xlim(-R * 1e3, R * 1e3)
        ax.set_ylim(0, H * 1e3)
        ax.set_aspect("equal")
        ax.set_xlabel(name)
        ax.set_ylabel("z (mm)")
        ax.set_title(f"conversions, {'front' if axis == 0 else 'side'}")
    ax = fig.add_subplot(1, 4, 3, projection="3d")
    if len(p):
        s = ax.scatter(p[:, 0] * 1e3, p[:, 1] * 1e3, p[:, 2] * 1e3, c=p[:, 3] * 1e3, s=3, cmap="plasma")
        fig.colorbar(s, ax=ax, shrink=0.6, label="conversion time (ms)")
    ax.set_box_aspect((1, 1, 2))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z (mm)")
    ax.set_title(f"{len(p)} tetrahedra converted")
    ax = fig.add_subplot(1, 4, 4)
    tetra_section(ax, out, "plastic_shear_strain", 1, 0.0, 0.003, (0, 2), 0.004, "e^ps (black: past the limit)")
    ax.set_title("section |y| < 3 mm")
    ax.set_xlim(-R * 1e3, R * 1e3)
    ax.set_ylim(0, H * 1e3)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    fig.suptitle(f"3D uniaxial compression: {label}")
    fig.tight_layout()
    fig.savefig(out / "failure_surface.png", dpi=110)
    plt.close(fig)


def main(outs):
    fig, ax = plt.subplots(figsize=(6.4, 4))
    for out in outs:
        strain, stress = curve(out)
        peak, at, slope = peak_and_slope(strain, stress)
        label = out.name
        ax.plot(strain * 1e3, stress / 1e6, label=f"{label}: peak {peak / 1e6:.2f} MPa")
        p = conversions(out)
        plane = fitted_plane(p[:, :3]) if len(p) >= 10 else None
        print(f"{label}: peak {peak / 1e6:.3f} MPa ({100 * (peak / UCS - 1):+.1f} % against the uniform rock's UCS "
              f"{UCS / 1e6:.3f}) at axial strain {at * 1e3:.3f}e-3; pre-peak slope {slope / 1e9:.2f} GPa "
              f"({100 * (slope / E - 1):+.1f} % against E); {len(p)} conversions"
              + (f"; fitted plane dip {plane[0]:.0f} deg, {100 * plane[1]:.0f} % of the conversions within 10 mm of it"
                 if plane else ""))
        failure_surface(out, label)
    e = np.linspace(0, UCS / E, 2)
    ax.plot(e * 1e3, E * e / 1e6, "k:", lw=1, label="slope E = 30 GPa")
    ax.axhline(UCS / 1e6, color="grey", ls="--", lw=1, label=f"UCS of the uniform rock {UCS / 1e6:.2f} MPa")
    ax.set_xlabel("axial strain (1e-3)")
    ax.set_ylabel("platen stress (MPa)")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("ISRM cylinder 50 × 100 mm, Tet4, Weibull m = 4")
    fig.tight_layout()
    fig.savefig(outs[0] / "stress_strain.png", dpi=120)
    plt.close(fig)
    print(f"wrote {outs[0] / 'stress_strain.png'} and failure_surface.png in each run's directory")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main([Path(a) for a in sys.argv[1:]])
