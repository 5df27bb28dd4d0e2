// DEM against closed-form answers: two-particle impacts (restitution of the linear spring-dashpot,
// momentum, energy), a particle on an incline (stick, slide, roll), and drops on an elastic
// block's edge, on a vertex and on the node between two edges (force sums, symmetric rebound).
#include "femdem/contact/laws/linear_spring_mohr_coulomb.hpp"
#include "femdem/femdem.hpp"
#include "femdem/mesh/generators.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace femdem;
using contact::LinearSpringMohrCoulomb;

namespace {
template <int Dim>
using DemSimulator = Simulator<Dim, LinearElastic, LinearSpringMohrCoulomb<Dim>>;

template <int Dim>
LinearSpringMohrCoulomb<Dim> law(Real friction_angle, Real damping_ratio = 0, bool may_pull = false) {
  typename LinearSpringMohrCoulomb<Dim>::Parameters p;
  p.normal_stiffness = 2e9;
  p.shear_stiffness = 0.83e9;
  p.friction_angle = friction_angle;
  p.damping_ratio = damping_ratio;
  p.dashpot_may_pull = may_pull;
  return LinearSpringMohrCoulomb<Dim>(p);
}

/// e of m ÿ = −max(0, k y + c ẏ) (the clipped spring-dashpot), integrated with RK4.
Real clipped_restitution(Real zeta) {
  const Real m = 1, k = 1, c = 2 * zeta;
  Real y = 0, u = 1;
  const Real h = 1e-5;
  auto acc = [&](Real yy, Real uu) { return -std::max<Real>(0, k * yy + c * uu) / m; };
  do {
    const Real k1y = u, k1u = acc(y, u);
    const Real k2y = u + 0.5 * h * k1u, k2u = acc(y + 0.5 * h * k1y, u + 0.5 * h * k1u);
    const Real k3y = u + 0.5 * h * k2u, k3u = acc(y + 0.5 * h * k2y, u + 0.5 * h * k2u);
    const Real k4y = u + h * k3u, k4u = acc(y + h * k3y, u + h * k3u);
    y += h / 6 * (k1y + 2 * k2y + 2 * k3y + k4y);
    u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
  } while (y > 0);
  return -u;
}

/// Steps until a contact has formed and ended (at most max_steps); whether it did.
template <class Sim>
bool step_through_one_contact(Sim& sim, int max_steps) {
  bool touched = false;
  for (int s = 0; s < max_steps; ++s) {
    sim.step();
    touched = touched || sim.n_contacts() > 0;
    if (touched && sim.n_contacts() == 0) return true;
  }
  return false;
}

struct Impact {
  Real restitution = 0, momentum_error = 0, energy_error = 0, balance_error = 0;
};

/// Two particles (radii 1 and 1.5 cm) approaching at 1 m/s; Δt = 1/2000 of the contact period.
template <int Dim>
Impact impact(Real zeta, bool may_pull) {
  SimulatorOptions<Dim> o;
  o.thickness = 0.05;
  DemSimulator<Dim> sim(MeshBuilder<Dim>().build(), o);
  const Real r1 = 0.01, r2 = 0.015;
  Vec<Dim> x1 = Vec<Dim>::Zero(), x2 = Vec<Dim>::Zero(), v1 = Vec<Dim>::Zero(), v2 = Vec<Dim>::Zero();
  x1[0] = -r1 - 1e-4;
  x2[0] = r2 + 1e-4;
  v1[0] = 0.6;
  v2[0] = -0.4;
  auto& p = sim.particles();
  p.add(x1, r1, 2000, v1);
  p.add(x2, r2, 2500, v2);
  sim.set_contact_law(law<Dim>(26, zeta, may_pull));
  const Real m1 = p.mass()[0], m2 = p.mass()[1];
  const Real k = 2e9 * contact::contact_area<Dim>(r1, 0.05);
  const Real period = 2 * std::numbers::pi / std::sqrt(k * (m1 + m2) / (m1 * m2));
  sim.set_time_step(period / 2000);
  const Vec<Dim> momentum0 = m1 * v1 + m2 * v2;
  const Real energy0 = 0.5 * (m1 * v1.squaredNorm() + m2 * v2.squaredNorm());
  const Vec<Dim> n0 = (x1 - x2).normalized();
  const Real approach = (v1 - v2).dot(n0);
  REQUIRE(step_through_one_contact(sim, 20000));
  sim.request_energy();
  sim.step();
  const Vec<Dim> w1 = p.velocity(ParticleId(0)), w2 = p.velocity(ParticleId(1));
  const Vec<Dim> n = (p.position(ParticleId(0)) - p.position(ParticleId(1))).normalized();
  Impact out;
  out.restitution = -(w1 - w2).dot(n) / approach;
  out.momentum_error = (m1 * w1 + m2 * w2 - momentum0).norm() / (m1 * v1.norm());
  out.energy_error = std::abs(sim.energy().kinetic - energy0) / energy0;
  out.balance_error = sim.energy().balance_error();
  return out;
}
}  // namespace

