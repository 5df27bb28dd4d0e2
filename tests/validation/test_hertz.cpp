// HertzMindlin, the second model of the ContactLaw concept, against the closed forms of an
// undamped Hertzian impact (the deepest overlap and the contact time): two spheres of different
// radii and a sphere on a plane wall, 2D and 3D, at a fine step and at the automatic step a user
// takes; the ledger balanced through the collision; the dashpot's restitution independent of the
// impact speed (a property of the δ^{1/4} damping, Tsuji et al. 1992); the stable step's springs.
#include "femdem/contact/laws/hertz_mindlin.hpp"
#include "femdem/femdem.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cmath>

using namespace femdem;
using contact::HertzMindlin;

namespace {
template <int Dim>
using HertzSimulator = Simulator<Dim, LinearElastic, HertzMindlin<Dim>>;

static_assert(contact::ContactLaw<HertzMindlin<2>, 2> && contact::ContactLaw<HertzMindlin<3>, 3>);
static_assert(std::is_same_v<contact::ContactDetector<3, HertzMindlin<3>>::History, HertzMindlin<3>::History>);

template <int Dim>
HertzMindlin<Dim> glass(Real restitution = 1) {
  typename HertzMindlin<Dim>::Parameters p;
  p.young_modulus = 6.3e10;
  p.poisson_ratio = 0.25;
  p.restitution = restitution;
  p.friction_angle = 20;
  p.characteristic_velocity = 1;
  return HertzMindlin<Dim>(p);
}

struct Impact {
  Real max_overlap = 0, duration = 0, restitution = 0, worst_balance = 0;
  Real m_star = 0, r_star = 0;  ///< of the pair
  Index steps = 0;
};

/// An impact at approach speed `speed` (head on, along x): two particles of radii 1 and 1.5 cm,
/// or (wall) the first against a plane wall. steps_per_collision < 0: the automatic default.
/// The contact's start and end are interpolated between steps (where the gap changes sign).
template <int Dim>
Impact impact(bool wall, Real speed, Real steps_per_collision, Real restitution = 1) {
  SimulatorOptions<Dim> o;
  o.thickness = 0.05;
  HertzSimulator<Dim> sim(MeshBuilder<Dim>().build(), o);
  auto& p = sim.particles();
  const Real r1 = 0.01, r2 = 0.015, gap0 = 2e-4;
  Vec<Dim> x1 = Vec<Dim>::Zero(), v1 = Vec<Dim>::Zero();
  x1[0] = -r1 - gap0;
  v1[0] = wall ? speed : 0.6 * speed;
  const ParticleId a = p.add(x1, r1, 2500, v1);
  ParticleId b{-1};
  if (wall) {
    Vec<Dim> normal = Vec<Dim>::Zero();
    normal[0] = -1;
    sim.add_wall(Vec<Dim>::Zero(), normal);
  } else {
    Vec<Dim> x2 = Vec<Dim>::Zero(), v2 = Vec<Dim>::Zero();
    x2[0] = r2;
    v2[0] = -0.4 * speed;
    b = p.add(x2, r2, 2500, v2);
  }
  sim.set_contact_law(glass<Dim>(restitution));
  if (steps_per_collision >= 0) sim.set_steps_per_collision(steps_per_collision);
  sim.use_automatic_time_step();
  NumericalChecks checks;
  checks.energy_interval = 1;
  sim.set_checks(checks);
  sim.prepare();
  Impact out;
  const Real ma = p.mass()[0], mb = wall ? infinity : p.mass()[1];
  out.m_star = wall ? ma : ma * mb / (ma + mb);
  out.r_star = wall ? r1 : r1 * r2 / (r1 + r2);
  auto overlap = [&] {
    if (wall) return r1 - (-p.position(a)[0]);
    return r1 + r2 - (p.position(b) - p.position(a)).norm();
  };
  auto approach = [&] { return p.velocity(a)[0] - (wall ? 0 : p.velocity(b)[0]); };
  Real before = overlap(), t_before = sim.time(), start = -1;
  for (int s = 0; s < 1000000; ++s) {
    sim.step();
    out.worst_balance = std::max(out.worst_balance, sim.energy().balance_error());
    const Real now = overlap();
    out.max_overlap = std::max(out.max_overlap, now);
    if (before <= 0 && now > 0) start = t_before + (sim.time() - t_before) * (-before) / (now - before);
    if (start >= 0) ++out.steps;
    if (start >= 0 && before > 0 && now <= 0) {
      out.duration = t_before + (sim.time() - t_before) * before / (before - now) - start;
      break;
    }
    before = now, t_before = sim.time();
  }
  REQUIRE(out.duration > 0);
  for (int s = 0; s < 3; ++s) sim.step();  // the last pass books the contact's end
  out.worst_balance = std::max(out.worst_balance, sim.energy().balance_error());
  CHECK(sim.n_contacts() == 0);
  out.restitution = -approach() / speed;
  return out;
}
}  // namespace

