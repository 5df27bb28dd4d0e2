#pragma once
/// \file core/parallel.hpp
/// Deterministic loops. Work is cut into chunks whose size depends on the number of items only
/// (never on the thread count); partial results are kept per chunk and combined in chunk order,
/// so that a run gives the same bits with 1 or N threads. The chunks run on the calling thread
/// and the workers of the ChunkPool (core/thread_pool.hpp), claimed one at a time: a thread
/// that is late or descheduled takes fewer chunks, and the others do not wait for it.
#include "femdem/core/thread_pool.hpp"
#include "femdem/core/types.hpp"

#include <algorithm>
#include <array>
#include <vector>

namespace femdem::parallel {

/// How [0, n) is cut: about `target_chunks` chunks (enough to balance dozens of threads), none
/// smaller than `min_chunk` items (so that claiming one costs little against its work). A
/// function of n alone: changing these constants changes the order of sums.
struct ChunkPlan {
  static constexpr Index target_chunks = 256;
  static constexpr Index min_chunk = 64;

  Index n = 0, size = 1, count = 0;

  explicit ChunkPlan(Index items)
      : n(items), size(std::max(min_chunk, (items + target_chunks - 1) / target_chunks)), count((items + size - 1) / size) {}
  [[nodiscard]] Index begin(Index chunk) const { return chunk * size; }
  [[nodiscard]] Index end(Index chunk) const { return std::min(n, (chunk + 1) * size); }
};

[[nodiscard]] inline Index chunk_count(Index n) { return ChunkPlan(n).count; }

/// Calls body(chunk, begin, end) on every chunk of [0, n); chunks run concurrently when threads > 1.
template <class Body>
void for_each_chunk(Index n, int threads, Body&& body) {
  const ChunkPlan plan(n);
  auto run_chunk = [&](Index c) { body(c, plan.begin(c), plan.end(c)); };
  ChunkPool::instance().run(plan.count, threads, run_chunk);
}

/// Calls body(begin, end) on every chunk of [0, n); chunks run concurrently when threads > 1.
template <class Body>
void for_chunks(Index n, int threads, Body&& body) {
  for_each_chunk(n, threads, [&](Index, Index begin, Index end) { body(begin, end); });
}

/// Runs body(begin, end) -> R on every chunk and returns the results in chunk order.
template <class R, class Body>
[[nodiscard]] std::vector<R> map_chunks(Index n, int threads, Body&& body) {
  std::vector<R> parts(static_cast<std::size_t>(chunk_count(n)));
  for_each_chunk(n, threads, [&](Index c, Index begin, Index end) { parts[static_cast<std::size_t>(c)] = body(begin, end); });
  return parts;
}

/// map_chunks() for results that do not depend on where [0, n) is cut — exact sums
/// (core/exact_sum.hpp), lists joined in chunk order, a first item: as few chunks as keep the
/// threads busy (one on one thread, eight per thread, never more than ChunkPlan's), so that a
/// heavy result is made and joined a few times per loop instead of once per 64 items.
template <class R, class Body>
[[nodiscard]] std::vector<R> map_coarse_chunks(Index n, int threads, Body&& body) {
  const Index count = std::min(chunk_count(n), threads <= 1 ? Index(1) : Index(8) * threads);
  std::vector<R> parts(static_cast<std::size_t>(count));
  if (count == 0) return parts;
  const Index size = (n + count - 1) / count;
  auto run_chunk = [&](Index c) { parts[static_cast<std::size_t>(c)] = body(c * size, std::min(n, (c + 1) * size)); };
  ChunkPool::instance().run(count, threads, run_chunk);
  return parts;
}

/// Sums N quantities over [0, n): body(begin, end) returns the partial sums of one chunk.
/// The chunk partials are added in chunk order, whatever the thread count.
template <std::size_t N, class Body>
[[nodiscard]] std::array<Real, N> sum_chunks(Index n, int threads, Body&& body) {
  std::array<Real, N> total{};
  for (const auto& part : map_chunks<std::array<Real, N>>(n, threads, body))
    for (std::size_t k = 0; k < N; ++k) total[k] += part[k];
  return total;
}

}  // namespace femdem::parallel
