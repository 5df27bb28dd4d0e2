#pragma once
/// \file fem/tet4_batch.hpp
/// Eq. 1 for the four-node tetrahedron, eight elements at a time (SIMD across elements).
///
/// The same step as element_step<Tet4> (internal_force.hpp): the strain increment and spin on
/// x^{n+½}, the Hughes–Winget rotation, the material, the force σ adj(J)ᵀ ∂N/∂ξ w on x^{n+1}. The
/// 3 × 3 algebra is written out per lane over arrays [component][lane], so that the compiler turns
/// each loop over the eight lanes into vector instructions; a general 3 × 3 Eigen product on one
/// element vectorises poorly (odd sizes, shuffles). The material runs per element, as it
/// branches. Each lane's arithmetic depends on its element alone, so the result does not depend
/// on which elements share a batch: the same bits for any chunking, so for any thread count.
#include "femdem/core/node_view.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/core/vector_clones.hpp"
#include "femdem/fem/batched_pass.hpp"
#include "femdem/fem/block_state.hpp"
#include "femdem/fem/lane_material.hpp"
#include "femdem/fem/rotation.hpp"
#include "femdem/material/concepts.hpp"

#include <cstdint>

namespace femdem::fem {

namespace detail {

/// One batch of Tet4: lane l of every array belongs to one element (struct-of-arrays).
struct Tet4Lanes {
  static constexpr int width = 8;
  alignas(64) Real x[4][3][width];   ///< x^{n+1} of the nodes
  alignas(64) Real du[4][3][width];  ///< Δu = Δt v^{n+½}
  alignas(64) Real sig[6][width];    ///< σⁿ in, Q σⁿ Qᵀ after kinematics()
  alignas(64) Real de[6][width];     ///< Δε (tensor components)
  alignas(64) Real force[3][3][width];  ///< force[c][k]: component k on node c + 1 (node 0: minus their sum)
  alignas(64) Real det_end[width];   ///< det J on x^{n+1} (6 × volume)

  /// Δε and the rotated stress of every lane from x, du and sig.
  FEMDEM_VECTOR_CLONES void kinematics() {
    for (int l = 0; l < width; ++l) {
      // J on x^{n+½}: its columns are the edges from node 0
      Real J[3][3], G[3][3];
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) {
          J[k][c] = (x[c + 1][k][l] - 0.5 * du[c + 1][k][l]) - (x[0][k][l] - 0.5 * du[0][k][l]);
          G[k][c] = du[c + 1][k][l] - du[0][k][l];
        }
      Real A[3][3];
      adjugate(J, A);
      const Real inv_det = 1 / (J[0][0] * A[0][0] + J[0][1] * A[1][0] + J[0][2] * A[2][0]);
      // L = G J⁻¹ = G adj(J) / det J
      Real L[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) L[i][j] = (G[i][0] * A[0][j] + G[i][1] * A[1][j] + G[i][2] * A[2][j]) * inv_det;
      de[0][l] = L[0][0];
      de[1][l] = L[1][1];
      de[2][l] = L[2][2];
      de[3][l] = 0.5 * (L[0][1] + L[1][0]);
      de[4][l] = 0.5 * (L[1][2] + L[2][1]);
      de[5][l] = 0.5 * (L[0][2] + L[2][0]);
      Real Q[3][3];
      hughes_winget_rotation(L, Q);
      rotate_voigt(Q, sig[0][l], sig[1][l], sig[2][l], sig[3][l], sig[4][l], sig[5][l]);
    }
  }

