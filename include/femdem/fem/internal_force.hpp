#pragma once
/// \file fem/internal_force.hpp
/// The element kernel: the seed's Eq. 1 on every Gauss point of every element of one shape.
///
///   Δε = B Δu,  σ ← Q σ Qᵀ (objective),  σ ← σ + Δσ(Δε) (the material),  f = Σ Bᵀ σ w J
///
/// B for the strain increment is taken on the mid-step configuration x^{n+½} (see rotation.hpp:
/// rigid rotation gives exactly zero strain); B for the force on the end configuration x^{n+1},
/// where the new Cauchy stress acts. Both are rebuilt every step, as the seed requires.
///
/// Forces leave the kernel in one of two ways with the same bits: with one thread they are
/// added to the nodes element by element (ascending element id); with several, each element
/// writes its own forces and gather_forces() adds them per node in ascending element id.
#include "femdem/core/node_view.hpp"
#include "femdem/fem/block_state.hpp"
#include "femdem/fem/hex8_reduced.hpp"
#include "femdem/fem/tet4_batch.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/fem/rotation.hpp"
#include "femdem/mesh/shapes.hpp"
#include "femdem/material/concepts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace femdem::fem {

/// How the kernel treats the third direction: a 3D solid, or a 2D model in plane strain
/// (ε_zz = 0) or plane stress (σ_zz = 0, ε_zz found so that it holds).
enum class PlaneMode { solid, plane_strain, plane_stress };

namespace detail {

/// λ / (λ + 2G) and 1 / (λ + 2G) of a material, for the plane-stress ε_zz (cached per element run
/// of one material, so that no division happens per Gauss point).
struct PlaneStressFactors {
  Real ratio = 0, inverse_p_wave = 0;
  template <class M>
  static PlaneStressFactors of(const M& mat) {
    const ElasticModuli em = mat.elastic_moduli();
    return {em.lame() / em.p_wave(), 1 / em.p_wave()};
  }
};

template <int Dim, PlaneMode P, class M>
inline Real update_point(const M& mat, Voigt<Dim>& stress, Voigt<Dim>& de, typename M::State& st,
                         const PlaneStressFactors& ps) {
  if constexpr (P != PlaneMode::plane_stress) {
    (void)ps;
    return static_cast<Real>(mat.update(stress, de, st));
  } else {
    // σ_zz = 0: the elastic estimate of ε_zz is exact for elastic materials; plastic ones are
    // corrected with the elastic tangent (λ + 2G) until σ_zz vanishes.
    de[2] = -ps.ratio * (de[0] + de[1]);
    if constexpr (M::is_elastic) {
      const Real w = static_cast<Real>(mat.update(stress, de, st));
      stress[2] = 0;
      return w;
    } else {
      const Voigt<Dim> s0 = stress;
      const typename M::State st0 = st;
      Real w = 0;
      for (int it = 0; it < 20; ++it) {
        stress = s0;
        st = st0;
        w = static_cast<Real>(mat.update(stress, de, st));
        const Real scale = std::max({std::abs(stress[0]), std::abs(stress[1]), std::abs(stress[3])});
        if (std::abs(stress[2]) <= 1e-12 * scale) break;
        de[2] -= stress[2] * ps.inverse_p_wave;
      }
      stress[2] = 0;
      return w;
    }
  }
}

}  // namespace detail

/// adj(J) = det(J) J⁻¹ of a 2 × 2 or 3 × 3 matrix (no division).
template <int Dim>
inline Mat<Dim> adjugate(const Mat<Dim>& J) {
  Mat<Dim> A;
  if constexpr (Dim == 2) {
    A << J(1, 1), -J(0, 1), -J(1, 0), J(0, 0);
  } else {
    A(0, 0) = J(1, 1) * J(2, 2) - J(1, 2) * J(2, 1);
    A(0, 1) = J(0, 2) * J(2, 1) - J(0, 1) * J(2, 2);
    A(0, 2) = J(0, 1) * J(1, 2) - J(0, 2) * J(1, 1);
    A(1, 0) = J(1, 2) * J(2, 0) - J(1, 0) * J(2, 2);
    A(1, 1) = J(0, 0) * J(2, 2) - J(0, 2) * J(2, 0);
    A(1, 2) = J(0, 2) * J(1, 0) - J(0, 0) * J(1, 2);
    A(2, 0) = J(1, 0) * J(2, 1) - J(1, 1) * J(2, 0);
    A(2, 1) = J(0, 1) * J(2, 0) - J(0, 0) * J(2, 1);
    A(2, 2) = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
  }
  return A;
}

