// Surface loads (consistent nodal forces, outward pressure) and constraint conflicts.
#include "femdem/femdem.hpp"

#include <catch2/catch.hpp>

using namespace femdem;
using Catch::Matchers::Contains;

TEST_CASE("a uniform traction gives consistent nodal loads that sum to traction × area", "[unit][boundary]") {
  const Mesh<2> m = structured_rectangle({2.0, 1.0}, 4, 5, CellShape::quad);
  BoundaryConditions<2> bc;
  bc.apply_traction("right", Vec<2>(3e5, -1e5));
  bc.resolve(m);
  std::vector<Real> f(std::size_t(m.n_nodes()) * 2, 0.0);
  bc.add_surface_loads(0.0, m.reference_positions().data(), 0.5, f.data());
  Vec<2> total = Vec<2>::Zero();
  for (Index i = 0; i < m.n_nodes(); ++i) total += Vec<2>(f[2 * i], f[2 * i + 1]);
  CHECK(total[0] == Approx(3e5 * 1.0 * 0.5).epsilon(1e-14));
  CHECK(total[1] == Approx(-1e5 * 1.0 * 0.5).epsilon(1e-14));
  for (NodeId n : m.group("right").nodes) {
    const Real y = m.reference_position(n)[1];
    const Real share = (y == 0.0 || y == 1.0) ? 0.5 : 1.0;  // ends carry half an edge
    CHECK(f[2 * n.value] == Approx(3e5 * 0.2 * 0.5 * share).epsilon(1e-13));
  }
}

TEST_CASE("pressure pushes along the inward normal on every face of a box", "[unit][boundary]") {
  for (CellShape cell : {CellShape::hex, CellShape::tet}) {
    const Mesh<3> m = structured_box({1, 2, 3}, 2, 2, 3, cell);
    BoundaryConditions<3> bc;
    for (const char* g : {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"}) bc.apply_pressure(g, 1e5);
    bc.resolve(m);
    std::vector<Real> f(std::size_t(m.n_nodes()) * 3, 0.0);
    bc.add_surface_loads(0.0, m.reference_positions().data(), 1.0, f.data());
    // force on the xmax face: −p A in x; the whole box: zero net force
    Vec<3> total = Vec<3>::Zero();
    Real xmax_fx = 0;
    for (Index i = 0; i < m.n_nodes(); ++i) total += Vec<3>(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
    for (NodeId n : m.group("xmax").nodes)
      if (m.reference_position(n)[1] > 0 && m.reference_position(n)[1] < 2 && m.reference_position(n)[2] > 0 &&
          m.reference_position(n)[2] < 3)
        CHECK(f[3 * n.value] < 0);
    BoundaryConditions<3> one;
    one.apply_pressure("xmax", 1e5);
    one.resolve(m);
    std::vector<Real> g(f.size(), 0.0);
    one.add_surface_loads(0.0, m.reference_positions().data(), 1.0, g.data());
    for (Index i = 0; i < m.n_nodes(); ++i) xmax_fx += g[3 * i];
    CHECK(xmax_fx == Approx(-1e5 * 2 * 3).epsilon(1e-13));
    CHECK(total.norm() <= 1e-9 * 1e5);
  }
}

TEST_CASE("a traction given as a function is integrated exactly for a quadratic profile", "[unit][boundary]") {
  const Mesh<2> m = structured_rectangle({1.0, 1.0}, 2, 7, CellShape::triangle);
  BoundaryConditions<2> bc;
  bc.apply_traction("right", [](Real, const Vec<2>& x) { return Vec<2>(0, 6 * x[1] * (1 - x[1])); });
  bc.resolve(m);
  std::vector<Real> f(std::size_t(m.n_nodes()) * 2, 0.0);
  bc.add_surface_loads(0.0, m.reference_positions().data(), 1.0, f.data());
  Real fy = 0, moment = 0;
  for (NodeId n : m.group("right").nodes) {
    fy += f[2 * n.value + 1];
    moment += f[2 * n.value + 1] * m.reference_position(n)[1];
  }
  CHECK(fy == Approx(1.0).epsilon(1e-14));   // ∫ 6 y (1 − y) dy
  CHECK(moment == Approx(0.5).epsilon(1e-13));  // ∫ 6 y² (1 − y) dy, exact: linear × quadratic
}

TEST_CASE("a dof prescribed twice differently is an error naming both groups", "[unit][boundary][errors]") {
  const Mesh<2> m = structured_rectangle({1, 1}, 2, 2);
  {
    BoundaryConditions<2> bc;
    bc.fix("bottom", Axis::y);
    bc.prescribe_velocity("left", Axis::y, 0.1);
    REQUIRE_THROWS_WITH(bc.resolve(m), Contains("y velocity is prescribed twice") && Contains("'bottom'") && Contains("'left'"));
  }
  {
    BoundaryConditions<2> bc;  // equal prescriptions agree: fix and zero velocity at a corner
    bc.fix("bottom", Axis::y);
    bc.prescribe_velocity("left", Axis::y, 0.0);
    bc.fix("left", Axis::x);
    REQUIRE_NOTHROW(bc.resolve(m));
  }
  {
    BoundaryConditions<2> bc;
    bc.apply_pressure("corner_ll", 1e5);
    REQUIRE_THROWS_WITH(bc.resolve(m), Contains("group 'corner_ll' carries a pressure but has no boundary edges"));
  }
  {
    BoundaryConditions<2> bc;
    bc.fix("nowhere", Axis::x);
    REQUIRE_THROWS_WITH(bc.resolve(m), Contains("no group named 'nowhere'"));
  }
}
