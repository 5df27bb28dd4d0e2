#pragma once
/// \file contact/narrow_phase/particle_particle.hpp
/// Two disks/spheres: the normal from j to i, the overlap r_i + r_j − |x_i − x_j| and the contact
/// point halfway into the overlap.
#include "femdem/core/types.hpp"

#include <cmath>

namespace femdem::contact {

template <int Dim>
struct PairGeometry {
  Vec<Dim> normal;  ///< from j to i
  Real overlap;     ///< r_i + r_j − distance (negative: a gap)
  Real distance;
};

/// The geometry of the pair; a pair at the same centre gets the x direction (never a NaN).
template <int Dim>
[[nodiscard]] inline PairGeometry<Dim> particle_pair_geometry(const Vec<Dim>& xi, Real ri, const Vec<Dim>& xj, Real rj) {
  const Vec<Dim> d = xi - xj;
  const Real dist = d.norm();
  PairGeometry<Dim> g;
  g.distance = dist;
  g.overlap = ri + rj - dist;
  if (dist > 0) g.normal = d * (1 / dist);  // one division, not Dim
  else g.normal = Vec<Dim>::Unit(0);
  return g;
}

/// Whether two spheres are apart by more than rounding (the exact test is the overlap's sign): a
/// pair that was not touching and is clearly apart needs no square root.
template <int Dim>
[[nodiscard]] inline bool clearly_apart(const Vec<Dim>& xi, Real ri, const Vec<Dim>& xj, Real rj) {
  const Real reach = ri + rj;
  return (xi - xj).squaredNorm() > reach * reach * (1 + 1e-12);
}

}  // namespace femdem::contact
