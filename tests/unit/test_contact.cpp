// The contact components one by one: exact predicates where floating point rounds the wrong way,
// the narrow phases (weights, features), the contact law (springs, slip, bonds) and the
// detector's handling of a particle on a vertex or on two edges at once.
#include "femdem/contact/contact_detector.hpp"
#include "femdem/contact/laws/linear_spring_mohr_coulomb.hpp"
#include "femdem/geometry/predicates.hpp"
#include "femdem/mesh/generators.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>

using namespace femdem;
using namespace femdem::contact;

namespace {
// Naive double evaluation, one rounding per operation (volatile keeps the compiler from fusing).
Real naive_dot(const Vec<2>& p, const Vec<2>& a, const Vec<2>& b) {
  volatile Real px = p[0] - a[0], py = p[1] - a[1], ex = b[0] - a[0], ey = b[1] - a[1];
  volatile Real s1 = px * ex, s2 = py * ey;
  return s1 + s2;
}
Real naive_edge_side(const Vec<3>& p, const Vec<3>& a, const Vec<3>& b, const Vec<3>& c) {
  const Vec<3> e = b - a, q = p - a, f = c - a;
  volatile Real n0 = e[1] * f[2] - e[2] * f[1], n1 = e[2] * f[0] - e[0] * f[2], n2 = e[0] * f[1] - e[1] * f[0];
  volatile Real c0 = e[1] * q[2] - e[2] * q[1], c1 = e[2] * q[0] - e[0] * q[2], c2 = e[0] * q[1] - e[1] * q[0];
  volatile Real t0 = c0 * n0, t1 = c1 * n1, t2 = c2 * n2;
  volatile Real s = t0 + t1;
  return s + t2;
}
}  // namespace

TEST_CASE("the block boundary's nodes are its facets' nodes, ascending, once each, as elements die",
          "[unit][contact]") {
  // against a std::set of every facet's corners, on meshes losing a fifth of their elements a
  // round (the nodes the contacts watch and the face contacts' slots)
  std::mt19937 rng(5);
  auto expected_nodes = [](const std::vector<Facet>& facets) {
    std::set<Index> all;
    for (const Facet& f : facets) all.insert(f.nodes.begin(), f.nodes.begin() + f.size);
    return std::vector<Index>(all.begin(), all.end());
  };
  auto check = [&](auto mesh) {
    constexpr int dim = std::decay_t<decltype(mesh)>::dim;
    for (int round = 0; round < 5; ++round) {
      BlockBoundary<dim> boundary(mesh);
      CHECK(boundary.nodes() == expected_nodes(boundary.facets()));
      for (Index e = 0; e < mesh.n_elements(); ++e)
        if (rng() % 5 == 0) mesh.remove_element(ElementId(e));
    }
  };
  check(structured_box({1, 1, 1}, 4, 3, 3, CellShape::tet));
  check(structured_box({1, 1, 1}, 3, 3, 2, CellShape::hex));
  check(structured_rectangle({1, 1}, 6, 5, CellShape::triangle));
  // facets set directly: shared corners, node ids far apart, a quad; and none
  BlockBoundary<3> set;
  set.set({Facet{{7, 3, 90000, -1}, 3}, Facet{{3, 7, 12, 5}, 4}, Facet{{0, 90000, 12, -1}, 3}});
  CHECK(set.nodes() == std::vector<Index>{0, 3, 5, 7, 12, 90000});
  set.set({});
  CHECK(set.nodes().empty());
}

