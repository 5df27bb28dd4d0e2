#!/usr/bin/env python3
"""Thread scaling of femdem on this machine, and a memory-bandwidth model of larger ones.

Usage: /usr/bin/python3 benchmarks/scaling/run.py [--femdem build/bin/femdem]
           [--dem-box build/benchmarks/femdem_dem_box] [--rounds 3] [--quick] [--out DIR] [--replot]

Cases, each on 1 and 2 threads, interleaved (1, 2, 1, 2, ...), the fastest of --rounds runs kept
(the machine is shared: the fastest run is the one least disturbed):
  - ucs: the seed's uniaxial compression (examples/uniaxial_compression/scene.toml) to the end
    (--quick: to 6 ms, the elastic part), with its conversions, particles and face contact;
  - tensile_shear: the tensile & shear example to 12 ms (its --determinism cut: ~290 conversions);
  - dem_settled, dem_random, dem_poured: beds of 1e5 spheres (benchmarks/peers/make_scene.py:
    the touching lattice, the random bed of compare_dem.sh — poured here too when the build tree
    has none yet — and spheres falling), 300 steps.
Writes DIR/scaling.csv (case, threads, seconds of each run, the fastest), DIR/scaling.md (the
table) and DIR/scaling.png: the speed-up measured on 1 and 2 threads, and the model's on 1 to
64 cores. --replot redraws from DIR/scaling.csv.

The model (docs/performance.md, "Every core"): a step of P threads takes
    t(P) = max(t1 (s + (1 - s) / P),  B / min(P b_core, b_node))
s, the part that does not shrink with the threads (serial code, loop start-ups), is fitted to
the measured 2-thread time; B is the bytes a step moves to and from memory, counted from the data
structures (BYTES below); b_core is the bandwidth one core draws (a triad timed here, numpy);
b_node the memory bandwidth of the node: an assumed STREAM figure for a 16-core node of four
DDR4-3200 channels (75 GB/s) and a 64-core one of eight (150 GB/s). A case whose data fit in
the caches (the seed's 2D meshes: a few MB) is bound by s alone.
"""
import argparse
import csv
import json
import re
import subprocess
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
PEERS = ROOT / "benchmarks" / "peers"
NODES = {16: 75e9, 64: 150e9}  # assumed STREAM bandwidth of the node, B/s

# bytes moved per step, from the data structures (3D DEM; 2D Tri3 with Mohr-Coulomb):
#  particle: the update reads x, v, f, ω, moment, r, m, I (144 B) and writes x, v, ω and clears f,
#  moment (120 B); the pass reads x, v, ω, r, m (80 B) and adds to f, moment (96 B); the list check
#  reads x and x at the build (48 B); the gather adds to f, moment (96 B)
#  candidate pair: the pair (8 B), its flag (1 B), its history read and written (2 × 96 B), its
#  output written (56 B); a pair across chunks is read again by the gather (61 B)
PARTICLE_BYTES, PAIR_BYTES, CROSS_PAIR_BYTES = 584, 257, 61
#  element: connectivity (12 B), stress and plastic state read and written (2 × 48 B), the
#  reference gradients (48 B), its nodal forces written and gathered (2 × 48 B), its nodes'
#  positions and velocities (3 × 32 B, shared by ~6 elements: 16 B from memory)
#  node: x, v, u, f_int read and written (4 × 2 × 16 B), f_ext, m, 1/m read (40 B)
ELEMENT_BYTES, NODE_BYTES = 268, 168


def run(cmd, cwd=None):
    t = time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if r.returncode != 0:
        sys.exit(f"scaling: {' '.join(map(str, cmd))} failed ({r.returncode}): {r.stderr.strip()[-400:]}")
    return wall, r.stdout


def scene_cut(example, end_time, out):
    """The example's scene file, with its mesh path made absolute and end_time set."""
    text = (example / "scene.toml").read_text()
    text = re.sub(r'(?m)^file = "([^"/]+)"', lambda m: f'file = "{example / m.group(1)}"', text)
    if end_time:
        text = re.sub(r"(?m)^end_time\s*=\s*[0-9.eE+-]+", f"end_time = {end_time}", text)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{example.name}.toml"
    path.write_text(text)
    return path