TEST_CASE("two-particle impact: restitution of the linear spring-dashpot, momentum, energy",
          "[validation][dem]") {
  for (Real zeta : {0.0, 0.2, 0.5}) {
    const Real formula = std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta));
    const Real clipped = clipped_restitution(zeta);
    const auto pull2 = impact<2>(zeta, true), clip2 = impact<2>(zeta, false);
    const auto pull3 = impact<3>(zeta, true), clip3 = impact<3>(zeta, false);
    WARN(fmt::format("zeta {}: e formula {:.5f}, pulling dashpot 2D {:.5f} 3D {:.5f}; clipped reference {:.5f}, "
                     "2D {:.5f} 3D {:.5f}; momentum {:.1e}; energy (zeta 0) {:.1e}; balance {:.1e}",
                     zeta, formula, pull2.restitution, pull3.restitution, clipped, clip2.restitution, clip3.restitution,
                     std::max(clip2.momentum_error, clip3.momentum_error), clip2.energy_error, clip2.balance_error));
    CHECK(pull2.restitution == Approx(formula).epsilon(0.01));
    CHECK(pull3.restitution == Approx(formula).epsilon(0.01));
    CHECK(clip2.restitution == Approx(clipped).epsilon(0.01));
    CHECK(clip3.restitution == Approx(clipped).epsilon(0.01));
    for (const auto& r : {pull2, clip2, pull3, clip3}) {
      CHECK(r.momentum_error < 1e-12);
      if (zeta == 0) CHECK(r.energy_error < 1e-6);
      CHECK(r.balance_error < (zeta == 0 ? 1e-4 : 3e-3));  // the dashpot's work is booked with v^{n+½}
    }
  }
}

