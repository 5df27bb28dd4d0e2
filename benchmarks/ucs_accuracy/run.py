#!/usr/bin/env python3
"""Speed against accuracy of the seed's uniaxial compression: mesh sizes x loading rates.

Usage: /usr/bin/python3 benchmarks/ucs_accuracy/run.py [--femdem build/bin/femdem] [--out DIR] [--quick] [--replot]

Each run is the example's scene (examples/uniaxial_compression) with the element size h of its
.geo and the platen speed changed, run to twice the peak strain on one thread. It writes DIR/results.csv,
DIR/ucs_accuracy.md (the table) and DIR/ucs_accuracy.png: x = wall-clock seconds, y = error of the
peak stress against the analytic UCS (and of the pre-peak modulus against E/(1-nu^2)), one point per
run, labelled by element count, the Pareto front of the peak error drawn through. The table adds
the strain at which the post-peak stress has fallen to half the peak: the peak is a property of the
material point, the post-peak branch depends on the band width, i.e. on the mesh (no crack band).
--replot redraws from the run directories of an earlier call without running anything.
"""
import argparse
import csv
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "uniaxial_compression"
sys.path.insert(0, str(EXAMPLE))
from plot import MODULUS, UCS, curve, summary  # noqa: E402  (the example's own reading of a run)

SIZES = [0.01, 0.0065, 0.0045, 0.00249]  # m; 0.00249 is the seed's mesh (about 7,700 triangles)
SPEEDS = [5e-3, 2.5e-3, 1.25e-3]         # m/s of each platen; 2.5e-3 is the example's
BASE_SPEED, BASE_END, BASE_HISTORY = 2.5e-3, 0.0322, 5e-5


def variant(run_dir, h, speed):
    """Writes the example's .geo and scene with element size h and platen speed."""
    run_dir.mkdir(parents=True, exist_ok=True)
    geo = (EXAMPLE / "sample.geo").read_text()
    geo, n = re.subn(r"^h = [0-9.e-]+;", f"h = {h};", geo, flags=re.M)
    assert n == 1, "sample.geo no longer sets h on its own line"
    (run_dir / "sample.geo").write_text(geo)
    scale = BASE_SPEED / speed  # the same strain at the end and between history rows
    scene = (EXAMPLE / "scene.toml").read_text()
    for old, new in [
        ("y = -2.5e-3", f"y = -{speed:g}"),
        ("y = 2.5e-3", f"y = {speed:g}"),
        ("end_time = 0.0322", f"end_time = {BASE_END * scale:g}"),
        ("history_interval = 5e-5", f"history_interval = {BASE_HISTORY * scale:g}"),
        ("vtk_interval = 0.004", f"vtk_interval = {BASE_END * scale:g}"),
    ]:
        assert old in scene, f"the example's scene changed: '{old}' not found"
        scene = scene.replace(old, new)
    (run_dir / "scene.toml").write_text(scene)
    return run_dir / "scene.toml"


def half_peak_text(strain):
    return "not reached" if math.isnan(strain) else f"{1e3 * strain:.3f}"


def pareto(points):
    """The runs that no other run beats in both wall time and peak error."""
    front, best = [], float("inf")
    for p in sorted(points, key=lambda p: p["wall"]):
        if p["peak_error"] < best:
            front.append(p)
            best = p["peak_error"]
    return front


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--femdem", default=str(ROOT / "build" / "bin" / "femdem"))
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "ucs_accuracy" / "out"))
    ap.add_argument("--quick", action="store_true", help="only the two coarsest meshes (a smoke run)")
    ap.add_argument("--replot", action="store_true", help="read the runs of an earlier call, run nothing")
    args = ap.parse_args()
    out = Path(args.out)
    rows = []
    for h in SIZES[:2] if args.quick else SIZES:
        for speed in SPEEDS:
            run_dir = out / f"h{h:g}_v{speed:g}"
            if not args.replot:
                scene = variant(run_dir, h, speed)
                subprocess.run([args.femdem, "run", str(scene), "--out", str(run_dir / "out"), "--quiet", "--threads", "1"],
                               check=True)
            s = json.loads((run_dir / "out" / "summary.json").read_text())
            strain, stress = curve(run_dir / "out")
            peak, _, slope = summary(strain, stress)
            i = int(stress.argmax())
            below = [k for k in range(i, len(stress)) if stress[k] < 0.5 * peak]
            half_strain = strain[below[0]] if below else float("nan")
            rows.append({"h": h, "speed": speed, "elements": s["n_elements"], "steps": s["steps"], "wall": s["wall_seconds"],
                         "peak": peak, "peak_error": 100 * abs(peak - UCS) / UCS, "modulus": slope,
                         "modulus_error": 100 * abs(slope - MODULUS) / MODULUS, "half_peak_strain": half_strain,
                         "ratio_q25": s.get("unbalanced_force_ratio_lower_quartile", float("nan"))})
            r = rows[-1]
            print(f"h {h:g} m, {r['elements']} elements, {speed * 1e3:g} mm/s: {r['wall']:.2f} s, peak {peak / 1e6:.3f} MPa "
                  f"({r['peak_error']:.2f} %), modulus {slope / 1e9:.3f} GPa ({r['modulus_error']:.2f} %)", flush=True)

    with open(out / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    front = pareto(rows)
    with open(out / "ucs_accuracy.md", "w") as f:
        f.write("| h (mm) | elements | platen speed (mm/s) | steps | wall (s) | peak (MPa) | peak error (%) | "
                "modulus (GPa) | modulus error (%) | post-peak strain at half the peak (1e-3) | unbalanced ratio, lower quartile | Pareto |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            f.write(f"| {r['h'] * 1e3:g} | {r['elements']} | {r['speed'] * 1e3:g} | {r['steps']} | {r['wall']:.2f} | "
                    f"{r['peak'] / 1e6:.3f} | {r['peak_error']:.2f} | {r['modulus'] / 1e9:.3f} | {r['modulus_error']:.2f} | "
                    f"{half_peak_text(r['half_peak_strain'])} | "
                    f"{r['ratio_q25']:.2g} | {'yes' if r in front else ''} |\n")

    fig, ax = plt.subplots(figsize=(7.2, 4.8))
    for speed, marker in zip(SPEEDS, "osD"):
        pts = [r for r in rows if r["speed"] == speed]
        ax.loglog([r["wall"] for r in pts], [max(r["peak_error"], 1e-3) for r in pts], marker, ls="none",
                  label=f"peak error, {speed * 1e3:g} mm/s")
        ax.loglog([r["wall"] for r in pts], [max(r["modulus_error"], 1e-3) for r in pts], marker, ls="none", mfc="none",
                  label=f"modulus error, {speed * 1e3:g} mm/s")
        for r in pts:
            ax.annotate(str(r["elements"]), (r["wall"], max(r["peak_error"], 1e-3)), textcoords="offset points",
                        xytext=(4, 4), fontsize=7)
    ax.loglog([r["wall"] for r in front], [max(r["peak_error"], 1e-3) for r in front], "k-", lw=0.8,
              label="Pareto front (peak error)")
    ax.set_xlabel("wall-clock time, one thread (s)")
    ax.set_ylabel("error against the analytic value (%)")
    ax.set_title("uniaxial compression: speed against accuracy (labels: element count)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "ucs_accuracy.png", dpi=130)
    print(f"wrote {out / 'results.csv'}, {out / 'ucs_accuracy.md'} and {out / 'ucs_accuracy.png'}")


if __name__ == "__main__":
    main()
