// MeshBuilder validation, spatial order, groups and faces.
#include "femdem/mesh/element.hpp"
#include "femdem/mesh/generators.hpp"
#include "femdem/mesh/skin.hpp"

#include <catch2/catch.hpp>

#include <random>
#include <set>

using namespace femdem;
using Catch::Matchers::Contains;

namespace {
MeshBuilder<2> unit_square_nodes() {
  MeshBuilder<2> b;
  b.set_source("square.msh");
  b.add_node({0, 0}, 10);
  b.add_node({1, 0}, 11);
  b.add_node({1, 1}, 12);
  b.add_node({0, 1}, 13);
  return b;
}
}  // namespace

TEST_CASE("a mesh built in code keeps its groups through the spatial reordering", "[unit][mesh]") {
  const Mesh<2> m = structured_rectangle({2.0, 1.0}, 8, 4, CellShape::triangle);
  CHECK(m.n_nodes() == 45);
  CHECK(m.n_elements() == 64);
  CHECK(m.block<Tri3>().size() == 64);
  CHECK(m.block<Quad4>().size() == 0);
  Real area = 0;
  for (Index e = 0; e < m.n_elements(); ++e) area += Element<2>(m, ElementId(e)).measure();
  CHECK(area == Approx(2.0).epsilon(1e-14));
  for (NodeId n : m.group("left").nodes) CHECK(m.reference_position(n)[0] == 0.0);
  for (NodeId n : m.group("top").nodes) CHECK(m.reference_position(n)[1] == 1.0);
  CHECK(m.group("left").nodes.size() == 5);
  CHECK(m.group("bottom").facets.size() == 8);
  CHECK(m.group("body").elements.size() == 64);
  // Morton order: consecutive elements are near each other
  Real jump = 0;
  for (Index e = 1; e < m.n_elements(); ++e)
    jump += (Element<2>(m, ElementId(e)).centroid() - Element<2>(m, ElementId(e - 1)).centroid()).norm();
  CHECK(jump / (m.n_elements() - 1) < 0.5);
}

TEST_CASE("the skin of a structured box is its outer surface", "[unit][mesh]") {
  const Mesh<3> hex = structured_box({1, 2, 3}, 2, 3, 4, CellShape::hex);
  CHECK(FaceIndex<3>(hex).skin().size() == std::size_t(2 * (2 * 3 + 3 * 4 + 2 * 4)));
  const Mesh<3> tet = structured_box({1, 1, 1}, 2, 2, 2, CellShape::tet);
  CHECK(tet.n_elements() == 48);
  CHECK(FaceIndex<3>(tet).skin().size() == std::size_t(6 * 4 * 2));
  Real volume = 0;
  for (Index e = 0; e < tet.n_elements(); ++e) volume += Element<3>(tet, ElementId(e)).measure();
  CHECK(volume == Approx(1.0).epsilon(1e-14));
  const Mesh<2> quad = structured_rectangle({1, 1}, 3, 2);
  CHECK(FaceIndex<2>(quad).skin().size() == 10u);
}