/// J = X ∂Nᵀ/∂ξ of node values X (Dim × n_nodes) at Gauss point g. For simplices the gradients
/// are the constants (−1, …), (1, 0, …), … and J is the edge vectors from node 0: written out,
/// because a general product would multiply by the zeros (IEEE forbids folding 0·x).
template <ElementShape S, int Dim>
inline Mat<Dim> reference_jacobian(const Eigen::Matrix<Real, Dim, S::n_nodes>& X, int g) {
  if constexpr (is_simplex<S>) {
    (void)g;
    Mat<Dim> J;
    for (int k = 0; k < Dim; ++k) J.col(k) = X.col(k + 1) - X.col(0);
    return J;
  } else {
    return X * ShapeTables<S>::gradient_matrix(g).transpose();
  }
}

/// F · ∂N/∂ξ (Dim × n_nodes) at Gauss point g: column a is F ∂N_a/∂ξ.
template <ElementShape S, int Dim>
inline Eigen::Matrix<Real, Dim, S::n_nodes> times_reference_gradients(const Mat<Dim>& F, int g) {
  if constexpr (is_simplex<S>) {
    (void)g;
    Eigen::Matrix<Real, Dim, S::n_nodes> out;
    out.template rightCols<Dim>() = F;
    out.col(0) = -F.rowwise().sum();
    return out;
  } else {
    return F * ShapeTables<S>::gradient_matrix(g);
  }
}

/// f += σ ∇N dV of Gauss point g: w (weight × thickness) σ adj(J_e)ᵀ ∂N/∂ξ, J_e on x^{n+1}.
template <ElementShape S, int Dim>
inline void add_point_force(Eigen::Matrix<Real, Dim, S::n_nodes>& f, const Real* sig, const Mat<Dim>& Je, Real w, int g) {
  Mat<Dim> sm;
  if constexpr (Dim == 2) {
    sm << sig[0], sig[3], sig[3], sig[1];
  } else {
    sm << sig[0], sig[3], sig[5], sig[3], sig[1], sig[4], sig[5], sig[4], sig[2];
  }
  f.noalias() += times_reference_gradients<S, Dim>(w * sm * adjugate<Dim>(Je).transpose(), g);
}

/// What element_step() found besides the forces.
enum StepFlags : unsigned { step_ok = 0, step_inverted = 1, step_reached_limit = 2 };

/// Eq. 1 for one element. xe: x^{n+1} of its nodes; du: Δu = Δt v^{n+½}. Writes the element's
/// internal nodal forces f (Dim × n_nodes); returns StepFlags: `step_inverted` when a Jacobian is not
/// positive, `step_reached_limit` when a point reached its material limit in this step (and none
/// had before). plane_stress_factors: the material's, cached by the caller (computed here when null).
///
/// With ∂N/∂ξ the reference gradients and J = x ∂Nᵀ/∂ξ: L = (Δu ∂Nᵀ/∂ξ) J_m⁻¹ on x^{n+½}, and
/// ∇N dV = w adj(J_e)ᵀ ∂N/∂ξ on x^{n+1}, so the force needs no division at all.
template <ElementShape S, int Dim, PlaneMode P, bool Energy, class M, class Sum>
inline unsigned element_step(const Eigen::Matrix<Real, Dim, S::n_nodes>& xe,
                         const Eigen::Matrix<Real, Dim, S::n_nodes>& du, Real thickness,
                         const M& mat, Real* stress, typename M::State* state,
                         Eigen::Matrix<Real, Dim, S::n_nodes>& f, Sum& strain_energy,
                         Sum& shadow, Sum& plastic_work,
                         const detail::PlaneStressFactors* plane_stress_factors = nullptr) {
  using Grad = Eigen::Matrix<Real, Dim, S::n_nodes>;
  detail::PlaneStressFactors plane_stress;
  if constexpr (P == PlaneMode::plane_stress)
    plane_stress = plane_stress_factors ? *plane_stress_factors : detail::PlaneStressFactors::of(mat);
  const Grad xm = xe - 0.5 * du;  // mid-step configuration
  f.setZero();
  bool ok = true;
  [[maybe_unused]] bool limit_before = false, limit_after = false;
  for (int g = 0; g < S::n_points; ++g) {
    // strain increment and spin on x^{n+½}
    const Mat<Dim> Jm = reference_jacobian<S, Dim>(xm, g);
    const Mat<Dim> L = reference_jacobian<S, Dim>(du, g) * (adjugate<Dim>(Jm) * (1 / Jm.determinant()));
    Voigt<Dim> de = symmetric_part<Dim>(L);
    Eigen::Map<Voigt<Dim>> s(stress + std::size_t(g) * voigt_size<Dim>);
    Voigt<Dim> sig = s;
    rotate_objectively<Dim>(sig, L);
    [[maybe_unused]] const Voigt<Dim> sig_rotated = sig;
    typename M::State dummy{};
    typename M::State& st = state ? state[g] : dummy;
    if constexpr (!M::is_elastic) limit_before = limit_before || mat.reached_limit(st);
    const Real w_plastic = detail::update_point<Dim, P>(mat, sig, de, st, plane_stress);
    if constexpr (!M::is_elastic) limit_after = limit_after || mat.reached_limit(st);
    s = sig;
    // nodal forces on x^{n+1}: f = Σ σ ∇N dV
    const Mat<Dim> Je = reference_jacobian<S, Dim>(xe, g);
    const Real det = Je.determinant();
    ok = ok && det > 0;
    const Real w = S::weights[std::size_t(g)] * thickness;
    add_point_force<S, Dim>(f, sig.data(), Je, w, g);
    if constexpr (!M::is_elastic || Energy) {
      const Real dV = w * det;
      if constexpr (!M::is_elastic)
        if (w_plastic != 0) plastic_work += w_plastic * dV;  // (most points are elastic: skip the exact add)
      if constexpr (Energy) {
        strain_energy += static_cast<Real>(mat.strain_energy_density(sig, st)) * dV;
        shadow += static_cast<Real>(mat.strain_energy_density(Voigt<Dim>(sig - sig_rotated), st)) * dV;
      }
    }
  }
  unsigned flags = ok ? step_ok : step_inverted;
  if constexpr (!M::is_elastic)
    if (limit_after && !limit_before) flags |= step_reached_limit;
  return flags;
}

