#pragma once
/// \file contact/narrow_phase/particle_edge.hpp
/// The seed's point-edge contact (2D): a particle touches a boundary edge ij when its centre's
/// projection lies on the edge and d = |V·n| < R; the weights are w_i = d_jk / d_ij and
/// w_j = d_ik / d_ij (k the projection). A projection strictly inside the edge (exact predicate)
/// makes a facet contact; on or beyond an end, the nearest point is the end node, a vertex
/// contact that the detector keeps once however many edges meet there.
#include "femdem/contact/narrow_phase/block_point.hpp"
#include "femdem/geometry/predicates.hpp"

namespace femdem::contact {

/// Nearest point of boundary edge a→b (outward normal to the right of a→b, as the skin orders
/// it) to x. na, nb: the nodes.
[[nodiscard]] inline BlockPoint<2> nearest_on_edge(const Vec<2>& x, const Vec<2>& a, const Vec<2>& b, Index na, Index nb) {
  const Vec<2> e = b - a;
  const Real length = e.norm();
  const Vec<2> outward = length > 0 ? Vec<2>(Vec<2>(e[1], -e[0]) / length) : Vec<2>::Unit(1);
  if (geometry::project_on_segment(x, a, b) == geometry::Projection::inside) {
    BlockPoint<2> p;
    const Real t = (x - a).dot(e) / (length * length);
    p.point = a + t * e;
    p.normal = outward;
    p.distance = (x - a).dot(outward);
    p.feature = Feature::facet;
    p.n_nodes = 2;
    p.nodes = {na, nb, -1, -1};
    p.weights = {1 - t, t, 0, 0};  // w_i = d_jk / d_ij, w_j = d_ik / d_ij
    canonical_order(p);
    return p;
  }
  const bool at_a = (x - a).squaredNorm() <= (x - b).squaredNorm();
  return feature_point<2>(x, at_a ? a : b, Feature::vertex, 1, {at_a ? na : nb, -1, -1, -1}, {1, 0, 0, 0}, outward);
}

}  // namespace femdem::contact
