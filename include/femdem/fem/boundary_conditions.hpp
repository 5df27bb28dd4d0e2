#pragma once
/// \file fem/boundary_conditions.hpp
/// Kinematic constraints (fixed or prescribed-velocity dofs) and surface loads (traction,
/// pressure) on named groups, with the reaction forces and the work they do.
///
/// A constrained dof gets 1/m = 0, and before each node update its velocity is set to the
/// prescribed v(t^{n+½}); its reaction is the force that makes that so,
/// R = m (v_p − v^{n-½}) / Δt_n − (f_ext − f_int): the force the support exerts on the body.
#include "femdem/core/types.hpp"
#include "femdem/mesh/mesh.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace femdem {

template <int Dim>
class BoundaryConditions {
 public:
  /// v(t, X): velocity of a dof at time t (the half step t^{n+½}) for reference position X.
  using VelocityFunction = std::function<Real(Real t, const Vec<Dim>& X)>;
  /// t(t, x): traction (force per current area) at time t and current position x.
  using TractionFunction = std::function<Vec<Dim>(Real t, const Vec<Dim>& x)>;

  void fix(const std::string& group, Axis axis);
  /// Velocity v on one axis, reached by a linear ramp from 0 over ramp_time (0: at once).
  void prescribe_velocity(const std::string& group, Axis axis, Real velocity, Real ramp_time = 0);
  void prescribe_velocity(const std::string& group, Axis axis, VelocityFunction v);
  /// Uniform traction (force per area, in the global axes), ramped over ramp_time.
  void apply_traction(const std::string& group, const Vec<Dim>& traction, Real ramp_time = 0);
  void apply_traction(const std::string& group, TractionFunction traction);
  /// Normal pressure p (positive compresses the surface): force −p n per area, n outward.
  void apply_pressure(const std::string& group, Real pressure, Real ramp_time = 0);

  /// Binds the conditions to a mesh: checks the groups and that no dof gets two different
  /// prescriptions, orients every loaded facet outward with the element it bounds.
  void resolve(const Mesh<Dim>& mesh);

  [[nodiscard]] bool has_loads() const { return !loaded_.empty(); }
  [[nodiscard]] bool has_constraints() const { return !constrained_.empty(); }

  /// Adds the surface loads at time t on configuration x (n × Dim) to f (n × Dim).
  void add_surface_loads(Real t, const Real* x, Real thickness, Real* f) const;

  /// Sets 1/m = 0 on every constrained dof.
  void constrain_inverse_mass(Real* inverse_mass) const;

  struct ConstraintWork {
    Real reaction_work = 0;        ///< Δt_n Σ R · v^n
    Real external_correction = 0;  ///< Δt_n Σ f_ext (v^n − v_p): the node loop saw v_p for v^n
  };
  /// Sets the prescribed velocities of step n (at t_half) and computes the reactions; the work
  /// sums over the nodes with counted[node] != 0 (all when null: on ranks, those the rank books),
  /// and, with work_external (per node), each such node's two works are added to it too (what
  /// the energy ledger sums: NodeSet::work_external).
  ConstraintWork apply_constraints(Real t_half, Real dt_velocity, const Real* mass,
                                   const Real* reference, const Real* f_ext, const Real* f_int,
                                   Real* velocity, const std::uint8_t* counted = nullptr,
                                   Real* work_external = nullptr);

  /// Reaction force on a node (zero on free dofs) from the last step.
  [[nodiscard]] Vec<Dim> reaction(NodeId n) const;
  /// The reactions into / from a node-major array (n_nodes × Dim; free nodes untouched): how
  /// ranks bring them from the nodes' owners.
  void reactions_to(Real* per_node) const;
  void reactions_from(const Real* per_node);
  /// The nodes of the loaded facets, ascending, each once (the loads read their positions).
  [[nodiscard]] std::vector<Index> loaded_nodes() const;
  [[nodiscard]] bool constrained(NodeId n, int axis) const;
  /// What a run changes (the last step's reactions), for checkpoints; the conditions
  /// themselves are the set-up's. Call after resolve().
  template <class Archive>
  void serialize_state(Archive& ar) {
    const std::size_t n = constrained_.size();
    std::vector<Vec<Dim>> reactions;
    for (const auto& c : constrained_) reactions.push_back(c.reaction);
    ar(reactions);
    if constexpr (Archive::loading) {
      ar.expect_size("constrained nodes", reactions.size(), n);
      for (std::size_t i = 0; i < n; ++i) constrained_[i].reaction = reactions[i];
    }
  }
  /// Velocity a constrained dof has at time t (for initial conditions).
  [[nodiscard]] Real prescribed_velocity(NodeId n, int axis, Real t, const Vec<Dim>& X) const;

 private:
  enum class Kind : std::uint8_t { fixed, velocity, function, traction, traction_function, pressure };
  struct Spec {
    Kind kind;
    std::string group;
    int axis = 0;
    Real value = 0;
    Vec<Dim> vector = Vec<Dim>::Zero();
    Real ramp = 0;
    int function = -1;
  };
  struct ConstrainedNode {
    Index node;
    std::array<int, Dim> spec;  ///< the Spec prescribing each dof, or -1 when free
    Vec<Dim> reaction = Vec<Dim>::Zero();
  };
  struct LoadedFacet {
    Facet nodes;  ///< outward order
    int spec;
  };
  [[nodiscard]] Real ramp_factor(const Spec& s, Real t) const {
    return s.ramp > 0 ? std::min(Real(1), t / s.ramp) : Real(1);
  }
  [[nodiscard]] Real dof_velocity(const Spec& s, Real t, const Vec<Dim>& X) const;

  std::vector<Spec> specs_;
  std::vector<VelocityFunction> velocity_functions_;
  std::vector<TractionFunction> traction_functions_;
  std::vector<ConstrainedNode> constrained_;
  std::vector<Index> slot_;  ///< node -> index in constrained_, -1 free
  std::vector<LoadedFacet> loaded_;
};

extern template class BoundaryConditions<2>;
extern template class BoundaryConditions<3>;

}  // namespace femdem
