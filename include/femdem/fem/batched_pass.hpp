#pragma once
/// \file fem/batched_pass.hpp
/// The frame of the batched element kernels (tet4_batch.hpp, hex8_reduced.hpp): chunks over the
/// threads, batches of Lanes::width live elements in ascending id, the nodes of the element one
/// batch ahead prefetched (the gather waits on memory otherwise), and the delivery of each
/// element's forces — into its own slot for the threaded gather, or added to the nodes.
#include "femdem/core/node_view.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/fem/block_state.hpp"
#include "femdem/fem/element_forces.hpp"

namespace femdem::fem::detail {

/// load(lanes, lane, e) puts live element e into a lane; run(lanes, batch, n, result) computes
/// the n filled lanes (batch: their elements) and delivers their forces. NodesPerElement: for
/// the prefetch.
template <int NodesPerElement, class Lanes, class Load, class Run>
ElementPassResult batched_pass(Index first, Index size, const Index* connectivity, const std::uint8_t* alive,
                               const NodeView& nodes, int threads, Load&& load, Run&& run) {
  constexpr int W = Lanes::width;
  const auto parts = parallel::map_coarse_chunks<ElementPassResult>(size, threads, [&](Index lo, Index hi) {
    ElementPassResult r;
    Lanes b;
    Index batch[W];
    int n = 0;
    for (Index e = lo; e < hi; ++e) {
      if (e + W < hi) {
        const Index* later = connectivity + std::size_t(e + W) * NodesPerElement;
        for (int a = 0; a < NodesPerElement; ++a) {
          __builtin_prefetch(nodes.position.data() + std::size_t(later[a]) * 3);
          __builtin_prefetch(nodes.velocity.data() + std::size_t(later[a]) * 3);
        }
      }
      if (!alive[first + e]) continue;
      load(b, n, e);
      batch[n++] = e;
      if (n == W) run(b, batch, n, r), n = 0;
    }
    if (n > 0) run(b, batch, n, r);
    return r;
  });
  return ElementPassResult::join(parts);
}

/// Element e's nodal forces f (3D, in its node order), delivered (fem/element_forces.hpp).
template <int NodesPerElement>
inline void deliver_forces(const Real (&f)[NodesPerElement][3], Index e, const Index* connectivity, const NodeView& nodes,
                           const ElementForces& out) {
  out.deliver<NodesPerElement, 3>(e, connectivity, nodes.force.data(), [&](int k, int a) { return f[a][k]; });
}

}  // namespace femdem::fem::detail
