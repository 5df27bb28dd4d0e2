#pragma once
/// \file simulator.hpp
/// The Simulator: composes a mesh, a Solid (material policy, element pass), the NodeSet, the
/// boundary conditions, damping, the StableStepBound, the particles and the contact detector,
/// a Converter, the energy ledger and the observers into an explicit FEM(/DEM) run. The user
/// owns the loop:
///
///     Simulator<2, LinearElastic> sim(std::move(mesh), {.plane = Plane::strain});
///     sim.set_material("rock", LinearElastic{2700, 30e9, 0.25});
///     sim.fix("bottom", Axis::y);
///     sim.prescribe_velocity("top", Axis::y, -0.05);
///     while (sim.time() < 4e-3) sim.step();
///
/// Slots for the contact law and the conversion rule are template parameters; with NoContact
/// and NoConversion (the defaults) no contact search and no conversion check are compiled in.
/// A scene with only elastic elements pays for the element kernel and the node update only.
/// The long members are defined in simulator_setup.hpp and simulator_step.hpp (included at the end).
#include "femdem/contact/contact_detector.hpp"
#include "femdem/contact/initial_overlap.hpp"
#include "femdem/conversion/converter.hpp"
#include "femdem/core/checkpoint.hpp"
#include "femdem/core/error.hpp"
#include "femdem/core/exact_sum.hpp"
#include "femdem/dem/particle_update.hpp"
#include "femdem/fem/boundary_conditions.hpp"
#include "femdem/fem/node_set.hpp"
#include "femdem/fem/solid.hpp"
#include "femdem/fem/yield_cost_fit.hpp"
#include "femdem/material/concepts.hpp"
#include "femdem/mesh/mesh.hpp"
#include "femdem/mesh/partition.hpp"
#include "femdem/observer.hpp"
#include "femdem/simulator_options.hpp"
#include "femdem/simulator_slots.hpp"
#include "femdem/simulator_view.hpp"
#include "femdem/time/central_difference.hpp"
#include "femdem/time/damping.hpp"
#include "femdem/time/energy_ledger.hpp"
#include "femdem/time/stable_step_bound.hpp"
#include "femdem/time/step_profile.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <variant>
#include <vector>

namespace femdem {

/// Dim: 2 or 3. M: the Material. ContactLaw, ConversionRule: the DEM and conversion slots.
/// DampingPolicy: a Damping model, or ShippedDamping (none, local or viscous, set at run time).
template <int Dim, class M, class ContactLaw = NoContact, class ConversionRule = NoConversion,
          class DampingPolicy = ShippedDamping>
class Simulator final : public SimulatorView<Dim> {
  static_assert(Dim == 2 || Dim == 3, "femdem::Simulator<Dim, ...>: Dim must be 2 or 3");
  // A policy that fails its check is reported once (the static_assert inside the check); the
  // class then compiles with a stand-in so that no cascade of errors follows the message.
  using MaterialModel = std::conditional_t<check_material<M, Dim>(), M, detail::StandInMaterial>;
  using Damp = std::conditional_t<check_damping<DampingPolicy>(), DampingPolicy, ShippedDamping>;
  static constexpr bool has_contact = has_contact_law<ContactLaw>;
  using Law = std::conditional_t<detail::check_contact_slot<ContactLaw, Dim>(), ContactLaw, detail::StandInContactLaw<Dim>>;
  static_assert(femdem::ConversionRule<ConversionRule>,
                "femdem::Simulator: the conversion rule must model femdem::ConversionRule "
                "(NoConversion, DeleteElement, InscribedParticle or ParticleCluster; see conversion/rules.hpp)");
  static_assert(!creates_particles_v<ConversionRule> || has_contact,
                "femdem::Simulator: a conversion rule that creates particles needs a contact law (the "
                "ContactLaw slot) for them to touch anything");
  static_assert(!creates_particles_v<ConversionRule> || [] {
    return []<class... S>(std::tuple<S...>*) { return (ParticleSeeding<ConversionRule, S, Dim> && ...); }(
        static_cast<typename Mesh<Dim>::Shapes*>(nullptr));
  }(), "femdem::Simulator: a conversion rule with creates_particles needs "
       "`template <ElementShape S, int Dim> static void seeds(xe, nodal_masses, std::vector<ParticleSeed<Dim>>&)`");
  static constexpr bool makes_particles = creates_particles_v<ConversionRule> && has_contact;

