// The evolved model through many conversions: a heterogeneous rock sample compressed until
// more than a thousand of its elements have become particles. The energy ledger balances to 1 %
// at every evaluation (the run's own check stops it otherwise) and the time step follows the
// smallest particle.
#include "femdem/femdem.hpp"
#include "support_rock.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace femdem;

TEST_CASE("evolved model: 10^3 conversions keep the energy balance within 1 % and the step follows the smallest particle",
          "[validation][conversion]") {
  // 4 cm × 8 cm, 24 × 48 cells of two triangles (2304 elements), graded: the cells are 3× taller
  // at the ends than in the middle, so that particles of several sizes appear
  const Real W = 0.04, H = 0.08;
  Mesh<2> grid = structured_rectangle(Vec<2>(W, H), 24, 48, CellShape::triangle, Vec<2>::Zero(), [&](const Vec<2>& X) {
    const Real s = X.y() / H - 0.5;  // −½ … ½
    return Vec<2>(X.x(), H * (0.5 + s * (0.6 + 1.6 * s * s)));
  });
  // ten strength classes, assigned at random: cohesion 2.4 to 3.6 MPa
  MeshBuilder<2> b;
  for (Index i = 0; i < grid.n_nodes(); ++i) b.add_node(grid.reference_position(NodeId(i)));
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> klass(0, 9);
  const auto& tris = grid.block<Tri3>();
  for (Index e = 0; e < tris.size(); ++e) {
    const Index* n = tris.nodes(e);
    b.add_to_group(fmt::format("rock{}", klass(rng)), b.add_element<Tri3>({NodeId(n[0]), NodeId(n[1]), NodeId(n[2])}));
  }
  for (const char* side : {"top", "bottom"})
    for (const Facet& f : grid.group(side).facets) b.add_facet_to_group(side, {NodeId(f.nodes[0]), NodeId(f.nodes[1])});
  b.add_node_to_group("anchor", grid.group("corner_ll").nodes.front());
  contact::LinearSpringMohrCoulomb<2>::Parameters prm;
  prm.normal_stiffness = 2e13;
  prm.shear_stiffness = 8e12;
  prm.friction_angle = 40;
  prm.damping_ratio = 0.1;
  using Sim = Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>, InscribedParticle>;
  Sim sim(b.build());
  for (int k = 0; k < 10; ++k) {
    auto rock = test::seed_rock();
    rock.cohesion = 2.4e6 + k * 0.13e6;
    rock.shear_strain_limit = 5e-4;  // brittle: failure spreads from the first bands
    rock.tensile_strain_limit = 1e-4;
    sim.set_material(fmt::format("rock{}", k), MohrCoulombSoftening(rock));
  }
  sim.set_contact_law(contact::LinearSpringMohrCoulomb<2>(prm));
  sim.prescribe_velocity("top", Axis::y, -0.1, 1e-4);  // fast: the ledger, not the strength, is tested
  sim.prescribe_velocity("bottom", Axis::y, 0.1, 1e-4);
  sim.fix("anchor", Axis::x);
  sim.set_damping(LocalDamping{0.8});
  sim.use_automatic_time_step(0.5);
  NumericalChecks checks;
  checks.energy_tolerance = 0.01;  // the run stops with NumericalError above 1 %
  checks.energy_interval = 50;
  sim.set_checks(checks);
  sim.prepare();
  const Real element_step = sim.stable_time_step().dt;
  Real worst = 0;
  while (sim.n_converted() < 1000 && sim.time() < 8e-3) {
    sim.request_energy();
    for (int i = 0; i < 50; ++i) sim.step();
    worst = std::max(worst, sim.energy().balance_error());
  }
  for (int k = 0; k < 60; ++k) {  // and on, the particles colliding with each other and the blocks
    sim.request_energy();
    for (int i = 0; i < 50; ++i) sim.step();
    worst = std::max(worst, sim.energy().balance_error());
  }
  WARN(fmt::format("{} conversions by t = {:.3g} ms in {} steps; worst balance error {:.3g}; conversion term {:.4g} J of "
                   "{:.4g} J of work; step {:.4g} s (elements alone {:.4g} s)",
                   sim.n_converted(), sim.time() * 1e3, sim.step_count(), worst, sim.energy().conversion,
                   sim.energy().work_in(), sim.stable_time_step().dt, element_step));
  REQUIRE(sim.n_converted() >= 1000);
  CHECK(sim.n_particles() == sim.n_converted());
  CHECK(worst <= 0.01);
  CHECK(sim.energy().conversion > 0);
  // the step: no more than that of the smallest particle on one rigid contact, 2/√(k_n A / m)
  const auto& p = sim.particles();
  Index smallest = 0;
  for (Index i = 1; i < p.size(); ++i)
    if (p.radius()[std::size_t(i)] < p.radius()[std::size_t(smallest)]) smallest = i;
  const Real r = p.radius()[std::size_t(smallest)], m = p.mass()[std::size_t(smallest)];
  const Real single = 2 / std::sqrt(prm.normal_stiffness * contact::contact_area<2>(r, 1) / m);
  CHECK(sim.stable_time_step().dt <= single);
  CHECK(sim.stable_step_set_by_contacts());
}

