#pragma once
/// \file fem/hex8_reduced.hpp
/// The one-point hexahedron (Hex8R) of Flanagan & Belytschko (1981): the uniform-gradient stress
/// point and the stiffness form of their hourglass control, batched eight elements at a time.
///
/// Geometry in modes. With the node signs (ξ_a, η_a, ζ_a) = ±1, the node coordinates x_a have
/// the modal vectors c_m = Σ_a φ_m(a) x_a, φ ∈ {ξ, η, ζ, ξη, ηζ, ζξ, ξηζ}: an 8-point
/// Walsh–Hadamard transform (24 additions a component). The trilinear map's exact volume is
///
///   V = [c_ξ, c_η, c_ζ] / 64 + ([c_ξη, c_η, c_ηζ] + [c_ζξ, c_ηζ, c_ζ] + [c_ξ, c_ξη, c_ζξ]) / 192,
///
/// ([a, b, c] = a · (b × c); c_ξηζ does not enter), and the uniform gradient of FB is
/// b_a = (1/V) ∫ ∇N_a dV = (1/V) ∂V/∂x_a = (1/V) Σ_m φ_m(a) g_m with g_m = ∂V/∂c_m (twelve cross
/// products). So Σ_a x_a ⊗ b_a = I and Σ_a b_a = 0 hold exactly on any hexahedron: the
/// element passes the patch test distorted.
///
/// Hourglass. The four modes h ∈ {ξη, ηζ, ζξ, ξηζ} that the mean strain cannot see are held by
/// FB's γ_a = h_a − Σ_k (h · x_k) b_ka, orthogonal to every linear field. Their rates and the
/// stiffness form need no γ at all: q_h = c_h(Δu) − L c_h(x) (L = Σ Δu_a ⊗ b_a), the resultant
/// Q_h ← R Q_h + κ q_h (rotated with the stress, so a rigid rotation keeps it), and the nodal
/// forces f_a = Σ_m φ_m(a) (σ − P/V) g_m + Σ_h h_a Q_h with P = Σ_h Q_h ⊗ c_h(x): one inverse
/// transform. κ = ε (λ + 2μ) V (b · b) / 3, fixed on the reference configuration, so that the
/// hourglass energy Σ |Q_h|² / 2κ is exact and the energy ledger books it.
///
/// The strain increment and spin are taken on x^{n+½} (a rigid rotation gives exactly zero
/// strain), the forces on x^{n+1}, as in every kernel (internal_force.hpp). Each lane depends on
/// its element alone: the same bits for any chunking, so for any thread count.
#include "femdem/core/node_view.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/core/vector_clones.hpp"
#include "femdem/fem/batched_pass.hpp"
#include "femdem/fem/block_state.hpp"
#include "femdem/fem/lane_material.hpp"
#include "femdem/fem/rotation.hpp"
#include "femdem/material/concepts.hpp"
#include "femdem/material/elastic_parameters.hpp"

#include <cstdint>

