#pragma once
/// \file contact/plane_wall.hpp
/// A rigid, fixed, infinite plane that particles touch from the side its normal points to (the
/// `wall/gran` plane of LAMMPS and LIGGGHTS, a PFC wall): a scene's container or floor that
/// needs no mesh, no nodes and no point-in-face test. A particle whose centre is closer than its
/// radius to the plane (or behind it) is in contact; the overlap is r − d, d the signed distance.
#include "femdem/core/error.hpp"
#include "femdem/core/types.hpp"

#include <fmt/format.h>

#include <cmath>

namespace femdem::contact {

template <int Dim>
class PlaneWall {
 public:
  /// point: any point of the plane; normal: towards the particles (normalised here).
  PlaneWall(const Vec<Dim>& point, const Vec<Dim>& normal) : point_(point) {
    const Real length = normal.norm();
    if (!point.allFinite() || !(length > 0) || !std::isfinite(length))
      throw InputError("plane wall", fmt::format("the normal must be a finite non-zero vector (got length {})", length),
                       "give the wall's normal pointing towards the particles, e.g. [0, 0, 1] for a floor");
    normal_ = normal / length;
  }
  [[nodiscard]] const Vec<Dim>& point() const { return point_; }
  [[nodiscard]] const Vec<Dim>& normal() const { return normal_; }
  /// Signed distance of x from the plane (positive on the particles' side).
  [[nodiscard]] Real distance(const Vec<Dim>& x) const { return (x - point_).dot(normal_); }

 private:
  Vec<Dim> point_, normal_;
};

}  // namespace femdem::contact
