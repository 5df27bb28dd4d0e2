#!/usr/bin/env python3
"""Writes one scene of the DEM peer comparison for femdem, LAMMPS and LIGGGHTS.

Usage: make_scene.py KIND N DIR STEPS [BED.csv]
KIND: settled — N spheres (d = 1 cm, ρ 2500) on a simple cubic lattice of touching spheres
      resting on the floor of an open box (each touches its 6 neighbours: a dense packing);
      poured  — N spheres on a sparse lattice (spacing 1.6 d) above the floor with random
      velocities of up to 0.5 m/s, falling: the lists are rebuilt often;
      cloud   — N spheres, randomly displaced from a loose lattice (spacing 1.05 d) with random
      velocities of up to 0.1 m/s, in a box whose side L makes a bed of packing fraction 0.58 about
      L high: femdem_dem_box --settle pours them into BED.csv (compare_dem.sh);
      random  — the bed BED.csv that the cloud's pour made, from rest, in Morton order: a random
      packing, about 4 contacts per sphere (1e4: 20,700 touching pairs at the end of the pour);
      without the pour's damping it rattles a little, as a bed does that has just been filled.
The same Hooke contact in all three codes: k_n = 2e9 Pa/m × π r² = 1.571e5 N/m, k_t = 0.83e9
Pa/m × π r², friction tan 26°, no damping; Δt = 1e-5 s; gravity 9.81 m/s².
"""
import math
import random
import sys
from pathlib import Path

kind, n, out, steps = sys.argv[1], int(sys.argv[2]), Path(sys.argv[3]), int(sys.argv[4])
if kind not in ("settled", "poured", "cloud", "random") or (kind == "random") != (len(sys.argv) == 6):
    sys.exit(__doc__)