TEST_CASE("exact predicates classify near-degenerate projections that floating point gets wrong",
          "[unit][contact][predicates]") {
  SECTION("2D: a point on the perpendicular through an edge's end") {
    // found by a search with exact rationals: (p − a)·(b − a) = −9.98e-18 exactly, +1.1e-16 in doubles
    const Vec<2> a(0.10023796462709189, 0.20054422922529597), b(0.4002379646270919, 0.9005442292252959);
    const Vec<2> p(-2.4894482012094628, 1.3104097288695338);
    CHECK(naive_dot(p, a, b) > 0);  // naive: p projects onto the edge's side of a
    CHECK(geometry::projection_side(p, a, b) == geometry::Sign::negative);
    CHECK(geometry::project_on_segment(p, a, b) == geometry::Projection::outside);
  }
  SECTION("3D: a point on the plane through a triangle's edge, normal to the triangle") {
    const Vec<3> a(0.10098242110882594, 0.2008724077654368, 0.30028930516774693);
    const Vec<3> b(0.6009824211088259, 0.3008724077654368, 0.500289305167747);
    const Vec<3> c(0.20098242110882594, 0.8008724077654368, 0.40028930516774697);
    const Vec<3> p(0.5791326666383942, 0.29631418422077055, 0.4994097865412847);
    CHECK(naive_edge_side(p, a, b, c) > 0);  // naive: inside edge ab
    CHECK(geometry::project_on_triangle(p, a, b, c) == geometry::Projection::outside);
  }
  SECTION("exactly on an edge's end, and exactly on a triangle's edge") {
    CHECK(geometry::project_on_segment(Vec<2>(0, 3), Vec<2>(0, 0), Vec<2>(1, 0)) == geometry::Projection::boundary);
    CHECK(geometry::project_on_triangle(Vec<3>(0.5, 0, 7), Vec<3>(0, 0, 0), Vec<3>(1, 0, 0), Vec<3>(0, 1, 0)) ==
          geometry::Projection::boundary);
    CHECK(geometry::project_on_triangle(Vec<3>(0.25, 0.25, -2), Vec<3>(0, 0, 0), Vec<3>(1, 0, 0), Vec<3>(0, 1, 0)) ==
          geometry::Projection::inside);
    CHECK(geometry::project_on_quad(Vec<3>(0.9, 0.9, 1), Vec<3>(0, 0, 0), Vec<3>(1, 0, 0), Vec<3>(1, 1, 0),
                                    Vec<3>(0, 1, 0)) == geometry::Projection::inside);
    CHECK(geometry::project_on_quad(Vec<3>(1.1, 0.5, 1), Vec<3>(0, 0, 0), Vec<3>(1, 0, 0), Vec<3>(1, 1, 0),
                                    Vec<3>(0, 1, 0)) == geometry::Projection::outside);
  }
}

TEST_CASE("the triangle projection test agrees with exact integer arithmetic near and on the edges",
          "[unit][contact][predicates]") {
  // integer coordinates up to 2^20 (scaled by 2^-10: exact doubles) make the degree-4 sign exact in
  // 128-bit integers, while the plain-double value rounds (its terms reach 2^86 units): points on an
  // edge's line, a unit beside it, and off the plane, against random triangles
  std::mt19937_64 rng(41);
  std::uniform_int_distribution<std::int64_t> coordinate(-(1 << 20), 1 << 20), small(-1, 1), height(-(1 << 20), 1 << 20);
  __extension__ typedef __int128 I;
  auto exact_side = [](const std::array<I, 3>& p, const std::array<I, 3>& a, const std::array<I, 3>& b,
                       const std::array<I, 3>& c) {
    std::array<I, 3> e, q, f;
    for (int k = 0; k < 3; ++k) e[k] = b[k] - a[k], q[k] = p[k] - a[k], f[k] = c[k] - a[k];
    const std::array<I, 3> n{e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]};
    const std::array<I, 3> g{e[1] * q[2] - e[2] * q[1], e[2] * q[0] - e[0] * q[2], e[0] * q[1] - e[1] * q[0]};
    const I v = g[0] * n[0] + g[1] * n[1] + g[2] * n[2];
    return v > 0 ? 1 : (v < 0 ? -1 : 0);
  };
  auto to_vec = [](const std::array<I, 3>& v) { return Vec<3>(std::ldexp(double(v[0]), -10), std::ldexp(double(v[1]), -10), std::ldexp(double(v[2]), -10)); };
  std::array<int, 3> seen{};  // inside, boundary, outside
  int disagree = 0;
  for (int t = 0; t < 20000; ++t) {
    std::array<std::array<I, 3>, 3> v;
    for (auto& c : v)
      for (auto& x : c) x = coordinate(rng);
    // a point on the line of edge (k, k+1) at an integer point of it, moved by a unit or none, and
    // along the triangle's normal direction (rounded to integers: off the plane)
    const int k = int(t % 3);
    const auto& a = v[std::size_t(k)];
    const auto& b = v[std::size_t((k + 1) % 3)];
    std::array<I, 3> p;
    const I s = I(t % 5) - 1;  // −1 … 3: before, at, on, at the end of, beyond the edge
    for (int d = 0; d < 3; ++d) p[std::size_t(d)] = a[std::size_t(d)] + s * (b[std::size_t(d)] - a[std::size_t(d)]) / 2 + (t % 2 ? small(rng) : 0);
    if (t % 4 >= 2) p[2] += height(rng);  // off the plane (along z: the projection moves too)
    // (the halving of an odd difference rounds: the point is then beside the line, which is fine)
    int sides[3] = {exact_side(p, v[0], v[1], v[2]), exact_side(p, v[1], v[2], v[0]), exact_side(p, v[2], v[0], v[1])};
    const auto expected = (sides[0] < 0 || sides[1] < 0 || sides[2] < 0)
                              ? geometry::Projection::outside
                              : ((sides[0] == 0 || sides[1] == 0 || sides[2] == 0) ? geometry::Projection::boundary
                                                                                   : geometry::Projection::inside);
    const auto got = geometry::project_on_triangle(to_vec(p), to_vec(v[0]), to_vec(v[1]), to_vec(v[2]));
    disagree += got != expected;
    ++seen[std::size_t(expected)];
  }
  CHECK(disagree == 0);
  CHECK(seen[0] > 1000);  // every outcome met, the boundary often
  CHECK(seen[1] > 1000);
  CHECK(seen[2] > 1000);
}

