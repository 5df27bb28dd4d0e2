/// \file mesh/partition.cpp
/// partition_elements(): METIS (FEMDEM_WITH_METIS) or contiguous runs of equal cost.
#include "femdem/mesh/partition.hpp"

#include "femdem/core/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>

#ifdef FEMDEM_WITH_METIS
#include <metis.h>
#endif

namespace femdem {

bool built_with_metis() {
#ifdef FEMDEM_WITH_METIS
  return true;
#else
  return false;
#endif
}

namespace {

/// Element costs and connectivity (CSR) in element id order.
template <int Dim>
struct ElementGraph {
  std::vector<Index> cost, offsets{0}, nodes;
};

template <int Dim>
ElementGraph<Dim> element_graph(const Mesh<Dim>& mesh) {
  ElementGraph<Dim> g;
  g.cost.assign(std::size_t(mesh.n_elements()), 0);
  std::vector<std::vector<Index>> nodes_of(std::size_t(mesh.n_elements()));
  mesh.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    for (Index e = 0; e < b.size(); ++e) {
      g.cost[std::size_t(b.first + e)] = mesh.alive(ElementId(b.first + e)) ? element_cost<S>() : 0;
      nodes_of[std::size_t(b.first + e)].assign(b.nodes(e), b.nodes(e) + S::n_nodes);
    }
  });
  for (const auto& n : nodes_of) {
    g.nodes.insert(g.nodes.end(), n.begin(), n.end());
    g.offsets.push_back(Index(g.nodes.size()));
  }
  return g;
}

/// Contiguous runs of the element order, each of about its target share of the cost.
std::vector<int> by_order(const std::vector<Index>& cost, const std::vector<double>& targets) {
  const int parts = int(targets.size());
  const double total = std::max(double(std::accumulate(cost.begin(), cost.end(), Index(0))), 1.0);
  std::vector<int> part(cost.size(), 0);
  double before = 0, end_of_part = targets[0];
  int p = 0;
  for (std::size_t e = 0; e < cost.size(); ++e) {
    // the part of the element's middle
    const double middle = (before + 0.5 * double(cost[e])) / total;
    while (p < parts - 1 && middle >= end_of_part) end_of_part += targets[std::size_t(++p)];
    part[e] = p;
    before += double(cost[e]);
  }
  return part;
}

}  // namespace

template <int Dim>
std::vector<int> partition_elements(const Mesh<Dim>& mesh, int parts, std::string* method, std::span<const double> targets,
                                    std::span<const Index> costs) {
  if (parts < 1) throw Error("partition_elements", fmt::format("{} parts asked for", parts), "ask for one part or more");
  std::vector<double> share(std::size_t(parts), 1.0 / parts);
  if (!targets.empty()) {
    double sum = 0;
    for (double t : targets) sum += t;
    if (targets.size() != std::size_t(parts) || !(sum > 0) ||
        std::any_of(targets.begin(), targets.end(), [](double t) { return !(t > 0) || !std::isfinite(t); }))
      throw Error("partition_elements", fmt::format("{} targets for {} parts", targets.size(), parts),
                  "give one positive share per part");
    for (std::size_t q = 0; q < share.size(); ++q) share[q] = targets[q] / sum;
  }
  ElementGraph<Dim> g = element_graph(mesh);
  if (!costs.empty()) {
    if (costs.size() != std::size_t(mesh.n_elements()) || std::any_of(costs.begin(), costs.end(), [](Index c) { return c < 0; }))
      throw Error("partition_elements", fmt::format("{} costs for {} elements", costs.size(), mesh.n_elements()),
                  "give one cost of 0 or more per element");
    g.cost.assign(costs.begin(), costs.end());
  }
  if (method) *method = "element order";
  if (parts == 1 || mesh.n_elements() == 0) return std::vector<int>(std::size_t(mesh.n_elements()), 0);
#ifdef FEMDEM_WITH_METIS
  if (mesh.n_elements() >= parts) {
    idx_t ne = idx_t(mesh.n_elements()), nn = idx_t(mesh.n_nodes()), nparts = parts, objval = 0;
    // neighbours share a side: 2 nodes in 2D, 3 in 3D (a Hex8's face has 4, so 3 also joins them)
    idx_t ncommon = Dim;
    std::vector<idx_t> eptr(g.offsets.begin(), g.offsets.end()), eind(g.nodes.begin(), g.nodes.end()),
        vwgt(g.cost.begin(), g.cost.end()), epart(static_cast<std::size_t>(ne), 0), npart(static_cast<std::size_t>(nn), 0);
    std::vector<real_t> tpwgts(share.begin(), share.end());
    // METIS' memory core is not thread-local in every build: one call at a time (ranks that
    // are threads of one process, unit/test_ranks.cpp, partition at once)
    static std::mutex metis;
    const std::lock_guard one_at_a_time(metis);
    idx_t options[METIS_NOPTIONS];
    METIS_SetDefaultOptions(options);
    options[METIS_OPTION_SEED] = 1;       // the same parts on every rank and every run
    options[METIS_OPTION_NUMBERING] = 0;
    const int status = METIS_PartMeshDual(&ne, &nn, eptr.data(), eind.data(), vwgt.data(), nullptr, &ncommon, &nparts,
                                          tpwgts.data(), options, &objval, epart.data(), npart.data());
    if (status == METIS_OK) {
      if (method) *method = "metis";
      return std::vector<int>(epart.begin(), epart.end());
    }
  }
#endif
  return by_order(g.cost, share);
}

template std::vector<int> partition_elements<2>(const Mesh<2>&, int, std::string*, std::span<const double>, std::span<const Index>);
template std::vector<int> partition_elements<3>(const Mesh<3>&, int, std::string*, std::span<const double>, std::span<const Index>);

}  // namespace femdem