namespace {
/// The least-squares slope of v over t.
struct SlopeFit {
  Real st = 0, sv = 0, stt = 0, stv = 0;
  int n = 0;
  void add(Real t, Real v) { st += t, sv += v, stt += t * t, stv += t * v, ++n; }
  [[nodiscard]] Real slope() const { return (n * stv - st * sv) / (n * stt - st * st); }
};

struct Incline {
  Real acceleration = 0, displacement = 0, final_speed = 0, balance_error = 0;
};

/// A particle on a fixed block with gravity tilted by θ (x downhill); the acceleration is the
/// least-squares slope of v_x over t in [0.05, 0.25] s.
template <int Dim>
Incline incline(Real theta_deg, Real friction_deg, bool rolls) {
  const Real theta = theta_deg * std::numbers::pi / 180, g = 9.81;
  Mesh<Dim> block = [] {
    if constexpr (Dim == 2) return structured_rectangle(Vec<2>(2.0, 0.1), 40, 2);
    else return structured_box(Vec<3>(1.0, 0.2, 0.1), 20, 4, 2);
  }();
  SimulatorOptions<Dim> o;
  o.thickness = 0.05;
  o.gravity = Vec<Dim>::Zero();
  o.gravity[0] = g * std::sin(theta);
  o.gravity[Dim - 1] = -g * std::cos(theta);
  DemSimulator<Dim> sim(std::move(block), o);
  sim.set_material("body", LinearElastic{2700, 1e9, 0.25});
  for (int k = 0; k < Dim; ++k) sim.fix("body", Axis(k));
  const Real r = 0.02;
  Vec<Dim> x = Vec<Dim>::Constant(0.1);
  x[0] = 0.2;
  x[Dim - 1] = 0.1 + r;
  const ParticleId id = sim.particles().add(x, r, 2000);
  if (!rolls) sim.particles().lock_rotation(id);
  sim.set_contact_law(law<Dim>(friction_deg, 0.3));
  SlopeFit fit;
  while (sim.time() < 0.25) {
    sim.step();
    if (sim.time() >= 0.05) fit.add(sim.time(), sim.particles().velocity(id)[0]);
  }
  Incline out;
  out.acceleration = fit.slope();
  out.displacement = (sim.particles().position(id) - x)[0];
  out.final_speed = sim.particles().velocity(id).norm();
  sim.request_energy();
  sim.step();
  out.balance_error = sim.energy().balance_error();
  return out;
}
}  // namespace

TEST_CASE("particle on an incline: sticks when tan θ ≤ μ, slides at g(sin θ − μ cos θ), rolls at 2/3 and 5/7 g sin θ",
          "[validation][dem]") {
  const Real g = 9.81, deg = std::numbers::pi / 180;
  SECTION("sticks") {
    const auto s2 = incline<2>(20, 30, false), s3 = incline<3>(20, 30, false);
    WARN(fmt::format("stick: displacement 2D {:.2e} m, 3D {:.2e} m; speed {:.1e}, {:.1e} m/s", s2.displacement,
                     s3.displacement, s2.final_speed, s3.final_speed));
    CHECK(std::abs(s2.displacement) < 1e-5);
    CHECK(std::abs(s3.displacement) < 1e-5);
    CHECK(s2.final_speed < 1e-3);
    CHECK(s3.final_speed < 1e-3);
  }
  SECTION("slides") {
    const Real expected = g * (std::sin(30 * deg) - std::tan(15 * deg) * std::cos(30 * deg));
    const auto s2 = incline<2>(30, 15, false), s3 = incline<3>(30, 15, false);
    WARN(fmt::format("slide: a = {:.4f} (2D), {:.4f} (3D) against {:.4f} m/s^2; balance {:.1e}", s2.acceleration,
                     s3.acceleration, expected, s2.balance_error));
    CHECK(s2.acceleration == Approx(expected).epsilon(0.01));
    CHECK(s3.acceleration == Approx(expected).epsilon(0.01));
    CHECK(s2.balance_error < 1e-2);
  }
  SECTION("rolls without slipping") {
    const auto s2 = incline<2>(30, 40, true), s3 = incline<3>(30, 40, true);
    const Real disk = 2.0 / 3.0 * g * std::sin(30 * deg), sphere = 5.0 / 7.0 * g * std::sin(30 * deg);
    WARN(fmt::format("roll: disk a = {:.4f} against {:.4f}, sphere {:.4f} against {:.4f} m/s^2", s2.acceleration, disk,
                     s3.acceleration, sphere));
    CHECK(s2.acceleration == Approx(disk).epsilon(0.01));
    CHECK(s3.acceleration == Approx(sphere).epsilon(0.01));
  }
}