/// f = Σ σ ∇N dV of one element from its stored Gauss-point stresses (no update).
template <ElementShape S, int Dim>
inline Eigen::Matrix<Real, Dim, S::n_nodes> element_force(const Eigen::Matrix<Real, Dim, S::n_nodes>& xe,
                                                          const Real* stress, Real thickness) {
  Eigen::Matrix<Real, Dim, S::n_nodes> f = Eigen::Matrix<Real, Dim, S::n_nodes>::Zero();
  for (int g = 0; g < S::n_points; ++g)
    add_point_force<S, Dim>(f, stress + std::size_t(g) * voigt_size<Dim>, reference_jacobian<S, Dim>(xe, g),
                            S::weights[std::size_t(g)] * thickness, g);
  return f;
}

// the nodes: NodeView (core/node_view.hpp): the kernels read position (x^{n+1}) and velocity
// (v^{n+½}) and add the internal forces into force

/// Runs Eq. 1 over one block, one element at a time (element_step), its forces delivered to
/// element_forces (fem/element_forces.hpp: a null buffer adds them to the nodes at once, one
/// thread only; a buffer takes n_nodes × Dim per element for gather_forces()).
template <ElementShape S, int Dim, PlaneMode P, bool Energy, class M>
ElementPassResult element_pass_per_element(Index first, Index size, const Index* connectivity,
                               const std::uint8_t* alive, BlockState<S, M>& bs, const M* materials,
                               const NodeView& nodes, Real dt, Real thickness, int threads,
                               ElementForces element_forces) {
  static_assert(S::dim == Dim, "femdem: element shape and model dimension differ");
  static_assert(!std::is_same_v<S, Hex8R>, "femdem: Hex8R needs its hourglass stiffness and exact volume: run it "
                                           "through element_pass (hex8_reduced.hpp), not element_pass_per_element");
  using Grad = Eigen::Matrix<Real, Dim, S::n_nodes>;
  constexpr int nv = voigt_size<Dim>;
  Real* const buffer = element_forces.buffer;
  const bool add_to_nodes = element_forces.add_to_nodes;
  const std::uint8_t* const buffered = element_forces.buffered;
  const auto parts = parallel::map_coarse_chunks<ElementPassResult>(size, threads, [&](Index lo, Index hi) {
    ElementPassResult r;
    Grad xe, du, f;
    std::uint16_t last_material = 0xffff;
    detail::PlaneStressFactors ps;
    for (Index e = lo; e < hi; ++e) {
      if (!alive[first + e]) continue;
      const std::uint16_t mi = bs.material[std::size_t(e)];
      if constexpr (P == PlaneMode::plane_stress)
        if (mi != last_material) ps = detail::PlaneStressFactors::of(materials[mi]), last_material = mi;
      const Index* en = connectivity + std::size_t(e) * S::n_nodes;
      for (int a = 0; a < S::n_nodes; ++a) {
        const std::size_t o = std::size_t(en[a]) * Dim;
        for (int k = 0; k < Dim; ++k) {
          xe(k, a) = nodes.position[o + k];
          du(k, a) = dt * nodes.velocity[o + k];
        }
      }
      const std::size_t p0 = std::size_t(e) * S::n_points;
      typename M::State* st = BlockState<S, M>::stores_state ? bs.state.data() + p0 : nullptr;
      const unsigned flags = element_step<S, Dim, P, Energy>(xe, du, thickness, materials[mi], bs.stress.data() + p0 * nv, st,
                                                             f, r.strain_energy, r.shadow, r.plastic_work, &ps);
      if ((flags & step_inverted) && r.inverted < 0) r.inverted = first + e;
      if constexpr (!M::is_elastic)
        if (flags & step_reached_limit) r.reached_limit.push_back(first + e);
      // (ElementForces::deliver written out: through its lambda GCC 12 stopped inlining this
      // kernel's 2D rotation, 5 % slower on the seed's UCS)
      if (buffer && (!buffered || buffered[e])) {
        Real* out = buffer + std::size_t(e) * S::n_nodes * Dim;
        for (int a = 0; a < S::n_nodes; ++a)
          for (int k = 0; k < Dim; ++k) out[a * Dim + k] = f(k, a);
      }
      if (add_to_nodes)
        for (int a = 0; a < S::n_nodes; ++a)
          for (int k = 0; k < Dim; ++k) nodes.force[std::size_t(en[a]) * Dim + k] += f(k, a);
    }
    return r;
  });
  return ElementPassResult::join(parts);
}