namespace femdem::fem {

namespace hex8r {

/// The Gmsh node held in slot j of the transform: the node whose positive signs are the zero
/// bits of j (bit 0 ξ, bit 1 η, bit 2 ζ), so that the plain Walsh–Hadamard transform of the
/// slots gives out[m] = Σ_a φ_m(a) x_a, m's bits naming the factors of φ_m.
inline constexpr int slot_node[8] = {6, 7, 5, 4, 2, 3, 1, 0};
enum Mode : int { xi = 1, eta = 2, xi_eta = 3, zeta = 4, zeta_xi = 5, eta_zeta = 6, xi_eta_zeta = 7 };
/// The modes of the volume gradient g (in g's order) and the hourglass modes (in Q's order).
inline constexpr int gradient_modes[6] = {xi, eta, zeta, xi_eta, eta_zeta, zeta_xi};
inline constexpr int hourglass_modes[4] = {xi_eta, eta_zeta, zeta_xi, xi_eta_zeta};
/// Components of the hourglass resultants Q per element: 4 modes × 3 directions.
inline constexpr int n_hourglass = 12;

/// out[m] = Σ_j (−1)^{popcount(m & j)} v[j], in place; its own inverse up to a factor 8. Written
/// out butterfly by butterfly: a loop over the stride would keep the lane loops around it from
/// vectorising.
[[gnu::always_inline]] inline void walsh_hadamard8(Real (&v)[8]) {
  auto butterfly = [&v](int i, int j) {
    const Real a = v[i], b = v[j];
    v[i] = a + b;
    v[j] = a - b;
  };
  butterfly(0, 1), butterfly(2, 3), butterfly(4, 5), butterfly(6, 7);
  butterfly(0, 2), butterfly(1, 3), butterfly(4, 6), butterfly(5, 7);
  butterfly(0, 4), butterfly(1, 5), butterfly(2, 6), butterfly(3, 7);
}

[[gnu::always_inline]] inline void cross_add(const Real (&a)[3], const Real (&b)[3], Real s, Real (&out)[3]) {
  out[0] += s * (a[1] * b[2] - a[2] * b[1]);
  out[1] += s * (a[2] * b[0] - a[0] * b[2]);
  out[2] += s * (a[0] * b[1] - a[1] * b[0]);
}

/// g_m = ∂V/∂c_m for the six gradient modes and the exact volume V, from the modal vectors c
/// (indexed by mode; c[0] unused).
[[gnu::always_inline]] inline void volume_gradient(const Real (&c)[8][3], Real (&g)[6][3], Real& V) {
  constexpr Real a = 1.0 / 64, b = 1.0 / 192;
  for (auto& gi : g) gi[0] = gi[1] = gi[2] = 0;
  const auto &cx = c[xi], &ce = c[eta], &cz = c[zeta], &cxe = c[xi_eta], &cez = c[eta_zeta], &czx = c[zeta_xi];
  cross_add(ce, cz, a, g[0]), cross_add(cxe, czx, b, g[0]);
  cross_add(cz, cx, a, g[1]), cross_add(cez, cxe, b, g[1]);
  cross_add(cx, ce, a, g[2]), cross_add(czx, cez, b, g[2]);
  cross_add(ce, cez, b, g[3]), cross_add(czx, cx, b, g[3]);
  cross_add(cxe, ce, b, g[4]), cross_add(cz, czx, b, g[4]);
  cross_add(cez, cz, b, g[5]), cross_add(cx, cxe, b, g[5]);
  // V is cubic in x: 3V = Σ_a x_a · ∂V/∂x_a = Σ_m c_m · g_m
  Real s = 0;
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 3; ++k) s += c[gradient_modes[i]][k] * g[i][k];
  V = s / 3;
}

/// The modal vectors of an element's node values (Dim × 8 Eigen matrix, Gmsh order).
template <class Nodes>
inline void modes_of(const Nodes& xe, Real (&c)[8][3]) {
  for (int k = 0; k < 3; ++k) {
    Real v[8];
    for (int j = 0; j < 8; ++j) v[j] = xe(k, slot_node[j]);
    walsh_hadamard8(v);
    for (int m = 0; m < 8; ++m) c[m][k] = v[m];
  }
}

/// ∫ ∇N_a dV of each node (3 × 8, Gmsh order) and the exact volume V of one element, from its
/// modal vectors c (modes_of).
inline Eigen::Matrix<Real, 3, 8> volume_gradients(const Real (&c)[8][3], Real& V) {
  Real g[6][3];
  volume_gradient(c, g, V);
  Eigen::Matrix<Real, 3, 8> out;
  for (int k = 0; k < 3; ++k) {
    Real v[8] = {};
    for (int i = 0; i < 6; ++i) v[gradient_modes[i]] = g[i][k];
    walsh_hadamard8(v);
    for (int j = 0; j < 8; ++j) out(k, slot_node[j]) = v[j];
  }
  return out;
}

/// The same from the element's nodes (Dim × 8 Eigen matrix, Gmsh order).
template <class Nodes>
inline Eigen::Matrix<Real, 3, 8> volume_gradients(const Nodes& xe, Real& V) {
  Real c[8][3];
  modes_of(xe, c);
  return volume_gradients(c, V);
}

/// FB's stabilisation vectors γ (4 × 8, Gmsh order) of one element: the hourglass modes made
/// orthogonal to the linear fields, from the element's modal vectors c and ∂V/∂x with its volume.
inline Eigen::Matrix<Real, 4, 8> stabilisation_vectors(const Real (&c)[8][3], const Eigen::Matrix<Real, 3, 8>& dV, Real V) {
  const Eigen::Matrix<Real, 3, 8> b = dV / V;
  Eigen::Matrix<Real, 4, 8> gamma;
  for (int i = 0; i < 4; ++i)
    for (int a = 0; a < 8; ++a) {
      const auto& r = Hex8::reference_nodes[std::size_t(a)];
      const int m = hourglass_modes[i];
      Real h = 1;
      if (m & 1) h *= r[0];
      if (m & 2) h *= r[1];
      if (m & 4) h *= r[2];
      gamma(i, a) = h - (c[m][0] * b(0, a) + c[m][1] * b(1, a) + c[m][2] * b(2, a));
    }
  return gamma;
}

/// The same from the element's nodes alone.
template <class Nodes>
inline Eigen::Matrix<Real, 4, 8> stabilisation_vectors(const Nodes& xe) {
  Real c[8][3], V;
  modes_of(xe, c);
  const Eigen::Matrix<Real, 3, 8> dV = volume_gradients(c, V);
  return stabilisation_vectors(c, dV, V);
}

/// κ = ε (λ + 2μ) V (b · b) / 3 of one element at configuration xe.
template <class Nodes>
inline Real hourglass_stiffness(const Nodes& xe, const ElasticModuli& em, Real coefficient) {
  Real V;
  const Eigen::Matrix<Real, 3, 8> dV = volume_gradients(xe, V);
  return coefficient * em.p_wave() * dV.squaredNorm() / (3 * V);
}

/// The internal forces of one element from its stress and hourglass resultants (3 × 8).
template <class Nodes>
inline Eigen::Matrix<Real, 3, 8> element_force(const Nodes& xe, const Real* sigma, const Real* hourglass) {
  Real c[8][3], V;
  modes_of(xe, c);
  const Eigen::Matrix<Real, 3, 8> dV = volume_gradients(c, V);
  Mat<3> S;
  S << sigma[0], sigma[3], sigma[5], sigma[3], sigma[1], sigma[4], sigma[5], sigma[4], sigma[2];
  Eigen::Matrix<Real, 3, 8> f = S * dV;
  if (hourglass) {
    const Eigen::Matrix<Real, 4, 8> gamma = stabilisation_vectors(c, dV, V);
    for (int i = 0; i < 4; ++i)
      for (int a = 0; a < 8; ++a)
        for (int k = 0; k < 3; ++k) f(k, a) += gamma(i, a) * hourglass[3 * i + k];
  }
  return f;
}

/// Σ |Q_h|² / 2κ of one element.
inline Real hourglass_energy(const Real* hourglass, Real kappa) {
  Real s = 0;
  for (int c = 0; c < n_hourglass; ++c) s += hourglass[c] * hourglass[c];
  return kappa > 0 ? s / (2 * kappa) : 0;
}

}  // namespace hex8r

