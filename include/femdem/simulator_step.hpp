#pragma once
/// \file simulator_step.hpp
/// Simulator members, defined out of the class (simulator.hpp includes this file at its end): the
/// step, which reads as the design's diagram — the parts do the work (NodeSet, Solid,
/// ContactDetector, Converter, StableStepBound, ObserverList), the Simulator sequences them and
/// books the energy ledger — and conversion, which changes the mesh, the nodes and the particles.
#include "femdem/simulator.hpp"

namespace femdem {

#define FEMDEM_SIMULATOR_MEMBER \
  template <int Dim, class M, class ContactLaw, class ConversionRule, class DampingPolicy>
#define FEMDEM_SIMULATOR Simulator<Dim, M, ContactLaw, ConversionRule, DampingPolicy>

// ------------------------------------------------------------------------ conversion --------

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::convert_elements(const std::vector<ElementId>& elements) requires ConversionRule::removes_elements {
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

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::run_until(Real t_end) {
  prepare();
  while (time_ < t_end * (1 - 1e-12)) {
    if (time_ + dt_ >= t_end * (1 - 1e-12)) force_ledger_ = true;
    step();
  }
}

FEMDEM_SIMULATOR_MEMBER
contact::ContactPassResult FEMDEM_SIMULATOR::contact_pass(Real dt, Real dt_velocity, bool with_stored_energy) requires has_contact_law<ContactLaw> {
  std::fill(dem_.node_force.begin(), dem_.node_force.end(), 0);
  const NodeView nodes = contact_nodes();
  // the lists, the particles' pass, the face contacts' pass; their energies summed in that order
  auto r = update_contact_lists();
  const auto particles = dem_.detector->compute_forces(dem_.particles, dem_.boundary, nodes, {dt, dt_velocity < 0 ? dt : dt_velocity, with_stored_energy});
  if (dem_.faces) dem_.faces->compute(dem_.detector->law(), dem_.boundary, nodes, particles.clock, r);
  particles.add_to(r);
  for (std::size_t d = 0; d < dem_.node_force.size(); ++d) nodes_.f_int[d] -= dem_.node_force[d];
  return r;
}

FEMDEM_SIMULATOR_MEMBER
contact::ContactPassResult FEMDEM_SIMULATOR::update_contact_lists() requires has_contact_law<ContactLaw> {
  const NodeView nodes = contact_nodes();
  auto r = dem_.detector->update_lists(dem_.particles, dem_.boundary, nodes);
  if (dem_.faces && dem_.faces->update_lists(dem_.detector->law(), dem_.boundary, nodes)) r.rebuilt = true;
  if (dem_.faces && r.rebuilt) {  // the stable-step shares of both kinds of contact
    dem_.node_lambda = dem_.detector->node_lambda();
    const auto& faces = dem_.faces->node_lambda();
    dem_.node_lambda.resize(std::max(dem_.node_lambda.size(), faces.size()), 0);
    for (std::size_t n = 0; n < faces.size(); ++n) dem_.node_lambda[n] += faces[n];
  }
  return r;
}

FEMDEM_SIMULATOR_MEMBER
std::optional<time::ContactStiffness> FEMDEM_SIMULATOR::contact_stiffness() const {
  if constexpr (has_contact)
    if (dem_.detector)
      return time::ContactStiffness{dem_.detector->particle_lambda(), dem_.detector->stiffest_particle(),
                                    dem_.faces ? std::span<const Real>(dem_.node_lambda)
                                               : std::span<const Real>(dem_.detector->node_lambda()),
                                    dem_.detector->collision_step(),
                                    dem_.detector->dashpot_factor()};
  return std::nullopt;
}

FEMDEM_SIMULATOR_MEMBER
Real FEMDEM_SIMULATOR::damping_time_step_factor() const {
  if constexpr (is_shipped_damping<Damp>)
    return std::visit([](const auto& d) { return static_cast<Real>(d.time_step_factor()); }, damping_);
  else
    return static_cast<Real>(damping_.time_step_factor());
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::refresh_external_forces(Real t) {
  nodes_.f_ext = nodes_.f_gravity;
  bcs_.add_surface_loads(t, nodes_.x.data(), options_.thickness, nodes_.f_ext.data());
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::update_stable_step() {
  // on ranks the bound computes an equal count of elements on each, not its own part's: the
  // positions of the other parts' nodes come first (a conversion has shared every node already)
  const fem::ElementRanks& ranks = solid_.ranks();
  if (ranks.distributed() && !nodes_whole_) {
    const std::array<Real*, 1> positions{nodes_.x.data()};
    ranks.template share_whole_nodes<Dim>(positions);
  }
  const auto c = contact_stiffness();
  bound_.evaluate(mesh_, solid_, nodes_.x, damping_time_step_factor(), c ? &*c : nullptr);
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::combine_contact_bound() {
  const auto c = contact_stiffness();
  bound_.combine(mesh_, damping_time_step_factor(), c ? &*c : nullptr);
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::follow_stable_step() {
  if (automatic_dt_ && std::isfinite(bound_.dt())) dt_ = std::min(safety_ * bound_.dt(), bound_.collision_step());
  check_time_step();
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::check_time_step() const {
  bound_.check(mesh_, particle_set(), automatic_dt_, fixed_dt_, checks_.enforce_stable_step, step_);
}

FEMDEM_SIMULATOR_MEMBER
Real FEMDEM_SIMULATOR::energy_floor() const {
  if (floor_ < 0) floor_ = solid_.energy_floor(mesh_);
  return floor_;
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::step() {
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
  const bool ledger_due = force_ledger_ || observers_.due_after_step(time_, dt_, step_) ||
                          (checks_.energy_interval > 0 && (step_ + 1) % checks_.energy_interval == 0);
  force_ledger_ = false;
  // (this rank's elements': the ranks' are added when the ledger is evaluated, below)
  const ExactSum strain_before = ledger_due ? solid_.strain_energy_here(mesh_, nodes_.x) : ExactSum{};
  const ExactSum hourglass_before = ledger_due ? solid_.hourglass_energy_here(mesh_) : ExactSum{};
  const Real dt_v = 0.5 * (dt_prev_ + dt_);
  NodeSet<Dim>& n = nodes_;
  // on ranks each rank updates its part of the nodes and books the works of those it counts,
  // node by node (NodeSet::work_external …: the ledger sums them when due); the kinetic energy
  // of its nodes travels with the element pass's forces, for the checks
  const fem::ElementRanks& ranks = solid_.ranks();
  const std::uint8_t* counted = ranks.distributed() ? ranks.counted() : nullptr;
  if (bcs_.has_loads()) refresh_external_forces(time_);
  // the released forces act on the nodes like a vanishing element: their work Δt F·v^n, with
  // v^n = ½(v^{n-½} + v^{n+½}), leaves through the conversion term, as the element's strain
  // energy did (the first half with v^{n-½}: before the supports set theirs)
  converter_.book_release_work(n.v, 0.5 * dt_v, n.work_released.data(), counted);
  bcs_.apply_constraints(time_ + 0.5 * dt_, dt_v, n.mass.data(), mesh_.reference_positions().data(), n.f_ext.data(),
                         n.f_int.data(), n.v.data(), counted, n.work_external.data());
  // the first step starts the velocities with half a step: record what it needs (below)
  std::optional<StartUp> start_up;
  if (step_ == 0) start_up = record_start_up();
  const NodeView na = n.view();
  const time::NodeWorks works{n.work_external.data(), n.work_internal.data(), n.work_damping.data()};
  auto update = [&](const auto& damping) {
    if (!counted) return time::update_nodes<Dim>(mesh_.n_nodes(), na, dt_v, dt_, damping, options_.threads, works);
    time::update_nodes<Dim>(ranks.uncounted_nodes(), na, dt_v, dt_, damping, options_.threads, works);
    return time::update_nodes<Dim>(ranks.counted_nodes(), na, dt_v, dt_, damping, options_.threads, works);
  };
  time::NodeStepSums sums;
  if constexpr (is_shipped_damping<Damp>)
    sums = std::visit(update, damping_);
  else
    sums = update(damping_);
  if (counted) nodes_whole_ = false;
  converter_.book_release_work(n.v, 0.5 * dt_v, n.work_released.data(), counted);  // (the second half: v^{n+½})
  dem::ParticleStepSums ps;
  if constexpr (has_contact) {
    lap(profile_.fem);
    if (!damp_particles_)
      ps = dem::update_particles<Dim>(dem_.particles, options_.gravity, dt_v, dt_, NoDamping{}, options_.threads);
    else if constexpr (is_shipped_damping<Damp>)
      ps = std::visit([&](const auto& d) { return dem::update_particles<Dim>(dem_.particles, options_.gravity, dt_v, dt_, d, options_.threads); },
                      damping_);
    else
      ps = dem::update_particles<Dim>(dem_.particles, options_.gravity, dt_v, dt_, damping_, options_.threads);
    lap(profile_.particles);
  }
  std::array<Real, fem::ElementRanks::n_node_values> node_sums{sums.kinetic};
  auto pass = ledger_due ? solid_.template element_pass<true>(mesh_, n, dt_, node_sums)
                         : solid_.template element_pass<false>(mesh_, n, dt_, node_sums);  // (on ranks: node_sums over them)
  if (start_up) {
    start_up_here_ += start_up_node_offset(*start_up);
    booked_.initial -= start_up_particle_offset(*start_up);
  }
  plastic_here_ += pass.plastic_work;
  booked_.external_work += ps.gravity_work;
  booked_.damping += ps.damping_work;
  const Real kinetic = node_sums[0] + ps.kinetic;  // (what every rank's check reads: the ledger's is exact)
  bool contacts_rebuilt = false;
  lap(profile_.fem);
  if constexpr (has_contact) {
    const double built_before = dem_.detector->build_seconds();
    const auto cp = contact_pass(dt_, dt_v, ledger_due);
    const double built = dem_.detector->build_seconds() - built_before;
    profile_.contact_detection += built;
    lap(profile_.contact_forces);
    profile_.contact_forces -= built;
    if (ledger_due) booked_.contact = cp.stored_energy;  // like the strain energy: sampled
    booked_.friction += cp.slip_work + cp.damping_work;
    contacts_rebuilt = cp.rebuilt;
  }
  if (ledger_due) {
    evaluate_ledger(strain_before, hourglass_before, pass, ps.kinetic);
    ledger_step_ = step_ + 1;
  }
  if (!converter_.releases.empty()) converter_.apply_releases(time_ + dt_, n.mass, n.f_int);
  time_ += dt_;
  ++step_;
  dt_prev_ = dt_;
  try {
    run_checks(pass, ledger_due, kinetic);
  } catch (...) {
    failed_ = true;  // the state may hold NaN now: energy() reports the last checked ledger
    throw;
  }
  checked_ledger_ = ledger_;
  checked_ledger_step_ = ledger_step_;
  lap(profile_.fem);
  if constexpr (!MaterialModel::is_elastic) {
    auto& reached_at_rest = converter_.reached_at_rest;
    if (!reached_at_rest.empty()) {  // (ascending, disjoint from this step's: they had reached it before)
      auto& ids = pass.reached_limit;
      ids.insert(ids.begin(), reached_at_rest.begin(), reached_at_rest.end());
      std::inplace_merge(ids.begin(), ids.begin() + std::ptrdiff_t(reached_at_rest.size()), ids.end());
      reached_at_rest.clear();
    }
    converter_.n_reached_limit += Index(pass.reached_limit.size());
    if constexpr (ConversionRule::removes_elements)
      if (!pass.reached_limit.empty()) remove_elements(pass.reached_limit);  // times itself
    mark = Clock::now();
  }
  balance_ranks();
  if (checks_.time_step_interval > 0 && step_ % checks_.time_step_interval == 0) {
    update_stable_step();
    follow_stable_step();
  } else if (contacts_rebuilt) {  // new candidates: the contact part of the bound changes
    combine_contact_bound();
    follow_stable_step();
  }
  lap(profile_.time_step);
  observe(Observation::after_step);
  lap(profile_.output);
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::observe(Observation when) {
  auto call = [&](bool first_rank) {
    if (when == Observation::finish) {
      observers_.finish(*this, first_rank);
    } else {
      observers_.observe_due(*this, time_, step_, when == Observation::initial, first_rank);
    }
  };
  const fem::ElementRanks& ranks = solid_.ranks();
  if (!ranks.distributed()) return call(true);
  const bool initial = when == Observation::initial;
  if (when != Observation::finish && !observers_.due_now(time_, step_, initial)) return;
  share_node_states();
  if (when == Observation::finish || observers_.due_now(time_, step_, initial, true)) solid_.share_all_states(mesh_);
  // the first rank observes (the others call only the every-rank observers and move the
  // schedules on); a failure on any rank ends every rank
  parallel::agree_on_failure(ranks.communicator(), [&] { call(ranks.rank() == 0); });
}

/// prepare() without the initial observation and step check (what a restore builds on).

FEMDEM_SIMULATOR_MEMBER
auto FEMDEM_SIMULATOR::record_start_up() const -> StartUp {
  StartUp s{nodes_.f_int, nodes_.v, {}, {}, {}, {}};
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

FEMDEM_SIMULATOR_MEMBER
ExactSum FEMDEM_SIMULATOR::start_up_node_offset(const StartUp& s) const {
  ExactSum sum;
  auto add = [&](Index i) {
    for (int k = 0; k < Dim; ++k) {
      const std::size_t d = std::size_t(i) * Dim + k;
      sum += 0.25 * dt_ * (s.internal_force[d] * (nodes_.v[d] - s.velocity[d]));
    }
  };
  if (solid_.ranks().distributed())
    for (Index i : solid_.ranks().counted_nodes()) add(i);
  else
    for (Index i = 0; i < mesh_.n_nodes(); ++i) add(i);
  return sum;
}

FEMDEM_SIMULATOR_MEMBER
Real FEMDEM_SIMULATOR::start_up_particle_offset(const StartUp& s) const {
  Real sum = 0;
  if constexpr (has_contact) {
    const auto& p = dem_.particles;
    const auto v = p.velocities(), w = p.angular_velocities();
    for (std::size_t d = 0; d < s.particle_force.size(); ++d) sum += s.particle_force[d] * (v[d] - s.particle_velocity[d]);
    for (std::size_t d = 0; d < s.moment.size(); ++d) sum += s.moment[d] * (w[d] - s.angular_velocity[d]);
  }
  return 0.25 * dt_ * sum;
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::evaluate_ledger(const ExactSum& strain_before, const ExactSum& hourglass_before,
                                       const fem::ElementPassResult& pass, Real particle_kinetic) {
  // the nodes this rank counts (every node once over the ranks): their works since the start
  // and their kinetic energy now, each node's term added exactly
  enum : std::size_t { external, internal, damping, released, kinetic, strain0, strain1, shadow, hourglass0, hourglass1,
                       hourglass_shadow, plastic, start_up, n_sums };
  std::array<ExactSum, n_sums> here;
  const NodeSet<Dim>& n = nodes_;
  auto add = [&](Index i) {
    const std::size_t j = std::size_t(i);
    here[external] += n.work_external[j], here[internal] += n.work_internal[j];
    here[damping] += n.work_damping[j], here[released] += n.work_released[j];
    Real v2 = 0;
    for (int k = 0; k < Dim; ++k) v2 += n.v[j * Dim + k] * n.v[j * Dim + k];
    here[kinetic] += n.mass[j] * v2;
  };
  if (solid_.ranks().distributed())
    for (Index i : solid_.ranks().counted_nodes()) add(i);
  else
    for (Index i = 0; i < mesh_.n_nodes(); ++i) add(i);
  here[strain0] = strain_before, here[strain1] = pass.strain_energy, here[shadow] = pass.shadow;
  here[hourglass0] = hourglass_before, here[hourglass1] = pass.hourglass_energy, here[hourglass_shadow] = pass.hourglass_shadow;
  here[plastic] = plastic_here_, here[start_up] = start_up_here_;
  const auto all = parallel::exact_over_ranks<n_sums>(solid_.ranks().communicator(), here);
  ledger_ = booked_;
  ledger_.initial += all[start_up];
  ledger_.external_work += all[external];
  ledger_.internal_work = all[internal];
  ledger_.damping += all[damping];
  ledger_.conversion += all[released];
  ledger_.plastic += all[plastic];
  ledger_.kinetic = 0.5 * all[kinetic] + particle_kinetic;
  ledger_.strain = 0.5 * (all[strain0] + all[strain1]) - 0.5 * all[shadow];
  ledger_.hourglass = 0.5 * (all[hourglass0] + all[hourglass1]) - 0.5 * all[hourglass_shadow];
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::share_node_states() {
  if (!solid_.ranks().distributed() || nodes_whole_) return;
  std::vector<Real> reactions(nodes_.x.size(), 0);
  bcs_.reactions_to(reactions.data());
  const std::array<Real*, 5> fields{nodes_.x.data(), nodes_.v.data(), nodes_.u.data(), nodes_.f_int.data(), reactions.data()};
  solid_.ranks().template share_whole_nodes<Dim>(fields);
  solid_.ranks().template share_whole_nodes<1>(nodes_.works());  // (per node: the next rank to count a node goes on with its works)
  bcs_.reactions_from(reactions.data());
  nodes_whole_ = true;
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::balance_ranks() {
  const fem::ElementRanks& ranks = solid_.ranks();
  const Index every = options_.balance_interval;
  if (!ranks.distributed() || every <= 0 || step_ % every != 0 || n_alive_ == 0) return;
  // every rank decides alike: the kernels' seconds since the last check came with the last
  // pass's forces, and every rank gets every element's state
  const parallel::Communicator& comm = ranks.communicator();
  const std::size_t n = std::size_t(comm.size());
  solid_.share_all_states(mesh_);  // (the digests below; what the new owners compute from)
  // an element whose material state changed since the last check yielded (or damaged) in it,
  // and one whose stress lies on or near a surface takes its material's return each step even
  // while it stays elastic (Solid::costly_elements; without them the parts swung from rank to
  // rank as a band formed and unloaded): either costs more than the elastic path — in 3D
  // several times — and a shear band stays where it formed, so the parts weigh both by the
  // cost measured below
  std::vector<std::uint64_t> digests = solid_.state_digests(mesh_);
  const std::vector<std::uint8_t> costly = solid_.costly_elements(mesh_);
  const bool compared = digests.size() == state_digests_.size();
  std::vector<std::uint8_t> yielded(std::size_t(mesh_.n_elements()), 0);
  std::vector<double> elastic(n, 0), yielding(n, 0), seconds(n, 0), cost(n, 0), speed(n, 0);
  std::vector<Index> shape_cost(std::size_t(mesh_.n_elements()), 0);
  mesh_.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    for (Index e = 0; e < b.size(); ++e) {
      const std::size_t id = std::size_t(b.first + e);
      if (!mesh_.alive(ElementId(Index(id)))) continue;
      shape_cost[id] = element_cost<S>();
      yielded[id] = costly[id] || (compared && digests[id] != state_digests_[id]);
      (yielded[id] ? yielding : elastic)[std::size_t(ranks.owner(Index(id)))] += double(shape_cost[id]);
    }
  });
  state_digests_ = std::move(digests);
  for (std::size_t q = 0; q < n; ++q) seconds[q] = ranks.kernel_seconds_of(int(q));
  solid_.restart_kernel_seconds();  // (every rank at this step: the next check measures from here)
  for (std::size_t q = 0; q < n; ++q) yield_fit_.add(elastic[q], yielding[q], seconds[q]);
  const double yield_factor = yield_fit_.factor();
  std::vector<Index> costs(shape_cost.size(), 0);
  for (std::size_t e = 0; e < costs.size(); ++e)
    costs[e] = yielded[e] ? Index(std::lround(double(shape_cost[e]) * yield_factor)) : shape_cost[e];
  // a rank left without alive elements (its region converted) has nothing measured: it is given
  // the measured ranks' mean speed, and its time now (none) makes the imbalance that hands it
  // elements again
  double measured_speed = 0;
  int n_measured = 0;
  for (std::size_t q = 0; q < n; ++q) {
    cost[q] = elastic[q] + yield_factor * yielding[q];
    if (seconds[q] > 0 && cost[q] > 0) {
      speed[q] = cost[q] / seconds[q];
      measured_speed += speed[q];
      ++n_measured;
    }
  }
  if (n_measured == 0) return;
  measured_speed /= double(n_measured);
  double mean = 0, slowest = 0;  // of each rank's time for its elements now, at its speed
  for (std::size_t q = 0; q < n; ++q) {
    if (!(speed[q] > 0)) speed[q] = measured_speed;
    const double time = cost[q] / speed[q];
    mean += time / double(n);
    slowest = std::max(slowest, time);
  }
  if (slowest <= (1 + options_.balance_tolerance) * mean) return;
  share_node_states();
  solid_.distribute(comm, partition_elements(mesh_, int(n), nullptr, speed, costs));
  solid_.fit_force_buffer(mesh_);
  watch_nodes();
  ++n_balances_;
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::watch_nodes() {
  if (!solid_.ranks().distributed()) return;
  std::vector<std::uint8_t> watched(std::size_t(mesh_.n_nodes()), 0);
  if constexpr (has_contact)
    for (Index i : dem_.boundary.nodes()) watched[std::size_t(i)] = 1;
  for (Index i : bcs_.loaded_nodes()) watched[std::size_t(i)] = 1;
  solid_.watch_nodes(std::move(watched));
}

/// Converts elements (a rule that removes them): their mass leaves their nodes, their force
/// leaves the internal forces, their strain energy goes to the ledger's conversion term. A rule
/// that creates particles lays them out (Converter::queue_particles()); they take the removed
/// nodal mass and give it the element's linear and angular momentum; the kinetic energy they do
/// not carry goes to the conversion term too. Nodes left without elements stop (their mass and
/// momentum went with the element). Then masses, the force gather, the block skin, the contact
/// lists and the stable step follow the new topology, in this step.
FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::remove_elements(const std::vector<Index>& ids) {
  const auto started = Clock::now();
  solid_.share_states(mesh_, ids);  // (ranks: what the elements hand over comes from their owners,
  share_node_states();              // and the nodes from theirs)
  const auto& X = mesh_.reference_positions();
  NodeSet<Dim>& n = nodes_;
  const Real release_time = converter_.release_time;
  std::vector<Index> touched;
  Real removed_kinetic = 0, removed_strain = 0, removed_hourglass = 0, added_kinetic = 0;
  if constexpr (makes_particles) converter_.clear_queue();
  // what each element hands over (its last force, its mass shares, its strain energy) reads
  // only the element and its nodes' positions and velocities, which the batch does not change:
  // it is computed for the whole batch at once, on the threads; the nodes, the ledger and the
  // queue then take it in id order, as one element after another
  struct Leaving {
    std::array<Real, 8 * Dim> force{};  // Dim × n_nodes, by columns
    std::array<Real, 8> share{};
    Real strain = 0, hourglass = 0;
  };
  std::vector<Leaving> leaving(ids.size());
  parallel::for_chunks(Index(ids.size()), options_.threads, [&](Index lo, Index hi) {
    for (Index q = lo; q < hi; ++q)
      solid_.with_element(mesh_, ElementId(ids[std::size_t(q)]), [&](const auto& b, const auto& bs, Index local) {
        using S = typename std::decay_t<decltype(b)>::Shape;
        static_assert(S::n_nodes <= 8, "remove_elements: an element of more than 8 nodes needs a larger Leaving record");
        Leaving& out = leaving[std::size_t(q)];
        const Index* en = b.nodes(local);
        const MaterialModel& m = solid_.material_of(bs, local);
        const auto xe = SolidType::template gather<S>(n.x, en);
        const auto f = solid_.template element_force<S>(bs, local, xe);
        const auto share = fem::lumped_mass<S, Dim>(SolidType::template gather<S>(X, en), m.density(), options_.thickness);
        // the ledger's strain energy is the half-step measure ½(U^n + U^{n+1}) − ¼ Δuᵀ K Δu; for
        // the element it equals U^{n+1} − ½ f^{n+1}·Δu (exact when linear), Δu = Δt v^{n+½}
        Real f_dot_v = 0;
        for (int a = 0; a < S::n_nodes; ++a)
          for (int k = 0; k < Dim; ++k) f_dot_v += f(k, a) * n.v[std::size_t(en[a]) * Dim + k];
        out.strain = solid_.template element_strain_energy<S>(bs, local, xe) - 0.5 * dt_prev_ * f_dot_v;
        out.hourglass = SolidType::element_hourglass_energy(bs, local);
        for (int a = 0; a < S::n_nodes; ++a) {
          out.share[std::size_t(a)] = share[a];
          for (int k = 0; k < Dim; ++k) out.force[std::size_t(a) * Dim + std::size_t(k)] = f(k, a);
        }
      });
  });
  for (std::size_t q = 0; q < ids.size(); ++q) {
    const ElementId element(ids[q]);
    const Leaving& gone = leaving[q];
    solid_.with_element(mesh_, element, [&](const auto& b, const auto& bs, Index local) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      const Index* en = b.nodes(local);
      const Eigen::Map<const Eigen::Matrix<Real, S::n_nodes, 1>> share(gone.share.data());
      const Eigen::Map<const Eigen::Matrix<Real, Dim, S::n_nodes>> f(gone.force.data());
      removed_strain += gone.strain;
      removed_hourglass += gone.hourglass;
      if constexpr (makes_particles) {
        std::vector<Real> state;
        for (int k = 0; k < int(MaterialModel::state_field_names.size()); ++k)
          state.push_back(solid_.state_field(mesh_, element, k));
        added_kinetic += converter_.template queue_particles<S>(
            step_, time_, element, bs.material[std::size_t(local)], dem_.particles.size(), SolidType::template gather<S>(n.x, en),
            SolidType::template gather<S>(n.v, en), share, std::move(state), solid_.element_stress(mesh_, element));
      }
      StressRelease release{time_, 1, {}, {}};
      for (int a = 0; a < S::n_nodes; ++a) {
        const std::size_t i = std::size_t(en[a]);
        for (int k = 0; k < Dim; ++k) {
          removed_kinetic += 0.5 * share[a] * n.v[i * Dim + k] * n.v[i * Dim + k];
          if (release_time > 0) release.force.push_back(f(k, a));  // stays in this step's f_int, then falls
          else n.f_int[i * Dim + k] -= f(k, a);
        }
        if (release_time > 0) release.nodes.push_back(en[a]);
        n.mass[i] -= share[a];
        if (!solid_.weightless(element)) n.weight_mass[i] -= share[a];
        --n.n_elements[i];
        touched.push_back(en[a]);
      }
      if (release_time > 0) converter_.releases.push_back(std::move(release));
    });
    mesh_.remove_element(element);
  }
  const Real removed = removed_strain + removed_hourglass + removed_kinetic - added_kinetic;
  booked_.conversion += removed;
  // a ledger evaluated in this step counted the element's strain energy: it has left with it
  // (one evaluated earlier stays as it was then: the next evaluation sees the conversion)
  const bool evaluated_now = ledger_step_ == step_;
  if (evaluated_now) ledger_.conversion += removed, ledger_.strain -= removed_strain, ledger_.hourglass -= removed_hourglass;
  converter_.n_removed += Index(ids.size());
  n_alive_ -= Index(ids.size());
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  for (Index i : touched) {
    Real& m = n.mass[std::size_t(i)];
    // no element left: the node stops (its momentum went with the elements). Judged by the
    // count, not by the mass: the shares' round-off leaves ~1e-17 of a node's mass, which as a
    // mass would turn the node's last contact force into an enormous acceleration.
    if (n.n_elements[std::size_t(i)] == 0) {
      m = 0;  // (a release acting there does no work: the node stays at rest)
      n.weight_mass[std::size_t(i)] = 0;
      for (int k = 0; k < Dim; ++k) {
        n.v[std::size_t(i) * Dim + k] = 0;
        n.f_int[std::size_t(i) * Dim + k] = 0;
      }
    }
    for (int k = 0; k < Dim; ++k) {
      const std::size_t d = std::size_t(i) * Dim + k;
      n.inv_mass[d] = m > 0 && !bcs_.constrained(NodeId(i), k) ? 1 / m : 0;
      n.f_gravity[d] = n.weight_mass[std::size_t(i)] * options_.gravity[k];
      if (!bcs_.has_loads()) n.f_ext[d] = n.f_gravity[d];
    }
  }
  solid_.build_gather(mesh_);
  if constexpr (has_contact) {
    dem_.boundary.rebuild(mesh_, options_.threads);
    if constexpr (makes_particles) converter_.place(dem_.boundary.facets(), n.x, dem_.particles, options_.threads);
    // the new particles and faces join the candidate lists now, so that the step bound sees them
    const Real slip_work = update_contact_lists().slip_work;
    booked_.friction += slip_work;
    if (evaluated_now) ledger_.friction += slip_work;
  }
  watch_nodes();  // (the boundary changed)
  // the kinetic energy afresh (the nodes and particles it now holds), not by the difference:
  // a model whose last elements left holds exactly its particles' then
  if (evaluated_now) ledger_.kinetic = n.kinetic_energy() + particle_kinetic_energy();
  profile_.conversion += seconds_since(started);
  const auto bound = Clock::now();
  update_stable_step();
  follow_stable_step();
  profile_.time_step += seconds_since(bound);
}

FEMDEM_SIMULATOR_MEMBER
void FEMDEM_SIMULATOR::run_checks(const fem::ElementPassResult& pass, bool ledger_due, Real kinetic) {
  if (!std::isfinite(kinetic) || (ledger_due && !std::isfinite(ledger_.strain))) {
    share_node_states();  // (every rank is here: the sums are over the ranks)
    const Index bad = nodes_.first_not_finite();
    std::string where = bad >= 0 ? " at " + mesh_.describe(NodeId(bad)) : std::string{};
    if constexpr (has_contact) {
      const auto pv = dem_.particles.velocities();
      for (std::size_t d = 0; d < pv.size() && where.empty(); ++d)
        if (!std::isfinite(pv[d])) where = fmt::format(" at particle {}", d / Dim);
    }
    throw NumericalError(fmt::format("step {} (t = {:.6g} s)", step_, time_),
                         fmt::format("a velocity became NaN or infinite{}", where),
                         fmt::format("reduce the time step (stable bound {:.6g} s) or the loading rate", bound_.dt()));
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
          fmt::format("reduce the time step: Δt = {:.6g} s, stable bound {:.6g} s set by {}", dt_, bound_.dt(),
                      stable_step_cause()));
  }
}

// ------------------------------------------------------------------------- checkpoints --------

/// The state a run changes, part by part, for saving and restoring (core/checkpoint.hpp).

/// Scratch of one step (queued particles, the stable-step masses) is left out.

#undef FEMDEM_SIMULATOR
#undef FEMDEM_SIMULATOR_MEMBER

}  // namespace femdem
