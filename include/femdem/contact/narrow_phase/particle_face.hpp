#pragma once
/// \file contact/narrow_phase/particle_face.hpp
/// The seed's point-face contact (3D) on triangles and quadrilaterals: a particle touches a face
/// when its centre's projection lies inside the face (exact predicates) and is nearer than R;
/// the weights are barycentric (triangle) or bilinear (quadrilateral, Newton on the patch).
/// Otherwise the nearest point is on an edge (linear weights) or a vertex.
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

/// Nearest point of a boundary triangle (nodes in outward right-hand order) to x.
/// (always inlined: the detector's facet loop is the hot path, and the compiler's size limits
/// would otherwise leave it a call there)
[[nodiscard, gnu::always_inline]] inline BlockPoint<3> nearest_on_triangle(const Vec<3>& x, const std::array<Vec<3>, 3>& c,
                                                                          const std::array<Index, 3>& nodes) {
  const Vec<3> n_raw = (c[1] - c[0]).cross(c[2] - c[0]);
  const Real twice_area = n_raw.norm();
  const Vec<3> normal = twice_area > 0 ? Vec<3>(n_raw / twice_area) : Vec<3>::Unit(2);
  if (geometry::project_on_triangle(x, c[0], c[1], c[2]) == geometry::Projection::inside) {
    BlockPoint<3> p;
    p.distance = (x - c[0]).dot(normal);
    p.point = x - p.distance * normal;
    for (int a = 0; a < 3; ++a) {
      const Vec<3>& u = c[std::size_t((a + 1) % 3)];
      const Vec<3>& v = c[std::size_t((a + 2) % 3)];
      p.weights[std::size_t(a)] = (u - p.point).cross(v - p.point).dot(normal) / twice_area;
    }
    p.normal = normal;
    p.feature = Feature::facet;
    p.n_nodes = 3;
    p.nodes = {nodes[0], nodes[1], nodes[2], -1};
    canonical_order(p);
    return p;
  }
  return detail::nearest_on_loop(x, c.data(), nodes.data(), 3, normal);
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
