#pragma once
/// \file core/node_view.hpp
/// NodeView: the one view of a mesh's nodes that every kernel takes — the element pass, the
/// node update, the contact passes — over the arrays of a NodeSet (fem/node_set.hpp: view()) or
/// a caller's own. Vector fields are n_nodes × Dim, node-major; mass is per node. Each kernel
/// reads the fields it needs and leaves the others empty or alone. `force` is the pass's
/// accumulator: the internal forces for the element pass (added) and the node update (read,
/// then zeroed), the contact forces on the nodes for a contact pass (added).
#include "femdem/core/types.hpp"

#include <cstddef>
#include <span>

namespace femdem {

struct NodeView {
  std::span<Real> position, displacement, velocity, force;
  std::span<const Real> external_force;
  std::span<const Real> mass;          ///< per node
  std::span<const Real> inverse_mass;  ///< per dof, 0 where constrained or massless

  /// What a contact pass reads and writes: positions, velocities, inverse masses, and the
  /// contact forces on the nodes (added).
  [[nodiscard]] static NodeView for_contact(std::span<Real> position, std::span<Real> velocity,
                                            std::span<const Real> inverse_mass, std::span<Real> force) {
    NodeView v;
    v.position = position;
    v.velocity = velocity;
    v.inverse_mass = inverse_mass;
    v.force = force;
    return v;
  }

  /// The nodes the view holds.
  template <int Dim>
  [[nodiscard]] std::size_t n_nodes() const {
    return position.size() / Dim;
  }
  /// The mean over node n's dofs of the inverse mass (a contact's effective mass).
  template <int Dim>
  [[nodiscard]] Real mean_inverse_mass(std::size_t n) const {
    Real s = 0;
    for (int d = 0; d < Dim; ++d) s += inverse_mass[n * Dim + d];
    return s / Dim;
  }
};

}  // namespace femdem