TEST_CASE("point-edge and point-face narrow phases: the seed's weights and the features", "[unit][contact]") {
  SECTION("2D edge: w_i = d_jk / d_ij, w_j = d_ik / d_ij") {
    // edge from i = (0, 0) to j = (2, 0), outward normal −y (to the right of i→j)
    const auto p = nearest_on_edge(Vec<2>(0.5, -0.3), Vec<2>(0, 0), Vec<2>(2, 0), 7, 3);
    CHECK(p.feature == Feature::facet);
    CHECK(p.nodes[0] == 3);  // canonical: ascending nodes, weights follow
    CHECK(p.weights[0] == Approx(0.25));   // node 3 = j: d_ik / d_ij = 0.5 / 2
    CHECK(p.weights[1] == Approx(0.75));   // node 7 = i: d_jk / d_ij = 1.5 / 2
    CHECK(p.distance == Approx(0.3));
    CHECK(p.normal[1] == Approx(-1));
    const auto v = nearest_on_edge(Vec<2>(2.3, -0.4), Vec<2>(0, 0), Vec<2>(2, 0), 7, 3);
    CHECK(v.feature == Feature::vertex);
    CHECK(v.nodes[0] == 3);
    CHECK(v.distance == Approx(0.5));
    CHECK(v.normal[0] == Approx(0.6));
  }
  SECTION("3D triangle: barycentric weights; beyond an edge, the edge") {
    const std::array<Vec<3>, 3> c{Vec<3>(0, 0, 0), Vec<3>(1, 0, 0), Vec<3>(0, 1, 0)};
    const auto p = nearest_on_triangle(Vec<3>(0.2, 0.3, 0.1), c, {0, 1, 2});
    CHECK(p.feature == Feature::facet);
    CHECK(p.weights[0] == Approx(0.5));
    CHECK(p.weights[1] == Approx(0.2));
    CHECK(p.weights[2] == Approx(0.3));
    CHECK(p.distance == Approx(0.1));
    const auto e = nearest_on_triangle(Vec<3>(0.5, -0.2, 0.1), c, {0, 1, 2});
    CHECK(e.feature == Feature::edge);
    CHECK(e.n_nodes == 2);
    CHECK(e.weights[0] == Approx(0.5));
    CHECK(e.distance == Approx(std::sqrt(0.05)));
    const auto v = nearest_on_triangle(Vec<3>(-0.1, -0.1, 0.1), c, {0, 1, 2});
    CHECK(v.feature == Feature::vertex);
    CHECK(v.nodes[0] == 0);
  }
  SECTION("3D quadrilateral: bilinear weights on a warped face") {
    const std::array<Vec<3>, 4> c{Vec<3>(0, 0, 0), Vec<3>(2, 0, 0), Vec<3>(2, 2, 0.2), Vec<3>(0, 2, 0)};
    const auto p = nearest_on_quad(Vec<3>(1.5, 0.5, 0.3), c, {10, 11, 12, 13});
    CHECK(p.feature == Feature::facet);
    Real sum = 0;
    Vec<3> at = Vec<3>::Zero();
    for (int a = 0; a < 4; ++a) {
      sum += p.weights[std::size_t(a)];
      at += p.weights[std::size_t(a)] * c[std::size_t(p.nodes[std::size_t(a)] - 10)];
    }
    CHECK(sum == Approx(1).epsilon(1e-12));
    CHECK((at - p.point).norm() < 1e-12);                              // the weights place the point
    CHECK(std::abs((Vec<3>(1.5, 0.5, 0.3) - p.point).cross(p.normal).norm()) < 1e-10);  // along the normal
  }
}

