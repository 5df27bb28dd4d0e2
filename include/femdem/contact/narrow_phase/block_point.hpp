#pragma once
/// \file contact/narrow_phase/block_point.hpp
/// The point of a block's boundary nearest to a particle's centre, as the narrow phases report
/// it: the feature it lies on (a facet's interior, an edge, a vertex), the nodes that carry it
/// and their weights (the force on the block goes to those nodes in these proportions).
#include "femdem/core/types.hpp"
#include "femdem/geometry/facet.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace femdem::contact {

enum class Feature : std::uint8_t { facet = 0, edge = 1, vertex = 2 };

template <int Dim>
struct BlockPoint {
  Vec<Dim> point = Vec<Dim>::Zero();   ///< nearest point of the boundary
  Vec<Dim> normal = Vec<Dim>::Zero();  ///< unit, from the boundary towards the particle's centre
  Real distance = 0;                   ///< of the centre along the normal (negative: behind a facet)
  Feature feature = Feature::facet;
  int n_nodes = 0;
  std::array<Index, 4> nodes{-1, -1, -1, -1};  ///< ascending: the feature's identity
  std::array<Real, 4> weights{};
};

/// Sorts a feature's nodes (and their weights) so that the node list names the feature.
/// (A sorting network of compare-exchanges without branches: the order of a facet's nodes is
/// as good as random to a branch predictor, and this runs for every contact of every pass.)
template <int Dim>
inline void canonical_order(BlockPoint<Dim>& p) {
  auto exchange = [&p](std::size_t a, std::size_t b) {
    const bool swap = p.nodes[b] < p.nodes[a];
    const Index na = p.nodes[a], nb = p.nodes[b];
    const Real wa = p.weights[a], wb = p.weights[b];
    p.nodes[a] = swap ? nb : na, p.nodes[b] = swap ? na : nb;
    p.weights[a] = swap ? wb : wa, p.weights[b] = swap ? wa : wb;
  };
  switch (p.n_nodes) {
    case 2: exchange(0, 1); break;
    case 3: exchange(0, 1), exchange(1, 2), exchange(0, 1); break;
    case 4: exchange(0, 1), exchange(2, 3), exchange(0, 2), exchange(1, 3), exchange(1, 2); break;
    default: break;
  }
}

/// Whether every node of `part` is a node of `whole` (both canonical).
template <int Dim>
[[nodiscard]] inline bool nodes_within(const BlockPoint<Dim>& part, const BlockPoint<Dim>& whole) {
  for (int a = 0; a < part.n_nodes; ++a) {
    bool found = false;
    for (int b = 0; b < whole.n_nodes; ++b) found = found || whole.nodes[std::size_t(b)] == part.nodes[std::size_t(a)];
    if (!found) return false;
  }
  return true;
}

/// One contact per feature among a particle's candidate points `hits`: drops edge and vertex
/// points held by a touched facet's interior (or, for a vertex, by a kept edge), merges repeats,
/// and sorts by the feature's nodes. `scratch` is working storage.
template <int Dim>
inline void select_features(std::vector<BlockPoint<Dim>>& hits, std::vector<BlockPoint<Dim>>& scratch) {
  if (hits.size() < 2) return;  // (the common case: nothing to drop or merge)
  auto held = [&](const BlockPoint<Dim>& bp) {
    for (const auto& o : hits)
      if (int(o.feature) < int(bp.feature) && nodes_within(bp, o)) return true;
    return false;
  };
  scratch.clear();
  for (const auto& bp : hits)
    if (bp.feature == Feature::facet || !held(bp)) scratch.push_back(bp);
  std::sort(scratch.begin(), scratch.end(), [](const BlockPoint<Dim>& a, const BlockPoint<Dim>& b) { return a.nodes < b.nodes; });
  scratch.erase(std::unique(scratch.begin(), scratch.end(),
                            [](const BlockPoint<Dim>& a, const BlockPoint<Dim>& b) { return a.nodes == b.nodes; }),
                scratch.end());
  hits.swap(scratch);
}

using geometry::segment_parameter;

/// A vertex or edge point: normal from the point to the centre.
template <int Dim>
[[nodiscard]] inline BlockPoint<Dim> feature_point(const Vec<Dim>& x, const Vec<Dim>& point, Feature f, int n,
                                                  const std::array<Index, 4>& nodes, const std::array<Real, 4>& w,
                                                  const Vec<Dim>& fallback_normal) {
  BlockPoint<Dim> p;
  p.point = point;
  const Vec<Dim> d = x - point;
  p.distance = d.norm();
  p.normal = p.distance > 0 ? Vec<Dim>(d / p.distance) : fallback_normal;
  p.feature = f;
  p.n_nodes = n;
  p.nodes = nodes;
  p.weights = w;
  canonical_order(p);
  return p;
}

}  // namespace femdem::contact