/// Runs Eq. 1 over one block: Tet4 and Hex8R batched (tet4_batch.hpp, hex8_reduced.hpp), the
/// other shapes per element.
/// Arguments as element_pass_per_element().
template <ElementShape S, int Dim, PlaneMode P, bool Energy, class M>
ElementPassResult element_pass(Index first, Index size, const Index* connectivity, const std::uint8_t* alive,
                               BlockState<S, M>& bs, const M* materials, const NodeView& nodes, Real dt,
                               Real thickness, int threads, ElementForces element_forces) {
  if constexpr (std::is_same_v<S, Tet4>)
    return tet4_pass<Energy>(first, size, connectivity, alive, bs, materials, nodes, dt, threads, element_forces);
  else if constexpr (std::is_same_v<S, Hex8R>)
    return hex8r_pass<Energy>(first, size, connectivity, alive, bs, materials, nodes, dt, threads, element_forces);
  else
    return element_pass_per_element<S, Dim, P, Energy>(first, size, connectivity, alive, bs, materials, nodes, dt,
                                                       thickness, threads, element_forces);
}

/// Node → element-force adjacency: for node i, offsets[i]..offsets[i+1] index `slots`, each the
/// position (in the concatenated element-force buffer) of one element's force on that node, in
/// ascending element id — the order in which the one-thread path adds them.
struct ForceGather {
  std::vector<Index> offsets;
  std::vector<std::int64_t> slots;
  template <class Archive>
  void serialize(Archive& ar) {
    ar(offsets, slots);
  }
};

/// f_int[i] = Σ (in slot order) of the element forces on node i.
template <int Dim>
inline void gather_node(const ForceGather& g, const Real* element_forces, Real* internal_force, Index i) {
  Real acc[Dim] = {};
  for (Index s = g.offsets[std::size_t(i)]; s < g.offsets[std::size_t(i) + 1]; ++s) {
    const Real* f = element_forces + g.slots[std::size_t(s)];
    for (int k = 0; k < Dim; ++k) acc[k] += f[k];
  }
  for (int k = 0; k < Dim; ++k) internal_force[std::size_t(i) * Dim + k] = acc[k];
}

/// gather_node() for every node.
template <int Dim>
void gather_forces(const ForceGather& g, const Real* element_forces, Real* internal_force,
                   Index n_nodes, int threads) {
  parallel::for_chunks(n_nodes, threads, [&](Index lo, Index hi) {
    for (Index i = lo; i < hi; ++i) gather_node<Dim>(g, element_forces, internal_force, i);
  });
}

}  // namespace femdem::fem
