#include "femdem/mesh/crack.hpp"

#include "femdem/core/error.hpp"
#include "femdem/geometry/distance.hpp"
#include "femdem/mesh/skin.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>

namespace femdem {

void CrackPlane::frame(Vec<3>& u, Vec<3>& v, Vec<3>& n) const {
  n = normal.normalized();
  Vec<3> a = axis;
  if (!(a.squaredNorm() > 0)) a = std::abs(n.x()) > std::cos(25 * std::numbers::pi / 180) ? Vec<3>::UnitY() : Vec<3>::UnitX();
  u = (a - a.dot(n) * n).normalized();
  v = n.cross(u);
}

bool CrackPlane::contains(const Vec<3>& x, Real tol) const {
  Vec<3> u, v, n;
  frame(u, v, n);
  const Vec<3> d = x - center;
  if (radius > 0) return (d - d.dot(n) * n).norm() <= radius + tol;
  return std::abs(d.dot(u)) <= length / 2 + tol && std::abs(d.dot(v)) <= width / 2 + tol;
}

Real CrackPlane::area() const { return radius > 0 ? std::numbers::pi * radius * radius : length * width; }

Real CrackPlane::perimeter() const { return radius > 0 ? 2 * std::numbers::pi * radius : 2 * (length + width); }

namespace {

/// A face's identity (mesh/skin.hpp's facet_key).
using FaceKey = std::array<Index, 4>;

/// One element face of the mesh: its nodes in the element's order and the elements that own it.
struct MeshFace {
  FaceKey key{};
  std::array<Index, 4> nodes{};
  int size = 0;
  Index owners[2] = {-1, -1};
  int n_owners = 0;
};

/// What the cut needs of the mesh: every element's nodes and type, every face and its owners,
/// every node's elements.
template <int Dim>
struct Topology {
  std::vector<std::vector<Index>> element_nodes, node_elements;
  std::vector<int> element_type;
  std::vector<std::vector<Index>> element_faces;  ///< indices into faces
  std::vector<MeshFace> faces;                    ///< sorted by key

  explicit Topology(const Mesh<Dim>& mesh)
      : element_nodes(std::size_t(mesh.n_elements())),
        node_elements(std::size_t(mesh.n_nodes())),
        element_type(std::size_t(mesh.n_elements())),
        element_faces(std::size_t(mesh.n_elements())) {
    std::vector<std::pair<MeshFace, Index>> all;  // (face, element)
    mesh.for_each_block([&](const auto& b) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      for (Index e = 0; e < b.size(); ++e) {
        const Index id = b.first + e;
        const Index* n = b.nodes(e);
        element_nodes[std::size_t(id)].assign(n, n + S::n_nodes);
        element_type[std::size_t(id)] = S::gmsh_type;
        for (int a = 0; a < S::n_nodes; ++a) node_elements[std::size_t(n[a])].push_back(id);
        for (const auto& local : S::faces) {
          Facet facet;
          facet.size = static_cast<std::uint8_t>(S::face_size);
          for (int a = 0; a < S::face_size; ++a) facet.nodes[std::size_t(a)] = n[local[std::size_t(a)]];
          MeshFace f;
          f.size = S::face_size;
          f.nodes = facet.nodes;
          f.key = facet_key(facet);
          all.emplace_back(f, id);
        }
      }
    });
    std::sort(all.begin(), all.end(), [](const auto& p, const auto& q) {
      return p.first.key != q.first.key ? p.first.key < q.first.key : p.second < q.second;
    });
    for (const auto& [f, e] : all) {
      if (faces.empty() || faces.back().key != f.key) faces.push_back(f);
      MeshFace& g = faces.back();
      if (g.n_owners < 2) g.owners[g.n_owners] = e;
      ++g.n_owners;
      element_faces[std::size_t(e)].push_back(Index(faces.size()) - 1);
    }
  }