 public:
  using Options = SimulatorOptions<Dim>;
  using Material = MaterialModel;
  using DampingModel = Damp;
  using SolidType = Solid<Dim, MaterialModel>;

  /// A model of this mesh; 3D ignores options.thickness. Throws InputError for a thickness that
  /// is not positive or a gravity that is not finite.
  explicit Simulator(Mesh<Dim> mesh, Options options = {});
  /// A Simulator of particles only (M = NoMaterial: ParticleSimulator<Dim, Law>).
  explicit Simulator(Options options = {}) requires std::is_same_v<M, NoMaterial> : Simulator(MeshBuilder<Dim>().build(), options) {}

  // ------------------------------------------------------------- particles, contacts --------
  /// The particles (add them before the first step; later additions are picked up by the
  /// contact detector at its next pass).
  ParticleSet<Dim>& particles() requires has_contact_law<ContactLaw> { return dem_.particles; }
  const ParticleSet<Dim>& particles() const requires has_contact_law<ContactLaw> { return dem_.particles; }
  /// The contact law of every particle–particle and particle–block contact; skin: the Verlet
  /// margin of the broad phase in m (0: a quarter of the mean radius).
  void set_contact_law(const Law& law, Real skin = 0) requires has_contact_law<ContactLaw>;
  /// Steps per contact duration that the automatic step gives the fastest collision (see
  /// ContactDetector::steps_per_collision(); negative: the law's default, 0: stability only —
  /// a quasi-static run whose particles' restitution does not matter).
  void set_steps_per_collision(Real n) requires has_contact_law<ContactLaw>;
  /// Contact between the block's own faces — the two faces of a crack, the sides of the voids
  /// that conversion leaves — with the contact law (contact/face_contact.hpp). Default: on where
  /// the body can touch itself (face_contact_by_default), as in scenes; off otherwise.
  void set_face_contact(bool on) requires has_contact_law<ContactLaw>;
  /// Adds a rigid, fixed plane wall (any point of it, its normal towards the particles); its
  /// contacts use the contact law. Returns its index (contact_detector().wall_force(index)).
  Index add_wall(const Vec<Dim>& point, const Vec<Dim>& normal) requires has_contact_law<ContactLaw>;
  [[nodiscard]] const contact::ContactDetector<Dim, Law>& contact_detector() const requires has_contact_law<ContactLaw> {
    return *dem_.detector;
  }
  /// The face contacts (the detector's peer), or null when they are off.
  [[nodiscard]] const auto* face_contact() const requires has_contact_law<ContactLaw> { return dem_.faces ? &*dem_.faces : nullptr; }
  /// Whether the damping model acts on the particles too (default) or on the nodes only (a
  /// dynamic scene whose falling particles must not be slowed).
  void damp_particles(bool on) requires has_contact_law<ContactLaw> { damp_particles_ = on; }
  /// The contact forces on the block's nodes of the last step (n_nodes × Dim; part of the
  /// internal forces).
  [[nodiscard]] std::span<const Real> contact_node_forces() const requires has_contact_law<ContactLaw> { return dem_.node_force; }
  /// Which particles may touch the blocks: the skin of the alive elements (rebuilt as they die).
  [[nodiscard]] const contact::BlockBoundary<Dim>& block_boundary() const requires has_contact_law<ContactLaw> { return dem_.boundary; }
  const ParticleSet<Dim>* particle_set() const override {
    if constexpr (has_contact) return &dem_.particles;
    else return nullptr;
  }

