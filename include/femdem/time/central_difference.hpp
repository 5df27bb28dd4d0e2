#pragma once
/// \file time/central_difference.hpp
/// The node update of the explicit central-difference scheme (velocities at half steps):
///
///   v^{n+½} = v^{n-½} + Δt_n (f_ext − f_int + f_damp) / m,   x^{n+1} = x^n + Δt_{n+½} v^{n+½}
///
/// with Δt_n = ½(Δt_{n-½} + Δt_{n+½}). Constrained dofs carry 1/m = 0 and the prescribed velocity
/// already in v (see Simulator), so one branch-free loop serves every node. The loop also
/// zeroes f_int for the next element pass and sums the energy terms of the step:
/// the work of a force F^n over the step is Δt_n F^n · v^n, v^n = ½(v^{n-½} + v^{n+½}), which
/// makes Σ works = ΔKE exactly (kinetic energy at half steps).
#include "femdem/core/node_view.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/time/damping.hpp"

#include <array>
#include <span>

namespace femdem::time {

// the nodes: NodeView (core/node_view.hpp): mass, inverse_mass, external_force, force (the
// internal forces: read, then zeroed), velocity (v^{n-½} in, v^{n+½} out), position, displacement

struct NodeStepSums {
  Real kinetic = 0;        ///< ½ Σ m |v^{n+½}|² (at the half step, where Σ works = ΔKE exactly)
  Real external_work = 0;  ///< Δt_n Σ f_ext · v^n
  Real internal_work = 0;  ///< Δt_n Σ f_int · v^n
  Real damping_work = 0;   ///< −Δt_n Σ f_damp · v^n (energy removed by damping, ≥ 0)
};

/// Where the update adds each node's works of the step, per node (NodeSet's work_external,
/// work_internal, work_damping), or nowhere (null). Per node, the works of a node add up in step
/// order whichever rank updates it; a sum over the nodes per step would depend on the parts.
struct NodeWorks {
  Real* external = nullptr;
  Real* internal = nullptr;
  Real* damping = nullptr;
};

/// The update of the nodes node_of(0) … node_of(count − 1) (distinct), with their sums.
template <int Dim, Damping D, class NodeOf>
NodeStepSums update_nodes_of(Index count, NodeOf node_of, const NodeView& a, Real dt_velocity, Real dt_position,
                             const D& damping, int threads, const NodeWorks& works = {}) {
  // (each node's dofs summed first, then one term per node: a chain of one add per node)
  const auto s = parallel::sum_chunks<4>(count, threads, [&](Index lo, Index hi) {
    std::array<Real, 4> acc{};
    for (Index j = lo; j < hi; ++j) {
      const Index i = node_of(j);
      const Real m = a.mass[i];
      Real v2 = 0, external_power = 0, internal_power = 0, damping_power = 0;
      for (int k = 0; k < Dim; ++k) {
        const std::size_t d = std::size_t(i) * Dim + k;
        const Real fe = a.external_force[d], fi = a.force[d];
        const Real v0 = a.velocity[d];
        const DampedUpdate u = damping.update(v0, fe - fi, a.inverse_mass[d], m, dt_velocity);
        const Real vn = 0.5 * (v0 + u.velocity);
        a.velocity[d] = u.velocity;
        const Real dx = dt_position * u.velocity;
        a.position[d] += dx;
        a.displacement[d] += dx;
        a.force[d] = 0;
        v2 += u.velocity * u.velocity;
        external_power += fe * vn;
        internal_power += fi * vn;
        if constexpr (dissipates<D>) damping_power -= u.force * vn;
      }
      if (works.external) {
        works.external[i] += dt_velocity * external_power;
        works.internal[i] += dt_velocity * internal_power;
        if constexpr (dissipates<D>) works.damping[i] += dt_velocity * damping_power;
      }
      acc[0] += m * v2;
      acc[1] += external_power;
      acc[2] += internal_power;
      acc[3] += damping_power;
    }
    return acc;
  });
  return {0.5 * s[0], dt_velocity * s[1], dt_velocity * s[2], dt_velocity * s[3]};
}

/// Every node's update.
template <int Dim, Damping D>
NodeStepSums update_nodes(Index n_nodes, const NodeView& a, Real dt_velocity, Real dt_position, const D& damping,
                          int threads, const NodeWorks& works = {}) {
  return update_nodes_of<Dim>(n_nodes, [](Index i) { return i; }, a, dt_velocity, dt_position, damping, threads, works);
}

/// The listed nodes' update (a rank's part of the nodes, fem/element_ranks.hpp).
template <int Dim, Damping D>
NodeStepSums update_nodes(std::span<const Index> nodes, const NodeView& a, Real dt_velocity, Real dt_position,
                          const D& damping, int threads, const NodeWorks& works = {}) {
  return update_nodes_of<Dim>(Index(nodes.size()), [nodes](Index j) { return nodes[std::size_t(j)]; }, a, dt_velocity,
                              dt_position, damping, threads, works);
}

}  // namespace femdem::time
