// The broad phase: CellGrid<Dim>::build() over N particles (a full rebuild: counting sort into the
// cells, then the loop over particles), in 2D and 3D, 1e3 to 1e6 particles, polydisperse
// (radii 0.5–1.5 r), solid fraction about 0.4, overlaps allowed.
//
//   BM_BroadPhaseBuild<Dim>/N             particles stored in cell (row-major) order, as a scene
//                                         sorted after its packing is
//   BM_BroadPhaseBuildRandomOrder<Dim>/N  the same particles numbered at random
//
// items_per_second = particles per second (one thread); counters: candidate pairs per particle,
// seconds per particle (the O(N) check: cost per particle at 1e6 against 1e4).
#include <femdem/contact/broad_phase/cell_grid.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

using namespace femdem;

namespace {
template <int Dim>
struct Scene {
  std::vector<Real> x, r;
};

template <int Dim>
Scene<Dim> make_scene(Index n, bool cell_order) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<Real> u(0, 1);
  const Real r0 = 0.01, fill = 0.4;
  const Real volume = Real(n) * (Dim == 2 ? 3.1416 * r0 * r0 : 4.19 * r0 * r0 * r0) / fill;
  const Real side = std::pow(volume, 1.0 / Dim), cell = 3 * r0;
  Scene<Dim> s;
  s.x.resize(std::size_t(n) * Dim);
  s.r.resize(std::size_t(n));
  for (auto& v : s.x) v = side * u(rng);
  for (auto& v : s.r) v = r0 * (0.5 + u(rng));
  if (cell_order) {
    const auto cells = std::int64_t(side / cell) + 1;
    std::vector<std::int64_t> key(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) {
      std::int64_t k = 0;
      for (int d = Dim - 1; d >= 0; --d) k = k * cells + std::int64_t(s.x[std::size_t(i) * Dim + d] / cell);
      key[std::size_t(i)] = k;
    }
    std::vector<Index> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return key[std::size_t(a)] < key[std::size_t(b)]; });
    Scene<Dim> sorted;
    for (Index i : order) {
      for (int d = 0; d < Dim; ++d) sorted.x.push_back(s.x[std::size_t(i) * Dim + d]);
      sorted.r.push_back(s.r[std::size_t(i)]);
    }
    return sorted;
  }
  return s;
}

template <int Dim>
void run(benchmark::State& state, bool cell_order) {
  const Index n = Index(state.range(0));
  const auto s = make_scene<Dim>(n, cell_order);
  auto grid = contact::CellGrid<Dim>::around(s.x, s.r, 0.001);
  for (auto _ : state) {
    grid.build(s.x, s.r);
    benchmark::DoNotOptimize(grid.pairs().data());
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["pairs_per_particle"] = double(grid.pairs().size()) / double(n);
  state.counters["time_per_particle"] =
      benchmark::Counter(double(state.iterations()) * double(n), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

template <int Dim>
void BM_BroadPhaseBuild(benchmark::State& state) {
  run<Dim>(state, true);
}
template <int Dim>
void BM_BroadPhaseBuildRandomOrder(benchmark::State& state) {
  run<Dim>(state, false);
}
}  // namespace

BENCHMARK_TEMPLATE(BM_BroadPhaseBuild, 2)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_BroadPhaseBuild, 3)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_BroadPhaseBuildRandomOrder, 2)->Arg(10000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_BroadPhaseBuildRandomOrder, 3)->Arg(10000)->Arg(1000000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
