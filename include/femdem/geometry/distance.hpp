#pragma once
/// \file geometry/distance.hpp
/// Plain-double distances for set-up work (conversion, mesh cutting); the contact narrow phases
/// have their own, with exact predicates where a decision depends on them.
#include "femdem/core/types.hpp"

#include <algorithm>

namespace femdem::geometry {

/// The distance from x to the segment ab (to a when a = b).
template <int Dim>
[[nodiscard]] Real distance_to_segment(const Vec<Dim>& x, const Vec<Dim>& a, const Vec<Dim>& b) {
  const Real len2 = (b - a).squaredNorm();
  const Real t = len2 > 0 ? std::clamp<Real>((x - a).dot(b - a) / len2, 0, 1) : 0;
  return (x - (a + t * (b - a))).norm();
}

}  // namespace femdem::geometry