def cases(args, out):
    """name -> (function(threads) -> (wall seconds, bytes per step or None, steps))"""
    femdem, dem_box = args.femdem, args.dem_box
    result = {}
    for name, end in (("ucs", 0.006 if args.quick else None), ("tensile_shear", 0.012)):
        example = ROOT / "examples" / ("uniaxial_compression" if name == "ucs" else "tensile_shear")
        scene = scene_cut(example, end, out / name)

        def fem(threads, scene=scene, name=name):
            run_dir = out / name / f"run_{threads}"
            run([femdem, "run", str(scene), "--out", str(run_dir), "--quiet", "--threads", str(threads)])
            s = json.loads((run_dir / "summary.json").read_text())
            bytes_per_step = s["n_elements"] * ELEMENT_BYTES + s["n_nodes"] * NODE_BYTES
            return s["profile"]["steps_total"], bytes_per_step, s["steps"]

        result[name] = fem
    beds = Path(args.dem_box).resolve().parent.parent / "peer-beds"
    for kind in ("settled", "random", "poured"):
        scene = out / f"dem_{kind}"
        extra = []
        if kind == "random":
            bed = beds / "random-100000.csv"
            if not bed.exists():  # poured as compare_dem.sh pours it (once per build tree, ~3 minutes)
                print(f"pouring the random bed of 1e5 spheres into {bed}", flush=True)
                cloud = out / "cloud"
                subprocess.run([sys.executable, str(PEERS / "make_scene.py"), "cloud", "100000", str(cloud), "15000"],
                               check=True, capture_output=True)
                beds.mkdir(parents=True, exist_ok=True)
                run([dem_box, *(cloud / "femdem.args").read_text().split(), "--threads", "2", "--settle", str(bed) + ".part"])
                Path(str(bed) + ".part").rename(bed)
            extra = [str(bed)]
        subprocess.run([sys.executable, str(PEERS / "make_scene.py"), kind, "100000", str(scene), "300", *extra],
                       check=True, capture_output=True)

        def dem(threads, scene=scene):
            _, line = run([dem_box, *(scene / "femdem.args").read_text().split(), "--threads", str(threads)])
            m = re.search(r"(\d+) particles, (\d+) steps, ([0-9.]+) s, .* (\d+) candidate pairs \((\d+) across chunks\)", line)
            n, steps, wall, pairs, cross = int(m[1]), int(m[2]), float(m[3]), int(m[4]), int(m[5])
            return wall, n * PARTICLE_BYTES + pairs * PAIR_BYTES + cross * CROSS_PAIR_BYTES, steps

        result[f"dem_{kind}"] = dem
    return result


def triad_bandwidth():
    """One core's memory bandwidth: a = b + c over 3 × 128 MB, the fastest of five."""
    b, c = np.ones(1 << 24), np.full(1 << 24, 2.0)
    a = np.empty_like(b)
    best = min(_timed(lambda: np.add(b, c, out=a)) for _ in range(5))
    return 3 * a.nbytes / best


def _timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def model(t1, t2, bytes_per_step, steps, b_core, b_node, p):
    s = min(max(2 * t2 / t1 - 1, 0.0), 1.0)  # Amdahl's fit to the 2-thread time
    compute = t1 * (s + (1 - s) / p)
    memory = bytes_per_step * steps / min(p * b_core, b_node)
    return t1 / max(compute, memory), s


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--femdem", default=str(ROOT / "build" / "bin" / "femdem"))
    ap.add_argument("--dem-box", default=str(ROOT / "build" / "benchmarks" / "femdem_dem_box"))
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--replot", action="store_true")
    ap.add_argument("--out", default=str(ROOT / "build" / "scaling"))
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    table = out / "scaling.csv"
    if not args.replot:
        rows = []
        b_core = triad_bandwidth()
        for name, case in cases(args, out).items():
            times = {1: [], 2: []}
            for _ in range(args.rounds):
                for threads in (1, 2):
                    wall, bytes_per_step, steps = case(threads)
                    times[threads].append(wall)
            for threads in (1, 2):
                rows.append({"case": name, "threads": threads, "seconds": " ".join(f"{t:.3f}" for t in times[threads]),
                             "best": f"{min(times[threads]):.3f}", "bytes_per_step": bytes_per_step, "steps": steps,
                             "core_bandwidth": f"{b_core:.4g}"})
            print(f"{name}: 1 thread {min(times[1]):.3f} s, 2 threads {min(times[2]):.3f} s: "
                  f"{min(times[1]) / min(times[2]):.2f}x", flush=True)
        with open(table, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    rows = list(csv.DictReader(open(table)))
    by_case = {}
    for r in rows:
        by_case.setdefault(r["case"], {})[int(r["threads"])] = r
    lines = ["| case | steps | MB moved per step (model) | 1 thread, s | 2 threads, s | speed-up | s (fit) | "
             "16 cores (model) | 64 cores (model) |", "|---|---|---|---|---|---|---|---|---|"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    cores = np.arange(1, 65)
    for name, r in by_case.items():
        t1, t2 = float(r[1]["best"]), float(r[2]["best"])
        B, steps, b_core = float(r[1]["bytes_per_step"]), int(r[1]["steps"]), float(r[1]["core_bandwidth"])
        s16, s = model(t1, t2, B, steps, b_core, NODES[16], 16)
        s64, _ = model(t1, t2, B, steps, b_core, NODES[64], 64)
        lines.append(f"| {name} | {steps} | {B / 1e6:.2f} | {t1:.3f} | {t2:.3f} | **{t1 / t2:.2f}×** | {s:.3f} | "
                     f"{s16:.1f}× | {s64:.1f}× |")
        curve = [model(t1, t2, B, steps, b_core, NODES[64], p)[0] for p in cores]
        line, = ax.plot(cores, curve, "--", lw=1)
        ax.plot([1, 2], [1, t1 / t2], "o-", color=line.get_color(), label=f"{name} ({t1 / t2:.2f}× on 2)")
    ax.plot(cores, cores, ":", color="grey", lw=0.8, label="ideal")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log", base=2)
    ax.set_xlabel("threads (cores)")
    ax.set_ylabel("speed-up over one thread")
    ax.set_title("femdem: measured on 2 cores (dots), bandwidth model to a 64-core node (dashed)", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "scaling.png", dpi=110)
    (out / "scaling.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {out / 'scaling.png'}")


if __name__ == "__main__":
    main()
