#pragma once
/// \file contact/contact_detector.hpp
/// ContactDetector<Dim, Law, Broad>: the public component that composes the broad phase (Broad: a
/// BroadPhase, broad_phase/broad_phase.hpp — CellGrid by default, BruteForcePairs the oracle;
/// a Verlet list of particle pairs and particle–facet pairs), the narrow phases (particle–particle,
/// particle–edge in 2D, particle–face in 3D) and the contact law, and keeps each contact's history
/// from step to step. The library owns the loops: one pass per step, in ascending particle order,
/// so that the forces are the same bits on every run.
///
/// History. Particle pairs and particle–wall pairs (rigid planes, contact/plane_wall.hpp) keep
/// their state in arrays aligned with their candidate lists, moved only when the lists are
/// rebuilt (a merge); the pass itself walks the arrays in order and copies nothing. Block
/// contacts (a few per particle at the body's surface) are keyed records matched pass to pass.
///
/// Particle–block contacts. Each candidate facet reports the point of it nearest to the centre
/// (BlockPoint: a facet's interior, an edge or a vertex). A particle touching a vertex or two edges
/// at once then gets exactly one contact per feature: an edge or vertex point is dropped when a
/// facet the particle touches in its interior holds it (the collinear neighbour of an edge), and
/// the same vertex reached from several facets is one contact. A contact whose feature changes
/// (rolling from an edge over a vertex onto the next edge) takes over the history of the contact
/// it replaces when the two share a node, so that friction is not reset at every mesh node.
///
/// Face contacts (the block's own faces touching each other, FaceContact in
/// contact/face_contact.hpp) are a peer of this detector, not a part of it: the Simulator runs
/// them with the same law after the particles' pass (compute_forces() returns that pass's sums
/// so that the energies are summed in one fixed order).
#include "femdem/contact/boundary.hpp"
#include "femdem/contact/candidate_stiffness.hpp"
#include "femdem/contact/broad_phase/broad_phase.hpp"
#include "femdem/contact/broad_phase/brute_force.hpp"
#include "femdem/contact/broad_phase/cell_grid.hpp"
#include "femdem/contact/concepts.hpp"
#include "femdem/contact/contact_pass.hpp"
#include "femdem/contact/contact_record.hpp"
#include "femdem/contact/node_fields.hpp"
#include "femdem/contact/partner_index.hpp"
#include "femdem/contact/narrow_phase/particle_facet.hpp"
#include "femdem/contact/narrow_phase/particle_particle.hpp"
#include "femdem/contact/plane_wall.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/dem/particle_set.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <numbers>
#include <optional>
#include <span>
#include <vector>

namespace femdem::contact {

template <int Dim, class Law, class Broad = CellGrid<Dim>>
class ContactDetector {
  static_assert(check_contact_law<Law, Dim>());
  static_assert(check_broad_phase<Broad, Dim>());

 public:
  /// What the detector keeps per contact: the law's History, or ContactHistory<Dim>.
  using History = history_t<Law, Dim>;
  using Record = Contact<Dim, History>;

  /// thickness: of the 2D model (contact areas); skin: the Verlet margin in m (0: a quarter of
  /// the mean radius, set at the first pass).
  ContactDetector(Law law, Real thickness = 1, Real skin = 0)
      : law_(std::move(law)), thickness_(Dim == 2 ? thickness : 1), skin_(skin) {
    if (!(skin >= 0) || !std::isfinite(skin))
      throw InputError("contact detector", fmt::format("the skin must be non-negative (got {})", skin),
                       "give the Verlet margin in m, or 0 for a quarter of the mean radius");
  }

  [[nodiscard]] const Law& law() const { return law_; }
  /// The contacts of the last pass, in (particle; pairs, walls, blocks; partner, wall or feature)
  /// order. Assembled on the first call after a pass (the pass itself keeps particle pairs in
  /// arrays aligned with the candidate list); not thread-safe.
  [[nodiscard]] const std::vector<Record>& contacts() const {
    if (contacts_stale_) assemble_contacts();
    return contacts_;
  }
  /// All contacts of the last pass: particle pairs, particle–wall and particle–block.
  [[nodiscard]] Index size() const {
    return pair_state_.n_active + wall_state_.n_active + Index(block_contacts_.size());
  }

