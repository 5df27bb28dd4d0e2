#pragma once
/// \file geometry/distance.hpp
/// Plain-double distances: the nearest point of a segment (the narrow phases and conversion use
/// it), the distance to a segment and its square (the particle–edge reach test; set-up work:
/// conversion, mesh cutting). Where a decision depends on which side a point falls, the exact
/// predicates decide (geometry/predicates.hpp).
#include "femdem/core/types.hpp"

#include <algorithm>
#include <cmath>

namespace femdem::geometry {

/// Nearest point of segment ab to x: t in [0, 1] along it (0 when a = b).
template <int Dim>
[[nodiscard]] inline Real segment_parameter(const Vec<Dim>& x, const Vec<Dim>& a, const Vec<Dim>& b) {
  const Vec<Dim> e = b - a;
  const Real l2 = e.squaredNorm();
  return l2 > 0 ? std::clamp<Real>((x - a).dot(e) / l2, 0, 1) : 0;
}

/// The squared distance from x to the segment ab (to a when a = b).
template <int Dim>
[[nodiscard]] inline Real squared_distance_to_segment(const Vec<Dim>& x, const Vec<Dim>& a, const Vec<Dim>& b) {
  return (x - (a + segment_parameter<Dim>(x, a, b) * (b - a))).squaredNorm();
}

/// The distance from x to the segment ab (to a when a = b).
template <int Dim>
[[nodiscard]] inline Real distance_to_segment(const Vec<Dim>& x, const Vec<Dim>& a, const Vec<Dim>& b) {
  return std::sqrt(squared_distance_to_segment<Dim>(x, a, b));
}

}  // namespace femdem::geometry
