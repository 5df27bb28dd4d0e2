// femdem's side of the peer comparison (compare_dem.sh): spheres in an open box (a floor and four
// walls: rigid planes as in the peers, or with --mesh-walls fixed hexahedral slabs whose faces
// the particles touch), Hooke contact with history, gravity, a fixed step.
//
//   femdem_dem_box PARTICLES.csv BOX_SIDE KN_PER_AREA KS_PER_AREA FRICTION_DEG DT STEPS [--mesh-walls] [--threads N]
//                  [--settle OUT.csv] [--checksum]
//
// PARTICLES.csv: x,y,z,radius,vx,vy,vz (density 2500). --threads: of every phase (default 1).
// Prints one line:
//   femdem: N particles, S steps, W s, T s per particle-step, C contacts, B list builds,
//           P candidate pairs (X across chunks), H threads, K of L loops backed off
// --checksum prints a hash of the particles' state bits at the end (the determinism test).
// --settle makes a random bed for the benchmark instead of timing one (make_scene.py random): the
// particles fall for STEPS steps under 10 g with local damping (α 0.3) and contact dashpots (half of
// critical): the pour is quick and does not bounce; then they rest for STEPS steps under 1 g
// (α 0.7); OUT.csv gets their positions.
#include <femdem/femdem.hpp>
#include <femdem/io/particles_csv.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <utility>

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

using BoxSimulator = Simulator<3, LinearElastic, contact::LinearSpringMohrCoulomb<3>>;

/// The scene of the arguments: particles, the box, the contact law, the step.
struct Box {
  std::vector<io::ParticleRecord<3>> particles;
  Real side, kn_per_area, ks_per_area, friction_deg, dt;
  bool mesh_walls;
  int threads;

  std::unique_ptr<BoxSimulator> simulator(Real g_factor, ShippedDamping damping, Real contact_damping) const {
    Real top = 0;
    for (const auto& p : particles) top = std::max(top, p.position[2] + p.radius);
    SimulatorOptions<3> o;
    o.threads = threads;
    o.gravity = Vec<3>(0, 0, -9.81 * g_factor);
    // the peers' walls are planes; --mesh-walls makes them a block's faces (particle–face contact)
    auto sim = std::make_unique<BoxSimulator>(mesh_walls ? open_box(side, 1.2 * top) : MeshBuilder<3>().build(), o);
    if (mesh_walls) {
      sim->set_material("walls", LinearElastic{2500, 1e9, 0.25});
      sim->fix("walls", {Axis::x, Axis::y, Axis::z});
    } else {
      sim->add_wall(Vec<3>::Zero(), Vec<3>::UnitZ());
      sim->add_wall(Vec<3>::Zero(), Vec<3>::UnitX());
      sim->add_wall(Vec<3>(side, 0, 0), -Vec<3>::UnitX());
      sim->add_wall(Vec<3>::Zero(), Vec<3>::UnitY());
      sim->add_wall(Vec<3>(0, side, 0), -Vec<3>::UnitY());
    }
    for (const auto& p : particles) sim->particles().add(p.position, p.radius, 2500, p.velocity);
    contact::LinearSpringMohrCoulomb<3>::Parameters prm;
    prm.normal_stiffness = kn_per_area;
    prm.shear_stiffness = ks_per_area;
    prm.friction_angle = friction_deg;
    prm.damping_ratio = contact_damping;
    sim->set_contact_law(contact::LinearSpringMohrCoulomb<3>(prm));
    sim->set_damping(damping);
    sim->set_time_step(dt);
    NumericalChecks checks;
    checks.enforce_stable_step = false;  // the peers' step is used as given
    sim->set_checks(checks);
    sim->prepare();
    return sim;
  }
};

/// FNV-1a over the bits of the particles' positions, velocities, spins, forces and moments: equal
/// on every thread count (tests/CMakeLists.txt: validation.determinism_dem_bed).
std::uint64_t state_checksum(const ParticleSet<3>& p) {
  std::uint64_t h = 14695981039346656037ull;
  for (const auto& field : {p.positions(), p.velocities(), p.angular_velocities(), p.forces(), p.moments()})
    for (const Real v : field) {
      std::uint64_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      for (int b = 0; b < 8; ++b) h = (h ^ ((bits >> (8 * b)) & 0xff)) * 1099511628211ull;
    }
  return h;
}