  // ------------------------------------------------------------------------- set-up --------
  /// Gives the elements of a group this material (a later call on an element overrides).
  void set_material(std::string_view group, const MaterialModel& material) requires (!std::is_same_v<M, NoMaterial>) {
    require_not_started("set_material");
    solid_.set_material(mesh_, group, material);
  }

  /// Gravity does not act on the elements of this group (a support that carries the load but
  /// whose own weight the model leaves out, as the seed's groove). Their mass and inertia stay.
  void set_weightless(std::string_view group) {
    require_not_started("set_weightless");
    solid_.set_weightless(mesh_, group);
  }

  void fix(std::string_view group, Axis axis) { bcs_.fix(std::string(group), axis); }
  void fix(std::string_view group, std::initializer_list<Axis> axes) { for (Axis a : axes) fix(group, a); }
  void prescribe_velocity(std::string_view group, Axis axis, Real v, Real ramp_time = 0) {
    bcs_.prescribe_velocity(std::string(group), axis, v, ramp_time);
  }
  void prescribe_velocity(std::string_view group, Axis axis, typename BoundaryConditions<Dim>::VelocityFunction v) {
    bcs_.prescribe_velocity(std::string(group), axis, std::move(v));
  }
  void apply_traction(std::string_view group, const Vec<Dim>& t, Real ramp_time = 0) {
    bcs_.apply_traction(std::string(group), t, ramp_time);
  }
  void apply_traction(std::string_view group, typename BoundaryConditions<Dim>::TractionFunction t) {
    bcs_.apply_traction(std::string(group), std::move(t));
  }
  void apply_pressure(std::string_view group, Real p, Real ramp_time = 0) {
    bcs_.apply_pressure(std::string(group), p, ramp_time);
  }
  /// Initial stress of a group's elements (Voigt; compression negative).
  void set_initial_stress(std::string_view group, const Voigt<Dim>& stress);
  /// Initial velocity v(X) of every node.
  void set_initial_velocity(std::function<Vec<Dim>(const Vec<Dim>& X)> v) {
    require_not_started("set_initial_velocity");
    initial_velocity_ = std::move(v);
  }
  void set_damping(DampingModel d) {
    damping_ = d;
    if (prepared_) update_stable_step();
  }
  /// A fixed time step (checked against the stable bound, see NumericalChecks).
  void set_time_step(Real dt);
  /// Δt = safety × the stable bound, re-evaluated as the model changes.
  void use_automatic_time_step(Real safety = 0.5);
  void set_checks(const NumericalChecks& c) { checks_ = c; }
  [[nodiscard]] const NumericalChecks& checks() const { return checks_; }

  /// Spread over ranks, an observer is called on the first rank (`on` first_rank: the default)
  /// or on every rank (a collective writer of each rank's part).
  void add_observer(Observer<Dim> o, ObservedOn on = ObservedOn::first_rank) { observers_.add(std::move(o), on); }
  void add_observer(Schedule s, std::function<void(const SimulatorView<Dim>&)> f) {
    add_observer(Observer<Dim>{s, std::move(f), {}, {}, {}, true});
  }

