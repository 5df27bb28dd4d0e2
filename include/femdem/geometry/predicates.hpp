#pragma once
/// \file geometry/predicates.hpp
/// Robust geometric predicates. The signs are exact (CGAL's exact-predicates kernel, behind this
/// header in src/geometry/predicates.cpp), so that a degenerate or inverted element or a contact
/// on an edge's end is classified correctly even when floating point would round the wrong way.
#include "femdem/core/types.hpp"

namespace femdem::geometry {

enum class Sign : int { negative = -1, zero = 0, positive = 1 };

/// Sign of the signed area of triangle (a, b, c): positive when counter-clockwise.
[[nodiscard]] Sign orientation(const Vec<2>& a, const Vec<2>& b, const Vec<2>& c);

/// Sign of det[b - a, c - a, d - a]: positive when (a, b, c, d) is a right-handed tetrahedron.
[[nodiscard]] Sign orientation(const Vec<3>& a, const Vec<3>& b, const Vec<3>& c,
                               const Vec<3>& d);

}  // namespace femdem::geometry
