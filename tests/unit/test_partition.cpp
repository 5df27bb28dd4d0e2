// The element partition of a run over ranks (mesh/partition.hpp): balanced costs, short cuts,
// the same parts on every call.
#include "femdem/mesh/generators.hpp"
#include "femdem/mesh/partition.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <set>

using namespace femdem;

namespace {

/// The nodes whose elements lie in more than one part.
template <int Dim>
std::size_t shared_nodes(const Mesh<Dim>& mesh, const std::vector<int>& part) {
  std::vector<std::set<int>> parts_of(std::size_t(mesh.n_nodes()));
  for (Index e = 0; e < mesh.n_elements(); ++e)
    for (NodeId n : mesh.element_nodes(ElementId(e))) parts_of[std::size_t(n.value)].insert(part[std::size_t(e)]);
  return std::size_t(std::count_if(parts_of.begin(), parts_of.end(), [](const auto& s) { return s.size() > 1; }));
}

}  // namespace

TEST_CASE("an element's cost is its nodes times its points", "[unit][partition]") {
  STATIC_REQUIRE(element_cost<Tri3>() == 3);
  STATIC_REQUIRE(element_cost<Quad4>() == 16);
  STATIC_REQUIRE(element_cost<Tet4>() == 4);
  STATIC_REQUIRE(element_cost<Hex8>() == 64);
  STATIC_REQUIRE(element_cost<Hex8R>() == 16);
}

TEST_CASE("the elements are cut into parts of equal cost along short boundaries", "[unit][partition]") {
  // a 40 × 40 square of 3,200 triangles: a cut in two crosses at least 41 nodes (a straight line)
  const Mesh<2> mesh = structured_rectangle(Vec<2>(1, 1), 40, 40, CellShape::triangle);
  for (int parts : {1, 2, 3, 7}) {
    std::string method;
    const std::vector<int> part = partition_elements(mesh, parts, &method);
    REQUIRE(part.size() == std::size_t(mesh.n_elements()));
    CHECK(method == (parts == 1 || !built_with_metis() ? "element order" : "metis"));
    std::vector<Index> count(std::size_t(parts), 0);
    for (int p : part) {
      REQUIRE(p >= 0);
      REQUIRE(p < parts);
      ++count[std::size_t(p)];
    }
    const double mean = double(mesh.n_elements()) / parts;
    for (Index c : count) CHECK(std::abs(double(c) - mean) <= 0.031 * mean);  // METIS' default imbalance is 3 %
    // the same parts again (every rank computes them)
    CHECK(partition_elements(mesh, parts) == part);
    if (parts == 2) {
      const std::size_t cut = shared_nodes(mesh, part);
      CHECK(cut >= 41);
      CHECK(cut <= 62);  // within 1.5 × the straight cut
    }
  }
  // a mesh in 3D: 6 × 6 × 6 cells of 6 tetrahedra (1,296) in 3 parts
  const Mesh<3> box = structured_box(Vec<3>(1, 1, 1), 6, 6, 6, CellShape::tet);
  const std::vector<int> part = partition_elements(box, 3);
  std::vector<Index> count(3, 0);
  for (int p : part) ++count[std::size_t(p)];
  for (Index c : count) CHECK(std::abs(double(c) - box.n_elements() / 3.0) <= 0.031 * box.n_elements() / 3.0);
  CHECK_THROWS_AS(partition_elements(box, 0), Error);
}

TEST_CASE("parts take their target shares of the cost, and dead elements cost nothing", "[unit][partition]") {
  Mesh<2> mesh = structured_rectangle(Vec<2>(1, 1), 40, 40, CellShape::triangle);
  const std::vector<double> targets{0.3, 0.7};
  std::vector<Index> count(2, 0);
  for (int p : partition_elements(mesh, 2, nullptr, targets)) ++count[std::size_t(p)];
  CHECK(std::abs(double(count[0]) - 0.3 * mesh.n_elements()) <= 0.031 * 0.3 * mesh.n_elements());
  CHECK(std::abs(double(count[1]) - 0.7 * mesh.n_elements()) <= 0.031 * 0.7 * mesh.n_elements());
  // the lower half removed: the upper half's 1,600 elements are parted in two
  for (Index e = 0; e < mesh.n_elements(); ++e) {
    Real y = 0;
    for (NodeId n : mesh.element_nodes(ElementId(e))) y += mesh.reference_position(n)[1] / 3;
    if (y < 0.5) mesh.remove_element(ElementId(e));
  }
  std::vector<Index> alive(2, 0);
  const std::vector<int> part = partition_elements(mesh, 2);
  for (Index e = 0; e < mesh.n_elements(); ++e)
    if (mesh.alive(ElementId(e))) ++alive[std::size_t(part[std::size_t(e)])];
  for (Index c : alive) CHECK(std::abs(double(c) - 800.0) <= 0.031 * 800.0);
  CHECK_THROWS_AS(partition_elements(mesh, 2, nullptr, std::vector<double>{1.0}), Error);
  CHECK_THROWS_AS(partition_elements(mesh, 2, nullptr, std::vector<double>{0.5, -0.5}), Error);
}
