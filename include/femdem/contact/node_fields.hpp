#pragma once
/// \file contact/node_fields.hpp
/// What the contact passes see of the block's nodes, and what one pass returns.
#include "femdem/core/types.hpp"

#include <span>

namespace femdem::contact {

/// The block's nodes as the detector sees them (n_nodes × Dim, node-major); `force` receives the
/// contact forces on the nodes (added).
struct NodeFields {
  std::span<const Real> position;
  std::span<const Real> velocity;
  std::span<const Real> inverse_mass;  ///< per dof, 0 where constrained
  std::span<Real> force;

  /// The mean over node n's dofs of the inverse mass (a contact's effective mass).
  template <int Dim>
  [[nodiscard]] Real mean_inverse_mass(std::size_t n) const {
    Real s = 0;
    for (int d = 0; d < Dim; ++d) s += inverse_mass[n * Dim + d];
    return s / Dim;
  }
};

/// One step's contact energies.
struct ContactPassResult {
  Real stored_energy = 0;  ///< in the springs now
  Real slip_work = 0;      ///< dissipated by sliding this step
  Real damping_work = 0;   ///< dissipated by the dashpots this step
  bool rebuilt = false;    ///< the candidate lists were rebuilt (the stable step may change)
};

}  // namespace femdem::contact
