#pragma once
/// \file contact/narrow_phase/particle_facet.hpp
/// The narrow phase of a particle against any boundary facet: the nearest point of an edge (2D),
/// a triangle or a quad (3D) from the facet's nodes, and the cheap test that a facet is clearly
/// out of reach (which spares the exact classification).
#include "femdem/contact/narrow_phase/particle_edge.hpp"
#include "femdem/contact/narrow_phase/particle_face.hpp"
#include "femdem/mesh/mesh.hpp"

#include <span>

namespace femdem::contact {

/// Node a's position of a facet (positions: nodes × Dim).
template <int Dim>
[[nodiscard]] inline Vec<Dim> facet_node(const Facet& facet, int a, std::span<const Real> position) {
  return Eigen::Map<const Vec<Dim>>(position.data() + std::size_t(facet.nodes[std::size_t(a)]) * Dim);
}

/// Whether a triangle or an edge is clearly (by 1e-6 r, far above rounding) farther than r from
/// x: the exact classification of nearest_point() is then not needed. False for quads (the
/// patch's nearest point comes from Newton, not a bound) and NaN.
template <int Dim>
[[nodiscard]] inline bool beyond_reach(const Facet& facet, const Vec<Dim>& x, Real r, std::span<const Real> position) {
  const Real reach = r * (1 + 1e-6);
  if constexpr (Dim == 3) {
    if (facet.size != 3) return false;
    return squared_distance_to_triangle(x, facet_node<3>(facet, 0, position), facet_node<3>(facet, 1, position),
                                        facet_node<3>(facet, 2, position)) > reach * reach;
  } else {
    const Vec<2> a = facet_node<2>(facet, 0, position), b = facet_node<2>(facet, 1, position);
    return (x - (a + geometry::segment_parameter<2>(x, a, b) * (b - a))).squaredNorm() > reach * reach;
  }
}

/// The point of the facet nearest to x: its feature, nodes and weights.
template <int Dim>
[[nodiscard]] inline BlockPoint<Dim> nearest_point(const Facet& facet, const Vec<Dim>& x, std::span<const Real> position) {
  auto at = [&](int a) { return facet_node<Dim>(facet, a, position); };
  if constexpr (Dim == 2) {
    return nearest_on_edge(x, at(0), at(1), facet.nodes[0], facet.nodes[1]);
  } else {
    if (facet.size == 3) return nearest_on_triangle(x, {at(0), at(1), at(2)}, {facet.nodes[0], facet.nodes[1], facet.nodes[2]});
    return nearest_on_quad(x, {at(0), at(1), at(2), at(3)}, facet.nodes);
  }
}

}  // namespace femdem::contact