  [[nodiscard]] bool face_has(const MeshFace& f, Index node) const {
    return std::find(f.nodes.begin(), f.nodes.begin() + f.size, node) != f.nodes.begin() + f.size;
  }
};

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

/// The length (2D) or area (3D) of a face and its centroid.
template <int Dim>
Real face_measure(const Mesh<Dim>& mesh, const MeshFace& f, Vec<Dim>& centroid) {
  std::array<Vec<Dim>, 4> x;
  centroid.setZero();
  for (int a = 0; a < f.size; ++a) {
    x[std::size_t(a)] = mesh.reference_position(NodeId(f.nodes[std::size_t(a)]));
    centroid += x[std::size_t(a)] / f.size;
  }
  if constexpr (Dim == 2) {
    return (x[1] - x[0]).norm();
  } else {
    // a triangle's half cross product; a planar quadrilateral's half diagonal cross product
    if (f.size == 3) return (x[1] - x[0]).cross(x[2] - x[0]).norm() / 2;
    return (x[2] - x[0]).cross(x[3] - x[1]).norm() / 2;
  }
}

/// Marks the interior faces on one crack; returns the length or area of all its faces on it and
/// their mean size (a side of the square of a quadrilateral's area, the legs of the right
/// isosceles triangle of a triangle's).
template <int Dim, class OnCrack>
Real mark_cut(const Mesh<Dim>& mesh, const Topology<Dim>& topo, OnCrack&& on_crack, std::vector<char>& cut, Real& mean_size) {
  Real covered = 0, size_sum = 0;
  Index count = 0;
  for (std::size_t i = 0; i < topo.faces.size(); ++i) {
    const MeshFace& f = topo.faces[i];
    bool all = true;
    for (int a = 0; a < f.size && all; ++a) all = on_crack.node(mesh.reference_position(NodeId(f.nodes[std::size_t(a)])));
    if (!all) continue;
    Vec<Dim> centroid;
    const Real measure = face_measure(mesh, f, centroid);
    if (!on_crack.centroid(centroid)) continue;
    covered += measure;
    size_sum += Dim == 2 ? measure : std::sqrt(f.size == 3 ? 2 * measure : measure);
    ++count;
    if (f.n_owners == 2) cut[i] = 1;  // a face on the body's boundary is open already
  }
  mean_size = count ? size_sum / Real(count) : 0;
  return covered;
}

/// Duplicates the nodes on the cut faces, one copy per side, and builds the cut mesh.
template <int Dim>
Mesh<Dim> cut_mesh(const Mesh<Dim>& mesh, const Topology<Dim>& topo, const std::vector<char>& cut, Real covered,
                   CrackCut* report) {
  // each node on a cut: its elements, joined across the faces at the node that are not cut;
  // every group of elements but the first gets its own copy of the node
  std::vector<Index> cut_nodes;
  Index n_cut = 0;
  for (std::size_t i = 0; i < cut.size(); ++i)
    if (cut[i]) {
      ++n_cut;
      const MeshFace& f = topo.faces[i];
      cut_nodes.insert(cut_nodes.end(), f.nodes.begin(), f.nodes.begin() + f.size);
    }
  std::sort(cut_nodes.begin(), cut_nodes.end());
  cut_nodes.erase(std::unique(cut_nodes.begin(), cut_nodes.end()), cut_nodes.end());
  std::vector<Vec<Dim>> X;
  std::vector<long> tags;
  long max_tag = 0;
  for (Index i = 0; i < mesh.n_nodes(); ++i) {
    X.push_back(mesh.reference_position(NodeId(i)));
    tags.push_back(mesh.node_tag(NodeId(i)));
    max_tag = std::max(max_tag, tags.back());
  }
  std::vector<std::vector<Index>> copies(std::size_t(mesh.n_nodes()));  // the node's duplicates
  std::map<std::pair<Index, Index>, Index> renumber;                     // (element, node) → new node
  for (Index node : cut_nodes) {
    const auto& els = topo.node_elements[std::size_t(node)];
    UnionFind groups(els.size());
    for (std::size_t i = 0; i < els.size(); ++i)
      for (Index fi : topo.element_faces[std::size_t(els[i])]) {
        const MeshFace& f = topo.faces[std::size_t(fi)];
        if (cut[std::size_t(fi)] || f.n_owners != 2 || !topo.face_has(f, node)) continue;
        const Index other = f.owners[0] == els[i] ? f.owners[1] : f.owners[0];
        groups.join(i, std::size_t(std::find(els.begin(), els.end(), other) - els.begin()));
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
  MeshBuilder<Dim> b;
  b.set_source(mesh.source());
  for (std::size_t i = 0; i < X.size(); ++i) b.add_node(X[i], tags[i]);
  for (Index e = 0; e < mesh.n_elements(); ++e) {
    std::vector<Index> n = topo.element_nodes[std::size_t(e)];
    for (Index& i : n) i = node_in(e, i);
    b.add_element_nodes(topo.element_type[std::size_t(e)], n, mesh.element_tag(ElementId(e)));
  }
  for (const Group& g : mesh.groups()) {
    b.declare_group(g.name);
    for (ElementId e : g.elements) b.add_to_group(g.name, e);
    for (const Facet& f : g.facets) {
      // the facet's side: the element that holds all its nodes
      Index owner = -1;
      for (Index e : topo.node_elements[std::size_t(f.nodes[0])]) {
        const auto& en = topo.element_nodes[std::size_t(e)];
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
    std::vector<Index> covered_nodes;
    for (ElementId e : g.elements)
      for (Index n : topo.element_nodes[std::size_t(e.value)]) covered_nodes.push_back(n);
    for (const Facet& f : g.facets)
      for (int a = 0; a < f.size; ++a) covered_nodes.push_back(f.nodes[std::size_t(a)]);
    std::sort(covered_nodes.begin(), covered_nodes.end());
    for (NodeId n : g.nodes) {
      if (std::binary_search(covered_nodes.begin(), covered_nodes.end(), n.value)) continue;
      b.add_node_to_group(g.name, n);
      for (Index c : copies[std::size_t(n.value)]) b.add_node_to_group(g.name, NodeId(c));
    }
  }
  if (report) *report = {n_cut, Index(X.size()) - mesh.n_nodes(), covered};
  b.set_crack_faces(mesh.n_crack_faces() + n_cut);
  Mesh<Dim> out = b.build(false);
  if constexpr (Dim == 3) {
    // the builder gives Hex8: the hexahedra keep the integration they had
    bool reduced = false;
    mesh.for_each_block([&](const auto& block) {
      if constexpr (std::is_same_v<typename std::decay_t<decltype(block)>::Shape, Hex8R>) reduced = block.size() > 0;
    });
    if (reduced) out.set_hex_integration(HexIntegration::reduced);
  }
  return out;
}

}  // namespace

Mesh<2> cut_along_cracks(const Mesh<2>& mesh, const std::vector<CrackSegment<2>>& cracks, CrackCut* report) {
  const Topology<2> topo(mesh);
  std::vector<char> cut(topo.faces.size(), 0);
  Real total = 0;
  for (const auto& c : cracks) {
    const Real length = (c.to - c.from).norm();
    if (!(length > 0))
      throw InputError(c.where, "[[crack]] 'from' and 'to' are the same point", "give the two end points of the crack");
    const Real tol = 1e-6 * length;
    struct {
      const CrackSegment<2>& c;
      Real tol;
      bool node(const Vec<2>& x) const { return geometry::distance_to_segment<2>(x, c.from, c.to) <= tol; }
      bool centroid(const Vec<2>&) const { return true; }  // both ends on the segment: all of it is
    } on_crack{c, tol};
    Real edge = 0;
    const Real covered = mark_cut(mesh, topo, on_crack, cut, edge);
    if (covered < length * (1 - 1e-6))
      throw InputError(c.where,
                       fmt::format("the element edges on the crack from ({}, {}) to ({}, {}) cover {:.4g} m of its {:.4g} m",
                                   c.from.x(), c.from.y(), c.to.x(), c.to.y(), covered, length),
                       "the crack must follow element edges: make it a line of the mesh (Gmsh: Line{..} In "
                       "Surface{..}, with points at its ends)");
    total += covered;
  }
  return cut_mesh(mesh, topo, cut, total, report);
}

Mesh<3> cut_along_cracks(const Mesh<3>& mesh, const std::vector<CrackPlane>& cracks, CrackCut* report) {
  if (cracks.empty()) return mesh;
  const Topology<3> topo(mesh);
  std::vector<char> cut(topo.faces.size(), 0);
  Real total = 0;
  for (const auto& c : cracks) {
    const bool disc = c.radius > 0;
    if (!c.normal.allFinite() || !(c.normal.norm() > 0))
      throw InputError(c.where, "[[crack]] 'normal' must be a finite non-zero vector", "give the normal of the crack's plane");
    if (!c.center.allFinite()) throw InputError(c.where, "[[crack]] 'center' must be finite", "give the crack's centre");
    if (!disc && !(c.length > 0 && c.width > 0 && std::isfinite(c.length) && std::isfinite(c.width)))
      throw InputError(c.where, fmt::format("[[crack]] sides {} × {} m: both must be positive and finite", c.length, c.width),
                       "give size = [length, width] (m) or radius = R for a disc");
    if (!std::isfinite(c.radius)) throw InputError(c.where, "[[crack]] 'radius' must be finite", "give the disc's radius in m");
    Vec<3> u, v, n;
    c.frame(u, v, n);
    if (!disc && !(c.axis.allFinite() && std::abs(u.norm() - 1) < 1e-6))
      throw InputError(c.where, "[[crack]] 'axis' lies along the normal", "give an axis in the crack's plane, or leave it out");
    const Real tol = 1e-6 * (disc ? 2 * c.radius : std::max(c.length, c.width));
    struct {
      const CrackPlane& c;
      Vec<3> n;
      Real tol;
      bool node(const Vec<3>& x) const { return std::abs((x - c.center).dot(n)) <= tol; }
      bool centroid(const Vec<3>& x) const { return c.contains(x, tol); }
    } on_crack{c, n, tol};
    Real face = 0;
    const Real covered = mark_cut(mesh, topo, on_crack, cut, face);
    // a surface of the mesh on the outline covers the shape exactly; faces across the outline
    // (in when their centroid is) miss some of it and add some beyond it, which mostly cancel:
    // a quarter of a face along the perimeter is far more than a staircase misses, far less
    // than a shape half outside the body
    const Real allowed = 0.25 * face * c.perimeter() + 1e-6 * c.area();
    if (!(covered > 0) || std::abs(covered - c.area()) > allowed)
      throw InputError(c.where,
                       fmt::format("the element faces on the {} crack at ({}, {}, {}) of normal ({:.4g}, {:.4g}, {:.4g}) "
                                   "cover {:.4g} m² of its {:.4g} m²{}",
                                   disc ? "disc" : "rectangular", c.center.x(), c.center.y(), c.center.z(), n.x(), n.y(),
                                   n.z(), covered, c.area(),
                                   covered > 0 ? fmt::format(" (more than a quarter of a face, {:.3g} m, off its outline)", face / 4)
                                               : std::string()),
                       "the crack must be a surface of the mesh: put nodes on its plane (Gmsh: Surface{..} In "
                       "Volume{..}), and keep the shape inside the body");
    total += covered;
  }
  return cut_mesh(mesh, topo, cut, total, report);
}

}  // namespace femdem
