#pragma once
/// \file mesh/skin.hpp
/// The faces of the elements (edges in 2D): which element owns a face and in which outward
/// order, and the skin — the faces owned by exactly one alive element, the body's boundary.
#include "femdem/mesh/mesh.hpp"

#include <unordered_map>
#include <vector>

namespace femdem {

/// One face of one element: its nodes in outward order (right-hand rule / counter-clockwise
/// element edge), so that the face normal points out of the element.
struct ElementFace {
  ElementId element;
  int local_face = -1;
  Facet nodes;
};

template <int Dim>
class FaceIndex {
 public:
  /// Indexes every face of every alive element of the mesh.
  explicit FaceIndex(const Mesh<Dim>& mesh);

  /// The element faces with the same node set as f (any order): none, one (a boundary face)
  /// or two (an interior face).
  [[nodiscard]] std::vector<ElementFace> owners(const Facet& f) const;

  /// Faces owned by exactly one alive element, in ascending (element, local face) order.
  [[nodiscard]] std::vector<ElementFace> skin() const;

 private:
  struct KeyHash {
    std::size_t operator()(const std::array<Index, 4>& k) const noexcept;
  };
  std::unordered_map<std::array<Index, 4>, std::vector<ElementFace>, KeyHash> faces_;
};

/// Sorted node key of a facet (unused slots = -1), the identity of a face.
[[nodiscard]] std::array<Index, 4> facet_key(const Facet& f);

extern template class FaceIndex<2>;
extern template class FaceIndex<3>;

}  // namespace femdem
