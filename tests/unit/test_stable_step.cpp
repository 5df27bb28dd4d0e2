// The stable time step: the element eigenvalue bound is exact per element, bounds the
// assembled mesh's highest frequency from above, and follows slivers.
#include "support_fem.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace femdem;

namespace {
Mesh<3> reduced(Mesh<3> m) {
  m.set_hex_integration(HexIntegration::reduced);
  return m;
}
}  // namespace

TEST_CASE("the element bound never exceeds the assembled critical step and is tight", "[unit][stable_step]") {
  const LinearElastic mat(2700, 30e9, 0.25);
  auto check = [&]<int Dim>(const Mesh<Dim>& m, bool plane_stress, Real min_ratio) {
    Simulator<Dim, LinearElastic> sim(Mesh<Dim>(m), {.plane = plane_stress ? Plane::stress : Plane::strain});
    sim.set_material("body", mat);
    sim.prepare();
    const Real bound = sim.stable_time_step().dt;
    const Real exact = 2 / std::sqrt(test::assembled_max_eigenvalue<Dim>(m, mat, plane_stress));
    INFO("bound " << bound << " exact " << exact);
    WARN(Dim << "D " << m.n_elements() << " elements: bound / exact critical step = " << bound / exact);
    CHECK(bound <= exact * (1 + 1e-12));
    CHECK(bound >= min_ratio * exact);
  };
  // regular meshes: the bound is within 6-25 % of the exact step
  check.operator()<2>(test::jittered_mesh<2>(CellShape::triangle, 8, 1, 0.0), false, 0.93);
  check.operator()<2>(test::jittered_mesh<2>(CellShape::triangle, 8, 1, 0.0), true, 0.9);
  check.operator()<2>(test::jittered_mesh<2>(CellShape::quad, 8, 1, 0.0), false, 0.86);
  check.operator()<3>(test::jittered_mesh<3>(CellShape::tet, 3, 1, 0.0), false, 0.75);
  check.operator()<3>(test::jittered_mesh<3>(CellShape::hex, 3, 1, 0.0), false, 0.79);
  check.operator()<3>(reduced(test::jittered_mesh<3>(CellShape::hex, 3, 1, 0.0)), false, 0.79);
  // distorted meshes: small elements among large ones borrow mass from their nodes (the split
  // of the lumped masses); with each element's own share only, these fell to 0.40-0.80
  check.operator()<2>(test::jittered_mesh<2>(CellShape::triangle, 6, 1), false, 0.8);
  check.operator()<2>(test::jittered_mesh<2>(CellShape::triangle, 6, 2), true, 0.8);
  check.operator()<2>(test::jittered_mesh<2>(CellShape::quad, 6, 3), false, 0.8);
  check.operator()<3>(test::jittered_mesh<3>(CellShape::tet, 3, 4), false, 0.65);
  check.operator()<3>(test::jittered_mesh<3>(CellShape::hex, 3, 5), false, 0.75);
  check.operator()<3>(reduced(test::jittered_mesh<3>(CellShape::hex, 3, 5)), false, 0.75);
}

TEST_CASE("Tet4's closed-form element eigenvalue equals the dense 12 × 12 one", "[unit][stable_step]") {
  // λ_max(M⁻¹K) with K = V Bᵀ D B assembled from engineering B and D, solved densely, for
  // distorted tetrahedra, slivers among them, with unequal nodal masses (the mass split)
  std::mt19937 rng(9);
  std::uniform_real_distribution<Real> u(-1, 1), mass(0.2, 3);
  const ElasticModuli em = ElasticModuli::from_young_poisson(30e9, 0.3);
  const auto D = time::engineering_elasticity<3>(em, false);
  Real worst = 0;
  for (int k = 0; k < 500; ++k) {
    Eigen::Matrix<Real, 3, 4> x;
    x << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
    const Real jitter = k % 5 == 0 ? 0.49 : 0.3;  // every fifth nearly flat
    for (int a = 0; a < 4; ++a)
      for (int c = 0; c < 3; ++c) x(c, a) = 0.01 * (x(c, a) + jitter * u(rng));
    Eigen::Matrix<Real, 4, 1> m;
    for (int a = 0; a < 4; ++a) m[a] = 1e-3 * mass(rng);
    Mat<3> J;
    for (int c = 0; c < 3; ++c) J.col(c) = x.col(c + 1) - x.col(0);
    if (!(J.determinant() > 0)) continue;
    const Eigen::Matrix<Real, 3, 4> dN = ShapeTables<Tet4>::gradient_matrix(0);
    const auto B = time::strain_displacement<3, 4>(Eigen::Matrix<Real, 3, 4>(J.transpose().inverse() * dN));
    const Eigen::Matrix<Real, 12, 12> K = (J.determinant() / 6) * B.transpose() * D * B;
    Eigen::Matrix<Real, 12, 1> s;
    for (int a = 0; a < 4; ++a) s.segment<3>(3 * a).setConstant(1 / std::sqrt(m[a]));
    const Real dense = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Real, 12, 12>>(
                           Eigen::Matrix<Real, 12, 12>(s.asDiagonal() * K * s.asDiagonal()), Eigen::EigenvaluesOnly)
                           .eigenvalues()
                           .maxCoeff();
    worst = std::max(worst, std::abs(time::element_max_eigenvalue<Tet4, 3>(x, em, m, false) / dense - 1));
  }
  WARN("Tet4 element eigenvalue: worst relative difference from the dense solve " << worst);
  CHECK(worst <= 1e-10);
}

