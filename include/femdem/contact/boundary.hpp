#pragma once
/// \file contact/boundary.hpp
/// The part of the blocks that particles can touch: the skin's facets (edges in 2D, triangles and
/// quadrilaterals in 3D), nodes in outward order. It changes when elements are removed: the
/// Simulator rebuilds it from the mesh then, and the detector sees the new version.
#include "femdem/core/parallel.hpp"
#include "femdem/mesh/skin.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace femdem::contact {

template <int Dim>
class BlockBoundary {
 public:
  BlockBoundary() = default;
  explicit BlockBoundary(const Mesh<Dim>& mesh) { rebuild(mesh); }

  /// The skin of the mesh's alive elements, in ascending (element, local face) order. The mesh's
  /// face adjacency is kept for the next rebuild while the mesh's connectivity stays the same
  /// (its elements only die), so a rebuild after a conversion batch is one linear pass.
  void rebuild(const Mesh<Dim>& mesh, int threads = 1) {
    if (!adjacency_ || adjacency_->fingerprint() != FaceAdjacency<Dim>::fingerprint(mesh))
      adjacency_ = std::make_shared<const FaceAdjacency<Dim>>(mesh);
    facets_.clear();
    for (const ElementFace& f : adjacency_->skin(mesh, threads)) facets_.push_back(f.nodes);
    changed();
  }
  /// Sets the facets directly (tests, benchmarks, a rigid wall built in code).
  void set(std::vector<Facet> facets) {
    facets_ = std::move(facets);
    changed();
  }

  [[nodiscard]] const std::vector<Facet>& facets() const { return facets_; }
  /// The facets' nodes, ascending, each once.
  [[nodiscard]] const std::vector<Index>& nodes() const { return nodes_; }
  [[nodiscard]] Index size() const { return Index(facets_.size()); }
  /// Counts the changes, so that the detector rebuilds its lists after one.
  [[nodiscard]] Index version() const { return version_; }
  /// For checkpoints (core/checkpoint.hpp): the version too, which the detector compares.
  template <class Archive>
  void serialize(Archive& ar) {
    ar(facets_, nodes_, version_);
  }

 private:
  void changed() {
    // the facets' nodes marked, then read in node order: linear, where sorting every facet's
    // corners cost n log n at each conversion batch (on every rank)
    Index top = -1;
    for (const Facet& f : facets_)
      for (int k = 0; k < f.size; ++k) top = std::max(top, f.nodes[std::size_t(k)]);
    std::vector<std::uint8_t> on(std::size_t(top + 1), 0);
    for (const Facet& f : facets_)
      for (int k = 0; k < f.size; ++k) on[std::size_t(f.nodes[std::size_t(k)])] = 1;
    nodes_.clear();
    for (Index i = 0; i <= top; ++i)
      if (on[std::size_t(i)]) nodes_.push_back(i);
    ++version_;
  }

  std::vector<Facet> facets_;
  std::vector<Index> nodes_;
  Index version_ = 0;
  std::shared_ptr<const FaceAdjacency<Dim>> adjacency_;  ///< (shared by copies: it never changes)
};

/// Each facet's axis-aligned box (n_facets × Dim corners) at the given node positions, in chunks
/// of facets on `threads`.
template <int Dim>
void facet_boxes(const BlockBoundary<Dim>& boundary, std::span<const Real> position, std::vector<Real>& lo,
                 std::vector<Real>& hi, int threads = 1) {
  lo.assign(std::size_t(boundary.size()) * Dim, 0);
  hi.assign(std::size_t(boundary.size()) * Dim, 0);
  parallel::for_chunks(boundary.size(), threads, [&](Index first, Index last) {
    for (std::size_t fi = std::size_t(first); fi < std::size_t(last); ++fi) {
      const Facet& f = boundary.facets()[fi];
      for (int k = 0; k < Dim; ++k) {
        Real a = infinity, b = -infinity;
        for (int q = 0; q < f.size; ++q) {
          const Real c = position[std::size_t(f.nodes[std::size_t(q)]) * Dim + k];
          a = std::min(a, c);
          b = std::max(b, c);
        }
        lo[fi * Dim + k] = a;
        hi[fi * Dim + k] = b;
      }
    }
  });
}

/// Copies the positions of `nodes` (in their order) into `out` and widens [lo, hi] to hold them.
template <int Dim>
void gather_positions(std::span<const Index> nodes, std::span<const Real> position, std::vector<Real>& out, Vec<Dim>& lo,
                      Vec<Dim>& hi) {
  out.resize(nodes.size() * Dim);
  for (std::size_t a = 0; a < nodes.size(); ++a)
    for (int k = 0; k < Dim; ++k) {
      const Real c = position[std::size_t(nodes[a]) * Dim + k];
      out[a * Dim + k] = c;
      lo[k] = std::min(lo[k], c);
      hi[k] = std::max(hi[k], c);
    }
}

/// The largest squared distance one of `nodes` moved from where gather_positions() saw it.
template <int Dim>
[[nodiscard]] Real largest_squared_motion(std::span<const Index> nodes, std::span<const Real> position,
                                          std::span<const Real> at_gather) {
  Real largest = 0;
  for (std::size_t a = 0; a < nodes.size(); ++a) {
    Real d2 = 0;
    for (int k = 0; k < Dim; ++k) {
      const Real d = position[std::size_t(nodes[a]) * Dim + k] - at_gather[a * Dim + k];
      d2 += d * d;
    }
    largest = std::max(largest, d2);
  }
  return largest;
}

/// Whether one of `nodes` moved farther than `distance` from where gather_positions() saw it.
template <int Dim>
[[nodiscard]] bool moved_beyond(std::span<const Index> nodes, std::span<const Real> position,
                                std::span<const Real> at_gather, Real distance) {
  return largest_squared_motion<Dim>(nodes, position, at_gather) > distance * distance;
}

}  // namespace femdem::contact
