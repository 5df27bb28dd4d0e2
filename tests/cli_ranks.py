#!/usr/bin/env python3
"""Runs a scene, cut short, through the femdem command as one process and under mpirun on
several ranks, and checks that the ranks give the serial result: the same conversions at the same
steps (conversions.csv), the same VTU pieces and mesh byte for byte (nodes, particles, stresses,
states), history.csv the same bits in every column (probes, displacements, forces and energy
terms), summary.json alike with "ranks": N.

The ranks split the elements (METIS) and add the nodal forces in the serial order, so the motion
is the same bits; the energy ledger's sums over nodes and elements are exact (core/exact_sum.hpp),
so its bits do not depend on the parts either, not even when the balance parts the elements by
measured times, which differ from run to run.

With --restart, checkpoints too: a run on the first RANKS count writes checkpoints (at 0.3, 0.6
and 0.9 of the time), and the first is restarted on every RANKS count and on one rank;
each restarted run must give the serial run's outputs as above (a checkpoint holds the whole
state, whatever the ranks that wrote it).

With --pieces, the blocks as pieces too ([output] vtk_pieces = true, at the scene's VTK times):
on one rank and on every RANKS count, blocks.pvd lists .pvtu files whose pieces (one per rank,
declaring the arrays the .pvtu declares) hold every alive element once, with the cell data, the
connectivity (through node_id) and the nodes' point data of the serial run's single .vtu, bit for bit.

Usage: FEMDEM=path/to/femdem MPIRUN=mpirun /usr/bin/python3 cli_ranks.py SCENE.toml END_TIME OUT_DIR [RANKS...] [--restart] [--pieces]
RANKS defaults to 2 3. Prints "ranks NAME: OK" when every run agrees with the serial one.
"""
import base64
import csv
import filecmp
import json
import os
import re
import shutil
import struct
import subprocess
import sys
from pathlib import Path

from cut_scene import cut_scene

args = [a for a in sys.argv[1:] if a not in ("--restart", "--pieces")]
with_restart, with_pieces = "--restart" in sys.argv, "--pieces" in sys.argv
if len(args) < 3:
    sys.exit(__doc__)
scene, end_time, out = Path(args[0]).resolve(), args[1], Path(args[2])
rank_counts = [int(r) for r in args[3:]] or [2, 3]
femdem = os.environ.get("FEMDEM", "femdem")
mpirun = os.environ.get("MPIRUN", "mpirun")
name = scene.parent.name + "/" + scene.name
RUN_KEYS = {"wall_seconds", "element_steps_per_second", "particle_steps_per_second", "profile", "threads", "warnings",
            "thread_pool", "ranks", "restarted_from", "n_checkpoints", "last_checkpoint", "peak_memory_bytes",
            "peak_memory_bytes_all_ranks"}

shutil.rmtree(out, ignore_errors=True)
try:
    cut = cut_scene(scene, end_time, out / "scene")
except ValueError as e:
    sys.exit(f"ranks {name}: FAILED: {e}")

launcher = [mpirun, "--oversubscribe", "--bind-to", "none"]
if hasattr(os, "geteuid") and os.geteuid() == 0:
    launcher.append("--allow-run-as-root")
env = dict(os.environ, OMPI_MCA_btl_vader_single_copy_mechanism="none")


def run(ranks, scene_file=None, label=None, extra=()):
    run_dir = out / (label or f"ranks_{ranks}")
    command = [femdem, "run", str(scene_file or cut), "--out", str(run_dir), "--quiet", "--threads", "1", *extra]
    if ranks > 1:
        command = launcher + ["-np", str(ranks)] + command
    r = subprocess.run(command, capture_output=True, text=True, env=env)
    if r.returncode != 0:
        sys.exit(f"ranks {name}: FAILED: femdem on {ranks} rank(s) exited {r.returncode}: {(r.stderr or r.stdout).strip()[-2000:]}")
    files = sorted(p.relative_to(run_dir) for p in run_dir.rglob("*")
                   if p.is_file() and p.suffix != ".log" and p.parent.name != "checkpoints")
    return run_dir, files, json.loads((run_dir / "summary.json").read_text())