/// Pours the particles into a bed (10 g, damped), lets it rest under 1 g, writes it at rest.
int settle(Box box, long steps, const std::string& out_file) {
  // (the first phase's damping is light: local damping slows a free fall by (1 − α))
  for (const auto& [g_factor, alpha] : {std::pair{10.0, 0.3}, std::pair{1.0, 0.7}}) {
    auto sim = box.simulator(g_factor, LocalDamping{alpha}, 0.5);
    for (long s = 0; s < steps; ++s) sim->step();
    const auto& ps = sim->particles();
    for (std::size_t i = 0; i < box.particles.size(); ++i) {
      box.particles[i].position = ps.position(ParticleId(Index(i)));
      box.particles[i].velocity = Vec<3>::Zero();
    }
    fmt::print("settling under {} g: {} steps, {} contacts ({:.2f} per particle), kinetic energy {:.3e} J\n",
               g_factor, steps, sim->n_contacts(), double(sim->n_contacts()) / double(box.particles.size()),
               sim->particles().kinetic_energy());
  }
  std::FILE* f = std::fopen(out_file.c_str(), "w");
  if (f == nullptr) {
    fmt::print(stderr, "femdem_dem_box: cannot write {}\n", out_file);
    return 1;
  }
  fmt::print(f, "x,y,z,radius,vx,vy,vz\n");
  for (const auto& p : box.particles)
    fmt::print(f, "{:.17g},{:.17g},{:.17g},{:.17g},0,0,0\n", p.position[0], p.position[1], p.position[2], p.radius);
  return std::fclose(f) == 0 ? 0 : 1;
}
}  // namespace

int main(int argc, char** argv) {
  bool mesh_walls = false, options_ok = argc >= 8;
  int threads = 1;
  std::string settle_file;
  bool checksum = false;
  for (int a = 8; a < argc && options_ok; ++a) {
    const std::string s = argv[a];
    if (s == "--mesh-walls") mesh_walls = true;
    else if (s == "--threads" && a + 1 < argc && std::atoi(argv[a + 1]) >= 1) threads = std::atoi(argv[++a]);
    else if (s == "--settle" && a + 1 < argc) settle_file = argv[++a];
    else if (s == "--checksum") checksum = true;
    else options_ok = false;
  }
  if (!options_ok) {
    fmt::print(stderr, "usage: femdem_dem_box PARTICLES.csv BOX_SIDE KN_PER_AREA KS_PER_AREA FRICTION_DEG DT STEPS "
                       "[--mesh-walls] [--threads N] [--settle OUT.csv] [--checksum]\n");
    return 1;
  }
  try {
    const Box box{io::read_particles_csv<3>(argv[1]), std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4]),
                  std::atof(argv[5]), std::atof(argv[6]), mesh_walls, threads};
    const long steps = std::atol(argv[7]);
    if (!settle_file.empty()) return settle(box, steps, settle_file);
    auto sim_ptr = box.simulator(1, NoDamping{}, 0);
    auto& sim = *sim_ptr;
    const auto start = std::chrono::steady_clock::now();
    for (long s = 0; s < steps; ++s) sim.step();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const auto pool = parallel::ChunkPool::instance().statistics();
    // the candidate pairs, and those whose particles lie in different chunks (their reactions are gathered)
    const auto& pairs = sim.contact_detector().candidate_pairs();
    const Index chunk = parallel::ChunkPlan(Index(box.particles.size())).size;
    const auto across = std::count_if(pairs.begin(), pairs.end(), [&](const auto& c) { return contact::detail::crosses_chunks(c, chunk); });
    fmt::print("femdem: {} particles, {} steps, {:.3f} s, {:.4e} s per particle-step, {} contacts, {} list builds, "
               "{} candidate pairs ({} across chunks), {} threads, {} of {} loops backed off\n",
               box.particles.size(), steps, wall, wall / (double(box.particles.size()) * double(steps)),
               sim.n_contacts(), sim.contact_detector().n_builds(), pairs.size(), across, threads, pool.loops_backed_off,
               pool.loops_backed_off + pool.loops_shared);
    if (checksum) fmt::print("state checksum: {:016x}\n", state_checksum(sim.particles()));
  } catch (const Error& e) {
    fmt::print(stderr, "femdem_dem_box: {}\n", e.what());
    return 1;
  }
  return 0;
}
