#pragma once
/// \file mesh/element.hpp
/// Element<Dim>: a light view of one element of a Mesh (a handle plus the mesh), for user code
/// and I/O. The kernels never use it: they loop over the struct-of-arrays blocks directly.
#include "femdem/mesh/mesh.hpp"

#include <string_view>
#include <vector>

namespace femdem {

template <int Dim>
class Element {
 public:
  Element(const Mesh<Dim>& mesh, ElementId id) : mesh_(&mesh), id_(id) {
    if (id.value < 0 || id.value >= mesh.n_elements())
      throw InputError(mesh.source(), "element id " + std::to_string(id.value) + " is out of range",
                       "use ids in [0, n_elements())");
  }
  [[nodiscard]] ElementId id() const { return id_; }
  [[nodiscard]] long tag() const { return mesh_->element_tag(id_); }
  [[nodiscard]] std::string_view shape() const { return mesh_->shape_name(id_); }
  [[nodiscard]] bool alive() const { return mesh_->alive(id_); }
  [[nodiscard]] std::vector<NodeId> nodes() const { return mesh_->element_nodes(id_); }
  [[nodiscard]] int n_nodes() const { return int(nodes().size()); }
  /// Mean of the node positions in the reference configuration.
  [[nodiscard]] Vec<Dim> centroid() const {
    Vec<Dim> c = Vec<Dim>::Zero();
    const auto n = nodes();
    for (NodeId a : n) c += mesh_->reference_position(a);
    return c / Real(n.size());
  }
  /// Area (2D, unit thickness) or volume (3D) in the reference configuration.
  [[nodiscard]] Real measure() const {
    Real v = 0;
    mesh_->for_each_block([&](const auto& b) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      if (id_.value < b.first || id_.value >= b.first + b.size()) return;
      Eigen::Matrix<Real, Dim, S::n_nodes> xe;
      const Index* n = b.nodes(id_.value - b.first);
      for (int a = 0; a < S::n_nodes; ++a) xe.col(a) = mesh_->reference_position(NodeId(n[a]));
      v = element_volume<S, Dim>(xe, 1);
    });
    return v;
  }

 private:
  const Mesh<Dim>* mesh_;
  ElementId id_;
};

}  // namespace femdem
