#pragma once
/// \file contact/narrow_phase/particle_face.hpp
/// The seed's point-face contact (3D) on triangles and quadrilaterals: a particle touches a face
/// when its centre's projection lies inside the face and is nearer than R; the weights are
/// barycentric (triangle, by Voronoi regions in plain doubles with a band at the edges) or
/// bilinear (quadrilateral: exact predicates, Newton on the patch). Otherwise the nearest point
/// is on an edge (linear weights) or a vertex.
#include "femdem/contact/narrow_phase/block_point.hpp"
#include "femdem/geometry/facet.hpp"

namespace femdem::contact {

namespace detail {
/// Nearest point of the face's boundary loop (n corners) to x: an edge or a vertex point.
inline BlockPoint<3> nearest_on_loop(const Vec<3>& x, const Vec<3>* c, const Index* nodes, int n, const Vec<3>& normal) {
  const geometry::LoopPoint l = geometry::nearest_on_loop(x, c, n);
  const int a = l.edge, b = (a + 1) % n;
  if (l.on_edge)
    return feature_point<3>(x, geometry::loop_point(l, c, n), Feature::edge, 2, {nodes[a], nodes[b], -1, -1},
                            {1 - l.t, l.t, 0, 0}, normal);
  return feature_point<3>(x, c[l.vertex], Feature::vertex, 1, {nodes[l.vertex], -1, -1, -1}, {1, 0, 0, 0}, normal);
}
}  // namespace detail

using geometry::squared_distance_to_triangle;

namespace detail {
/// The barycentric band of a triangle's interior (geometry::nearest_on_triangle): a point inside
/// nearer an edge than 1e-9 of the triangle's height touches the edge instead. Far above the
/// rounding of the coordinates (about 1e-15 (1 + r/h) / sin²θ for a particle of radius r on a
/// triangle of size h and smallest angle θ), far below anything the forces can tell.
inline constexpr Real facet_band = 1e-9;

/// The BlockPoint of a triangle's nearest point t to x (normal and signed distance of the face),
/// written into p.
[[gnu::always_inline]] inline void triangle_block_point(const Vec<3>& x, const geometry::TrianglePoint& t,
                                                        const std::array<Vec<3>, 3>& c, const std::array<Index, 3>& nodes,
                                                        BlockPoint<3>& p) {
  const Vec<3> n_raw = (c[1] - c[0]).cross(c[2] - c[0]);
  const Real twice_area = n_raw.norm();
  const Vec<3> normal = twice_area > 0 ? Vec<3>(n_raw / twice_area) : Vec<3>::Unit(2);
  if (t.n == 3) {
    p.distance = (x - c[0]).dot(normal);
    p.point = x - p.distance * normal;
    p.normal = normal;
    p.feature = Feature::facet;
  } else {
    p.point = t.point;
    const Vec<3> d = x - t.point;
    p.distance = d.norm();
    p.normal = p.distance > 0 ? Vec<3>(d / p.distance) : normal;
    p.feature = t.n == 2 ? Feature::edge : Feature::vertex;
  }
  p.n_nodes = t.n;
  p.nodes = {-1, -1, -1, -1};
  p.weights = {0, 0, 0, 0};
  for (int a = 0; a < t.n; ++a) {  // the feature's corners: all three, an edge's two, or one
    const auto k = std::size_t(t.n == 3 ? a : t.corners[std::size_t(a)]);
    p.nodes[std::size_t(a)] = nodes[k];
    p.weights[std::size_t(a)] = t.weights[k];
  }
  canonical_order(p);
}
}  // namespace detail

/// Nearest point of a boundary triangle (nodes in outward right-hand order) to x: its interior
/// (barycentric weights, the face's normal, signed distance), an edge or a vertex, by the
/// triangle's Voronoi regions in plain doubles with the interior's band (detail::facet_band).
/// Neighbours agree without exact predicates: a point near a shared edge is the edge's point for
/// one or both, and the detector's feature selection keeps one contact.
[[nodiscard]] inline BlockPoint<3> nearest_on_triangle(const Vec<3>& x, const std::array<Vec<3>, 3>& c,
                                                       const std::array<Index, 3>& nodes) {
  BlockPoint<3> p;
  detail::triangle_block_point(x, geometry::nearest_on_triangle(x, c[0], c[1], c[2], detail::facet_band), c, nodes, p);
  return p;
}

/// Whether x lies nearer than r to a boundary triangle (within r of its face, either side); then
/// `out` is its nearest point as nearest_on_triangle() gives it. One pass of the regions: the
/// point of a triangle out of reach is never assembled.
[[nodiscard, gnu::always_inline]] inline bool touching_triangle(const Vec<3>& x, Real r, const std::array<Vec<3>, 3>& c,
                                                               const std::array<Index, 3>& nodes, BlockPoint<3>& out) {
  const geometry::TrianglePoint t = geometry::nearest_on_triangle(x, c[0], c[1], c[2], detail::facet_band);
  if (!((x - t.point).squaredNorm() < r * r * (1 + 1e-6))) return false;  // (and NaN)
  detail::triangle_block_point(x, t, c, nodes, out);
  return out.distance < r && out.distance > -r;
}

/// Nearest point of a boundary quadrilateral (nodes in outward right-hand order) to x.
[[nodiscard]] inline BlockPoint<3> nearest_on_quad(const Vec<3>& x, const std::array<Vec<3>, 4>& c,
                                                   const std::array<Index, 4>& nodes) {
  const Vec<3> n_raw = (c[2] - c[0]).cross(c[3] - c[1]);
  const Vec<3> mean_normal = n_raw.norm() > 0 ? Vec<3>(n_raw.normalized()) : Vec<3>::Unit(2);
  if (geometry::project_on_quad(x, c[0], c[1], c[2], c[3]) == geometry::Projection::inside) {
    const geometry::PatchPoint patch = geometry::nearest_on_patch(x, c);
    BlockPoint<3> p;
    p.point = patch.point;
    const Vec<3> n_local = patch.tangent_xi.cross(patch.tangent_eta);
    p.normal = n_local.norm() > 0 ? Vec<3>(n_local.normalized()) : mean_normal;
    p.distance = (x - p.point).dot(p.normal);
    p.feature = Feature::facet;
    p.n_nodes = 4;
    p.nodes = nodes;
    p.weights = patch.weights;
    canonical_order(p);
    return p;
  }
  return detail::nearest_on_loop(x, c.data(), nodes.data(), 4, mean_normal);
}

}  // namespace femdem::contact