TEST_CASE("evolved model in 3D: a spinning Tet4 block bursting into spheres keeps its mass, momentum and angular momentum",
          "[validation][conversion][3d]") {
  // 4 × 4 × 4 cells of six tetrahedra (384 Tet4, 2 cm), flying at 1 m/s, spinning at 20 rad/s
  // and expanding at 20 /s: the release waves from the free faces make the tension uneven, the
  // tetrahedra reach their tensile limit over some hundred steps and become spheres, which then
  // touch each other and the blocks left. No external force: what the body had it keeps.
  const Real L = 0.02;
  using Sim = Simulator<3, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<3>, InscribedParticle>;
  Sim sim(structured_box(Vec<3>(L, L, L), 4, 4, 4, CellShape::tet));
  auto rock = test::seed_rock();
  rock.tensile_strain_limit = 1e-4;
  sim.set_material("body", MohrCoulombSoftening(rock));
  contact::LinearSpringMohrCoulomb<3>::Parameters prm;
  prm.normal_stiffness = 2e13;
  prm.shear_stiffness = 8e12;
  prm.friction_angle = 40;
  sim.set_contact_law(contact::LinearSpringMohrCoulomb<3>(prm));
  const Vec<3> centre = Vec<3>::Constant(L / 2), v0(1, -0.5, 0.25), omega(5, 20, -10);
  sim.set_initial_velocity([&](const Vec<3>& X) { return Vec<3>(v0 + omega.cross(X - centre) + 20 * (X - centre)); });
  sim.use_automatic_time_step(0.5);
  NumericalChecks checks;
  checks.energy_tolerance = 0.01;
  sim.set_checks(checks);
  sim.prepare();
  struct Totals {
    Real mass = 0;
    Vec<3> momentum = Vec<3>::Zero(), angular = Vec<3>::Zero();
  };
  auto totals = [&] {
    Totals t;
    for (Index n = 0; n < sim.mesh().n_nodes(); ++n) {
      const Real m = sim.nodal_mass(NodeId(n));
      t.mass += m;
      t.momentum += m * sim.velocity(NodeId(n));
      t.angular += m * sim.position(NodeId(n)).cross(sim.velocity(NodeId(n)));
    }
    const auto& ps = sim.particles();
    for (Index i = 0; i < ps.size(); ++i) {
      const auto p = ps[ParticleId(i)];
      t.mass += p.mass();
      t.momentum += p.mass() * p.velocity();
      t.angular += p.mass() * p.position().cross(p.velocity()) +
                   p.inertia() * Eigen::Map<const Vec<3>>(ps.angular_velocities().data() + 3 * i);
    }
    return t;
  };
  const Totals before = totals();
  Real worst = 0;
  Index most_contacts = 0;
  while (sim.step_count() < 3000) {
    sim.request_energy();
    for (int i = 0; i < 50; ++i) {
      sim.step();
      most_contacts = std::max(most_contacts, sim.n_contacts());
    }
    worst = std::max(worst, sim.energy().balance_error());
  }
  const Totals after = totals();
  WARN(fmt::format("{} of 384 tetrahedra converted in {} steps, at most {} contacts; worst balance error {:.3g}; "
                   "momentum change {:.3g} of {:.3g}, angular momentum change {:.3g} of {:.3g}",
                   sim.n_converted(), sim.step_count(), most_contacts, worst, (after.momentum - before.momentum).norm(),
                   before.momentum.norm(), (after.angular - before.angular).norm(), before.angular.norm()));
  CHECK(sim.n_converted() >= 40);
  CHECK(sim.n_converted() < 384);  // blocks are left for the spheres to touch
  CHECK(most_contacts > 0);
  CHECK(sim.n_particles() == sim.n_converted());
  CHECK(after.mass == Approx(before.mass).epsilon(1e-13));
  CHECK((after.momentum - before.momentum).norm() <= 1e-12 * before.momentum.norm());
  // the conversion hands the angular momentum over exactly; the contacts' forces (sphere centre
  // against the facet's point) balance it to the order of the step's rotation
  CHECK((after.angular - before.angular).norm() <= 1e-6 * before.angular.norm());
  CHECK(worst <= 0.01);
}