  // ---------------------------------------------------------------------- stepping --------
  /// Validates the set-up and computes masses, initial forces and the time step. Called by the
  /// first step(); call it yourself to read stable_time_step() before stepping.
  void prepare();
  /// One step of central differences: loads, constraints, node update, particle update, element
  /// pass, contact forces, checks, conversion, step bound, observers. Throws NumericalError when
  /// a check fails (the state stays as it was found).
  void step();
  /// Steps until time() reaches t_end; the last step evaluates the energy ledger.
  void run_until(Real t_end);
  /// Converts these elements now, as if they had reached their material limit (an excavation, a
  /// test); the rule decides what replaces them. Elements already removed are skipped.
  void convert_elements(const std::vector<ElementId>& elements) requires ConversionRule::removes_elements;
  /// Hands a converted element's stress over gradually: its last nodal forces keep acting on
  /// its nodes and fall linearly to zero over `seconds`, so that the neighbours unload
  /// quasi-statically instead of being hit by the stress wave of an instantaneous release. The
  /// work these forces do on the nodes is booked in the ledger's conversion term. 0 (the
  /// default, the seed's model): the element's forces vanish with it.
  void set_release_time(Real seconds) requires ConversionRule::removes_elements;
  [[nodiscard]] Real release_time() const { return converter_.release_time; }
  /// Converted elements whose forces are still being released.
  [[nodiscard]] Index n_releasing() const { return Index(converter_.releases.size()); }
  /// Asks the next step to evaluate the energy ledger.
  void request_energy() { force_ledger_ = true; }
  /// Calls the observers' finish hooks (last outputs, collection files).
  void finish() {
    prepare();
    observe(Observation::finish);
  }
  /// How the element pass is spread over the ranks (one rank: not distributed).
  [[nodiscard]] const fem::ElementRanks& element_ranks() const { return solid_.ranks(); }
  /// Distributed: brings every element's stress and state to every rank (collective: every rank
  /// calls it). The observers get them so; a custom driver that reads stresses or states between
  /// steps on any rank calls this first. Nothing on one rank.
  void share_element_states() { solid_.share_all_states(mesh_); }
  /// Distributed: brings every node's position, velocity, displacement, internal force and
  /// reaction from the rank that updates it to every rank (collective). Between steps a rank
  /// holds current only the nodes of its elements and the watched ones (the blocks' boundary, the
  /// loaded facets); the observers, conversions and checkpoints get the whole nodes, and a custom
  /// driver that reads nodes between steps calls this first. Nothing on one rank.
  void share_node_states();

  // ------------------------------------------------------------------- checkpoints --------
  /// The run's state as a checkpoint (core/checkpoint.hpp): everything the steps change —
  /// nodes, element stresses and states, particles, contact lists and histories, conversions,
  /// the ledger, the step, the observers' schedules and their own state — so that a Simulator
  /// set up the same way and restored from it continues to the same bits. `labels` say what it
  /// belongs to (restore_checkpoint() compares them). Call between steps, after prepare().
  /// Spread over ranks, every rank calls it (the elements' states travel from their owners) and
  /// gets the whole state; the checkpoint restores on any number of ranks and threads.
  [[nodiscard]] std::string save_checkpoint(const CheckpointLabels& labels = {}) const;
  /// Restores the state saved by save_checkpoint() into this Simulator, which must be set up as
  /// the one that saved it was (mesh, materials, conditions, particles, contact law, observers in
  /// the same order) and not yet started; the next step() continues the saved run. Throws
  /// InputError (source names the checkpoint) for a damaged file, another dimension or policy,
  /// a label that differs from `expected` (naming it), or a model of other sizes. Spread over
  /// ranks, every rank restores the whole state (and computes its own elements from it).
  CheckpointHeader restore_checkpoint(std::string_view bytes, const std::string& source,
                                      const CheckpointLabels& expected = {});
  /// The checks of restore_checkpoint() that need no restoring (the framing, the dimension, the
  /// policies and the labels): what a driver asks before it touches its outputs.
  static CheckpointContents check_checkpoint(std::string_view bytes, const std::string& source,
                                             const CheckpointLabels& expected = {});
  /// The Simulator's type as checkpoints name it (dimension and policies).
  [[nodiscard]] static std::string policies() {
    return fmt::format("Simulator<{}, {}, {}, {}, {}>", Dim, type_name<M>(), type_name<ContactLaw>(),
                       type_name<ConversionRule>(), type_name<DampingPolicy>());
  }

  // ------------------------------------------------------------------------ queries --------
  const Mesh<Dim>& mesh() const override { return mesh_; }
  Real time() const override { return time_; }
  Index step_count() const override { return step_; }
  /// The step the next call to step() takes.
  Real time_step() const override { return dt_; }
  Real thickness() const override { return options_.thickness; }
  /// The stable step bound (safety 1, including the damping's factor) and the element that sets it.
  [[nodiscard]] time::StableStep stable_time_step() const { return bound_.bound(); }
  [[nodiscard]] const Options& options() const { return options_; }
  [[nodiscard]] const std::vector<MaterialModel>& materials() const { return solid_.materials(); }
  /// The parts (read-only): the elements' materials and stresses, the nodes, the step bound.
  /// (Distributed, between steps: the nodes and stresses of other ranks' elements are current
  /// after share_node_states() and share_element_states(); observers get them so.)
  [[nodiscard]] const SolidType& solid() const { return solid_; }
  [[nodiscard]] const NodeSet<Dim>& nodes() const { return nodes_; }
  [[nodiscard]] const time::StableStepBound<Dim>& step_bound() const { return bound_; }

