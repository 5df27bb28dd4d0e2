// The deterministic loops and their thread pool (core/parallel.hpp, core/thread_pool.hpp): how
// [0, n) is cut depends on n alone and covers it exactly; every chunk runs once on any number of
// threads (more than the cores too); a chunk's exception reaches the caller; a loop started
// inside a chunk runs serially; the cores come from the process's affinity mask.
#include "femdem/contact/partner_index.hpp"
#include "femdem/core/parallel.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <atomic>
#include <numeric>
#include <stdexcept>
#include <thread>

#if defined(__linux__)
#include <sched.h>
#endif

using namespace femdem;

TEST_CASE("chunks depend on the number of items only and cover it exactly", "[unit][parallel]") {
  using parallel::ChunkPlan;
  for (Index n : {0, 1, 63, 64, 65, 7731, 16384, 16385, 100000, 1000000}) {
    const ChunkPlan plan(n);
    INFO("n = " << n << ": " << plan.count << " chunks of " << plan.size);
    Index covered = 0;
    for (Index c = 0; c < plan.count; ++c) {
      CHECK(plan.begin(c) == covered);
      CHECK(plan.end(c) > plan.begin(c));
      covered = plan.end(c);
    }
    CHECK(covered == n);
    CHECK(plan.count <= ChunkPlan::target_chunks);
    if (n >= ChunkPlan::min_chunk) CHECK(plan.size >= ChunkPlan::min_chunk);
  }
  // the seed's UCS mesh (7,731 elements) is cut into 121 chunks: dozens of threads can share it
  // (the fixed 2048 of before gave 4)
  CHECK(ChunkPlan(7731).count == 121);
  CHECK(ChunkPlan(1000000).count == 256);
  CHECK(ChunkPlan(1000000).size == 3907);
}

TEST_CASE("every chunk runs once, on 1 to 7 threads, and partial sums come out in chunk order", "[unit][parallel]") {
  const Index n = 100000;
  std::vector<Real> values(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) values[std::size_t(i)] = 1.0 / Real(1 + i % 977) * (i % 2 ? 1 : -1e3);
  const auto reference = parallel::sum_chunks<1>(n, 1, [&](Index lo, Index hi) {
    std::array<Real, 1> s{};
    for (Index i = lo; i < hi; ++i) s[0] += values[std::size_t(i)];
    return s;
  });
  for (int threads : {1, 2, 3, 7, 16}) {
    INFO(threads << " threads");
    std::vector<std::atomic<int>> runs(std::size_t(parallel::chunk_count(n)));
    parallel::for_each_chunk(n, threads, [&](Index c, Index, Index) { runs[std::size_t(c)].fetch_add(1); });
    bool once = true;
    for (const auto& r : runs) once = once && r.load() == 1;
    CHECK(once);
    const auto sum = parallel::sum_chunks<1>(n, threads, [&](Index lo, Index hi) {
      std::array<Real, 1> s{};
      for (Index i = lo; i < hi; ++i) s[0] += values[std::size_t(i)];
      return s;
    });
    CHECK(sum[0] == reference[0]);  // the same bits
  }
  // the exact sum differs from the chunked one in the last bits only
  CHECK(reference[0] == Approx(std::accumulate(values.begin(), values.end(), Real(0))).epsilon(1e-12));
}

TEST_CASE("a chunk's exception reaches the caller, and the pool runs the next loop", "[unit][parallel]") {
  const Index n = 10000;
  for (int threads : {1, 2, 7}) {
    INFO(threads << " threads");
    std::atomic<int> ran{0};
    auto throwing = [&](Index c, Index, Index) {
      ran.fetch_add(1);
      if (c == 5 || c == 100) throw std::runtime_error(fmt::format("chunk {}", c));
    };
    try {
      parallel::for_each_chunk(n, threads, throwing);
      FAIL("no exception");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()) == "chunk 5");  // the lowest chunk's, whatever thread ran it
    }
    CHECK(ran.load() == parallel::chunk_count(n));  // the other chunks still ran
    std::atomic<Index> items{0};
    parallel::for_chunks(n, threads, [&](Index lo, Index hi) { items.fetch_add(hi - lo); });
    CHECK(items.load() == n);
  }
}