  /// Adds a rigid plane wall (its contacts use the same law); returns its index.
  Index add_wall(const PlaneWall<Dim>& wall) {
    walls_.push_back(wall);
    wall_force_.push_back(Vec<Dim>::Zero());
    walls_changed_ = true;
    return Index(walls_.size()) - 1;
  }
  [[nodiscard]] const std::vector<PlaneWall<Dim>>& walls() const { return walls_; }
  /// The force of the particles on wall w, the last pass (the wall's reaction is its negative).
  [[nodiscard]] const Vec<Dim>& wall_force(Index w) const { return wall_force_.at(std::size_t(w)); }
  [[nodiscard]] Real skin() const { return skin_; }
  [[nodiscard]] Index n_builds() const { return grid_ ? grid_->n_builds() : 0; }
  /// The candidate lists of the last build (particle pairs, particle–facet pairs).
  [[nodiscard]] const std::vector<CandidatePair>& candidate_pairs() const { return grid_->pairs(); }
  [[nodiscard]] const std::vector<CandidatePair>& candidate_facets() const { return grid_->facet_pairs(); }
  /// The candidate facets the pass walks: those of candidate_facets() that lay nearer than
  /// r + skin to the particle at the build (triangles and edges by their distance; quads all).
  /// Both move less than skin/2 before the next build, so no other can touch until then; the
  /// stable-step bound still counts every candidate of the grid.
  [[nodiscard]] const std::vector<CandidatePair>& reachable_facets() const { return reachable_facets_; }

  /// Stable-step data of the last build: the largest eigenvalue bound ω² over the particles and
  /// each node's contact share, assuming every candidate touches (so that they hold until the
  /// next build). A Gershgorin bound: Σ over candidates of k (1/m_i + 1/m_j) and, for the
  /// shear spring with rotation, k_s (1/m_i + r_i²/I_i + 1/m_j + r_j²/I_j).
  [[nodiscard]] Real particle_lambda() const { return stiffness_.particle_lambda; }
  /// The particle whose candidate contacts give particle_lambda() (-1 without particles).
  [[nodiscard]] Index stiffest_particle() const { return stiffness_.stiffest_particle; }
  [[nodiscard]] const std::vector<Real>& node_lambda() const { return stiffness_.node_lambda; }
  /// The factor (√(1 + ζ²) − ζ) by which the law's normal dashpot (ratio ζ) lowers the stable
  /// step of central differences, 2/ω → (2/ω)(√(1 + ζ²) − ζ).
  [[nodiscard]] Real dashpot_factor() const {
    const Real zeta = dashpot_damping_ratio<Dim>(law_);
    return std::sqrt(1 + zeta * zeta) - zeta;
  }
  /// Steps per contact duration π/ω that resolve a collision: a binary collision's restitution
  /// then lies within 1 % of the law's closed form (docs/validation.md). With the second-order
  /// dashpot of LinearSpringMohrCoulomb the error grows with ζ: 12 (1 + 5ζ) steps.
  [[nodiscard]] Real steps_per_collision() const {
    return steps_per_collision_ >= 0 ? steps_per_collision_ : 12 * (1 + 5 * dashpot_damping_ratio<Dim>(law_));
  }
  /// Sets steps_per_collision() (0: collisions need not be resolved, the step is bounded for
  /// stability only; negative: the default above).
  void set_steps_per_collision(Real n) { steps_per_collision_ = n; }
  /// The largest step that resolves the fastest candidate contact of the last build
  /// (π/ω / steps_per_collision(), ω² = k/m* of the normal or the shear spring); +∞ without
  /// candidates or when steps_per_collision() is 0.
  [[nodiscard]] Real collision_step() const {
    const Real n = steps_per_collision();
    return stiffness_.contact_omega2 > 0 && n > 0 ? std::numbers::pi / std::sqrt(stiffness_.contact_omega2) / n : infinity;
  }