namespace detail {

/// One batch of Hex8R: lane l of every array belongs to one element (struct-of-arrays).
struct Hex8RLanes {
  static constexpr int width = 8;
  alignas(64) Real cx[8][3][width];   ///< x^{n+1} of the nodes in transform slots, then its modes
  alignas(64) Real cu[8][3][width];   ///< Δu = Δt v^{n+½} likewise
  alignas(64) Real sig[6][width];     ///< σⁿ in, Q σⁿ Qᵀ after kinematics()
  alignas(64) Real de[6][width];      ///< Δε (tensor components)
  alignas(64) Real hg[4][3][width];   ///< hourglass resultants Q_h: in, then R Q_h + κ q_h
  alignas(64) Real kappa[width];      ///< κ of each element
  alignas(64) Real hg_shadow[width];  ///< κ |q|² / 2: the hourglass part of ½ Δuᵀ K Δu
  alignas(64) Real force[8][3][width];  ///< the forces, in transform slots
  alignas(64) Real volume_end[width];   ///< V on x^{n+1}

  /// The modes of x and Δu, Δε, the rotated stress and the new hourglass resultants.
  FEMDEM_VECTOR_CLONES void kinematics() {
    for (int l = 0; l < width; ++l)
      for (int k = 0; k < 3; ++k) {
        Real v[8], u[8];
        for (int j = 0; j < 8; ++j) v[j] = cx[j][k][l], u[j] = cu[j][k][l];
        hex8r::walsh_hadamard8(v);
        hex8r::walsh_hadamard8(u);
        for (int j = 0; j < 8; ++j) cx[j][k][l] = v[j], cu[j][k][l] = u[j];
      }
    for (int l = 0; l < width; ++l) {
      Real c[8][3], g[6][3], V;
      for (int m = 1; m < 8; ++m)
        for (int k = 0; k < 3; ++k) c[m][k] = cx[m][k][l] - 0.5 * cu[m][k][l];  // x^{n+½}; c[0] (the mean) is not used
      hex8r::volume_gradient(c, g, V);
      const Real inv_V = 1 / V;
      Real L[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          Real s = 0;
          for (int m = 0; m < 6; ++m) s += cu[hex8r::gradient_modes[m]][i][l] * g[m][j];
          L[i][j] = s * inv_V;
        }
      de[0][l] = L[0][0];
      de[1][l] = L[1][1];
      de[2][l] = L[2][2];
      de[3][l] = 0.5 * (L[0][1] + L[1][0]);
      de[4][l] = 0.5 * (L[1][2] + L[2][1]);
      de[5][l] = 0.5 * (L[0][2] + L[2][0]);
      Real Q[3][3];
      hughes_winget_rotation(L, Q);
      rotate_voigt(Q, sig[0][l], sig[1][l], sig[2][l], sig[3][l], sig[4][l], sig[5][l]);
      Real shadow = 0;
      for (int h = 0; h < 4; ++h) {
        const int m = hex8r::hourglass_modes[h];
        Real q[3], r[3];
        for (int i = 0; i < 3; ++i) q[i] = cu[m][i][l] - (L[i][0] * c[m][0] + L[i][1] * c[m][1] + L[i][2] * c[m][2]);
        for (int i = 0; i < 3; ++i) r[i] = Q[i][0] * hg[h][0][l] + Q[i][1] * hg[h][1][l] + Q[i][2] * hg[h][2][l];
        for (int i = 0; i < 3; ++i) {
          hg[h][i][l] = r[i] + kappa[l] * q[i];
          shadow += q[i] * q[i];
        }
      }
      hg_shadow[l] = 0.5 * kappa[l] * shadow;
    }
  }

