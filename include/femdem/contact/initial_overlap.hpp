#pragma once
/// \file contact/initial_overlap.hpp
/// The deepest overlap of the particles' contacts at the start: springs that start compressed
/// push the bodies apart with their stored energy at the first step (a scene whose particles
/// were generated overlapping, or pressed into a block, says so before it runs).
#include "femdem/contact/concepts.hpp"

#include <algorithm>
#include <array>
#include <span>

namespace femdem {

/// Simulator::initial_overlap(): n_overlaps = 0 when none.
struct InitialOverlap {
  enum class With { none, particle, wall, block };
  With with = With::none;
  Index particle = -1;                       ///< the particle
  Index other = -1;                          ///< the other particle, or the wall (-1 for a block face)
  std::array<Index, 4> nodes{-1, -1, -1, -1};  ///< the block face's feature (its nodes)
  Real overlap = 0;                          ///< m
  Real radius = 0;                           ///< the smaller radius (the particle's against a wall or face)
  Real energy = 0;                           ///< stored in its normal spring, J
  Index n_overlaps = 0;                      ///< contacts that start overlapping
  Real total_energy = 0;                     ///< stored in all of them, J
  /// overlap / radius
  [[nodiscard]] Real relative() const { return radius > 0 ? overlap / radius : 0; }
};

namespace contact {
/// The initial overlap of a detector's contacts (after its first pass), with the normal spring
/// spring energy of its law (½ k δ² for a linear spring, the law's own otherwise).
template <int Dim, class Detector>
[[nodiscard]] InitialOverlap measure_initial_overlap(const Detector& detector, std::span<const Real> radii, Real thickness) {
  InitialOverlap o;
  for (const auto& c : detector.contacts()) {
    if (!(c.overlap > 0)) continue;
    const Real ri = radii[std::size_t(c.particle)];
    const Real radius = c.with_particle() ? std::min(ri, radii[std::size_t(c.partner)]) : ri;
    ContactGeometry<Dim> g;
    g.kind = c.with_particle() ? ContactKind::particle_pair
                               : (c.with_wall() ? ContactKind::particle_wall : ContactKind::particle_facet);
    g.area = contact_area<Dim>(radius, thickness);
    g.radius = ri;
    if (c.with_particle()) g.partner_radius = radii[std::size_t(c.partner)];
    const Real energy = normal_spring_energy<Dim>(detector.law(), g, c.overlap);
    ++o.n_overlaps;
    o.total_energy += energy;
    if (c.overlap / radius <= o.relative()) continue;
    o.with = c.with_particle() ? InitialOverlap::With::particle
                               : (c.with_wall() ? InitialOverlap::With::wall : InitialOverlap::With::block);
    o.particle = c.particle;
    o.other = c.with_particle() ? c.partner : (c.with_wall() ? c.wall : -1);
    o.nodes = c.block.nodes;
    o.overlap = c.overlap;
    o.radius = radius;
    o.energy = energy;
  }
  return o;
}
}  // namespace contact

}  // namespace femdem
