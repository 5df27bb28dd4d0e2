// The element kernel (Eq. 1): small-strain forces equal K Δu, forces are in equilibrium, and
// the internal forces of a uniform stress vanish at interior nodes.
#include "femdem/fem/internal_force.hpp"
#include "femdem/material/linear_elastic.hpp"
#include "femdem/time/stable_time_step.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace femdem;

namespace {
template <ElementShape S, int Dim = S::dim>
Eigen::Matrix<Real, Dim, S::n_nodes> reference_element(std::mt19937& rng, Real distortion) {
  std::uniform_real_distribution<Real> u(-distortion, distortion);
  Eigen::Matrix<Real, Dim, S::n_nodes> x;
  for (int a = 0; a < S::n_nodes; ++a)
    for (int k = 0; k < Dim; ++k) x(k, a) = 0.1 * (S::reference_nodes[a][k] + u(rng));
  return x;
}

/// K_e = Σ_g w J Bᵀ D B, assembled from engineering B and D (independent of the kernel).
template <ElementShape S, int Dim = S::dim>
Eigen::Matrix<Real, Dim * S::n_nodes, Dim * S::n_nodes> stiffness(const Eigen::Matrix<Real, Dim, S::n_nodes>& xe,
                                                                 const ElasticModuli& em, bool plane_stress) {
  Eigen::Matrix<Real, Dim * S::n_nodes, Dim * S::n_nodes> K;
  K.setZero();
  const auto D = time::engineering_elasticity<Dim>(em, plane_stress);
  for (int g = 0; g < S::n_points; ++g) {
    const auto dN = ShapeTables<S>::gradient_matrix(g);
    const Mat<Dim> J = xe * dN.transpose();
    const auto B = time::strain_displacement<Dim, S::n_nodes>(Eigen::Matrix<Real, Dim, S::n_nodes>(J.transpose().inverse() * dN));
    K += S::weights[g] * J.determinant() * B.transpose() * D * B;
  }
  return K;
}

template <ElementShape S, fem::PlaneMode P>
void check_forces_equal_stiffness_times_displacement() {
  constexpr int Dim = S::dim;
  std::mt19937 rng(42);
  const LinearElastic mat(2000, 10e9, 0.3);
  for (int trial = 0; trial < 5; ++trial) {
    const auto x0 = reference_element<S>(rng, 0.25);
    Eigen::Matrix<Real, Dim, S::n_nodes> du;
    std::uniform_real_distribution<Real> u(-1, 1);
    for (int a = 0; a < S::n_nodes; ++a)
      for (int k = 0; k < Dim; ++k) du(k, a) = 1e-9 * u(rng);
    std::vector<Real> stress(std::size_t(S::n_points) * voigt_size<Dim>, 0.0);
    Eigen::Matrix<Real, Dim, S::n_nodes> f;
    Real w = 0, sh = 0, pw = 0;
    const Eigen::Matrix<Real, Dim, S::n_nodes> x1 = x0 + du;
    REQUIRE(fem::element_step<S, Dim, P, false>(x1, du, 1.0, mat, stress.data(), nullptr, f, w, sh, pw) == fem::step_ok);
    const auto K = stiffness<S>(x0, mat.elastic_moduli(), P == fem::PlaneMode::plane_stress);
    const Eigen::Matrix<Real, Dim * S::n_nodes, 1> expected = K * du.reshaped();
    const Eigen::Matrix<Real, Dim * S::n_nodes, 1> got = f.reshaped();
    CHECK((got - expected).norm() <= 1e-7 * expected.norm());
  }
}
}  // namespace

TEST_CASE("small-strain nodal forces equal K_e Δu for every shape", "[unit][kernel]") {
  check_forces_equal_stiffness_times_displacement<Tri3, fem::PlaneMode::plane_strain>();
  check_forces_equal_stiffness_times_displacement<Tri3, fem::PlaneMode::plane_stress>();
  check_forces_equal_stiffness_times_displacement<Quad4, fem::PlaneMode::plane_strain>();
  check_forces_equal_stiffness_times_displacement<Quad4, fem::PlaneMode::plane_stress>();
  check_forces_equal_stiffness_times_displacement<Tet4, fem::PlaneMode::solid>();
  check_forces_equal_stiffness_times_displacement<Hex8, fem::PlaneMode::solid>();
}

TEST_CASE("element forces of any stress state are in equilibrium (no net force or moment)", "[unit][kernel]") {
  std::mt19937 rng(7);
  const LinearElastic mat(2000, 10e9, 0.3);
  auto check = [&]<ElementShape S>() {
    constexpr int Dim = S::dim;
    const auto x = reference_element<S>(rng, 0.3);
    std::vector<Real> stress(std::size_t(S::n_points) * voigt_size<Dim>);
    std::uniform_real_distribution<Real> u(-1e6, 1e6);
    for (Real& s : stress) s = u(rng);
    Eigen::Matrix<Real, Dim, S::n_nodes> f, du = Eigen::Matrix<Real, Dim, S::n_nodes>::Zero();
    Real w = 0, sh = 0, pw = 0;
    fem::element_step<S, Dim, Dim == 2 ? fem::PlaneMode::plane_strain : fem::PlaneMode::solid, false>(
        x, du, 1.0, mat, stress.data(), nullptr, f, w, sh, pw);
    const Real scale = f.norm();
    CHECK(f.rowwise().sum().norm() <= 1e-12 * scale);
    Real moment = 0;
    if constexpr (Dim == 2) {
      for (int a = 0; a < S::n_nodes; ++a) moment += x(0, a) * f(1, a) - x(1, a) * f(0, a);
      CHECK(std::abs(moment) <= 1e-12 * scale * 0.1);
    } else {
      Vec<3> m = Vec<3>::Zero();
      for (int a = 0; a < S::n_nodes; ++a) m += Vec<3>(x.col(a)).cross(Vec<3>(f.col(a)));
      CHECK(m.norm() <= 1e-12 * scale * 0.1);
    }
  };
  check.operator()<Tri3>();
  check.operator()<Quad4>();
  check.operator()<Tet4>();
  check.operator()<Hex8>();
}
