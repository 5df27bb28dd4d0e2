#pragma once
/// \file fem/element_forces.hpp
/// Where an element pass puts each element's nodal forces: added to the nodes at once (one
/// thread), into the element's own slot of a buffer that a gather sums in ascending element id
/// (threads: no two threads add to one node), or both (one thread per rank, fem/element_ranks.hpp:
/// the rank's own nodes are complete at once, the buffer carries what it sends for the nodes it
/// shares with other ranks).
#include "femdem/core/types.hpp"

#include <cstddef>
#include <cstdint>

namespace femdem::fem {

struct ElementForces {
  Real* buffer;       ///< n_nodes × Dim per element of the block, or null
  bool add_to_nodes;  ///< also add them to the nodes' forces (one thread only)
  /// With add_to_nodes and a buffer: per element of the block, whether its slot is read (an
  /// element at a node shared with other ranks); null: every element's is
  const std::uint8_t* buffered;

  ElementForces(Real* buffer_or_null)  // NOLINT: a buffer or nothing
      : buffer(buffer_or_null), add_to_nodes(buffer_or_null == nullptr), buffered(nullptr) {}
  ElementForces(Real* buffer_, bool add_to_nodes_, const std::uint8_t* buffered_ = nullptr)
      : buffer(buffer_), add_to_nodes(add_to_nodes_), buffered(buffered_) {}

  /// Whether element e's forces go into its buffer slot.
  [[nodiscard]] bool buffers(Index e) const { return buffer && (!buffered || buffered[e]); }

  /// Element e's forces f(k, a) (component k at its node a) delivered, for a block whose
  /// connectivity lists NodesPerElement nodes per element.
  template <int NodesPerElement, int Dim, class F>
  void deliver(Index e, const Index* connectivity, Real* node_forces, F&& f) const {
    if (buffers(e)) {
      Real* out = buffer + std::size_t(e) * NodesPerElement * Dim;
      for (int a = 0; a < NodesPerElement; ++a)
        for (int k = 0; k < Dim; ++k) out[a * Dim + k] = f(k, a);
    }
    if (add_to_nodes) {
      const Index* en = connectivity + std::size_t(e) * NodesPerElement;
      for (int a = 0; a < NodesPerElement; ++a)
        for (int k = 0; k < Dim; ++k) node_forces[std::size_t(en[a]) * Dim + k] += f(k, a);
    }
  }
};

}  // namespace femdem::fem
