#pragma once
/// \file geometry/predicates.hpp
/// Robust geometric predicates. The signs are exact (CGAL's exact-predicates kernel and CGAL's
/// exact number types, behind this header in src/geometry/predicates.cpp), so that a degenerate
/// or inverted element, or a contact on an edge's end, is classified correctly even when floating
/// point would round the wrong way.
#include "femdem/core/types.hpp"

namespace femdem::geometry {

enum class Sign : int { negative = -1, zero = 0, positive = 1 };

/// Sign of the signed area of triangle (a, b, c): positive when counter-clockwise.
[[nodiscard]] Sign orientation(const Vec<2>& a, const Vec<2>& b, const Vec<2>& c);

/// Sign of det[b - a, c - a, d - a]: positive when (a, b, c, d) is a right-handed tetrahedron.
[[nodiscard]] Sign orientation(const Vec<3>& a, const Vec<3>& b, const Vec<3>& c,
                               const Vec<3>& d);

/// Sign of (p − a)·(b − a): positive when p's projection on the line ab lies beyond a towards b.
[[nodiscard]] Sign projection_side(const Vec<2>& p, const Vec<2>& a, const Vec<2>& b);
[[nodiscard]] Sign projection_side(const Vec<3>& p, const Vec<3>& a, const Vec<3>& b);

/// Where the orthogonal projection of a point falls relative to a segment or a triangle.
enum class Projection { inside, boundary, outside };

/// Projection of p on the line through segment ab: strictly between a and b (inside), on a or b
/// (boundary), beyond them (outside).
[[nodiscard]] Projection project_on_segment(const Vec<2>& p, const Vec<2>& a, const Vec<2>& b);
[[nodiscard]] Projection project_on_segment(const Vec<3>& p, const Vec<3>& a, const Vec<3>& b);

/// Projection of p on the plane of triangle abc (non-degenerate): strictly inside, on an edge or
/// vertex, or outside. Exact: the signs of [(b−a), (p−a), n] with n = (b−a)×(c−a), a degree-4
/// polynomial, are taken from plain doubles where they clear a rigorous bound of their rounding
/// (a sure negative ends the test), else filtered with interval arithmetic and settled with an
/// exact ring number type (CGAL's Mpzf) when the interval straddles zero.
[[nodiscard]] Projection project_on_triangle(const Vec<3>& p, const Vec<3>& a, const Vec<3>& b, const Vec<3>& c);
/// The same for a planar convex quadrilateral abcd (each edge judged with the plane of its
/// two nodes and the next one).
[[nodiscard]] Projection project_on_quad(const Vec<3>& p, const Vec<3>& a, const Vec<3>& b, const Vec<3>& c,
                                         const Vec<3>& d);

}  // namespace femdem::geometry
