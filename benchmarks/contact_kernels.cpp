// The contact kernels, one pass of ContactDetector::compute() per iteration (narrow phase + law +
// force scatter, the Verlet lists already built; a rebuild is not timed here — see
// femdem_bench_broad_phase):
//
//   BM_ParticleParticle<Dim>/N  N particles on a jittered lattice, each overlapping its lattice
//                               neighbours slightly (a settled packing: ~4 contacts per disk in
//                               2D, ~6 per sphere in 3D), linear spring + Coulomb law
//   BM_ParticleEdge/N           N disks resting on a floor of boundary edges (2D point-edge)
//   BM_ParticleFace/N           N spheres resting on a floor of triangles (3D point-face)
//   BM_Particle{Edge,Face}Moved/N  the same, every particle and floor node then moved by a
//                               quarter of the skin along the floor (the lists kept): the
//                               average state between two rebuilds, where the pass can skip
//                               fewer facets by their distance at the build than at rest
//
// items_per_second = contacts per second (one thread); counter particle_steps_per_second.
#include <femdem/contact/contact_detector.hpp>
#include <femdem/contact/laws/linear_spring_mohr_coulomb.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <span>

using namespace femdem;
using namespace femdem::contact;

namespace {
template <int Dim>
LinearSpringMohrCoulomb<Dim> law() {
  typename LinearSpringMohrCoulomb<Dim>::Parameters p;
  p.normal_stiffness = 2e9;
  p.shear_stiffness = 0.83e9;
  p.friction_angle = 26;
  p.damping_ratio = 0.1;
  return LinearSpringMohrCoulomb<Dim>(p);
}

struct NoNodes {
  std::vector<Real> x, v, inv, f;
  NodeView fields() { return NodeView::for_contact(x, v, inv, f); }
};

/// Moves each point (coordinates x, Dim each) by `distance` in a random direction along the
/// floor (the first Dim − 1 axes: every resting particle keeps its overlap with the floor).
template <int Dim>
void displace(std::span<Real> x, Real distance, std::mt19937_64& rng) {
  std::normal_distribution<Real> g;
  for (std::size_t i = 0; i + Dim <= x.size(); i += Dim) {
    Vec<Dim> d = Vec<Dim>::Zero();
    for (int k = 0; k < Dim - 1; ++k) d[k] = g(rng);
    d *= distance / d.norm();
    for (int k = 0; k < Dim; ++k) x[i + std::size_t(k)] += d[k];
  }
}

template <int Dim>
void run(benchmark::State& state, ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, NoNodes& nodes,
         bool moved = false) {
  const Real skin = 0.002;
  ContactDetector<Dim, LinearSpringMohrCoulomb<Dim>> det(law<Dim>(), 1.0, skin);
  det.compute(p, boundary, nodes.fields(), 1e-6);  // builds the lists
  if (moved) {  // everything a quarter skin from where the lists were built (no rebuild: under skin/2)
    std::mt19937_64 rng(5);
    displace<Dim>(p.positions(), 0.25 * skin, rng);
    displace<Dim>(nodes.x, 0.25 * skin, rng);
  }
  det.compute(p, boundary, nodes.fields(), 1e-6);  // both contact buffers at full size (steady state)
  Index contacts = 0;
  for (auto _ : state) {
    det.compute(p, boundary, nodes.fields(), 1e-6);
    contacts += det.size();
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(contacts);
  state.counters["contacts_per_particle"] = double(det.size()) / double(p.size());
  state.counters["particle_steps_per_second"] =
      benchmark::Counter(double(p.size()) * double(state.iterations()), benchmark::Counter::kIsRate);
  if (det.n_builds() != 1) state.SkipWithError("the lists were rebuilt during the timing");
}

template <int Dim>
void BM_ParticleParticle(benchmark::State& state) {
  const Index n = Index(state.range(0));
  const Index side = Index(std::ceil(std::pow(double(n), 1.0 / Dim)));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<Real> jitter(-1e-5, 1e-5);
  ParticleSet<Dim> p;
  const Real r = 0.01, spacing = 0.0199;  // 0.1 mm overlap with each lattice neighbour
  for (Index i = 0; i < n; ++i) {
    Vec<Dim> x;
    Index rest = i;
    for (int k = 0; k < Dim; ++k) {
      x[k] = Real(rest % side) * spacing + jitter(rng);
      rest /= side;
    }
    p.add(x, r, 2000);
  }
  NoNodes nodes;
  BlockBoundary<Dim> none;
  run<Dim>(state, p, none, nodes);
}

/// N particles in a square (2D: a row) resting on a floor of facets of the particles' size.
template <int Dim>
void floor_scene(benchmark::State& state, bool moved = false) {
  const Index n = Index(state.range(0));
  const Index side = Dim == 2 ? n : Index(std::ceil(std::sqrt(double(n))));
  const Real r = 0.01, cell = 0.025;
  NoNodes nodes;
  std::vector<Facet> facets;
  const Index m = Index(std::ceil(Real(side) * cell / (2 * r))) + 1;  // floor cells per side
  if constexpr (Dim == 2) {
    for (Index a = 0; a <= m; ++a) nodes.x.insert(nodes.x.end(), {Real(a) * 2 * r, 0.0});
    for (Index a = 0; a < m; ++a) {
      Facet f;
      f.nodes = {a + 1, a, -1, -1};  // right to left: outward normal +y
      f.size = 2;
      facets.push_back(f);
    }
  } else {
    for (Index b = 0; b <= m; ++b)
      for (Index a = 0; a <= m; ++a) nodes.x.insert(nodes.x.end(), {Real(a) * 2 * r, Real(b) * 2 * r, 0.0});
    auto id = [&](Index a, Index b) { return b * (m + 1) + a; };
    for (Index b = 0; b < m; ++b)
      for (Index a = 0; a < m; ++a) {
        Facet f1, f2;
        f1.nodes = {id(a, b), id(a + 1, b), id(a + 1, b + 1), -1};
        f2.nodes = {id(a, b), id(a + 1, b + 1), id(a, b + 1), -1};
        f1.size = f2.size = 3;
        facets.push_back(f1);
        facets.push_back(f2);
      }
  }
  nodes.v.assign(nodes.x.size(), 0);
  nodes.inv.assign(nodes.x.size(), 0);
  nodes.f.assign(nodes.x.size(), 0);
  ParticleSet<Dim> p;
  for (Index i = 0; i < n; ++i) {
    Vec<Dim> x;
    x[0] = r + Real(i % side) * cell + 0.003 * Real(i % 7);
    if constexpr (Dim == 3) x[1] = r + Real(i / side) * cell + 0.003 * Real(i % 5);
    x[Dim - 1] = r - 1e-4;
    p.add(x, r, 2000);
  }
  BlockBoundary<Dim> boundary;
  boundary.set(facets);
  run<Dim>(state, p, boundary, nodes, moved);
}

void BM_ParticleEdge(benchmark::State& state) { floor_scene<2>(state); }
void BM_ParticleFace(benchmark::State& state) { floor_scene<3>(state); }
void BM_ParticleEdgeMoved(benchmark::State& state) { floor_scene<2>(state, true); }
void BM_ParticleFaceMoved(benchmark::State& state) { floor_scene<3>(state, true); }
}  // namespace

BENCHMARK_TEMPLATE(BM_ParticleParticle, 2)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ParticleParticle, 3)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParticleEdge)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParticleFace)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParticleEdgeMoved)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParticleFaceMoved)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
