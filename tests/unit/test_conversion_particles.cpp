// FEM → DEM conversion: the seed's inscribed particle and the particle cluster. Radii against hand
// computations, what the particles inherit (mass, momentum, angular momentum exactly; kinetic
// energy never more than the element's), and a converted element's particle at rest in its void.
#include "femdem/femdem.hpp"
#include "support_rock.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace femdem;

namespace {

template <ElementShape S, int Dim>
Eigen::Matrix<Real, S::n_nodes, 1> masses_of(const conversion::Corners<S, Dim>& xe, Real density = 2700) {
  return fem::lumped_mass<S, Dim>(xe, density, 1);
}

template <class Rule, ElementShape S, int Dim>
std::vector<ParticleSeed<Dim>> seeds_of(const conversion::Corners<S, Dim>& xe) {
  std::vector<ParticleSeed<Dim>> out;
  Rule::template seeds<S, Dim>(xe, masses_of<S, Dim>(xe), out);
  return out;
}

contact::LinearSpringMohrCoulomb<2> rock_contact() {
  contact::LinearSpringMohrCoulomb<2>::Parameters prm;
  prm.normal_stiffness = 1e13;
  prm.shear_stiffness = 4e12;
  prm.friction_angle = 30;
  return contact::LinearSpringMohrCoulomb<2>(prm);
}

}  // namespace

TEST_CASE("inscribed particle: centroid and radius as computed by hand", "[unit][conversion]") {
  SECTION("triangle (0,0) (4,0) (0,3): centroid (4/3, 1), nearest side the hypotenuse at 0.8") {
    conversion::Corners<Tri3, 2> xe;
    xe << 0, 4, 0, 0, 0, 3;
    const auto s = seeds_of<InscribedParticle, Tri3, 2>(xe);
    REQUIRE(s.size() == 1);
    CHECK(s[0].centre.x() == Approx(4.0 / 3).epsilon(1e-14));
    CHECK(s[0].centre.y() == Approx(1.0).epsilon(1e-14));
    // sides y = 0 (distance 1), x = 0 (4/3), 3x + 4y = 12 (|3·4/3 + 4 − 12| / 5 = 0.8)
    CHECK(s[0].radius == Approx(0.8).epsilon(2e-9));  // less the clearance, 1e-9
    CHECK(s[0].mass == Approx(2700 * 6.0).epsilon(1e-14));
    // Σ m_a |x_a − c|² with m_a = m/3: (16/9 + 1) + (64/9 + 1) + (16/9 + 4) = 50/3 → m 50/9
    CHECK(s[0].inertia == Approx(2700 * 6.0 * 50.0 / 9).epsilon(1e-13));
  }
  SECTION("quad: a trapezoid (0,0) (4,0) (3,2) (1,2): area centroid (2, 8/9), nearest side the bottom") {
    conversion::Corners<Quad4, 2> xe;
    xe << 0, 4, 3, 1, 0, 0, 2, 2;
    const auto s = seeds_of<InscribedParticle, Quad4, 2>(xe);
    REQUIRE(s.size() == 1);
    // centroid of a trapezoid with parallel sides a = 4 (y = 0), b = 2 (y = 2): y = h (a + 2b) / (3 (a + b)) = 8/9
    CHECK(s[0].centre.x() == Approx(2.0).epsilon(1e-14));
    CHECK(s[0].centre.y() == Approx(8.0 / 9).epsilon(1e-14));
    // to y = 0: 8/9; to y = 2: 10/9; to the slanted side 2x − y = 0: |4 − 8/9| / √5 = 1.3914
    CHECK(s[0].radius == Approx(8.0 / 9).epsilon(2e-9));
    CHECK(s[0].mass == Approx(2700 * 6.0).epsilon(1e-14));
  }
  SECTION("tet (0,0,0) (1,0,0) (0,1,0) (0,0,1): centroid (¼,¼,¼), nearest face x + y + z = 1 at ¼/√3") {
    conversion::Corners<Tet4, 3> xe;
    xe << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
    const auto s = seeds_of<InscribedParticle, Tet4, 3>(xe);
    REQUIRE(s.size() == 1);
    CHECK((s[0].centre - Vec<3>::Constant(0.25)).norm() < 1e-15);
    CHECK(s[0].radius == Approx(0.25 / std::sqrt(3.0)).epsilon(2e-9));
    CHECK(s[0].mass == Approx(2700.0 / 6).epsilon(1e-14));
    // lumped m/4 at each corner, d_a = x_a − c: Σ|d|² = 9/4, Σ d dᵀ = 1 − ¼ 𝟙𝟙ᵀ, so
    // J = m/4 (5/4 1 + ¼ 𝟙𝟙ᵀ): m/2 about (1,1,1), 5m/16 across it; the largest is m/2
    CHECK(s[0].inertia == Approx(2700.0 / 6 / 2).epsilon(1e-13));
  }
  SECTION("hex: a 2 × 1 × 0.5 box, radius 0.25 (half its smallest side)") {
    const Mesh<3> mesh = structured_box(Vec<3>(2, 1, 0.5), 1, 1, 1, CellShape::hex, Vec<3>(1, 2, 3));
    conversion::Corners<Hex8, 3> xe;
    for (int a = 0; a < 8; ++a) xe.col(a) = mesh.reference_position(NodeId(mesh.block<Hex8>().nodes(0)[a]));
    const auto s = seeds_of<InscribedParticle, Hex8, 3>(xe);
    REQUIRE(s.size() == 1);
    CHECK((s[0].centre - Vec<3>(2, 2.5, 3.25)).norm() < 1e-14);
    CHECK(s[0].radius == Approx(0.25).epsilon(2e-9));
    CHECK(s[0].mass == Approx(2700 * 1.0).epsilon(1e-14));
    // lumped m/8 at the corners (±1, ±½, ±¼): about x, J = m (½² + ¼²) = 0.3125 m (about y 1.0625 m, about z 1.25 m)
    CHECK(s[0].inertia == Approx(2700 * 1.25).epsilon(1e-13));
  }
}

