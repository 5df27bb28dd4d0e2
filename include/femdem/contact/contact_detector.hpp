#pragma once
/// \file contact/contact_detector.hpp
/// ContactDetector<Dim, Law>: the public component that composes the broad phase (CellGrid,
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
/// Face contacts. When enabled (enable_face_contact()), the block's own faces touch each other
/// with the same law (FaceContact, contact/face_contact.hpp): their lists are updated with the
/// particles' and their forces follow the particles' in the same pass.
#include "femdem/contact/boundary.hpp"
#include "femdem/contact/broad_phase/cell_grid.hpp"
#include "femdem/contact/concepts.hpp"
#include "femdem/contact/face_contact.hpp"
#include "femdem/contact/node_fields.hpp"
#include "femdem/contact/narrow_phase/particle_edge.hpp"
#include "femdem/contact/narrow_phase/particle_face.hpp"
#include "femdem/contact/narrow_phase/particle_particle.hpp"
#include "femdem/contact/plane_wall.hpp"
#include "femdem/dem/particle_set.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <numbers>
#include <optional>
#include <span>
#include <vector>

namespace femdem::contact {

template <int Dim>
struct Contact {
  Index particle = -1;
  Index partner = -1;    ///< the other particle, or -1
  Index wall = -1;       ///< the plane wall, or -1
  BlockPoint<Dim> block; ///< block contacts: the feature, its nodes and weights
  ContactHistory<Dim> history;
  Vec<Dim> normal = Vec<Dim>::Zero();
  Vec<Dim> force = Vec<Dim>::Zero();  ///< on the particle, this step
  Real overlap = 0;
  [[nodiscard]] bool with_particle() const { return partner >= 0; }
  [[nodiscard]] bool with_wall() const { return wall >= 0; }
  [[nodiscard]] bool with_block() const { return partner < 0 && wall < 0; }
  /// pairs, walls, blocks: the order of a particle's contacts
  [[nodiscard]] int kind() const { return with_particle() ? 0 : (with_wall() ? 1 : 2); }
};

namespace detail {
/// (particle, pairs, walls, blocks, partner, wall or feature nodes): the order contacts are kept in.
template <int Dim>
inline int compare_keys(const Contact<Dim>& a, const Contact<Dim>& b) {
  if (a.particle != b.particle) return a.particle < b.particle ? -1 : 1;
  if (a.kind() != b.kind()) return a.kind() < b.kind() ? -1 : 1;
  if (a.with_particle()) return a.partner == b.partner ? 0 : (a.partner < b.partner ? -1 : 1);
  if (a.with_wall()) return a.wall == b.wall ? 0 : (a.wall < b.wall ? -1 : 1);
  for (std::size_t k = 0; k < 4; ++k)
    if (a.block.nodes[k] != b.block.nodes[k]) return a.block.nodes[k] < b.block.nodes[k] ? -1 : 1;
  return 0;
}

/// An angular velocity or a moment: about z in 2D, a vector in 3D.
template <int Dim>
using Spin = std::conditional_t<Dim == 2, Real, Vec<3>>;

template <int Dim>
inline Spin<Dim> zero_spin() {
  if constexpr (Dim == 2) return 0;
  else return Vec<3>::Zero();
}

template <int Dim>
inline Spin<Dim> spin_of(std::span<const Real> w, Index i) {
  if constexpr (Dim == 2) return w[std::size_t(i)];
  else return Eigen::Map<const Vec<3>>(w.data() + std::size_t(i) * 3);
}

/// ω × r
template <int Dim>
inline Vec<Dim> spin_cross(const Spin<Dim>& w, const Vec<Dim>& r) {
  if constexpr (Dim == 2) return Vec<2>(-w * r[1], w * r[0]);
  else return w.cross(r);
}

/// r × f
template <int Dim>
inline Spin<Dim> moment_of(const Vec<Dim>& r, const Vec<Dim>& f) {
  if constexpr (Dim == 2) return r[0] * f[1] - r[1] * f[0];
  else return r.cross(f);
}

template <int Dim>
inline void add_spin(std::span<Real> moment, Index i, const Spin<Dim>& m) {
  if constexpr (Dim == 2) moment[std::size_t(i)] += m;
  else Eigen::Map<Vec<3>>(moment.data() + std::size_t(i) * 3) += m;
}

/// The state of the contacts of a candidate list (particle pairs, particle–wall pairs) kept in
/// arrays aligned with it: entry q belongs to candidate q, and the history moves only when the
/// list is rebuilt (one merge of the two sorted lists), as LAMMPS keeps its shear history.
template <int Dim>
struct AlignedContacts {
  struct Output {
    Vec<Dim> normal, force;
    Real overlap;
  };
  std::vector<ContactHistory<Dim>> history;  ///< empty (default) unless active
  std::vector<std::uint8_t> active;          ///< in contact after the last pass
  std::vector<Output> output;                ///< of the active ones, the last pass
  Index n_active = 0;

