#include "femdem/mesh/generators.hpp"

#include "femdem/geometry/predicates.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>

namespace femdem {

namespace {
void check_counts(std::initializer_list<Index> n) {
  for (Index k : n)
    if (k < 1)
      throw InputError("structured mesh", fmt::format("cell counts must be at least 1 (got {})", k),
                       "give a positive number of cells along every axis");
}
}  // namespace

Mesh<2> structured_rectangle(const Vec<2>& size, Index nx, Index ny, CellShape cell, const Vec<2>& origin,
                             const std::function<Vec<2>(const Vec<2>&)>& map, bool spatial_order) {
  check_counts({nx, ny});
  if (cell != CellShape::quad && cell != CellShape::triangle)
    throw InputError("structured_rectangle", "a 2D mesh has quad or triangle cells", "use CellShape::quad or ::triangle");
  MeshBuilder<2> b;
  auto id = [&](Index i, Index j) { return NodeId(j * (nx + 1) + i); };
  for (Index j = 0; j <= ny; ++j)
    for (Index i = 0; i <= nx; ++i) {
      Vec<2> X = origin + Vec<2>(size[0] * i / nx, size[1] * j / ny);
      b.add_node(map ? map(X) : X);
    }
  for (Index j = 0; j < ny; ++j)
    for (Index i = 0; i < nx; ++i) {
      const NodeId a = id(i, j), c = id(i + 1, j), d = id(i + 1, j + 1), e = id(i, j + 1);
      if (cell == CellShape::quad) {
        b.add_to_group("body", b.add_element<Quad4>({a, c, d, e}));
      } else {
        b.add_to_group("body", b.add_element<Tri3>({a, c, d}));
        b.add_to_group("body", b.add_element<Tri3>({a, d, e}));
      }
    }
  auto edges = [&](const char* name, const char* alias, auto node_at, Index n) {
    for (Index k = 0; k < n; ++k)
      for (const char* g : {name, alias, "boundary"}) b.add_facet_to_group(g, {node_at(k), node_at(k + 1)});
  };
  edges("bottom", "ymin", [&](Index k) { return id(k, 0); }, nx);
  edges("top", "ymax", [&](Index k) { return id(nx - k, ny); }, nx);
  edges("left", "xmin", [&](Index k) { return id(0, ny - k); }, ny);
  edges("right", "xmax", [&](Index k) { return id(nx, k); }, ny);
  b.add_node_to_group("corner_ll", id(0, 0));
  b.add_node_to_group("corner_lr", id(nx, 0));
  b.add_node_to_group("corner_ul", id(0, ny));
  b.add_node_to_group("corner_ur", id(nx, ny));
  return b.build(spatial_order);
}

Mesh<3> structured_box(const Vec<3>& size, Index nx, Index ny, Index nz, CellShape cell, const Vec<3>& origin,
                       const std::function<Vec<3>(const Vec<3>&)>& map, bool spatial_order) {
  check_counts({nx, ny, nz});
  if (cell != CellShape::hex && cell != CellShape::tet)
    throw InputError("structured_box", "a 3D mesh has hex or tet cells", "use CellShape::hex or ::tet");
  MeshBuilder<3> b;
  auto id = [&](Index i, Index j, Index k) { return NodeId((k * (ny + 1) + j) * (nx + 1) + i); };
  std::vector<Vec<3>> X;
  for (Index k = 0; k <= nz; ++k)
    for (Index j = 0; j <= ny; ++j)
      for (Index i = 0; i <= nx; ++i) {
        Vec<3> p = origin + Vec<3>(size[0] * i / nx, size[1] * j / ny, size[2] * k / nz);
        if (map) p = map(p);
        X.push_back(p);
        b.add_node(p);
      }
  for (Index k = 0; k < nz; ++k)
    for (Index j = 0; j < ny; ++j)
      for (Index i = 0; i < nx; ++i) {
        // corner c = bx + 2 by + 4 bz
        std::array<NodeId, 8> c;
        for (int q = 0; q < 8; ++q) c[std::size_t(q)] = id(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1));
        if (cell == CellShape::hex) {
          b.add_to_group("body", b.add_element<Hex8>({c[0], c[1], c[3], c[2], c[4], c[5], c[7], c[6]}));
        } else {
          static constexpr int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
          for (const auto& p : perms) {
            const int v1 = 1 << p[0], v2 = v1 | (1 << p[1]);
            std::array<NodeId, 4> t{c[0], c[std::size_t(v1)], c[std::size_t(v2)], c[7]};
            if (geometry::orientation(X[std::size_t(t[0].value)], X[std::size_t(t[1].value)], X[std::size_t(t[2].value)],
                                      X[std::size_t(t[3].value)]) != geometry::Sign::positive)
              std::swap(t[1], t[2]);
            b.add_to_group("body", b.add_element<Tet4>(t));
          }
        }
      }
  // boundary faces (quads for hex cells, two triangles per quad for tets, matching the split)
  auto face = [&](const char* name, NodeId a, NodeId c1, NodeId d, NodeId c2) {
    for (const char* g : {name, "boundary"}) {
      if (cell == CellShape::hex) {
        b.add_facet_to_group(g, {a, c1, d, c2});
      } else {
        b.add_facet_to_group(g, {a, c1, d});
        b.add_facet_to_group(g, {a, d, c2});
      }
    }
  };
  for (Index k = 0; k < nz; ++k)
    for (Index j = 0; j < ny; ++j) {
      face("xmin", id(0, j, k), id(0, j + 1, k), id(0, j + 1, k + 1), id(0, j, k + 1));
      face("xmax", id(nx, j, k), id(nx, j + 1, k), id(nx, j + 1, k + 1), id(nx, j, k + 1));
    }
  for (Index k = 0; k < nz; ++k)
    for (Index i = 0; i < nx; ++i) {
      face("ymin", id(i, 0, k), id(i + 1, 0, k), id(i + 1, 0, k + 1), id(i, 0, k + 1));
      face("ymax", id(i, ny, k), id(i + 1, ny, k), id(i + 1, ny, k + 1), id(i, ny, k + 1));
    }
  for (Index j = 0; j < ny; ++j)
    for (Index i = 0; i < nx; ++i) {
      face("zmin", id(i, j, 0), id(i + 1, j, 0), id(i + 1, j + 1, 0), id(i, j + 1, 0));
      face("zmax", id(i, j, nz), id(i + 1, j, nz), id(i + 1, j + 1, nz), id(i, j + 1, nz));
    }
  return b.build(spatial_order);
}

}  // namespace femdem
