#pragma once
/// \file geometry/facet.hpp
/// The geometry of a boundary facet — a segment (2D), a triangle or a bilinear quadrilateral
/// (3D) — that both the contact narrow phases and conversion need: the parameter of the nearest
/// point of a segment (geometry/distance.hpp), the nearest point of a facet's boundary loop, of a
/// bilinear patch, of a triangle and its distance. A triangle's nearest point comes from its
/// Voronoi regions in plain doubles (with a band at its edges, below); for a loop and a patch,
/// which side of an edge a projection falls is decided by the exact predicates
/// (geometry/predicates.hpp).
#include "femdem/core/types.hpp"
#include "femdem/geometry/distance.hpp"
#include "femdem/geometry/predicates.hpp"

#include <algorithm>
#include <array>
#include <limits>

namespace femdem::geometry {

/// The nearest point to x of a polygon's boundary loop of n corners c: on edge (a, a + 1) at
/// parameter t when x projects strictly inside that edge, else the corner `vertex`.
struct LoopPoint {
  int edge = 0;      ///< a: the edge runs from corner a to corner (a + 1) mod n
  Real t = 0;        ///< along the edge
  bool on_edge = false;
  int vertex = 0;    ///< the nearest corner when !on_edge
};
[[nodiscard]] inline LoopPoint nearest_on_loop(const Vec<3>& x, const Vec<3>* c, int n) {
  Real best = std::numeric_limits<Real>::infinity();
  LoopPoint p;
  for (int a = 0; a < n; ++a) {
    const int b = (a + 1) % n;
    const Real t = segment_parameter<3>(x, c[a], c[b]);
    const Real d2 = (x - (c[a] + t * (c[b] - c[a]))).squaredNorm();
    if (d2 < best) best = d2, p.edge = a, p.t = t;
  }
  const int a = p.edge, b = (a + 1) % n;
  p.on_edge = project_on_segment(x, c[a], c[b]) == Projection::inside;
  p.vertex = p.t < 0.5 ? a : b;
  return p;
}
/// The point of a LoopPoint.
[[nodiscard]] inline Vec<3> loop_point(const LoopPoint& p, const Vec<3>* c, int n) {
  const int a = p.edge, b = (a + 1) % n;
  return p.on_edge ? Vec<3>(c[a] + p.t * (c[b] - c[a])) : c[p.vertex];
}

/// The point of triangle abc nearest to x in plain doubles, by its Voronoi regions (Ericson,
/// Real-Time Collision Detection, 5.1.5): a corner (n = 1), an edge (n = 2, from corners[0] to
/// corners[1]) or the interior (n = 3), with the weights of a, b and c. The interior is taken only
/// when every barycentric coordinate exceeds `band`: a point inside but nearer an edge than that
/// goes to the nearest edge or corner, so that two triangles sharing an edge never both claim a
/// point on it through rounding (one or both report the edge instead). A degenerate triangle is
/// its longest side.
struct TrianglePoint {
  Vec<3> point = Vec<3>::Zero();
  std::array<Real, 3> weights{};  ///< of a, b, c
  int n = 0;                      ///< 1: a corner, 2: an edge, 3: the interior
  std::array<int, 2> corners{};   ///< the corner, or the edge's two corners (0 = a, 1 = b, 2 = c)
};
[[nodiscard, gnu::always_inline]] inline TrianglePoint nearest_on_triangle(const Vec<3>& x, const Vec<3>& a, const Vec<3>& b,
                                                                         const Vec<3>& c, Real band = 0) {
  TrianglePoint p;  // (one object, filled in place, returned by every path: no copies)
  auto corner = [&p](int k, const Vec<3>& at) {
    p.point = at, p.n = 1, p.corners = {k, k};
    p.weights = {Real(k == 0), Real(k == 1), Real(k == 2)};
  };
  auto edge = [&p](int i, int j, const Vec<3>& from, const Vec<3>& to, Real t) {
    p.point = from + t * (to - from), p.n = 2, p.corners = {i, j};
    p.weights[std::size_t(3 - i - j)] = 0;
    p.weights[std::size_t(i)] = 1 - t, p.weights[std::size_t(j)] = t;
  };
  const Vec<3> ab = b - a, ac = c - a, ax = x - a;
  const Real d1 = ab.dot(ax), d2 = ac.dot(ax);
  if (d1 <= 0 && d2 <= 0) return corner(0, a), p;
  const Vec<3> bx = x - b;
  const Real d3 = ab.dot(bx), d4 = ac.dot(bx);
  if (d3 >= 0 && d4 <= d3) return corner(1, b), p;
  const Real vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return edge(0, 1, a, b, d1 / (d1 - d3)), p;
  const Vec<3> cx = x - c;
  const Real d5 = ab.dot(cx), d6 = ac.dot(cx);
  if (d6 >= 0 && d5 <= d6) return corner(2, c), p;
  const Real vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return edge(0, 2, a, c, d2 / (d2 - d6)), p;
  const Real va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return edge(1, 2, b, c, (d4 - d3) / ((d4 - d3) + (d5 - d6))), p;
  const Real sum = va + vb + vc, margin = band * sum;
  if (va > margin && vb > margin && vc > margin) {
    const Real inv = 1 / sum;
    p.weights = {va * inv, vb * inv, vc * inv};
    p.point = a + p.weights[1] * ab + p.weights[2] * ac;
    p.n = 3;
    return p;
  }
  // inside within the band (or degenerate): the nearest of the three sides
  const std::array<Vec<3>, 3> at{a, b, c};
  const LoopPoint side = nearest_on_loop(x, at.data(), 3);
  const int i = side.edge, j = (side.edge + 1) % 3;
  if (side.on_edge) edge(i, j, at[std::size_t(i)], at[std::size_t(j)], side.t);
  else corner(side.vertex, at[std::size_t(side.vertex)]);
  return p;
}

/// The squared distance from x to triangle abc in plain doubles — the cheap test that spares the
/// narrow phase the triangles a particle cannot touch. NaN for a NaN corner (then none is spared).
[[nodiscard]] inline Real squared_distance_to_triangle(const Vec<3>& x, const Vec<3>& a, const Vec<3>& b, const Vec<3>& c) {
  return (x - nearest_on_triangle(x, a, b, c).point).squaredNorm();
}

/// The nearest point of the bilinear patch X(ξ, η) = Σ N_a(ξ, η) c_a (corners in order) to x,
/// for a point that projects inside it: Newton on (X − x)·X_ξ,η = 0, (ξ, η) kept in [−1, 1]².
struct PatchPoint {
  Vec<3> point = Vec<3>::Zero();
  Vec<3> tangent_xi = Vec<3>::Zero(), tangent_eta = Vec<3>::Zero();  ///< X_ξ, X_η at the point
  std::array<Real, 4> weights{};                                     ///< N_a(ξ, η)
};
[[nodiscard]] inline PatchPoint nearest_on_patch(const Vec<3>& x, const std::array<Vec<3>, 4>& c) {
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
  PatchPoint p;
  p.weights = {0.25 * (1 - xi) * (1 - eta), 0.25 * (1 + xi) * (1 - eta), 0.25 * (1 + xi) * (1 + eta),
               0.25 * (1 - xi) * (1 + eta)};
  p.point = p.weights[0] * c[0] + p.weights[1] * c[1] + p.weights[2] * c[2] + p.weights[3] * c[3];
  p.tangent_xi = Xxi;
  p.tangent_eta = Xeta;
  return p;
}

/// The nearest point of a bilinear quadrilateral (its patch, or its boundary loop) to x.
[[nodiscard]] inline Vec<3> nearest_on_quad(const Vec<3>& x, const std::array<Vec<3>, 4>& c) {
  if (project_on_quad(x, c[0], c[1], c[2], c[3]) == Projection::inside) return nearest_on_patch(x, c).point;
  return loop_point(nearest_on_loop(x, c.data(), 4), c.data(), 4);
}

}  // namespace femdem::geometry