TEST_CASE("h/c_p overestimates the critical step of triangles, the bound does not", "[unit][stable_step]") {
  // An equilateral triangle of side h: h/c_p with the smallest height is still too large.
  const LinearElastic mat(2700, 30e9, 0.25);
  const Real h = 0.01;
  Eigen::Matrix<Real, 2, 3> x;
  x << 0, h, 0.5 * h, 0, 0, std::sqrt(3.0) / 2 * h;
  const Real lmax = time::element_max_eigenvalue<Tri3, 2>(x, mat.elastic_moduli(), mat.density(), false);
  const Real dt = 2 / std::sqrt(lmax);
  const Real cp = std::sqrt(mat.elastic_moduli().p_wave() / mat.density());
  const Real naive = std::sqrt(3.0) / 2 * h / cp;
  CHECK(dt < naive);
  // the highest mode is the breathing mode (uniform ε_xx = ε_yy): ω² = 12 (λ + G) / (ρ h²), so
  // Δt / (height / c_p) = (2/3) sqrt((λ + 2G) / (λ + G)) = sqrt(2/3) for ν = 1/4
  const Real lam = mat.elastic_moduli().lame(), G = mat.elastic_moduli().shear;
  CHECK(dt / naive == Approx(2.0 / 3 * std::sqrt((lam + 2 * G) / (lam + G))).epsilon(1e-12));
}

TEST_CASE("a sliver element lowers the stable step, and the simulator names it", "[unit][stable_step]") {
  // A unit square of two triangles with a sliver 1e-3 thick on its top edge: the sliver's apex
  // belongs to it alone, so its thin direction sets the critical step of the whole mesh.
  MeshBuilder<2> b;
  b.add_node({0, 0});
  b.add_node({1, 0});
  b.add_node({1, 1});
  b.add_node({0, 1});
  b.add_node({0.5, 1.0 + 1e-3});
  b.add_element<Tri3>({NodeId(0), NodeId(1), NodeId(2)}, 1);
  b.add_element<Tri3>({NodeId(0), NodeId(2), NodeId(3)}, 2);
  b.add_element<Tri3>({NodeId(3), NodeId(2), NodeId(4)}, 3);  // the sliver
  for (Index e = 0; e < 3; ++e) b.add_to_group("body", ElementId(e));
  const Mesh<2> mesh = b.build();
  const LinearElastic mat(2700, 30e9, 0.25);
  Simulator<2, LinearElastic> sim{Mesh<2>(mesh)};
  sim.set_material("body", mat);
  sim.prepare();
  const Real cp = std::sqrt(mat.elastic_moduli().p_wave() / mat.density());
  const Real exact = 2 / std::sqrt(test::assembled_max_eigenvalue<2>(mesh, mat, false));
  WARN("sliver: bound " << sim.stable_time_step().dt << " s, exact " << exact << " s, h/c_p of the square " << 1 / cp << " s");
  CHECK(sim.mesh().element_tag(ElementId(sim.stable_time_step().element)) == 3);
  CHECK(sim.stable_time_step().dt <= exact);
  CHECK(sim.stable_time_step().dt >= 0.5 * exact);
  CHECK(exact < 0.01 / cp);  // the sliver, not the square's size, sets the step
  CHECK(sim.time_step() == Approx(0.5 * sim.stable_time_step().dt));
}

TEST_CASE("the bound on threads sums each node's shares in the serial loop's order: the same bits on 1, 2 and 7 threads",
          "[unit][stable_step]") {
  const LinearElastic mat(2700, 30e9, 0.25);
  auto bound_on = [&]<int Dim>(const Mesh<Dim>& m, int threads) {
    SimulatorOptions<Dim> opt;
    opt.threads = threads;
    Simulator<Dim, LinearElastic> sim(Mesh<Dim>(m), opt);
    sim.set_material("body", mat);
    sim.prepare();
    return sim.stable_time_step();
  };
  auto check = [&]<int Dim>(const Mesh<Dim>& m) {
    const auto one = bound_on.template operator()<Dim>(m, 1);
    INFO(Dim << "D, " << m.n_elements() << " elements");
    CHECK(one.dt > 0);
    for (int threads : {2, 7}) {
      const auto many = bound_on.template operator()<Dim>(m, threads);
      CHECK(many.dt == one.dt);  // (the masses split by demand: the nodes' sums, then pass 2)
      CHECK(many.element == one.element);
    }
  };
  // distorted meshes of several chunks, where the split moves the bound (see the first test)
  check.operator()<2>(test::jittered_mesh<2>(CellShape::triangle, 12, 1));
  check.operator()<3>(test::jittered_mesh<3>(CellShape::tet, 5, 4));
  check.operator()<3>(test::jittered_mesh<3>(CellShape::hex, 6, 5));
}