def scene_with_output_keys(file_name, lines):
    """The cut scene with `lines` added to its [output] table, written beside it as file_name."""
    text, n = re.subn(r"(?m)^\[output\][^\n]*\n", lambda m: m.group(0) + lines, cut.read_text())
    if n != 1:
        text += "\n[output]\n" + lines
    scene_file = cut.with_name(file_name)
    scene_file.write_text(text)
    return scene_file


base_dir, base_files, base_summary = run(1)
failures, notes = [], []


def check_memory(what, ranks, summary):
    """summary.json's peak memory: at least the nodes' vectors on every rank (each holds the
    whole model), the ranks' sum between the largest rank and that times the ranks."""
    nodes_bytes = summary["n_nodes"] * 2 * 8 * 6  # x, u, v, f_int, f_ext, f_gravity: 2 components or 3
    largest, all_ranks = summary.get("peak_memory_bytes", 0), summary.get("peak_memory_bytes_all_ranks")
    if largest < nodes_bytes:
        failures.append(f"summary.json of {what}: peak_memory_bytes {largest} is less than the nodes' vectors ({nodes_bytes} B)")
    if ranks == 1 and all_ranks is not None:
        failures.append(f"summary.json of {what} has peak_memory_bytes_all_ranks on one rank")
    if ranks > 1 and not (all_ranks is not None and max(largest, ranks * nodes_bytes) <= all_ranks <= ranks * largest):
        failures.append(f"summary.json of {what}: peak_memory_bytes_all_ranks {all_ranks} is not between "
                        f"the largest rank's {largest} (and {ranks} × {nodes_bytes}) and {ranks} × that")


def compare(what, ranks, run_dir, files, summary):
    """Appends to failures what differs between the serial run and this one."""
    if summary.get("ranks") != ranks:
        failures.append(f"summary.json of {what} says ranks = {summary.get('ranks')}")
    check_memory(what, ranks, summary)
    # more ranks than cores (oversubscribed): a warning that they share cores, and how many to run
    cores = os.cpu_count() or 1
    warned = "they share cores" in summary.get("warnings", "")
    if warned != (ranks > cores):
        failures.append(f"summary.json of {what} on {cores} cores {'warns' if warned else 'does not warn'} that the ranks share cores")
    elif warned and f"slower than on {cores} ranks with --threads 1" not in summary["warnings"]:
        failures.append(f"the warning of {what} on {cores} cores does not name {cores} ranks: {summary['warnings']}")
    if files != base_files:
        failures.append(f"{what} wrote other files: {sorted(set(map(str, files)) ^ set(map(str, base_files)))}")
        return
    for f in files:
        if f.name in ("summary.json", "history.csv"):
            continue
        if not filecmp.cmp(base_dir / f, run_dir / f, shallow=False):
            failures.append(f"{f} differs between 1 rank and {what}")
    # history.csv: every column the same bits (the energies too: the ledger's sums are exact)
    with open(base_dir / "history.csv") as a, open(run_dir / "history.csv") as b:
        rows_a, rows_b = list(csv.reader(a)), list(csv.reader(b))
    if len(rows_a) != len(rows_b) or rows_a[0] != rows_b[0]:
        failures.append(f"history.csv of {what} has {len(rows_b)} rows, the serial one {len(rows_a)}")
        return
    header = rows_a[0]
    same_bits = 0
    for j, column in enumerate(header):
        for row, (sa, sb) in enumerate(zip((r[j] for r in rows_a[1:]), (r[j] for r in rows_b[1:])), start=1):
            if sa != sb:
                failures.append(f"history.csv column '{column}' differs between 1 rank and {what} in row {row}: {sa} vs {sb}")
                break
            same_bits += 1
    cells = (len(rows_a) - 1) * len(header)
    notes.append(f"{what}: history {same_bits} of {cells} values the same bits")
    for k, v in base_summary.items():
        if k in RUN_KEYS:
            continue
        w = summary.get(k)
        if w != v:
            failures.append(f"summary.json '{k}' differs between 1 rank and {what}: {v} vs {w}")

