// Quasi-static loading with local damping converges to the static solution: a plate in uniform
// tension, a box under pressure, and an end-loaded cantilever against the exact elasticity
// solution (Timoshenko & Goodier) under mesh refinement.
#include "femdem/femdem.hpp"
#include "femdem/io/probes.hpp"

#include <catch2/catch.hpp>

using namespace femdem;

namespace {
template <int Dim, class Sim>
void relax(Sim& sim, Real ratio, Index max_steps, Index check_every = 100) {
  for (Index s = 0; s < max_steps; ++s) {
    sim.step();
    if (s % check_every == 0 && sim.time() > 0 && sim.unbalanced_force_ratio() < ratio) return;
  }
  FAIL("not converged to an unbalanced-force ratio of " << ratio << " in " << max_steps << " steps: "
                                                          << sim.unbalanced_force_ratio());
}
}  // namespace

TEST_CASE("a plate in uniform tension relaxes to the static solution", "[validation][static]") {
  const Real E = 20e9, nu = 0.3, s0 = 2e4;  // strain 1e-6
  for (Plane plane : {Plane::stress, Plane::strain})
    for (CellShape cell : {CellShape::quad, CellShape::triangle}) {
      Simulator<2, LinearElastic> sim(structured_rectangle({1.0, 0.5}, 8, 4, cell), {.plane = plane});
      sim.set_material("body", LinearElastic(2500, E, nu));
      sim.fix("left", Axis::x);
      sim.fix("corner_ll", Axis::y);
      sim.apply_traction("right", Vec<2>(s0, 0));
      sim.set_damping(LocalDamping{0.8});
      relax<2>(sim, 1e-10, 200000);
      const Real Ep = plane == Plane::stress ? E : E / (1 - nu * nu);
      const Real nup = plane == Plane::stress ? nu : nu / (1 - nu);
      const Vec<2> u_right = io::group_mean_displacement<2>(sim, sim.mesh().group("right"));
      const Vec<2> u_top = io::group_mean_displacement<2>(sim, sim.mesh().group("top"));
      WARN((cell == CellShape::quad ? "Quad4" : "Tri3") << (plane == Plane::stress ? " plane stress" : " plane strain")
                                                        << ": u_x error " << std::abs(u_right[0] * Ep / s0 - 1) << ", u_y error "
                                                        << std::abs(u_top[1] / (-nup * s0 * 0.5 / Ep) - 1) << " after "
                                                        << sim.step_count() << " steps");
      CHECK(u_right[0] == Approx(s0 * 1.0 / Ep).epsilon(1e-5));
      CHECK(u_top[1] == Approx(-nup * s0 * 0.5 / Ep).epsilon(1e-5));
      for (Index e = 0; e < sim.mesh().n_elements(); ++e) {
        const Voigt<2> s = sim.element_stress(ElementId(e));
        CHECK(s[0] == Approx(s0).epsilon(1e-5));
        CHECK(std::abs(s[1]) < 1e-5 * s0);
        CHECK(s[2] == Approx(plane == Plane::stress ? 0.0 : nu * s0).margin(1e-5 * s0));
      }
      CHECK(io::group_reaction<2>(sim, sim.mesh().group("left"))[0] == Approx(-s0 * 0.5).epsilon(1e-6));
      // the ledger balances with local damping: work of the load = strain energy + damping
      sim.request_energy();
      sim.step();
      CHECK(sim.energy().balance_error() < 1e-6);
      CHECK(sim.energy().strain == Approx(s0 * s0 / (2 * Ep) * 0.5).epsilon(1e-5));  // w = σ²/(2E′) over 0.5 m²
    }
}

TEST_CASE("a box under pressure relaxes to uniform compression", "[validation][static]") {
  const Real E = 20e9, nu = 0.25, p = 1e4;
  for (CellShape cell : {CellShape::hex, CellShape::tet}) {
    Simulator<3, LinearElastic> sim(structured_box({1, 1, 1}, 3, 3, 3, cell));
    sim.set_material("body", LinearElastic(2500, E, nu));
    sim.fix("xmin", Axis::x);
    sim.fix("ymin", Axis::y);
    sim.fix("zmin", Axis::z);
    for (const char* g : {"xmax", "ymax", "zmax"}) sim.apply_pressure(g, p);
    sim.set_damping(LocalDamping{0.8});
    relax<3>(sim, 1e-10, 100000);
    const Real strain = -p * (1 - 2 * nu) / E;  // hydrostatic: ε = −p / (3K)
    WARN((cell == CellShape::hex ? "Hex8" : "Tet4") << ": u_x error "
                                                    << std::abs(io::group_mean_displacement<3>(sim, sim.mesh().group("xmax"))[0] / strain - 1));
    CHECK(io::group_mean_displacement<3>(sim, sim.mesh().group("xmax"))[0] == Approx(strain).epsilon(1e-5));
    for (Index e = 0; e < sim.mesh().n_elements(); ++e)
      for (int k = 0; k < 3; ++k) CHECK(sim.element_stress(ElementId(e))[k] == Approx(-p).epsilon(1e-5));
  }
}