  /// Rebuilds the candidate lists if the particles, the boundary or the walls changed or moved
  /// beyond half the skin (compute() calls it; call it yourself to see new particles or faces
  /// in the stable-step data before the next pass). A bonded contact that is no longer a
  /// candidate is released: its spring energy is returned as slip work.
  ContactPassResult update_lists(const ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeView& nodes) {
    ContactPassResult result;
    if (skin_ == 0 && p.size() > 0) {
      Real mean = 0;
      for (Real ri : p.radius()) mean += ri;
      skin_ = 0.25 * mean / Real(p.size());
    }
    const auto started = std::chrono::steady_clock::now();
    if (needs_rebuild(p, boundary, nodes)) {
      const auto r = p.radius();
      if (grid_) old_pairs_ = grid_->pairs();
      old_wall_pairs_.swap(wall_pairs_);
      rebuild(p, boundary, nodes);
      // a contact no longer a candidate (a bonded one that drifted beyond the skin) is released
      const auto m = p.mass();
      pair_state_.carry(old_pairs_, grid_->pairs(), [&](const CandidatePair& c, const History& h) {
        const std::size_t i = std::size_t(c.first), j = std::size_t(c.second);
        release(h, {ContactKind::particle_pair, contact_area<Dim>(std::min(r[i], r[j]), thickness_), r[i], r[j],
                    m[i] * m[j] / (m[i] + m[j])}, result);
      }, threads_);
      wall_state_.carry(old_wall_pairs_, wall_pairs_, [&](const CandidatePair& c, const History& h) {
        const std::size_t i = std::size_t(c.first);
        release(h, {ContactKind::particle_wall, contact_area<Dim>(r[i], thickness_), r[i], infinity, m[i]}, result);
      }, threads_);
      result.rebuilt = true;
    }
    if (!result.rebuilt) return result;
    build_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  }

  /// Wall-clock seconds spent building candidate lists (the broad phase) so far.
  [[nodiscard]] double build_seconds() const { return build_seconds_; }

  /// Forces of all contacts on the particles (forces(), moments(), added) and on the block's
  /// nodes (nodes.force, added), from positions at the end of the step and the velocities over it.
  /// The energy stored in the springs is summed only when `with_stored_energy` (the ledger's
  /// sampling steps); the dissipated work is summed at every step.
  ///
  /// dt: the position step just taken; dt_velocity: the velocity step of that update, which
  /// applied the last pass's forces (½(Δt_prev + Δt); the same as dt when negative).
  ContactPassResult compute(ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeView& nodes, Real dt,
                            bool with_stored_energy = true, Real dt_velocity = -1) {
    ContactPassResult result = update_lists(p, boundary, nodes);
    compute_forces(p, boundary, nodes, {dt, dt_velocity < 0 ? dt : dt_velocity, with_stored_energy}).add_to(result);
    return result;
  }