  /// The forces σ adj(J)ᵀ ∂N/∂ξ w and det J, on x^{n+1}, from the updated sig.
  FEMDEM_VECTOR_CLONES void forces(Real weight) {
    for (int l = 0; l < width; ++l) {
      Real J[3][3];
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) J[k][c] = x[c + 1][k][l] - x[0][k][l];
      Real A[3][3];
      adjugate(J, A);
      det_end[l] = J[0][0] * A[0][0] + J[0][1] * A[1][0] + J[0][2] * A[2][0];
      const Real S[3][3] = {{sig[0][l], sig[3][l], sig[5][l]}, {sig[3][l], sig[1][l], sig[4][l]}, {sig[5][l], sig[4][l], sig[2][l]}};
      // node c + 1 gets column c of w σ adj(J)ᵀ
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) force[c][k][l] = weight * (S[k][0] * A[c][0] + S[k][1] * A[c][1] + S[k][2] * A[c][2]);
    }
  }

 private:
  static void adjugate(const Real (&J)[3][3], Real (&A)[3][3]) {
    A[0][0] = J[1][1] * J[2][2] - J[1][2] * J[2][1];
    A[0][1] = J[0][2] * J[2][1] - J[0][1] * J[2][2];
    A[0][2] = J[0][1] * J[1][2] - J[0][2] * J[1][1];
    A[1][0] = J[1][2] * J[2][0] - J[1][0] * J[2][2];
    A[1][1] = J[0][0] * J[2][2] - J[0][2] * J[2][0];
    A[1][2] = J[0][2] * J[1][0] - J[0][0] * J[1][2];
    A[2][0] = J[1][0] * J[2][1] - J[1][1] * J[2][0];
    A[2][1] = J[0][1] * J[2][0] - J[0][0] * J[2][1];
    A[2][2] = J[0][0] * J[1][1] - J[0][1] * J[1][0];
  }
};

}  // namespace detail

/// Eq. 1 over one block of Tet4 (3D solid), batched; the arguments and results of element_pass().
template <bool Energy, class M>
ElementPassResult tet4_pass(Index first, Index size, const Index* connectivity, const std::uint8_t* alive,
                            BlockState<Tet4, M>& bs, const M* materials, const NodeView& nodes, Real dt, int threads,
                            ElementForces element_forces) {
  using Lanes = detail::Tet4Lanes;
  constexpr int W = Lanes::width;
  constexpr Real weight = Tet4::weights[0];
  auto load = [&](Lanes& b, int n, Index e) {
    const Index* en = connectivity + std::size_t(e) * 4;
    for (int a = 0; a < 4; ++a) {
      const std::size_t o = std::size_t(en[a]) * 3;
      for (int k = 0; k < 3; ++k) {
        b.x[a][k][n] = nodes.position[o + k];
        b.du[a][k][n] = dt * nodes.velocity[o + k];
      }
    }
    const Real* s = bs.stress.data() + std::size_t(e) * 6;
    for (int c = 0; c < 6; ++c) b.sig[c][n] = s[c];
  };
  auto run = [&](Lanes& b, const Index (&batch)[W], int n, ElementPassResult& r) {
    for (int l = n; l < W; ++l) {  // idle lanes compute a copy of lane 0
      for (int a = 0; a < 4; ++a)
        for (int k = 0; k < 3; ++k) b.x[a][k][l] = b.x[a][k][0], b.du[a][k][l] = b.du[a][k][0];
      for (int c = 0; c < 6; ++c) b.sig[c][l] = b.sig[c][0];
    }
    b.kinematics();
    detail::LaneMaterialResult lane[W];
    for (int l = 0; l < n; ++l) lane[l] = detail::lane_material_update<Energy>(b, l, batch[l], first, bs, materials, r);
    b.forces(weight);
    for (int l = 0; l < n; ++l) {
      const Index e = batch[l];
      if (!(b.det_end[l] > 0) && r.inverted < 0) r.inverted = first + e;
      const Real dV = weight * b.det_end[l];
      if constexpr (!M::is_elastic)
        if (lane[l].plastic != 0) r.plastic_work += lane[l].plastic * dV;  // (most are elastic: skip the exact add)
      if constexpr (Energy) r.strain_energy += lane[l].energy * dV, r.shadow += lane[l].shadow * dV;
      Real f[4][3];
      for (int k = 0; k < 3; ++k) {
        f[0][k] = -(b.force[0][k][l] + b.force[1][k][l] + b.force[2][k][l]);
        for (int c = 0; c < 3; ++c) f[c + 1][k] = b.force[c][k][l];
      }
      detail::deliver_forces<4>(f, e, connectivity, nodes, element_forces);
    }
  };
  return detail::batched_pass<4, Lanes>(first, size, connectivity, alive, nodes, threads, load, run);
}

}  // namespace femdem::fem
