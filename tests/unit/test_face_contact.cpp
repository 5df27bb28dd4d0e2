// Contact between the block's own faces (contact/face_contact.hpp): two halves of a plate cut by
// a crack across its width. Pressed together, the crack carries the pressure with the penalty's
// overlap p / k_n; sheared, it sticks with the slip τ / k_s below μ p and slides with the
// acceleration (τ − μ p) W / M above it; an impact conserves momentum exactly and the ledger
// balances; a sharp wedge never touches itself; every close pair is a candidate (brute force).
#include "femdem/femdem.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace femdem;

namespace {

using Law = contact::LinearSpringMohrCoulomb<2>;
using Sim = Simulator<2, LinearElastic, Law>;

constexpr Real width = 0.1, height = 0.1;
constexpr Real density = 2700, young = 30e9, poisson = 0.25;

/// 10 × 10 quads of 1 cm cut along y = crack_y from side to side: two blocks whose faces touch.
Mesh<2> cut_plate(Real crack_y) {
  return cut_along_cracks(structured_rectangle(Vec<2>(width, height), 10, 10, CellShape::quad),
                          {{Vec<2>(0, crack_y), Vec<2>(width, crack_y), "test"}});
}

Law law(Real kn, Real ks, Real friction_angle) {
  Law::Parameters prm;
  prm.normal_stiffness = kn;
  prm.shear_stiffness = ks;
  prm.friction_angle = friction_angle;
  return Law(prm);
}

/// Whether each node belongs to the upper block (an element above the crack).
std::vector<bool> upper_nodes(const Mesh<2>& m, Real crack_y) {
  std::vector<bool> up(std::size_t(m.n_nodes()), false);
  for (Index e = 0; e < m.n_elements(); ++e) {
    const auto nodes = m.element_nodes(ElementId(e));
    Real y = 0;
    for (NodeId n : nodes) y += m.reference_position(n).y() / Real(nodes.size());
    if (y > crack_y)
      for (NodeId n : nodes) up[std::size_t(n.value)] = true;
  }
  return up;
}

/// The pairs of coincident nodes on the crack: (upper copy, lower copy).
std::vector<std::pair<Index, Index>> crack_pairs(const Mesh<2>& m, Real crack_y) {
  const auto up = upper_nodes(m, crack_y);
  std::vector<std::pair<Index, Index>> pairs;
  for (Index a = 0; a < m.n_nodes(); ++a)
    for (Index b = 0; b < m.n_nodes(); ++b)
      if (up[std::size_t(a)] && !up[std::size_t(b)] &&
          (m.reference_position(NodeId(a)) - m.reference_position(NodeId(b))).norm() < 1e-12)
        pairs.emplace_back(a, b);
  std::sort(pairs.begin(), pairs.end(), [&](const auto& p, const auto& q) {
    return m.reference_position(NodeId(p.first)).x() < m.reference_position(NodeId(q.first)).x();
  });
  return pairs;
}

/// The mean over the crack of a quantity of its node pairs (x ascending): each pair stands for
/// its half of the edges on either side (the trapezoid rule), as the contact areas do.
template <class F>
Real mean_along_crack(const Sim& sim, const std::vector<std::pair<Index, Index>>& pairs, F&& f) {
  Real sum = 0, weights = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const Real w = i == 0 || i + 1 == pairs.size() ? 0.5 : 1;
    sum += w * f(sim.position(NodeId(pairs[i].first)), sim.position(NodeId(pairs[i].second)));
    weights += w;
  }
  return sum / weights;
}

/// Σ m v over the nodes of one block (x and y).
Vec<2> momentum(const Sim& sim, const std::vector<bool>& up, bool upper) {
  Vec<2> p = Vec<2>::Zero();
  for (Index n = 0; n < sim.mesh().n_nodes(); ++n)
    if (up[std::size_t(n)] == upper) p += sim.nodal_mass(NodeId(n)) * sim.velocity(NodeId(n));
  return p;
}

