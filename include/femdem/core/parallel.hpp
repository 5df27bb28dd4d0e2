#pragma once
/// \file core/parallel.hpp
/// Deterministic loops. Work is cut into fixed chunks that do not depend on the thread count;
/// partial sums are kept per chunk and added in chunk order, so that a run gives the same bits
/// with 1 or N threads. OpenMP is used when the consumer compiles with it (femdem::headers adds
/// it when it was found); otherwise every loop runs serially with the same chunking.
#include "femdem/core/types.hpp"

#include <algorithm>
#include <array>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#define FEMDEM_PRAGMA(x) _Pragma(#x)
#define FEMDEM_OMP_FOR(threads) FEMDEM_PRAGMA(omp parallel for schedule(static) num_threads(threads))
#else
#define FEMDEM_OMP_FOR(threads)
#endif

namespace femdem::parallel {

/// Items per chunk of every chunked loop. Fixed: changing it changes the order of sums.
inline constexpr Index chunk_size = 2048;

[[nodiscard]] inline Index chunk_count(Index n) { return (n + chunk_size - 1) / chunk_size; }

[[nodiscard]] inline int max_threads() {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Calls body(begin, end) on every chunk of [0, n); chunks run concurrently when threads > 1.
template <class Body>
void for_chunks(Index n, int threads, Body&& body) {
  const Index chunks = chunk_count(n);
  if (threads <= 1 || chunks <= 1) {
    for (Index c = 0; c < chunks; ++c) body(c * chunk_size, std::min(n, (c + 1) * chunk_size));
    return;
  }
  [[maybe_unused]] const int nt = threads;
  FEMDEM_OMP_FOR(nt)
  for (Index c = 0; c < chunks; ++c) body(c * chunk_size, std::min(n, (c + 1) * chunk_size));
}

/// Runs body(begin, end) -> R on every chunk and returns the results in chunk order.
template <class R, class Body>
[[nodiscard]] std::vector<R> map_chunks(Index n, int threads, Body&& body) {
  std::vector<R> parts(static_cast<std::size_t>(chunk_count(n)));
  for_chunks(n, threads, [&](Index begin, Index end) {
    parts[static_cast<std::size_t>(begin / chunk_size)] = body(begin, end);
  });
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