  /// The pass of compute() without the list update (call update_lists() first): the forces, and
  /// the energies of the pass in the returned ContactPass (not yet added to a result). Chunks of
  /// particles run on set_threads() threads; the forces come out the same bits for any number.
  ContactPass<Dim, Law> compute_forces(ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeView& nodes,
                                       const PassClock& clock) {
    previous_.swap(block_contacts_);
    block_contacts_.clear();
    matched_.assign(previous_.size(), 0);
    contacts_stale_ = true;
    const bool bond_new = first_pass_ && law_.bonds_initial_contacts();
    first_pass_ = false;
    if (threads_ == 1) {  // (zero between passes)
      cross_force_.resize(std::size_t(p.size()), Vec<Dim>::Zero());
      cross_moment_.resize(std::size_t(p.size()), detail::zero_spin<Dim>());
    }
    parts_.resize(std::size_t(parallel::chunk_count(p.size())));
    parallel::for_each_chunk(p.size(), threads_, [&](Index c, Index lo, Index hi) {
      pass_chunk(parts_[std::size_t(c)], lo, hi, p, boundary, nodes, clock, bond_new);
    });
    // the chunks' sums and block contacts in chunk order
    ContactPass<Dim, Law> pass{law_, clock};
    pair_state_.n_active = wall_state_.n_active = 0;
    for (const ChunkPart& part : parts_) {
      pass.stored += part.stored, pass.slip += part.slip, pass.damping += part.damping;
      pair_state_.n_active += part.n_pairs;
      wall_state_.n_active += part.n_walls;
      block_contacts_.insert(block_contacts_.end(), part.blocks.begin(), part.blocks.end());
    }
    add_cross_chunk_reactions(p);
    // the walls' and the nodes' forces: few, in contact order
    for (auto& fw : wall_force_) fw.setZero();
    for (std::size_t q = 0; q < wall_pairs_.size(); ++q)
      if (wall_state_.active[q]) wall_force_[std::size_t(wall_pairs_[q].second)] -= wall_state_.output[q].force;
    if (threads_ > 1)  // (one thread: added by the pass, in this order)
      for (const Record& c : block_contacts_) add_to_nodes(c, nodes);
    // block contacts whose feature the particle left (or that a conversion took away): one last
    // call of the law, apart, at the feature's points now, so that it books the last step of the
    // dashpot and releases the shear spring
    const auto r = p.radius();
    const auto w = p.angular_velocities();
    const auto m = p.mass();
    for (std::size_t o = 0; o < previous_.size(); ++o) {
      if (matched_[o]) continue;
      Record& c = previous_[o];
      const std::size_t i = std::size_t(c.particle);
      const CarriedPoint<Dim> b = carried_point<Dim>(nodes, c.block.nodes, c.block.weights, c.block.n_nodes, true);
      const Real lever = (p.position(ParticleId(c.particle)) - b.position).dot(c.normal);
      const auto k = make_kinematics<Dim>(
          ContactKind::particle_facet, c.normal, std::min<Real>(0, r[i] - lever), b.position,
          p.velocity(ParticleId(c.particle)) - lever * detail::spin_cross<Dim>(detail::spin_of<Dim>(w, c.particle), c.normal) -
              b.velocity,
          1 / (1 / m[i] + b.inverse_mass), r[i], infinity, contact_area<Dim>(r[i], thickness_), clock);
      pass.last_call(c.history, k);  // a bond whose feature is gone is broken
    }
    // a copy, not the local itself: a returned local would live in the caller's frame, where the
    // force spans' stores could alias its sums and keep them out of registers
    return ContactPass<Dim, Law>{pass.law, pass.clock, pass.stored, pass.slip, pass.damping};
  }

  /// The threads of the passes (at least 1).
  void set_threads(int threads) { threads_ = std::max(1, threads); }
  /// The ranks that share the lists' builds (the grid's search, CellGrid::set_ranks, and the
  /// walls' and reachable facets' filters on even shares, joined in rank order: the same lists,
  /// the same bits); null, one process. Every rank holds the same particles and boundary and so
  /// rebuilds at the same passes.
  void set_ranks(const parallel::Communicator* ranks) { ranks_ = ranks; }
  [[nodiscard]] int threads() const { return threads_; }

 private:
  /// contacts(): the active pairs and wall contacts, and the block contacts, in key order.
  void assemble_contacts() const {
    contacts_.clear();
    auto add_active = [&](const detail::AlignedContacts<Dim, History>& state, const std::vector<CandidatePair>& list, bool walls) {
      for (std::size_t q = 0; q < list.size(); ++q) {
        if (!state.active[q]) continue;
        Record c;
        c.particle = list[q].first;
        (walls ? c.wall : c.partner) = list[q].second;
        c.history = state.history[q];
        c.normal = state.output[q].normal;
        c.force = state.output[q].force;
        c.overlap = state.output[q].overlap;
        contacts_.push_back(c);
      }
    };
    if (grid_) add_active(pair_state_, grid_->pairs(), false);
    add_active(wall_state_, wall_pairs_, true);
    contacts_.insert(contacts_.end(), block_contacts_.begin(), block_contacts_.end());
    // each part is in key order already: a stable sort by (particle, kind) merges them
    std::stable_sort(contacts_.begin(), contacts_.end(), [](const Record& a, const Record& b) {
      return a.particle != b.particle ? a.particle < b.particle : a.kind() < b.kind();
    });
    contacts_stale_ = false;
  }