  /// The forces on x^{n+1} from the updated sig and hg, and the volume there.
  FEMDEM_VECTOR_CLONES void forces() {
    for (int l = 0; l < width; ++l) {
      Real c[8][3], g[6][3], V;
      for (int m = 0; m < 8; ++m)
        for (int k = 0; k < 3; ++k) c[m][k] = cx[m][k][l];
      hex8r::volume_gradient(c, g, V);
      volume_end[l] = V;
      const Real inv_V = 1 / V;
      // T = σ − P / V, P = Σ_h Q_h ⊗ c_h
      const Real S[3][3] = {{sig[0][l], sig[3][l], sig[5][l]}, {sig[3][l], sig[1][l], sig[4][l]}, {sig[5][l], sig[4][l], sig[2][l]}};
      Real T[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          Real p = 0;
          for (int h = 0; h < 4; ++h) p += hg[h][i][l] * c[hex8r::hourglass_modes[h]][j];
          T[i][j] = S[i][j] - p * inv_V;
        }
      Real F[8][3];
      for (int k = 0; k < 3; ++k) F[0][k] = 0, F[hex8r::xi_eta_zeta][k] = 0;
      for (int m = 0; m < 6; ++m)
        for (int i = 0; i < 3; ++i) F[hex8r::gradient_modes[m]][i] = T[i][0] * g[m][0] + T[i][1] * g[m][1] + T[i][2] * g[m][2];
      for (int h = 0; h < 4; ++h)
        for (int i = 0; i < 3; ++i) F[hex8r::hourglass_modes[h]][i] += hg[h][i][l];
      for (int k = 0; k < 3; ++k) {
        Real v[8];
        for (int m = 0; m < 8; ++m) v[m] = F[m][k];
        hex8r::walsh_hadamard8(v);
        for (int j = 0; j < 8; ++j) force[j][k][l] = v[j];
      }
    }
  }
};

}  // namespace detail

