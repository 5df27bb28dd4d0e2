#pragma once
/// \file io/probes.hpp
/// Probes: named scalar measurements of a group, recorded in history.csv and summary.json.
///   reaction_x|y|z      summed reaction force of the group's nodes (force the supports exert)
///   displacement_x|y|z  mean displacement of the group's nodes
///   velocity_x|y|z      mean velocity of the group's nodes
///   stress_xx|yy|zz|xy|yz|xz  volume-weighted mean stress of the group's elements
/// The sums over a group are exact and rounded once (core/exact_sum.hpp): the order of the
/// nodes, of the elements and of the ranks that hold them does not change a bit.
#include "femdem/simulator_view.hpp"

#include <string>
#include <vector>

namespace femdem::io {

template <int Dim>
class Probe {
 public:
  /// Throws InputError for an unknown quantity or group, or a component the dimension lacks.
  Probe(const Mesh<Dim>& mesh, std::string name, const std::string& group, const std::string& quantity);
  [[nodiscard]] const std::string& name() const { return name_; }
  /// The probe's value: the same bits on any number of ranks and threads. A collective() probe
  /// is evaluated by every rank alike (the rank sums its own elements).
  [[nodiscard]] Real evaluate(const SimulatorView<Dim>& sim) const;
  /// Whether it is a sum over elements (a mean stress): each rank sums the elements it computes,
  /// exactly (core/exact_sum.hpp), and the ranks' sums are added — every rank calls evaluate(),
  /// in the same order, and none needs the stresses of another rank's elements.
  [[nodiscard]] bool collective() const { return kind_ == Kind::stress; }

 private:
  enum class Kind { reaction, displacement, velocity, stress };
  std::string name_;
  Kind kind_;
  int component_;
  std::vector<NodeId> nodes_;
  std::vector<ElementId> elements_;
};

/// The quantities a probe can measure, for messages and docs.
[[nodiscard]] std::vector<std::string> probe_quantities(int dim);

/// Summed reaction force of a group's nodes.
template <int Dim>
[[nodiscard]] Vec<Dim> group_reaction(const SimulatorView<Dim>& sim, const Group& group);
/// Mean displacement of a group's nodes.
template <int Dim>
[[nodiscard]] Vec<Dim> group_mean_displacement(const SimulatorView<Dim>& sim, const Group& group);

extern template class Probe<2>;
extern template class Probe<3>;

}  // namespace femdem::io