out.mkdir(parents=True, exist_ok=True)
r, rho = 0.005, 2500.0
KN_AREA, KT_AREA, PHI = 2e9, 0.83e9, 26.0
area = math.pi * r * r
kn, kt, mu = KN_AREA * area, KT_AREA * area, math.tan(math.radians(PHI))
dt, skin = 1e-5, 0.25 * r
rng = random.Random(1)
atoms = []
if kind in ("settled", "poured"):
    spacing = 2 * r if kind == "settled" else 3.2 * r
    side = max(2, round(n ** (1 / 3)) if kind == "settled" else round((n / 2) ** (1 / 3) * 1.26))
    per_layer = side * side
    L = side * spacing + (0 if kind == "settled" else spacing)
    for i in range(n):
        a, b, c = i % side, (i // side) % side, i // per_layer
        x = r + a * spacing + (0 if kind == "settled" else 0.5 * spacing)
        y = r + b * spacing + (0 if kind == "settled" else 0.5 * spacing)
        z = r + c * spacing + (0 if kind == "settled" else 2 * r)
        v = (0.0, 0.0, 0.0) if kind == "settled" else tuple(rng.uniform(-0.5, 0.5) for _ in range(3))
        atoms.append((x, y, z, v))
else:
    L = (n * 4 / 3 * math.pi * r**3 / 0.58) ** (1 / 3)
    if kind == "cloud":
        spacing = 2.1 * r
        jitter = 0.45 * (spacing - 2 * r)  # below half the gap: no two spheres overlap
        side = int((L - 2 * r - 2 * jitter) / spacing) + 1
        for i in range(n):
            a, b, c = i % side, (i // side) % side, i // (side * side)
            centre = (r + a * spacing + (L - 2 * r - (side - 1) * spacing) / 2,
                      r + b * spacing + (L - 2 * r - (side - 1) * spacing) / 2, r + jitter + c * spacing)
            x, y, z = (q + rng.uniform(-jitter, jitter) for q in centre)
            atoms.append((x, y, z, tuple(rng.uniform(-0.1, 0.1) for _ in range(3))))
    else:
        with open(sys.argv[5]) as f:
            rows = [line.split(",") for line in f.read().splitlines()[1:] if line]
        if len(rows) != n:
            sys.exit(f"make_scene.py: {sys.argv[5]} holds {len(rows)} spheres, not {n}")
        atoms = [(float(x), float(y), float(z), (0.0, 0.0, 0.0)) for x, y, z, *_ in rows]

        # in the order of a Morton curve through cells of one diameter, as LAMMPS keeps its atoms
        # (atom_modify sort): neighbours lie near in memory (the pour's order has drifted from it)
        def morton(atom):
            code = 0
            for k in range(3):
                q = int(atom[k] / (2 * r))
                for bit in range(16):
                    code |= ((q >> bit) & 1) << (3 * bit + k)
            return code

        atoms.sort(key=morton)
height = max(a[2] for a in atoms) + 4 * r
with open(out / "particles.csv", "w") as f:
    f.write("x,y,z,radius,vx,vy,vz\n")
    for x, y, z, v in atoms:
        f.write(f"{x:.17g},{y:.17g},{z:.17g},{r},{v[0]:.17g},{v[1]:.17g},{v[2]:.17g}\n")
with open(out / "data.lmp", "w") as f:
    f.write(f"spheres ({kind})\n\n{n} atoms\n1 atom types\n\n")
    f.write(f"0 {L:.17g} xlo xhi\n0 {L:.17g} ylo yhi\n0 {height:.17g} zlo zhi\n\nAtoms\n\n")
    for i, (x, y, z, v) in enumerate(atoms):
        f.write(f"{i + 1} 1 {2 * r} {rho} {x:.17g} {y:.17g} {z:.17g}\n")
    f.write("\nVelocities\n\n")
    for i, (x, y, z, v) in enumerate(atoms):
        f.write(f"{i + 1} {v[0]:.17g} {v[1]:.17g} {v[2]:.17g} 0 0 0\n")
walls = f"xplane 0.0 {L:.17g}", f"yplane 0.0 {L:.17g}", "zplane 0.0 NULL"
with open(out / "in.lammps", "w") as f:
    f.write(f"""units si
atom_style sphere
dimension 3
boundary f f f
newton off
comm_modify vel yes
read_data data.lmp
pair_style gran/hooke/history {kn} {kt} 0.0 0.0 {mu} 0
pair_coeff * *
neighbor {skin} bin
neigh_modify delay 0 every 1 check yes
""")
    for k, w in enumerate(walls):
        f.write(f"fix w{k} all wall/gran hooke/history {kn} {kt} 0.0 0.0 {mu} 0 {w}\n")
    f.write(f"fix g all gravity 9.81 vector 0 0 -1\nfix nve all nve/sphere\ntimestep {dt}\nthermo {steps}\nrun {steps}\n")
with open(out / "in.liggghts", "w") as f:
    f.write(f"""atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
read_data data.lmp
neighbor {skin} bin
neigh_modify delay 0
fix m1 all property/global kn peratomtypepair 1 {kn}
fix m2 all property/global kt peratomtypepair 1 {kt}
fix m3 all property/global gamman peratomtypepair 1 0.0
fix m4 all property/global gammat peratomtypepair 1 0.0
fix m5 all property/global coefficientFriction peratomtypepair 1 {mu}
pair_style gran model hooke/stiffness tangential history
pair_coeff * *
timestep {dt}
fix g all gravity 9.81 vector 0.0 0.0 -1.0
""")
    for k, w in enumerate(walls):
        plane = w.split()
        for j, pos in enumerate(plane[1:]):
            if pos != "NULL":
                f.write(f"fix w{k}{j} all wall/gran model hooke/stiffness tangential history primitive type 1 {plane[0]} {pos}\n")
    f.write(f"fix nve all nve/sphere\nthermo {steps}\nrun {steps}\n")
with open(out / "femdem.args", "w") as f:
    f.write(f"{out / 'particles.csv'} {L:.17g} {KN_AREA} {KT_AREA} {PHI} {dt} {steps}\n")
print(f"{kind} {n}: box side {L:.4f} m, top {height - 4 * r:.4f} m")
