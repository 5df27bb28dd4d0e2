#!/usr/bin/env python3
"""Charts of the tensile & shear example, drawn from a run's outputs.

Usage: /usr/bin/python3 plot.py OUT_DIR
Writes OUT_DIR/shear_curve.png (the shear force of the upper frame, on the left-upper and the top
edge, against its displacement),
OUT_DIR/stages.png (the displacement magnitude at three stages, the seed's Fig. 5 b-d: the first
particles at the crack tips, the band half-way, the band through and the halves sliding; the
particles of failed elements drawn as disks) and OUT_DIR/stage_N.png for each stage.
"""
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
from outputs import frames, history, line_chart, vtu_point_count  # noqa: E402

L = 0.2


def stages(out):
    """Three VTU frames: the first with particles, the one where the count is half the final, the last."""
    blocks = frames(out, "blocks")
    particles = dict(frames(out, "particles"))
    counts = [vtu_point_count(particles[t]) if t in particles else 0 for t, _ in blocks]
    final = counts[-1]
    first = next((k for k, n in enumerate(counts) if n > 0), len(counts) - 1)
    half = next((k for k, n in enumerate(counts) if n >= final / 2), len(counts) - 1)
    if half <= first:
        half = min(first + 1, len(counts) - 1)
    return [(blocks[k][0], blocks[k][1], particles.get(blocks[k][0]), counts[k]) for k in (first, half, len(counts) - 1)]


def draw(ax, block_file, particle_file, vmax):
    m = meshio.read(block_file)
    u = m.point_data["displacement"][:, :2]
    mag = np.linalg.norm(u, axis=1)
    tri = m.cells_dict["triangle"]
    xy = m.points[:, :2]
    coll = PolyCollection(xy[tri], array=mag[tri].mean(axis=1), cmap="jet", edgecolors="none", clim=(0, vmax))
    ax.add_collection(coll)
    if particle_file is not None and vtu_point_count(particle_file) > 0:
        p = meshio.read(particle_file)
        r = np.ravel(p.point_data["radius"])
        ax.add_collection(EllipseCollection(2 * r, 2 * r, np.zeros_like(r), units="xy", offsets=p.points[:, :2],
                                            transOffset=ax.transData, facecolors="white", edgecolors="black",
                                            linewidths=0.2))
    ax.set_xlim(-0.005, L + 0.005)
    ax.set_ylim(-0.005, L + 0.005)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return coll


def main(out):
    out = Path(out)
    rows = history(out)
    d = np.array([r["shear_displacement"] for r in rows]) * 1e3
    f = np.array([r["frame_force_side"] + r["frame_force_top"] for r in rows]) / 1e3
    line_chart(out / "shear_curve.png", d, f, "shear displacement of the upper frame (mm)",
               "shear force (kN per m)", "rock tensile & shear test", size=(5, 3.6), dpi=150)

    picked = stages(out)
    vmax = max(np.linalg.norm(meshio.read(b).point_data["displacement"][:, :2], axis=1).max() for _, b, _, _ in picked)
    fig, axes = plt.subplots(1, 3, figsize=(11, 4))
    for k, (ax, (t, b, p, n)) in enumerate(zip(axes, picked)):
        coll = draw(ax, b, p, vmax)
        ax.set_title(f"({'bcd'[k]}) t = {t * 1e3:.1f} ms, {n} particles", fontsize=9)
        single, sax = plt.subplots(figsize=(4.4, 4.4))
        c = draw(sax, b, p, vmax)
        single.colorbar(c, ax=sax, label="|u| (m)")
        sax.set_title(f"t = {t * 1e3:.1f} ms, {n} particles", fontsize=9)
        single.tight_layout()
        single.savefig(out / f"stage_{k + 1}.png", dpi=150)
        plt.close(single)
    fig.colorbar(coll, ax=axes, label="displacement magnitude (m)", shrink=0.8)
    fig.savefig(out / "stages.png", dpi=150)
    plt.close(fig)
    print(f"wrote {out / 'shear_curve.png'}, {out / 'stages.png'}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
