#pragma once
/// \file mesh/skin.hpp
/// The faces of the elements (edges in 2D): which element owns a face and in which outward
/// order, and the skin — the faces owned by exactly one alive element, the body's boundary.
#include "femdem/mesh/mesh.hpp"

#include <cstdint>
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

/// Which element is on the other side of each element face, for every element alive or not: the
/// mesh's topology, built once by sorting the faces' keys (no hashing), so that the skin of the
/// alive elements is one linear pass. The block boundary is rebuilt after every conversion batch;
/// a FaceIndex per rebuild cost seconds at 1e6 tetrahedra, this pass milliseconds.
template <int Dim>
class FaceAdjacency {
 public:
  explicit FaceAdjacency(const Mesh<Dim>& mesh);

  /// FaceIndex(mesh).skin() of the mesh's alive elements: the faces owned by exactly one alive
  /// element, ascending (element, local face), found in chunks of elements on `threads`.
  /// `mesh` must have the topology this was built on.
  [[nodiscard]] std::vector<ElementFace> skin(const Mesh<Dim>& mesh, int threads = 1) const;

  /// A digest of the mesh's connectivity (nodes, elements, their nodes): equal for the meshes
  /// this adjacency fits.
  [[nodiscard]] static std::uint64_t fingerprint(const Mesh<Dim>& mesh);
  [[nodiscard]] std::uint64_t fingerprint() const { return fingerprint_; }

 private:
  /// Whether local face k of the alive element id is on the skin (no other alive owner).
  [[nodiscard]] bool open(const Mesh<Dim>& mesh, ElementId id, int k) const;

  std::vector<Index> first_face_;  ///< element e's faces are [first_face_[e], first_face_[e + 1])
  /// Per element face: the element on its other side, −1 on the mesh's boundary, or −2 − g for a
  /// face shared by three or more elements (a non-manifold mesh), whose owners are shared_[g].
  std::vector<Index> other_;
  std::vector<std::vector<Index>> shared_;
  std::uint64_t fingerprint_ = 0;
};

extern template class FaceIndex<2>;
extern template class FaceIndex<3>;
extern template class FaceAdjacency<2>;
extern template class FaceAdjacency<3>;

}  // namespace femdem