namespace {
struct Drop {
  Real force_sum_error = 0, max_force = 0, vx = 0, vy = 0, spin = 0, balance_error = 0;
  bool vertex = false, facet = false;
};

/// A particle falling at 1 m/s onto the block at x = x0 (no gravity, the block's base fixed).
Drop drop(Mesh<2> block, const std::string& base, Real x0, Real top) {
  SimulatorOptions<2> o;
  o.thickness = 0.05;
  DemSimulator<2> sim(std::move(block), o);
  sim.set_material("body", LinearElastic{2000, 1e9, 0.3});
  sim.fix(base, {Axis::x, Axis::y});
  const Real r = 0.02;
  const ParticleId id = sim.particles().add(Vec<2>(x0, top + r + 0.002), r, 2000, Vec<2>(0, -1));
  sim.set_contact_law(law<2>(26));
  sim.use_automatic_time_step(0.1);  // ~30 steps per contact period: the impact is resolved
  Drop out;
  bool touched = false;
  for (int s = 0; s < 200000; ++s) {
    sim.step();
    const auto& contacts = sim.contact_detector().contacts();
    if (!contacts.empty()) {
      touched = true;
      Vec<2> on_particle = Vec<2>::Zero(), on_nodes = Vec<2>::Zero();
      for (const auto& c : contacts) {
        on_particle += c.force;
        out.vertex = out.vertex || c.block.feature == contact::Feature::vertex;
        out.facet = out.facet || c.block.feature == contact::Feature::facet;
      }
      const auto f = sim.contact_node_forces();
      for (std::size_t n = 0; n < f.size() / 2; ++n) on_nodes += Vec<2>(f[2 * n], f[2 * n + 1]);
      out.max_force = std::max(out.max_force, on_particle.norm());
      out.force_sum_error = std::max(out.force_sum_error, (on_particle + on_nodes).norm());
    }
    if (touched && contacts.empty() && sim.particles().velocity(id)[1] > 0) break;
  }
  REQUIRE(touched);
  sim.request_energy();
  sim.step();
  out.vx = sim.particles().velocity(id)[0];
  out.vy = sim.particles().velocity(id)[1];
  out.spin = sim.particles().angular_velocities()[0] * r;
  out.balance_error = sim.energy().balance_error();
  return out;
}

/// A square standing on a corner (a diamond of four triangles), apex at (0, h).
Mesh<2> diamond(Real h) {
  MeshBuilder<2> b;
  const NodeId c = b.add_node(Vec<2>(0, 0)), e = b.add_node(Vec<2>(h, 0)), n = b.add_node(Vec<2>(0, h)),
               w = b.add_node(Vec<2>(-h, 0)), s = b.add_node(Vec<2>(0, -h));
  for (const auto& t : {std::array<NodeId, 3>{c, e, n}, std::array<NodeId, 3>{c, n, w}, std::array<NodeId, 3>{c, w, s},
                        std::array<NodeId, 3>{c, s, e}})
    b.add_to_group("body", b.add_element<Tri3>(t));
  b.add_node_to_group("base", s);
  return b.build();
}
}  // namespace

TEST_CASE("drops on an elastic block: on an edge, on a vertex, across two edges", "[validation][dem]") {
  SECTION("on an edge's interior") {
    const auto d = drop(structured_rectangle(Vec<2>(1.0, 0.2), 9, 4), "bottom", 0.5, 0.2);
    CHECK(d.facet);
    CHECK_FALSE(d.vertex);
    CHECK(d.force_sum_error <= 1e-12 * d.max_force);
    CHECK(std::abs(d.vx) < 1e-9 * d.vy);
    CHECK(std::abs(d.spin) < 1e-9 * d.vy);
    CHECK(d.vy > 0.5);
    CHECK(d.balance_error < 1e-3);
    WARN(fmt::format("drop on an edge: rebound {:.4f} m/s, balance {:.1e}", d.vy, d.balance_error));
  }
  SECTION("across two edges (on the node between them)") {
    const auto d = drop(structured_rectangle(Vec<2>(1.0, 0.2), 10, 4), "bottom", 0.5, 0.2);
    CHECK(d.force_sum_error <= 1e-12 * d.max_force);
    CHECK(std::abs(d.vx) < 1e-9 * d.vy);
    CHECK(std::abs(d.spin) < 1e-9 * d.vy);
    CHECK(d.vy > 0.5);
    CHECK(d.balance_error < 2e-3);
    WARN(fmt::format("drop across two edges: rebound {:.4f} m/s, |vx| {:.1e}, features vertex {} facet {}, balance {:.1e}",
                     d.vy, std::abs(d.vx), d.vertex, d.facet, d.balance_error));
  }
  SECTION("on a convex vertex") {
    const auto d = drop(diamond(0.2), "base", 0.0, 0.2);
    CHECK(d.vertex);
    CHECK(d.force_sum_error <= 1e-12 * d.max_force);
    CHECK(std::abs(d.vx) < 1e-9 * d.vy);
    CHECK(std::abs(d.spin) < 1e-9 * d.vy);
    CHECK(d.vy > 0.3);
    CHECK(d.balance_error < 2e-3);
    WARN(fmt::format("drop on a vertex: rebound {:.4f} m/s, balance {:.1e}", d.vy, d.balance_error));
  }
}

