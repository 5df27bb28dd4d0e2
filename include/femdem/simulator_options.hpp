#pragma once
/// \file simulator_options.hpp
/// What a Simulator is built with (plane, thickness, gravity, threads) and the numerical checks
/// that stop a run before it produces garbage.
#include "femdem/core/types.hpp"

namespace femdem {

namespace parallel {
class Communicator;
}

template <int Dim>
struct SimulatorOptions {
  Plane plane = Plane::strain;  ///< 2D only
  Real thickness = 1;           ///< 2D only; 3D uses 1
  Vec<Dim> gravity = Vec<Dim>::Zero();
  int threads = 1;
  Real hourglass = default_hourglass_coefficient;  ///< ε of the one-point hexahedra (Hex8R)
  /// The MPI ranks the run is spread over (core/communicator.hpp: parallel::world() under
  /// mpirun); null or one rank: this process alone. Every rank builds the same Simulator; the
  /// first rank calls the observers (fem/element_ranks.hpp says what is split).
  const parallel::Communicator* ranks = nullptr;
  /// On ranks, a balance by measured load (as LAMMPS's `fix balance`): every balance_interval
  /// steps the ranks compare the seconds their element kernels took since the last balance;
  /// when the slowest took more than (1 + balance_tolerance) × the mean, the elements are parted
  /// again, each rank's share of the cost in proportion to its measured speed (a core slowed by
  /// its neighbours, a region of costlier elements). Results are the same bits for any parts.
  /// 0: the parts stay those of the start.
  Index balance_interval = 1000;
  Real balance_tolerance = 0.05;
};

/// The checks that stop a run (NumericalError, exit status 2) before it produces garbage.
struct NumericalChecks {
  Real energy_tolerance = 0.1;      ///< largest balance error accepted
  Index energy_interval = 100;      ///< steps between ledger evaluations (and at observations)
  Index time_step_interval = 1000;  ///< steps between stable-step evaluations (and on topology change)
  bool enforce_stable_step = true;  ///< a fixed Δt above the stable bound stops the run
};

/// Face contact's default, the same in the API (Simulator::set_face_contact) and in scenes
/// ([contact] face_contact): on where the body can touch itself — a mesh with elements that a
/// crack cut, or a conversion rule that removes elements (the sides of their voids meet).
[[nodiscard]] constexpr bool face_contact_by_default(bool has_elements, bool has_cracks, bool conversion_removes_elements) {
  return has_elements && (has_cracks || conversion_removes_elements);
}

}  // namespace femdem