TEST_CASE("linear spring Mohr-Coulomb law: springs, slip limit, bonds, dashpot", "[unit][contact][law]") {
  LinearSpringMohrCoulomb<2>::Parameters prm;
  prm.normal_stiffness = 1e9;
  prm.shear_stiffness = 4e8;
  prm.friction_angle = 30;
  const LinearSpringMohrCoulomb<2> law(prm);
  ContactKinematics<2> k;
  k.normal = Vec<2>(0, 1);
  k.overlap = 1e-4;
  k.area = 2e-3;
  k.effective_mass = 0.1;
  k.dt = 1e-5;
  ContactHistory<2> h;
  SECTION("normal spring: f = k_n A δ, energy ½ k δ²") {
    const auto r = law.force(k, h);
    CHECK(r.force[1] == Approx(1e9 * 2e-3 * 1e-4));
    CHECK(r.stored_energy == Approx(0.5 * 2e6 * 1e-8));
  }
  SECTION("shear: incremental until μ f_n, then slides and dissipates") {
    k.relative_velocity = Vec<2>(0.01, 0);
    auto r = law.force(k, h);
    CHECK(r.force[0] == Approx(-8e5 * 1e-5 * 0.01));  // −k_s A v_t Δt
    for (int s = 0; s < 2000; ++s) r = law.force(k, h);
    const Real limit = std::tan(30 * std::numbers::pi / 180) * 200;
    CHECK(r.force[0] == Approx(-limit));
    CHECK(r.slip_dissipation == Approx(limit * 0.01 * 1e-5));  // sliding: all the motion slips
  }
  SECTION("a bond pulls up to T A, then breaks for good") {
    prm.tensile_strength = 1e6;
    const LinearSpringMohrCoulomb<2> bonded(prm);
    CHECK(bonded.bonds_initial_contacts());
    h.bonded = true;
    k.overlap = -0.9e-3;  // k_n A δ = −1800 N against T A = 2000 N
    auto r = bonded.force(k, h);
    CHECK(r.force[1] == Approx(-1800));
    CHECK(h.bonded);
    k.overlap = -1.1e-3;
    r = bonded.force(k, h);
    CHECK_FALSE(h.bonded);
    CHECK(r.separated);
    k.overlap = -0.5e-3;
    r = bonded.force(k, h);
    CHECK(r.force.norm() == 0);
  }
  SECTION("dashpot: c = 2 ζ √(k m) at the mid-step velocity; the total force is clipped at zero unless it may pull") {
    prm.damping_ratio = 0.3;
    const LinearSpringMohrCoulomb<2> damped(prm);
    k.relative_velocity = Vec<2>(0, 2.0);  // separating fast: 5 steps of overlap left, the whole window
    k.dt_velocity = 1e-5;
    const auto r = damped.force(k, h);
    CHECK(r.force[1] == 0);
    prm.dashpot_may_pull = true;
    const LinearSpringMohrCoulomb<2> pulling(prm);
    h = {};
    const Real c = 2 * 0.3 * std::sqrt(2e6 * 0.1), half = 0.5 * 1e-5 / 0.1;
    const Real fd = -c * (2.0 + half * 200) / (1 + c * half);  // v_n + ½Δt f_s / m, implicit in the pair
    const auto q = pulling.force(k, h);
    CHECK(q.force[1] == Approx(200 + fd));
    CHECK(q.damping_dissipation == 0);  // no force of a last pass yet
    // the force's work over the next step: Δt_v f_d · ½(v then + v now), exactly
    const auto q2 = pulling.force(k, h);
    CHECK(q2.damping_dissipation == Approx(-1e-5 * fd * 2.0));
    // v_n did not change although the contact pushed: other forces held it, and the dashpot
    // sees the mid-step velocity they give (a = Δv_n / Δt − f_n / m)
    const Real other = -(200 + fd) / 0.1;
    const Real fd2 = -c * (2.0 + 0.5e-5 * (200 / 0.1 + other)) / (1 + c * half);
    CHECK(q2.force[1] == Approx(200 + fd2));
    // apart: the last step's work, and the contact is forgotten, with what the normal spring
    // still holds, ½ k δ_last δ (it began already overlapping: δ + Δt v_n > 0, nothing to subtract)
    k.overlap = -1e-6;
    const auto q3 = pulling.force(k, h);
    CHECK(q3.separated);
    CHECK(q3.damping_dissipation == Approx(-1e-5 * fd2 * 2.0 + 0.5 * 2e6 * 1e-4 * -1e-6));
    CHECK(h.dashpot_force.norm() == 0);
    CHECK_FALSE(h.touching);
  }
  SECTION("a new contact's dashpot acts over the part of the step it touches") {
    prm.damping_ratio = 0.2;
    const LinearSpringMohrCoulomb<2> damped(prm);
    const Real c = 2 * 0.2 * std::sqrt(2e6 * 0.1), half = 0.5 * 1e-5 / 0.1;
    k.relative_velocity = Vec<2>(0, -20.0);  // approaching: touched for s = δ / (|v| Δt) = 0.5 step
    const auto r = damped.force(k, h);
    const Real phi = 0.5 + 0.5;
    CHECK(r.force[1] == Approx(200 - c * phi * (-20.0 + half * 200) / (1 + c * phi * half)));
    k.relative_velocity = Vec<2>(0, -40.0);  // a quarter step: φ = ¾
    h = {};
    const auto q = damped.force(k, h);
    CHECK(q.force[1] == Approx(200 - c * 0.75 * (-40.0 + half * 200) / (1 + c * 0.75 * half)));
  }
  SECTION("the springs' energy at the half step: ½ k δ δ_last, from zero when a contact begins") {
    k.relative_velocity = Vec<2>(0, -1.0);  // approaching: the gap a step before was δ − |v| Δt < 0
    k.overlap = 5e-6;
    k.dt_velocity = 1e-5;
    auto r = law.force(k, h);
    CHECK(r.stored_energy == Approx(0).margin(1e-18));
    k.overlap += 1e-5;  // one step on
    r = law.force(k, h);
    const Real kn = 2e6;
    CHECK(r.stored_energy == Approx(0.5 * kn * 5e-6 * 1.5e-5 - 0.5 * kn * -5e-6 * 5e-6));
    // one found already overlapping (the gap a step before would be positive) holds ½ k δ δ_before
    h = {};
    k.overlap = 1e-4;
    r = law.force(k, h);
    CHECK(r.stored_energy == Approx(0.5 * kn * (1e-4 - 1e-5) * 1e-4));
  }
  SECTION("bad parameters are rejected with the key's name") {
    prm.friction_angle = 95;
    CHECK_THROWS_WITH(LinearSpringMohrCoulomb<2>(prm), Catch::Matchers::Contains("friction_angle"));
  }
}