check_memory("1 rank", 1, base_summary)
for ranks in rank_counts:
    compare(f"{ranks} ranks", ranks, *run(ranks))
if with_restart:
    # checkpoints at 0.3, 0.6 and 0.9 of the time, on the first ranks count; the first
    # restarted on every count and on one rank, into new directories (the earlier VTU copied)
    interval = float(end_time) * 0.3
    saving = scene_with_output_keys("saving.toml", f"checkpoint_interval = {interval!r}\ncheckpoint_keep = 5\n")
    writer = rank_counts[0]
    run_dir, files, summary = run(writer, saving, f"saving_{writer}")
    compare(f"{writer} ranks writing checkpoints", writer, run_dir, files, summary)
    checkpoints = sorted((run_dir / "checkpoints").glob("checkpoint_*.femdem"))
    if len(checkpoints) != 3 or summary.get("n_checkpoints") != 3:
        failures.append(f"{writer} ranks wrote checkpoints {[c.name for c in checkpoints]}, n_checkpoints "
                        f"{summary.get('n_checkpoints')}; 3 were due")
    else:
        for ranks in [*rank_counts, 1]:
            compare(f"{ranks} rank(s) restarted from {checkpoints[0].name} of {writer} ranks", ranks,
                    *run(ranks, label=f"restarted_{ranks}", extra=("--restart", str(checkpoints[0]))))
        first_step = int(checkpoints[0].stem.split("_")[1])
        after = 0
        if (base_dir / "conversions.csv").exists():
            with open(base_dir / "conversions.csv") as f:
                after = sum(1 for row in csv.DictReader(f) if int(row["step"]) > first_step)
        notes.append(f"checkpoints of {writer} ranks at steps {[int(c.stem.split('_')[1]) for c in checkpoints]}, "
                     f"the first restarted on {', '.join(map(str, [*rank_counts, 1]))} rank(s) "
                     f"({after} conversions after it)")

VTK_TYPES = {"Float64": "d", "Int64": "q", "Int32": "i", "UInt8": "B"}


def read_vtu(path):
    """{section: {array name: (type, components, values)}} of a binary .vtu (UInt64 headers);
    the sections PointData, CellData, Points (the array named ''), Cells."""
    text = path.read_text()
    out = {}
    for section in ("PointData", "CellData", "Points", "Cells"):
        m = re.search(rf"<{section}[^>]*>(.*?)</{section}>", text, re.S)
        arrays = {}
        for a in re.finditer(r'<DataArray type="(\w+)"(?: Name="([^"]*)")? NumberOfComponents="(\d+)" format="binary">\s*(\S*)\s*</DataArray>',
                             m.group(1) if m else ""):
            kind, array_name, comps, encoded = a.group(1), a.group(2) or "", int(a.group(3)), a.group(4)
            n_bytes = struct.unpack("<Q", base64.b64decode(encoded[:12]))[0]
            raw = base64.b64decode(encoded[12:]) if n_bytes else b""
            code = VTK_TYPES[kind]
            arrays[array_name] = (kind, comps, struct.unpack(f"<{n_bytes // struct.calcsize(code)}{code}", raw))
        out[section] = arrays
    return out


def pvd_entries(path):
    return re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', path.read_text())


def tuples(values, comps, k):
    return values[k * comps:(k + 1) * comps]


