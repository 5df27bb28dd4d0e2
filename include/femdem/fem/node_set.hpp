#pragma once
/// \file fem/node_set.hpp
/// NodeSet<Dim>: the state of a mesh's nodes as struct-of-arrays — what ParticleSet is for the
/// particles. Vector fields are n × Dim, node-major; every kernel sees them through one NodeView
/// (core/node_view.hpp) made by view().
#include "femdem/core/node_view.hpp"
#include "femdem/core/types.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace femdem {

template <int Dim>
struct NodeSet {
  std::vector<Real> x;          ///< current positions
  std::vector<Real> u;          ///< displacements
  std::vector<Real> v;          ///< velocities (v^{n+½} between steps)
  std::vector<Real> f_int;      ///< internal forces (elements, and contact forces subtracted)
  std::vector<Real> f_ext;      ///< external forces (gravity and surface loads)
  std::vector<Real> f_gravity;  ///< the gravity part of f_ext
  std::vector<Real> inv_mass;   ///< per dof: 1/m, 0 where constrained or massless
  std::vector<Real> mass;            ///< per node: lumped mass of its alive elements
  std::vector<Real> weight_mass;     ///< per node: the part of mass that gravity pulls
  std::vector<std::int32_t> n_elements;  ///< per node: alive elements that hold it
  /// Per node, since the start: the works done on it (Δt_n F · v^n of each step, added step
  /// after step), which the energy ledger sums exactly over the nodes when it is due. Kept per
  /// node, not summed per step, so that the ledger's bits do not depend on which rank counted a
  /// node when (time/central_difference.hpp): external (loads, gravity, supports' reactions),
  /// internal (the elements' forces), damping (removed, ≥ 0), released (a converted element's
  /// forces as they fall, booked to conversion).
  std::vector<Real> work_external, work_internal, work_damping, work_released;

  [[nodiscard]] Index size() const { return Index(mass.size()); }

  /// Every field, `force` the internal forces (the element pass, the node update).
  [[nodiscard]] NodeView view() { return view(f_int); }
  /// Every field, `force` another accumulator (the contact forces on the nodes).
  [[nodiscard]] NodeView view(std::span<Real> force) { return {x, u, v, force, f_ext, mass, inv_mass}; }

  /// Every field zero, positions at the reference ones (n_nodes × Dim).
  void reset(std::span<const Real> reference_positions) {
    const std::size_t nd = reference_positions.size();
    x.assign(reference_positions.begin(), reference_positions.end());
    for (auto* f : {&u, &v, &f_int, &f_ext, &f_gravity, &inv_mass}) f->assign(nd, 0);
    mass.assign(nd / Dim, 0);
    weight_mass.assign(nd / Dim, 0);
    n_elements.assign(nd / Dim, 0);
    for (auto* w : {&work_external, &work_internal, &work_damping, &work_released}) w->assign(nd / Dim, 0);
  }
  /// The node works' fields (each per node), in one order: what ranks share and sums read.
  [[nodiscard]] std::array<Real*, 4> works() {
    return {work_external.data(), work_internal.data(), work_damping.data(), work_released.data()};
  }

  [[nodiscard]] static Vec<Dim> at(const std::vector<Real>& field, NodeId n) {
    return Eigen::Map<const Vec<Dim>>(field.data() + std::size_t(n.value) * Dim);
  }

  /// ½ Σ m v² over the nodes.
  [[nodiscard]] Real kinetic_energy() const {
    Real k = 0;
    for (std::size_t i = 0; i < mass.size(); ++i)
      for (int d = 0; d < Dim; ++d) k += mass[i] * v[i * Dim + d] * v[i * Dim + d];
    return 0.5 * k;
  }

  /// max |f_ext − f_int| over free dofs / mean |f_int| over nodes (FLAC's ratio).
  [[nodiscard]] Real unbalanced_force_ratio() const {
    Real max_unbalanced = 0, sum_force = 0;
    for (std::size_t i = 0; i < mass.size(); ++i) {
      Real fu = 0, fi = 0;
      for (int k = 0; k < Dim; ++k) {
        const std::size_t d = i * Dim + k;
        if (inv_mass[d] != 0) fu += (f_ext[d] - f_int[d]) * (f_ext[d] - f_int[d]);
        fi += f_int[d] * f_int[d];
      }
      max_unbalanced = std::max(max_unbalanced, std::sqrt(fu));
      sum_force += std::sqrt(fi);
    }
    const Real mean = sum_force / Real(std::max<std::size_t>(1, mass.size()));
    return mean > 0 ? max_unbalanced / mean : 0;
  }

  /// The first node whose position or velocity is not finite, or -1.
  [[nodiscard]] Index first_not_finite() const {
    for (std::size_t d = 0; d < v.size(); ++d)
      if (!std::isfinite(v[d]) || !std::isfinite(x[d])) return Index(d / Dim);
    return -1;
  }

  /// The fields a run changes (mass with them: conversion takes it from the nodes).
  template <class Archive>
  void serialize(Archive& ar) {
    const std::size_t nd = x.size();
    ar(x, u, v, f_int, f_ext, f_gravity, mass, inv_mass, n_elements, weight_mass, work_external, work_internal,
       work_damping, work_released);
    if constexpr (Archive::loading) {
      for (std::size_t s : {x.size(), u.size(), v.size(), f_int.size(), f_ext.size(), f_gravity.size(), inv_mass.size()})
        ar.expect_size("node values", s, nd);
      for (std::size_t s : {mass.size(), weight_mass.size(), n_elements.size(), work_external.size(), work_internal.size(),
                            work_damping.size(), work_released.size()})
        ar.expect_size("nodes", s, nd / Dim);
    }
  }
};

}  // namespace femdem