  template <class Archive>
  void serialize(Archive& ar) {
    ar(history, active, output, n_active);
    if (active.size() != history.size() || output.size() != history.size())
      throw InputError("checkpoint", "a contact list's arrays have different lengths", "use another checkpoint");
  }

  /// Whether candidate q takes part in this pass: a new contact once it touches (bonded when
  /// bond_new), an active one until the law separates it — the pass where it is apart still
  /// goes to the law, which books the last step of its dashpot and shear spring.
  bool engage(std::size_t q, bool touching, bool bond_new) {
    if (active[q]) return true;
    if (!touching) return false;
    history[q].bonded = bond_new;  // an inactive candidate's history is empty
    return true;
  }

  /// Moves the state from the candidates `before` to `after` (both ascending); an active
  /// contact that is no longer a candidate is handed to released(candidate, history).
  template <class Released>
  void carry(const std::vector<CandidatePair>& before, const std::vector<CandidatePair>& after, Released&& released) {
    old_history_.swap(history);
    old_active_.swap(active);
    history.assign(after.size(), ContactHistory<Dim>{});
    active.assign(after.size(), 0);
    output.resize(after.size());
    std::size_t q = 0;
    for (std::size_t o = 0; o < old_active_.size(); ++o) {
      if (!old_active_[o]) continue;
      while (q < after.size() && after[q] < before[o]) ++q;
      if (q < after.size() && after[q] == before[o]) {
        history[q] = old_history_[o];
        active[q] = 1;
      } else {
        released(before[o], old_history_[o]);
      }
    }
  }

 private:
  std::vector<ContactHistory<Dim>> old_history_;
  std::vector<std::uint8_t> old_active_;
};
}  // namespace detail

template <int Dim, class Law>
class ContactDetector {
  static_assert(check_contact_law<Law, Dim>());

 public:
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
  [[nodiscard]] const std::vector<Contact<Dim>>& contacts() const {
    if (contacts_stale_) assemble_contacts();
    return contacts_;
  }
  /// All contacts of the last pass: particle pairs, particle–wall, particle–block, and the face
  /// contacts (contacts() lists the particles' ones; face_contact()->contacts() the others).
  [[nodiscard]] Index size() const {
    return pair_state_.n_active + wall_state_.n_active + Index(block_contacts_.size()) + (faces_ ? faces_->size() : 0);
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

  /// Stable-step data of the last build: the largest eigenvalue bound ω² over the particles and
  /// each node's contact share, assuming every candidate touches (so that they hold until the
  /// next build). A Gershgorin bound: Σ over candidates of k (1/m_i + 1/m_j) and, for the
  /// shear spring with rotation, k_s (1/m_i + r_i²/I_i + 1/m_j + r_j²/I_j).
  [[nodiscard]] Real particle_lambda() const { return particle_lambda_; }
  /// The particle whose candidate contacts give particle_lambda() (-1 without particles).
  [[nodiscard]] Index stiffest_particle() const { return stiffest_particle_; }
  [[nodiscard]] const std::vector<Real>& node_lambda() const { return faces_ ? combined_node_lambda_ : node_lambda_; }
  /// The factor (√(1 + ζ²) − ζ) by which the law's normal dashpot (ratio ζ) lowers the stable
  /// step of central differences, 2/ω → (2/ω)(√(1 + ζ²) − ζ).
  [[nodiscard]] Real dashpot_factor() const {
    const Real zeta = law_.stiffness(1).damping_ratio;
    return std::sqrt(1 + zeta * zeta) - zeta;
  }
  /// Steps per contact duration π/ω that resolve a collision: a binary collision's restitution
  /// then lies within 1 % of the law's closed form (docs/validation.md). With the second-order
  /// dashpot of LinearSpringMohrCoulomb the error grows with ζ: 12 (1 + 5ζ) steps.
  [[nodiscard]] Real steps_per_collision() const {
    return steps_per_collision_ >= 0 ? steps_per_collision_ : 12 * (1 + 5 * law_.stiffness(1).damping_ratio);
  }
  /// Sets steps_per_collision() (0: collisions need not be resolved, the step is bounded for
  /// stability only; negative: the default above).
  void set_steps_per_collision(Real n) { steps_per_collision_ = n; }
  /// The largest step that resolves the fastest candidate contact of the last build
  /// (π/ω / steps_per_collision(), ω² = k/m* of the normal or the shear spring); +∞ without
  /// candidates or when steps_per_collision() is 0.
  [[nodiscard]] Real collision_step() const {
    const Real n = steps_per_collision();
    return contact_omega2_ > 0 && n > 0 ? std::numbers::pi / std::sqrt(contact_omega2_) / n : infinity;
  }

  /// Rebuilds the candidate lists if the particles, the boundary or the walls changed or moved
  /// beyond half the skin (compute() calls it; call it yourself to see new particles or faces
  /// in the stable-step data before the next pass). A bonded contact that is no longer a
  /// candidate is released: its spring energy is returned as slip work.
  ContactPassResult update_lists(const ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeFields& nodes) {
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
      pair_state_.carry(old_pairs_, grid_->pairs(), [&](const CandidatePair& c, const ContactHistory<Dim>& h) {
        release(h, std::min(r[std::size_t(c.first)], r[std::size_t(c.second)]), result);
      });
      wall_state_.carry(old_wall_pairs_, wall_pairs_, [&](const CandidatePair& c, const ContactHistory<Dim>& h) {
        release(h, r[std::size_t(c.first)], result);
      });
      result.rebuilt = true;
    }
    if (faces_ && faces_->update_lists(law_, boundary, nodes)) result.rebuilt = true;
    if (!result.rebuilt) return result;
    if (faces_) {  // the stable-step shares of both kinds of contact
      combined_node_lambda_ = node_lambda_;
      const auto& faces = faces_->node_lambda();
      combined_node_lambda_.resize(std::max(combined_node_lambda_.size(), faces.size()), 0);
      for (std::size_t n = 0; n < faces.size(); ++n) combined_node_lambda_[n] += faces[n];
    }
    build_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  }

