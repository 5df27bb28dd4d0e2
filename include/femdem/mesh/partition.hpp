#pragma once
/// \file mesh/partition.hpp
/// The elements cut into parts of nearly equal cost (one part per rank): by METIS' multilevel
/// k-way partition of the mesh's dual graph (elements sharing a side are neighbours) when femdem
/// was built with METIS, otherwise by contiguous runs of the elements' order, which a mesh read
/// from Gmsh keeps along a space-filling curve (io/gmsh.hpp). Either is a function of the mesh
/// alone — every rank computes the same parts, and a rerun gets them again (METIS' seed is fixed).
#include "femdem/mesh/mesh.hpp"

#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace femdem {

/// An element's relative cost in the explicit step: its nodes times its integration points
/// (the work of Bᵀσ and of the gather), Hex8R's hourglass counted as a second point.
template <ElementShape S>
[[nodiscard]] constexpr Index element_cost() {
  return Index(S::n_nodes) * Index(S::n_points + (std::is_same_v<S, Hex8R> ? 1 : 0));
}

/// part[e] in [0, parts) for every element (dead ones too: they keep a part and cost nothing).
/// `method` is set to "metis" or "element order". `targets` (parts fractions summing to 1;
/// empty: equal) is the share of the cost each part gets — a measured balance gives the faster
/// ranks more (Simulator's balance_interval). `costs` (empty: element_cost() of each alive
/// element, 0 for a dead one) is each element's cost — a balance counts the elements whose
/// material yields as dearer.
template <int Dim>
[[nodiscard]] std::vector<int> partition_elements(const Mesh<Dim>& mesh, int parts, std::string* method = nullptr,
                                                  std::span<const double> targets = {}, std::span<const Index> costs = {});

/// Whether partition_elements() uses METIS in this build.
[[nodiscard]] bool built_with_metis();

}  // namespace femdem
