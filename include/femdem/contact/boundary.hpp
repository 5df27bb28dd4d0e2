#pragma once
/// \file contact/boundary.hpp
/// The part of the blocks that particles can touch: the skin's facets (edges in 2D, triangles and
/// quadrilaterals in 3D), nodes in outward order. It changes when elements are removed: the
/// Simulator rebuilds it from the mesh then, and the detector sees the new version.
#include "femdem/mesh/skin.hpp"

#include <vector>

namespace femdem::contact {

template <int Dim>
class BlockBoundary {
 public:
  BlockBoundary() = default;
  explicit BlockBoundary(const Mesh<Dim>& mesh) { rebuild(mesh); }

  /// The skin of the mesh's alive elements, in ascending (element, local face) order.
  void rebuild(const Mesh<Dim>& mesh) {
    facets_.clear();
    for (const ElementFace& f : FaceIndex<Dim>(mesh).skin()) facets_.push_back(f.nodes);
    ++version_;
  }
  /// Sets the facets directly (tests, benchmarks, a rigid wall built in code).
  void set(std::vector<Facet> facets) {
    facets_ = std::move(facets);
    ++version_;
  }

  [[nodiscard]] const std::vector<Facet>& facets() const { return facets_; }
  [[nodiscard]] Index size() const { return Index(facets_.size()); }
  /// Counts the changes, so that the detector rebuilds its lists after one.
  [[nodiscard]] Index version() const { return version_; }

 private:
  std::vector<Facet> facets_;
  Index version_ = 0;
};

}  // namespace femdem::contact
