#pragma once
/// \file simulator.hpp
/// The Simulator: composes mesh, material policy, damping, boundary conditions, time-step
/// control, energy ledger and observers into an explicit FEM(/DEM) run. The user owns the loop:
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
#include "femdem/contact/contact_detector.hpp"
#include "femdem/core/checkpoint.hpp"
#include "femdem/core/error.hpp"
#include "femdem/conversion/inherit_motion.hpp"
#include "femdem/dem/particle_update.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/fem/boundary_conditions.hpp"
#include "femdem/fem/internal_force.hpp"
#include "femdem/fem/mass.hpp"
#include "femdem/material/concepts.hpp"
#include "femdem/mesh/mesh.hpp"
#include "femdem/simulator_view.hpp"
#include "femdem/time/central_difference.hpp"
#include "femdem/time/damping.hpp"
#include "femdem/time/energy_ledger.hpp"
#include "femdem/time/stable_time_step.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <tuple>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace femdem {

/// The empty contact slot: no particles, no contact detection.
struct NoContact {};

namespace detail {
template <class L, int Dim>
constexpr bool check_contact_slot() {
  if constexpr (std::is_same_v<L, NoContact>) return true;
  else return contact::check_contact_law<L, Dim>();
}
/// Takes the place of a contact law that failed its check (no cascade of errors).
template <int Dim>
struct StandInContactLaw {
  contact::ContactResponse<Dim> force(const contact::ContactKinematics<Dim>&, contact::ContactHistory<Dim>&) const { return {}; }
  contact::SpringStiffness stiffness(Real) const { return {}; }
  bool bonds_initial_contacts() const { return false; }
};
/// The DEM half of a Simulator with a contact slot (an empty type without one).
template <int Dim, class Law, bool present>
struct DemSlot {};
template <int Dim, class Law>
struct DemSlot<Dim, Law, true> {
  ParticleSet<Dim> particles;
  std::optional<contact::ContactDetector<Dim, Law>> detector;
  contact::BlockBoundary<Dim> boundary;
  std::vector<contact::PlaneWall<Dim>> walls;  ///< handed to the detector when it is made
  bool face_contact = false;                   ///< handed to the detector when it is made
  Real steps_per_collision = -1;               ///< handed to the detector (negative: its default)
  std::vector<Real> node_force;
};
}  // namespace detail

/// One element conversion (Simulator::conversions(), in the order they happened).
template <int Dim>
struct ConversionEvent {
  Index step = 0;            ///< the step at whose end it converted (step_count() then)
  Real time = 0;
  ElementId element{-1};
  Index first_particle = 0;  ///< its particles are [first_particle, first_particle + n_particles)
  Index n_particles = 0;
  Vec<Dim> centre = Vec<Dim>::Zero();  ///< mass centre of the element (and of its particles)
  Real mass = 0;
  std::vector<Real> state;   ///< the element's material-state fields (Gauss-point mean), as state_field_names()
  template <class Archive>
  void serialize(Archive& ar) {
    ar(step, time, element, first_particle, n_particles, centre, mass, state);
  }
};

/// The deepest overlap of the particles' contacts at the start (Simulator::initial_overlap()):
/// springs that start compressed push the bodies apart with their stored energy at the first step.
struct InitialOverlap {
  enum class With { none, particle, wall, block };
  With with = With::none;
  Index particle = -1;                       ///< the particle
  Index other = -1;                          ///< the other particle, or the wall (-1 for a block face)
  std::array<Index, 4> nodes{-1, -1, -1, -1};  ///< the block face's feature (its nodes)
  Real overlap = 0;                          ///< m
  Real radius = 0;                           ///< the smaller radius (the particle's against a wall or face)
  Real energy = 0;                           ///< stored in its normal spring, J
  Index n_overlaps = 0;                      ///< contacts that start overlapping
  Real total_energy = 0;                     ///< stored in all of them, J
  /// overlap / radius
  [[nodiscard]] Real relative() const { return radius > 0 ? overlap / radius : 0; }
};

/// Wall-clock seconds of each part of the steps so far (Simulator::profile()).
struct StepProfile {
  double fem = 0;                ///< loads, constraints, node update, element pass
  double particles = 0;          ///< particle update (DEM motion)
  double contact_detection = 0;  ///< candidate-list builds (broad phase)
  double contact_forces = 0;     ///< narrow phase and contact law (one fused loop), force scatter
  double conversion = 0;         ///< removing elements, making particles, skin and list updates
  double time_step = 0;          ///< stable-step evaluations
  double output = 0;             ///< observers (files, probes, callbacks)
  /// (name, seconds) of each part, in the order above (the names of summary.json's "profile").
  [[nodiscard]] std::array<std::pair<std::string_view, double>, 7> parts() const {
    return {{{"fem", fem}, {"particles", particles}, {"contact_detection", contact_detection},
             {"contact_forces", contact_forces}, {"conversion", conversion}, {"time_step", time_step}, {"output", output}}};
  }
  [[nodiscard]] double total() const {
    double t = 0;
    for (const auto& [name, seconds] : parts()) t += seconds;
    return t;
  }
};

/// When an observer is called: every `seconds` of simulated time, or every `steps` steps.
struct Schedule {
  Real seconds = 0;
  Index steps = 0;
};
[[nodiscard]] inline Schedule every_seconds(Real s) { return {s, 0}; }
[[nodiscard]] inline Schedule every_steps(Index n) { return {0, n}; }
/// Only at finish(): the final state.
[[nodiscard]] inline Schedule at_end() { return {0, 0}; }

template <int Dim>
struct Observer {
  Schedule schedule;
  std::function<void(const SimulatorView<Dim>&)> observe;
  std::function<void(const SimulatorView<Dim>&)> finish;  ///< optional, called by finish()
  /// Optional: the observer's own state (rows recorded, files listed) into a checkpoint, and
  /// back from one, so that a restarted run's outputs continue those of the run that saved it.
  std::function<void(CheckpointWriter&)> save;
  std::function<void(CheckpointReader&)> restore;
};

template <int Dim>
struct SimulatorOptions {
  Plane plane = Plane::strain;  ///< 2D only
  Real thickness = 1;           ///< 2D only; 3D uses 1
  Vec<Dim> gravity = Vec<Dim>::Zero();
  int threads = 1;
};