namespace {
/// A 2D detector (k_n 1e9, k_s 1e8 Pa/m, φ 20°, t = 1, skin 0.01).
ContactDetector<2, LinearSpringMohrCoulomb<2>> detector_2d() {
  LinearSpringMohrCoulomb<2>::Parameters prm;
  prm.normal_stiffness = 1e9;
  prm.shear_stiffness = 1e8;
  prm.friction_angle = 20;
  return ContactDetector<2, LinearSpringMohrCoulomb<2>>(LinearSpringMohrCoulomb<2>(prm), 1.0, 0.01);
}

/// A particle of radius 0.1 at x over boundary edges; returns the detector's contacts.
std::vector<Contact<2>> touch_edges(const Vec<2>& x, const std::vector<Vec<2>>& nodes, const std::vector<Facet>& edges,
                                    Vec<2>* node_force_sum = nullptr) {
  auto det = detector_2d();
  ParticleSet<2> p(1.0);
  p.add(x, 0.1, 2000);
  BlockBoundary<2> boundary;
  boundary.set(edges);
  std::vector<Real> X, V(nodes.size() * 2, 0), inv(nodes.size() * 2, 1), F(nodes.size() * 2, 0);
  for (const auto& n : nodes) X.insert(X.end(), {n[0], n[1]});
  det.compute(p, boundary, NodeView::for_contact(X, V, inv, F), 1e-6);
  if (node_force_sum) {
    *node_force_sum = Vec<2>::Zero();
    for (std::size_t n = 0; n < nodes.size(); ++n) *node_force_sum += Vec<2>(F[2 * n], F[2 * n + 1]);
    *node_force_sum += Vec<2>(p.forces()[0], p.forces()[1]);  // action + reaction
  }
  return det.contacts();
}
Facet edge(Index a, Index b) {
  Facet f;
  f.nodes = {a, b, -1, -1};
  f.size = 2;
  return f;
}
}  // namespace

