#!/usr/bin/env python3
"""MPI ranks against threads on this machine, and a model of the communication to 1000 ranks.

Usage: /usr/bin/python3 benchmarks/scaling/ranks.py [--femdem build/bin/femdem] [--mpirun mpirun]
           [--rounds 2] [--quick] [--out DIR]

Cases: the seed's UCS (examples/uniaxial_compression, to the end; --quick: to 6 ms) and the 3D
UCS (examples/uniaxial_compression_3d, to 4 ms; --quick: 2 ms). Each as one process on one
thread, `mpirun -np 2` with one thread per rank, and one process on two threads, interleaved
(1R, 2R, 2T, 1R, ...), the fastest of --rounds kept (the machine is shared). Writes DIR/ranks.csv
and DIR/ranks.md (the table and the model).

The model (docs/performance.md, "Ranks"): what a rank sends per step is counted by the run
itself (summary.json: exchange_bytes_per_step, shared_nodes, shared_corners). The exchange
(fem/element_ranks.hpp) is a halo: a rank sends its boundary corners' forces to the ranks of
those nodes alone (measured here as shared_corners x Dim x 8 B over the ranks; a weak-scaled 3D
part of n nodes has ~n^(2/3) of them, and up to 2·Dim face neighbours), its watched nodes'
motion to every rank that does not update them — every other rank while the contacts run whole
on every rank (the rest of exchange_bytes_per_step at 2 ranks) — and its 16 pass and node values
in an all-gather. A step on P ranks of a weak-scaled run then costs
t_1 + k·alpha + k·halo/beta (the corners) + (P-1)·(alpha + watched/beta) + log2 P·alpha + P·128 B/beta,
against t_1 + k·alpha + k·halo/beta + log2 P·alpha + P·128 B/beta once the contacts are
distributed too (the design's next step: only the parts' boundaries travel), with alpha = 2 us
latency and beta = 10 GB/s per link (an InfiniBand EDR node pair; assumed, not measured here).
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))
from cut_scene import cut_scene  # noqa: E402  (the tests' scene cutter)
ALPHA, BETA = 2e-6, 10e9  # assumed latency (s) and per-link bandwidth (B/s) of a cluster network


def run(args, scene, ranks, threads, out):
    command = [args.femdem, "run", str(scene), "--out", str(out), "--quiet", "--threads", str(threads)]
    if ranks > 1:
        launcher = [args.mpirun, "-np", str(ranks), "--bind-to", "core"]
        if os.geteuid() == 0:
            launcher.append("--allow-run-as-root")
        command = launcher + command
    env = dict(os.environ, OMPI_MCA_btl_vader_single_copy_mechanism="none")
    r = subprocess.run(command, capture_output=True, text=True, env=env)
    if r.returncode != 0:
        sys.exit(f"ranks.py: {' '.join(command)} exited {r.returncode}: {r.stderr[-1000:]}")
    return json.loads((out / "summary.json").read_text())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--femdem", default=str(ROOT / "build" / "bin" / "femdem"))
    ap.add_argument("--mpirun", default="mpirun")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=str(ROOT / "build" / "ranks"))
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="femdem-ranks-"))
    cases = {
        "ucs_2d": (ROOT / "examples" / "uniaxial_compression" / "scene.toml", "0.006" if args.quick else None),
        "ucs_3d": (ROOT / "examples" / "uniaxial_compression_3d" / "scene.toml", "0.002" if args.quick else "0.004"),
    }
    configs = [("1 rank", 1, 1), ("2 ranks", 2, 1), ("2 threads", 1, 2)]
    best, facts = {}, {}
    for name, (scene, end_time) in cases.items():
        copy = cut_scene(scene, end_time, work / name) if end_time else scene
        for r in range(args.rounds):
            for label, ranks, threads in configs:
                s = run(args, copy, ranks, threads, work / f"{name}_{ranks}_{threads}")
                key = (name, label)
                best[key] = min(best.get(key, math.inf), s["wall_seconds"])
                facts[key] = s
                print(f"{name:8s} {label:9s} round {r + 1}: {s['wall_seconds']:.2f} s ({s['steps']} steps, "
                      f"{s.get('n_conversions', 0)} conversions)", flush=True)
    rows = ["| case | elements | steps | 1 rank (s) | 2 ranks (s) | speed-up | 2 threads (s) | speed-up | sent / step (2 ranks) | shared nodes |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    csv = ["case,config,seconds"]
    model = []
    for name in cases:
        one, two, threads = best[(name, "1 rank")], best[(name, "2 ranks")], best[(name, "2 threads")]
        s1, s2 = facts[(name, "1 rank")], facts[(name, "2 ranks")]
        rows.append(f"| {name} | {s1['n_elements']} | {s1['steps']} | {one:.2f} | {two:.2f} | **{one / two:.2f}×** | "
                    f"{threads:.2f} | {one / threads:.2f}× | {s2['exchange_bytes_per_step'] / 1e3:.1f} kB | {s2['shared_nodes']} |")
        for label in ("1 rank", "2 ranks", "2 threads"):
            csv.append(f"{name},{label},{best[(name, label)]:.4f}")
        # the model of a weak-scaled run: each rank holds this case's mesh
        dim = 3 if "3d" in name else 2
        step = one / s1["steps"]
        halo_bytes = s2["shared_corners"] * dim * 8 / 2  # per rank, at 2 ranks (one boundary)
        values_bytes = 16 * 8  # a rank's pass and node values
        # a part's watched motion: what its 2-rank message holds beyond the corners and the values
        watched_bytes = max(0.0, (s2["exchange_bytes_per_step"] - 2 * halo_bytes - 2 * values_bytes) / 2)
        model.append(f"| {name} | {step * 1e6:.0f} µs | " + " | ".join(
            f"{efficiency(step, halo_bytes, watched_bytes, dim, P):.2f} / {efficiency(step, halo_bytes, 0, dim, P):.2f}"
            for P in (2, 8, 64, 1000)) + " |")
    text = "\n".join(rows) + "\n\nWeak scaling (each rank a copy of the case's mesh), the model's parallel efficiency, " \
        "this exchange (the halo, the watched boundary to every rank) / the halo alone (contacts distributed, the design):" \
        "\n\n| case | step on 1 rank | P = 2 | 8 | 64 | 1000 |\n|---|---|---|---|---|---|\n" \
        + "\n".join(model) + "\n"
    (out / "ranks.md").write_text(text)
    (out / "ranks.csv").write_text("\n".join(csv) + "\n")
    print(text)
    print(f"wrote {out / 'ranks.md'}")
    shutil.rmtree(work, ignore_errors=True)


def efficiency(step, halo_bytes, watched_bytes, dim, ranks):
    """A rank exchanges its boundary corners with its neighbours (up to 2·dim faces of a cube of
    parts), sends its watched motion to every other rank (none once the contacts are
    distributed) and all-gathers the 16 values of every rank."""
    if ranks == 1:
        return 1.0
    neighbours = min(ranks - 1, 2 * dim)
    comm = neighbours * (ALPHA + halo_bytes / BETA) + math.log2(ranks) * ALPHA + ranks * 16 * 8 / BETA
    if watched_bytes > 0:
        comm += (ranks - 1) * (ALPHA + watched_bytes / BETA)
    return step / (step + comm)


if __name__ == "__main__":
    main()
