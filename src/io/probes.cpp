#include "femdem/io/probes.hpp"

#include "femdem/core/exact_sum.hpp"
#include "femdem/fem/mass.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <span>

namespace femdem::io {

std::vector<std::string> probe_quantities(int dim) {
  std::vector<std::string> q;
  const char* axes = dim == 2 ? "xy" : "xyz";
  for (const char* kind : {"reaction", "displacement", "velocity"})
    for (const char* a = axes; *a; ++a) q.push_back(fmt::format("{}_{}", kind, *a));
  for (const char* c : dim == 2 ? std::vector<const char*>{"xx", "yy", "zz", "xy"}
                                : std::vector<const char*>{"xx", "yy", "zz", "xy", "yz", "xz"})
    q.push_back(fmt::format("stress_{}", c));
  return q;
}

template <int Dim>
Probe<Dim>::Probe(const Mesh<Dim>& mesh, std::string name, const std::string& group, const std::string& quantity)
    : name_(std::move(name)) {
  const auto known = probe_quantities(Dim);
  const auto pos = std::find(known.begin(), known.end(), quantity);
  if (pos == known.end()) {
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    throw InputError(fmt::format("probe '{}'", name_), fmt::format("unknown quantity '{}'", quantity),
                     "use one of " + list);
  }
  const std::string kind = quantity.substr(0, quantity.find('_'));
  const std::string comp = quantity.substr(quantity.find('_') + 1);
  const Group& g = mesh.group(group);
  if (kind == "stress") {
    kind_ = Kind::stress;
    component_ = int(pos - known.begin()) - 3 * Dim;
    elements_ = g.elements;
    if (elements_.empty())
      throw InputError(fmt::format("probe '{}'", name_), fmt::format("group '{}' has no elements to average the stress over", group),
                       "probe the stress of an element group (a physical surface in 2D, volume in 3D)");
  } else {
    kind_ = kind == "reaction" ? Kind::reaction : (kind == "displacement" ? Kind::displacement : Kind::velocity);
    component_ = comp[0] - 'x';
    nodes_ = g.nodes;
    if (nodes_.empty())
      throw InputError(fmt::format("probe '{}'", name_), fmt::format("group '{}' has no nodes", group),
                       "probe a group of points, edges/faces or elements");
  }
}

template <int Dim>
Real Probe<Dim>::evaluate(const SimulatorView<Dim>& sim) const {
  if (kind_ == Kind::stress) {
    // Σ V σ and Σ V over the alive elements this rank computes, exact, then over the ranks
    const Mesh<Dim>& mesh = sim.mesh();
    std::array<ExactSum, 2> sums;  // V σ, V
    const auto x = sim.positions();
    for (ElementId e : elements_) {
      if (!mesh.alive(e) || !sim.owns_element(e)) continue;
      Real V = 0;
      mesh.for_each_block([&](const auto& b) {
        using S = typename std::decay_t<decltype(b)>::Shape;
        if (e.value < b.first || e.value >= b.first + b.size()) return;
        Eigen::Matrix<Real, Dim, S::n_nodes> xe;
        const Index* n = b.nodes(e.value - b.first);
        for (int a = 0; a < S::n_nodes; ++a)
          for (int k = 0; k < Dim; ++k) xe(k, a) = x[std::size_t(n[a]) * Dim + k];
        V = element_volume<S, Dim>(xe, 1);
      });
      sums[0] += V * sim.element_stress(e)[component_];
      sums[1] += V;
    }
    const auto [moment, volume] = parallel::exact_over_ranks<2>(sim.communicator(), sums);
    return volume > 0 ? moment / volume : 0;
  }
  ExactSum sum;
  for (NodeId n : nodes_) {
    if (kind_ == Kind::reaction) sum += sim.reaction(n)[component_];
    else if (kind_ == Kind::displacement) sum += sim.displacements()[std::size_t(n.value) * Dim + std::size_t(component_)];
    else sum += sim.velocities()[std::size_t(n.value) * Dim + std::size_t(component_)];
  }
  return kind_ == Kind::reaction ? sum.value() : sum.value() / Real(nodes_.size());
}

template <int Dim>
Vec<Dim> group_reaction(const SimulatorView<Dim>& sim, const Group& group) {
  Vec<Dim> r = Vec<Dim>::Zero();
  for (NodeId n : group.nodes) r += sim.reaction(n);
  return r;
}

template <int Dim>
Vec<Dim> group_mean_displacement(const SimulatorView<Dim>& sim, const Group& group) {
  Vec<Dim> u = Vec<Dim>::Zero();
  for (NodeId n : group.nodes) u += Eigen::Map<const Vec<Dim>>(sim.displacements().data() + std::size_t(n.value) * Dim);
  return group.nodes.empty() ? u : Vec<Dim>(u / Real(group.nodes.size()));
}

template class Probe<2>;
template class Probe<3>;
template Vec<2> group_reaction<2>(const SimulatorView<2>&, const Group&);
template Vec<3> group_reaction<3>(const SimulatorView<3>&, const Group&);
template Vec<2> group_mean_displacement<2>(const SimulatorView<2>&, const Group&);
template Vec<3> group_mean_displacement<3>(const SimulatorView<3>&, const Group&);

}  // namespace femdem::io
