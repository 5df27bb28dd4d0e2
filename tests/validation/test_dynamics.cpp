// Elastodynamics: undamped vibration conserves energy and has the right period; a P-wave
// pulse crosses a bar at c_p.
#include "femdem/femdem.hpp"
#include "femdem/io/probes.hpp"

#include <catch2/catch.hpp>

#include <numbers>

using namespace femdem;

TEST_CASE("undamped vibration: energy drift below 0.1 % over 10 periods, period of the first mode",
          "[validation][dynamics]") {
  // A fixed-free bar (ν = 0: a 1D bar), started in its first axial mode.
  const Real L = 1, E = 1e9, rho = 1000, v0 = 0.1;
  const Real c = std::sqrt(E / rho), period = 4 * L / c;
  for (CellShape cell : {CellShape::quad, CellShape::triangle}) {
    Simulator<2, LinearElastic> sim(structured_rectangle({L, 0.04}, 50, 2, cell));
    sim.set_material("body", LinearElastic(rho, E, 0.0));
    sim.fix("left", Axis::x);
    sim.fix("body", Axis::y);
    sim.set_initial_velocity([&](const Vec<2>& X) { return Vec<2>(v0 * std::sin(std::numbers::pi * X[0] / (2 * L)), 0); });
    sim.use_automatic_time_step(0.5);
    Real e0 = -1, drift = 0;
    sim.add_observer(every_steps(20), [&](const SimulatorView<2>& s) {
      const EnergyLedger e = s.energy();
      if (e0 < 0) e0 = e.initial;
      drift = std::max(drift, std::abs(e.kinetic + e.strain - e0) / e0);
    });
    const Group& right = sim.mesh().group("right");
    std::vector<Real> crossings;
    Real previous = 1;
    while (sim.time() < 10 * period) {
      sim.step();
      Real v = 0;
      for (NodeId n : right.nodes) v += sim.velocity(n)[0];
      if ((v < 0) != (previous < 0)) crossings.push_back(sim.time() - 0.5 * sim.time_step());
      previous = v;
    }
    REQUIRE(crossings.size() >= 19);
    const Real measured = 2 * (crossings.back() - crossings.front()) / Real(crossings.size() - 1);
    WARN((cell == CellShape::quad ? "Quad4" : "Tri3") << ": energy drift " << drift << ", period " << measured
                                                      << " s (analytic " << period << " s)");
    CHECK(e0 == Approx(0.25 * rho * 0.04 * L * v0 * v0).epsilon(0.01));  // ½ ∫ ρ v² of the mode
    CHECK(drift <= 1e-3);
    CHECK(measured == Approx(period).epsilon(0.005));
  }
}

TEST_CASE("a P-wave front crosses a 0.2 m bar with rollers at c_p", "[validation][dynamics]") {
  const Real L = 0.2, E = 30e9, nu = 0.25, rho = 2700, v0 = 0.1, ramp = 2e-6;
  const ElasticModuli em = ElasticModuli::from_young_poisson(E, nu);
  const Real cp = std::sqrt(em.p_wave() / rho);
  for (CellShape cell : {CellShape::quad, CellShape::triangle}) {
    Simulator<2, LinearElastic> sim(structured_rectangle({L, 0.004}, 100, 2, cell));
    sim.set_material("body", LinearElastic(rho, E, nu));
    sim.fix("top", Axis::y);
    sim.fix("bottom", Axis::y);
    sim.prescribe_velocity("left", Axis::x, v0, ramp);
    sim.use_automatic_time_step(0.5);
    const Group& right = sim.mesh().group("right");
    Real arrival = -1, v_prev = 0, t_prev = 0;
    while (sim.time() < 1.5 * L / cp && arrival < 0) {
      sim.step();
      Real v = 0;
      for (NodeId n : right.nodes) v += sim.velocity(n)[0] / Real(right.nodes.size());
      const Real t = sim.time() - 0.5 * sim.time_step();  // v is the half-step velocity
      if (v >= v0 && v_prev < v0) arrival = t_prev + (v0 - v_prev) / (v - v_prev) * (t - t_prev);
      v_prev = v;
      t_prev = t;
    }
    const Real expected = L / cp + 0.5 * ramp;  // the free end doubles the velocity: v0 is half way
    WARN((cell == CellShape::quad ? "Quad4" : "Tri3") << ": arrival " << arrival << " s, analytic " << expected << " s");
    CHECK(arrival == Approx(expected).epsilon(0.02));
  }
}

TEST_CASE("viscous damping: the first mode's energy decays as exp(-c t), and the ledger balances",
          "[validation][dynamics]") {
  // Mass-proportional damping c damps every mode at ζ_n = c / (2 ω_n); the mode's energy, taken
  // a whole number of periods apart, falls by exp(-c t) (exact for the continuous oscillator).
  const Real L = 1, E = 1e9, rho = 1000, v0 = 0.1;
  const Real c = std::sqrt(E / rho), period = 4 * L / c, omega = 2 * std::numbers::pi / period;
  const Real zeta = 0.02, coefficient = 2 * zeta * omega;
  Simulator<2, LinearElastic> sim(structured_rectangle({L, 0.04}, 50, 2, CellShape::quad));
  sim.set_material("body", LinearElastic(rho, E, 0.0));
  sim.fix("left", Axis::x);
  sim.fix("body", Axis::y);
  sim.set_initial_velocity([&](const Vec<2>& X) { return Vec<2>(v0 * std::sin(std::numbers::pi * X[0] / (2 * L)), 0); });
  sim.set_damping(ViscousDamping{coefficient});
  sim.run_until(5 * period);
  const EnergyLedger e = sim.energy();
  const Real stored = e.kinetic + e.strain;
  WARN("viscous damping: stored energy after 5 periods " << stored / e.initial << ", exp(-c t) "
                                                         << std::exp(-coefficient * sim.time()) << ", balance error "
                                                         << e.balance_error());
  CHECK(stored / e.initial == Approx(std::exp(-coefficient * sim.time())).epsilon(0.01));
  CHECK(e.damping == Approx(e.initial - stored).epsilon(1e-3));
  CHECK(e.balance_error() < 1e-4);
}