TEST_CASE("particle cluster: one inscribed particle per centroid simplex, the element's mass", "[unit][conversion]") {
  SECTION("equilateral triangle: 3 equal particles, none overlapping, all inside") {
    conversion::Corners<Tri3, 2> xe;
    xe << 0, 1, 0.5, 0, 0, std::sqrt(3.0) / 2;
    const auto s = seeds_of<ParticleCluster, Tri3, 2>(xe);
    REQUIRE(s.size() == 3);
    Real m = 0;
    for (const auto& p : s) m += p.mass;
    CHECK(m == Approx(2700 * std::sqrt(3.0) / 4).epsilon(1e-14));
    // each sub-triangle (centroid, two corners) has sides 1, 1/√3, 1/√3 and area √3/12:
    // inradius = 2 A / perimeter = (√3/6) / (1 + 2/√3)
    for (const auto& p : s) CHECK(p.radius == Approx((std::sqrt(3.0) / 6) / (1 + 2 / std::sqrt(3.0))).epsilon(2e-9));
    for (std::size_t i = 0; i < s.size(); ++i)
      for (std::size_t j = i + 1; j < s.size(); ++j) CHECK((s[i].centre - s[j].centre).norm() >= s[i].radius + s[j].radius);
  }
  SECTION("a quad gives 4, a tet 4, a hex 12; masses sum to the element's") {
    conversion::Corners<Quad4, 2> q;
    q << 0, 2, 2, 0, 0, 0, 1, 1;
    CHECK(seeds_of<ParticleCluster, Quad4, 2>(q).size() == 4);
    conversion::Corners<Tet4, 3> t;
    t << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
    const auto st = seeds_of<ParticleCluster, Tet4, 3>(t);
    CHECK(st.size() == 4);
    Real m = 0;
    for (const auto& p : st) m += p.mass;
    CHECK(m == Approx(2700.0 / 6).epsilon(1e-14));
    const Mesh<3> mesh = structured_box(Vec<3>(1, 1, 1), 1, 1, 1);
    conversion::Corners<Hex8, 3> h;
    for (int a = 0; a < 8; ++a) h.col(a) = mesh.reference_position(NodeId(mesh.block<Hex8>().nodes(0)[a]));
    const auto sh = seeds_of<ParticleCluster, Hex8, 3>(h);
    CHECK(sh.size() == 12);
    m = 0;
    for (const auto& p : sh) m += p.mass;
    CHECK(m == Approx(2700.0).epsilon(1e-14));
  }
}