def compare_pieces(what, ranks, run_dir):
    """The pieces of run_dir's blocks.pvd against the serial run's single files."""
    base_entries, entries = pvd_entries(base_dir / "blocks.pvd"), pvd_entries(run_dir / "blocks.pvd")
    if [t for t, _ in entries] != [t for t, _ in base_entries] or not all(f.endswith(".pvtu") for _, f in entries):
        failures.append(f"blocks.pvd of {what} lists {entries}, the serial one {base_entries}")
        return 0
    cells_checked = 0
    for (_, base_file), (_, file) in zip(base_entries, entries):
        whole = read_vtu(base_dir / base_file)
        pvtu = (run_dir / file).read_text()
        sources = re.findall(r'<Piece Source="([^"]+)"/>', pvtu)
        declared = re.findall(r'<PDataArray type="(\w+)"(?: Name="([^"]*)")? NumberOfComponents="(\d+)"/>', pvtu)
        if len(sources) != ranks:
            failures.append(f"{file} of {what} joins {len(sources)} pieces, not {ranks}")
            continue
        base_ids = whole["CellData"]["element_id"][2]
        base_cell = {eid: k for k, eid in enumerate(base_ids)}
        offsets = whole["Cells"]["offsets"][2]
        connectivity = whole["Cells"]["connectivity"][2]
        seen = set()
        for source in sources:
            piece = read_vtu((run_dir / file).parent / source)
            arrays = [(kind, array_name, str(comps)) for section in ("PointData", "CellData", "Points")
                      for array_name, (kind, comps, _) in piece[section].items()]
            if sorted(arrays) != sorted(declared):
                failures.append(f"{source} of {what} has the arrays {arrays}; its .pvtu declares {declared}")
                return cells_checked
            node_ids = piece["PointData"]["node_id"][2]
            for section, key in (("PointData", "displacement"), ("PointData", "velocity"), ("PointData", "reaction"), ("Points", "")):
                _, comps, values = piece[section][key]
                _, base_comps, base_values = whole[section][key]
                for k, node in enumerate(node_ids):
                    if tuples(values, comps, k) != tuples(base_values, base_comps, node):
                        failures.append(f"{source} of {what}: {key or 'position'} of node {node} differs from the serial run's")
                        return cells_checked
            piece_offsets, piece_connectivity = piece["Cells"]["offsets"][2], piece["Cells"]["connectivity"][2]
            for k, eid in enumerate(piece["CellData"]["element_id"][2]):
                b = base_cell.get(eid)
                if b is None or eid in seen:
                    failures.append(f"{source} of {what}: element {eid} is {'twice in the pieces' if eid in seen else 'not alive in the serial run'}")
                    return cells_checked
                seen.add(eid)
                for array_name, (_, comps, values) in piece["CellData"].items():
                    if tuples(values, comps, k) != tuples(whole["CellData"][array_name][2], comps, b):
                        failures.append(f"{source} of {what}: '{array_name}' of element {eid} differs from the serial run's")
                        return cells_checked
                nodes = [node_ids[c] for c in piece_connectivity[(piece_offsets[k - 1] if k else 0):piece_offsets[k]]]
                if nodes != list(connectivity[(offsets[b - 1] if b else 0):offsets[b]]):
                    failures.append(f"{source} of {what}: the nodes of element {eid} differ from the serial run's")
                    return cells_checked
                cells_checked += 1
        if len(seen) != len(base_ids):
            failures.append(f"{file} of {what}: the pieces hold {len(seen)} elements, the serial file {len(base_ids)}")
    return cells_checked


if with_pieces:
    pieces_scene = scene_with_output_keys("pieces.toml", "vtk_pieces = true\n")
    for ranks in [1, *rank_counts]:
        run_dir, _, summary = run(ranks, pieces_scene, f"pieces_{ranks}")
        checked = compare_pieces(f"{ranks} rank(s) writing pieces", ranks, run_dir)
        notes.append(f"{ranks} rank(s) writing pieces: {checked} cells in {len(pvd_entries(run_dir / 'blocks.pvd'))} states "
                     f"the serial file's bits")

s = base_summary
print(f"ranks {name}: to t = {end_time} s, {s['steps']} steps, {s.get('n_conversions', 0)} conversions, "
      f"{s['n_contacts']} contacts at the end; {len(base_files)} files compared on 1 and {', '.join(map(str, rank_counts))} ranks")
for n in notes:
    print(f"ranks {name}: {n}")
if failures:
    sys.exit(f"ranks {name}: FAILED: " + "; ".join(failures[:10]))
print(f"ranks {name}: OK")
