#pragma once
/// \file contact/narrow_phase/particle_face.hpp
/// The seed's point-face contact (3D) on triangles and quadrilaterals: a particle touches a face
/// when its centre's projection lies inside the face (exact predicates) and is nearer than R;
/// the weights are barycentric (triangle) or bilinear (quadrilateral, Newton on the patch).
/// Otherwise the nearest point is on an edge (linear weights) or a vertex.
#include "femdem/contact/narrow_phase/block_point.hpp"
#include "femdem/geometry/predicates.hpp"

#include <limits>

namespace femdem::contact {

namespace detail {
/// Nearest point of the face's boundary loop (n corners) to x: an edge or a vertex point.
inline BlockPoint<3> nearest_on_loop(const Vec<3>& x, const Vec<3>* c, const Index* nodes, int n, const Vec<3>& normal) {
  Real best = std::numeric_limits<Real>::infinity();
  int best_edge = 0;
  Real best_t = 0;
  for (int a = 0; a < n; ++a) {
    const int b = (a + 1) % n;
    const Real t = segment_parameter<3>(x, c[a], c[b]);
    const Real d2 = (x - (c[a] + t * (c[b] - c[a]))).squaredNorm();
    if (d2 < best) best = d2, best_edge = a, best_t = t;
  }
  const int a = best_edge, b = (a + 1) % n;
  if (geometry::project_on_segment(x, c[a], c[b]) == geometry::Projection::inside)
    return feature_point<3>(x, c[a] + best_t * (c[b] - c[a]), Feature::edge, 2, {nodes[a], nodes[b], -1, -1},
                            {1 - best_t, best_t, 0, 0}, normal);
  const int v = best_t < 0.5 ? a : b;
  return feature_point<3>(x, c[v], Feature::vertex, 1, {nodes[v], -1, -1, -1}, {1, 0, 0, 0}, normal);
}
}  // namespace detail

/// The squared distance from x to triangle abc in plain doubles (the closest point by Voronoi
/// regions: vertices, edges, interior) — the cheap test that spares the exact classification to
/// the triangles a particle cannot touch. NaN for a degenerate triangle (then no test is spared).
[[nodiscard]] inline Real squared_distance_to_triangle(const Vec<3>& x, const Vec<3>& a, const Vec<3>& b, const Vec<3>& c) {
  const Vec<3> ab = b - a, ac = c - a, ax = x - a;
  const Real d1 = ab.dot(ax), d2 = ac.dot(ax);
  if (d1 <= 0 && d2 <= 0) return ax.squaredNorm();  // vertex a
  const Vec<3> bx = x - b;
  const Real d3 = ab.dot(bx), d4 = ac.dot(bx);
  if (d3 >= 0 && d4 <= d3) return bx.squaredNorm();  // vertex b
  const Real vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (ax - d1 / (d1 - d3) * ab).squaredNorm();  // edge ab
  const Vec<3> cx = x - c;
  const Real d5 = ab.dot(cx), d6 = ac.dot(cx);
  if (d6 >= 0 && d5 <= d6) return cx.squaredNorm();  // vertex c
  const Real vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (ax - d2 / (d2 - d6) * ac).squaredNorm();  // edge ac
  const Real va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)  // edge bc
    return (bx - (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b)).squaredNorm();
  const Real inv = 1 / (va + vb + vc);
  return (ax - vb * inv * ab - vc * inv * ac).squaredNorm();  // interior
}

/// Nearest point of a boundary triangle (nodes in outward right-hand order) to x.
[[nodiscard]] inline BlockPoint<3> nearest_on_triangle(const Vec<3>& x, const std::array<Vec<3>, 3>& c,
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
    // the nearest point of the bilinear patch X(ξ, η) = Σ N_a(ξ, η) c_a: Newton on (X − x)·X_ξ,η = 0
    Real xi = 0, eta = 0;
    Vec<3> X, Xxi, Xeta;
    const Vec<3> Xxieta = 0.25 * (c[0] - c[1] + c[2] - c[3]);
    const bool affine = Xxieta.isZero(0);  // a parallelogram: one Newton step is exact
    for (int it = 0; it < 8; ++it) {
      const Real N[4] = {0.25 * (1 - xi) * (1 - eta), 0.25 * (1 + xi) * (1 - eta), 0.25 * (1 + xi) * (1 + eta),
                         0.25 * (1 - xi) * (1 + eta)};
      X = N[0] * c[0] + N[1] * c[1] + N[2] * c[2] + N[3] * c[3];
      Xxi = 0.25 * ((1 - eta) * (c[1] - c[0]) + (1 + eta) * (c[2] - c[3]));
      Xeta = 0.25 * ((1 - xi) * (c[3] - c[0]) + (1 + xi) * (c[2] - c[1]));
      const Vec<3> r = X - x;
      Eigen::Matrix<Real, 2, 2> J;
      J << Xxi.dot(Xxi), Xxi.dot(Xeta) + r.dot(Xxieta), Xxi.dot(Xeta) + r.dot(Xxieta), Xeta.dot(Xeta);
      const Eigen::Matrix<Real, 2, 1> g(r.dot(Xxi), r.dot(Xeta));
      const Eigen::Matrix<Real, 2, 1> step = J.inverse() * g;
      xi = std::clamp<Real>(xi - step[0], -1, 1);
      eta = std::clamp<Real>(eta - step[1], -1, 1);
      if (affine || step.squaredNorm() < 1e-24) break;  // |Δξ| < 1e-12: converged
    }
    const Real N[4] = {0.25 * (1 - xi) * (1 - eta), 0.25 * (1 + xi) * (1 - eta), 0.25 * (1 + xi) * (1 + eta),
                       0.25 * (1 - xi) * (1 + eta)};
    BlockPoint<3> p;
    p.point = N[0] * c[0] + N[1] * c[1] + N[2] * c[2] + N[3] * c[3];
    const Vec<3> n_local = Xxi.cross(Xeta);
    p.normal = n_local.norm() > 0 ? Vec<3>(n_local.normalized()) : mean_normal;
    p.distance = (x - p.point).dot(p.normal);
    p.feature = Feature::facet;
    p.n_nodes = 4;
    p.nodes = nodes;
    p.weights = {N[0], N[1], N[2], N[3]};
    canonical_order(p);
    return p;
  }
  return detail::nearest_on_loop(x, c.data(), nodes.data(), 4, mean_normal);
}

}  // namespace femdem::contact