namespace {
/// Random nodal velocities on a distorted element: the particles' mass, momentum and angular
/// momentum about the origin against the nodes', and their kinetic energy.
template <class Rule, ElementShape S, int Dim>
void check_inheritance(const conversion::Corners<S, Dim>& xe, bool energy_bounded) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<Real> u(-1, 1);
  conversion::Corners<S, Dim> ve;
  for (int a = 0; a < S::n_nodes; ++a)
    for (int k = 0; k < Dim; ++k) ve(k, a) = u(rng);
  const auto m = masses_of<S, Dim>(xe);
  std::vector<ParticleSeed<Dim>> seeds;
  std::vector<InheritedParticle<Dim>> out;
  const Real kinetic = conversion::make_particles<Rule, S, Dim>(xe, ve, m, seeds, out);
  Real mass = 0, k_nodes = 0, k_parts = 0;
  Vec<Dim> p_nodes = Vec<Dim>::Zero(), p_parts = Vec<Dim>::Zero();
  Vec<3> L_nodes = Vec<3>::Zero(), L_parts = Vec<3>::Zero();
  auto lift = [](const Vec<Dim>& v) {
    Vec<3> r = Vec<3>::Zero();
    r.template head<Dim>() = v;
    return r;
  };
  for (int a = 0; a < S::n_nodes; ++a) {
    p_nodes += m[a] * ve.col(a);
    L_nodes += m[a] * lift(xe.col(a)).cross(lift(ve.col(a)));
    k_nodes += 0.5 * m[a] * ve.col(a).squaredNorm();
  }
  for (const auto& p : out) {
    mass += p.mass;
    p_parts += p.mass * p.velocity;
    Vec<3> spin = Vec<3>::Zero();
    if constexpr (Dim == 2) spin.z() = p.angular_velocity[0];
    else spin = p.angular_velocity;
    L_parts += p.mass * lift(p.position).cross(lift(p.velocity)) + p.inertia * spin;
    k_parts += 0.5 * p.mass * p.velocity.squaredNorm() + 0.5 * p.inertia * spin.squaredNorm();
  }
  CHECK(mass == Approx(m.sum()).epsilon(1e-14));
  CHECK((p_parts - p_nodes).norm() <= 1e-13 * p_nodes.norm());
  CHECK((L_parts - L_nodes).norm() <= 1e-12 * L_nodes.norm());
  CHECK(kinetic == Approx(k_parts).epsilon(1e-13));
  if (energy_bounded) CHECK(k_parts <= k_nodes * (1 + 1e-14));
}
}  // namespace