/// The checks that stop a run (NumericalError, exit status 2) before it produces garbage.
struct NumericalChecks {
  Real energy_tolerance = 0.1;      ///< largest balance error accepted
  Index energy_interval = 100;      ///< steps between ledger evaluations (and at observations)
  Index time_step_interval = 1000;  ///< steps between stable-step evaluations (and on topology change)
  bool enforce_stable_step = true;  ///< a fixed Δt above the stable bound stops the run
};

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
  static constexpr bool has_contact = !std::is_same_v<ContactLaw, NoContact>;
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

 public:
  using Options = SimulatorOptions<Dim>;
  using Material = MaterialModel;
  using DampingModel = Damp;

  explicit Simulator(Mesh<Dim> mesh, Options options = {})
      : mesh_(std::move(mesh)), options_(std::move(options)) {
    if constexpr (Dim == 3) options_.thickness = 1;
    if (!(options_.thickness > 0) || !std::isfinite(options_.thickness))
      throw InputError("Simulator options", fmt::format("thickness must be positive (got {})", options_.thickness),
                       "give the out-of-plane thickness of the 2D model in m");
    if (!options_.gravity.allFinite())
      throw InputError("Simulator options", "gravity is not finite", "give gravity in m/s^2");
    element_material_.assign(std::size_t(mesh_.n_elements()), unassigned);
    for (auto a : mesh_.alive_flags()) n_alive_ += a;
    if constexpr (has_contact) dem_.particles = ParticleSet<Dim>(options_.thickness);
  }

  // ------------------------------------------------------------- particles, contacts --------
  /// The particles (add them before the first step; later additions are picked up by the
  /// contact detector at its next pass).
  ParticleSet<Dim>& particles() requires has_contact { return dem_.particles; }
  const ParticleSet<Dim>& particles() const requires has_contact { return dem_.particles; }
  /// The contact law of every particle–particle and particle–block contact; skin: the Verlet
  /// margin of the broad phase in m (0: a quarter of the mean radius).
  void set_contact_law(const Law& law, Real skin = 0) requires has_contact {
    require_not_started("set_contact_law");
    dem_.detector.emplace(law, options_.thickness, skin);
    for (const auto& w : dem_.walls) dem_.detector->add_wall(w);
    dem_.detector->enable_face_contact(dem_.face_contact);
    dem_.detector->set_steps_per_collision(dem_.steps_per_collision);
  }
  /// Steps per contact duration that the automatic step gives the fastest collision (see
  /// ContactDetector::steps_per_collision(); negative: the law's default, 0: stability only —
  /// a quasi-static run whose particles' restitution does not matter).
  void set_steps_per_collision(Real n) requires has_contact {
    require_not_started("set_steps_per_collision");
    if (!std::isfinite(n))
      throw InputError("set_steps_per_collision", "the number of steps is not finite", "give e.g. 20, 0 or -1 (the default)");
    dem_.steps_per_collision = n;
    if (dem_.detector) dem_.detector->set_steps_per_collision(n);
  }
  /// Contact between the block's own faces — the two faces of a [[crack]], the sides of the
  /// voids that conversion leaves — with the contact law (contact/face_contact.hpp). Off by
  /// default: a body that cannot touch itself need not look.
  void set_face_contact(bool on) requires has_contact {
    require_not_started("set_face_contact");
    dem_.face_contact = on;
    if (dem_.detector) dem_.detector->enable_face_contact(on);
  }
  /// Adds a rigid, fixed plane wall (any point of it, its normal towards the particles); its
  /// contacts use the contact law. Returns its index (contact_detector().wall_force(index)).
  Index add_wall(const Vec<Dim>& point, const Vec<Dim>& normal) requires has_contact {
    dem_.walls.emplace_back(point, normal);
    if (dem_.detector) dem_.detector->add_wall(dem_.walls.back());
    return Index(dem_.walls.size()) - 1;
  }
  [[nodiscard]] const contact::ContactDetector<Dim, Law>& contact_detector() const requires has_contact {
    return *dem_.detector;
  }
  /// Whether the damping model acts on the particles too (default) or on the nodes only (a
  /// dynamic scene whose falling particles must not be slowed).
  void damp_particles(bool on) requires has_contact { damp_particles_ = on; }
  /// The contact forces on the block's nodes of the last step (n_nodes × Dim; part of the
  /// internal forces).
  [[nodiscard]] std::span<const Real> contact_node_forces() const requires has_contact { return dem_.node_force; }
  /// Which particles may touch the blocks: the skin of the alive elements (rebuilt as they die).
  [[nodiscard]] const contact::BlockBoundary<Dim>& block_boundary() const requires has_contact { return dem_.boundary; }
  const ParticleSet<Dim>* particle_set() const override {
    if constexpr (has_contact) return &dem_.particles;
    else return nullptr;
  }

  // ------------------------------------------------------------------------- set-up --------
  /// Gives the elements of a group this material (a later call on an element overrides).
  void set_material(std::string_view group, const MaterialModel& material) {
    require_not_started("set_material");
    if (materials_.size() >= unassigned)
      throw InputError("set_material", "too many materials", "use at most 65535 material sets");
    const Group& g = mesh_.group(group);
    if (g.elements.empty())
      throw InputError(mesh_.source(), fmt::format("group '{}' has no elements to take a material", group),
                       "a material goes on a physical surface (2D) or volume (3D) group");
    materials_.push_back(material);
    for (ElementId e : g.elements) element_material_[std::size_t(e.value)] = std::uint16_t(materials_.size() - 1);
  }

  /// Gravity does not act on the elements of this group (a support that carries the load but
  /// whose own weight the model leaves out, as the seed's groove). Their mass and inertia stay.
  void set_weightless(std::string_view group) {
    require_not_started("set_weightless");
    const Group& g = mesh_.group(group);
    if (g.elements.empty())
      throw InputError(mesh_.source(), fmt::format("group '{}' has no elements to make weightless", group),
                       "name a physical surface (2D) or volume (3D) group");
    weightless_.resize(std::size_t(mesh_.n_elements()), 0);
    for (ElementId e : g.elements) weightless_[std::size_t(e.value)] = 1;
  }

  void fix(std::string_view group, Axis axis) { bcs_.fix(std::string(group), axis); }
  void fix(std::string_view group, std::initializer_list<Axis> axes) {
    for (Axis a : axes) fix(group, a);
  }
  void prescribe_velocity(std::string_view group, Axis axis, Real v, Real ramp_time = 0) {
    bcs_.prescribe_velocity(std::string(group), axis, v, ramp_time);
  }
  void prescribe_velocity(std::string_view group, Axis axis,
                          typename BoundaryConditions<Dim>::VelocityFunction v) {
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
  void set_initial_stress(std::string_view group, const Voigt<Dim>& stress) {
    require_not_started("set_initial_stress");
    if (!stress.allFinite())
      throw InputError(fmt::format("initial stress of group '{}'", group), "a component is not finite",
                       "give the stress components in Pa");
    (void)mesh_.group(group);
    initial_stress_.emplace_back(std::string(group), stress);
  }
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
  void set_time_step(Real dt) {
    if (!(dt > 0) || !std::isfinite(dt))
      throw InputError("time step", fmt::format("Δt must be positive (got {})", dt), "or use the automatic step");
    automatic_dt_ = false;
    fixed_dt_ = dt;
    if (prepared_) {
      dt_ = dt;
      check_time_step();
    }
  }
  /// Δt = safety × the stable bound, re-evaluated as the model changes.
  void use_automatic_time_step(Real safety = 0.5) {
    if (!(safety > 0 && safety <= 1))
      throw InputError("time step", fmt::format("the safety factor must lie in (0, 1] (got {})", safety),
                       "0.5 is a robust choice; up to 0.9 for elastic runs");
    automatic_dt_ = true;
    safety_ = safety;
  }
  void set_checks(const NumericalChecks& c) { checks_ = c; }
  [[nodiscard]] const NumericalChecks& checks() const { return checks_; }

  void add_observer(Observer<Dim> o) {
    ObserverState s{std::move(o), 0, 0};
    observers_.push_back(std::move(s));
  }
  void add_observer(Schedule s, std::function<void(const SimulatorView<Dim>&)> f) {
    add_observer(Observer<Dim>{s, std::move(f), {}, {}, {}});
  }

  // ---------------------------------------------------------------------- stepping --------
  /// Validates the set-up and computes masses, initial forces and the time step. Called by the
  /// first step(); call it yourself to read stable_time_step() before stepping.
  void prepare() {
    if (prepared_) return;
    prepare_model();
    observe_due(true);
    check_time_step();  // after the initial observation: the outputs show the state that failed
  }

  // ------------------------------------------------------------------- checkpoints --------
  /// The run's state as a checkpoint (core/checkpoint.hpp): everything the steps change —
  /// nodes, element stresses and states, particles, contact lists and histories, conversions,
  /// the ledger, the step, the observers' schedules and their own state — so that a Simulator
  /// set up the same way and restored from it continues to the same bits. `labels` say what it
  /// belongs to (restore_checkpoint() compares them). Call between steps, after prepare().
  [[nodiscard]] std::string save_checkpoint(const CheckpointLabels& labels = {}) const {
    if (!prepared_)
      throw InputError("save_checkpoint", "called before the run started", "call prepare() or step() first");
    CheckpointWriter w;
    const_cast<Simulator&>(*this).serialize(w);  // serialize() reads the members when saving
    CheckpointHeader h;
    h.dimension = Dim;
    h.policies = policies();
    h.labels = labels;
    h.step = step_;
    h.time = time_;
    return frame_checkpoint(h, w.bytes());
  }
  /// Restores the state saved by save_checkpoint() into this Simulator, which must be set up as
  /// the one that saved it was (mesh, materials, conditions, particles, contact law, observers in
  /// the same order) and not yet started; the next step() continues the saved run. Throws
  /// InputError (source names the checkpoint) for a damaged file, another dimension or policy,
  /// a label that differs from `expected` (naming it), or a model of other sizes.
  CheckpointHeader restore_checkpoint(std::string_view bytes, const std::string& source,
                                      const CheckpointLabels& expected = {}) {
    require_not_started("restore_checkpoint");
    const CheckpointContents c = check_checkpoint(bytes, source, expected);
    prepare_model();
    CheckpointReader r(c.payload, source);
    serialize(r);
    r.expect_end();
    return c.header;
  }
  /// The checks of restore_checkpoint() that need no restoring (the framing, the dimension, the
  /// policies and the labels): what a driver asks before it touches its outputs.
  static CheckpointContents check_checkpoint(std::string_view bytes, const std::string& source,
                                             const CheckpointLabels& expected = {}) {
    const CheckpointContents c = read_checkpoint(bytes, source);
    if (c.header.dimension != Dim)
      throw InputError(source, fmt::format("the checkpoint is of a {}D model; this one is {}D", c.header.dimension, Dim),
                       "restore it into the scene that wrote it");
    if (c.header.policies != policies())
      throw InputError(source,
                       fmt::format("the checkpoint was written by {}; this model is {}", c.header.policies, policies()),
                       "restore it into the scene that wrote it (its materials, contact and conversion choose the policies)");
    for (const auto& [key, value] : expected) {
      const std::string* saved = c.header.label(key);
      if (!saved || *saved != value)
        throw InputError(source,
                         fmt::format("the checkpoint belongs to another model: {} differs (checkpoint: {}, now: {})", key,
                                     saved ? *saved : std::string("absent"), value),
                         "restore it into the scene that wrote it, or start the changed scene afresh");
    }
    return c;
  }
  /// The Simulator's type as checkpoints name it (dimension and policies).
  [[nodiscard]] static std::string policies() {
    return fmt::format("Simulator<{}, {}, {}, {}, {}>", Dim, type_name<M>(), type_name<ContactLaw>(),
                       type_name<ConversionRule>(), type_name<DampingPolicy>());
  }

 private:
  /// prepare() without the initial observation and step check (what a restore builds on).
  void prepare_model() {
    for (Index e = 0; e < mesh_.n_elements(); ++e)
      if (element_material_[std::size_t(e)] == unassigned)
        throw InputError(mesh_.describe(ElementId(e)), "has no material",
                         "give every element group a material (set_material / [[material]]); groups: " +
                             group_names());
    bcs_.resolve(mesh_);
    allocate_state();
    compute_masses();
    apply_initial_conditions();
    refresh_external_forces(0);
    const Real initial_strain = strain_energy_now();
    internal_forces_at_rest();
    ledger_.kinetic = kinetic_energy_now();
    ledger_.strain = strain_energy_now();
    // an initial stress beyond the strength yields at once (zero strain): what it releases is dissipated
    ledger_.plastic = initial_strain - ledger_.strain;
    if constexpr (has_contact) {
      if (!dem_.detector)
        throw InputError("Simulator", "the contact slot has no law",
                         "call set_contact_law(...) before the first step ([contact] in a scene)");
      if (mesh_.n_elements() > 0) dem_.boundary.rebuild(mesh_);
      dem_.node_force.assign(x_.size(), 0);
      ledger_.contact = contact_pass(0, 0).stored_energy;
      ledger_.kinetic += particle_kinetic_energy();
      measure_initial_overlap();
    }
    ledger_.initial = ledger_.kinetic + initial_strain + ledger_.contact;
    update_stable_step();
    dt_ = automatic_dt_ ? std::min(safety_ * stable_.dt, collision_dt_) : fixed_dt_;
    prepared_ = true;
    for (auto& o : observers_) {
      o.next_time = 0;
      o.next_step = 0;
    }
  }

  /// The state a run changes, in one list for saving and restoring (core/checkpoint.hpp).
  /// Scratch of one step (seeds, queued particles, the stable-step masses) is left out.
  template <class Archive>
  void serialize(Archive& ar) {
    mesh_.serialize_state(ar);
    const std::size_t nd = x_.size();
    ar(blocks_, x_, u_, v_, f_int_, f_ext_, f_gravity_, mass_, inv_mass_, node_elements_, weight_mass_,
       element_forces_, gather_);
    if constexpr (Archive::loading) {
      for (std::size_t size : {u_.size(), v_.size(), f_int_.size(), f_ext_.size(), f_gravity_.size(), inv_mass_.size()})
        ar.expect_size("node values", size, nd);
      for (std::size_t size : {mass_.size(), weight_mass_.size(), node_elements_.size()})
        ar.expect_size("nodes", size, nd / Dim);
    }
    bcs_.serialize_state(ar);
    ar(stable_, element_stable_, stable_by_contacts_, stable_particle_, stable_node_, collision_dt_, element_lambda_);
    if constexpr (has_contact) {
      ar(dem_.particles, *dem_.detector, dem_.boundary, dem_.node_force);
      if constexpr (Archive::loading) ar.expect_size("contact node forces", dem_.node_force.size(), nd);
    }
    ar(n_reached_limit_, n_removed_, n_limited_, n_alive_, conversions_, reached_at_rest_, releases_, profile_,
       initial_overlap_, ledger_, checked_ledger_, failed_, ledger_step_, checked_ledger_step_, force_ledger_, time_,
       dt_, dt_prev_, step_, floor_);
    std::uint64_t n_observers = observers_.size();
    ar(n_observers);
    if constexpr (Archive::loading) ar.expect_size("observers", std::size_t(n_observers), observers_.size());
    for (auto& o : observers_) {  // each observer's own state as one string: hooks may be absent
      ar(o.next_time, o.next_step);
      std::string own;
      if constexpr (Archive::loading) {
        ar(own);
        if (o.observer.restore) {
          CheckpointReader r(own, ar.source());
          o.observer.restore(r);
          r.expect_end();
        }
      } else {
        if (o.observer.save) {
          CheckpointWriter w;
          o.observer.save(w);
          own = w.take();
        }
        ar(own);
      }
    }
  }

 public:

  /// One step of central differences: loads, constraints, node update, element pass, checks,
  /// observers. Throws NumericalError when a check fails (the state stays as it was found).
  void step() {
    prepare();
    if (nothing_left())
      throw Error(fmt::format("step {} (t = {:.6g} s)", step_, time_),
                  "nothing is left to simulate: every element has been removed and there are no particles",
                  "stop stepping when nothing_left() is true");
    auto mark = Clock::now();
    auto lap = [&mark](double& into) {
      const auto now = Clock::now();
      into += std::chrono::duration<double>(now - mark).count();
      mark = now;
    };
    const bool ledger_due = force_ledger_ || observers_due_after_step() ||
                            (checks_.energy_interval > 0 && (step_ + 1) % checks_.energy_interval == 0);
    force_ledger_ = false;
    const Real strain_before = ledger_due ? strain_energy_now() : 0;
    const Real dt_v = 0.5 * (dt_prev_ + dt_);
    if (bcs_.has_loads()) refresh_external_forces(time_);
    const Real release_power_before = release_power();  // with v^{n-½}: before the supports set theirs
    const auto cw = bcs_.apply_constraints(time_ + 0.5 * dt_, dt_v, mass_.data(), mesh_.reference_positions().data(),
                                           f_ext_.data(), f_int_.data(), v_.data());
    // the first step starts the velocities with half a step: record what it needs (below)
    std::optional<StartUp> start_up;
    if (step_ == 0) start_up = record_start_up();
    time::NodeArrays na{mass_.data(), inv_mass_.data(), f_ext_.data(), f_int_.data(), v_.data(), x_.data(), u_.data()};
    time::NodeStepSums sums;
    if constexpr (is_shipped_damping<Damp>)
      sums = std::visit([&](const auto& d) { return time::update_nodes<Dim>(mesh_.n_nodes(), na, dt_v, dt_, d, options_.threads); },
                        damping_);
    else
      sums = time::update_nodes<Dim>(mesh_.n_nodes(), na, dt_v, dt_, damping_, options_.threads);
    // the released forces act on the nodes like a vanishing element: their work Δt F·v^n leaves
    // through the conversion term, as the element's strain energy did
    if (!releases_.empty()) ledger_.conversion += dt_v * 0.5 * (release_power_before + release_power());
    dem::ParticleStepSums ps;
    if constexpr (has_contact) {
      lap(profile_.fem);
      if (!damp_particles_)
        ps = dem::update_particles<Dim>(dem_.particles, options_.gravity, dt_v, dt_, NoDamping{});
      else if constexpr (is_shipped_damping<Damp>)
        ps = std::visit([&](const auto& d) { return dem::update_particles<Dim>(dem_.particles, options_.gravity, dt_v, dt_, d); },
                        damping_);
      else
        ps = dem::update_particles<Dim>(dem_.particles, options_.gravity, dt_v, dt_, damping_);
      lap(profile_.particles);
    }
    if (start_up) ledger_.initial -= start_up_offset(*start_up);
    auto pass = ledger_due ? element_pass_all<true>(dt_) : element_pass_all<false>(dt_);
    ledger_.external_work += sums.external_work + cw.reaction_work + cw.external_correction + ps.gravity_work;
    ledger_.damping += sums.damping_work + ps.damping_work;
    ledger_.internal_work += sums.internal_work;
    ledger_.plastic += pass.plastic_work;
    ledger_.kinetic = sums.kinetic + ps.kinetic;
    bool contacts_rebuilt = false;
    lap(profile_.fem);
    if constexpr (has_contact) {
      const double built_before = dem_.detector->build_seconds();
      const auto cp = contact_pass(dt_, dt_v, ledger_due);
      const double built = dem_.detector->build_seconds() - built_before;
      profile_.contact_detection += built;
      lap(profile_.contact_forces);
      profile_.contact_forces -= built;
      if (ledger_due) ledger_.contact = cp.stored_energy;  // like the strain energy: sampled
      ledger_.friction += cp.slip_work + cp.damping_work;
      contacts_rebuilt = cp.rebuilt;
    }
    if (ledger_due) {
      ledger_.strain = 0.5 * (strain_before + pass.strain_energy) - 0.5 * pass.shadow;
      ledger_step_ = step_ + 1;
    }
    if (!releases_.empty()) apply_releases(time_ + dt_);
    time_ += dt_;
    ++step_;
    dt_prev_ = dt_;
    try {
      run_checks(pass, ledger_due);
    } catch (...) {
      failed_ = true;  // the state may hold NaN now: energy() reports the last checked ledger
      throw;
    }
    checked_ledger_ = ledger_;
    checked_ledger_step_ = ledger_step_;
    lap(profile_.fem);
    if constexpr (!MaterialModel::is_elastic) {
      if (!reached_at_rest_.empty()) {  // (ascending, disjoint from this step's: they had reached it before)
        auto& ids = pass.reached_limit;
        ids.insert(ids.begin(), reached_at_rest_.begin(), reached_at_rest_.end());
        std::inplace_merge(ids.begin(), ids.begin() + std::ptrdiff_t(reached_at_rest_.size()), ids.end());
        reached_at_rest_.clear();
      }
      n_reached_limit_ += Index(pass.reached_limit.size());
      if constexpr (ConversionRule::removes_elements)
        if (!pass.reached_limit.empty()) remove_elements(pass.reached_limit);  // times itself
      mark = Clock::now();
    }
    if (checks_.time_step_interval > 0 && step_ % checks_.time_step_interval == 0) {
      update_stable_step();
      follow_stable_step();
    } else if (contacts_rebuilt) {  // new candidates: the contact part of the bound changes
      combine_contact_bound();
      follow_stable_step();
    }
    lap(profile_.time_step);
    observe_due(false);
    lap(profile_.output);
  }

  /// Steps until time() reaches t_end; the last step evaluates the energy ledger.
  void run_until(Real t_end) {
    prepare();
    while (time_ < t_end * (1 - 1e-12)) {
      if (time_ + dt_ >= t_end * (1 - 1e-12)) force_ledger_ = true;
      step();
    }
  }
  /// Converts these elements now, as if they had reached their material limit (an excavation, a
  /// test); the rule decides what replaces them. Elements already removed are skipped.
  void convert_elements(const std::vector<ElementId>& elements) requires ConversionRule::removes_elements {
    prepare();
    std::vector<Index> ids;
    for (ElementId e : elements) {
      if (e.value < 0 || e.value >= mesh_.n_elements())
        throw InputError("convert_elements", fmt::format("element id {} does not exist", e.value),
                         fmt::format("give ids in [0, {})", mesh_.n_elements()));
      if (mesh_.alive(e) && std::find(ids.begin(), ids.end(), e.value) == ids.end()) ids.push_back(e.value);
    }
    if (!ids.empty()) remove_elements(ids);
  }
  /// Hands a converted element's stress over gradually: its last nodal forces keep acting on
  /// its nodes and fall linearly to zero over `seconds`, so that the neighbours unload
  /// quasi-statically instead of being hit by the stress wave of an instantaneous release. The
  /// work these forces do on the nodes is booked in the ledger's conversion term. 0 (the
  /// default, the seed's model): the element's forces vanish with it.
  void set_release_time(Real seconds) requires ConversionRule::removes_elements {
    require_not_started("set_release_time");
    if (!(seconds >= 0) || !std::isfinite(seconds))
      throw InputError("set_release_time", fmt::format("the release time must be 0 or positive (got {})", seconds),
                       "give seconds, e.g. a few hundred stable steps; 0 releases at once");
    release_time_ = seconds;
  }
  [[nodiscard]] Real release_time() const { return release_time_; }
  /// Converted elements whose forces are still being released.
  [[nodiscard]] Index n_releasing() const { return Index(releases_.size()); }

  /// Asks the next step to evaluate the energy ledger.
  void request_energy() { force_ledger_ = true; }

  /// Calls the observers' finish hooks (last outputs, collection files).
  void finish() {
    prepare();
    for (auto& o : observers_)
      if (o.observer.finish) o.observer.finish(*this);
  }

  // ------------------------------------------------------------------------ queries --------
  const Mesh<Dim>& mesh() const override { return mesh_; }
  Real time() const override { return time_; }
  Index step_count() const override { return step_; }
  /// The step the next call to step() takes.
  Real time_step() const override { return dt_; }
  Real thickness() const override { return options_.thickness; }
  /// The stable step bound (safety 1, including the damping's factor) and the element that sets it.
  [[nodiscard]] time::StableStep stable_time_step() const { return stable_; }
  [[nodiscard]] const Options& options() const { return options_; }
  [[nodiscard]] const std::vector<MaterialModel>& materials() const { return materials_; }

  std::span<const Real> positions() const override { return x_; }
  std::span<const Real> displacements() const override { return u_; }
  std::span<const Real> velocities() const override { return v_; }
  [[nodiscard]] Vec<Dim> position(NodeId n) const { return node_vec(x_, n); }
  [[nodiscard]] Vec<Dim> displacement(NodeId n) const { return node_vec(u_, n); }
  [[nodiscard]] Vec<Dim> velocity(NodeId n) const { return node_vec(v_, n); }
  [[nodiscard]] Vec<Dim> internal_force(NodeId n) const { return node_vec(f_int_, n); }
  [[nodiscard]] Vec<Dim> external_force(NodeId n) const { return node_vec(f_ext_, n); }
  [[nodiscard]] Real nodal_mass(NodeId n) const { return mass_[std::size_t(n.value)]; }
  Vec<Dim> reaction(NodeId n) const override { return bcs_.reaction(n); }

  /// Stress at one Gauss point of an element.
  [[nodiscard]] Voigt<Dim> stress(ElementId e, int point = 0) const {
    Voigt<Dim> s = Voigt<Dim>::Zero();
    with_element(e, [&](const auto& b, const auto& bs, Index local) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      s = Eigen::Map<const Voigt<Dim>>(bs.stress.data() + (std::size_t(local) * S::n_points + std::size_t(point)) * voigt_size<Dim>);
    });
    return s;
  }
  Voigt<Dim> element_stress(ElementId e) const override {
    Voigt<Dim> s = Voigt<Dim>::Zero();
    with_element(e, [&](const auto& b, const auto& bs, Index local) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      for (int g = 0; g < S::n_points; ++g)
        s += Eigen::Map<const Voigt<Dim>>(bs.stress.data() + (std::size_t(local) * S::n_points + std::size_t(g)) * voigt_size<Dim>);
      s /= S::n_points;
    });
    return s;
  }
  std::span<const std::string_view> state_field_names() const override { return MaterialModel::state_field_names; }
  Real element_state_field(ElementId e, int field) const override {
    Real v = 0;
    with_element(e, [&](const auto& b, const auto& bs, Index local) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      using BS = std::decay_t<decltype(bs)>;
      if constexpr (BS::stores_state) {
        const MaterialModel& m = materials_[bs.material[std::size_t(local)]];
        for (int g = 0; g < S::n_points; ++g)
          v += static_cast<Real>(m.state_field(bs.state[std::size_t(local) * S::n_points + std::size_t(g)], field));
        v /= S::n_points;
      }
    });
    return v;
  }

  /// The energy ledger as of the last step that evaluated it (see NumericalChecks and
  /// request_energy()); works and kinetic energy are always current.
  EnergyLedger energy() const override { return failed_ ? checked_ledger_ : ledger_; }
  /// Whether the last step failed a numerical check (its state may hold NaN).
  bool failed() const override { return failed_; }
  /// Whether nothing is left to simulate: no element is alive and there are no particles (every
  /// element converted by a rule that makes none, or an empty model). step() refuses then.
  [[nodiscard]] bool nothing_left() const { return n_elements_alive() == 0 && n_particles() == 0; }
  [[nodiscard]] Index energy_step() const { return failed_ ? checked_ledger_step_ : ledger_step_; }

  Real unbalanced_force_ratio() const override {
    Real max_unbalanced = 0, sum_force = 0;
    for (Index i = 0; i < mesh_.n_nodes(); ++i) {
      Real fu = 0, fi = 0;
      for (int k = 0; k < Dim; ++k) {
        const std::size_t d = std::size_t(i) * Dim + k;
        if (inv_mass_[d] != 0) fu += (f_ext_[d] - f_int_[d]) * (f_ext_[d] - f_int_[d]);
        fi += f_int_[d] * f_int_[d];
      }
      max_unbalanced = std::max(max_unbalanced, std::sqrt(fu));
      sum_force += std::sqrt(fi);
    }
    const Real mean = sum_force / std::max<Index>(1, mesh_.n_nodes());
    return mean > 0 ? max_unbalanced / mean : 0;
  }

  Index n_elements_alive() const override { return n_alive_; }
  Index n_converted() const override { return ConversionRule::removes_elements ? n_removed_ : 0; }
  /// Elements whose material reached its limit so far (removed or not, per the conversion rule).
  [[nodiscard]] Index n_reached_limit() const { return n_reached_limit_; }
  bool element_reached_limit(ElementId e) const override {
    bool any = false;
    with_element(e, [&](const auto& b, const auto& bs, Index local) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      if constexpr (std::decay_t<decltype(bs)>::stores_state) {
        const MaterialModel& m = materials_[bs.material[std::size_t(local)]];
        for (int g = 0; g < S::n_points; ++g)
          any = any || m.reached_limit(bs.state[std::size_t(local) * S::n_points + std::size_t(g)]);
      }
    });
    return any;
  }
  Index n_particles() const override {
    if constexpr (has_contact) return dem_.particles.size();
    else return 0;
  }
  Index n_contacts() const override {
    if constexpr (has_contact) return dem_.detector ? dem_.detector->size() : 0;
    else return 0;
  }
  /// Conversions whose particle had to be made smaller than its void, because a face or a
  /// particle reached into it (see place_new_particles()).
  [[nodiscard]] Index n_conversions_limited() const { return n_limited_; }
  /// The conversions so far, in order (rules that create particles).
  [[nodiscard]] const std::vector<ConversionEvent<Dim>>& conversions() const { return conversions_; }
  /// The deepest initial overlap of the particles (after prepare()); n_overlaps = 0 when none.
  [[nodiscard]] const InitialOverlap& initial_overlap() const requires has_contact { return initial_overlap_; }
  /// Where the wall-clock time of the steps went.
  [[nodiscard]] const StepProfile& profile() const { return profile_; }
  /// The largest step that resolves the fastest particle collision (see
  /// ContactDetector::collision_step()); the automatic step is min(safety × stable bound, this).
  [[nodiscard]] Real collision_time_step() const { return collision_dt_; }
  /// Whether the stable step is set by the contacts (not by an element).
  [[nodiscard]] bool stable_step_set_by_contacts() const { return stable_by_contacts_; }
  /// What sets the stable step, for messages: "element 40 (Tri3, tag 40)", "the contacts of
  /// particle 12 (radius 0.001 m at (0.05, 0.1))" or "the contacts at node 7 (tag 8)".
  [[nodiscard]] std::string stable_step_cause() const {
    if (!stable_by_contacts_)
      return stable_.element >= 0 ? mesh_.describe(ElementId(stable_.element)) : std::string("nothing (no element, no contact)");
    if constexpr (has_contact) {
      if (stable_particle_ >= 0 && stable_particle_ < dem_.particles.size()) {
        const Vec<Dim> x = dem_.particles.position(ParticleId(stable_particle_));
        return fmt::format("the contacts of particle {} (radius {:.4g} m, mass {:.4g} kg, at ({:.4g}{}))", stable_particle_,
                           dem_.particles.radius()[std::size_t(stable_particle_)],
                           dem_.particles.mass()[std::size_t(stable_particle_)], x[0],
                           Dim == 2 ? fmt::format(", {:.4g}", x[1]) : fmt::format(", {:.4g}, {:.4g}", x[1], x[Dim - 1]));
      }
      if (stable_node_ >= 0) return "the contacts at " + mesh_.describe(NodeId(stable_node_));
    }
    return "the contacts";
  }

 private:
  using Clock = std::chrono::steady_clock;
  static double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
  static constexpr std::uint16_t unassigned = 0xffff;
  template <class Tuple>
  struct StatesOf;
  template <class... S>
  struct StatesOf<std::tuple<S...>> {
    using type = std::tuple<fem::BlockState<S, MaterialModel>...>;
  };
  struct ObserverState {
    Observer<Dim> observer;
    Real next_time;
    Index next_step;
  };

  static Vec<Dim> node_vec(const std::vector<Real>& a, NodeId n) {
    return Eigen::Map<const Vec<Dim>>(a.data() + std::size_t(n.value) * Dim);
  }

  void require_not_started(const char* what) const {
    if (prepared_)
      throw InputError(what, "called after the run started", "set the model up before the first step()");
  }

  std::string group_names() const {
    std::string s;
    for (const auto& g : mesh_.groups()) s += (s.empty() ? "'" : ", '") + g.name + "'";
    return s.empty() ? "(none)" : s;
  }

  /// Calls f(block, block_state, local index) for the block holding element e.
  template <class F>
  void with_element(ElementId e, F&& f) const {
    with_blocks([&](const auto& b, const auto& bs) {
      if (e.value >= b.first && e.value < b.first + b.size()) f(b, bs, e.value - b.first);
    });
  }
  template <class F>
  void with_blocks(F&& f) const {
    with_blocks_impl(std::forward<F>(f), std::make_index_sequence<std::tuple_size_v<typename Mesh<Dim>::Shapes>>{});
  }
  template <class F, std::size_t... I>
  void with_blocks_impl(F&& f, std::index_sequence<I...>) const {
    using Shapes = typename Mesh<Dim>::Shapes;
    (f(mesh_.template block<std::tuple_element_t<I, Shapes>>(), std::get<I>(blocks_)), ...);
  }
  template <class F>
  void with_blocks_mut(F&& f) {
    with_blocks_mut_impl(std::forward<F>(f), std::make_index_sequence<std::tuple_size_v<typename Mesh<Dim>::Shapes>>{});
  }
  template <class F, std::size_t... I>
  void with_blocks_mut_impl(F&& f, std::index_sequence<I...>) {
    using Shapes = typename Mesh<Dim>::Shapes;
    (f(mesh_.template block<std::tuple_element_t<I, Shapes>>(), std::get<I>(blocks_)), ...);
  }

  [[nodiscard]] bool weightless_element(ElementId e) const {
    return !weightless_.empty() && weightless_[std::size_t(e.value)] != 0;
  }

  /// The material state of point p of a block (a shared empty one when MaterialModel stores none).
  template <class BS>
  static const typename MaterialModel::State& point_state(const BS& bs, std::size_t p) {
    static const typename MaterialModel::State none{};
    if constexpr (BS::stores_state) return bs.state[p];
    else return none;
  }

  template <ElementShape S>
  Eigen::Matrix<Real, Dim, S::n_nodes> gather(const std::vector<Real>& field, const Index* nodes) const {
    Eigen::Matrix<Real, Dim, S::n_nodes> m;
    for (int a = 0; a < S::n_nodes; ++a)
      for (int k = 0; k < Dim; ++k) m(k, a) = field[std::size_t(nodes[a]) * Dim + k];
    return m;
  }

  void allocate_state() {
    const std::size_t nd = std::size_t(mesh_.n_nodes()) * Dim;
    x_ = mesh_.reference_positions();
    u_.assign(nd, 0);
    v_.assign(nd, 0);
    f_int_.assign(nd, 0);
    f_ext_.assign(nd, 0);
    f_gravity_.assign(nd, 0);
    mass_.assign(std::size_t(mesh_.n_nodes()), 0);
    weight_mass_.assign(std::size_t(mesh_.n_nodes()), 0);
    node_elements_.assign(std::size_t(mesh_.n_nodes()), 0);
    inv_mass_.assign(nd, 0);
    std::size_t buffer = 0;
    with_blocks_mut([&](const auto& b, auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      const std::size_t np = std::size_t(b.size()) * S::n_points;
      bs.stress.assign(np * voigt_size<Dim>, 0);
      bs.material.resize(std::size_t(b.size()));
      for (Index e = 0; e < b.size(); ++e) bs.material[std::size_t(e)] = element_material_[std::size_t(b.first + e)];
      if constexpr (std::decay_t<decltype(bs)>::stores_state) {
        bs.state.resize(np);
        for (Index e = 0; e < b.size(); ++e) {
          const Real V = fem::element_volume<S, Dim>(gather<S>(mesh_.reference_positions(), b.nodes(e)), 1);
          const PointInfo info{std::pow(V / ShapeTables<S>::unit_edge_measure, 1.0 / Dim), b.first + e};
          const auto st = materials_[bs.material[std::size_t(e)]].initial_state(info);
          for (int g = 0; g < S::n_points; ++g) bs.state[std::size_t(e) * S::n_points + std::size_t(g)] = st;
        }
      }
      buffer += std::size_t(b.size()) * S::n_nodes * Dim;
    });
    if (options_.threads > 1) {
      element_forces_.assign(buffer, 0);
      build_gather();
    }
  }

  void build_gather() {
    // node -> (element force slot) in ascending element id: the blocks are in id order
    std::vector<Index> count(std::size_t(mesh_.n_nodes()) + 1, 0);
    std::int64_t offset = 0;
    std::vector<std::pair<Index, std::int64_t>> entries;
    with_blocks([&](const auto& b, const auto&) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      for (Index e = 0; e < b.size(); ++e) {
        if (mesh_.alive(ElementId(b.first + e)))
          for (int a = 0; a < S::n_nodes; ++a)
            entries.emplace_back(b.nodes(e)[a], offset + (std::int64_t(e) * S::n_nodes + a) * Dim);
      }
      offset += std::int64_t(b.size()) * S::n_nodes * Dim;
    });
    std::stable_sort(entries.begin(), entries.end(),
                     [](const auto& p, const auto& q) { return p.first < q.first; });
    gather_.offsets.assign(std::size_t(mesh_.n_nodes()) + 1, 0);
    for (const auto& en : entries) ++gather_.offsets[std::size_t(en.first) + 1];
    for (std::size_t i = 1; i < gather_.offsets.size(); ++i) gather_.offsets[i] += gather_.offsets[i - 1];
    gather_.slots.resize(entries.size());
    for (std::size_t i = 0; i < entries.size(); ++i) gather_.slots[i] = entries[i].second;
  }

  void compute_masses() {
    with_blocks([&](const auto& b, const auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      for (Index e = 0; e < b.size(); ++e) {
        if (!mesh_.alive(ElementId(b.first + e))) continue;
        const Index* n = b.nodes(e);
        const auto me = fem::lumped_mass<S, Dim>(gather<S>(x_, n), materials_[bs.material[std::size_t(e)]].density(),
                                                 options_.thickness);
        const bool weighs = !weightless_element(ElementId(b.first + e));
        for (int a = 0; a < S::n_nodes; ++a) {
          mass_[std::size_t(n[a])] += me[a];
          if (weighs) weight_mass_[std::size_t(n[a])] += me[a];
          ++node_elements_[std::size_t(n[a])];
        }
      }
    });
    for (Index i = 0; i < mesh_.n_nodes(); ++i)
      for (int k = 0; k < Dim; ++k) {
        const Real m = mass_[std::size_t(i)];
        inv_mass_[std::size_t(i) * Dim + k] = m > 0 ? 1 / m : 0;  // a node of no element stays put
        f_gravity_[std::size_t(i) * Dim + k] = weight_mass_[std::size_t(i)] * options_.gravity[k];
      }
    bcs_.constrain_inverse_mass(inv_mass_.data());
  }

  void apply_initial_conditions() {
    for (const auto& entry : initial_stress_) {  // (no structured binding: clang 14 cannot capture one)
      const Group& g = mesh_.group(entry.first);
      const Voigt<Dim>& s0 = entry.second;
      for (ElementId e : g.elements)
        with_blocks_mut([&](const auto& b, auto& bs) {
          using S = typename std::decay_t<decltype(b)>::Shape;
          if (e.value < b.first || e.value >= b.first + b.size()) return;
          for (int p = 0; p < S::n_points; ++p) {
            Eigen::Map<Voigt<Dim>> s(bs.stress.data() + (std::size_t(e.value - b.first) * S::n_points + std::size_t(p)) * voigt_size<Dim>);
            s = s0;
            if (Dim == 2 && options_.plane == Plane::stress) s[2] = 0;
          }
        });
    }
    if (initial_velocity_)
      for (Index i = 0; i < mesh_.n_nodes(); ++i) {
        const Vec<Dim> v = initial_velocity_(mesh_.reference_position(NodeId(i)));
        for (int k = 0; k < Dim; ++k) v_[std::size_t(i) * Dim + k] = v[k];
      }
    // constrained dofs start at their prescribed velocity
    for (Index i = 0; i < mesh_.n_nodes(); ++i)
      for (int k = 0; k < Dim; ++k)
        if (bcs_.constrained(NodeId(i), k))
          v_[std::size_t(i) * Dim + k] = bcs_.prescribed_velocity(NodeId(i), k, 0, mesh_.reference_position(NodeId(i)));
  }

  void refresh_external_forces(Real t) {
    f_ext_ = f_gravity_;
    bcs_.add_surface_loads(t, x_.data(), options_.thickness, f_ext_.data());
  }

  /// f_int of the initial state (initial stress), without advancing anything.
  /// (The material sees its initial stress with no strain: a stress beyond its strength returns
  /// to the surface, and an element that reaches its limit so converts at the end of the first step.)
  void internal_forces_at_rest() {
    std::fill(f_int_.begin(), f_int_.end(), 0);
    auto r = element_pass_all<false>(0);
    if (r.inverted >= 0)
      throw InputError(mesh_.describe(ElementId(r.inverted)), "is inverted in the initial configuration",
                       "check the node order of the element");
    reached_at_rest_ = std::move(r.reached_limit);
  }

  template <bool Energy>
  fem::ElementPassResult element_pass_all(Real dt) {
    fem::ElementPassResult total;
    fem::NodeArrays nodes{x_.data(), v_.data(), f_int_.data()};
    std::size_t offset = 0;
    const bool buffered = options_.threads > 1;
    with_blocks_mut([&](const auto& b, auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      if (b.size() > 0) {
        Real* buf = buffered ? element_forces_.data() + offset : nullptr;
        auto run = [&]<fem::PlaneMode P>() {
          return fem::element_pass<S, Dim, P, Energy>(b.first, b.size(), b.connectivity.data(), mesh_.alive_flags().data(),
                                                      bs, materials_.data(), nodes, dt, options_.thickness,
                                                      options_.threads, buf);
        };
        fem::ElementPassResult r;
        if constexpr (Dim == 3) r = run.template operator()<fem::PlaneMode::solid>();
        else if (options_.plane == Plane::strain) r = run.template operator()<fem::PlaneMode::plane_strain>();
        else r = run.template operator()<fem::PlaneMode::plane_stress>();
        total.strain_energy += r.strain_energy;
        total.shadow += r.shadow;
        total.plastic_work += r.plastic_work;
        if (total.inverted < 0) total.inverted = r.inverted;
        total.reached_limit.insert(total.reached_limit.end(), r.reached_limit.begin(), r.reached_limit.end());
      }
      offset += std::size_t(b.size()) * S::n_nodes * Dim;
    });
    if (buffered) fem::gather_forces<Dim>(gather_, element_forces_.data(), f_int_.data(), mesh_.n_nodes(), options_.threads);
    return total;
  }

  Real particle_kinetic_energy() const {
    Real k = 0;
    if constexpr (has_contact) {
      const auto& p = dem_.particles;
      for (Index i = 0; i < p.size(); ++i) {
        k += p.mass()[std::size_t(i)] * p.velocity(ParticleId(i)).squaredNorm();
        for (int a = 0; a < rotation_dim<Dim>; ++a) {
          const Real w = p.angular_velocities()[std::size_t(i) * rotation_dim<Dim> + a];
          k += p.inertia()[std::size_t(i)] * w * w;
        }
      }
    }
    return 0.5 * k;
  }

  /// The contact forces at the current positions: on the particles, and on the nodes as a part
  /// of the internal force (so that reactions, the node update and the ledger see them).
  contact::ContactPassResult contact_pass(Real dt, Real dt_velocity, bool with_stored_energy = true) requires has_contact {
    std::fill(dem_.node_force.begin(), dem_.node_force.end(), 0);
    const contact::NodeFields nodes{x_, v_, inv_mass_, dem_.node_force};
    const auto r = dem_.detector->compute(dem_.particles, dem_.boundary, nodes, dt, with_stored_energy, dt_velocity);
    for (std::size_t d = 0; d < dem_.node_force.size(); ++d) f_int_[d] -= dem_.node_force[d];
    return r;
  }

  /// The internal forces (element stresses and contact springs) and velocities before the first
  /// update, which starts the velocities with half a step.
  struct StartUp {
    std::vector<Real> internal_force, velocity, particle_force, particle_velocity, moment, angular_velocity;
  };
  StartUp record_start_up() const {
    StartUp s{f_int_, v_, {}, {}, {}, {}};
    if constexpr (has_contact) {
      const auto& p = dem_.particles;
      s.particle_force.assign(p.forces().begin(), p.forces().end());
      s.particle_velocity.assign(p.velocities().begin(), p.velocities().end());
      s.moment.assign(p.moments().begin(), p.moments().end());
      s.angular_velocity.assign(p.angular_velocities().begin(), p.angular_velocities().end());
    }
    return s;
  }
  /// What the start-up half step takes from the energy that central differences conserve from
  /// then on (the strain and springs' half-step measure with the kinetic energy at half steps):
  /// ¼ Δt F_int · (v^{½} − v^0) over every dof — for a spring of frequency ω released from rest,
  /// ⅛ (ω Δt)² of its energy. Without it, a model that starts stressed (initial stress, initial
  /// overlaps) would show that much as a balance error for the rest of the run.
  Real start_up_offset(const StartUp& s) const {
    Real sum = 0;
    for (std::size_t d = 0; d < v_.size(); ++d) sum -= s.internal_force[d] * (v_[d] - s.velocity[d]);
    if constexpr (has_contact) {
      const auto& p = dem_.particles;
      const auto v = p.velocities(), w = p.angular_velocities();
      for (std::size_t d = 0; d < s.particle_force.size(); ++d) sum += s.particle_force[d] * (v[d] - s.particle_velocity[d]);
      for (std::size_t d = 0; d < s.moment.size(); ++d) sum += s.moment[d] * (w[d] - s.angular_velocity[d]);
    }
    return 0.25 * dt_ * sum;
  }

  /// initial_overlap_ from the contacts of the first pass (particle pairs, walls, block faces).
  void measure_initial_overlap() requires has_contact {
    InitialOverlap& o = initial_overlap_;
    o = {};
    const auto r = dem_.particles.radius();
    for (const auto& c : dem_.detector->contacts()) {
      if (!(c.overlap > 0)) continue;
      const Real ri = r[std::size_t(c.particle)];
      const Real radius = c.with_particle() ? std::min(ri, r[std::size_t(c.partner)]) : ri;
      const Real k = dem_.detector->law().stiffness(contact::contact_area<Dim>(radius, options_.thickness)).normal;
      const Real energy = 0.5 * k * c.overlap * c.overlap;
      ++o.n_overlaps;
      o.total_energy += energy;
      if (c.overlap / radius <= o.relative()) continue;
      o.with = c.with_particle() ? InitialOverlap::With::particle
                                 : (c.with_wall() ? InitialOverlap::With::wall : InitialOverlap::With::block);
      o.particle = c.particle;
      o.other = c.with_particle() ? c.partner : (c.with_wall() ? c.wall : -1);
      o.nodes = c.block.nodes;
      o.overlap = c.overlap;
      o.radius = radius;
      o.energy = energy;
    }
  }

  /// stable_ = min(the elements' bound, the contacts' bound). The contacts' bound adds, at each
  /// node a particle may touch, the contact share to the largest element eigenvalue there.
  void combine_contact_bound() {
    stable_ = element_stable_;
    stable_by_contacts_ = false;
    if constexpr (has_contact) {
      if (!dem_.detector) return;
      Real lambda = dem_.detector->particle_lambda();
      Index particle = dem_.detector->stiffest_particle(), node = -1;
      const auto& node_lambda = dem_.detector->node_lambda();
      if (!node_lambda.empty()) {
        std::vector<Real> node_element(std::size_t(mesh_.n_nodes()), 0);
        with_blocks([&](const auto& b, const auto&) {
          using S = typename std::decay_t<decltype(b)>::Shape;
          for (Index e = 0; e < b.size(); ++e)
            for (int a = 0; a < S::n_nodes; ++a) {
              Real& l = node_element[std::size_t(b.nodes(e)[a])];
              l = std::max(l, element_lambda_.empty() ? Real(0) : element_lambda_[std::size_t(b.first + e)]);
            }
        });
        for (std::size_t n = 0; n < node_lambda.size(); ++n)
          if (node_lambda[n] > 0 && node_element[n] + node_lambda[n] > lambda)
            lambda = node_element[n] + node_lambda[n], node = Index(n), particle = -1;
      }
      collision_dt_ = dem_.detector->collision_step();
      if (lambda > 0) {
        const Real dt = 2 / std::sqrt(lambda) * damping_time_step_factor() * dem_.detector->dashpot_factor();
        if (dt < stable_.dt) {
          stable_ = {dt, -1};
          stable_by_contacts_ = true;
          stable_particle_ = particle;
          stable_node_ = node;
        }
      }
    }
  }

  Real kinetic_energy_now() const {
    Real k = 0;
    for (Index i = 0; i < mesh_.n_nodes(); ++i)
      for (int d = 0; d < Dim; ++d) k += mass_[std::size_t(i)] * v_[std::size_t(i) * Dim + d] * v_[std::size_t(i) * Dim + d];
    return 0.5 * k;
  }

  /// Σ w(σ) dV of one element's stored stresses on the configuration xe.
  template <class S, class BS>
  Real element_strain_energy(const BS& bs, Index local, const Eigen::Matrix<Real, Dim, S::n_nodes>& xe) const {
    const MaterialModel& m = materials_[bs.material[std::size_t(local)]];
    Real energy = 0;
    for (int g = 0; g < S::n_points; ++g) {
      const std::size_t p = std::size_t(local) * S::n_points + std::size_t(g);
      const Real dV = S::weights[std::size_t(g)] * fem::reference_jacobian<S, Dim>(xe, g).determinant() * options_.thickness;
      const Voigt<Dim> s = Eigen::Map<const Voigt<Dim>>(bs.stress.data() + p * voigt_size<Dim>);
      energy += static_cast<Real>(m.strain_energy_density(s, point_state(bs, p))) * dV;
    }
    return energy;
  }

  /// Σ w(σ) dV of the current stresses on the current configuration.
  Real strain_energy_now() const {
    Real total = 0;
    with_blocks([&](const auto& b, const auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      const auto part = parallel::sum_chunks<1>(b.size(), options_.threads, [&](Index lo, Index hi) {
        std::array<Real, 1> acc{};
        for (Index e = lo; e < hi; ++e) {
          if (!mesh_.alive(ElementId(b.first + e))) continue;
          acc[0] += element_strain_energy<S>(bs, e, gather<S>(x_, b.nodes(e)));
        }
        return acc;
      });
      total += part[0];
    });
    return total;
  }

  /// Converts elements (a rule that removes them): their mass leaves their nodes, their force
  /// leaves the internal forces, their strain energy goes to the ledger's conversion term. A rule
  /// that creates particles lays them out (seeds()); they take the removed nodal mass and give it
  /// the element's linear and angular momentum (see create_particles()); the kinetic energy
  /// they do not carry goes to the conversion term too. Nodes left without elements stop (their
  /// mass and momentum went with the element). Then masses, the force gather, the block skin,
  /// the contact lists and the stable step follow the new topology, in this step.
  void remove_elements(const std::vector<Index>& ids) {
    const auto started = Clock::now();
    const auto& X = mesh_.reference_positions();
    std::vector<Index> touched;
    Real removed_kinetic = 0, removed_strain = 0, added_kinetic = 0;
    if constexpr (creates_particles_v<ConversionRule>) made_.clear();
    for (Index id : ids) {
      with_element(ElementId(id), [&](const auto& b, const auto& bs, Index local) {
        using S = typename std::decay_t<decltype(b)>::Shape;
        const Index* n = b.nodes(local);
        const MaterialModel& m = materials_[bs.material[std::size_t(local)]];
        const auto xe = gather<S>(x_, n);
        const Real* stress = bs.stress.data() + std::size_t(local) * S::n_points * voigt_size<Dim>;
        const auto f = fem::element_force<S, Dim>(xe, stress, options_.thickness);
        const auto share = fem::lumped_mass<S, Dim>(gather<S>(X, n), m.density(), options_.thickness);
        // the ledger's strain energy is the half-step measure ½(U^n + U^{n+1}) − ¼ Δuᵀ K Δu; for the
        // element it equals U^{n+1} − ½ f^{n+1}·Δu (exact when linear), Δu = Δt v^{n+½}
        Real f_dot_v = 0;
        for (int a = 0; a < S::n_nodes; ++a)
          for (int k = 0; k < Dim; ++k) f_dot_v += f(k, a) * v_[std::size_t(n[a]) * Dim + k];
        removed_strain += element_strain_energy<S>(bs, local, xe) - 0.5 * dt_prev_ * f_dot_v;
        if constexpr (creates_particles_v<ConversionRule>)
          added_kinetic += create_particles<S>(ElementId(id), bs.material[std::size_t(local)], xe, gather<S>(v_, n), share);
        StressRelease release{time_, 1, {}, {}};
        for (int a = 0; a < S::n_nodes; ++a) {
          const std::size_t i = std::size_t(n[a]);
          for (int k = 0; k < Dim; ++k) {
            removed_kinetic += 0.5 * share[a] * v_[i * Dim + k] * v_[i * Dim + k];
            if (release_time_ > 0) release.force.push_back(f(k, a));  // stays in this step's f_int, then falls
            else f_int_[i * Dim + k] -= f(k, a);
          }
          if (release_time_ > 0) release.nodes.push_back(n[a]);
          mass_[i] -= share[a];
          if (!weightless_element(ElementId(id))) weight_mass_[i] -= share[a];
          --node_elements_[i];
          touched.push_back(n[a]);
        }
        if (release_time_ > 0) releases_.push_back(std::move(release));
      });
      mesh_.remove_element(ElementId(id));
    }
    ledger_.conversion += removed_strain + removed_kinetic - added_kinetic;
    // a ledger evaluated in this step counted the element's strain energy: it has left with it
    if (ledger_step_ == step_) ledger_.strain -= removed_strain;
    n_removed_ += Index(ids.size());
    n_alive_ -= Index(ids.size());
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    for (Index i : touched) {
      Real& m = mass_[std::size_t(i)];
      // no element left: the node stops (its momentum went with the elements). Judged by the
      // count, not by the mass: the shares' round-off leaves ~1e-17 of a node's mass, which as a
      // mass would turn the node's last contact force into an enormous acceleration.
      if (node_elements_[std::size_t(i)] == 0) {
        m = 0;  // (a release acting there does no work: the node stays at rest)
        weight_mass_[std::size_t(i)] = 0;
        for (int k = 0; k < Dim; ++k) {
          v_[std::size_t(i) * Dim + k] = 0;
          f_int_[std::size_t(i) * Dim + k] = 0;
        }
      }
      for (int k = 0; k < Dim; ++k) {
        const std::size_t d = std::size_t(i) * Dim + k;
        inv_mass_[d] = m > 0 && !bcs_.constrained(NodeId(i), k) ? 1 / m : 0;
        f_gravity_[d] = weight_mass_[std::size_t(i)] * options_.gravity[k];
        if (!bcs_.has_loads()) f_ext_[d] = f_gravity_[d];
      }
    }
    if (options_.threads > 1) build_gather();
    if constexpr (has_contact) {
      dem_.boundary.rebuild(mesh_);
      if constexpr (creates_particles_v<ConversionRule>) place_new_particles();
      // the new particles and faces join the candidate lists now, so that the step bound sees them
      const contact::NodeFields nodes{x_, v_, inv_mass_, dem_.node_force};
      ledger_.friction += dem_.detector->update_lists(dem_.particles, dem_.boundary, nodes).slip_work;
    }
    // the kinetic energy afresh (the nodes and particles it now holds), not by the difference:
    // a model whose last elements left holds exactly its particles' then
    ledger_.kinetic = kinetic_energy_now() + particle_kinetic_energy();
    profile_.conversion += seconds_since(started);
    const auto bound = Clock::now();
    update_stable_step();
    follow_stable_step();
    profile_.time_step += seconds_since(bound);
  }

  /// The particles of one converted element (conversion/inherit_motion.hpp: mass, momentum and
  /// angular momentum exactly), with its material, id and stress, queued for place_new_particles().
  /// Returns their kinetic energy.
  template <ElementShape S>
  Real create_particles(ElementId element, std::uint16_t material, const Eigen::Matrix<Real, Dim, S::n_nodes>& xe,
                        const Eigen::Matrix<Real, Dim, S::n_nodes>& ve, const Eigen::Matrix<Real, S::n_nodes, 1>& share)
    requires has_contact
  {
    const std::size_t first = made_.size();
    const Real kinetic = conversion::make_particles<ConversionRule, S, Dim>(xe, ve, share, seeds_, made_);
    ConversionEvent<Dim> event{step_, time_, element, dem_.particles.size() + Index(first), Index(made_.size() - first),
                               conversion::mass_centre<S, Dim>(xe, share), share.sum(), {}};
    for (int k = 0; k < int(MaterialModel::state_field_names.size()); ++k)
      event.state.push_back(element_state_field(element, k));
    const Voigt<Dim> stress = element_stress(element);
    for (std::size_t i = first; i < made_.size(); ++i) {
      made_[i].material = material;
      made_[i].element = element.value;
      made_[i].stress = stress;
    }
    conversions_.push_back(std::move(event));
    return kinetic;
  }

  /// Adds the queued particles of this step's conversions. A particle fills its element's void
  /// without touching its sides; if something else reaches into the void (a neighbour's face
  /// pushed across it, a particle pressed into the element) its radius shrinks to clear it, so
  /// that no particle starts with an overlap (an impulse the ledger would not see). Its mass and
  /// motion stay; such particles are counted (n_conversions_limited()).
  void place_new_particles() requires has_contact {
    const auto& facets = dem_.boundary.facets();
    for (auto& p : made_) {
      Real room = p.radius / (1 - conversion::radius_clearance);
      for (const Facet& f : facets) {
        bool near = true;  // cheap reject: the facet's box is farther than the room left
        for (int k = 0; k < Dim && near; ++k) {
          Real lo = infinity, hi = -infinity;
          for (int a = 0; a < f.size; ++a) {
            const Real c = x_[std::size_t(f.nodes[std::size_t(a)]) * Dim + k];
            lo = std::min(lo, c);
            hi = std::max(hi, c);
          }
          near = p.position[k] > lo - room && p.position[k] < hi + room;
        }
        if (near) room = std::min(room, conversion::distance_to_facet<Dim>(p.position, f, x_));
      }
      const auto& set = dem_.particles;
      for (Index j = 0; j < set.size(); ++j) {
        const Real gap = (set.position(ParticleId(j)) - p.position).norm() - set.radius()[std::size_t(j)];
        room = std::min(room, gap);
      }
      const Real r = (1 - conversion::radius_clearance) * room;
      if (r < (1 - 1e-6) * p.radius) {  // (not the round-off of the void's own sides)
        ++n_limited_;
        // a centre inside another body (faces that crossed): a token radius, the rest is overlap
        p.radius = std::max(r, 1e-3 * p.radius);
      }
      dem_.particles.add(p);
    }
  }

  /// Σ F·v of the released forces now acting (the nodes' current velocities; a node without
  /// mass takes no force, and it is at rest).
  Real release_power() const {
    Real p = 0;
    for (const auto& r : releases_)
      for (std::size_t a = 0; a < r.nodes.size(); ++a)
        for (int k = 0; k < Dim; ++k)
          p += r.scale * r.force[a * Dim + std::size_t(k)] * v_[std::size_t(r.nodes[a]) * Dim + std::size_t(k)];
    return p;
  }

  /// Adds the released forces at time t to f_int (1 − (t − start) / release time of each
  /// element's last forces); drops those that reached zero. Serial, in conversion order.
  void apply_releases(Real t) {
    std::erase_if(releases_, [&](const StressRelease& r) { return t - r.start >= release_time_; });
    for (auto& r : releases_) {
      r.scale = 1 - (t - r.start) / release_time_;
      for (std::size_t a = 0; a < r.nodes.size(); ++a) {
        const std::size_t i = std::size_t(r.nodes[a]);
        if (mass_[i] > 0)
          for (int k = 0; k < Dim; ++k) f_int_[i * Dim + std::size_t(k)] += r.scale * r.force[a * Dim + std::size_t(k)];
      }
    }
  }

  /// The element eigenvalue bound with each node's mass split among its elements in proportion
  /// to their stiffness demand (see time/stable_time_step.hpp): pass 1 finds every element's
  /// λ with its own mass share, pass 2 with the redistributed masses. Masses are those of the
  /// reference configuration (mass is conserved); stiffness that of the current one.
  void update_stable_step() {
    const bool plane_stress = Dim == 2 && options_.plane == Plane::stress;
    const auto& X = mesh_.reference_positions();
    element_lambda_.assign(std::size_t(mesh_.n_elements()), 0);
    time::StableStep inverted;
    with_blocks([&](const auto& b, const auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      parallel::for_chunks(b.size(), options_.threads, [&](Index lo, Index hi) {
        for (Index e = lo; e < hi; ++e) {
          if (!mesh_.alive(ElementId(b.first + e))) continue;
          const MaterialModel& m = materials_[bs.material[std::size_t(e)]];
          element_lambda_[std::size_t(b.first + e)] = time::element_max_eigenvalue<S, Dim>(
              gather<S>(x_, b.nodes(e)), m.elastic_moduli(), fem::lumped_mass<S, Dim>(gather<S>(X, b.nodes(e)), m.density(), 1),
              plane_stress);
        }
      });
      for (Index e = 0; e < b.size() && inverted.element < 0; ++e)
        if (!std::isfinite(element_lambda_[std::size_t(b.first + e)])) inverted = {0, b.first + e};
    });
    if (inverted.element >= 0) {
      stable_ = element_stable_ = inverted;
      stable_by_contacts_ = false;
      return;
    }
    // node totals and stiffness-weighted totals of the own shares, summed in element order
    node_mass_.assign(std::size_t(mesh_.n_nodes()), 0);
    node_demand_.assign(std::size_t(mesh_.n_nodes()), 0);
    with_blocks([&](const auto& b, const auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      for (Index e = 0; e < b.size(); ++e) {
        if (!mesh_.alive(ElementId(b.first + e))) continue;
        const auto m0 = fem::lumped_mass<S, Dim>(gather<S>(X, b.nodes(e)), materials_[bs.material[std::size_t(e)]].density(), 1);
        for (int a = 0; a < S::n_nodes; ++a) {
          node_mass_[std::size_t(b.nodes(e)[a])] += m0[a];
          node_demand_[std::size_t(b.nodes(e)[a])] += element_lambda_[std::size_t(b.first + e)] * m0[a];
        }
      }
    });
    time::StableStep best;
    with_blocks([&](const auto& b, const auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      const auto parts = parallel::map_chunks<time::StableStep>(b.size(), options_.threads, [&](Index lo, Index hi) {
        time::StableStep st;
        for (Index e = lo; e < hi; ++e) {
          const ElementId id(b.first + e);
          if (!mesh_.alive(id)) continue;
          const MaterialModel& mat = materials_[bs.material[std::size_t(e)]];
          auto m = fem::lumped_mass<S, Dim>(gather<S>(X, b.nodes(e)), mat.density(), 1);
          const Real lambda0 = element_lambda_[std::size_t(id.value)];
          for (int a = 0; a < S::n_nodes; ++a) {
            const std::size_t i = std::size_t(b.nodes(e)[a]);
            m[a] = node_mass_[i] * lambda0 * m[a] / node_demand_[i];
          }
          const Real lmax = time::element_max_eigenvalue<S, Dim>(gather<S>(x_, b.nodes(e)), mat.elastic_moduli(), m, plane_stress);
          const Real dt = 2 / std::sqrt(lmax);
          if (dt < st.dt) st = {dt, id.value};
        }
        return st;
      });
      for (const auto& p : parts) best = time::min_step(best, p);
    });
    best.dt *= damping_time_step_factor();
    element_stable_ = best;
    combine_contact_bound();
  }

  Real damping_time_step_factor() const {
    if constexpr (is_shipped_damping<Damp>)
      return std::visit([](const auto& d) { return static_cast<Real>(d.time_step_factor()); }, damping_);
    else
      return static_cast<Real>(damping_.time_step_factor());
  }

  /// The automatic step follows the bound (an unbounded one — nothing left to move — keeps the
  /// last step, so that no output shows an infinite step); then the fixed step is checked.
  void follow_stable_step() {
    if (automatic_dt_ && std::isfinite(stable_.dt)) dt_ = std::min(safety_ * stable_.dt, collision_dt_);
    check_time_step();
  }

  void check_time_step() const {
    if (stable_by_contacts_) {
      if (!automatic_dt_ && checks_.enforce_stable_step && fixed_dt_ > stable_.dt)
        throw NumericalError(
            fmt::format("step {}", step_),
            fmt::format("the time step {:.6g} s exceeds the stable step bound {:.6g} s set by {}", fixed_dt_, stable_.dt,
                        stable_step_cause()),
            fmt::format("use dt = \"auto\" (safety × the bound), or a step below {:.6g} s; the bound is "
                        "2/√(Σ k/m) over each particle's candidate contacts: stiffer contacts or lighter "
                        "particles lower it",
                        stable_.dt));
      return;
    }
    if (stable_.element < 0) return;  // no element: nothing bounds the step
    if (stable_.dt <= 0)
      throw NumericalError(fmt::format("step {}", step_), mesh_.describe(ElementId(stable_.element)) + " is inverted",
                           "reduce the time step or the loading rate; a collapsed element cannot continue");
    if (!automatic_dt_ && checks_.enforce_stable_step && fixed_dt_ > stable_.dt)
      throw NumericalError(
          fmt::format("step {}", step_),
          fmt::format("the time step {:.6g} s exceeds the stable step bound {:.6g} s set by {}", fixed_dt_, stable_.dt,
                      mesh_.describe(ElementId(stable_.element))),
          fmt::format("use dt = \"auto\" (safety × the bound), or a step below {:.6g} s; a sliver element "
                      "lowers the bound: remesh it",
                      stable_.dt));
  }

  void run_checks(const fem::ElementPassResult& pass, bool ledger_due) {
    if (!std::isfinite(ledger_.kinetic) || (ledger_due && !std::isfinite(ledger_.strain))) {
      Index bad = -1;
      for (std::size_t d = 0; d < v_.size() && bad < 0; ++d)
        if (!std::isfinite(v_[d]) || !std::isfinite(x_[d])) bad = Index(d / Dim);
      std::string where = bad >= 0 ? " at " + mesh_.describe(NodeId(bad)) : std::string{};
      if constexpr (has_contact) {
        const auto pv = dem_.particles.velocities();
        for (std::size_t d = 0; d < pv.size() && where.empty(); ++d)
          if (!std::isfinite(pv[d])) where = fmt::format(" at particle {}", d / Dim);
      }
      throw NumericalError(fmt::format("step {} (t = {:.6g} s)", step_, time_),
                           fmt::format("a velocity became NaN or infinite{}", where),
                           fmt::format("reduce the time step (stable bound {:.6g} s) or the loading rate", stable_.dt));
    }
    if (pass.inverted >= 0)
      throw NumericalError(fmt::format("step {} (t = {:.6g} s)", step_, time_),
                           mesh_.describe(ElementId(pass.inverted)) + " turned inside out (det J ≤ 0)",
                           "the deformation is too large for the mesh: reduce the loading rate or the "
                           "time step, or let failed elements convert");
    if (ledger_due) {
      const Real scale = std::max(std::abs(ledger_.work_in()), std::abs(ledger_.stored_and_dissipated()));
      if (scale > energy_floor() && ledger_.balance_error() > checks_.energy_tolerance)
        throw NumericalError(
            fmt::format("step {} (t = {:.6g} s)", step_, time_),
            fmt::format("the energy balance error is {:.3g} (work in {:.6g} J, stored + dissipated {:.6g} J, "
                        "tolerance {:.3g}): the integration is unstable",
                        ledger_.balance_error(), ledger_.work_in(), ledger_.stored_and_dissipated(),
                        checks_.energy_tolerance),
            fmt::format("reduce the time step: Δt = {:.6g} s, stable bound {:.6g} s set by {}", dt_, stable_.dt,
                        stable_step_cause()));
    }
  }

  /// Energies below this are round-off: the balance of a body strained by ~1e-7 or less.
  Real energy_floor() const {
    if (floor_ < 0) {
      Real emax = 0, volume = 0;
      for (const auto& m : materials_) emax = std::max(emax, m.elastic_moduli().young());
      with_blocks([&](const auto& b, const auto&) {
        using S = typename std::decay_t<decltype(b)>::Shape;
        for (Index e = 0; e < b.size(); ++e)
          volume += fem::element_volume<S, Dim>(gather<S>(mesh_.reference_positions(), b.nodes(e)), options_.thickness);
      });
      floor_ = 1e-14 * emax * volume;
    }
    return floor_;
  }

  bool observers_due_after_step() const {
    const Real t_next = time_ + dt_;
    for (const auto& o : observers_) {
      if (o.observer.schedule.seconds > 0 && t_next >= o.next_time - 1e-9 * o.observer.schedule.seconds) return true;
      if (o.observer.schedule.steps > 0 && step_ + 1 >= o.next_step) return true;
    }
    return false;
  }

  void observe_due(bool initial) {
    for (auto& o : observers_) {
      const Schedule& s = o.observer.schedule;
      bool due = false;
      if (s.seconds > 0 && time_ >= o.next_time - 1e-9 * s.seconds) {
        due = true;
        while (o.next_time <= time_ + 1e-9 * s.seconds) o.next_time += s.seconds;
      }
      if (s.steps > 0 && step_ >= o.next_step) {
        due = true;
        o.next_step = step_ + s.steps;
      }
      if (initial && (s.seconds > 0 || s.steps > 0)) due = true;
      if (due && o.observer.observe) o.observer.observe(*this);
    }
  }

  Mesh<Dim> mesh_;
  Options options_;
  std::vector<MaterialModel> materials_;
  std::vector<std::uint16_t> element_material_;
  typename StatesOf<typename Mesh<Dim>::Shapes>::type blocks_;
  std::vector<Real> x_, u_, v_, f_int_, f_ext_, f_gravity_, mass_, inv_mass_;
  std::vector<std::int32_t> node_elements_;  ///< alive elements at each node
  std::vector<Real> weight_mass_;            ///< the part of mass_ that gravity pulls (set_weightless())
  std::vector<std::uint8_t> weightless_;     ///< per element: gravity does not act on it
  std::vector<Real> element_forces_;
  fem::ForceGather gather_;
  BoundaryConditions<Dim> bcs_;
  DampingModel damping_{};
  std::vector<std::pair<std::string, Voigt<Dim>>> initial_stress_;
  std::function<Vec<Dim>(const Vec<Dim>&)> initial_velocity_;
  bool automatic_dt_ = true;
  Real safety_ = 0.5, fixed_dt_ = 0;
  NumericalChecks checks_;
  time::StableStep stable_, element_stable_;
  bool stable_by_contacts_ = false;
  Index stable_particle_ = -1, stable_node_ = -1;  ///< whose contacts set the bound (stable_by_contacts_)
  Real collision_dt_ = infinity;  ///< the step that resolves the fastest collision (contact_detector().collision_step())
  bool damp_particles_ = true;
  [[no_unique_address]] detail::DemSlot<Dim, Law, has_contact> dem_;
  std::vector<Real> element_lambda_, node_mass_, node_demand_;  // scratch of update_stable_step()
  Index n_reached_limit_ = 0, n_removed_ = 0, n_limited_ = 0, n_alive_ = 0;
  std::vector<ConversionEvent<Dim>> conversions_;
  std::vector<Index> reached_at_rest_;  ///< elements whose initial stress took them to their limit
  /// A converted element's last nodal forces, being released (set_release_time()).
  struct StressRelease {
    Real start = 0;            ///< the conversion's time
    Real scale = 1;            ///< the share of `force` now in f_int (on the nodes that have mass)
    std::vector<Index> nodes;  ///< the element's nodes
    std::vector<Real> force;   ///< node × Dim: its internal force when it converted
    template <class Archive>
    void serialize(Archive& ar) {
      ar(start, scale, nodes, force);
    }
  };
  std::vector<StressRelease> releases_;
  Real release_time_ = 0;
  std::vector<ParticleSeed<Dim>> seeds_;  // scratch of create_particles()
  std::vector<InheritedParticle<Dim>> made_;
  StepProfile profile_;
  InitialOverlap initial_overlap_;
  EnergyLedger ledger_, checked_ledger_;  ///< checked: as of the last step that passed the checks
  bool failed_ = false;
  Index ledger_step_ = 0, checked_ledger_step_ = 0;
  bool force_ledger_ = false;
  bool prepared_ = false;
  Real time_ = 0, dt_ = 0, dt_prev_ = 0;
  Index step_ = 0;
  mutable Real floor_ = -1;
  std::vector<ObserverState> observers_;
};

}  // namespace femdem