  /// Books the energy of a vanished contact's shear spring as slip (it relaxes by sliding).
  void release(const History& h, const ContactGeometry<Dim>& g, ContactPassResult& result) const {
    result.slip_work += shear_spring_energy<Dim>(law_, h, g);
  }

  /// What one chunk of particles' pass produced, combined in chunk order.
  struct ChunkPart {
    Real stored = 0, slip = 0, damping = 0;
    Index n_pairs = 0, n_walls = 0;
    std::vector<Record> blocks;
    std::vector<BlockPoint<Dim>> hits, kept;  ///< a particle's candidate block points (scratch)
    BlockPoint<Dim> point;                    ///< one candidate's (scratch: not built per candidate)
  };

  /// A block contact's reaction on the nodes that carry its point, by their weights.
  static void add_to_nodes(const Record& c, const NodeView& nodes) {
    for (int a = 0; a < c.block.n_nodes; ++a) {
      const std::size_t n = std::size_t(c.block.nodes[std::size_t(a)]);
      for (int d = 0; d < Dim; ++d) nodes.force[n * Dim + d] -= c.block.weights[std::size_t(a)] * c.force[d];
    }
  }

  /// The contacts of particles [lo, hi): each pair (i, j > i) on i's side, with its walls and
  /// block contacts, added to the chunk's particles; the reactions on later chunks' particles
  /// wait for add_cross_chunk_reactions().
  void pass_chunk(ChunkPart& part, Index lo, Index hi, ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary,
                  const NodeView& nodes, const PassClock& clock, bool bond_new);

  /// Adds to each particle the sum of the reactions of its pairs with a particle of an earlier
  /// chunk (ascending first particle): the last term of every thread count's order.
  void add_cross_chunk_reactions(ParticleSet<Dim>& p);

  /// The history of a vanished block contact of particle i that shares a node with bp (the same
  /// surface, a new feature of it); a fresh one otherwise.
  History inherited(Index i, std::size_t old_begin, const BlockPoint<Dim>& bp, const std::vector<BlockPoint<Dim>>& hits,
                    bool bond_new) {
    for (std::size_t o = old_begin; o < previous_.size() && previous_[o].particle == i; ++o) {
      if (matched_[o] || !previous_[o].with_block()) continue;
      const auto& ob = previous_[o].block;
      bool shares = false;
      for (int a = 0; a < bp.n_nodes; ++a)
        for (int b = 0; b < ob.n_nodes; ++b) shares = shares || bp.nodes[std::size_t(a)] == ob.nodes[std::size_t(b)];
      // a contact still present under its own key is matched later: only take a vanished one
      bool still_present = false;
      for (const auto& h : hits) still_present = still_present || h.nodes == ob.nodes;
      if (shares && !still_present) {
        matched_[o] = 1;
        return previous_[o].history;
      }
    }
    History h;
    h.bonded = bond_new;
    return h;
  }

  /// (and how far the boundary's nodes moved since the build, node_motion_, when not)
  bool needs_rebuild(const ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeView& nodes) {
    node_motion_ = 0;
    if (!grid_ || walls_changed_ || boundary.version() != boundary_version_ || p.size() != built_particles_) return true;
    // no particles (a block before its first conversion): nothing to touch, however the nodes move
    // (the skin is not set yet either: every step would rebuild)
    if (p.size() == 0) return false;
    if (grid_->needs_rebuild(p.positions())) return true;
    node_motion_ = std::sqrt(largest_squared_motion<Dim>(boundary.nodes(), nodes.position, node_x_at_build_));
    return node_motion_ > 0.5 * skin_;
  }