TEST_CASE("conversion keeps mass, momentum and angular momentum exactly", "[unit][conversion]") {
  conversion::Corners<Tri3, 2> tri;
  tri << 0.1, 1.3, 0.2, -0.2, 0.1, 0.9;
  conversion::Corners<Quad4, 2> quad;
  quad << 0, 1.2, 1.1, -0.1, 0, 0.1, 0.9, 1.0;
  conversion::Corners<Tet4, 3> tet;
  tet << 0, 1.1, 0.1, 0.2, 0, 0.1, 0.9, 0.1, 0, 0.05, 0.1, 1.2;
  conversion::Corners<Hex8, 3> hex;
  hex << 0, 1, 1.1, 0, 0, 1, 1, 0.1,  //
      0, 0, 1, 1.2, 0, 0.1, 1, 1,     //
      0, 0, 0, 0.1, 1, 1, 1.1, 1;
  SECTION("the seed's particle never carries more kinetic energy than the element had") {
    check_inheritance<InscribedParticle, Tri3, 2>(tri, true);
    check_inheritance<InscribedParticle, Quad4, 2>(quad, true);
    check_inheritance<InscribedParticle, Tet4, 3>(tet, true);
    check_inheritance<InscribedParticle, Hex8, 3>(hex, true);
  }
  SECTION("the cluster (its kinetic energy is booked, not bounded)") {
    check_inheritance<ParticleCluster, Tri3, 2>(tri, false);
    check_inheritance<ParticleCluster, Quad4, 2>(quad, false);
    check_inheritance<ParticleCluster, Tet4, 3>(tet, false);
    check_inheritance<ParticleCluster, Hex8, 3>(hex, false);
  }
}

TEST_CASE("a single element driven to its limit converts to one particle with its mass, momentum and centroid",
          "[unit][conversion]") {
  MeshBuilder<2> b;
  b.add_node(Vec<2>(0, 0));
  b.add_node(Vec<2>(0.01, 0));
  b.add_node(Vec<2>(0.002, 0.008));
  b.add_to_group("rock", b.add_element<Tri3>({NodeId(0), NodeId(1), NodeId(2)}));
  Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>, InscribedParticle> sim(b.build(false));
  auto rock = test::seed_rock();
  rock.tensile_strain_limit = 1e-5;
  sim.set_material("rock", MohrCoulombSoftening(rock));
  sim.set_contact_law(rock_contact());
  // a translation, a spin and a stretch: the stretch takes it to its tensile limit
  sim.set_initial_velocity([](const Vec<2>& X) { return Vec<2>(0.3 + 50 * X.x() - 20 * X.y(), -0.1 + 20 * X.x() + 40 * X.y()); });
  sim.prepare();
  const Real mass = 2700 * 0.5 * 0.01 * 0.008;
  Vec<2> momentum = Vec<2>::Zero();
  for (Index n = 0; n < 3; ++n) momentum += sim.nodal_mass(NodeId(n)) * sim.velocity(NodeId(n));
  while (sim.n_particles() == 0 && sim.step_count() < 100000) sim.step();
  REQUIRE(sim.n_particles() == 1);
  CHECK(sim.n_converted() == 1);
  CHECK(sim.n_elements_alive() == 0);
  const Particle<2> p = sim.particles()[ParticleId(0)];
  CHECK(p.mass() == Approx(mass).epsilon(1e-14));
  // no external force: the momentum the element had at the start is the particle's
  CHECK((p.mass() * p.velocity() - momentum).norm() <= 1e-12 * momentum.norm());
  // the centroid of the element as it was when it converted (its nodes stay where it left them)
  const Vec<2> a = sim.position(NodeId(0)), bb = sim.position(NodeId(1)), c = sim.position(NodeId(2));
  const Vec<2> centroid = (a + bb + c) / 3;
  CHECK((p.position() - centroid).norm() <= 1e-15);
  auto line_distance = [&](const Vec<2>& u, const Vec<2>& v) {
    const Vec<2> e = v - u, d = centroid - u;
    return std::abs(e.x() * d.y() - e.y() * d.x()) / e.norm();
  };
  CHECK(p.radius() == Approx(std::min({line_distance(a, bb), line_distance(bb, c), line_distance(c, a)})).epsilon(2e-9));
  // its nodes are empty and still; it carries the element's stress and history
  for (Index n = 0; n < 3; ++n) CHECK(sim.nodal_mass(NodeId(n)) == 0);
  CHECK(sim.particles().origin_element()[0] == 0);
  const Voigt<2> s = sim.element_stress(ElementId(0));
  for (int k = 0; k < 4; ++k) CHECK(sim.particles().inherited_stress()[std::size_t(k)] == s[k]);
  REQUIRE(sim.conversions().size() == 1);
  const auto& event = sim.conversions()[0];
  CHECK(event.step == sim.step_count());
  CHECK(event.first_particle == 0);
  CHECK(event.mass == Approx(mass).epsilon(1e-14));
  const auto names = sim.state_field_names();
  const auto e_pt = std::find(names.begin(), names.end(), "plastic_tensile_strain") - names.begin();
  REQUIRE(e_pt < Index(names.size()));
  CHECK(event.state[std::size_t(e_pt)] >= 1e-5);
  // what the element had and the particle lacks (its strain energy, its deformation rate) is
  // booked, and the ledger that next evaluates (energy() is the last evaluated one) holds it
  sim.request_energy();
  sim.step();
  CHECK(sim.energy_step() == sim.step_count());
  CHECK(sim.energy().conversion > 0);
}