namespace {
/// The end-loaded cantilever of Timoshenko & Goodier (§21), plane stress: x ∈ [0, l] with the
/// load P at x = 0 as a parabolic shear, the root at x = l; depth 2c, unit thickness.
struct Cantilever {
  Real P, l, c, E, nu;
  [[nodiscard]] Real I() const { return 2 * c * c * c / 3; }
  [[nodiscard]] Real G() const { return E / (2 * (1 + nu)); }
  [[nodiscard]] Vec<2> u(const Vec<2>& X) const {
    const Real x = X[0], y = X[1], i = I(), g = G();
    return {-P * x * x * y / (2 * E * i) - nu * P * y * y * y / (6 * E * i) + P * y * y * y / (6 * g * i) +
                (P * l * l / (2 * E * i) - P * c * c / (2 * g * i)) * y,
            nu * P * x * y * y / (2 * E * i) + P * x * x * x / (6 * E * i) - P * l * l * x / (2 * E * i) +
                P * l * l * l / (3 * E * i)};
  }
  [[nodiscard]] Real tip_deflection() const { return P * l * l * l / (3 * E * I()); }
};

/// Relaxed tip deflection of an nx × ny mesh; the root follows the exact displacements.
Real cantilever_tip(const Cantilever& cb, Index nx, Index ny, CellShape cell, Index& steps) {
  Simulator<2, LinearElastic> sim(structured_rectangle({cb.l, 2 * cb.c}, nx, ny, cell, Vec<2>(0, -cb.c)),
                                  {.plane = Plane::stress});
  sim.set_material("body", LinearElastic(2000, cb.E, cb.nu));
  // a fixed step and a ramp of a whole number of steps make the root displacement exact
  Real ramp = 0;
  for (int k = 0; k < 2; ++k)
    sim.prescribe_velocity("right", Axis(k), [&, k](Real t, const Vec<2>& X) { return t < ramp ? cb.u(X)[k] / ramp : 0.0; });
  sim.apply_traction("left", [&](Real t, const Vec<2>& x) {
    return Vec<2>(0, (ramp > 0 ? std::min(1.0, t / ramp) : 0.0) * cb.P / (2 * cb.I()) * (cb.c * cb.c - x[1] * x[1]));
  });
  sim.set_damping(LocalDamping{0.8});
  sim.prepare();
  const Real dt = 0.9 * sim.stable_time_step().dt;
  sim.set_time_step(dt);
  ramp = 400 * dt;
  steps = 0;
  while (true) {
    sim.step();
    ++steps;
    if (sim.time() > ramp && steps % 200 == 0 && sim.unbalanced_force_ratio() < 1e-7) break;
    REQUIRE(steps < 3000000);
  }
  Real v = 0;
  int n = 0;
  for (NodeId node : sim.mesh().group("left").nodes)
    if (std::abs(sim.mesh().reference_position(node)[1]) < 1e-9) v += sim.displacement(node)[1], ++n;
  REQUIRE(n == 1);
  return v;
}
}  // namespace

TEST_CASE("cantilever tip deflection converges to the Timoshenko-Goodier value", "[validation][static][slow]") {
  const Cantilever cb{1e4, 1.0, 0.1, 10e9, 0.3};
  const Real exact = cb.tip_deflection();
  std::string table = "| mesh | elements | tip deflection (mm) | error | steps |\n|---|---|---|---|---|\n";
  for (CellShape cell : {CellShape::quad, CellShape::triangle}) {
    Real previous_error = 1;
    for (Index n : {2, 4, 8, 16}) {
      Index steps = 0;
      const Index nx = 5 * n;
      const Real tip = cantilever_tip(cb, nx, n, cell, steps);
      const Real error = std::abs(tip - exact) / exact;
      table += fmt::format("| {} {}x{} | {} | {:.5f} | {:.2f} % | {} steps |\n", cell == CellShape::quad ? "Quad4" : "Tri3",
                           nx, n, (cell == CellShape::quad ? 1 : 2) * nx * n, 1e3 * tip, 100 * error, steps);
      CHECK(error < previous_error);  // converges monotonically
      previous_error = error;
    }
    CHECK(previous_error < (cell == CellShape::quad ? 0.005 : 0.02));
  }
  WARN("exact " << 1e3 * exact << " mm\n" << table);
}
