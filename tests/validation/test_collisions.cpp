// Binary collisions at the automatic step — the step a user takes — against the closed form of
// the clipped spring-dashpot: the restitution within 1 % for ζ ∈ {0, 0.05, 0.2, 0.5} at every
// safety from 0.1 to 0.9, two particles and a particle on a fixed block face, in 2D and 3D; the
// energy ledger balanced to round-off through the collision (the dashpot's discrete work booked
// as the integrator does it, the springs' energy at the half step); the stable bound with the
// dashpot and the step that resolves the collision, each against its formula.
#include "femdem/contact/laws/linear_spring_mohr_coulomb.hpp"
#include "femdem/femdem.hpp"
#include "femdem/mesh/generators.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cmath>
#include <numbers>

using namespace femdem;
using contact::LinearSpringMohrCoulomb;

namespace {
template <int Dim>
using DemSimulator = Simulator<Dim, LinearElastic, LinearSpringMohrCoulomb<Dim>>;

template <int Dim>
LinearSpringMohrCoulomb<Dim> seed_law(Real damping_ratio) {
  typename LinearSpringMohrCoulomb<Dim>::Parameters p;
  p.normal_stiffness = 2e9;  // the seed's groove contacts
  p.shear_stiffness = 0.83e9;
  p.friction_angle = 26;
  p.damping_ratio = damping_ratio;
  return LinearSpringMohrCoulomb<Dim>(p);
}

struct Collision {
  Real restitution = 0;
  Real worst_balance = 0;  ///< the largest balance error of any step through the collision
  Index steps_in_contact = 0;
  Real dt = 0, stable_dt = 0;
};

/// Steps until the collision has begun and ended; the ledger at every step.
template <class Sim>
Collision collide(Sim& sim, const std::function<Real()>& normal_speed) {
  NumericalChecks checks;
  checks.energy_interval = 1;
  sim.set_checks(checks);
  sim.prepare();
  const Real approach = normal_speed();
  Collision out;
  bool touched = false;
  for (int s = 0; s < 200000; ++s) {
    sim.step();
    out.worst_balance = std::max(out.worst_balance, sim.energy().balance_error());
    if (sim.n_contacts() > 0) {
      touched = true;
      ++out.steps_in_contact;
    } else if (touched) {
      break;
    }
  }
  REQUIRE(touched);
  REQUIRE(sim.n_contacts() == 0);
  out.restitution = -normal_speed() / approach;
  out.dt = sim.time_step();
  out.stable_dt = sim.stable_time_step().dt;
  return out;
}

/// Two particles of radii 1 and 1.5 cm meeting head on at 1 m/s (2D: disks 5 cm thick).
template <int Dim>
Collision particle_pair(Real zeta, Real safety) {
  SimulatorOptions<Dim> o;
  o.thickness = 0.05;
  DemSimulator<Dim> sim(MeshBuilder<Dim>().build(), o);
  Vec<Dim> x1 = Vec<Dim>::Zero(), x2 = Vec<Dim>::Zero(), v1 = Vec<Dim>::Zero(), v2 = Vec<Dim>::Zero();
  x1[0] = -0.01 - 2e-4;
  x2[0] = 0.015 + 2e-4;
  v1[0] = 0.6;
  v2[0] = -0.4;
  auto& p = sim.particles();
  p.add(x1, 0.01, 2000, v1);
  p.add(x2, 0.015, 2500, v2);
  sim.set_contact_law(seed_law<Dim>(zeta));
  sim.use_automatic_time_step(safety);
  return collide(sim, [&] { return (p.velocity(ParticleId(0)) - p.velocity(ParticleId(1)))[0]; });
}

/// A particle of radius 1 cm moving at 1 m/s onto the top face of a fixed block (its nodes held:
/// the face is rigid, the collision the particle's alone).
template <int Dim>
Collision particle_on_face(Real zeta, Real safety) {
  Mesh<Dim> block = [] {
    if constexpr (Dim == 2) return structured_rectangle(Vec<2>(0.1, 0.05), 4, 2, CellShape::triangle);
    else return structured_box(Vec<3>(0.1, 0.1, 0.05), 2, 2, 1, CellShape::tet);
  }();
  SimulatorOptions<Dim> o;
  o.thickness = 0.05;
  DemSimulator<Dim> sim(std::move(block), o);
  // soft, so that the contact sets the step (its nodes are held: the block's modulus matters nowhere else)
  sim.set_material("body", LinearElastic{2700, 1e6, 0.25});
  for (int k = 0; k < Dim; ++k) sim.fix("body", Axis(k));
  Vec<Dim> x = Vec<Dim>::Constant(0.031), v = Vec<Dim>::Zero();
  x[Dim - 1] = 0.05 + 0.01 + 2e-4;
  v[Dim - 1] = -1;
  const ParticleId id = sim.particles().add(x, 0.01, 2000, v);
  sim.set_contact_law(seed_law<Dim>(zeta));
  sim.use_automatic_time_step(safety);
  return collide(sim, [&] { return sim.particles().velocity(id)[Dim - 1]; });
}
}  // namespace