/// Eq. 1 over one block of Hex8R (3D solid), batched; the arguments and results of
/// element_pass(), the hourglass resultants and stiffnesses in the block state.
template <bool Energy, class M>
ElementPassResult hex8r_pass(Index first, Index size, const Index* connectivity, const std::uint8_t* alive,
                             BlockState<Hex8R, M>& bs, const M* materials, const NodeView& nodes, Real dt, int threads,
                             ElementForces element_forces) {
  using Lanes = detail::Hex8RLanes;
  constexpr int W = Lanes::width;
  constexpr int nh = hex8r::n_hourglass;
  auto load = [&](Lanes& b, int n, Index e) {
    const Index* en = connectivity + std::size_t(e) * 8;
    for (int j = 0; j < 8; ++j) {
      const std::size_t o = std::size_t(en[hex8r::slot_node[j]]) * 3;
      for (int k = 0; k < 3; ++k) {
        b.cx[j][k][n] = nodes.position[o + k];
        b.cu[j][k][n] = dt * nodes.velocity[o + k];
      }
    }
    const Real* s = bs.stress.data() + std::size_t(e) * 6;
    for (int c = 0; c < 6; ++c) b.sig[c][n] = s[c];
    const Real* q = bs.hourglass.data() + std::size_t(e) * nh;
    for (int h = 0; h < 4; ++h)
      for (int k = 0; k < 3; ++k) b.hg[h][k][n] = q[3 * h + k];
    b.kappa[n] = bs.hourglass_stiffness[std::size_t(e)];
  };
  auto run = [&](Lanes& b, const Index (&batch)[W], int n, ElementPassResult& r) {
    for (int l = n; l < W; ++l) {  // idle lanes compute a copy of lane 0
      for (int j = 0; j < 8; ++j)
        for (int k = 0; k < 3; ++k) b.cx[j][k][l] = b.cx[j][k][0], b.cu[j][k][l] = b.cu[j][k][0];
      for (int c = 0; c < 6; ++c) b.sig[c][l] = b.sig[c][0];
      for (int h = 0; h < 4; ++h)
        for (int k = 0; k < 3; ++k) b.hg[h][k][l] = b.hg[h][k][0];
      b.kappa[l] = b.kappa[0];
    }
    b.kinematics();
    detail::LaneMaterialResult lane[W];
    for (int l = 0; l < n; ++l) {
      const Index e = batch[l];
      lane[l] = detail::lane_material_update<Energy>(b, l, e, first, bs, materials, r);
      Real* q = bs.hourglass.data() + std::size_t(e) * nh;
      for (int h = 0; h < 4; ++h)
        for (int k = 0; k < 3; ++k) q[3 * h + k] = b.hg[h][k][l];
    }
    b.forces();
    for (int l = 0; l < n; ++l) {
      const Index e = batch[l];
      if (!(b.volume_end[l] > 0) && r.inverted < 0) r.inverted = first + e;
      const Real dV = b.volume_end[l];
      if constexpr (!M::is_elastic)
        if (lane[l].plastic != 0) r.plastic_work += lane[l].plastic * dV;  // (most are elastic: skip the exact add)
      if constexpr (Energy) {
        r.strain_energy += lane[l].energy * dV, r.shadow += lane[l].shadow * dV;
        r.hourglass_energy += hex8r::hourglass_energy(bs.hourglass.data() + std::size_t(e) * nh, b.kappa[l]);
        r.hourglass_shadow += b.hg_shadow[l];
      }
      Real f[8][3];
      for (int j = 0; j < 8; ++j)
        for (int k = 0; k < 3; ++k) f[hex8r::slot_node[j]][k] = b.force[j][k][l];
      detail::deliver_forces<8>(f, e, connectivity, nodes, element_forces);
    }
  };
  return detail::batched_pass<8, Lanes>(first, size, connectivity, alive, nodes, threads, load, run);
}

}  // namespace femdem::fem
