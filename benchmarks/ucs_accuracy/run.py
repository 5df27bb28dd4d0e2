#!/usr/bin/env python3
"""Speed against accuracy of the seed's uniaxial compression: mesh sizes x loading rates.

Usage: /usr/bin/python3 benchmarks/ucs_accuracy/run.py [--femdem build/bin/femdem] [--out DIR] [--quick] [--replot]
           [--dimension 3]

Each run is the example's scene (examples/uniaxial_compression) with the element size h of its
.geo and the platen speed changed, run to twice the peak strain on one thread. It writes DIR/results.csv,
DIR/ucs_accuracy.md (the table) and DIR/ucs_accuracy.png: x = wall-clock seconds, y = error of the
peak stress against the analytic UCS (and of the pre-peak modulus against E/(1-nu^2)), one point per
run, labelled by element count, the Pareto front of the peak error drawn through. The table adds
the strain at which the post-peak stress has fallen to half the peak: the peak is a property of the
material point, the post-peak branch depends on the band width, i.e. on the mesh (no crack band).
--replot redraws from the run directories of an earlier call without running anything.

--dimension 3: the 3D example (examples/uniaxial_compression_3d: the ISRM cylinder, Tet4,
frictionless platens) with the rock made uniform (its Weibull lines removed, so that the analytic
UCS is the reference and the modulus is E itself), over four element sizes and the same three
platen speeds, run to 1.4 times the peak strain (the peak and the first softening: the 3D post-peak
steps are set by the spheres' contacts and cost most of a longer run). Writes DIR/ucs_accuracy_3d.*.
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
EXAMPLE_3D = ROOT / "examples" / "uniaxial_compression_3d"
DIMENSION = 3 if "--dimension" in sys.argv and sys.argv[sys.argv.index("--dimension") + 1] == "3" else 2
# the example's own reading of a run (the 3D one returns the peak's strain where the 2D one the
# strain at the end of the linear part; neither is used here)
sys.path.insert(0, str(EXAMPLE if DIMENSION == 2 else EXAMPLE_3D))
if DIMENSION == 2:
    from plot import MODULUS, UCS, curve, summary  # noqa: E402
else:
    from plot import E as MODULUS, UCS, curve, peak_and_slope as summary  # noqa: E402

SIZES = [0.01, 0.0065, 0.0045, 0.00249]  # m; 0.00249 is the seed's mesh (about 7,700 triangles)
SPEEDS = [5e-3, 2.5e-3, 1.25e-3]         # m/s of each platen; 2.5e-3 is the example's
BASE_SPEED, BASE_END, BASE_HISTORY = 2.5e-3, 0.0322, 5e-5
SIZES_3D = [0.01, 0.007, 0.005, 0.004]  # m; 0.005 is the 3D example's mesh (about 7,000 Tet4)
# 1.4 × the peak strain UCS/E = 4.29e-4 at the example's 2.5 mm/s per platen (strain rate 0.05 /s)
BASE_END_3D, BASE_HISTORY_3D = 0.012, 5e-5


def write_variant(run_dir, example, h, replacements):
    """Writes the example's .geo with element size h and its scene with the replacements."""
    run_dir.mkdir(parents=True, exist_ok=True)
    geo = (example / "sample.geo").read_text()
    geo, n = re.subn(r"^h = [0-9.e-]+;", f"h = {h};", geo, flags=re.M)
    assert n == 1, f"{example.name}/sample.geo no longer sets h on its own line"
    (run_dir / "sample.geo").write_text(geo)
    scene = (example / "scene.toml").read_text()
    for old, new in replacements:
        assert old in scene, f"{example.name}'s scene changed: '{old}' not found"
        scene = scene.replace(old, new)
    (run_dir / "scene.toml").write_text(scene)
    return run_dir / "scene.toml"


def variant(run_dir, h, speed):
    """The 2D example with element size h and platen speed."""
    scale = BASE_SPEED / speed  # the same strain at the end and between history rows
    return write_variant(run_dir, EXAMPLE, h, [
        ("y = -2.5e-3", f"y = -{speed:g}"),
        ("y = 2.5e-3", f"y = {speed:g}"),
        ("end_time = 0.0322", f"end_time = {BASE_END * scale:g}"),
        ("history_interval = 5e-5", f"history_interval = {BASE_HISTORY * scale:g}"),
        ("vtk_interval = 0.004", f"vtk_interval = {BASE_END * scale:g}"),
    ])


def variant_3d(run_dir, h, speed):
    """The 3D example with element size h, platen speed and a uniform rock."""
    scale = BASE_SPEED / speed
    return write_variant(run_dir, EXAMPLE_3D, h, [
        ("z = -2.5e-3", f"z = -{speed:g}"),
        ("z = 2.5e-3", f"z = {speed:g}"),
        ("strength_weibull_modulus = 4.0\n", ""),
        ("strength_seed = 1\n", ""),
        ("end_time = 0.016", f"end_time = {BASE_END_3D * scale:g}"),
        ("history_interval = 5e-5", f"history_interval = {BASE_HISTORY_3D * scale:g}"),
        ("vtk_interval = 0.004", f"vtk_interval = {BASE_END_3D * scale:g}"),
    ])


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
    ap.add_argument("--dimension", type=int, choices=[2, 3], default=2)
    args = ap.parse_args()
    out = Path(args.out)
    three = args.dimension == 3
    sizes = SIZES_3D if three else SIZES
    name = "ucs_accuracy_3d" if three else "ucs_accuracy"
    rows = []
    for h in sizes[:2] if args.quick else sizes:
        for speed in SPEEDS:
            run_dir = out / (f"3d_h{h:g}_v{speed:g}" if three else f"h{h:g}_v{speed:g}")
            if not args.replot:
                scene = (variant_3d if three else variant)(run_dir, h, speed)
                subprocess.run([args.femdem, "run", str(scene), "--out", str(run_dir / "out"), "--quiet", "--threads", "1"],
                               check=True)
            s = json.loads((run_dir / "out" / "summary.json").read_text())
            strain, stress = curve(run_dir / "out")
            peak, _, slope = summary(strain, stress)[:3]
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

    results = out / ("results_3d.csv" if three else "results.csv")
    with open(results, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    front = pareto(rows)
    with open(out / f"{name}.md", "w") as f:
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
    ax.set_title(f"uniaxial compression{' (3D, Tet4 cylinder)' if three else ''}: speed against accuracy\n"
                 "(labels: element count)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / f"{name}.png", dpi=130)
    print(f"wrote {results}, {out / (name + '.md')} and {out / (name + '.png')}")


if __name__ == "__main__":
    main()