  std::span<const Real> positions() const override { return nodes_.x; }
  std::span<const Real> displacements() const override { return nodes_.u; }
  std::span<const Real> velocities() const override { return nodes_.v; }
  [[nodiscard]] Vec<Dim> position(NodeId n) const { return NodeSet<Dim>::at(nodes_.x, n); }
  [[nodiscard]] Vec<Dim> displacement(NodeId n) const { return NodeSet<Dim>::at(nodes_.u, n); }
  [[nodiscard]] Vec<Dim> velocity(NodeId n) const { return NodeSet<Dim>::at(nodes_.v, n); }
  [[nodiscard]] Vec<Dim> internal_force(NodeId n) const { return NodeSet<Dim>::at(nodes_.f_int, n); }
  [[nodiscard]] Vec<Dim> external_force(NodeId n) const { return NodeSet<Dim>::at(nodes_.f_ext, n); }
  [[nodiscard]] Real nodal_mass(NodeId n) const { return nodes_.mass[std::size_t(n.value)]; }
  Vec<Dim> reaction(NodeId n) const override { return bcs_.reaction(n); }

  /// Stress at one Gauss point of an element.
  [[nodiscard]] Voigt<Dim> stress(ElementId e, int point = 0) const { return solid_.stress(mesh_, e, point); }
  Voigt<Dim> element_stress(ElementId e) const override { return solid_.element_stress(mesh_, e); }
  std::span<const std::string_view> state_field_names() const override { return MaterialModel::state_field_names; }
  Real element_state_field(ElementId e, int field) const override { return solid_.state_field(mesh_, e, field); }

  /// The energy ledger as of the last step that evaluated it (see NumericalChecks and
  /// request_energy()); works and kinetic energy are always current.
  EnergyLedger energy() const override { return failed_ ? checked_ledger_ : ledger_; }
  /// Whether the last step failed a numerical check (its state may hold NaN).
  bool failed() const override { return failed_; }
  /// Whether nothing is left to simulate: no element is alive and there are no particles (every
  /// element converted by a rule that makes none, or an empty model). step() refuses then.
  [[nodiscard]] bool nothing_left() const { return n_elements_alive() == 0 && n_particles() == 0; }
  [[nodiscard]] Index energy_step() const { return failed_ ? checked_ledger_step_ : ledger_step_; }
  Real unbalanced_force_ratio() const override { return nodes_.unbalanced_force_ratio(); }