  void rebuild(const ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeView& nodes) {
    const auto x = p.positions();
    const auto r = p.radius();
    // the nodes that particles can touch (where they are now), and the facets' boxes
    boundary_version_ = boundary.version();
    Vec<Dim> lo = Vec<Dim>::Constant(infinity), hi = Vec<Dim>::Constant(-infinity);
    gather_positions<Dim>(boundary.nodes(), nodes.position, node_x_at_build_, lo, hi);
    for (const auto& [chunk_lo, chunk_hi] : parallel::map_chunks<std::pair<Vec<Dim>, Vec<Dim>>>(p.size(), threads_, [&](Index b, Index e) {
           std::pair<Vec<Dim>, Vec<Dim>> box{Vec<Dim>::Constant(infinity), Vec<Dim>::Constant(-infinity)};
           for (Index i = b; i < e; ++i)
             for (int k = 0; k < Dim; ++k) {
               box.first[k] = std::min(box.first[k], x[std::size_t(i) * Dim + k]);
               box.second[k] = std::max(box.second[k], x[std::size_t(i) * Dim + k]);
             }
           return box;
         })) {
      lo = lo.cwiseMin(chunk_lo);
      hi = hi.cwiseMax(chunk_hi);
    }
    Real cell = std::max<Real>(2 * p.max_radius() + skin_, 1e-12);
    if (!(lo.array() <= hi.array()).all()) lo.setZero(), hi.setConstant(cell);
    if (p.empty()) cell = std::max(cell, (hi - lo).maxCoeff());  // no particles yet (conversion makes them): one cell
    // the grid's skin is the detector's: a skin set when the first particles appeared makes a new grid
    // (a grid made before particles appeared has one large cell: it is remade too)
    const bool inside = grid_ && grid_skin_ == skin_ && grid_->cell_size() <= 4 * cell &&
                        (lo.array() >= grid_lo_.array()).all() && (hi.array() <= grid_hi_.array()).all();
    if (!inside) {  // a domain with room to move: a fifth of its size on each side
      const Vec<Dim> margin = (0.2 * (hi - lo)).array().max(cell);
      grid_lo_ = lo - margin;
      grid_hi_ = hi + margin;
      grid_.emplace(grid_lo_, grid_hi_, cell, skin_);
      grid_skin_ = skin_;
    }
    if constexpr (requires(Broad& b) { b.set_threads(1); }) grid_->set_threads(threads_);  // where it builds in parallel
    if constexpr (requires(Broad& b) { b.set_ranks(ranks_); }) grid_->set_ranks(ranks_);  // where ranks share its queries
    grid_->build(x, r);
    partners_.offsets.clear();  // stale: the gather rebuilds it (only a gather on threads needs it)
    facet_boxes<Dim>(boundary, nodes.position, box_lo_, box_hi_, threads_);
    grid_->build_facets(x, r, box_lo_, box_hi_);
    // the candidates within reach before the next build (distance now < r + skin), in the grid's
    // order, with their distance now (a lower bound), and where the particles are now
    const auto& facet_pairs = grid_->facet_pairs();
    struct Reachable {
      Index particle, facet;
      Real distance;
    };
    std::vector<Reachable> reachable;
    parallel::make_over_ranks(ranks_, Index(facet_pairs.size()), threads_, reachable, [&](Index b, Index e, std::vector<Reachable>& near) {
      for (Index c = b; c < e; ++c) {
        const auto [i, f] = facet_pairs[std::size_t(c)];
        const Real d = distance_lower_bound<Dim>(boundary.facets()[std::size_t(f)], p.position(ParticleId(i)), nodes.position);
        if (!(d > (r[std::size_t(i)] + skin_) * (1 + 1e-6))) near.push_back({i, f, d});
      }
    });
    reachable_facets_.resize(reachable.size());
    reachable_distance_.resize(reachable.size());
    for (std::size_t c = 0; c < reachable.size(); ++c) {
      reachable_facets_[c] = {reachable[c].particle, reachable[c].facet};
      reachable_distance_[c] = reachable[c].distance;
    }
    particle_x_at_build_.assign(x.begin(), x.end());
    // wall candidates: closer than r + skin (a handful of walls: every particle against each)
    wall_pairs_.clear();
    if (!walls_.empty())
      parallel::make_over_ranks(ranks_, p.size(), threads_, wall_pairs_, [&](Index b, Index e, std::vector<CandidatePair>& near) {
        for (Index i = b; i < e; ++i)
          for (std::size_t wi = 0; wi < walls_.size(); ++wi)
            if (walls_[wi].distance(p.position(ParticleId(i))) < r[std::size_t(i)] + skin_) near.emplace_back(i, Index(wi));
      });
    walls_changed_ = false;
    built_particles_ = p.size();
    stiffness_.estimate(law_, thickness_, p, boundary, nodes, grid_->pairs(), grid_->facet_pairs(), wall_pairs_, threads_);
  }

