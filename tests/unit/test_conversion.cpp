// The conversion rules `none` and `delete`: which elements reach their limit, what leaves with a
// deleted element (mass, force, energy), and the same bits for 1 and 2 threads.
#include "femdem/femdem.hpp"
#include "support_rock.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <numbers>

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

namespace {
/// A 10 cm block, every boundary node held, under a uniform initial stress (in equilibrium, at
/// rest): removing its middle element is the only thing that happens. 2D: 10 × 10 × 2 Tri3;
/// 3D: 3 × 3 × 3 Hex8.
template <int Dim, class Rule = DeleteElement>
struct PrestressedBlock {
  static constexpr Real size = 0.1;
  Simulator<Dim, MohrCoulombSoftening, NoContact, Rule> sim;
  ElementId middle{-1};
  static Mesh<Dim> grid() {
    if constexpr (Dim == 2) return structured_rectangle(Vec<2>(size, size), 10, 10, CellShape::triangle);
    else return structured_box(Vec<3>(size, size, size), 3, 3, 3);
  }
  explicit PrestressedBlock(Real release_time) : sim(grid()) {
    sim.set_material("body", MohrCoulombSoftening::elastic(2700, 30e9, 0.25));
    hold("boundary");
    Voigt<Dim> s = Voigt<Dim>::Zero();
    if constexpr (Dim == 2) s << -10e6, -20e6, -7.5e6, 3e6;
    else s << -10e6, -20e6, -15e6, 3e6, -2e6, 1e6;
    sim.set_initial_stress("body", s);
    sim.set_release_time(release_time);
    const Vec<Dim> centre = Vec<Dim>::Constant(size / 2);
    Real best = infinity;
    for (Index e = 0; e < sim.mesh().n_elements(); ++e) {
      Vec<Dim> c = Vec<Dim>::Zero();
      const auto nodes = sim.mesh().element_nodes(ElementId(e));
      for (NodeId n : nodes) c += sim.mesh().reference_position(n) / Real(nodes.size());
      if ((c - centre).norm() < best) best = (c - centre).norm(), middle = ElementId(e);
    }
  }
  void hold(std::string_view group) {
    for (int k = 0; k < Dim; ++k) sim.fix(group, Axis(k));
  }
};

/// Every node held: nothing moves, the reactions are the internal forces, so they show the
/// released forces exactly: R(t) = R_after + (1 − t / T)(R_before − R_after) until T.
template <int Dim>
void check_linear_release() {
  const Real T = 1e-4, dt = 1e-6;
  PrestressedBlock<Dim> held(T), at_once(0);
  for (auto* b : {&held, &at_once}) {
    b->hold("body");
    b->sim.set_time_step(dt);
    b->sim.prepare();
  }
  const std::vector<NodeId> nodes = held.sim.mesh().element_nodes(held.middle);
  std::vector<Vec<Dim>> before;
  for (NodeId n : nodes) before.push_back(held.sim.reaction(n));
  held.sim.convert_elements({held.middle});
  at_once.sim.convert_elements({at_once.middle});
  at_once.sim.step();
  held.sim.step();  // this step's reactions are those of t = 0: the forces still whole
  for (std::size_t a = 0; a < nodes.size(); ++a) CHECK((held.sim.reaction(nodes[a]) - before[a]).norm() < 1e-9 * before[a].norm() + 1e-6);
  CHECK(held.sim.n_releasing() == 1);
  // an interior node: the element's share was its only unbalanced force, so R_before − R_after
  // is that share (≈ σ h^(Dim−1), kN), and R_after that of the instantaneous removal
  Real largest_change = 0;
  for (int k = 1; k <= 150; ++k) {
    at_once.sim.step();
    held.sim.step();
    const Real t = k * dt;  // the time these reactions belong to
    const Real scale = std::max<Real>(0, 1 - t / T);
    for (std::size_t a = 0; a < nodes.size(); ++a) {
      const Vec<Dim> after = at_once.sim.reaction(nodes[a]);
      const Vec<Dim> expected = after + scale * (before[a] - after);
      largest_change = std::max(largest_change, (before[a] - after).norm());
      CHECK((held.sim.reaction(nodes[a]) - expected).norm() < 1e-9 * (before[a] - after).norm());
    }
  }
  CHECK(largest_change > 1e3);  // the element's forces are of the order σ h^(Dim−1): a change to see
  CHECK(held.sim.n_releasing() == 0);  // done after T
  held.sim.request_energy();
  held.sim.step();
  CHECK(held.sim.energy().conversion > 0);  // the element's strain energy left with it
  CHECK(held.sim.energy().balance_error() < 1e-12);
}
}  // namespace

TEST_CASE("release_time: a converted element's forces fall linearly to zero on its nodes", "[unit][conversion]") {
  SECTION("2D, Tri3") { check_linear_release<2>(); }
  SECTION("3D, Hex8") { check_linear_release<3>(); }
}

TEST_CASE("release_time: a slow release leaves the neighbours quasi-static, the ledger balanced", "[unit][conversion]") {
  // Undamped, the boundary held, the middle element removed. At once, the release is a step
  // load: the block rings with the vibration energy E = 2 <KE> (time average, linear and
  // undamped). Released linearly over T, each mode of frequency ω is excited by the factor
  // |2 sin(ωT/2) / (ωT)| ≤ 2 / (ωT) of the step, so KE ≤ (2 / (ω₁ T))² E at all times after, with
  // ω₁ the lowest mode: above the fixed square membrane's π √2 c_s / L (the elastic energy
  // μ|∇u|² + (λ + μ)(div u)² of a held body is at least the membrane's); 0.9 of it for the mesh.
  const Real cs = std::sqrt(30e9 / 2.5 / 2700), omega1 = 0.9 * std::numbers::pi * std::sqrt(2.0) * cs / 0.1;
  const Real period = 2 * std::numbers::pi / omega1, T = 20 * period;
  auto ring = [&](Real release_time, Real& mean_kinetic) {
    PrestressedBlock<2> b(release_time);
    b.sim.use_automatic_time_step(0.9);
    b.sim.convert_elements({b.middle});
    Real largest = 0, sum = 0;
    Index n = 0;
    while (b.sim.time() < 2 * T) {
      b.sim.step();
      largest = std::max(largest, b.sim.energy().kinetic);
      if (b.sim.time() > T) sum += b.sim.energy().kinetic, ++n;
    }
    mean_kinetic = sum / Real(n);
    b.sim.request_energy();
    b.sim.step();
    // (at once, the ledger's sampled strain energy misses a little of the ringing: 7.7e-4)
    CHECK(b.sim.energy().balance_error() < (release_time > 0 ? 1e-5 : 2e-3));
    CHECK(b.sim.energy().conversion > 0);
    return largest;
  };
  Real mean_at_once = 0, mean_released = 0;
  const Real at_once = ring(0, mean_at_once);
  const Real released = ring(T, mean_released);
  const Real bound = std::pow(2 / (omega1 * T), 2) * 2 * mean_at_once;
  WARN("largest kinetic energy: " << at_once << " J at once, " << released << " J released over " << T
                                  << " s; bound " << bound << " J");
  CHECK(at_once > 0.5 * 2 * mean_at_once);  // (a step load's ringing reaches its energy)
  CHECK(released < bound);
}
