// Stability where the method fails: below the stable bound the run stays bounded for 1e5 steps;
// above the exact critical step the detectors stop it (exit 2) before anything turns to NaN.
#include "support_fem.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace femdem;
using Catch::Matchers::Contains;

namespace {
/// A small distorted mesh, undamped, started with random velocities (every mode excited).
template <int Dim>
Simulator<Dim, LinearElastic> make(const Mesh<Dim>& mesh, unsigned seed) {
  Simulator<Dim, LinearElastic> sim{Mesh<Dim>(mesh)};
  sim.set_material("body", LinearElastic(2700, 30e9, 0.25));
  auto rng = std::make_shared<std::mt19937>(seed);
  sim.set_initial_velocity([rng](const Vec<Dim>&) {
    std::uniform_real_distribution<Real> u(-0.01, 0.01);
    Vec<Dim> v;
    for (int k = 0; k < Dim; ++k) v[k] = u(*rng);
    return v;
  });
  return sim;
}
}  // namespace

TEST_CASE("at 0.9 x the stable bound an undamped run stays bounded for 1e5 steps", "[validation][stability]") {
  const auto mesh = test::jittered_mesh<2>(CellShape::triangle, 10, 3, 0.25);
  auto sim = make<2>(mesh, 1);
  sim.prepare();
  sim.set_time_step(0.9 * sim.stable_time_step().dt);
  Real worst_balance = 0, max_speed = 0;
  sim.add_observer(every_steps(1000), [&](const SimulatorView<2>& s) { worst_balance = std::max(worst_balance, s.energy().balance_error()); });
  for (int n = 0; n < 100000; ++n) sim.step();
  for (Real v : sim.velocities()) max_speed = std::max(max_speed, std::abs(v));
  WARN("after 1e5 steps: worst energy balance error " << worst_balance << ", max |v| " << max_speed << " m/s");
  CHECK(worst_balance < 1e-4);  // measured 1.6e-5 (geometric nonlinearity of the random motion)
  CHECK(max_speed < 0.1);  // started at 0.01 m/s per component: no growth
}

TEST_CASE("at 1.1 x the exact critical step the detector stops the run before a NaN", "[validation][stability]") {
  const auto mesh = test::jittered_mesh<2>(CellShape::triangle, 6, 5, 0.25);
  const LinearElastic mat(2700, 30e9, 0.25);
  const Real critical = 2 / std::sqrt(test::assembled_max_eigenvalue<2>(mesh, mat, false));
  {
    // the stable-step check: the fixed step exceeds the bound, the first step refuses
    auto sim = make<2>(mesh, 2);
    sim.set_time_step(1.1 * critical);
    REQUIRE_THROWS_AS(sim.prepare(), NumericalError);
  }
  {
    // with that check off, the energy balance catches the blow-up while values are finite
    auto sim = make<2>(mesh, 2);
    sim.set_time_step(1.1 * critical);
    sim.set_checks({.energy_tolerance = 0.1, .energy_interval = 10, .enforce_stable_step = false});
    Index stopped_at = -1;
    std::string message;
    try {
      for (int n = 0; n < 100000; ++n) sim.step();
    } catch (const NumericalError& e) {
      stopped_at = sim.step_count();
      message = e.what();
    }
    WARN("stopped at step " << stopped_at << ": " << message);
    REQUIRE(stopped_at > 0);
    CHECK_THAT(message, Contains("energy balance error") && Contains("reduce the time step"));
    for (Real v : sim.velocities()) CHECK(std::isfinite(v));
    Real vmax = 0;
    for (Real v : sim.velocities()) vmax = std::max(vmax, std::abs(v));
    CHECK(vmax < 1e3);  // caught while the unstable mode is still small
  }
  {
    // just below the exact critical step (above the conservative bound) the same mesh is stable
    auto sim = make<2>(mesh, 2);
    sim.set_time_step(0.98 * critical);
    sim.set_checks({.energy_interval = 10, .enforce_stable_step = false});
    for (int n = 0; n < 20000; ++n) sim.step();
    CHECK(sim.energy().balance_error() < 1e-3);
  }
}
