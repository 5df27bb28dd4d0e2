// femdem's side of the peer comparison (compare_dem.sh): spheres in an open box (a floor and four
// walls: rigid planes as in the peers, or with --mesh-walls fixed hexahedral slabs whose faces
// the particles touch), Hooke contact with history, gravity, a fixed step.
//
//   femdem_dem_box PARTICLES.csv BOX_SIDE KN_PER_AREA KS_PER_AREA FRICTION_DEG DT STEPS [--mesh-walls] [--threads N]
//
// PARTICLES.csv: x,y,z,radius,vx,vy,vz (density 2500). --threads: of every phase (default 1).
// Prints one line:
//   femdem: N particles, S steps, W s, T s per particle-step, C contacts, B list builds, H threads
#include <femdem/femdem.hpp>
#include <femdem/io/particles_csv.hpp>

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <string>

using namespace femdem;

namespace {
/// A floor and four walls around [0, L]² (inner faces at 0 and L), 0.1 L thick, each one Hex8.
Mesh<3> open_box(Real L, Real height) {
  MeshBuilder<3> b;
  const Real t = 0.1 * L;
  auto slab = [&](Vec<3> lo, Vec<3> hi) {
    std::array<NodeId, 8> n;
    for (int k = 0; k < 8; ++k) {
      const int x = (k == 1 || k == 2 || k == 5 || k == 6), y = (k == 2 || k == 3 || k == 6 || k == 7), z = k >= 4;
      n[std::size_t(k)] = b.add_node(Vec<3>(x ? hi[0] : lo[0], y ? hi[1] : lo[1], z ? hi[2] : lo[2]));
    }
    b.add_to_group("walls", b.add_element<Hex8>(n));
  };
  slab(Vec<3>(-t, -t, -t), Vec<3>(L + t, L + t, 0));
  slab(Vec<3>(-t, -t, 0), Vec<3>(0, L + t, height));
  slab(Vec<3>(L, -t, 0), Vec<3>(L + t, L + t, height));
  slab(Vec<3>(0, -t, 0), Vec<3>(L, 0, height));
  slab(Vec<3>(0, L, 0), Vec<3>(L, L + t, height));
  return b.build();
}
}  // namespace

int main(int argc, char** argv) {
  bool mesh_walls = false, options_ok = argc >= 8;
  int threads = 1;
  for (int a = 8; a < argc && options_ok; ++a) {
    const std::string s = argv[a];
    if (s == "--mesh-walls") mesh_walls = true;
    else if (s == "--threads" && a + 1 < argc && std::atoi(argv[a + 1]) >= 1) threads = std::atoi(argv[++a]);
    else options_ok = false;
  }
  if (!options_ok) {
    fmt::print(stderr, "usage: femdem_dem_box PARTICLES.csv BOX_SIDE KN_PER_AREA KS_PER_AREA FRICTION_DEG DT STEPS "
                       "[--mesh-walls] [--threads N]\n");
    return 1;
  }
  try {
    const auto particles = io::read_particles_csv<3>(argv[1]);
    const Real L = std::atof(argv[2]), kn = std::atof(argv[3]), ks = std::atof(argv[4]), phi = std::atof(argv[5]),
               dt = std::atof(argv[6]);
    const long steps = std::atol(argv[7]);
    Real top = 0;
    for (const auto& p : particles) top = std::max(top, p.position[2] + p.radius);
    SimulatorOptions<3> o;
    o.threads = threads;
    o.gravity = Vec<3>(0, 0, -9.81);
    // the peers' walls are planes; --mesh-walls makes them a block's faces (particle–face contact)
    Simulator<3, LinearElastic, contact::LinearSpringMohrCoulomb<3>> sim(mesh_walls ? open_box(L, 1.2 * top)
                                                                                    : MeshBuilder<3>().build(), o);
    if (mesh_walls) {
      sim.set_material("walls", LinearElastic{2500, 1e9, 0.25});
      sim.fix("walls", {Axis::x, Axis::y, Axis::z});
    } else {
      sim.add_wall(Vec<3>::Zero(), Vec<3>::UnitZ());
      sim.add_wall(Vec<3>::Zero(), Vec<3>::UnitX());
      sim.add_wall(Vec<3>(L, 0, 0), -Vec<3>::UnitX());
      sim.add_wall(Vec<3>::Zero(), Vec<3>::UnitY());
      sim.add_wall(Vec<3>(0, L, 0), -Vec<3>::UnitY());
    }
    for (const auto& p : particles) sim.particles().add(p.position, p.radius, 2500, p.velocity);
    contact::LinearSpringMohrCoulomb<3>::Parameters prm;
    prm.normal_stiffness = kn;
    prm.shear_stiffness = ks;
    prm.friction_angle = phi;
    sim.set_contact_law(contact::LinearSpringMohrCoulomb<3>(prm));
    sim.set_time_step(dt);
    NumericalChecks checks;
    checks.enforce_stable_step = false;  // the peers' step is used as given
    sim.set_checks(checks);
    sim.prepare();
    const auto start = std::chrono::steady_clock::now();
    for (long s = 0; s < steps; ++s) sim.step();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    fmt::print("femdem: {} particles, {} steps, {:.3f} s, {:.4e} s per particle-step, {} contacts, {} list builds, {} threads\n",
               particles.size(), steps, wall, wall / (double(particles.size()) * double(steps)), sim.n_contacts(),
               sim.contact_detector().n_builds(), threads);
  } catch (const Error& e) {
    fmt::print(stderr, "femdem_dem_box: {}\n", e.what());
    return 1;
  }
  return 0;
}