/// Brute force: every (boundary node, facet) pair whose node lies over the facet within half
/// the skin of its plane is a candidate of the face contact's lists.
bool close_pairs_are_candidates(const Sim& sim) {
  const auto* faces = sim.face_contact();
  const auto& facets = sim.block_boundary().facets();
  std::vector<Real> x(std::size_t(sim.mesh().n_nodes()) * 2);
  for (Index n = 0; n < sim.mesh().n_nodes(); ++n)
    for (int k = 0; k < 2; ++k) x[std::size_t(n) * 2 + k] = sim.position(NodeId(n))[k];
  const std::vector<Index>& boundary_nodes = sim.block_boundary().nodes();
  for (std::size_t s = 0; s < boundary_nodes.size(); ++s) {
    const Index n = boundary_nodes[s];
    const Vec<2> xn = sim.position(NodeId(n));
    for (std::size_t f = 0; f < facets.size(); ++f) {
      if (contact::detail::facet_has(facets[f], n)) continue;
      const auto p = contact::detail::project_on_facet<2>(facets[f], xn, x);
      if (!p.on_facet || std::abs(p.gap) > 0.5 * faces->skin()) continue;
      const contact::CandidatePair c{Index(s), Index(f)};
      if (!std::binary_search(faces->candidates().begin(), faces->candidates().end(), c)) return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("face contact: a crack pressed shut carries the pressure with overlap p / k_n", "[unit][face_contact]") {
  constexpr Real crack_y = 0.05;
  constexpr Real p = 1e6, kn = 1e12;
  auto run = [&](bool faces, auto&& inspect) {
    Sim sim(cut_plate(crack_y));
    sim.set_material("body", LinearElastic(density, young, poisson));
    sim.set_contact_law(law(kn, 0, 0));  // frictionless: the overlap alone carries the load
    sim.set_face_contact(faces);
    sim.fix("bottom", {Axis::x, Axis::y});
    sim.apply_traction("top", Vec<2>(0, -p), 2e-4);
    sim.set_damping(LocalDamping{0.8});
    sim.run_until(4e-3);
    inspect(sim);
  };
  run(true, [&](const Sim& sim) {
    const auto pairs = crack_pairs(sim.mesh(), crack_y);
    REQUIRE(pairs.size() == 11);
    // the blocks spread differently (ν), so at each end one corner node overhangs the other face
    // by a few 1e-5 of a facet: within the facets' margin it still touches, both faces' nodes
    // carry the load to the ends, and the crack closes by p / k_n along its length (the ends
    // closed 1.42 p / k_n before the margin, when only one node of each end pair touched)
    Real interior = 0, worst = 0, worst_end = 0;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const auto [u, l] = pairs[i];
      const Real ratio = (sim.position(NodeId(l)).y() - sim.position(NodeId(u)).y()) / (p / kn);
      const bool end = i == 0 || i + 1 == pairs.size();
      if (!end) interior += ratio / Real(pairs.size() - 2);
      (end ? worst_end : worst) = std::max(end ? worst_end : worst, std::abs(ratio - 1));
    }
    CHECK(interior == Approx(1).epsilon(0.01));
    CHECK(worst < 0.02);
    CHECK(worst_end < 0.04);
    // the upper block is held up by the crack alone: the bottom takes the whole load
    Real reaction = 0;
    for (NodeId n : sim.mesh().group("bottom").nodes) reaction += sim.reaction(n).y();
    CHECK(reaction == Approx(p * width).epsilon(1e-3));
    // both faces' nodes, the overhanging corners included
    CHECK(sim.face_contact()->size() == 2 * 11);
    CHECK(sim.energy().balance_error() < 1e-2);
  });
  // without face contact the upper block falls through the lower one
  run(false, [&](const Sim& sim) {
    CHECK(sim.face_contact() == nullptr);
    const auto [u, l] = crack_pairs(sim.mesh(), crack_y)[5];
    CHECK(sim.position(NodeId(l)).y() - sim.position(NodeId(u)).y() > 1000 * p / kn);
  });
}

TEST_CASE("face contact: a crack sticks with slip tau / k_s below mu p and slides above it", "[unit][face_contact]") {
  constexpr Real crack_y = 0.08;
  constexpr Real p = 1e6, kn = 1e12, ks = 4e11, phi = 30;
  const Real mu = std::tan(phi * std::numbers::pi / 180);
  constexpr Real t_slide = 4e-3, t_end = 5e-3;
  const Real tau_stick = 0.4 * mu * p, tau_slide = 1.5 * mu * p;
  Sim sim(cut_plate(crack_y));
  sim.set_material("body", LinearElastic(density, young, poisson));
  sim.set_contact_law(law(kn, ks, phi));
  sim.set_face_contact(true);
  sim.fix("bottom", {Axis::x, Axis::y});
  sim.apply_traction("top", [&](Real t, const Vec<2>&) {
    const Real ramp = std::min<Real>(1, t / 2e-4);
    return Vec<2>(t < t_slide ? ramp * tau_stick : tau_slide, -ramp * p);
  });
  sim.set_damping(LocalDamping{0.8});
  sim.run_until(t_slide - 1e-9);
  const auto pairs = crack_pairs(sim.mesh(), crack_y);
  const auto up = upper_nodes(sim.mesh(), crack_y);
  // the crack's springs hold the whole shear force, every one below its friction limit; the shear
  // lag makes the slip larger mid-crack and smaller at the ends, about τ / k_s on the mean
  Real shear = 0;
  bool sticking = true;
  for (const auto& c : sim.face_contact()->contacts()) {
    shear += (up[std::size_t(c.node)] ? 1 : -1) * c.force.x();
    sticking = sticking && std::abs(c.force.x()) < 0.99 * mu * std::abs(c.force.y());
  }
  CHECK(shear == Approx(-tau_stick * width).epsilon(1e-3));
  CHECK(sticking);
  const Real slip = mean_along_crack(sim, pairs, [&](const Vec<2>& u, const Vec<2>& l) { return u.x() - l.x(); });
  CHECK(slip == Approx(tau_stick / ks).epsilon(0.05));
  CHECK(close_pairs_are_candidates(sim));
  // above μ p the upper block slides: its momentum grows at (τ − μ p) W (undamped from here)
  sim.set_damping(NoDamping{});
  sim.run_until(t_slide + 2e-4);  // the stick-to-slip transition
  const Real t1 = sim.time();
  const Real p1 = momentum(sim, up, true).x();
  bool lists_ok = true;
  while (sim.time() < t_end) {
    sim.step();
    if (sim.step_count() % 50 == 0) lists_ok = lists_ok && close_pairs_are_candidates(sim);
  }
  const Real rate = (momentum(sim, up, true).x() - p1) / (sim.time() - t1);
  CHECK(rate == Approx((tau_slide - mu * p) * width).epsilon(0.03));
  CHECK(lists_ok);
  CHECK(sim.face_contact()->n_builds() > 2);  // it slid far enough to rebuild
  // the particles' detector, with no particle to place, built its empty lists once however the
  // blocks moved (it had rebuilt them at every step: its skin is set by the first particles)
  CHECK(sim.contact_detector().n_builds() == 1);
  CHECK(sim.energy().friction > 0);
  CHECK(sim.energy().balance_error() < 1e-2);
}

TEST_CASE("face contact: an impact across a crack conserves momentum and energy", "[unit][face_contact]") {
  constexpr Real crack_y = 0.05;
  constexpr Real v0 = 0.5, kn = 1e12;
  Sim sim(cut_plate(crack_y));
  sim.set_material("body", LinearElastic(density, young, poisson));
  sim.set_contact_law(law(kn, 4e11, 30));
  sim.set_face_contact(true);
  // the upper block moves down onto the lower one at rest (the crack face's nodes start at rest)
  sim.set_initial_velocity([&](const Vec<2>& X) { return Vec<2>(0, X.y() > crack_y + 1e-9 ? -v0 : 0); });
  sim.set_damping(NoDamping{});
  sim.prepare();
  const auto up = upper_nodes(sim.mesh(), crack_y);
  const Vec<2> p0 = momentum(sim, up, true) + momentum(sim, up, false);
  Real worst = 0;
  while (sim.time() < 1e-4) {
    sim.step();
    worst = std::max(worst, (momentum(sim, up, true) + momentum(sim, up, false) - p0).norm());
  }
  CHECK(worst <= 1e-12 * p0.norm());
  // the lower block was pushed down: momentum went across the crack
  CHECK(momentum(sim, up, false).y() < 0.5 * p0.y());
  sim.request_energy();
  sim.step();
  CHECK(sim.energy().balance_error() < 1e-3);
}

TEST_CASE("face contact: a sharp wedge never touches itself", "[unit][face_contact]") {
  // a 1 m long wedge, 4 mm thick at its blunt end, 9.4 cm at the other (a 5° taper); the thick
  // end is held and the top pressed down: its sides meet only at the corners
  auto wedge = [] {
    return structured_rectangle(Vec<2>(1, 1), 16, 4, CellShape::triangle, Vec<2>::Zero(), [](const Vec<2>& X) {
      return Vec<2>(X.x(), (X.y() - 0.5) * (0.004 + 0.09 * X.x()));
    });
  };
  std::vector<Vec<2>> positions[2];
  Index touching[2] = {0, 0}, excluded = 0;
  Real dt = 0, bent = 0;
  for (int faces : {1, 0}) {
    Sim sim(wedge());
    sim.set_material("body", LinearElastic(density, young, poisson));
    sim.set_contact_law(law(1e12, 4e11, 30));
    sim.set_face_contact(faces == 1);
    sim.fix("right", {Axis::x, Axis::y});
    sim.apply_traction("top", Vec<2>(0, -2e4), 1e-3);
    sim.set_damping(LocalDamping{0.8});
    sim.prepare();
    if (dt == 0) dt = 0.5 * sim.stable_time_step().dt;  // the same steps for both runs
    sim.set_time_step(dt);
    while (sim.time() < 5e-3) {
      sim.step();
      touching[faces] = std::max(touching[faces], sim.n_contacts());
    }
    for (Index n = 0; n < sim.mesh().n_nodes(); ++n) {
      positions[faces].push_back(sim.position(NodeId(n)));
      bent = std::max(bent, sim.displacement(NodeId(n)).norm());
    }
    if (faces == 1) excluded = sim.face_contact()->n_excluded();
  }
  CHECK(touching[1] == 0);
  CHECK(touching[0] == 0);
  // the pairs at the thin end were judged (a node behind the other side's plane) and left out
  CHECK(excluded > 0);
  CHECK(positions[1] == positions[0]);  // the same bits: face contact added no force
  CHECK(bent > 1e-3);                   // it did bend
}

TEST_CASE("face contact: two cubes pressed together in 3D (quadrilateral faces)", "[unit][face_contact]") {
  // two 1 cm Hex8 stacked with separate nodes at z = 1 cm; the lower one's base held, the upper
  // one's top pressed. ν = 0: the faces stay coincident, so each node sits at the other face's
  // corner and all eight touch
  constexpr Real a = 0.01, p = 1e6, kn = 1e12;
  MeshBuilder<3> b;
  std::vector<NodeId> n;
  for (int block = 0; block < 2; ++block)
    for (int layer = 0; layer < 2; ++layer)
      for (const auto& [x, y] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}})
        n.push_back(b.add_node(Vec<3>(x * a, y * a, (block + layer) * a)));
  for (int block = 0; block < 2; ++block) {
    std::array<NodeId, 8> e;
    for (int k = 0; k < 8; ++k) e[std::size_t(k)] = n[std::size_t(8 * block + k)];
    b.add_to_group("body", b.add_element<Hex8>(e));
  }
  for (int k = 0; k < 4; ++k) b.add_node_to_group("bottom", n[std::size_t(k)]);
  b.add_facet_to_group("top", {n[12], n[13], n[14], n[15]});
  using Sim3 = Simulator<3, LinearElastic, contact::LinearSpringMohrCoulomb<3>>;
  Sim3 sim(b.build(false));
  sim.set_material("body", LinearElastic(density, young, 0));
  contact::LinearSpringMohrCoulomb<3>::Parameters prm;
  prm.normal_stiffness = kn;
  sim.set_contact_law(contact::LinearSpringMohrCoulomb<3>(prm));
  sim.set_face_contact(true);
  sim.fix("bottom", {Axis::x, Axis::y, Axis::z});
  sim.apply_traction("top", Vec<3>(0, 0, -p), 2e-5);
  sim.set_damping(LocalDamping{0.8});
  sim.run_until(4e-4);
  REQUIRE(sim.face_contact()->size() == 8);
  for (int k = 0; k < 4; ++k) {  // lower block's top node 4 + k against the upper block's base node 8 + k
    const Real overlap = sim.position(n[std::size_t(4 + k)]).z() - sim.position(n[std::size_t(8 + k)]).z();
    CHECK(overlap == Approx(p / kn).epsilon(0.005));
  }
  Real reaction = 0;
  for (int k = 0; k < 4; ++k) reaction += sim.reaction(n[std::size_t(k)]).z();
  CHECK(reaction == Approx(p * a * a).epsilon(1e-3));
}