TEST_CASE("a converted element's particle rests in its void and, pushed, touches the new faces", "[unit][conversion]") {
  // 3 × 3 quads of 1 cm, the bottom fixed; the middle element converts
  Mesh<2> mesh = structured_rectangle(Vec<2>(0.03, 0.03), 3, 3, CellShape::quad, Vec<2>::Zero(), {}, false);
  Index middle = -1;
  for (Index e = 0; e < mesh.n_elements(); ++e) {
    Vec<2> c = Vec<2>::Zero();
    for (NodeId n : mesh.element_nodes(ElementId(e))) c += mesh.reference_position(n) / 4;
    if ((c - Vec<2>(0.015, 0.015)).norm() < 1e-9) middle = e;
  }
  REQUIRE(middle >= 0);
  std::vector<NodeId> void_nodes = mesh.element_nodes(ElementId(middle));
  Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>, InscribedParticle> sim(std::move(mesh));
  sim.set_material("body", MohrCoulombSoftening(test::seed_rock()));
  sim.set_contact_law(rock_contact());
  sim.fix("bottom", {Axis::x, Axis::y});
  sim.convert_elements({ElementId(middle)});
  REQUIRE(sim.n_particles() == 1);
  const Particle<2> p = sim.particles()[ParticleId(0)];
  CHECK((p.position() - Vec<2>(0.015, 0.015)).norm() < 1e-15);
  CHECK(p.radius() == Approx(0.005).epsilon(2e-9));
  CHECK(p.radius() < 0.005);  // the clearance: no round-off overlap with the void's sides
  CHECK(p.mass() == Approx(2700 * 1e-4).epsilon(1e-14));
  CHECK(sim.block_boundary().size() == 12 + 4);  // the outer skin and the void's four sides
  CHECK(sim.stable_step_set_by_contacts());      // the light particle on stiff springs sets the step
  const Vec<2> x0 = p.position();
  for (int i = 0; i < 2000; ++i) sim.step();
  CHECK(p.position() == x0);
  CHECK(sim.n_contacts() == 0);
  CHECK(p.velocity() == Vec<2>::Zero());
  Real max_u = 0;
  for (Index n = 0; n < sim.mesh().n_nodes(); ++n) max_u = std::max(max_u, sim.displacement(NodeId(n)).norm());
  CHECK(max_u == 0);
  CHECK(sim.energy().balance_error() == 0);
  // pushed to the right it touches the void's right side: its nodes take the force
  sim.particles().velocities()[0] = 0.2;
  Index steps = 0;
  while (sim.n_contacts() == 0 && steps++ < 100000) sim.step();
  REQUIRE(sim.n_contacts() == 1);
  const auto& c = sim.contact_detector().contacts()[0];
  CHECK(c.with_block());
  CHECK(c.normal.x() == Approx(-1).epsilon(1e-12));
  for (int a = 0; a < 2; ++a) {
    const Index node = c.block.nodes[std::size_t(a)];
    CHECK(std::find(void_nodes.begin(), void_nodes.end(), NodeId(node)) != void_nodes.end());
    CHECK(sim.mesh().reference_position(NodeId(node)).x() == Approx(0.02).epsilon(1e-14));
    CHECK(sim.contact_node_forces()[std::size_t(node) * 2] > 0);
  }
}

