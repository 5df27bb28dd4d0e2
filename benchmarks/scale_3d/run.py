#!/usr/bin/env python3
"""A million Tet4 on this machine: the rock of examples/uniaxial_compression_3d (the seed's,
heterogeneous: Weibull modulus 4) as a prism of 50 x 50 x 100 mm in fast uniaxial compression with
conversion (failed tetrahedra into spheres), through the femdem command as a user runs it (the
automatic step at safety 0.9, local damping).

The prism is meshed by gmsh as a transfinite box of N x N x 2N cells, six Tet4 each (N = 44:
1,022,208 tetrahedra, h = 1.14 mm). To reach conversions in a few hundred steps it starts at 90 %
of the rock's UCS (an initial stress held by the platens) and the platens close at 0.5 m/s each.

Prints, and writes to OUT/scale.md: the elements and conversions; the set-up time (meshing,
reading, building the model) and the stepping time per step with its split (--profile: elements,
contact detection and forces, conversion, stable step, output); the peak resident memory of femdem
(getrusage of the child) per element.

Usage: /usr/bin/python3 benchmarks/scale_3d/run.py [--femdem build/bin/femdem] [--cells 44]
           [--steps 600] [--threads 1] [--out DIR]
"""
import argparse
import json
import math
import resource
import subprocess
import time
from pathlib import Path

parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
parser.add_argument("--femdem", default="build/bin/femdem")
parser.add_argument("--cells", type=int, default=44, help="cells across the prism (2N along it)")
parser.add_argument("--steps", type=int, default=600)
parser.add_argument("--threads", type=int, default=1)
parser.add_argument("--out", default="build/scale_3d")
args = parser.parse_args()

W, H = 0.05, 0.1
C0, PHI = 3e6, 40.0  # the example's cohesion and friction angle (its UCS: 12.867 MPa)
UCS = 2 * C0 * math.cos(math.radians(PHI)) / (1 - math.sin(math.radians(PHI)))
example = (Path(__file__).resolve().parents[2] / "examples" / "uniaxial_compression_3d" / "scene.toml").read_text()
material = example[example.index("[[material]]"):example.index("[[boundary]]")].strip()
assert "strength_weibull_modulus" in material and "cohesion = 3e6" in material, "the 3D example's [[material]] changed"
n = args.cells
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)
(out / "prism.geo").write_text(f"""SetFactory("OpenCASCADE");
Box(1) = {{0, 0, 0, {W}, {W}, {H}}};
Transfinite Curve{{:}} = {n + 1};
Transfinite Curve{{1, 3, 5, 7}} = {2 * n + 1};
Transfinite Surface{{:}};
Transfinite Volume{{1}};
Physical Volume("rock") = {{1}};
Physical Surface("x0") = {{1}};
Physical Surface("y0") = {{3}};
Physical Surface("bottom") = {{5}};
Physical Surface("top") = {{6}};
""")
(out / "scene.toml").write_text(f"""[model]
dimension = 3

[mesh]
file = "prism.geo"

{material}

[[initial_stress]]
group = "rock"
stress = {{ zz = {-0.9 * UCS} }}

[[boundary]]
group = "top"
velocity = {{ z = -0.5 }}
[[boundary]]
group = "bottom"
velocity = {{ z = 0.5 }}
[[boundary]]
group = "x0"
fix = ["x"]
[[boundary]]
group = "y0"
fix = ["y"]

[conversion]
rule = "inscribed-particle"

[contact]
normal_stiffness = 2.6e13
shear_stiffness = 1e13
friction_angle = 40.0

[damping]
type = "local"
alpha = 0.8

[time]
steps = {args.steps}
dt = "auto"
safety = 0.9

[output]
history_interval = 1.0
""")

start = time.monotonic()
r = subprocess.run([args.femdem, "run", str(out / "scene.toml"), "--out", str(out / "run"), "--threads", str(args.threads),
                    "--profile", "--quiet"], capture_output=True, text=True)
wall = time.monotonic() - start
rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024  # bytes (ru_maxrss is in KiB)
if r.returncode != 0:
    raise SystemExit(f"femdem exited {r.returncode}: {r.stderr[-2000:]}")
s = json.loads((out / "run" / "summary.json").read_text())
prof = s["profile"]
steps = s["steps"]
stepping = prof.get("steps_total", s["wall_seconds"])
parts = ", ".join(f"{k} {v / stepping:.1%}" for k, v in prof.items() if k != "steps_total" and isinstance(v, (int, float)) and v > 0)
lines = [
    f"{s['n_elements']:,} Tet4 ({n} x {n} x {2 * n} cells), {s['n_conversions']:,} conversions, "
    f"{s.get('n_particles', 0):,} particles, {steps} steps of {s['dt']:.3g} s on {args.threads} thread(s)",
    f"set-up (gmsh, reading, the model) {wall - stepping:.1f} s; stepping {stepping:.1f} s: {stepping / steps:.3f} s per step, "
    f"{s['n_elements'] * steps / stepping:.3g} element-steps/s",
    f"split: {parts}",
    f"peak memory {rss / 2**30:.2f} GiB: {rss / s['n_elements']:.0f} bytes per element (all of it: mesh, nodes, state, "
    f"contact lists, output buffers)",
    f"energy balance error {s['energy']['balance_error']:.2e}, status {s['status']}",
]
print("\n".join(lines))
(out / "scale.md").write_text("\n".join(f"- {line}" for line in lines) + "\n")
