#!/usr/bin/env python3
"""Runs a scene, cut short, through the femdem command as one process and under mpirun on
several ranks, and checks that the ranks give the serial result: the same conversions at the same
steps (conversions.csv), the same VTU pieces and mesh byte for byte (nodes, particles, stresses,
states), history.csv's probes, displacements and forces the same bits and its energy terms within
1e-9 of their scale, summary.json alike (energies within 1e-9) with "ranks": N.

The ranks split the elements (METIS) and add the nodal forces in the serial order, so the motion
is the same bits; only the energy sums over elements are added per rank and then in rank order.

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
import math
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
            "thread_pool", "ranks", "restarted_from", "n_checkpoints", "last_checkpoint"}
TOLERANCE = 1e-9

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


def close(a, b, scale):
    return a == b or abs(a - b) <= TOLERANCE * max(scale, abs(a), abs(b))


base_dir, base_files, base_summary = run(1)
failures, notes = [], []


def compare(what, ranks, run_dir, files, summary):
    """Appends to failures what differs between the serial run and this one."""
    if summary.get("ranks") != ranks:
        failures.append(f"summary.json of {what} says ranks = {summary.get('ranks')}")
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
    # history.csv: energy columns within the tolerance of the column's scale, the rest the same bits
    with open(base_dir / "history.csv") as a, open(run_dir / "history.csv") as b:
        rows_a, rows_b = list(csv.reader(a)), list(csv.reader(b))
    if len(rows_a) != len(rows_b) or rows_a[0] != rows_b[0]:
        failures.append(f"history.csv of {what} has {len(rows_b)} rows, the serial one {len(rows_a)}")
        return
    header = rows_a[0]
    energy_columns = {j for j, h in enumerate(header) if re.search(r"energy|work|strain_e|kinetic|plastic|damping|contact_e|friction|conversion|balance|hourglass|internal|initial", h)}
    same_bits = 0
    worst = 0.0
    for j, column in enumerate(header):
        values_a = [float(r[j]) for r in rows_a[1:]]
        values_b = [float(r[j]) for r in rows_b[1:]]
        scale = max((abs(v) for v in values_a if math.isfinite(v)), default=0.0)
        # balance_error is already a fraction of the work, |in - out| / max(in, out): energies
        # within TOLERANCE of their scale move it by up to about twice that, however small it is
        # (its own scale, ~1e-6, asked for 1e-15: the last bits of energies summed per rank)
        if column == "balance_error":
            scale = max(scale, 1.0)
        for va, vb, sa, sb in zip(values_a, values_b, (r[j] for r in rows_a[1:]), (r[j] for r in rows_b[1:])):
            if sa == sb:
                same_bits += 1
                continue
            if j not in energy_columns:
                failures.append(f"history.csv column '{column}' differs between 1 rank and {what}: {sa} vs {sb}")
                break
            if not close(va, vb, scale):
                failures.append(f"history.csv energy '{column}' differs by more than {TOLERANCE:g} of its scale: {sa} vs {sb}")
                break
            worst = max(worst, abs(va - vb) / max(scale, 1e-300))
    cells = (len(rows_a) - 1) * len(header)
    notes.append(f"{what}: history {same_bits} of {cells} values the same bits, energies within {worst:.1e} of scale")
    for k, v in base_summary.items():
        if k in RUN_KEYS:
            continue
        w = summary.get(k)
        if k == "energy":
            for term, value in v.items():
                if not close(value, w.get(term, float("nan")), max(abs(x) for x in v.values())):
                    failures.append(f"summary.json energy '{term}' of {what}: {w.get(term)} vs {value}")
        elif k in ("unbalanced_force_ratio", "unbalanced_force_ratio_lower_quartile") and isinstance(v, float):
            if not close(v, w, abs(v)):
                failures.append(f"summary.json '{k}' of {what}: {w} vs {v}")
        elif w != v:
            failures.append(f"summary.json '{k}' differs between 1 rank and {what}: {v} vs {w}")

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
