// The same bits for 1 and N threads: forces are gathered per node in a fixed order and sums
// are taken over fixed chunks.
#include "femdem/femdem.hpp"

#include <catch2/catch.hpp>

#include <cstring>

using namespace femdem;

namespace {
template <int Dim>
struct Run {
  std::vector<Real> x, v;
  std::vector<Real> stress;
  EnergyLedger energy;
};

template <int Dim>
Run<Dim> run(Mesh<Dim> mesh, int threads, Index steps) {
  SimulatorOptions<Dim> opt;
  opt.threads = threads;
  opt.gravity[Dim - 1] = -9.81;
  Simulator<Dim, LinearElastic> sim(std::move(mesh), opt);
  sim.set_material("body", LinearElastic(2500, 20e9, 0.2));
  sim.fix(Dim == 2 ? "bottom" : "zmin", Axis(Dim - 1));
  sim.prescribe_velocity(Dim == 2 ? "top" : "zmax", Axis(0), 0.3, 1e-5);
  sim.set_damping(LocalDamping{0.5});
  sim.set_checks({.energy_interval = 7});
  for (Index s = 0; s < steps; ++s) sim.step();
  Run<Dim> r;
  r.x.assign(sim.positions().begin(), sim.positions().end());
  r.v.assign(sim.velocities().begin(), sim.velocities().end());
  for (Index e = 0; e < sim.mesh().n_elements(); ++e) {
    const auto s = sim.element_stress(ElementId(e));
    r.stress.insert(r.stress.end(), s.data(), s.data() + s.size());
  }
  r.energy = sim.energy();
  return r;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
}  // namespace

TEST_CASE("one and several threads give the same bits", "[unit][determinism]") {
  {
    const auto mesh = structured_rectangle({1, 1}, 80, 80, CellShape::triangle);  // 12800 elements: several chunks
    const auto a = run<2>(mesh, 1, 60), b = run<2>(mesh, 2, 60), c = run<2>(mesh, 3, 60);
    CHECK(same_bits(a.x, b.x));
    CHECK(same_bits(a.v, b.v));
    CHECK(same_bits(a.stress, b.stress));
    CHECK(same_bits(a.x, c.x));
    CHECK(a.energy.strain == b.energy.strain);
    CHECK(a.energy.external_work == c.energy.external_work);
    CHECK(a.energy.strain > 0);
  }
  {
    const auto mesh = structured_box({1, 1, 1}, 10, 10, 10, CellShape::hex);
    const auto a = run<3>(mesh, 1, 30), b = run<3>(mesh, 2, 30);
    CHECK(same_bits(a.x, b.x));
    CHECK(same_bits(a.stress, b.stress));
    CHECK(a.energy.damping == b.energy.damping);
  }
}