TEST_CASE("a particle on a vertex or on two edges at once: one contact per feature", "[unit][contact]") {
  // a block's top 0-1-2 (collinear, edges oriented right to left so that the outward normal is +y)
  // and its right side 3-0 (convex corner at node 0 = (1, 0))
  const std::vector<Vec<2>> nodes{Vec<2>(1, 0), Vec<2>(0, 0), Vec<2>(-1, 0), Vec<2>(1, -1)};
  const std::vector<Facet> top{edge(0, 1), edge(1, 2)};
  Vec<2> sum;
  SECTION("above the node shared by two collinear edges: one contact, not two") {
    const auto c = touch_edges(Vec<2>(0, 0.09), nodes, top, &sum);
    REQUIRE(c.size() == 1);
    CHECK(c[0].block.feature == Feature::vertex);
    CHECK(c[0].force[1] == Approx(1e9 * 0.2 * 0.01));
    CHECK(sum.norm() < 1e-9);
  }
  SECTION("just beside the shared node: the edge it projects on, not the node as well") {
    const auto c = touch_edges(Vec<2>(1e-9, 0.09), nodes, top, &sum);
    REQUIRE(c.size() == 1);
    CHECK(c[0].block.feature == Feature::facet);
    CHECK(c[0].force[1] == Approx(1e9 * 0.2 * 0.01));
    CHECK(sum.norm() < 1e-9);
  }
  SECTION("beyond a convex corner: one vertex contact reached from both edges") {
    const std::vector<Facet> corner{edge(0, 1), edge(3, 0)};
    const auto c = touch_edges(Vec<2>(1.06, 0.06), nodes, corner, &sum);
    REQUIRE(c.size() == 1);
    CHECK(c[0].block.feature == Feature::vertex);
    CHECK(c[0].normal[0] == Approx(std::sqrt(0.5)));
    CHECK(sum.norm() < 1e-9);
  }
  SECTION("in a concave corner: two edge contacts, both kept") {
    // floor 1→0 (normal +y) and a wall 0→4 on the left going up (normal +x)
    const std::vector<Vec<2>> n2{Vec<2>(0, 0), Vec<2>(2, 0), Vec<2>(-1, 0), Vec<2>(1, -1), Vec<2>(0, 2)};
    const auto c = touch_edges(Vec<2>(0.095, 0.095), n2, {edge(1, 0), edge(0, 4)}, &sum);
    REQUIRE(c.size() == 2);
    CHECK(c[0].block.feature == Feature::facet);
    CHECK(c[1].block.feature == Feature::facet);
    CHECK(sum.norm() < 1e-9);
  }
}