namespace {
/// A particle on a rigid plane wall through the origin tilted by θ (normal (−sin θ, cos θ) in
/// the x–(last axis) plane), vertical gravity; returns the acceleration down the slope (the
/// least-squares slope of the downhill speed over t in [0.05, 0.25] s).
template <int Dim>
Real wall_incline(Real theta_deg, Real friction_deg, bool rolls) {
  const Real theta = theta_deg * std::numbers::pi / 180, g = 9.81;
  SimulatorOptions<Dim> o;
  o.thickness = 0.05;
  o.gravity = -g * Vec<Dim>::Unit(Dim - 1);
  DemSimulator<Dim> sim(MeshBuilder<Dim>().build(), o);
  Vec<Dim> n = Vec<Dim>::Zero(), downhill = Vec<Dim>::Zero();
  n[0] = -std::sin(theta), n[Dim - 1] = std::cos(theta);
  downhill[0] = -std::cos(theta), downhill[Dim - 1] = -std::sin(theta);
  sim.add_wall(Vec<Dim>::Zero(), n);
  const Real r = 0.02;
  const ParticleId id = sim.particles().add(r * n, r, 2000);
  if (!rolls) sim.particles().lock_rotation(id);
  sim.set_contact_law(law<Dim>(friction_deg, 0.3));
  SlopeFit fit;
  while (sim.time() < 0.25) {
    sim.step();
    if (sim.time() >= 0.05) fit.add(sim.time(), sim.particles().velocity(id).dot(downhill));
  }
  return fit.slope();
}
}  // namespace

