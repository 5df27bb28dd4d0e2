#!/usr/bin/env python3
"""3D scenes (`dimension = 3`, Tet4 meshed by gmsh) through the femdem command, each against a
closed form:

  uniaxial  an elastic prism 50 × 50 × 100 mm on frictionless platens (rollers on two sides):
            σ_zz / ε_zz = E, lateral strain −ν ε_zz, the stress probe equals the platen force / area
  confined  the same prism in a rigid frictionless sleeve (oedometer): σ_zz / ε_zz = λ + 2G,
            σ_xx / σ_zz = ν / (1 − ν)
  ucs       the seed's rock (softening Mohr–Coulomb) in uniaxial compression with conversion:
            the peak is the UCS 2 C cos φ / (1 − sin φ); failed tetrahedra become spheres, the
            load falls, the energy balance holds
  tension   the same rock pulled: the peak is the tensile strength T0, the tetrahedra convert
            in tension in one band across the prism, which then carries no load
  bounce    a sphere hits a Tet4 block head on: contact time π √(m / k_n) and restitution 1
            (linear spring, no dashpot), energy balance
  hexahedra the uniaxial prism meshed with 5 × 5 × 5 hexahedra (transfinite, recombined), with
            the default one-point Hex8R and with `hexahedra = "full"` (Hex8): E and ν exactly, and
            no hourglass energy to speak of (a uniform strain excites no hourglass mode: only the
            platen's start does, ~2e-9 of the strain energy)
  crack     the uniaxial prism (structured Tet4) cut across at z = 40 mm by a [[crack]]
            rectangle: pressed, its faces touch (face contact) and the crack closes by σ / k_n,
            so the prism's modulus is 1 / (1/E + 1/(k_n H)); pulled, the crack opens and the
            platen carries nothing but the upper block's inertia
  hondros   the Brazilian disc of examples/brazilian_3d, elastic, a uniform pressure p on its two
            loaded arcs (half-angle α): at the centre σ_xx = (2p/π)(sin 2α − α) and
            σ_yy = −(2p/π)(sin 2α + α) (Hondros 1959; the mean over the thickness, which the
            generalised plane stress solution gives exactly)

Usage: FEMDEM=path/to/femdem /usr/bin/python3 cli_3d.py OUT_DIR [CASE...]
Prints one line per case and "3d scenes: OK" when every check holds.
"""
import csv
import json
import re
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

if len(sys.argv) < 2:
    sys.exit(__doc__)
out = Path(sys.argv[1])
cases = sys.argv[2:] or ["uniaxial", "confined", "hexahedra", "crack", "ucs", "tension", "bounce", "hondros"]
femdem = os.environ.get("FEMDEM", "femdem")
E, NU, RHO = 30e9, 0.25, 2700.0
COHESION, T0, PHI = 3e6, 1e6, 40.0
W, H = 0.05, 0.1  # prism width and height (m)
failures = []


def box_geo(dx, dy, dz, h):
    """A box meshed with Tet4 of size h; physical surfaces x0 x1 y0 y1 bottom top (OpenCASCADE's order)."""
    return f"""SetFactory("OpenCASCADE");
Box(1) = {{0, 0, 0, {dx}, {dy}, {dz}}};
Physical Volume("rock") = {{1}};
Physical Surface("x0") = {{1}};
Physical Surface("x1") = {{2}};
Physical Surface("y0") = {{3}};
Physical Surface("y1") = {{4}};
Physical Surface("bottom") = {{5}};
Physical Surface("top") = {{6}};
Mesh.CharacteristicLengthMax = {h};
"""


ELASTIC = f"""[[material]]
group = "rock"
model = "linear-elastic"
density = {RHO}
young_modulus = {E}
poisson_ratio = {NU}
"""

ROCK = f"""[[material]]
group = "rock"
model = "mohr-coulomb-softening"
density = {RHO}
young_modulus = {E}
poisson_ratio = {NU}
cohesion = {COHESION}
tensile_strength = {T0}
friction_angle = {PHI}
dilation_angle = 10.0
shear_strain_limit = 0.002
tensile_strain_limit = 2e-4

[conversion]
rule = "inscribed-particle"

[contact]
normal_stiffness = 1e13
shear_stiffness = 4e12
friction_angle = 40.0
"""