TEST_CASE("Hertz-Mindlin: an undamped impact reaches the closed-form deepest overlap and lasts the closed-form time",
          "[validation][dem][hertz]") {
  const auto law = glass<3>();
  for (int kind = 0; kind < 4; ++kind) {
    const bool wall = kind % 2 == 1;
    const char* name[] = {"2D pair", "2D on a wall", "3D pair", "3D on a wall"};
    // fine (200 steps per collision) and the automatic step's default
    for (Real steps : {200.0, -1.0}) {
      const Impact i = kind < 2 ? impact<2>(wall, 1, steps) : impact<3>(wall, 1, steps);
      const contact::HertzImpact closed = contact::hertz_impact(law.effective_modulus(), i.r_star, i.m_star, 1);
      const Real tolerance = steps > 0 ? 2e-3 : 5e-3;
      CHECK(i.max_overlap == Approx(closed.max_overlap).epsilon(tolerance));
      CHECK(i.duration == Approx(closed.duration).epsilon(tolerance));
      CHECK(i.restitution == Approx(1).epsilon(tolerance));
      CHECK(i.worst_balance < 1e-9);
      WARN(fmt::format("{:12s} {:>9s}: {:4d} steps in contact, delta_max {:.4e} m (closed {:.4e}), t_c {:.4e} s "
                       "(closed {:.4e}), e {:.5f}, worst balance {:.1e}",
                       name[kind], steps > 0 ? "fine" : "automatic", i.steps, i.max_overlap, closed.max_overlap,
                       i.duration, closed.duration, i.restitution, i.worst_balance));
      if (steps < 0) CHECK(i.steps >= 12);  // the default resolves the collision
    }
  }
  // the closed form's constant: t_c = 2.9432 δ_max / v
  const contact::HertzImpact unit = contact::hertz_impact(1e9, 0.01, 0.01, 1);
  CHECK(unit.duration / unit.max_overlap == Approx(2.943275).epsilon(1e-6));
}

TEST_CASE("Hertz-Mindlin: the dashpot's restitution does not depend on the impact speed, and the ledger balances",
          "[validation][dem][hertz]") {
  for (Real e : {0.9, 0.5}) {
    const Impact slow = impact<3>(false, 0.1, 100, e), fast = impact<3>(false, 1, 100, e);
    CHECK(slow.restitution == Approx(fast.restitution).epsilon(0.01));
    CHECK(fast.restitution < 1);
    // the coefficient is that of a linear spring's: on the Hertzian one it gives a restitution a little above e
    CHECK(fast.restitution >= e);
    CHECK(fast.restitution < 1.15 * e);
    CHECK(slow.worst_balance < 1e-9);
    CHECK(fast.worst_balance < 1e-9);
    WARN(fmt::format("e = {}: restitution {:.4f} at 0.1 m/s, {:.4f} at 1 m/s", e, slow.restitution, fast.restitution));
  }
}

TEST_CASE("Hertz-Mindlin: the stable step's springs are the tangent ones at the characteristic impact's overlap",
          "[unit][dem][hertz]") {
  const auto law = glass<3>();
  contact::ContactGeometry<3> g;
  g.kind = contact::ContactKind::particle_pair;
  g.radius = 0.01;
  g.partner_radius = 0.015;
  g.effective_mass = 0.004;
  const Real rs = 0.01 * 0.015 / 0.025;
  CHECK(g.reduced_radius() == Approx(rs));
  const Real d = contact::hertz_impact(law.effective_modulus(), rs, 0.004, 1).max_overlap;
  const contact::SpringStiffness s = law.stiffness(g);
  CHECK(s.normal == Approx(2 * law.effective_modulus() * std::sqrt(rs * d)));
  CHECK(s.shear == Approx(8 * law.effective_shear_modulus() * std::sqrt(rs * d)));
  CHECK(law.effective_modulus() == Approx(6.3e10 / (2 * (1 - 0.0625))));
  CHECK(law.effective_shear_modulus() == Approx(6.3e10 / (4 * 1.75 * 1.25)));
  // on a flat wall R* is the particle's radius
  g.partner_radius = infinity;
  CHECK(g.reduced_radius() == 0.01);
  CHECK(contact::normal_spring_energy<3>(law, g, 1e-5) ==
        Approx(8.0 / 15.0 * law.effective_modulus() * std::sqrt(0.01) * std::pow(1e-5, 2.5)));
  CHECK_THROWS_WITH(HertzMindlin<3>({6e10, 0.25, 1.5}), Catch::Contains("contact law restitution: must lie in (0, 1] (got 1.5)"));
}