TEST_CASE("binary collisions at the automatic step: restitution within 1 % of the closed form, the ledger at round-off",
          "[validation][dem][collision]") {
  for (Real zeta : {0.0, 0.05, 0.2, 0.5}) {
    const Real closed = contact::dashpot_restitution(zeta);
    for (int kind = 0; kind < 4; ++kind) {
      const char* name[] = {"2D particle pair", "3D particle pair", "2D particle on a face", "3D particle on a face"};
      Real worst_e = 0, worst_balance = 0;
      Index fewest_steps = 1 << 30;
      for (Real safety : {0.1, 0.3, 0.5, 0.7, 0.9}) {
        const Collision c = kind == 0 ? particle_pair<2>(zeta, safety)
                            : kind == 1 ? particle_pair<3>(zeta, safety)
                            : kind == 2 ? particle_on_face<2>(zeta, safety)
                                        : particle_on_face<3>(zeta, safety);
        CHECK(c.restitution == Approx(closed).epsilon(0.01));
        CHECK(c.worst_balance < 1e-9);
        CHECK(c.dt <= safety * c.stable_dt * (1 + 1e-12));
        worst_e = std::max(worst_e, std::abs(c.restitution - closed) / closed);
        worst_balance = std::max(worst_balance, c.worst_balance);
        fewest_steps = std::min(fewest_steps, c.steps_in_contact);
      }
      WARN(fmt::format("zeta {:4.2f} {:22s}: e closed form {:.5f}, worst |e - e_c| / e_c over safety 0.1-0.9 {:.3f} %, "
                       "worst balance {:.1e}, fewest steps in contact {}",
                       zeta, name[kind], closed, 100 * worst_e, worst_balance, fewest_steps));
    }
  }
}

TEST_CASE("the closed form of the clipped dashpot's restitution", "[unit][dem][collision]") {
  // e of m ÿ = −max(0, k y + c ẏ), y(0) = 0, ẏ(0) = 1, integrated with RK4 to the clip
  auto integrated = [](Real zeta) {
    Real y = 0, u = 1;
    const Real h = 1e-5, c = 2 * zeta;
    auto acc = [&](Real yy, Real uu) { return -std::max<Real>(0, yy + c * uu); };
    do {
      const Real k1y = u, k1u = acc(y, u);
      const Real k2y = u + 0.5 * h * k1u, k2u = acc(y + 0.5 * h * k1y, u + 0.5 * h * k1u);
      const Real k3y = u + 0.5 * h * k2u, k3u = acc(y + 0.5 * h * k2y, u + 0.5 * h * k2u);
      const Real k4y = u + h * k3u, k4u = acc(y + h * k3y, u + h * k3u);
      y += h / 6 * (k1y + 2 * k2y + 2 * k3y + k4y);
      u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
    } while (y > 0 && y + c * u > 0);
    return -u;
  };
  for (Real zeta : {0.0, 0.05, 0.2, 0.5, 0.8}) CHECK(contact::dashpot_restitution(zeta) == Approx(integrated(zeta)).epsilon(1e-6));
  CHECK(contact::dashpot_restitution(0.2, true) == Approx(std::exp(-0.2 * std::numbers::pi / std::sqrt(0.96))));
}

TEST_CASE("the contact bound uses the reduced mass, the rotation and the dashpot, and the step resolves the collision",
          "[unit][dem][collision][stable_step]") {
  for (Real zeta : {0.0, 0.3}) {
    SimulatorOptions<2> o;
    o.thickness = 0.05;
    DemSimulator<2> sim(MeshBuilder<2>().build(), o);
    auto& p = sim.particles();
    p.add(Vec<2>(-0.0101, 0), 0.01, 2000);
    p.add(Vec<2>(0.0151, 0), 0.015, 2500);
    sim.set_contact_law(seed_law<2>(zeta));
    sim.use_automatic_time_step(0.9);
    sim.prepare();
    const Real m1 = p.mass()[0], m2 = p.mass()[1];
    const Real area = contact::contact_area<2>(0.01, 0.05);
    const Real kn = 2e9 * area, ks = 0.83e9 * area;
    // one candidate pair: each particle's Gershgorin sum is that pair's
    // max(k_n (1/m1 + 1/m2), k_s (1/m1 + 1/m2 + r1²/I1 + r2²/I2)), disks: r²/I = 2/m
    const Real inv = 1 / m1 + 1 / m2;
    const Real lambda = std::max(kn * inv, ks * (inv + 2 / m1 + 2 / m2));
    const Real stable = 2 / std::sqrt(lambda) * (std::sqrt(1 + zeta * zeta) - zeta);
    CHECK(sim.stable_time_step().dt == Approx(stable).epsilon(1e-12));
    CHECK(sim.stable_step_set_by_contacts());
    CHECK_THAT(sim.stable_step_cause(), Catch::Matchers::Contains("the contacts of particle"));
    const Real resolved = std::numbers::pi / std::sqrt(lambda) / (12 * (1 + 5 * zeta));
    CHECK(sim.collision_time_step() == Approx(resolved).epsilon(1e-12));
    CHECK(sim.time_step() == Approx(std::min(0.9 * stable, resolved)).epsilon(1e-12));
  }
}
