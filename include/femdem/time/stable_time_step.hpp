#pragma once
/// \file time/stable_time_step.hpp
/// The critical time step of central differences with lumped mass: Δt ≤ 2 / ω_max.
///
/// The bound used is the element eigenvalue inequality (Irons 1970; Hughes 1987, §9.3):
/// for K = Σ K_e and a lumped M = Σ M_e, every Rayleigh quotient uᵀKu / uᵀMu is a weighted mean
/// of element quotients, so ω_max² ≤ max_e λ_max(M_e⁻¹ K_e). Each element's λ_max is computed
/// exactly (a small symmetric eigenproblem), hence Δt_bound = 2 / sqrt(max_e λ_max) is a
/// provable lower bound of the true critical step of the assembled mesh — unlike h/c_p, which
/// is 10-20 % too large for triangles and far too large for slivers.
///
/// The inequality holds for any split M = Σ M_e of the lumped masses, not only each element's
/// own share: a small stiff element among large ones may borrow mass from its nodes' other
/// elements. StableStepBound (time/stable_step_bound.hpp) splits each node's mass in proportion to its elements'
/// stiffness demand (λ_e of the own-share bound × the own share), which leaves regular meshes as
/// they are and raises the bound of distorted meshes toward the assembled critical step.
#include "femdem/core/symmetric_eigen3.hpp"
#include "femdem/fem/hex8_reduced.hpp"
#include "femdem/fem/mass.hpp"
#include "femdem/mesh/shapes.hpp"
#include "femdem/material/concepts.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <type_traits>

