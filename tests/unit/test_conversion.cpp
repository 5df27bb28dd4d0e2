// The conversion rules `none` and `delete`: which elements reach their limit, what leaves with a
// deleted element (mass, force, energy), and the same bits for 1 and 2 threads.
#include "femdem/femdem.hpp"
#include "support_rock.hpp"

#include <catch2/catch.hpp>

#include <cstring>

using namespace femdem;

namespace {
MohrCoulombSoftening rock(Real shear_limit) {
  auto p = test::seed_rock();
  p.shear_strain_limit = shear_limit;
  return MohrCoulombSoftening(p);
}

/// The seed's rock that does not soften (C stays C0) but still reaches its limit at e^ps = 1e-3:
/// at the limit it carries the full UCS, so its strain energy is large and steady.
MohrCoulombSoftening perfectly_plastic_rock() {
  auto p = test::seed_rock();
  p.shear_strain_limit = 1e-3;
  p.cohesion_table = PiecewiseLinear({{0.0, 3e6}, {1.0, 3e6}}, "cohesion_table");
  return MohrCoulombSoftening(p);
}

/// Two 1 cm Quad4 side by side: "strong" (the seed's rock) on the left, "weak" on the right.
Mesh<2> two_quads() {
  MeshBuilder<2> b;
  const Real h = 0.01;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) b.add_node(Vec<2>(i * h, j * h));
  b.add_to_group("strong", b.add_element<Quad4>({NodeId(0), NodeId(1), NodeId(4), NodeId(3)}));
  b.add_to_group("weak", b.add_element<Quad4>({NodeId(1), NodeId(2), NodeId(5), NodeId(4)}));
  for (int n : {0, 1, 2}) b.add_node_to_group("bottom", NodeId(n));
  for (int n : {3, 4, 5}) b.add_node_to_group("top", NodeId(n));
  for (int n : {0, 3}) b.add_node_to_group("left", NodeId(n));
  return b.build(false);
}

template <class Rule>
Simulator<2, MohrCoulombSoftening, NoContact, Rule> compressed_pair(const MohrCoulombSoftening& weak) {
  Simulator<2, MohrCoulombSoftening, NoContact, Rule> sim{two_quads()};
  sim.set_material("strong", rock(0.01));
  sim.set_material("weak", weak);
  sim.fix("bottom", Axis::y);
  sim.fix("left", Axis::x);
  sim.prescribe_velocity("top", Axis::y, -2e-3, 2e-4);
  sim.set_damping(LocalDamping{0.8});
  sim.use_automatic_time_step(0.9);
  return sim;
}
}  // namespace

TEST_CASE("delete: the element at its limit leaves with its mass, its force and its energy", "[unit][conversion]") {
  const MohrCoulombSoftening weak = perfectly_plastic_rock();
  auto sim = compressed_pair<DeleteElement>(weak);
  sim.prepare();
  const Real mass_before = [&] {
    Real m = 0;
    for (Index i = 0; i < 6; ++i) m += sim.nodal_mass(NodeId(i));
    return m;
  }();
  CHECK(mass_before == Approx(2 * 2700 * 1e-4).epsilon(1e-12));
  Real removed_energy = 0;
  while (sim.n_elements_alive() == 2 && sim.time() < 0.01) {
    // ½ σ:C⁻¹:σ of the weak element (uniform stress) before each step
    removed_energy = weak.strain_energy_density(Voigt<2>(sim.element_stress(ElementId(1))), {}) * 1e-4;
    for (Index n : {1, 2, 4, 5}) removed_energy += 0.5 * (2700 * 1e-4 / 4) * sim.velocity(NodeId(n)).squaredNorm();
    sim.request_energy();
    sim.step();
  }
  REQUIRE(sim.n_elements_alive() == 1);
  CHECK(sim.n_converted() == 1);
  CHECK(sim.n_reached_limit() == 1);
  CHECK(!sim.mesh().alive(ElementId(1)));
  // the removed element takes its strain energy (and its nodes' kinetic share) along
  WARN("conversion energy " << sim.energy().conversion << " J, expected " << removed_energy);
  // (the estimate is one step old: the element sits on the yield surface, its stress is steady)
  CHECK(sim.energy().conversion == Approx(removed_energy).epsilon(1e-3));
  CHECK(sim.energy().conversion > 0.1 * sim.energy().strain);  // a share the balance check would see
  CHECK(sim.energy().balance_error() < 1e-3);
  Real mass_after = 0;
  for (Index i = 0; i < 6; ++i) mass_after += sim.nodal_mass(NodeId(i));
  CHECK(mass_after == Approx(2700 * 1e-4).epsilon(1e-12));
  // the nodes that belonged to the removed element only are left with no mass and stop
  for (Index i : {2, 5}) {
    CHECK(sim.nodal_mass(NodeId(i)) == 0);
    CHECK(sim.velocity(NodeId(i)).norm() == 0);
  }
  for (int n = 0; n < 2000; ++n) sim.step();
  sim.request_energy();
  sim.step();
  CHECK(sim.energy().balance_error() < 1e-3);
}

TEST_CASE("none: the element at its limit stays with its residual strength", "[unit][conversion]") {
  auto sim = compressed_pair<NoConversion>(rock(1e-3));
  sim.run_until(0.01);
  CHECK(sim.n_elements_alive() == 2);
  CHECK(sim.n_converted() == 0);
  CHECK(sim.n_reached_limit() == 1);
  CHECK(sim.element_reached_limit(ElementId(1)));
  CHECK(!sim.element_reached_limit(ElementId(0)));
  CHECK(sim.element_state_field(ElementId(1), 2) == 0);  // its cohesion is gone
}

TEST_CASE("delete: many removals give the same bits for 1 and 2 threads", "[unit][conversion][determinism]") {
  auto run = [](int threads) {
    SimulatorOptions<2> opt;
    opt.threads = threads;
    Simulator<2, MohrCoulombSoftening, NoContact, DeleteElement> sim{
        structured_rectangle(Vec<2>(0.05, 0.1), 10, 20, CellShape::triangle), opt};
    sim.set_material("body", rock(2e-3));
    sim.fix("ymin", {Axis::x, Axis::y});
    sim.prescribe_velocity("ymax", Axis::y, -0.05, 1e-4);
    sim.set_damping(LocalDamping{0.8});
    sim.use_automatic_time_step(0.9);
    sim.run_until(0.004);
    return std::tuple{std::vector<Real>(sim.positions().begin(), sim.positions().end()), sim.n_converted(), sim.energy()};
  };
  const auto [x1, n1, e1] = run(1);
  const auto [x2, n2, e2] = run(2);
  WARN(n1 << " elements deleted; balance error " << e1.balance_error());
  CHECK(n1 > 10);
  CHECK(n1 == n2);
  REQUIRE(x1.size() == x2.size());
  CHECK(std::memcmp(x1.data(), x2.data(), x1.size() * sizeof(Real)) == 0);
  CHECK(e1.conversion == e2.conversion);
  CHECK(e1.balance_error() < 0.01);
}