TEST_CASE("plane walls: the weight at rest, a tilted wall (slide, roll), an elastic bounce, the stable step",
          "[validation][dem]") {
  const Real g = 9.81, deg = std::numbers::pi / 180;
  SECTION("a particle at rest on a floor: the wall carries its weight") {
    SimulatorOptions<3> o;
    o.gravity = Vec<3>(0, 0, -g);
    DemSimulator<3> sim(MeshBuilder<3>().build(), o);
    const Index floor = sim.add_wall(Vec<3>(0, 0, 0), Vec<3>(0, 0, 2));  // normalised by the wall
    const Real r = 0.01;
    const ParticleId id = sim.particles().add(Vec<3>(0.3, -0.2, r), r, 2500);
    sim.set_contact_law(law<3>(26, 0.5));
    while (sim.time() < 0.2) sim.step();
    const Real m = sim.particles().mass()[0];
    const auto& contacts = sim.contact_detector().contacts();
    REQUIRE(contacts.size() == 1);
    CHECK(contacts[0].with_wall());
    const Real expected_overlap = m * g / (2e9 * std::numbers::pi * r * r);
    WARN(fmt::format("at rest on a wall: force {:.10g} N (weight {:.10g}), overlap {:.6e} m ({:.6e})",
                     -sim.contact_detector().wall_force(floor)[2], m * g, contacts[0].overlap, expected_overlap));
    CHECK(sim.contact_detector().wall_force(floor)[2] == Approx(-m * g).epsilon(1e-9));
    CHECK(std::abs(sim.contact_detector().wall_force(floor)[0]) < 1e-12);
    CHECK(contacts[0].overlap == Approx(expected_overlap).epsilon(1e-9));
    CHECK(sim.particles().velocity(id).norm() < 1e-9);
  }
  SECTION("a tilted wall: slides at g(sin θ − μ cos θ), rolls at 2/3 (disk) and 5/7 (sphere) g sin θ") {
    const Real slide = g * (std::sin(30 * deg) - std::tan(15 * deg) * std::cos(30 * deg));
    const Real s2 = wall_incline<2>(30, 15, false), s3 = wall_incline<3>(30, 15, false);
    const Real r2 = wall_incline<2>(30, 40, true), r3 = wall_incline<3>(30, 40, true);
    WARN(fmt::format("tilted wall: slide {:.4f} / {:.4f} against {:.4f}; roll {:.4f} against {:.4f}, {:.4f} against {:.4f}",
                     s2, s3, slide, r2, 2.0 / 3.0 * g * 0.5, r3, 5.0 / 7.0 * g * 0.5));
    CHECK(s2 == Approx(slide).epsilon(0.01));
    CHECK(s3 == Approx(slide).epsilon(0.01));
    CHECK(r2 == Approx(2.0 / 3.0 * g * std::sin(30 * deg)).epsilon(0.01));
    CHECK(r3 == Approx(5.0 / 7.0 * g * std::sin(30 * deg)).epsilon(0.01));
  }
  SECTION("an elastic bounce (no damping, no gravity): the speed comes back, the energy balances") {
    SimulatorOptions<3> o;
    DemSimulator<3> sim(MeshBuilder<3>().build(), o);
    sim.add_wall(Vec<3>(0, 0, 0), Vec<3>(0, 0, 1));
    const Real r = 0.01;
    const ParticleId id = sim.particles().add(Vec<3>(0, 0, r + 1e-4), r, 2500, Vec<3>(0, 0, -1));
    sim.set_contact_law(law<3>(26, 0));
    // 2000 steps per contact period: ω² = k/m
    const Real m = sim.particles().mass()[0], k = 2e9 * std::numbers::pi * r * r;
    sim.set_time_step(2 * std::numbers::pi / std::sqrt(k / m) / 2000);
    REQUIRE(step_through_one_contact(sim, 100000));
    sim.request_energy();
    sim.step();
    WARN(fmt::format("bounce on a wall: v_z = {:.8f} m/s after, balance {:.2e}", sim.particles().velocity(id)[2],
                     sim.energy().balance_error()));
    CHECK(sim.particles().velocity(id)[2] == Approx(1.0).epsilon(1e-6));
    CHECK(sim.energy().balance_error() < 1e-6);
  }
  SECTION("the stable step counts the wall's springs (normal; shear with rotation)") {
    SimulatorOptions<3> o;
    DemSimulator<3> sim(MeshBuilder<3>().build(), o);
    sim.add_wall(Vec<3>(0, 0, 0), Vec<3>(0, 0, 1));
    const Real r = 0.01;
    sim.particles().add(Vec<3>(0, 0, r), r, 2500);
    sim.set_contact_law(law<3>(26, 0));
    sim.use_automatic_time_step(0.5);
    sim.prepare();
    const Real m = sim.particles().mass()[0], area = std::numbers::pi * r * r;
    // shear: k_s (1/m + r²/I) = k_s · 3.5/m for a sphere, against k_n/m
    const Real lambda = std::max(2e9 * area / m, 0.83e9 * area * 3.5 / m);
    CHECK(sim.stable_step_set_by_contacts());
    CHECK(sim.stable_time_step().dt == Approx(2 / std::sqrt(lambda)).epsilon(1e-12));
  }
}