  /// Contact between the block's own faces (crack faces, the sides of voids; see
  /// contact/face_contact.hpp), with this detector's law. Off unless enabled: a scene whose body
  /// cannot touch itself does not pay for it.
  void enable_face_contact(bool on = true) {
    if (on && !faces_) faces_.emplace(thickness_);
    if (!on) faces_.reset();
  }
  /// The face contacts, or null when they are off.
  [[nodiscard]] const FaceContact<Dim>* face_contact() const { return faces_ ? &*faces_ : nullptr; }
  /// Wall-clock seconds spent building candidate lists (the broad phase) so far.
  [[nodiscard]] double build_seconds() const { return build_seconds_; }

  /// Forces of all contacts on the particles (forces(), moments(), added) and on the block's
  /// nodes (nodes.force, added), from positions at the end of the step and the velocities over it.
  /// The energy stored in the springs is summed only when `with_stored_energy` (the ledger's
  /// sampling steps); the dissipated work is summed at every step.
  ///
  /// dt: the position step just taken; dt_velocity: the velocity step of that update, which
  /// applied the last pass's forces (½(Δt_prev + Δt); the same as dt when negative).
  ContactPassResult compute(ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeFields& nodes, Real dt,
                            bool with_stored_energy = true, Real dt_velocity = -1) {
    if (dt_velocity < 0) dt_velocity = dt;
    ContactPassResult result;
    Real stored = 0, slip = 0, damping = 0;  // locals: the force spans cannot alias them
    result = update_lists(p, boundary, nodes);
    const auto x = p.positions();
    const auto r = p.radius();
    const auto v = p.velocities();
    const auto w = p.angular_velocities();
    const auto m = p.mass();
    auto f = p.forces();
    auto moment = p.moments();
    const auto& pairs = grid_->pairs();
    const auto& facet_pairs = grid_->facet_pairs();
    previous_.swap(block_contacts_);
    block_contacts_.clear();
    matched_.assign(previous_.size(), 0);
    contacts_stale_ = true;
    pair_state_.n_active = wall_state_.n_active = 0;
    for (auto& fw : wall_force_) fw.setZero();
    std::size_t wall_pair = 0;
    std::size_t old = 0, pair = 0, facet = 0;
    const bool bond_new = first_pass_ && law_.bonds_initial_contacts();
    first_pass_ = false;

    auto find_old = [&](const Contact<Dim>& c) -> ContactHistory<Dim>* {
      while (old < previous_.size() && detail::compare_keys(previous_[old], c) < 0) ++old;
      if (old < previous_.size() && detail::compare_keys(previous_[old], c) == 0) {
        matched_[old] = 1;
        return &previous_[old].history;
      }
      return nullptr;
    };
    auto respond = [&](ContactHistory<Dim>& h, const ContactKinematics<Dim>& k, Vec<Dim>& force) __attribute__((always_inline)) {
      rotate_onto<Dim>(h, k.normal);
      const ContactResponse<Dim> resp = law_.force(k, h);
      slip += resp.slip_dissipation;
      damping += resp.damping_dissipation;
      // apart: the law is done with it (a law that does not say so is taken at its zero force)
      if (resp.separated || (k.overlap <= 0 && !h.bonded && resp.force.squaredNorm() == 0)) {
        h = {};
        return false;
      }
      stored += resp.stored_energy;
      force = resp.force;
      return true;
    };

    for (Index i = 0; i < p.size(); ++i) {
      const Vec<Dim> xi = p.position(ParticleId(i));
      const Vec<Dim> vi = p.velocity(ParticleId(i));
      const Real ri = r[std::size_t(i)], mi = m[std::size_t(i)];
      const detail::Spin<Dim> wi = detail::spin_of<Dim>(w, i);
      // particle i's pair and wall forces are summed here, then added once
      Vec<Dim> force_i = Vec<Dim>::Zero();
      detail::Spin<Dim> moment_i = detail::zero_spin<Dim>();
      // particle pairs (i, j > i), ascending j; the state of candidate q is pair_*_[q]
      for (; pair < pairs.size() && pairs[pair].first == i; ++pair) {
        const Index j = pairs[pair].second;
        const Vec<Dim> xj = p.position(ParticleId(j));
        const Real rj = r[std::size_t(j)];
        std::uint8_t& active = pair_state_.active[pair];
        if (!active && clearly_apart(xi, ri, xj, rj)) continue;  // and was: no square root
        const auto g = particle_pair_geometry<Dim>(xi, ri, xj, rj);
        if (!pair_state_.engage(pair, g.overlap > 0, bond_new)) continue;
        ContactHistory<Dim>& h = pair_state_.history[pair];
        const Real li = ri - 0.5 * g.overlap, lj = rj - 0.5 * g.overlap;
        ContactKinematics<Dim> k;
        k.normal = g.normal;
        k.overlap = g.overlap;
        k.point = xi - li * g.normal;
        // v_i + ω_i × (−l_i n) − v_j − ω_j × (l_j n)
        k.relative_velocity = vi - p.velocity(ParticleId(j)) -
                              detail::spin_cross<Dim>(li * wi + lj * detail::spin_of<Dim>(w, j), g.normal);
        k.effective_mass = mi * m[std::size_t(j)] / (mi + m[std::size_t(j)]);
        k.effective_radius = std::min(ri, rj);
        k.area = contact_area<Dim>(k.effective_radius, thickness_);
        k.dt = dt;
        k.dt_velocity = dt_velocity;
        k.with_stored_energy = with_stored_energy;
        Vec<Dim> force;
        active = respond(h, k, force);
        if (!active) continue;  // the law separated it (and emptied its history)
        ++pair_state_.n_active;
        pair_state_.output[pair] = {g.normal, force, g.overlap};
        force_i += force;
        for (int d = 0; d < Dim; ++d) f[std::size_t(j) * Dim + d] -= force[d];
        // moments (−l_i n) × F on i and (l_j n) × (−F) on j
        const detail::Spin<Dim> nf = detail::moment_of<Dim>(g.normal, force);
        moment_i -= li * nf;
        detail::add_spin<Dim>(moment, j, detail::Spin<Dim>(-lj * nf));
      }
      // plane walls, ascending wall
      for (; wall_pair < wall_pairs_.size() && wall_pairs_[wall_pair].first == i; ++wall_pair) {
        const Index wall_id = wall_pairs_[wall_pair].second;
        const PlaneWall<Dim>& wall = walls_[std::size_t(wall_id)];
        const Real d = wall.distance(xi);
        if (!wall_state_.engage(wall_pair, d < ri, bond_new)) continue;
        ContactHistory<Dim>& h = wall_state_.history[wall_pair];
        std::uint8_t& active = wall_state_.active[wall_pair];
        ContactKinematics<Dim> k;
        k.normal = wall.normal();
        k.overlap = ri - d;
        k.point = xi - d * wall.normal();
        k.relative_velocity = vi - d * detail::spin_cross<Dim>(wi, wall.normal());
        k.effective_mass = mi;
        k.effective_radius = ri;
        k.area = contact_area<Dim>(ri, thickness_);
        k.dt = dt;
        k.dt_velocity = dt_velocity;
        k.with_stored_energy = with_stored_energy;
        Vec<Dim> force;
        active = respond(h, k, force);
        if (!active) continue;
        ++wall_state_.n_active;
        wall_state_.output[wall_pair] = {wall.normal(), force, k.overlap};
        force_i += force;
        moment_i -= d * detail::moment_of<Dim>(wall.normal(), force);
        wall_force_[std::size_t(wall_id)] -= force;
      }
      for (int d = 0; d < Dim; ++d) f[std::size_t(i) * Dim + d] += force_i[d];
      detail::add_spin<Dim>(moment, i, moment_i);
      // block contacts: the nearest point of every candidate facet, one contact per feature
      if (facet == facet_pairs.size() || facet_pairs[facet].first != i) continue;
      hits_.clear();
      for (; facet < facet_pairs.size() && facet_pairs[facet].first == i; ++facet) {
        // the facet lies within its box of the last build grown by skin/2 (its nodes moved less):
        // a particle farther than r from that is not touching it
        const Index fi = facet_pairs[facet].second;
        if (!box_within_skin<Dim>(x, r, i, box_lo_, box_hi_, fi, 0.5 * skin_)) continue;
        const Facet& facet_i = boundary.facets()[std::size_t(fi)];
        if (beyond_reach(facet_i, xi, ri, nodes)) continue;
        const BlockPoint<Dim> bp = nearest_point(facet_i, xi, nodes);
        if (const Real d = bp.distance; d < ri && d > -ri) hits_.push_back(bp);
      }
      select_features();
      const std::size_t old_begin = old;
      for (const BlockPoint<Dim>& bp : hits_) {
        Contact<Dim> c;
        c.particle = i;
        c.block = bp;
        const ContactHistory<Dim>* h = find_old(c);
        if (h) c.history = *h;
        else c.history = inherited(i, old_begin, bp, bond_new);
        const Real lever = bp.distance;
        ContactKinematics<Dim> k;
        k.normal = bp.normal;
        k.overlap = ri - bp.distance;
        k.point = bp.point;
        Vec<Dim> vb = Vec<Dim>::Zero();
        Real inv_b = 0;
        for (int a = 0; a < bp.n_nodes; ++a) {
          const std::size_t n = std::size_t(bp.nodes[std::size_t(a)]);
          const Real wa = bp.weights[std::size_t(a)];
          vb += wa * Eigen::Map<const Vec<Dim>>(nodes.velocity.data() + n * Dim);
          inv_b += wa * wa * mean_inverse_mass(nodes, n);
        }
        k.relative_velocity = vi - lever * detail::spin_cross<Dim>(wi, bp.normal) - vb;
        k.effective_mass = 1 / (1 / mi + inv_b);
        k.effective_radius = ri;
        k.area = contact_area<Dim>(ri, thickness_);
        k.dt = dt;
        k.dt_velocity = dt_velocity;
        k.with_stored_energy = with_stored_energy;
        if (!respond(c.history, k, c.force)) continue;
        c.normal = bp.normal;
        c.overlap = k.overlap;
        for (int d = 0; d < Dim; ++d) f[std::size_t(i) * Dim + d] += c.force[d];
        detail::add_spin<Dim>(moment, i, detail::Spin<Dim>(-lever * detail::moment_of<Dim>(bp.normal, c.force)));
        for (int a = 0; a < bp.n_nodes; ++a) {
          const std::size_t n = std::size_t(bp.nodes[std::size_t(a)]);
          for (int d = 0; d < Dim; ++d) nodes.force[n * Dim + d] -= bp.weights[std::size_t(a)] * c.force[d];
        }
        block_contacts_.push_back(c);
      }
    }
    // block contacts whose feature the particle left (or that a conversion took away): one last
    // call of the law, apart, at the feature's points now, so that it books the last step of the
    // dashpot and releases the shear spring
    for (std::size_t o = 0; o < previous_.size(); ++o) {
      if (matched_[o]) continue;
      Contact<Dim>& c = previous_[o];
      const Index i = c.particle;
      Vec<Dim> point = Vec<Dim>::Zero(), vb = Vec<Dim>::Zero();
      Real inv_b = 0;
      for (int a = 0; a < c.block.n_nodes; ++a) {
        const std::size_t n = std::size_t(c.block.nodes[std::size_t(a)]);
        const Real wa = c.block.weights[std::size_t(a)];
        point += wa * Eigen::Map<const Vec<Dim>>(nodes.position.data() + n * Dim);
        vb += wa * Eigen::Map<const Vec<Dim>>(nodes.velocity.data() + n * Dim);
        inv_b += wa * wa * mean_inverse_mass(nodes, n);
      }
      const Real lever = (p.position(ParticleId(i)) - point).dot(c.normal);
      ContactKinematics<Dim> k;
      k.normal = c.normal;
      k.overlap = std::min<Real>(0, r[std::size_t(i)] - lever);
      k.point = point;
      k.relative_velocity = p.velocity(ParticleId(i)) - lever * detail::spin_cross<Dim>(detail::spin_of<Dim>(w, i), c.normal) - vb;
      k.effective_mass = 1 / (1 / m[std::size_t(i)] + inv_b);
      k.effective_radius = r[std::size_t(i)];
      k.area = contact_area<Dim>(r[std::size_t(i)], thickness_);
      k.dt = dt;
      k.dt_velocity = dt_velocity;
      k.with_stored_energy = with_stored_energy;
      c.history.bonded = false;  // a bond whose feature is gone is broken
      Vec<Dim> unused;
      (void)respond(c.history, k, unused);
    }
    if (faces_) faces_->compute(law_, boundary, nodes, dt, dt_velocity, with_stored_energy, result);
    result.stored_energy += stored;
    result.slip_work += slip;
    result.damping_work += damping;
    return result;
  }

