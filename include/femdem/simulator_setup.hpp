#pragma once
/// \file simulator_setup.hpp
/// Simulator members, defined out of the class (simulator.hpp includes this file at its end): the
/// set-up that needs more than a line, prepare() — materials checked, the parts allocated,
/// masses, initial conditions and forces, the ledger's start, the step bound — and checkpoints.
#include "femdem/simulator.hpp"

namespace femdem {

#define FEMDEM_SIMULATOR_MEMBER \
  template <int Dim, class M, class ContactLaw, class ConversionRule, class DampingPolicy>
#define FEMDEM_SIMULATOR Simulator<Dim, M, ContactLaw, ConversionRule, DampingPolicy>

FEMDEM_SIMULATOR_MEMBER
FEMDEM_SIMULATOR::Simulator(Mesh<Dim> mesh, Options options)
    : mesh_(std::move(mesh)), options_(normalised(std::move(options))),
      solid_(mesh_, {options_.plane, options_.thickness, options_.threads, options_.hourglass}) {
  if (!(options_.thickness > 0) || !std::isfinite(options_.thickness))
    throw InputError("Simulator options", fmt::format("thickness must be positive (got {})", options_.thickness),
                     "give the out-of-plane thickness of the 2D model in m");
  if (!options_.gravity.allFinite())
    throw InputError("Simulator options", "gravity is not finite", "give gravity in m/s^2");
  for (auto a : mesh_.alive_flags()) n_alive_ += a;
  if constexpr (has_contact) {
    dem_.particles = ParticleSet<Dim>(options_.thickness);
    dem_.face_contact = face_contact_by_default(mesh_.n_elements() > 0, mesh_.n_crack_faces() > 0, ConversionRule::removes_elements);
  }
  if constexpr (std::is_same_v<M, NoMaterial>)
    if (mesh_.n_elements() > 0)
      throw InputError("Simulator<Dim, NoMaterial>", fmt::format("the mesh has {} elements and no material for them", mesh_.n_elements()),
                       "give the Simulator a Material (LinearElastic, MohrCoulombSoftening) for a mesh with elements; "
                       "NoMaterial (ParticleSimulator) is for particles only");
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::set_contact_law(const Law& law, Real skin) requires has_contact_law<ContactLaw> {
  require_not_started("set_contact_law");
  dem_.detector.emplace(law, options_.thickness, skin);
  dem_.detector->set_threads(options_.threads);
  for (const auto& w : dem_.walls) dem_.detector->add_wall(w);
  if (dem_.face_contact) dem_.faces.emplace(options_.thickness).set_threads(options_.threads);
  dem_.detector->set_steps_per_collision(dem_.steps_per_collision);
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::set_steps_per_collision(Real n) requires has_contact_law<ContactLaw> {
  require_not_started("set_steps_per_collision");
  if (!std::isfinite(n))
    throw InputError("set_steps_per_collision", "the number of steps is not finite", "give e.g. 20, 0 or -1 (the default)");
  dem_.steps_per_collision = n;
  if (dem_.detector) dem_.detector->set_steps_per_collision(n);
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::set_face_contact(bool on) requires has_contact_law<ContactLaw> {
  require_not_started("set_face_contact");
  dem_.face_contact = on;
  if (!on) dem_.faces.reset();
  else if (dem_.detector && !dem_.faces) dem_.faces.emplace(options_.thickness).set_threads(options_.threads);
}

FEMDEM_SIMULATOR_MEMBER
Index FEMDEM_SIMULATOR::add_wall(const Vec<Dim>& point, const Vec<Dim>& normal) requires has_contact_law<ContactLaw> {
  dem_.walls.emplace_back(point, normal);
  if (dem_.detector) dem_.detector->add_wall(dem_.walls.back());
  return Index(dem_.walls.size()) - 1;
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::set_initial_stress(std::string_view group, const Voigt<Dim>& stress) {
  require_not_started("set_initial_stress");
  if (!stress.allFinite())
    throw InputError(fmt::format("initial stress of group '{}'", group), "a component is not finite",
                     "give the stress components in Pa");
  (void)mesh_.group(group);
  initial_stress_.emplace_back(std::string(group), stress);
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::set_time_step(Real dt) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw InputError("time step", fmt::format("Δt must be positive (got {})", dt), "or use the automatic step");
  automatic_dt_ = false;
  fixed_dt_ = dt;
  if (prepared_) {
    dt_ = dt;
    check_time_step();
  }
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::use_automatic_time_step(Real safety) {
  if (!(safety > 0 && safety <= 1))
    throw InputError("time step", fmt::format("the safety factor must lie in (0, 1] (got {})", safety),
                     "0.5 is a robust choice; up to 0.9 for elastic runs");
  automatic_dt_ = true;
  safety_ = safety;
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::set_release_time(Real seconds) requires ConversionRule::removes_elements {
  require_not_started("set_release_time");
  if (!(seconds >= 0) || !std::isfinite(seconds))
    throw InputError("set_release_time", fmt::format("the release time must be 0 or positive (got {})", seconds),
                     "give seconds, e.g. a few hundred stable steps; 0 releases at once");
  converter_.release_time = seconds;
}

// -------------------------------------------------------------------------- stepping --------

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::prepare() {
  if (prepared_) return;
  prepare_model();
  observe(Observation::initial);
  check_time_step();  // after the initial observation: the outputs show the state that failed
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::prepare_model() {
  solid_.check_materials(mesh_);
  bcs_.resolve(mesh_);
  nodes_.reset(mesh_.reference_positions());
  if (options_.ranks && options_.ranks->distributed() && mesh_.n_elements() > 0)
    solid_.distribute(*options_.ranks, partition_elements(mesh_, options_.ranks->size()));
  if constexpr (has_contact)
    if (options_.ranks && options_.ranks->distributed() && dem_.detector) {
      // the contact lists' queries on shares of the particles and boundary nodes (the same lists)
      dem_.detector->set_ranks(options_.ranks);
      if (dem_.faces) dem_.faces->set_ranks(options_.ranks);
    }
  solid_.allocate(mesh_);
  solid_.add_masses(mesh_, nodes_);
  for (Index i = 0; i < mesh_.n_nodes(); ++i)
    for (int k = 0; k < Dim; ++k) {
      const Real m = nodes_.mass[std::size_t(i)];
      nodes_.inv_mass[std::size_t(i) * Dim + k] = m > 0 ? 1 / m : 0;  // a node of no element stays put
      nodes_.f_gravity[std::size_t(i) * Dim + k] = nodes_.weight_mass[std::size_t(i)] * options_.gravity[k];
    }
  bcs_.constrain_inverse_mass(nodes_.inv_mass.data());
  apply_initial_conditions();
  refresh_external_forces(0);
  const Real initial_strain = strain_energy_now();
  internal_forces_at_rest();
  ledger_.kinetic = nodes_.kinetic_energy();
  ledger_.strain = strain_energy_now();
  // an initial stress beyond the strength yields at once (zero strain): what it releases is dissipated
  ledger_.plastic = initial_strain - ledger_.strain;
  if constexpr (has_contact) {
    if (!dem_.detector)
      throw InputError("Simulator", "the contact slot has no law",
                       "call set_contact_law(...) before the first step ([contact] in a scene)");
    if (mesh_.n_elements() > 0) dem_.boundary.rebuild(mesh_, options_.threads);
    dem_.node_force.assign(nodes_.x.size(), 0);
    ledger_.contact = contact_pass(0, 0).stored_energy;
    ledger_.kinetic += particle_kinetic_energy();
    initial_overlap_ = contact::measure_initial_overlap<Dim>(*dem_.detector, dem_.particles.radius(), options_.thickness);
  }
  ledger_.initial = ledger_.kinetic + initial_strain + ledger_.contact;
  booked_ = ledger_;  // (the start, on every rank alike; the nodes' and elements' sums join when evaluated)
  watch_nodes();
  update_stable_step();
  dt_ = automatic_dt_ ? std::min(safety_ * bound_.dt(), bound_.collision_step()) : fixed_dt_;
  prepared_ = true;
  observers_.restart();
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::apply_initial_conditions() {
  for (const auto& entry : initial_stress_)  // (no structured binding: clang 14 cannot capture one)
    solid_.set_stress(mesh_, mesh_.group(entry.first), entry.second);
  if (initial_velocity_)
    for (Index i = 0; i < mesh_.n_nodes(); ++i) {
      const Vec<Dim> v = initial_velocity_(mesh_.reference_position(NodeId(i)));
      for (int k = 0; k < Dim; ++k) nodes_.v[std::size_t(i) * Dim + k] = v[k];
    }
  // constrained dofs start at their prescribed velocity
  for (Index i = 0; i < mesh_.n_nodes(); ++i)
    for (int k = 0; k < Dim; ++k)
      if (bcs_.constrained(NodeId(i), k))
        nodes_.v[std::size_t(i) * Dim + k] = bcs_.prescribed_velocity(NodeId(i), k, 0, mesh_.reference_position(NodeId(i)));
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::internal_forces_at_rest() {
  std::fill(nodes_.f_int.begin(), nodes_.f_int.end(), 0);
  auto r = solid_.template element_pass<false>(mesh_, nodes_, 0);
  if (solid_.ranks().distributed()) nodes_whole_ = false;  // (a rank completes the forces of the nodes it updates)
  if (r.inverted >= 0)
    throw InputError(mesh_.describe(ElementId(r.inverted)), "is inverted in the initial configuration",
                     "check the node order of the element");
  converter_.reached_at_rest = std::move(r.reached_limit);
}

FEMDEM_SIMULATOR_MEMBER
std::string FEMDEM_SIMULATOR::save_checkpoint(const CheckpointLabels& labels) const {
  if (!prepared_)
    throw InputError("save_checkpoint", "called before the run started", "call prepare() or step() first");
  // (ranks: every rank calls it — the elements' states come from their owners — and gets the
  // whole state; one of them writes it)
  const_cast<Simulator&>(*this).solid_.share_all_states(mesh_);
  const_cast<Simulator&>(*this).share_node_states();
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

FEMDEM_SIMULATOR_MEMBER
CheckpointHeader FEMDEM_SIMULATOR::restore_checkpoint(std::string_view bytes, const std::string& source,
                                                      const CheckpointLabels& expected) {
  require_not_started("restore_checkpoint");
  const CheckpointContents c = check_checkpoint(bytes, source, expected);
  prepare_model();
  CheckpointReader r(c.payload, source);
  serialize(r);
  r.expect_end();
  solid_.fit_force_buffer(mesh_);  // (for this run's threads and ranks and the restored topology)
  nodes_whole_ = true;             // (every rank restored every node)
  watch_nodes();
  return c.header;
}

FEMDEM_SIMULATOR_MEMBER
CheckpointContents FEMDEM_SIMULATOR::check_checkpoint(std::string_view bytes, const std::string& source,
                                                      const CheckpointLabels& expected) {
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

FEMDEM_SIMULATOR_MEMBER
template <class Archive>
void FEMDEM_SIMULATOR::serialize(Archive& ar) {
  mesh_.serialize_state(ar);
  ar(solid_, nodes_);  // (NodeSet checks its sizes against those it was allocated with, the mesh's)
  bcs_.serialize_state(ar);
  ar(bound_);
  if constexpr (has_contact) {
    ar(dem_.particles, *dem_.detector, dem_.boundary, dem_.node_force);
    std::uint8_t has_faces = dem_.faces.has_value();
    ar(has_faces);
    if constexpr (Archive::loading)
      if (has_faces != std::uint8_t(dem_.faces.has_value()))
        ar.fail(has_faces ? "it holds face contacts, which this model does not enable"
                          : "it holds no face contacts, which this model enables");
    if (dem_.faces) ar(*dem_.faces, dem_.node_lambda);
    if constexpr (Archive::loading) ar.expect_size("contact node forces", dem_.node_force.size(), nodes_.x.size());
  }
  ar(converter_, n_alive_, profile_, initial_overlap_, ledger_, checked_ledger_, failed_, ledger_step_,
     checked_ledger_step_, force_ledger_, time_, dt_, dt_prev_, step_, floor_, observers_);
  // the ledger's running sums: the ranks' exact parts travel as their total, which the first
  // rank takes on restoring (any number of ranks: the total is what one process holds)
  const parallel::Communicator& comm = solid_.ranks().communicator();
  std::array<ExactSum, 2> running{plastic_here_, start_up_here_};
  if constexpr (!Archive::loading) running = parallel::exact_total_over_ranks<2>(comm, running);
  ar(booked_, running);
  if constexpr (Archive::loading) {
    if (comm.rank() != 0) running = {};
    plastic_here_ = running[0], start_up_here_ = running[1];
  }
  // the elements' parts on ranks (balanced by measured load since the start) and what the
  // balance measured: a restart on as many ranks takes the parts, one on another number parts
  // afresh — the bits are the same either way
  const fem::ElementRanks& ranks = solid_.ranks();
  std::int32_t parts_ranks = ranks.distributed() ? ranks.communicator().size() : 1;
  std::vector<int> parts = Archive::loading || !ranks.distributed() ? std::vector<int>{} : ranks.parts();
  ar(parts_ranks, parts, n_balances_, state_digests_, yield_fit_);
  if constexpr (Archive::loading) {
    if (ranks.distributed() && parts_ranks == ranks.communicator().size() && parts.size() == std::size_t(mesh_.n_elements())) {
      for (int q : parts)
        if (q < 0 || q >= parts_ranks) ar.fail(fmt::format("an element's part is {}, not one of its {} ranks", q, parts_ranks));
      solid_.distribute(ranks.communicator(), std::move(parts));  // (restore_checkpoint() fits the buffer and the exchange)
    }
  }
}

#undef FEMDEM_SIMULATOR
#undef FEMDEM_SIMULATOR_MEMBER

}  // namespace femdem