PRISM_PROBES = """
[[probe]]
name = "top_uz"
group = "top"
quantity = "displacement_z"
[[probe]]
name = "top_fz"
group = "top"
quantity = "reaction_z"
[[probe]]
name = "x1_ux"
group = "x1"
quantity = "displacement_x"
[[probe]]
name = "szz"
group = "rock"
quantity = "stress_zz"
[[probe]]
name = "sxx"
group = "rock"
quantity = "stress_xx"
"""


def scene_3d(mesh_file):
    """The head of a 3D scene meshed from mesh_file."""
    return f"""[model]
dimension = 3

[mesh]
file = "{mesh_file}"
"""


def prism_scene(material, top_velocity, end_time, sleeve=False, history_interval=5e-5):
    """The prism on rollers (bottom: z, x0: x, y0: y; with a sleeve also x1: x, y1: y), the top
    platen moving at top_velocity (m/s, + pulls), local damping 0.8, the automatic step at 0.9."""
    sides = '[[boundary]]\ngroup = "x1"\nfix = ["x"]\n[[boundary]]\ngroup = "y1"\nfix = ["y"]\n' if sleeve else ""
    return f"""{scene_3d("prism.geo")}
{material}
[[boundary]]
group = "top"
velocity = {{ z = {top_velocity} }}
ramp_time = 2e-4
[[boundary]]
group = "bottom"
fix = ["z"]
[[boundary]]
group = "x0"
fix = ["x"]
[[boundary]]
group = "y0"
fix = ["y"]
{sides}
[damping]
type = "local"
alpha = 0.8

[time]
end_time = {end_time}
dt = "auto"
safety = 0.9

[output]
history_interval = {history_interval}
{PRISM_PROBES}"""