 private:
  /// contacts(): the active pairs and wall contacts, and the block contacts, in key order.
  void assemble_contacts() const {
    contacts_.clear();
    auto add_active = [&](const detail::AlignedContacts<Dim>& state, const std::vector<CandidatePair>& list, bool walls) {
      for (std::size_t q = 0; q < list.size(); ++q) {
        if (!state.active[q]) continue;
        Contact<Dim> c;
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
    std::stable_sort(contacts_.begin(), contacts_.end(), [](const Contact<Dim>& a, const Contact<Dim>& b) {
      return a.particle != b.particle ? a.particle < b.particle : a.kind() < b.kind();
    });
    contacts_stale_ = false;
  }

  /// Whether two spheres are apart by more than rounding (the exact test is the overlap's sign).
  static bool clearly_apart(const Vec<Dim>& xi, Real ri, const Vec<Dim>& xj, Real rj) {
    const Real reach = ri + rj;
    return (xi - xj).squaredNorm() > reach * reach * (1 + 1e-12);
  }

  /// Books the energy of a vanished contact's shear spring as slip (it relaxes by sliding).
  void release(const ContactHistory<Dim>& h, Real radius, ContactPassResult& result) const {
    result.slip_work += shear_spring_energy(law_, h, contact_area<Dim>(radius, thickness_));
  }

  static Real mean_inverse_mass(const NodeFields& nodes, std::size_t n) { return nodes.mean_inverse_mass<Dim>(n); }

  /// Whether a triangle is clearly (by 1e-6 r, far above rounding) farther than r from x: the
  /// exact classification of nearest_point() is then not needed.
  static bool beyond_reach(const Facet& facet, const Vec<Dim>& x, Real r, const NodeFields& nodes) {
    if constexpr (Dim == 3) {
      if (facet.size != 3) return false;
      auto at = [&](int a) {
        return Vec<3>(Eigen::Map<const Vec<3>>(nodes.position.data() + std::size_t(facet.nodes[std::size_t(a)]) * 3));
      };
      const Real reach = r * (1 + 1e-6);
      return squared_distance_to_triangle(x, at(0), at(1), at(2)) > reach * reach;  // false for NaN
    } else {
      (void)facet, (void)x, (void)r, (void)nodes;
      return false;
    }
  }

  BlockPoint<Dim> nearest_point(const Facet& facet, const Vec<Dim>& x, const NodeFields& nodes) const {
    auto at = [&](int a) {
      return Vec<Dim>(Eigen::Map<const Vec<Dim>>(nodes.position.data() + std::size_t(facet.nodes[std::size_t(a)]) * Dim));
    };
    if constexpr (Dim == 2) {
      return nearest_on_edge(x, at(0), at(1), facet.nodes[0], facet.nodes[1]);
    } else {
      if (facet.size == 3)
        return nearest_on_triangle(x, {at(0), at(1), at(2)}, {facet.nodes[0], facet.nodes[1], facet.nodes[2]});
      return nearest_on_quad(x, {at(0), at(1), at(2), at(3)}, facet.nodes);
    }
  }

  /// One contact per feature: drop edge and vertex points held by a touched facet's interior
  /// (or, for a vertex, by a kept edge), merge repeats, and sort by the feature's nodes.
  void select_features() {
    auto held = [&](const BlockPoint<Dim>& bp) {
      for (const auto& o : hits_)
        if (int(o.feature) < int(bp.feature) && nodes_within(bp, o)) return true;
      return false;
    };
    kept_.clear();
    for (const auto& bp : hits_)
      if (bp.feature == Feature::facet || !held(bp)) kept_.push_back(bp);
    std::sort(kept_.begin(), kept_.end(), [](const BlockPoint<Dim>& a, const BlockPoint<Dim>& b) { return a.nodes < b.nodes; });
    kept_.erase(std::unique(kept_.begin(), kept_.end(),
                            [](const BlockPoint<Dim>& a, const BlockPoint<Dim>& b) { return a.nodes == b.nodes; }),
                kept_.end());
    hits_.swap(kept_);
  }

  /// The history of a vanished block contact of particle i that shares a node with bp (the same
  /// surface, a new feature of it); a fresh one otherwise.
  ContactHistory<Dim> inherited(Index i, std::size_t old_begin, const BlockPoint<Dim>& bp, bool bond_new) {
    for (std::size_t o = old_begin; o < previous_.size() && previous_[o].particle == i; ++o) {
      if (matched_[o] || !previous_[o].with_block()) continue;
      const auto& ob = previous_[o].block;
      bool shares = false;
      for (int a = 0; a < bp.n_nodes; ++a)
        for (int b = 0; b < ob.n_nodes; ++b) shares = shares || bp.nodes[std::size_t(a)] == ob.nodes[std::size_t(b)];
      // a contact still present under its own key is matched later: only take a vanished one
      bool still_present = false;
      for (const auto& h : hits_) still_present = still_present || h.nodes == ob.nodes;
      if (shares && !still_present) {
        matched_[o] = 1;
        return previous_[o].history;
      }
    }
    ContactHistory<Dim> h;
    h.bonded = bond_new;
    return h;
  }

  bool needs_rebuild(const ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeFields& nodes) const {
    if (!grid_ || walls_changed_ || boundary.version() != boundary_version_ || p.size() != built_particles_) return true;
    if (grid_->needs_rebuild(p.positions())) return true;
    return moved_beyond<Dim>(boundary.nodes(), nodes.position, node_x_at_build_, 0.5 * skin_);
  }

  void rebuild(const ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeFields& nodes) {
    const auto x = p.positions();
    const auto r = p.radius();
    // the nodes that particles can touch (where they are now), and the facets' boxes
    boundary_version_ = boundary.version();
    Vec<Dim> lo = Vec<Dim>::Constant(infinity), hi = Vec<Dim>::Constant(-infinity);
    gather_positions<Dim>(boundary.nodes(), nodes.position, node_x_at_build_, lo, hi);
    for (Index i = 0; i < p.size(); ++i)
      for (int k = 0; k < Dim; ++k) {
        lo[k] = std::min(lo[k], x[std::size_t(i) * Dim + k]);
        hi[k] = std::max(hi[k], x[std::size_t(i) * Dim + k]);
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
    grid_->build(x, r);
    facet_boxes<Dim>(boundary, nodes.position, box_lo_, box_hi_);
    grid_->build_facets(x, r, box_lo_, box_hi_);
    // wall candidates: closer than r + skin (a handful of walls: every particle against each)
    wall_pairs_.clear();
    for (Index i = 0; i < p.size(); ++i)
      for (std::size_t wi = 0; wi < walls_.size(); ++wi)
        if (walls_[wi].distance(p.position(ParticleId(i))) < r[std::size_t(i)] + skin_) wall_pairs_.emplace_back(i, Index(wi));
    walls_changed_ = false;
    built_particles_ = p.size();
    estimate_stiffness(p, boundary, nodes);
  }

  void estimate_stiffness(const ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeFields& nodes) {
    const auto r = p.radius();
    const auto m = p.mass();
    const auto I = p.inertia();
    lambda_.assign(std::size_t(p.size()), 0);
    node_lambda_.assign(nodes.position.size() / Dim, 0);
    contact_omega2_ = 0;  // the fastest single contact among the candidates: its duration sets the resolution
    for (const auto& [i, j] : grid_->pairs()) {
      const SpringStiffness s = law_.stiffness(contact_area<Dim>(std::min(r[std::size_t(i)], r[std::size_t(j)]), thickness_));
      const Real inv = 1 / m[std::size_t(i)] + 1 / m[std::size_t(j)];
      const Real rot = r[std::size_t(i)] * r[std::size_t(i)] / I[std::size_t(i)] + r[std::size_t(j)] * r[std::size_t(j)] / I[std::size_t(j)];
      const Real l = std::max(s.normal * inv, s.shear * (inv + rot));
      lambda_[std::size_t(i)] += l;
      lambda_[std::size_t(j)] += l;
      contact_omega2_ = std::max(contact_omega2_, l);
    }
    for (const auto& [i, fi] : grid_->facet_pairs()) {
      const Facet& fc = boundary.facets()[std::size_t(fi)];
      Real inv_b = 0;
      for (int q = 0; q < fc.size; ++q) inv_b = std::max(inv_b, mean_inverse_mass(nodes, std::size_t(fc.nodes[std::size_t(q)])));
      const SpringStiffness s = law_.stiffness(contact_area<Dim>(r[std::size_t(i)], thickness_));
      const Real inv = 1 / m[std::size_t(i)] + inv_b;
      const Real rot = r[std::size_t(i)] * r[std::size_t(i)] / I[std::size_t(i)];
      const Real l = std::max(s.normal * inv, s.shear * (inv + rot));
      lambda_[std::size_t(i)] += l;
      contact_omega2_ = std::max(contact_omega2_, l);
      for (int q = 0; q < fc.size; ++q) {
        const std::size_t n = std::size_t(fc.nodes[std::size_t(q)]);
        const Real inv_n = mean_inverse_mass(nodes, n);
        if (inv_n > 0) node_lambda_[n] += std::max(s.normal, s.shear) * (inv_n + 1 / m[std::size_t(i)]);
      }
    }
    // a contact of particle i with something rigid (a plane wall)
    auto rigid = [&](Index i) {
      const SpringStiffness s = law_.stiffness(contact_area<Dim>(r[std::size_t(i)], thickness_));
      const Real inv = 1 / m[std::size_t(i)];
      return std::max(s.normal * inv, s.shear * (inv + r[std::size_t(i)] * r[std::size_t(i)] / I[std::size_t(i)]));
    };
    for (const auto& [i, wi] : wall_pairs_) {
      lambda_[std::size_t(i)] += rigid(i);
      contact_omega2_ = std::max(contact_omega2_, rigid(i));
    }
    // at least one such contact: a particle without candidates (a pure DEM scene whose
    // particles start apart) still gets a finite step, until a rebuild finds some
    for (Index i = 0; i < p.size(); ++i) lambda_[std::size_t(i)] = std::max(lambda_[std::size_t(i)], rigid(i));
    particle_lambda_ = 0;
    stiffest_particle_ = -1;
    for (std::size_t i = 0; i < lambda_.size(); ++i)
      if (lambda_[i] > particle_lambda_) particle_lambda_ = lambda_[i], stiffest_particle_ = Index(i);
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
       box_hi_, lambda_, node_lambda_, combined_node_lambda_);
    std::uint8_t has_faces = faces_.has_value();
    ar(has_faces);
    if constexpr (Archive::loading)
      if (has_faces != std::uint8_t(faces_.has_value()))
        ar.fail(has_faces ? "it holds face contacts, which this model does not enable"
                          : "it holds no face contacts, which this model enables");
    if (faces_) faces_->serialize(ar);
    ar(particle_lambda_, contact_omega2_, stiffest_particle_, build_seconds_, boundary_version_, built_particles_,
       first_pass_);
    if constexpr (Archive::loading) ar.expect_size("wall forces", wall_force_.size(), walls_.size());
  }

 private:
  Law law_;
  Real thickness_ = 1, skin_ = 0;
  std::optional<CellGrid<Dim>> grid_;
  Vec<Dim> grid_lo_ = Vec<Dim>::Zero(), grid_hi_ = Vec<Dim>::Zero();
  Real grid_skin_ = 0;
  // particle pairs and particle–wall pairs: state aligned with the candidate lists
  detail::AlignedContacts<Dim> pair_state_, wall_state_;
  std::vector<CandidatePair> old_pairs_, wall_pairs_, old_wall_pairs_;  ///< (particle, wall)
  std::vector<PlaneWall<Dim>> walls_;
  std::vector<Vec<Dim>> wall_force_;
  bool walls_changed_ = false;
  // block contacts (few): keyed records, matched from pass to pass
  std::vector<Contact<Dim>> block_contacts_, previous_;
  mutable std::vector<Contact<Dim>> contacts_;
  mutable bool contacts_stale_ = false;
  std::vector<char> matched_;
  std::vector<BlockPoint<Dim>> hits_, kept_;
  std::vector<Real> node_x_at_build_, box_lo_, box_hi_;
  std::vector<Real> lambda_, node_lambda_, combined_node_lambda_;
  std::optional<FaceContact<Dim>> faces_;
  Real particle_lambda_ = 0, contact_omega2_ = 0, steps_per_collision_ = -1;
  Index stiffest_particle_ = -1;
  double build_seconds_ = 0;
  Index boundary_version_ = -1, built_particles_ = -1;
  bool first_pass_ = true;
};

}  // namespace femdem::contact
