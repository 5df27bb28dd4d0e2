#pragma once
/// \file contact/broad_phase/brute_force.hpp
/// All N(N−1)/2 pairs tested: the oracle the cell grid is tested against (and a fine broad phase
/// for a few dozen particles). brute_force_pairs() and brute_force_facet_pairs() are the lists;
/// BruteForcePairs<Dim> is the same as a model of BroadPhase (broad_phase.hpp), a Verlet list
/// like the grid's, so that a detector can run on it: ContactDetector<Dim, Law, BruteForcePairs<Dim>>.
#include "femdem/contact/broad_phase/candidate_pairs.hpp"
#include "femdem/core/error.hpp"

#include <fmt/format.h>

#include <cmath>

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

template <int Dim>
class BruteForcePairs {
 public:
  /// The domain is not needed (every pair is tested); cell_size is kept for the detector.
  BruteForcePairs(const Vec<Dim>& /*lo*/, const Vec<Dim>& /*hi*/, Real cell_size, Real skin)
      : cell_size_(cell_size), skin_(skin) {
    if (!(skin >= 0) || !std::isfinite(skin))
      throw InputError("BruteForcePairs", fmt::format("the skin must be non-negative (got {})", skin),
                       "give it in m, e.g. 0.1 r_min");
  }
  void build(std::span<const Real> x, std::span<const Real> r) {
    pairs_ = brute_force_pairs<Dim>(x, r, skin_);
    x_at_build_.assign(x.begin(), x.end());
    ++n_builds_;
  }
  void build_facets(std::span<const Real> x, std::span<const Real> r, std::span<const Real> box_lo,
                    std::span<const Real> box_hi) {
    facet_pairs_ = brute_force_facet_pairs<Dim>(x, r, box_lo, box_hi, skin_);
  }
  [[nodiscard]] const std::vector<CandidatePair>& pairs() const { return pairs_; }
  [[nodiscard]] const std::vector<CandidatePair>& facet_pairs() const { return facet_pairs_; }
  [[nodiscard]] bool needs_rebuild(std::span<const Real> x) const { return moved_half_skin<Dim>(x, x_at_build_, skin_); }
  [[nodiscard]] Index n_builds() const { return n_builds_; }
  [[nodiscard]] Real cell_size() const { return cell_size_; }
  [[nodiscard]] Real skin() const { return skin_; }

  template <class Archive>
  void serialize(Archive& ar) {
    ar(cell_size_, skin_, pairs_, facet_pairs_, x_at_build_, n_builds_);
  }

 private:
  Real cell_size_ = 0, skin_ = 0;
  std::vector<CandidatePair> pairs_, facet_pairs_;
  std::vector<Real> x_at_build_;
  Index n_builds_ = 0;
};

}  // namespace femdem::contact