TEST_CASE("a sphere over the diagonal two coplanar triangles share: one contact, at any offset down to zero",
          "[unit][contact]") {
  // the unit square 0-1-2-3 at z = 0 cut along its diagonal 0-2 (both triangles outward +z); the
  // centre at height 0.09 (radius 0.1) moved off the diagonal by d, rounding-sized to clear
  LinearSpringMohrCoulomb<3>::Parameters prm;
  prm.normal_stiffness = 1e9;
  prm.shear_stiffness = 1e8;
  prm.friction_angle = 20;
  const std::vector<Real> X{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  Facet lower, upper;
  lower.size = upper.size = 3;
  lower.nodes = {0, 1, 2, -1};
  upper.nodes = {0, 2, 3, -1};
  Real first_force = 0;  // the normal force, the same on the face, on the edge and across
  for (const Real d : {-1e-3, -1e-9, -1e-12, -1e-15, 0.0, 1e-15, 1e-12, 1e-9, 1e-3}) {
    ContactDetector<3, LinearSpringMohrCoulomb<3>> det(LinearSpringMohrCoulomb<3>(prm), 1.0, 0.01);
    ParticleSet<3> p(1.0);
    // along the diagonal at 0.4, moved by d across it (towards the lower triangle for d > 0)
    p.add(Vec<3>(0.4 + d, 0.4 - d, 0.09), 0.1, 2000);
    BlockBoundary<3> boundary;
    boundary.set({lower, upper});
    std::vector<Real> Xc = X, V(12, 0), inv(12, 1), F(12, 0);
    det.compute(p, boundary, NodeView::for_contact(Xc, V, inv, F), 1e-6);
    const auto& c = det.contacts();
    INFO("offset " << d);
    REQUIRE(c.size() == 1);
    // on the diagonal itself, or within the band, the contact is the shared edge's; beyond, the
    // triangle's own face
    CHECK(c[0].block.feature == (std::abs(d) < 1e-10 ? Feature::edge : Feature::facet));
    CHECK(c[0].normal[2] == Approx(1).epsilon(1e-12));
    CHECK(c[0].overlap == Approx(0.01).epsilon(1e-9));
    // the reaction on the nodes balances the particle's force, and is shared in proportion
    Vec<3> sum(p.forces()[0], p.forces()[1], p.forces()[2]);
    Real weights = 0;
    for (int a = 0; a < c[0].block.n_nodes; ++a) weights += c[0].block.weights[std::size_t(a)];
    for (std::size_t n = 0; n < 4; ++n) sum += Vec<3>(F[3 * n], F[3 * n + 1], F[3 * n + 2]);
    CHECK(weights == Approx(1).epsilon(1e-12));
    CHECK(sum.norm() < 1e-9 * std::abs(p.forces()[2]));
    CHECK(p.forces()[2] > 0);
    if (first_force == 0) first_force = p.forces()[2];
    CHECK(p.forces()[2] == Approx(first_force).epsilon(1e-9));
  }
}

TEST_CASE("pairs, plane walls and block facets together: each contact once, in key order, forces balance",
          "[unit][contact]") {
  auto det = detector_2d();
  // a floor edge 0→1 along y = 0 (normal +y), a wall x = −0.09 facing +x, two particles in a row
  ParticleSet<2> p(1.0);
  p.add(Vec<2>(0, 0.09), 0.1, 2000);
  p.add(Vec<2>(0.19, 0.09), 0.1, 2000);
  BlockBoundary<2> boundary;
  Facet floor;
  floor.nodes = {0, 1, -1, -1};
  floor.size = 2;
  boundary.set({floor});
  const Index wall = det.add_wall(PlaneWall<2>(Vec<2>(-0.09, 5), Vec<2>(3, 0)));
  std::vector<Real> X{1, 0, -1, 0}, V(4, 0), inv(4, 1), F(4, 0);
  det.compute(p, boundary, NodeView::for_contact(X, V, inv, F), 1e-6);
  const auto& c = det.contacts();
  REQUIRE(c.size() == 4);
  REQUIRE(det.size() == 4);
  CHECK((c[0].particle == 0 && c[0].partner == 1));
  CHECK((c[1].particle == 0 && c[1].wall == wall));
  CHECK((c[2].particle == 0 && c[2].with_block()));
  CHECK((c[3].particle == 1 && c[3].with_block()));
  const Real f = 1e9 * 0.2 * 0.01;  // k_n A δ, A = 2 r t
  CHECK(c[0].force[0] == Approx(-f));
  CHECK(c[1].force[0] == Approx(f));
  CHECK(c[1].overlap == Approx(0.01));
  CHECK(det.wall_force(wall)[0] == Approx(-f));
  CHECK(c[2].force[1] == Approx(f));
  Vec<2> sum = det.wall_force(wall);
  for (int k = 0; k < 2; ++k) sum += Vec<2>(F[2 * k], F[2 * k + 1]) + Vec<2>(p.forces()[2 * k], p.forces()[2 * k + 1]);
  CHECK(sum.norm() < 1e-6);
  CHECK_THROWS_AS(PlaneWall<2>(Vec<2>(0, 0), Vec<2>(0, 0)), InputError);
}