TEST_CASE("placing a batch on threads: each particle's room is the least over every face and particle, the same bits on 1, 2 "
          "and 7 threads",
          "[unit][conversion]") {
  // a cube of 6000 tetrahedra with every third removed (their faces: the skin, over 5000 facets),
  // the removed ones queued, the nodes then moved by up to a fifth of a cell (faces reach into
  // the voids) and 400 particles already there
  const Real h = 0.1;  // the cells
  Mesh<3> mesh = structured_box(Vec<3>(1, 1, 1), 10, 10, 10, CellShape::tet);
  std::vector<ElementId> removed;
  for (Index e = 0; e < mesh.n_elements(); e += 3) removed.push_back(ElementId(e)), mesh.remove_element(ElementId(e));
  std::vector<Facet> facets;
  for (const ElementFace& f : FaceAdjacency<3>(mesh).skin(mesh)) facets.push_back(f.nodes);
  REQUIRE(facets.size() > 5000);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<Real> unit(-1, 1);
  std::vector<Real> x(std::size_t(mesh.n_nodes()) * 3);
  for (std::size_t d = 0; d < x.size(); ++d) x[d] = mesh.reference_positions()[d] + 0.2 * h * unit(rng);
  auto batch = [&](int threads) {
    Converter<3, InscribedParticle> c;
    const auto& b = mesh.block<Tet4>();
    for (ElementId e : removed) {
      conversion::Corners<Tet4, 3> xe, ve = conversion::Corners<Tet4, 3>::Zero();
      for (int a = 0; a < 4; ++a) xe.col(a) = mesh.reference_position(NodeId(b.nodes(e.value)[a]));
      c.queue_particles<Tet4>(1, 0, e, 0, 0, xe, ve, masses_of<Tet4, 3>(xe), {}, Voigt<3>::Zero());
    }
    ParticleSet<3> particles(1);
    std::mt19937_64 spread(5);
    std::uniform_real_distribution<Real> in(0, 1);
    for (int i = 0; i < 400; ++i) particles.add(Vec<3>(in(spread), in(spread), in(spread)), 0.01 + 0.02 * in(spread), 2700);
    c.place(facets, x, particles, threads);
    return std::pair{particles, c.n_limited};
  };
  const auto [one, limited] = batch(1);
  REQUIRE(one.size() == 400 + Index(removed.size()));
  CHECK(limited > 100);
  CHECK(limited < Index(removed.size()));
  // the room by brute force, in queue order: every face (no box reject), every particle before
  for (Index q = 400; q < one.size(); ++q) {
    const Vec<3> c = one.position(ParticleId(q));
    const auto& b = mesh.block<Tet4>();
    conversion::Corners<Tet4, 3> xe;
    for (int a = 0; a < 4; ++a) xe.col(a) = mesh.reference_position(NodeId(b.nodes(removed[std::size_t(q - 400)].value)[a]));
    const Real seed = conversion::distance_to_faces<Tet4, 3>(xe, c) * (1 - conversion::radius_clearance);
    Real room = seed / (1 - conversion::radius_clearance);
    for (const Facet& f : facets) room = std::min(room, conversion::distance_to_facet<3>(c, f, x));
    for (Index j = 0; j < q; ++j) room = std::min(room, (one.position(ParticleId(j)) - c).norm() - one.radius()[std::size_t(j)]);
    const Real r = (1 - conversion::radius_clearance) * room;
    const Real expected = r < (1 - 1e-6) * seed ? std::max(r, 1e-3 * seed) : seed;
    INFO("particle " << q);
    REQUIRE(one.radius()[std::size_t(q)] == Approx(expected).epsilon(1e-14));
  }
  for (int threads : {2, 7}) {
    const auto [many, limited_many] = batch(threads);
    CHECK(limited_many == limited);
    CHECK(std::equal(many.radius().begin(), many.radius().end(), one.radius().begin()));
  }
}
