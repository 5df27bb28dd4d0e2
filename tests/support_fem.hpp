#pragma once
// Test oracles built independently of the element kernel: the assembled small-strain
// stiffness and lumped mass of a mesh (engineering B and D), and jittered meshes.
#include "femdem/femdem.hpp"
#include "femdem/time/stable_time_step.hpp"

#include <Eigen/Eigenvalues>

#include <random>

namespace femdem::test {

/// Highest ω² of the assembled lumped-mass system, by a dense symmetric eigen-solve.
template <int Dim>
Real assembled_max_eigenvalue(const Mesh<Dim>& m, const LinearElastic& mat, bool plane_stress) {
  const Index n = m.n_nodes() * Dim;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd M = Eigen::VectorXd::Zero(n);
  const auto D = time::engineering_elasticity<Dim>(mat.elastic_moduli(), plane_stress);
  const auto& x = m.reference_positions();
  m.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    for (Index e = 0; e < b.size(); ++e) {
      const Index* nodes = b.nodes(e);
      Eigen::Matrix<Real, Dim, S::n_nodes> xe;
      for (int a = 0; a < S::n_nodes; ++a)
        for (int k = 0; k < Dim; ++k) xe(k, a) = x[std::size_t(nodes[a]) * Dim + k];
      const auto me = fem::lumped_mass<S, Dim>(xe, mat.density(), 1.0);
      for (int g = 0; g < S::n_points; ++g) {
        const auto dN = ShapeTables<S>::gradient_matrix(g);
        const Mat<Dim> J = xe * dN.transpose();
        const auto B = time::strain_displacement<Dim, S::n_nodes>(
            Eigen::Matrix<Real, Dim, S::n_nodes>(J.transpose().inverse() * dN));
        const Eigen::MatrixXd Ke = S::weights[std::size_t(g)] * J.determinant() * B.transpose() * D * B;
        for (int a = 0; a < S::n_nodes; ++a)
          for (int c = 0; c < S::n_nodes; ++c)
            K.block<Dim, Dim>(nodes[a] * Dim, nodes[c] * Dim) += Ke.block<Dim, Dim>(a * Dim, c * Dim);
      }
      for (int a = 0; a < S::n_nodes; ++a) M.segment<Dim>(nodes[a] * Dim).array() += me[a];
    }
  });
  const Eigen::VectorXd s = M.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd A = s.asDiagonal() * K * s.asDiagonal();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
}

/// A structured mesh of the unit square/cube whose interior nodes are moved at random by up
/// to `amount` × the cell size (a distorted mesh that keeps every element valid).
template <int Dim>
Mesh<Dim> jittered_mesh(CellShape cell, Index n, unsigned seed, Real amount = 0.2, Vec<Dim> size = Vec<Dim>::Ones()) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> u(-amount, amount);
  auto move = [&](const Vec<Dim>& X) {
    Vec<Dim> p = X;
    for (int k = 0; k < Dim; ++k)
      if (X[k] > 1e-12 && X[k] < size[k] - 1e-12) p[k] += size[k] / n * u(rng);
    return p;
  };
  if constexpr (Dim == 2) return structured_rectangle(size, n, n, cell, Vec<2>::Zero(), move);
  else return structured_box(size, n, n, n, cell, Vec<3>::Zero(), move);
}

}  // namespace femdem::test