def run(name, scene, files):
    d = out / name
    d.mkdir(parents=True, exist_ok=True)
    (d / "scene.toml").write_text(scene)
    for fname, text in files.items():
        (d / fname).write_text(text)
    r = subprocess.run([femdem, "run", str(d / "scene.toml"), "--out", str(d / "out"), "--quiet"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        failures.append(f"{name}: femdem exited {r.returncode}: {r.stderr.strip()[-400:]}")
        return None, None
    rows = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(open(d / "out" / "history.csv"))]
    return rows, json.loads((d / "out" / "summary.json").read_text())


def check(name, what, value, expected, tolerance):
    """|value − expected| ≤ tolerance × |expected| (tolerance absolute when expected is 0)."""
    error = abs(value - expected) / (abs(expected) if expected else 1)
    ok = error <= tolerance
    print(f"  {name}: {what} {value:.6g} (expected {expected:.6g}, within {tolerance:g}: {'yes' if ok else 'NO'})")
    if not ok:
        failures.append(f"{name}: {what} {value:.6g}, expected {expected:.6g} within {tolerance:g}")


def slope(rows, x, y, after):
    """Least-squares slope of y against x over the rows with time > after."""
    pts = [(x(r), y(r)) for r in rows if r["time"] > after]
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sum((p[0] - mx) ** 2 for p in pts)


prism = {"prism.geo": box_geo(W, W, H, 0.01)}
area = W * W
strain = lambda r: -r["top_uz"] / H          # compression positive
stress = lambda r: -r["top_fz"] / area       # the platen's push on the body, compression positive
lame, shear = E * NU / ((1 + NU) * (1 - 2 * NU)), E / (2 * (1 + NU))

if "uniaxial" in cases:
    rows, summary = run("uniaxial", prism_scene(ELASTIC, -2e-3, 0.01), prism)
    if rows:
        print(f"uniaxial: {summary['n_elements']} Tet4, {summary['steps']} steps")
        after = 0.004
        check("uniaxial", "E (GPa)", slope(rows, strain, stress, after) / 1e9, E / 1e9, 0.003)
        check("uniaxial", "Poisson ratio", slope(rows, strain, lambda r: r["x1_ux"] / W, after), NU, 0.003)
        last = rows[-1]
        check("uniaxial", "stress probe / platen stress", -last["szz"] / stress(last), 1.0, 0.005)
        check("uniaxial", "lateral stress / axial", last["sxx"] / last["szz"], 0.0, 0.002)
        check("uniaxial", "energy balance error", summary["energy"]["balance_error"], 0.0, 1e-3)

if "confined" in cases:
    rows, summary = run("confined", prism_scene(ELASTIC, -2e-3, 0.01, sleeve=True), prism)
    if rows:
        print(f"confined: {summary['n_elements']} Tet4, {summary['steps']} steps")
        check("confined", "constrained modulus (GPa)", slope(rows, strain, stress, 0.004) / 1e9, (lame + 2 * shear) / 1e9, 0.003)
        last = rows[-1]
        check("confined", "sigma_xx / sigma_zz", last["sxx"] / last["szz"], NU / (1 - NU), 0.005)
        check("confined", "energy balance error", summary["energy"]["balance_error"], 0.0, 1e-3)

if "hexahedra" in cases:
    hex_prism = {"prism.geo": box_geo(W, W, H, 0.01) + "Transfinite Curve{:} = 6;\nTransfinite Surface{:};\n"
                 "Recombine Surface{:};\nTransfinite Volume{1};\n"}
    for integration in ("reduced", "full"):
        scene = prism_scene(ELASTIC, -2e-3, 0.01)
        if integration == "full":
            scene = scene.replace('file = "prism.geo"\n', 'file = "prism.geo"\nhexahedra = "full"\n', 1)
        name = f"hexahedra_{integration}"
        rows, summary = run(name, scene, hex_prism)
        if rows:
            print(f"{name}: {summary['n_elements']} hexahedra, {summary['steps']} steps, dt {summary['dt']:.4g} s")
            check(name, "hexahedra", summary["n_elements"], 125, 0)
            check(name, "E (GPa)", slope(rows, strain, stress, 0.004) / 1e9, E / 1e9, 0.003)
            check(name, "Poisson ratio", slope(rows, strain, lambda r: r["x1_ux"] / W, 0.004), NU, 0.003)
            check(name, "energy balance error", summary["energy"]["balance_error"], 0.0, 1e-3)
            check(name, "hourglass energy / strain energy", summary["energy"]["hourglass"] / summary["energy"]["strain"],
                  0.0, 1e-8)

if "crack" in cases:
    # 5 × 5 × 5 cells (transfinite, split into Tet4): the plane z = 40 mm is a plane of nodes;
    # the crack is the whole section there, so the prism is two blocks
    KN = 1e12
    tet_prism = {"prism.geo": box_geo(W, W, H, 0.01) + "Transfinite Curve{:} = 6;\n"
                 "Transfinite Surface{:};\nTransfinite Volume{1};\n"}
    crack = f"""
[[crack]]
center = [{W / 2}, {W / 2}, 0.04]
normal = [0.0, 0.0, 1.0]
size = [{W}, {W}]

[contact]
normal_stiffness = {KN}
shear_stiffness = {0.4 * KN}
friction_angle = 30.0
"""
    d = out / "crack_check"
    d.mkdir(parents=True, exist_ok=True)
    (d / "scene.toml").write_text(prism_scene(ELASTIC, -2e-3, 0.01) + crack)
    (d / "prism.geo").write_text(tet_prism["prism.geo"])
    r = subprocess.run([femdem, "check", str(d / "scene.toml")], capture_output=True, text=True)
    cut = re.search(r"cracks +1 \[\[crack\]\]: (\d+) element faces cut", r.stdout)
    # the section's 5 × 5 cells, two triangles each
    check("crack_check", "element faces cut (femdem check)", int(cut.group(1)) if cut else -1, 50, 0)
    for way, velocity in (("pressed", -2e-3), ("pulled", 2e-3)):
        name = f"crack_{way}"
        rows, summary = run(name, prism_scene(ELASTIC, velocity, 0.01) + crack, tet_prism)
        if not rows:
            continue
        print(f"{name}: {summary['n_elements']} Tet4, {summary['steps']} steps, "
              f"{summary['n_face_contacts']} face contacts at the end")
        if way == "pressed":
            check(name, "modulus (GPa)", slope(rows, strain, stress, 0.004) / 1e9, 1 / (1 / E + 1 / (KN * H)) / 1e9, 0.003)
            check(name, "face contacts (both faces' 36 nodes)", summary["n_face_contacts"], 72, 0)
        else:
            last = rows[-1]
            whole = E * -strain(last)  # what the uncut prism would carry
            check(name, "platen stress / what the uncut prism carries", abs(stress(last)) / whole, 0.0, 1e-3)
            check(name, "face contacts", summary["n_face_contacts"], 0, 0)
        check(name, "energy balance error", summary["energy"]["balance_error"], 0.0, 1e-3)

if "ucs" in cases:
    ucs = 2 * COHESION * math.cos(math.radians(PHI)) / (1 - math.sin(math.radians(PHI)))
    # the peak at strain UCS / E = 4.3e-4: 43 µm of the 100 mm prism, 17 ms at 2.5 mm/s; run to 1.6 ×
    rows, summary = run("ucs", prism_scene(ROCK, -2.5e-3, 0.028), prism)
    if rows:
        peak_row = max(rows, key=stress)
        peak = stress(peak_row)
        print(f"ucs: {summary['n_elements']} Tet4, {summary['steps']} steps, peak at strain {strain(peak_row):.3e}, "
              f"{summary['n_conversions']} conversions, {summary['n_particles']} spheres, status {summary['status']}")
        check("ucs", "peak (MPa)", peak / 1e6, ucs / 1e6, 0.01)
        check("ucs", "strain at the peak / (UCS / E)", strain(peak_row) / (ucs / E), 1.0, 0.03)
        if summary["n_conversions"] == 0 or summary["n_particles"] != summary["n_conversions"]:
            failures.append(f"ucs: {summary['n_conversions']} conversions and {summary['n_particles']} spheres "
                            "(expected some, one sphere each)")
        check("ucs", "final stress / peak (the prism has failed)", min(1.0, stress(rows[-1]) / peak), 0.0, 0.5)
        check("ucs", "energy balance error", summary["energy"]["balance_error"], 0.0, 0.02)

if "tension" in cases:
    # the peak at strain T0 / E = 3.3e-5 (3.3 µm), then the tensile softening to e^pt = 2e-4
    rows, summary = run("tension", prism_scene(ROCK, 1e-3, 0.012), prism)
    if rows:
        pull = lambda r: -stress(r)
        peak_row = max(rows, key=pull)
        print(f"tension: {summary['n_elements']} Tet4, {summary['steps']} steps, {summary['n_conversions']} conversions, "
              f"status {summary['status']}")
        check("tension", "peak (MPa)", pull(peak_row) / 1e6, T0 / 1e6, 0.01)
        check("tension", "strain at the peak / (T0 / E)", -strain(peak_row) / (T0 / E), 1.0, 0.05)
        if summary["n_conversions"] == 0:
            failures.append("tension: no tetrahedron converted")
        check("tension", "final stress / peak (separated)", abs(pull(rows[-1])) / pull(peak_row), 0.0, 0.05)
        events = list(csv.DictReader(open(out / "tension" / "out" / "conversions.csv")))
        z = [float(ev["z"]) for ev in events]
        if events:  # one crack: the converted tetrahedra lie in one band normal to the pull
            check("tension", "thickness of the converted band / element size", (max(z) - min(z)) / 0.01, 0.0, 2.0)
            check("tension", "share converted in tension (e^pt at its limit)",
                  sum(float(ev["plastic_tensile_strain"]) >= 2e-4 for ev in events) / len(events), 1.0, 0.0)
        check("tension", "energy balance error", summary["energy"]["balance_error"], 0.0, 0.02)

if "bounce" in cases:
    r, v0, rho_s, kn_per_area = 0.005, 1.0, 2000.0, 1e9
    m = rho_s * 4 / 3 * math.pi * r**3
    k = kn_per_area * math.pi * r**2
    t_contact = math.pi * math.sqrt(m / k)
    z0 = 0.025 + r + 1e-4  # 0.1 mm above the block's top face
    scene = f"""{scene_3d("block.geo")}
{ELASTIC}
[[boundary]]
group = "bottom"
fix = ["x", "y", "z"]

[[particles]]
file = "sphere.csv"
density = {rho_s}

[contact]
normal_stiffness = {kn_per_area}
shear_stiffness = {0.4 * kn_per_area}
friction_angle = 30.0

[time]
end_time = {1e-4 / v0 + 1.6 * t_contact}
dt = "auto"

[output]
history_interval = 1e-6
vtk_interval = 0
"""
    files = {"block.geo": box_geo(0.05, 0.05, 0.025, 0.01), "sphere.csv": f"x,y,z,radius,vx,vy,vz\n0.025,0.025,{z0},{r},0,0,{-v0}\n"}
    rows, summary = run("bounce", scene, files)
    if rows:
        touching = [row["time"] for row in rows if row["n_contacts"] > 0]
        measured = max(touching) - min(touching) + 1e-6 if touching else 0.0
        e = math.sqrt(rows[-1]["kinetic"] / (0.5 * m * v0 * v0)) if rows[-1]["n_contacts"] == 0 else 0.0
        print(f"bounce: {summary['n_elements']} Tet4, {summary['steps']} steps, sphere {m * 1e3:.4f} g, k_n {k:.4g} N/m")
        check("bounce", "contact time (µs)", measured * 1e6, t_contact * 1e6, 0.01)
        # the kinetic energy at the end is the sphere's and the block's vibration: e from it is
        # an upper bound, the block's elastic energy taking part of what the sphere lost
        check("bounce", "restitution from the kinetic energy", e, 1.0, 0.01)
        check("bounce", "energy balance error", summary["energy"]["balance_error"], 0.0, 1e-3)

if "hondros" in cases:
    import meshio  # Debian's python3-meshio (the project's set-up installs it)

    alpha, p = math.radians(10), 1e7
    disc = (Path(__file__).resolve().parents[1] / "examples" / "brazilian_3d" / "disc.geo").read_text()
    # 4 mm tetrahedra, 1 mm along the axis: σ_xx falls steeply along the unloaded diameter
    disc, n = re.subn(r"(?m)^h = [0-9.e-]+;", "h = 0.004;", disc)
    disc, m = re.subn(r"(?m)^h_centre = h;", "h_centre = 0.001;", disc)
    assert n == 1 and m == 1, "examples/brazilian_3d/disc.geo: no lines h = ...; and h_centre = h;"
    scene = f"""{scene_3d("disc.geo")}
{ELASTIC}
[[boundary]]
group = "top_arc"
pressure = {p}
ramp_time = 1e-3
[[boundary]]
group = "bottom_arc"
pressure = {p}
ramp_time = 1e-3
[[boundary]]
group = "anchor"
fix = ["x", "y"]
[[boundary]]
group = "bottom_line"
fix = ["z"]

[damping]
type = "local"
alpha = 0.8

[time]
end_time = 3e-3
dt = "auto"
safety = 0.9

[output]
vtk_interval = 0
"""
    rows, summary = run("hondros", scene, {"disc.geo": disc})
    if rows:
        blocks = sorted((out / "hondros" / "out" / "vtk").glob("blocks_*.vtu"))[-1]
        m = meshio.read(blocks)
        tets = m.cells_dict["tetra"]
        centroid = m.points[tets].mean(1)
        stress_tensor = m.cell_data_dict["stress"]["tetra"].reshape(-1, 3, 3)
        volume = np.abs(np.einsum("ij,ij->i", np.cross(m.points[tets[:, 1]] - m.points[tets[:, 0]],
                                                          m.points[tets[:, 2]] - m.points[tets[:, 0]]),
                                  m.points[tets[:, 3]] - m.points[tets[:, 0]])) / 6
        near = np.hypot(centroid[:, 0], centroid[:, 1]) < 0.0015  # a core of radius 1.5 mm, the whole thickness
        mean = (stress_tensor[near] * volume[near, None, None]).sum(0) / volume[near].sum()
        print(f"hondros: {summary['n_elements']} Tet4, {summary['steps']} steps, {int(near.sum())} in the core")
        # linear tetrahedra of 4 mm (1 mm at the centre) give σ_xx 4.5 % low (2.5 mm everywhere: 5 %;
        # 3.5 mm: 6 %): the tension at the centre converges slowly with Tet4 (docs/validation.md)
        check("hondros", "centre sigma_xx (MPa)", mean[0, 0] / 1e6, 2 * p / math.pi * (math.sin(2 * alpha) - alpha) / 1e6, 0.06)
        check("hondros", "centre sigma_yy (MPa)", mean[1, 1] / 1e6, -2 * p / math.pi * (math.sin(2 * alpha) + alpha) / 1e6, 0.03)

if failures:
    sys.exit("3d scenes: FAILED:\n  " + "\n  ".join(failures))
print("3d scenes: OK")