  Index n_elements_alive() const override { return n_alive_; }
  Index n_converted() const override { return ConversionRule::removes_elements ? converter_.n_removed : 0; }
  /// Elements whose material reached its limit so far (removed or not, per the conversion rule).
  [[nodiscard]] Index n_reached_limit() const { return converter_.n_reached_limit; }
  bool element_reached_limit(ElementId e) const override { return solid_.reached_limit(mesh_, e); }
  /// On ranks: how often the elements were parted again by the measured load (balance_ranks()).
  [[nodiscard]] Index n_balances() const { return n_balances_; }
  /// On ranks: what an element whose material yielded costs in elastic ones, as the balance last
  /// measured it (1 before two checks have told them apart).
  [[nodiscard]] double yield_cost_factor() const { return yield_fit_.factor(); }
  int rank() const override { return solid_.ranks().rank(); }
  int n_ranks() const override { return solid_.ranks().communicator().size(); }
  bool owns_element(ElementId e) const override { return solid_.ranks().owns(e.value); }
  const parallel::Communicator& communicator() const override { return solid_.ranks().communicator(); }
  Index n_particles() const override {
    if constexpr (has_contact) return dem_.particles.size();
    else return 0;
  }
  Index n_contacts() const override {
    if constexpr (has_contact) return (dem_.detector ? dem_.detector->size() : 0) + (dem_.faces ? dem_.faces->size() : 0);
    else return 0;
  }
  /// Conversions whose particle had to be made smaller than its void, because a face or a
  /// particle reached into it (see Converter::place()).
  [[nodiscard]] Index n_conversions_limited() const { return converter_.n_limited; }
  /// The conversions so far, in order (rules that create particles).
  [[nodiscard]] const std::vector<ConversionEvent<Dim>>& conversions() const { return converter_.events; }
  /// The deepest initial overlap of the particles (after prepare()); n_overlaps = 0 when none.
  [[nodiscard]] const InitialOverlap& initial_overlap() const requires has_contact_law<ContactLaw> { return initial_overlap_; }
  /// Where the wall-clock time of the steps went.
  [[nodiscard]] const StepProfile& profile() const { return profile_; }
  /// The largest step that resolves the fastest particle collision (see
  /// ContactDetector::collision_step()); the automatic step is min(safety × stable bound, this).
  [[nodiscard]] Real collision_time_step() const { return bound_.collision_step(); }
  /// Whether the stable step is set by the contacts (not by an element).
  [[nodiscard]] bool stable_step_set_by_contacts() const { return bound_.set_by_contacts(); }
  /// What sets the stable step, for messages: "element 40 (Tri3, tag 40)", "the contacts of
  /// particle 12 (radius 0.001 m at (0.05, 0.1))" or "the contacts at node 7 (tag 8)".
  [[nodiscard]] std::string stable_step_cause() const { return bound_.cause(mesh_, particle_set()); }

 private:
  using Clock = std::chrono::steady_clock;
  static double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
  static Options normalised(Options o) {
    if constexpr (Dim == 3) o.thickness = 1;
    return o;
  }
  void require_not_started(const char* what) const {
    if (prepared_)
      throw InputError(what, "called after the run started", "set the model up before the first step()");
  }

  void prepare_model();
  enum class Observation { initial, after_step, finish };
  /// The observers due (or the finish hooks). Distributed: every rank first gets every
  /// element's state, the first rank calls the observers, and all ranks learn whether they failed.
  void observe(Observation when);
  template <class Archive>
  void serialize(Archive& ar);
  void apply_initial_conditions();
  void refresh_external_forces(Real t);
  /// f_int of the initial state (initial stress), without advancing anything.
  /// (The material sees its initial stress with no strain: a stress beyond its strength returns
  /// to the surface, and an element that reaches its limit so converts at the end of the first step.)
  void internal_forces_at_rest();
  Real particle_kinetic_energy() const {
    if constexpr (has_contact) return dem_.particles.kinetic_energy();
    else return 0;
  }
  Real strain_energy_now() const { return solid_.strain_energy(mesh_, nodes_.x); }
  /// The contact forces at the current positions: on the particles, and on the nodes as a part of
  /// the internal force (reactions, the node update and the ledger see them); the lists (both kinds).
  contact::ContactPassResult contact_pass(Real dt, Real dt_velocity, bool with_stored_energy = true) requires has_contact_law<ContactLaw>;
  contact::ContactPassResult update_contact_lists() requires has_contact_law<ContactLaw>;
  NodeView contact_nodes() requires has_contact_law<ContactLaw> { return nodes_.view(dem_.node_force); }