namespace femdem::time {

/// Elasticity matrix in engineering Voigt order (2D: xx, yy, γxy; 3D: xx, yy, zz, γyz, γxz, γxy).
template <int Dim>
Eigen::Matrix<Real, Dim == 2 ? 3 : 6, Dim == 2 ? 3 : 6> engineering_elasticity(
    const ElasticModuli& em, bool plane_stress) {
  constexpr int n = Dim == 2 ? 3 : 6;
  Eigen::Matrix<Real, n, n> D = Eigen::Matrix<Real, n, n>::Zero();
  const Real mu = em.shear;
  Real lam = em.lame();
  if (Dim == 2 && plane_stress) lam = 2 * lam * mu / (lam + 2 * mu);
  for (int i = 0; i < Dim; ++i) {
    for (int j = 0; j < Dim; ++j) D(i, j) = lam;
    D(i, i) = lam + 2 * mu;
  }
  for (int i = Dim; i < n; ++i) D(i, i) = mu;
  return D;
}

/// Strain-displacement matrix (engineering Voigt) from spatial gradients G (Dim × n_nodes).
template <int Dim, int N>
Eigen::Matrix<Real, Dim == 2 ? 3 : 6, Dim * N> strain_displacement(const Eigen::Matrix<Real, Dim, N>& G) {
  Eigen::Matrix<Real, Dim == 2 ? 3 : 6, Dim * N> B = Eigen::Matrix<Real, Dim == 2 ? 3 : 6, Dim * N>::Zero();
  for (int a = 0; a < N; ++a) {
    const int c = Dim * a;
    for (int k = 0; k < Dim; ++k) B(k, c + k) = G(k, a);
    if constexpr (Dim == 2) {
      B(2, c) = G(1, a);
      B(2, c + 1) = G(0, a);
    } else {
      B(3, c + 1) = G(2, a);  // γyz
      B(3, c + 2) = G(1, a);
      B(4, c) = G(2, a);  // γxz
      B(4, c + 2) = G(0, a);
      B(5, c) = G(1, a);  // γxy
      B(5, c + 1) = G(0, a);
    }
  }
  return B;
}

/// λ_max(M⁻¹ K) of a uniform-strain element, K = V Bᵀ D B with B of the constant gradients
/// ∇N_a, in closed form. B M⁻¹ Bᵀ depends on the gradients only through G = Σ_a ∇N_a ∇N_aᵀ / m_a;
/// in G's principal axes (eigenvalues g1 ≤ g2 ≤ g3; the isotropic D is the same there) the
/// 6 × 6 problem splits into the shear modes, V μ (g_i + g_j), and the normal modes, V times the
/// eigenvalues of [(λ + 2μ) g_i δ_ij + λ √(g_i g_j) (1 − δ_ij)]: two 3 × 3 closed-form solves
/// instead of an iterative 6 × 6 one (5 × faster, the same value to 5e-13).
inline Real uniform_strain_max_eigenvalue(const Mat<3>& G, Real V, const ElasticModuli& em) {
  VoigtN<6> gv;
  gv << G(0, 0), G(1, 1), G(2, 2), G(0, 1), G(1, 2), G(0, 2);
  const std::array<Real, 3> g = symmetric_eigenvalues3(gv);
  const Real mu = em.shear, lambda = em.lame(), p_wave = em.p_wave();
  const Real r0 = std::sqrt(std::max(g[0], Real(0))), r1 = std::sqrt(std::max(g[1], Real(0))), r2 = std::sqrt(std::max(g[2], Real(0)));
  VoigtN<6> normal;
  normal << p_wave * g[0], p_wave * g[1], p_wave * g[2], lambda * r0 * r1, lambda * r1 * r2, lambda * r0 * r2;
  return V * std::max(mu * (g[1] + g[2]), symmetric_eigenvalues3(normal)[2]);
}

/// λ_max(M_e⁻¹ K_e) of one element at configuration xe, with nodal masses m (per unit
/// thickness in 2D: thickness cancels): its squared highest frequency. Any split of the
/// assembled nodal masses among the elements gives a valid bound (see the file comment), not
/// only the element's own share. Returns +∞ for an element with a non-positive Jacobian.
/// hourglass_stiffness: κ of a one-point hexahedron (Hex8R); its bound joins λ_max of the uniform
/// strain part and of κ Σ γ γᵀ by the angle between the modes they act on (exact on a box).
template <ElementShape S, int Dim>
Real element_max_eigenvalue(const Eigen::Matrix<Real, Dim, S::n_nodes>& xe, const ElasticModuli& em,
                            const Eigen::Matrix<Real, S::n_nodes, 1>& m, bool plane_stress, Real hourglass_stiffness = 0) {
  using Tables = ShapeTables<S>;
  constexpr int nv = Dim == 2 ? 3 : 6;
  constexpr int ndof = Dim * S::n_nodes;
  if constexpr (std::is_same_v<S, Tet4>) {
    (void)plane_stress, (void)hourglass_stiffness;
    Mat<3> J;
    for (int k = 0; k < 3; ++k) J.col(k) = xe.col(k + 1) - xe.col(0);
    const Real det = J.determinant();
    if (!(det > 0)) return infinity;
    const Mat<3> gradients = J.inverse().transpose();  // column k: ∇N_{k+1}; ∇N_0 = −their sum
    Mat<3> G = gradients.rowwise().sum() * gradients.rowwise().sum().transpose() / m[0];
    for (int a = 1; a < 4; ++a) G += gradients.col(a - 1) * gradients.col(a - 1).transpose() / m[a];
    return uniform_strain_max_eigenvalue(G, S::weights[0] * det, em);
  } else if constexpr (std::is_same_v<S, Hex8R>) {
    (void)plane_stress;
    Real c[8][3], V;
    fem::hex8r::modes_of(xe, c);
    const Eigen::Matrix<Real, 3, 8> dV = fem::hex8r::volume_gradients(c, V);
    if (!(V > 0)) return infinity;
    Mat<3> G = Mat<3>::Zero();
    for (int a = 0; a < 8; ++a) G += dV.col(a) * dV.col(a).transpose() / (m[a] * V * V);
    const Real uniform = uniform_strain_max_eigenvalue(G, V, em);
    if (!(hourglass_stiffness > 0)) return uniform;
    // the hourglass part κ Γ M⁻¹ Γᵀ (4 × 4), and how far its modes lean on the uniform ones:
    // K_u's range lies in (M^-½ b_k) ⊗ R³ and K_hg's in (M^-½ γ_h) ⊗ R³, so the cosine c of
    // the smallest principal angle between those two subspaces of R⁸ bounds their coupling, and
    // λ_max ≤ (a + b)/2 + √((a − b)²/4 + a b c²) — max(a, b) on a box, a + b at worst
    const Eigen::Matrix<Real, 8, 1> s = m.cwiseSqrt().cwiseInverse();
    const Eigen::Matrix<Real, 8, 4> eta = s.asDiagonal() * fem::hex8r::stabilisation_vectors(c, dV, V).transpose();
    const Eigen::Matrix<Real, 8, 3> beta = s.asDiagonal() * dV.transpose();
    const Eigen::Matrix<Real, 4, 4> eta_gram = eta.transpose() * eta;
    const Real hourglass = hourglass_stiffness * Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Real, 4, 4>>(
                                                     eta_gram, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
    // orthonormal bases β L_β⁻ᵀ and η L_η⁻ᵀ: C = L_β⁻¹ βᵀ η L_η⁻ᵀ, c² = λ_max(C Cᵀ)
    const Eigen::LLT<Mat<3>> lb(beta.transpose() * beta);
    const Eigen::LLT<Eigen::Matrix<Real, 4, 4>> le(eta_gram);
    Real c2 = 1;
    if (lb.info() == Eigen::Success && le.info() == Eigen::Success) {
      const Eigen::Matrix<Real, 3, 4> C =
          le.matrixL().solve(lb.matrixL().solve(beta.transpose() * eta).transpose()).transpose();
      const Mat<3> CC = C * C.transpose();
      VoigtN<6> cv;
      cv << CC(0, 0), CC(1, 1), CC(2, 2), CC(0, 1), CC(1, 2), CC(0, 2);
      c2 = std::clamp(symmetric_eigenvalues3(cv)[2], Real(0), Real(1));
    }
    const Real a = uniform, b = hourglass;
    return 0.5 * (a + b) + std::sqrt(0.25 * (a - b) * (a - b) + a * b * c2);
  } else if constexpr (is_simplex<S>) {
    (void)hourglass_stiffness;
    const auto D = engineering_elasticity<Dim>(em, plane_stress);
    // K_e = V BᵀDB: λ_max(M⁻¹K) = λ_max(V Lᵀ (B M⁻¹ Bᵀ) L) with D = L Lᵀ (the same nonzero spectrum)
    const Eigen::Matrix<Real, S::dim, S::n_nodes> dN = Tables::gradient_matrix(0);
    const Mat<Dim> J = xe * dN.transpose();
    const Real det = J.determinant();
    if (!(det > 0)) return infinity;
    const auto B = strain_displacement<Dim, S::n_nodes>(Eigen::Matrix<Real, Dim, S::n_nodes>(J.transpose().inverse() * dN));
    Eigen::Matrix<Real, ndof, 1> inv_m;
    for (int a = 0; a < S::n_nodes; ++a) inv_m.template segment<Dim>(Dim * a).setConstant(1 / m[a]);
    const Eigen::Matrix<Real, nv, nv> L = D.llt().matrixL();
    const Eigen::Matrix<Real, nv, nv> A = (S::weights[0] * det) * (L.transpose() * (B * inv_m.asDiagonal() * B.transpose()) * L);
    if constexpr (nv == 3) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Real, 3, 3>> es;
      es.computeDirect(A, Eigen::EigenvaluesOnly);
      return es.eigenvalues().maxCoeff();
    } else {
      return Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Real, nv, nv>>(A, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
    }
  } else {
    (void)hourglass_stiffness;
    const auto D = engineering_elasticity<Dim>(em, plane_stress);
    Eigen::Matrix<Real, ndof, ndof> K = Eigen::Matrix<Real, ndof, ndof>::Zero();
    for (int g = 0; g < S::n_points; ++g) {
      const Eigen::Matrix<Real, S::dim, S::n_nodes> dN = Tables::gradient_matrix(g);
      const Mat<Dim> J = xe * dN.transpose();
      const Real det = J.determinant();
      if (!(det > 0)) return infinity;
      const auto B = strain_displacement<Dim, S::n_nodes>(Eigen::Matrix<Real, Dim, S::n_nodes>(J.transpose().inverse() * dN));
      K.noalias() += (S::weights[std::size_t(g)] * det) * B.transpose() * D * B;
    }
    Eigen::Matrix<Real, ndof, 1> s;
    for (int a = 0; a < S::n_nodes; ++a)
      for (int k = 0; k < Dim; ++k) s[Dim * a + k] = 1 / std::sqrt(m[a]);
    const Eigen::Matrix<Real, ndof, ndof> A = s.asDiagonal() * K * s.asDiagonal();
    return Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Real, ndof, ndof>>(A, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  }
}

/// The same with the element's own row-sum masses of density ρ.
template <ElementShape S, int Dim>
Real element_max_eigenvalue(const Eigen::Matrix<Real, Dim, S::n_nodes>& xe, const ElasticModuli& em, Real density,
                            bool plane_stress) {
  return element_max_eigenvalue<S, Dim>(xe, em, fem::lumped_mass<S, Dim>(xe, density, 1), plane_stress);
}

/// The smallest element critical step and the element that sets it.
struct StableStep {
  Real dt = infinity;
  Index element = -1;
};

inline StableStep min_step(StableStep a, StableStep b) { return b.dt < a.dt ? b : a; }

}  // namespace femdem::time
