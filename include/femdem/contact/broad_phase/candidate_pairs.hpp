#pragma once
/// \file contact/broad_phase/candidate_pairs.hpp
/// What every broad phase produces: the particle pairs (i < j) whose surfaces are closer than the
/// skin, |x_i − x_j| < r_i + r_j + skin, in ascending (i, j) order — one list, the same for every
/// broad phase, so that a fast one can be checked against brute force pair by pair.
#include "femdem/core/parallel.hpp"
#include "femdem/core/types.hpp"

#include <algorithm>
#include <span>
#include <utility>
#include <vector>

namespace femdem::contact {

using CandidatePair = std::pair<Index, Index>;

/// Whether particles i and j are candidates (the test every broad phase applies).
template <int Dim>
[[nodiscard]] inline bool within_skin(std::span<const Real> x, std::span<const Real> r, Index i, Index j, Real skin) {
  Real d2 = 0;
  for (int k = 0; k < Dim; ++k) {
    const Real d = x[std::size_t(i) * Dim + k] - x[std::size_t(j) * Dim + k];
    d2 += d * d;
  }
  const Real reach = r[std::size_t(i)] + r[std::size_t(j)] + skin;
  return d2 < reach * reach;
}

/// Whether particle i and the box [lo_f, hi_f] of facet f are candidates: the box lies closer
/// than r_i + skin to the centre (boxes: n_facets × Dim corners).
template <int Dim>
[[nodiscard]] inline bool box_within_skin(std::span<const Real> x, std::span<const Real> r, Index i,
                                          std::span<const Real> lo, std::span<const Real> hi, Index f, Real skin) {
  Real d2 = 0;
  for (int k = 0; k < Dim; ++k) {
    const Real c = x[std::size_t(i) * Dim + k];
    const Real a = lo[std::size_t(f) * Dim + k], b = hi[std::size_t(f) * Dim + k];
    const Real d = c < a ? a - c : (c > b ? c - b : 0);
    d2 += d * d;
  }
  const Real reach = r[std::size_t(i)] + skin;
  return d2 < reach * reach;
}

/// Whether some particle moved more than skin/2 since the positions of the last build (or the
/// count changed): when a Verlet list must be rebuilt. Every step asks: chunks on `threads`.
template <int Dim>
[[nodiscard]] inline bool moved_half_skin(std::span<const Real> x, std::span<const Real> x_at_build, Real skin,
                                          int threads = 1) {
  if (x.size() != x_at_build.size()) return true;
  const Real limit2 = 0.25 * skin * skin;
  const auto moved = parallel::map_chunks<char>(Index(x.size() / Dim), threads, [&](Index lo, Index hi) -> char {
    for (std::size_t i = std::size_t(lo) * Dim; i < std::size_t(hi) * Dim; i += Dim) {
      Real d2 = 0;
      for (int k = 0; k < Dim; ++k) d2 += (x[i + k] - x_at_build[i + k]) * (x[i + k] - x_at_build[i + k]);
      if (d2 > limit2) return 1;
    }
    return 0;
  });
  return std::find(moved.begin(), moved.end(), char(1)) != moved.end();
}

}  // namespace femdem::contact
