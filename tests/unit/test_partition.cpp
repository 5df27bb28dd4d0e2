// The element partition of a run over ranks (mesh/partition.hpp): balanced costs, short cuts,
// the same parts on every call.
#include "femdem/mesh/generators.hpp"
#include "femdem/fem/yield_cost_fit.hpp"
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

TEST_CASE("parts take equal shares of given element costs: a dear band is split between them", "[unit][partition]") {
  // a band of elements five times dearer than the rest (a shear band whose material yields)
  const Mesh<2> mesh = structured_rectangle(Vec<2>(1, 1), 40, 40, CellShape::triangle);
  std::vector<Index> costs(std::size_t(mesh.n_elements()), 3);
  Index total = 0, in_band = 0;
  for (Index e = 0; e < mesh.n_elements(); ++e) {
    Real x = 0;
    for (NodeId n : mesh.element_nodes(ElementId(e))) x += mesh.reference_position(n)[0] / 3;
    if (x < 0.25) costs[std::size_t(e)] = 15, ++in_band;
    total += costs[std::size_t(e)];
  }
  REQUIRE(in_band > 300);
  for (int parts : {2, 3}) {
    std::vector<Index> cost(std::size_t(parts), 0), count(std::size_t(parts), 0);
    const std::vector<int> part = partition_elements(mesh, parts, nullptr, {}, costs);
    for (Index e = 0; e < mesh.n_elements(); ++e)
      cost[std::size_t(part[std::size_t(e)])] += costs[std::size_t(e)], ++count[std::size_t(part[std::size_t(e)])];
    for (Index c : cost) CHECK(std::abs(double(c) - double(total) / parts) <= 0.031 * double(total) / parts);
    // (counted by elements, the parts are far from equal: the band's part holds fewer)
    CHECK(*std::max_element(count.begin(), count.end()) > 1.3 * *std::min_element(count.begin(), count.end()));
  }
  CHECK_THROWS_AS(partition_elements(mesh, 2, nullptr, {}, std::vector<Index>{1, 2}), Error);
  std::vector<Index> negative = costs;
  negative[7] = -1;
  CHECK_THROWS_AS(partition_elements(mesh, 2, nullptr, {}, negative), Error);
}

TEST_CASE("the cost of a yielding element is fitted to the ranks' seconds", "[unit][partition]") {
  // seconds = 2e-9 · (elastic + 5 · yielding) for mixes that differ: the factor is 5
  fem::YieldCostFit fit;
  CHECK(fit.factor() == 1);  // nothing measured
  fit.add(1000, 0, 2e-9 * 1000);
  fit.add(2000, 0, 2e-9 * 2000);
  CHECK(fit.factor() == 1);  // no yielding element yet: the costs are not told apart
  fit.add(600, 400, 2e-9 * (600 + 5 * 400));
  fit.add(900, 100, 2e-9 * (900 + 5 * 100));
  CHECK(fit.factor() == Approx(5).epsilon(1e-9));
  fit.add(500, 500, 0);  // (a rank without seconds adds nothing)
  CHECK(fit.factor() == Approx(5).epsilon(1e-9));
  // the bounds: yielding cheaper than elastic (noise) gives 1, far dearer 16
  fem::YieldCostFit cheaper, dearer;
  for (double y : {100.0, 400.0}) {
    cheaper.add(1000 - y, y, 1e-9 * (1000 - y + 0.5 * y));
    dearer.add(1000 - y, y, 1e-9 * (1000 - y + 40 * y));
  }
  CHECK(cheaper.factor() == 1);
  CHECK(dearer.factor() == 16);
}
