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

/// All (particle, facet) pairs tested against the facets' bounding boxes.
template <int Dim>
[[nodiscard]] std::vector<CandidatePair> brute_force_facet_pairs(std::span<const Real> x, std::span<const Real> r,
                                                                 std::span<const Real> box_lo,
                                                                 std::span<const Real> box_hi, Real skin) {
  std::vector<CandidatePair> pairs;
  const Index n = Index(r.size()), n_facets = Index(box_lo.size() / Dim);
  for (Index i = 0; i < n; ++i)
    for (Index f = 0; f < n_facets; ++f)
      if (box_within_skin<Dim>(x, r, i, box_lo, box_hi, f, skin)) pairs.emplace_back(i, f);
  return pairs;
}

}  // namespace femdem::contact