TEST_CASE("a loop inside a chunk runs serially and completes", "[unit][parallel]") {
  std::atomic<Index> inner{0};
  parallel::for_chunks(5000, 3, [&](Index lo, Index hi) {
    for (Index i = lo; i < hi; ++i)
      parallel::for_chunks(200, 3, [&](Index a, Index b) { inner.fetch_add(b - a); });
  });
  CHECK(inner.load() == 5000 * 200);
}

TEST_CASE("two threads' loops share the pool: each completes with its own results", "[unit][parallel]") {
  auto sum_to = [](Index n) {
    return parallel::sum_chunks<1>(n, 2, [](Index lo, Index hi) {
      std::array<Real, 1> s{};
      for (Index i = lo; i < hi; ++i) s[0] += Real(i);
      return s;
    })[0];
  };
  Real a = 0, b = 0;
  std::thread other([&] {
    for (int k = 0; k < 200; ++k) a += sum_to(20000);
  });
  for (int k = 0; k < 200; ++k) b += sum_to(30000);
  other.join();
  CHECK(a == 200 * (20000.0 * 19999.0 / 2));
  CHECK(b == 200 * (30000.0 * 29999.0 / 2));
}

TEST_CASE("the cores available are those of the affinity mask", "[unit][parallel]") {
  const int cores = parallel::available_cores();
  CHECK(cores >= 1);
#if defined(__linux__)
  cpu_set_t set;
  CPU_ZERO(&set);
  REQUIRE(sched_getaffinity(0, sizeof(set), &set) == 0);
  CHECK(cores == CPU_COUNT(&set));
#endif
  CHECK(cores <= int(std::max(1u, std::thread::hardware_concurrency())));
}

TEST_CASE("the pool counts its loops: shared with the workers or run alone while backing off", "[unit][parallel]") {
  auto& pool = parallel::ChunkPool::instance();
  const auto before = pool.statistics();
  std::atomic<long> items{0};
  for (int loop = 0; loop < 10; ++loop) parallel::for_chunks(10'000, 2, [&](Index lo, Index hi) { items += hi - lo; });
  parallel::for_chunks(10'000, 1, [&](Index lo, Index hi) { items += hi - lo; });  // one thread: not the pool's
  const auto after = pool.statistics();
  CHECK(items == 110'000);
  CHECK((after.loops_shared - before.loops_shared) + (after.loops_backed_off - before.loops_backed_off) == 10);
}

TEST_CASE("the partner index lists the pairs across chunks by second particle, in candidate order", "[unit][parallel]") {
  // 200 particles: chunks of 64 ([0, 64), [64, 128), [128, 192), [192, 200))
  REQUIRE(parallel::ChunkPlan(200).size == 64);
  const std::vector<contact::CandidatePair> pairs{{0, 1}, {0, 100}, {10, 130}, {63, 64}, {70, 100}, {70, 130}, {150, 199}};
  contact::detail::PartnerIndex index;
  index.build(pairs, 200);
  REQUIRE(index.offsets.size() == 201);
  auto of = [&](Index j) {
    return std::vector<Index>(index.pairs.begin() + index.offsets[std::size_t(j)], index.pairs.begin() + index.offsets[std::size_t(j) + 1]);
  };
  CHECK(of(1).empty());                               // (0, 1): one chunk
  CHECK(of(100) == std::vector<Index>{1});            // (0, 100) crosses; (70, 100) does not
  CHECK(of(130) == std::vector<Index>{2, 5});         // (10, 130) and (70, 130), ascending
  CHECK(of(64) == std::vector<Index>{3});             // (63, 64): the chunks' boundary
  CHECK(of(199) == std::vector<Index>{6});
  CHECK(index.pairs.size() == 5);
  // the particles that receive reactions from other chunks, ascending: only they are gathered
  CHECK(index.receivers == std::vector<Index>{64, 100, 130, 199});
  index.build({{0, 1}, {70, 100}}, 200);  // rebuilt for other lists: none crosses
  CHECK(index.receivers.empty());
  CHECK(index.pairs.empty());
}
