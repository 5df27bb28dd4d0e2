#pragma once
/// \file contact/node_fields.hpp
/// What the contact passes see of the block's nodes, and what one pass returns.
#include "femdem/core/node_view.hpp"
#include "femdem/core/types.hpp"

#include <array>
#include <span>

namespace femdem::contact {

/// The block's nodes as the detector sees them: position, velocity, inverse_mass, and `force`,
/// which receives the contact forces on the nodes (added).
using femdem::NodeView;

/// A point of the block carried by some of its nodes with weights (a facet's, an edge's or a
/// vertex's point): where it is, how fast it moves and the inverse mass it presents, Σ w_a² / m_a.
template <int Dim>
struct CarriedPoint {
  Vec<Dim> position = Vec<Dim>::Zero();
  Vec<Dim> velocity = Vec<Dim>::Zero();
  Real inverse_mass = 0;
};

/// The carried point of the first n of these nodes and weights (the position only when asked).
template <int Dim>
[[nodiscard, gnu::always_inline]] inline CarriedPoint<Dim> carried_point(const NodeView& nodes,
                                                                       const std::array<Index, 4>& ids,
                                                                       const std::array<Real, 4>& weights, int n,
                                                                       bool with_position = false) {
  CarriedPoint<Dim> c;
  for (int a = 0; a < n; ++a) {
    const std::size_t b = std::size_t(ids[std::size_t(a)]);
    const Real w = weights[std::size_t(a)];
    if (with_position) c.position += w * Eigen::Map<const Vec<Dim>>(nodes.position.data() + b * Dim);
    c.velocity += w * Eigen::Map<const Vec<Dim>>(nodes.velocity.data() + b * Dim);
    c.inverse_mass += w * w * nodes.mean_inverse_mass<Dim>(b);
  }
  return c;
}

/// One step's contact energies.
struct ContactPassResult {
  Real stored_energy = 0;  ///< in the springs now
  Real slip_work = 0;      ///< dissipated by sliding this step
  Real damping_work = 0;   ///< dissipated by the dashpots this step
  bool rebuilt = false;    ///< the candidate lists were rebuilt (the stable step may change)
};

}  // namespace femdem::contact
