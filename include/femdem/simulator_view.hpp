#pragma once
/// \file simulator_view.hpp
/// What observers (output writers, probes, user callbacks) see of a running simulation,
/// independent of its policies. Virtual calls, made once per observation, never in the loops.
#include "femdem/core/communicator.hpp"
#include "femdem/core/sym_tensor.hpp"
#include "femdem/dem/particle_set.hpp"
#include "femdem/mesh/mesh.hpp"
#include "femdem/time/energy_ledger.hpp"

#include <span>
#include <string_view>

namespace femdem {

template <int Dim>
class SimulatorView {
 public:
  virtual ~SimulatorView() = default;

  [[nodiscard]] virtual const Mesh<Dim>& mesh() const = 0;
  [[nodiscard]] virtual Real time() const = 0;
  [[nodiscard]] virtual Index step_count() const = 0;
  [[nodiscard]] virtual Real time_step() const = 0;
  [[nodiscard]] virtual Real thickness() const = 0;

  /// Node fields, n_nodes × Dim, node-major.
  [[nodiscard]] virtual std::span<const Real> positions() const = 0;
  [[nodiscard]] virtual std::span<const Real> displacements() const = 0;
  [[nodiscard]] virtual std::span<const Real> velocities() const = 0;
  [[nodiscard]] virtual Vec<Dim> reaction(NodeId n) const = 0;

  /// Stress of an element, averaged over its Gauss points (Voigt, tensor components).
  [[nodiscard]] virtual Voigt<Dim> element_stress(ElementId e) const = 0;
  /// Names of the material-state fields and their value for an element (Gauss-point mean).
  [[nodiscard]] virtual std::span<const std::string_view> state_field_names() const = 0;
  [[nodiscard]] virtual Real element_state_field(ElementId e, int field) const = 0;
  /// Whether a Gauss point of the element reached its material limit (the conversion trigger).
  [[nodiscard]] virtual bool element_reached_limit(ElementId e) const = 0;

  [[nodiscard]] virtual EnergyLedger energy() const = 0;
  /// max |unbalanced force| over free dofs / mean |internal force| over nodes (FLAC's ratio).
  [[nodiscard]] virtual Real unbalanced_force_ratio() const = 0;

  [[nodiscard]] virtual Index n_elements_alive() const = 0;
  [[nodiscard]] virtual Index n_converted() const = 0;
  [[nodiscard]] virtual Index n_particles() const = 0;
  [[nodiscard]] virtual Index n_contacts() const = 0;
  /// The particles of a model with a contact slot; nullptr for a pure FEM model.
  [[nodiscard]] virtual const ParticleSet<Dim>* particle_set() const { return nullptr; }
  /// In a run spread over ranks (MPI): this process's rank, the number of ranks, and whether
  /// this rank computes element e — an observer called on every rank (ObservedOn::every_rank)
  /// writes those elements; observers on the first rank see every element's state. One process:
  /// rank 0 of 1, owning every element.
  [[nodiscard]] virtual int rank() const { return 0; }
  [[nodiscard]] virtual int n_ranks() const { return 1; }
  [[nodiscard]] virtual bool owns_element(ElementId) const { return true; }
  /// The ranks' collectives, for an every-rank observer that sums its rank's own elements and
  /// then the ranks' sums (a mean-stress probe); every rank calls such an observer alike.
  [[nodiscard]] virtual const parallel::Communicator& communicator() const { return parallel::single_rank(); }
  /// Whether the last step failed a numerical check: the fields may hold NaN then, and
  /// observers that write the final state skip it (energy() is the last checked ledger).
  [[nodiscard]] virtual bool failed() const { return false; }
};

}  // namespace femdem
