#pragma once
/// \file time/energy_ledger.hpp
/// The energy account of a run: work put in, energy stored, energy dissipated.
///
/// Works are integrated every step as Δt_n F^n · v^n with v^n = ½(v^{n-½} + v^{n+½}); with the
/// kinetic energy taken at the half step, Σ works = ΔKE holds exactly for central differences.
/// The strain energy is measured independently from the stresses (the material's energy
/// density), at the half step: ½(U^n + U^{n+1}) − ¼ Δuᵀ K Δu, the quantity that central
/// differences conserve (Hughes 1987, §9.1). The balance error therefore measures the
/// consistency of stresses and forces — it is ~1e-8 for a sound elastic run and grows to O(1)
/// when the integration goes unstable.
///
/// How the Simulator sums it: each node's works add up step after step on the node
/// (NodeSet::work_external …), the elements' plastic work and the sampled energies in exact
/// accumulators (core/exact_sum.hpp); when the ledger is due these are summed over the nodes and
/// elements exactly and rounded once. So its bits are the same on one process, on any number of
/// threads and on any ranks' parts. energy() is the ledger as of the last step that evaluated it.
#include "femdem/core/types.hpp"

#include <algorithm>
#include <cmath>

namespace femdem {

struct EnergyLedger {
  Real initial = 0;        ///< kinetic + strain energy at t = 0 (initial velocity and stress)
  Real external_work = 0;  ///< work of loads, gravity and supports (reactions)
  Real kinetic = 0;        ///< ½ Σ m |v^{n+½}|²
  Real strain = 0;         ///< stored elastic energy
  Real hourglass = 0;      ///< stored in the hourglass stiffness of one-point hexahedra (Hex8R)
  Real plastic = 0;        ///< dissipated by plastic flow
  Real damping = 0;        ///< dissipated by local or viscous damping
  Real contact = 0;        ///< stored in contact springs
  Real friction = 0;       ///< dissipated by contact slip and dashpots
  Real conversion = 0;     ///< removed with converted elements
  Real internal_work = 0;  ///< Σ Δt f_int · v (diagnostic: equals strain + plastic when consistent)

  [[nodiscard]] Real work_in() const { return initial + external_work; }
  [[nodiscard]] Real stored_and_dissipated() const {
    return kinetic + strain + hourglass + plastic + damping + contact + friction + conversion;
  }
  /// |work in − (stored + dissipated)| / max(work in, stored + dissipated); 0 when both are 0.
  [[nodiscard]] Real balance_error() const {
    const Real a = work_in(), b = stored_and_dissipated();
    const Real scale = std::max(std::abs(a), std::abs(b));
    return scale > 0 ? std::abs(a - b) / scale : 0;
  }
};

}  // namespace femdem
