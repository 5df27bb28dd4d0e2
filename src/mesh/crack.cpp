#include "femdem/mesh/crack.hpp"

#include "femdem/core/error.hpp"
#include "femdem/geometry/distance.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <numeric>

namespace femdem {

namespace {

/// Calls f(element id, node pointer, number of nodes, gmsh type) for every element in id order.
template <class F>
void for_each_element(const Mesh<2>& mesh, F&& f) {
  mesh.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    for (Index e = 0; e < b.size(); ++e) f(b.first + e, b.nodes(e), S::n_nodes, S::gmsh_type);
  });
}

struct UnionFind {
  std::vector<std::size_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

Mesh<2> cut_along_cracks(const Mesh<2>& mesh, const std::vector<CrackSegment<2>>& cracks, CrackCut* report) {
  using Edge = std::pair<Index, Index>;
  auto edge = [](Index a, Index b) { return a < b ? Edge{a, b} : Edge{b, a}; };
  // every element edge and the elements that share it; every node's elements
  std::map<Edge, std::vector<Index>> owners;
  std::vector<std::vector<Index>> node_elements(std::size_t(mesh.n_nodes()));
  std::vector<std::vector<Index>> element_nodes(std::size_t(mesh.n_elements()));
  std::vector<int> element_type(std::size_t(mesh.n_elements()));
  for_each_element(mesh, [&](Index e, const Index* n, int count, int type) {
    element_nodes[std::size_t(e)].assign(n, n + count);
    element_type[std::size_t(e)] = type;
    for (int a = 0; a < count; ++a) {
      owners[edge(n[a], n[(a + 1) % count])].push_back(e);
      node_elements[std::size_t(n[a])].push_back(e);
    }
  });
  // the edges on the cracks
  std::map<Edge, bool> cut;
  for (const auto& c : cracks) {
    const Real length = (c.to - c.from).norm();
    if (!(length > 0))
      throw InputError(c.where, "[[crack]] 'from' and 'to' are the same point", "give the two end points of the crack");
    const Real tol = 1e-6 * length;
    Real covered = 0;
    for (const auto& [e, els] : owners) {
      const Vec<2> a = mesh.reference_position(NodeId(e.first)), b = mesh.reference_position(NodeId(e.second));
      const auto off = [&](const Vec<2>& x) { return geometry::distance_to_segment<2>(x, c.from, c.to) > tol; };
      if (off(a) || off(b)) continue;
      covered += (b - a).norm();
      if (els.size() == 2) cut[e] = true;  // an edge on the body's boundary is open already
    }
    if (covered < length * (1 - 1e-6))
      throw InputError(c.where,
                       fmt::format("the element edges on the crack from ({}, {}) to ({}, {}) cover {:.4g} m of its {:.4g} m",
                                   c.from.x(), c.from.y(), c.to.x(), c.to.y(), covered, length),
                       "the crack must follow element edges: make it a line of the mesh (Gmsh: Line{..} In "
                       "Surface{..}, with points at its ends)");
  }
  // each node on a cut: its elements, joined across the edges at the node that are not cut;
  // every group of elements but the first gets its own copy of the node
  std::vector<Index> cut_nodes;
  for (const auto& [e, on] : cut) cut_nodes.push_back(e.first), cut_nodes.push_back(e.second);
  std::sort(cut_nodes.begin(), cut_nodes.end());
  cut_nodes.erase(std::unique(cut_nodes.begin(), cut_nodes.end()), cut_nodes.end());
  std::vector<Vec<2>> X;
  for (Index i = 0; i < mesh.n_nodes(); ++i) X.push_back(mesh.reference_position(NodeId(i)));
  std::vector<long> tags;
  long max_tag = 0;
  for (Index i = 0; i < mesh.n_nodes(); ++i) {
    tags.push_back(mesh.node_tag(NodeId(i)));
    max_tag = std::max(max_tag, tags.back());
  }
  std::vector<std::vector<Index>> copies(std::size_t(mesh.n_nodes()));  // the node and its duplicates
  std::map<std::pair<Index, Index>, Index> renumber;                     // (element, node) → new node
  for (Index node : cut_nodes) {
    const auto& els = node_elements[std::size_t(node)];
    UnionFind groups(els.size());
    for (std::size_t i = 0; i < els.size(); ++i)
      for (std::size_t j = i + 1; j < els.size(); ++j) {
        // the edges at `node` that elements i and j share
        for (Index other : element_nodes[std::size_t(els[i])]) {
          if (other == node) continue;
          const auto& nj = element_nodes[std::size_t(els[j])];
          if (std::find(nj.begin(), nj.end(), other) == nj.end()) continue;
          const Edge e = edge(node, other);
          if (owners.count(e) && !cut.count(e)) groups.join(i, j);
        }
      }
    std::map<std::size_t, Index> id_of_group;
    for (std::size_t i = 0; i < els.size(); ++i) {
      const std::size_t g = groups.find(i);
      auto it = id_of_group.find(g);
      if (it == id_of_group.end()) {
        Index id = node;
        if (!id_of_group.empty()) {
          id = Index(X.size());
          X.push_back(X[std::size_t(node)]);
          tags.push_back(++max_tag);
          copies[std::size_t(node)].push_back(id);
        }
        it = id_of_group.emplace(g, id).first;
      }
      renumber[{els[i], node}] = it->second;
    }
  }
  auto node_in = [&](Index element, Index node) {
    const auto it = renumber.find({element, node});
    return it == renumber.end() ? node : it->second;
  };
  MeshBuilder<2> b;
  b.set_source(mesh.source());
  for (std::size_t i = 0; i < X.size(); ++i) b.add_node(X[i], tags[i]);
  for (Index e = 0; e < mesh.n_elements(); ++e) {
    std::vector<Index> n = element_nodes[std::size_t(e)];
    for (Index& i : n) i = node_in(e, i);
    b.add_element_nodes(element_type[std::size_t(e)], n, mesh.element_tag(ElementId(e)));
  }
  for (const Group& g : mesh.groups()) {
    b.declare_group(g.name);
    for (ElementId e : g.elements) b.add_to_group(g.name, e);
    for (const Facet& f : g.facets) {
      // the facet's side: the element that holds all its nodes
      Index owner = -1;
      for (Index e : node_elements[std::size_t(f.nodes[0])]) {
        const auto& en = element_nodes[std::size_t(e)];
        bool all = true;
        for (int a = 0; a < f.size; ++a) all = all && std::find(en.begin(), en.end(), f.nodes[std::size_t(a)]) != en.end();
        if (all) {
          owner = e;
          break;
        }
      }
      std::vector<NodeId> n;
      for (int a = 0; a < f.size; ++a) n.emplace_back(owner >= 0 ? node_in(owner, f.nodes[std::size_t(a)]) : f.nodes[std::size_t(a)]);
      b.add_facet_to_group(g.name, n);
    }
    // nodes of the group's elements and facets follow them (on their side); a point of the group
    // that was split takes all its copies
    std::vector<Index> covered;
    for (ElementId e : g.elements) for (Index n : element_nodes[std::size_t(e.value)]) covered.push_back(n);
    for (const Facet& f : g.facets) for (int a = 0; a < f.size; ++a) covered.push_back(f.nodes[std::size_t(a)]);
    std::sort(covered.begin(), covered.end());
    for (NodeId n : g.nodes) {
      if (std::binary_search(covered.begin(), covered.end(), n.value)) continue;
      b.add_node_to_group(g.name, n);
      for (Index c : copies[std::size_t(n.value)]) b.add_node_to_group(g.name, NodeId(c));
    }
  }
  if (report) *report = {Index(cut.size()), Index(X.size()) - mesh.n_nodes()};
  b.set_crack_faces(mesh.n_crack_faces() + Index(cut.size()));
  return b.build(false);
}

Mesh<3> cut_along_cracks(const Mesh<3>& mesh, const std::vector<CrackSegment<3>>& cracks, CrackCut*) {
  if (cracks.empty()) return mesh;
  throw InputError(cracks.front().where, "[[crack]] in a 3D model: crack planes are not available yet",
                   "run the 3D scene without [[crack]], or cut the mesh in Gmsh (duplicate the nodes of the crack surface)");
}

}  // namespace femdem
