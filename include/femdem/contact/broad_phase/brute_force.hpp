#pragma once
/// \file contact/broad_phase/brute_force.hpp
/// All N(N−1)/2 pairs tested: the oracle the cell grid is tested against (and a fine broad phase
/// for a few dozen particles).
#include "femdem/contact/broad_phase/candidate_pairs.hpp"

namespace femdem::contact {

template <int Dim>
[[nodiscard]] std::vector<CandidatePair> brute_force_pairs(std::span<const Real> x, std::span<const Real> r, Real skin) {
  std::vector<CandidatePair> pairs;
  const Index n = Index(r.size());
  for (Index i = 0; i < n; ++i)
    for (Index j = i + 1; j < n; ++j)
      if (within_skin<Dim>(x, r, i, j, skin)) pairs.emplace_back(i, j);
  return pairs;
}

}  // namespace femdem::contact
