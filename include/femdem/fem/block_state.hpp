#pragma once
/// \file fem/block_state.hpp
/// The per-point state of one shape block and what an element pass returns.
#include "femdem/core/exact_sum.hpp"
#include "femdem/core/types.hpp"
#include "femdem/mesh/shapes.hpp"

#include <cstdint>
#include <type_traits>
#include <vector>

namespace femdem::fem {

/// The per-point data of one shape block, owned by the Simulator (struct-of-arrays).
template <ElementShape S, class M>
struct BlockState {
  static constexpr bool stores_state = !std::is_empty_v<typename M::State>;
  /// Whether the shape has hourglass modes held by a stiffness (Hex8R, hex8_reduced.hpp).
  static constexpr bool has_hourglass = std::is_same_v<S, Hex8R>;
  std::vector<Real> stress;                   ///< size × n_points × voigt_size
  std::vector<typename M::State> state;       ///< size × n_points; empty when State is empty
  std::vector<std::uint16_t> material;        ///< material index of each element
  std::vector<Real> hourglass;                ///< Hex8R: size × 12 hourglass resultants Q (else empty)
  std::vector<Real> hourglass_stiffness;      ///< Hex8R: κ of each element (else empty)
  template <class Archive>
  void serialize(Archive& ar) {
    const std::size_t n_stress = stress.size(), n_state = state.size(), n_elements = material.size();
    const std::size_t n_hourglass = hourglass.size(), n_stiffness = hourglass_stiffness.size();
    ar(stress, state, material);
    if constexpr (has_hourglass) ar(hourglass, hourglass_stiffness);
    if constexpr (Archive::loading) {
      ar.expect_size("stress components of a block", stress.size(), n_stress);
      ar.expect_size("material states of a block", state.size(), n_state);
      ar.expect_size("elements of a block", material.size(), n_elements);
      ar.expect_size("hourglass resultants of a block", hourglass.size(), n_hourglass);
      ar.expect_size("hourglass stiffnesses of a block", hourglass_stiffness.size(), n_stiffness);
    }
  }
};

/// What an element pass returns. Its energies are exact sums (core/exact_sum.hpp), so that
/// they do not depend on how the elements were split into chunks, threads or ranks' parts; on
/// ranks they are the sums over this rank's elements (the Simulator adds the ranks' when its
/// ledger is due).
struct ElementPassResult {
  std::vector<Index> reached_limit;  ///< elements whose points reached their limit in this pass (ascending id)
  ExactSum strain_energy;  ///< Σ w(σ^{n+1}) dV (only when requested)
  ExactSum shadow;         ///< Σ w(Δσ) dV = ½ Δuᵀ K Δu (only when requested; see energy_ledger.hpp)
  ExactSum plastic_work;   ///< Σ plastic work of the step
  Index inverted = -1;     ///< smallest global id of an element with det J ≤ 0, or -1
  ExactSum hourglass_energy;  ///< Σ |Q|² / 2κ of the Hex8R elements (only when requested)
  ExactSum hourglass_shadow;  ///< its part of ½ Δuᵀ K Δu (only when requested)

  /// The results of consecutive parts of a pass (chunks, blocks) joined in their order.
  template <class Parts>
  static ElementPassResult join(const Parts& parts) {
    ElementPassResult total;
    for (const ElementPassResult& p : parts) total.add(p);
    return total;
  }
  /// Appends the result of the next part.
  void add(const ElementPassResult& p) {
    reached_limit.insert(reached_limit.end(), p.reached_limit.begin(), p.reached_limit.end());
    strain_energy += p.strain_energy;
    shadow += p.shadow;
    plastic_work += p.plastic_work;
    hourglass_energy += p.hourglass_energy;
    hourglass_shadow += p.hourglass_shadow;
    if (inverted < 0) inverted = p.inverted;
  }
};

}  // namespace femdem::fem