TEST_CASE("the face adjacency's skin equals the face index's as elements die", "[unit][mesh]") {
  // the block boundary's linear-pass skin against the hashed one, face by face, in order, on
  // meshes losing elements at random (voids, holes through, islands left alone)
  const auto same = [](const auto& a, const auto& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i].element != b[i].element || a[i].local_face != b[i].local_face || a[i].nodes.size != b[i].nodes.size ||
          a[i].nodes.nodes != b[i].nodes.nodes)
        return false;
    return true;
  };
  std::mt19937 rng(7);
  auto check = [&](auto mesh) {
    using M = std::decay_t<decltype(mesh)>;
    constexpr int dim = M::dim;
    const FaceAdjacency<dim> adjacency(mesh);
    CHECK(adjacency.fingerprint() == FaceAdjacency<dim>::fingerprint(mesh));
    std::size_t largest = 0;
    for (int round = 0; round < 6; ++round) {
      const auto expected = FaceIndex<dim>(mesh).skin();
      CHECK(same(adjacency.skin(mesh), expected));
      CHECK(same(adjacency.skin(mesh, 3), expected));  // (chunks of elements on threads)
      largest = std::max(largest, expected.size());
      for (Index e = 0; e < mesh.n_elements(); ++e)
        if (rng() % 5 == 0) mesh.remove_element(ElementId(e));
    }
    CHECK(largest > 0);
  };
  check(structured_box({1, 1, 1}, 4, 3, 3, CellShape::tet));
  check(structured_box({1, 1, 1}, 4, 3, 3, CellShape::hex));
  check(structured_rectangle({1, 1}, 6, 5, CellShape::triangle));
  check(structured_rectangle({1, 1}, 6, 5, CellShape::quad));
  // another mesh of other connectivity has another fingerprint (the boundary rebuilds its adjacency)
  CHECK(FaceAdjacency<3>::fingerprint(structured_box({1, 1, 1}, 2, 2, 2)) !=
        FaceAdjacency<3>::fingerprint(structured_box({1, 1, 1}, 2, 2, 3)));
}

TEST_CASE("an element with negative or zero area is rejected with its tag and the fix", "[unit][mesh][errors]") {
  {
    auto b = unit_square_nodes();
    b.add_element<Tri3>({NodeId(0), NodeId(2), NodeId(1)}, 7);  // clockwise
    REQUIRE_THROWS_WITH(b.build(), Contains("square.msh") && Contains("element tag 7 (Tri3) has negative area") &&
                                       Contains("counter-clockwise"));
  }
  {
    MeshBuilder<2> b;
    b.add_node({0, 0});
    b.add_node({1, 1});
    b.add_node({2, 2});
    b.add_element<Tri3>({NodeId(0), NodeId(1), NodeId(2)}, 3);
    REQUIRE_THROWS_WITH(b.build(), Contains("element tag 3 (Tri3) has zero area"));
  }
  {
    auto b = unit_square_nodes();  // a bow-tie quadrilateral
    b.add_element<Quad4>({NodeId(0), NodeId(1), NodeId(3), NodeId(2)}, 5);
    REQUIRE_THROWS_WITH(b.build(), Contains("element tag 5 (Quad4)") && Contains("at a corner"));
  }
  {
    MeshBuilder<3> b;
    b.add_node({0, 0, 0});
    b.add_node({1, 0, 0});
    b.add_node({0, 1, 0});
    b.add_node({0, 0, 1});
    b.add_element<Tet4>({NodeId(0), NodeId(2), NodeId(1), NodeId(3)}, 9);
    REQUIRE_THROWS_WITH(b.build(), Contains("element tag 9 (Tet4) has negative volume"));
  }
}

TEST_CASE("non-finite coordinates and undefined nodes are rejected", "[unit][mesh][errors]") {
  {
    auto b = unit_square_nodes();
    b.add_node({std::nan(""), 0.0}, 99);
    REQUIRE_THROWS_WITH(b.build(), Contains("node tag 99 has a non-finite coordinate"));
  }
  {
    auto b = unit_square_nodes();
    b.add_element<Tri3>({NodeId(0), NodeId(1), NodeId(7)}, 4);
    REQUIRE_THROWS_WITH(b.build(), Contains("element tag 4 (Tri3) references a node that is not defined"));
  }
  {
    auto b = unit_square_nodes();
    REQUIRE_THROWS_WITH(b.add_element_nodes(9, {0, 1, 2, 3, 0, 1}, 12),
                        Contains("Gmsh type 9, which is not a 2D element femdem supports"));
  }
}

TEST_CASE("asking for a group the mesh lacks lists the groups it has", "[unit][mesh][errors]") {
  const Mesh<2> m = structured_rectangle({1, 1}, 1, 1);
  REQUIRE_THROWS_AS(m.group("topp"), InputError);
  REQUIRE_THROWS_WITH(m.group("topp"), Contains("no group named 'topp'") && Contains("'top'"));
}