 public:
  /// Every list, history and bound the detector carries from pass to pass, for checkpoints
  /// (core/checkpoint.hpp); the law, the thickness and the walls are the set-up's.
  template <class Archive>
  void serialize(Archive& ar) {
    ar(skin_);
    std::uint8_t has_grid = grid_.has_value();
    ar(has_grid);
    if constexpr (Archive::loading) {
      if (has_grid > 1) ar.fail("the cell grid's flag is not 0 or 1");
      if (has_grid) grid_.emplace(Vec<Dim>::Zero(), Vec<Dim>::Ones(), 1, 0);
      else grid_.reset();
    }
    if (grid_) grid_->serialize(ar);
    ar(grid_lo_, grid_hi_, grid_skin_, pair_state_, wall_state_, old_pairs_, wall_pairs_, old_wall_pairs_, wall_force_,
       walls_changed_, block_contacts_, previous_, contacts_, contacts_stale_, matched_, node_x_at_build_, box_lo_,
       box_hi_, reachable_facets_, reachable_distance_, particle_x_at_build_, node_motion_, stiffness_.lambda, stiffness_.node_lambda);
    ar(stiffness_.particle_lambda, stiffness_.contact_omega2, stiffness_.stiffest_particle, build_seconds_, boundary_version_, built_particles_,
       first_pass_);
    if constexpr (Archive::loading) {
      ar.expect_size("wall forces", wall_force_.size(), walls_.size());
      partners_.offsets.clear();  // rebuilt from the restored lists at the first gather
    }
  }

 private:
  Law law_;
  Real thickness_ = 1, skin_ = 0;
  std::optional<Broad> grid_;
  Vec<Dim> grid_lo_ = Vec<Dim>::Zero(), grid_hi_ = Vec<Dim>::Zero();
  Real grid_skin_ = 0;
  // particle pairs and particle–wall pairs: state aligned with the candidate lists
  detail::AlignedContacts<Dim, History> pair_state_, wall_state_;
  std::vector<CandidatePair> old_pairs_, wall_pairs_, old_wall_pairs_;  ///< (particle, wall)
  std::vector<PlaneWall<Dim>> walls_;
  std::vector<Vec<Dim>> wall_force_;
  bool walls_changed_ = false;
  // block contacts (few): keyed records, matched from pass to pass
  std::vector<Record> block_contacts_, previous_;
  mutable std::vector<Record> contacts_;
  mutable bool contacts_stale_ = false;
  std::vector<char> matched_;
  // the pass's chunks; the reactions from earlier chunks: their sums (one thread) or the crossing
  // pairs by second particle (more)
  std::vector<ChunkPart> parts_;
  std::vector<Vec<Dim>> cross_force_;
  std::vector<detail::Spin<Dim>> cross_moment_;
  detail::PartnerIndex partners_;
  int threads_ = 1;
  const parallel::Communicator* ranks_ = nullptr;
  std::vector<Real> node_x_at_build_, box_lo_, box_hi_;
  std::vector<CandidatePair> reachable_facets_;
  // each reachable facet's distance at the build (a lower bound), the particles' positions then,
  // and how far the boundary's nodes have moved since (the largest): a facet farther than
  // r + that motion + its particle's is passed over without its geometry
  std::vector<Real> reachable_distance_, particle_x_at_build_;
  Real node_motion_ = 0;
  CandidateStiffness stiffness_;
  Real steps_per_collision_ = -1;
  double build_seconds_ = 0;
  Index boundary_version_ = -1, built_particles_ = -1;
  bool first_pass_ = true;
};

}  // namespace femdem::contact

#include "femdem/contact/contact_detector_pass.hpp"
