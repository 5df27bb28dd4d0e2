#pragma once
/// \file contact/narrow_phase/particle_facet.hpp
/// The narrow phase of a particle against any boundary facet: the nearest point of an edge (2D),
/// a triangle or a quad (3D) from the facet's nodes, and the cheap test that a facet is clearly
/// out of reach (which spares the exact classification).
#include "femdem/contact/narrow_phase/particle_edge.hpp"
#include "femdem/contact/narrow_phase/particle_face.hpp"
#include "femdem/mesh/mesh.hpp"

#include <cmath>
#include <span>

namespace femdem::contact {

/// Node a's position of a facet (positions: nodes × Dim).
template <int Dim>
[[nodiscard]] inline Vec<Dim> facet_node(const Facet& facet, int a, std::span<const Real> position) {
  return Eigen::Map<const Vec<Dim>>(position.data() + std::size_t(facet.nodes[std::size_t(a)]) * Dim);
}

/// The squared distance from x to a triangle or an edge in plain doubles; −1 for a quad (the
/// patch's nearest point comes from Newton, not a bound). NaN for a NaN corner.
template <int Dim>
[[nodiscard]] inline Real squared_distance_or_none(const Facet& facet, const Vec<Dim>& x, std::span<const Real> position) {
  if constexpr (Dim == 3) {
    if (facet.size != 3) return -1;
    return squared_distance_to_triangle(x, facet_node<3>(facet, 0, position), facet_node<3>(facet, 1, position),
                                        facet_node<3>(facet, 2, position));
  } else {
    return geometry::squared_distance_to_segment<2>(x, facet_node<2>(facet, 0, position), facet_node<2>(facet, 1, position));
  }
}

/// A lower bound of the distance from x to the facet: the distance less 1e-9 of it (far above
/// its rounding); 0 for a quad.
template <int Dim>
[[nodiscard]] inline Real distance_lower_bound(const Facet& facet, const Vec<Dim>& x, std::span<const Real> position) {
  const Real d2 = squared_distance_or_none<Dim>(facet, x, position);
  return d2 > 0 ? std::sqrt(d2) * (1 - 1e-9) : 0;
}

/// Whether the facet is clearly (by 1e-6 r) farther than r from x: the test of the detector's
/// reachable facets, and what spares an edge its nearest point. False for quads and NaN.
template <int Dim>
[[nodiscard]] inline bool beyond_reach(const Facet& facet, const Vec<Dim>& x, Real r, std::span<const Real> position) {
  const Real reach = r * (1 + 1e-6);
  return squared_distance_or_none<Dim>(facet, x, position) > reach * reach;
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

/// Whether x lies nearer than r to the facet (either side of a face); then `out` is the facet's
/// nearest point (nearest_point()). Triangles in one pass; edges and quads spared by beyond_reach()
/// where they can be.
template <int Dim>
[[nodiscard, gnu::always_inline]] inline bool touching(const Facet& facet, const Vec<Dim>& x, Real r, std::span<const Real> position, BlockPoint<Dim>& out) {
  if constexpr (Dim == 3)
    if (facet.size == 3)
      return touching_triangle(x, r, {facet_node<3>(facet, 0, position), facet_node<3>(facet, 1, position), facet_node<3>(facet, 2, position)},
                               {facet.nodes[0], facet.nodes[1], facet.nodes[2]}, out);
  if (beyond_reach<Dim>(facet, x, r, position)) return false;
  out = nearest_point<Dim>(facet, x, position);
  return (out.distance < r) && (out.distance > -r);
}

}  // namespace femdem::contact