  /// The internal forces (element stresses and contact springs) and velocities before the first
  /// update, which starts the velocities with half a step.
  struct StartUp {
    std::vector<Real> internal_force, velocity, particle_force, particle_velocity, moment, angular_velocity;
  };
  StartUp record_start_up() const;
  /// The ledger's start-up offset, ¼ Δt Σ F·(v − v⁰) subtracted from the initial energy: the
  /// part of the nodes this rank books (all on one process), exact, and the particles'.
  ExactSum start_up_node_offset(const StartUp& s) const;
  Real start_up_particle_offset(const StartUp& s) const;
  /// Evaluates the ledger (when due): booked_ with the sums over the nodes and elements, exact
  /// over the ranks (one collective), so that its bits are those of one process whatever the
  /// parts. strain_before, hourglass_before: this rank's elements' at the step's start.
  void evaluate_ledger(const ExactSum& strain_before, const ExactSum& hourglass_before,
                       const fem::ElementPassResult& pass, Real particle_kinetic);
  /// On ranks: which nodes every rank reads in a step (fem::ElementRanks::watch()).
  void watch_nodes();
  /// On ranks, at the balance interval: parts the elements again by the ranks' measured speeds
  /// when their kernels' times differ beyond the tolerance (SimulatorOptions::balance_interval).
  void balance_ranks();
  void remove_elements(const std::vector<Index>& ids);

  /// The contacts' stiffness for the step bound (none without a detector).
  std::optional<time::ContactStiffness> contact_stiffness() const;
  void update_stable_step();
  void combine_contact_bound();
  Real damping_time_step_factor() const;
  /// The automatic step follows the bound (an unbounded one — nothing left to move — keeps the
  /// last step, so that no output shows an infinite step); then the fixed step is checked.
  void follow_stable_step();
  void check_time_step() const;
  /// kinetic: of this step's nodes and particles (on ranks every rank's nodes: the same on each).
  void run_checks(const fem::ElementPassResult& pass, bool ledger_due, Real kinetic);
  /// Energies below this are round-off: the balance of a body strained by ~1e-7 or less.
  Real energy_floor() const;

  Mesh<Dim> mesh_;
  Options options_;
  SolidType solid_;
  NodeSet<Dim> nodes_;
  BoundaryConditions<Dim> bcs_;
  DampingModel damping_{};
  std::vector<std::pair<std::string, Voigt<Dim>>> initial_stress_;
  std::function<Vec<Dim>(const Vec<Dim>&)> initial_velocity_;
  bool automatic_dt_ = true;
  Real safety_ = 0.5, fixed_dt_ = 0;
  NumericalChecks checks_;
  time::StableStepBound<Dim> bound_;
  bool damp_particles_ = true;
  [[no_unique_address]] detail::DemSlot<Dim, Law, has_contact> dem_;
  Converter<Dim, ConversionRule> converter_;
  Index n_alive_ = 0;
  StepProfile profile_;
  InitialOverlap initial_overlap_;
  EnergyLedger ledger_, checked_ledger_;  ///< checked: as of the last step that passed the checks
  /// The ledger's terms that every rank books alike, running: the particles', the contacts',
  /// what conversion removes, the start. The nodes' works (NodeSet::work_external …) and the
  /// elements' plastic work (plastic_here_) are added when the ledger is evaluated.
  EnergyLedger booked_;
  ExactSum plastic_here_;   ///< the plastic work of this rank's elements since the start (all: one process)
  ExactSum start_up_here_;  ///< the start-up offset of this rank's nodes (start_up_node_offset)
  bool failed_ = false;
  Index ledger_step_ = 0, checked_ledger_step_ = 0;
  bool force_ledger_ = false;
  bool prepared_ = false;
  bool nodes_whole_ = true;  ///< on ranks: every rank holds every node's current state
  Index n_balances_ = 0;     ///< on ranks: how often balance_ranks() parted the elements again
  /// On ranks, for the balance: the elements' state digests at the last check (what changed
  /// since yielded), and the cost of a yielding element fitted to the checks' measurements.
  std::vector<std::uint64_t> state_digests_;
  fem::YieldCostFit yield_fit_;
  Real time_ = 0, dt_ = 0, dt_prev_ = 0;
  Index step_ = 0;
  mutable Real floor_ = -1;
  ObserverList<Dim> observers_;
};

}  // namespace femdem

#include "femdem/simulator_setup.hpp"
#include "femdem/simulator_step.hpp"
