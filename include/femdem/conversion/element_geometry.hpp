#pragma once
/// \file conversion/element_geometry.hpp
/// The geometry a conversion rule needs of one element at its current configuration: its
/// centroid (the centre of its lumped masses, which is the centroid of its area or volume: the
/// shares are ρ∫N_a dV and x = Σ N_a x_a), the distance from a point to its sides (2D) or faces
/// (3D), and the insphere of a simplex.
#include "femdem/fem/mass.hpp"
#include "femdem/geometry/distance.hpp"
#include "femdem/geometry/facet.hpp"
#include "femdem/mesh/mesh.hpp"

#include <cmath>
#include <limits>
#include <span>

namespace femdem::conversion {

template <ElementShape S, int Dim>
using Corners = Eigen::Matrix<Real, Dim, S::n_nodes>;

/// A new particle's radius is its inscribed radius less this fraction of it: the particle then
/// touches none of its element's sides even after round-off (an overlap of 1e-18 m on a 1e13 Pa/m
/// spring would start it moving), so that it rests in its void until something pushes it.
inline constexpr Real radius_clearance = 1e-9;

/// Σ m_a x_a / Σ m_a for the element's lumped nodal masses m_a.
template <ElementShape S, int Dim>
[[nodiscard]] Vec<Dim> mass_centre(const Corners<S, Dim>& xe, const Eigen::Matrix<Real, S::n_nodes, 1>& m) {
  return xe * m / m.sum();
}

/// The distance from x to a side or face given by its corners: a segment (2 corners, 2D), a
/// triangle (3) or a bilinear quadrilateral (4, 3D).
template <int Dim, class Corner>
[[nodiscard]] Real distance_to_face(const Vec<Dim>& x, int n_corners, Corner&& corner) {
  if constexpr (Dim == 2) {
    return geometry::distance_to_segment<2>(x, corner(0), corner(1));
  } else if (n_corners == 3) {
    return std::sqrt(geometry::squared_distance_to_triangle(x, corner(0), corner(1), corner(2)));
  } else {
    const std::array<Vec<3>, 4> c{corner(0), corner(1), corner(2), corner(3)};
    return (x - geometry::nearest_on_quad(x, c)).norm();
  }
}

/// The shortest distance from x to the element's sides (2D: segments) or faces (3D: triangles,
/// bilinear quadrilaterals) — the seed's particle radius when x is the centroid. For a point
/// inside a convex element it is the radius of the largest disk/ball about x inside it.
template <ElementShape S, int Dim>
[[nodiscard]] Real distance_to_faces(const Corners<S, Dim>& xe, const Vec<Dim>& x) {
  Real d = std::numeric_limits<Real>::infinity();
  for (const auto& f : S::faces)
    d = std::min(d, distance_to_face<Dim>(x, S::face_size, [&](int a) { return Vec<Dim>(xe.col(f[std::size_t(a)])); }));
  return d;
}

/// The distance from x to a boundary facet whose corners are in `positions` (n_nodes × Dim).
template <int Dim>
[[nodiscard]] Real distance_to_facet(const Vec<Dim>& x, const Facet& f, std::span<const Real> positions) {
  return distance_to_face<Dim>(x, f.size, [&](int a) {
    return Vec<Dim>(Eigen::Map<const Vec<Dim>>(positions.data() + std::size_t(f.nodes[std::size_t(a)]) * Dim));
  });
}

/// The inscribed circle (2D, a triangle) or sphere (3D, a tetrahedron) of a simplex and its measure.
template <int Dim>
struct Insphere {
  Vec<Dim> centre = Vec<Dim>::Zero();
  Real radius = 0;
  Real measure = 0;  ///< area (2D) or volume (3D)
};

/// The incentre is the mean of the vertices weighted by the measure of the opposite facet;
/// the radius is Dim × measure / (sum of the facet measures).
template <int Dim>
[[nodiscard]] Insphere<Dim> insphere(const std::array<Vec<Dim>, Dim + 1>& v) {
  Insphere<Dim> s;
  std::array<Real, Dim + 1> facet{};
  if constexpr (Dim == 2) {
    for (int i = 0; i < 3; ++i) facet[std::size_t(i)] = (v[std::size_t((i + 2) % 3)] - v[std::size_t((i + 1) % 3)]).norm();
    const Vec<2> e1 = v[1] - v[0], e2 = v[2] - v[0];
    s.measure = 0.5 * std::abs(e1.x() * e2.y() - e1.y() * e2.x());
  } else {
    static constexpr int opposite[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
    for (int i = 0; i < 4; ++i) {
      const auto& o = opposite[i];
      facet[std::size_t(i)] = 0.5 * (v[std::size_t(o[1])] - v[std::size_t(o[0])]).cross(v[std::size_t(o[2])] - v[std::size_t(o[0])]).norm();
    }
    s.measure = std::abs((v[1] - v[0]).dot((v[2] - v[0]).cross(v[3] - v[0]))) / 6;
  }
  Real total = 0;
  for (int i = 0; i <= Dim; ++i) {
    s.centre += facet[std::size_t(i)] * v[std::size_t(i)];
    total += facet[std::size_t(i)];
  }
  s.centre /= total;
  s.radius = Dim * s.measure / total;
  return s;
}

/// Calls f(simplex) for the simplices that join the point c to the element's faces (a 3D
/// quadrilateral face as two triangles): they tile a convex element.
template <ElementShape S, int Dim, class F>
void for_each_face_simplex(const Corners<S, Dim>& xe, const Vec<Dim>& c, F&& f) {
  for (const auto& face : S::faces) {
    if constexpr (Dim == 2) {
      f(std::array<Vec<2>, 3>{c, xe.col(face[0]), xe.col(face[1])});
    } else {
      f(std::array<Vec<3>, 4>{c, xe.col(face[0]), xe.col(face[1]), xe.col(face[2])});
      if constexpr (S::face_size == 4) f(std::array<Vec<3>, 4>{c, xe.col(face[0]), xe.col(face[2]), xe.col(face[3])});
    }
  }
}

}  // namespace femdem::conversion
