#pragma once
/// \file contact/contact_detector.hpp
/// ContactDetector<Dim, Law>: the public component that composes the broad phase (CellGrid,
/// a Verlet list of particle pairs and particle–facet pairs), the narrow phases (particle–particle,
/// particle–edge in 2D, particle–face in 3D) and the contact law, and keeps each contact's history
/// from step to step. The library owns the loops: one pass per step, in ascending particle order,
/// so that the forces are the same bits on every run.
///
/// Particle–block contacts. Each candidate facet reports the point of it nearest to the centre
/// (BlockPoint: a facet's interior, an edge or a vertex). A particle touching a vertex or two edges
/// at once then gets exactly one contact per feature: an edge or vertex point is dropped when a
/// facet the particle touches in its interior holds it (the collinear neighbour of an edge), and
/// the same vertex reached from several facets is one contact. A contact whose feature changes
/// (rolling from an edge over a vertex onto the next edge) takes over the history of the contact
/// it replaces when the two share a node, so that friction is not reset at every mesh node.
#include "femdem/contact/boundary.hpp"
#include "femdem/contact/broad_phase/cell_grid.hpp"
#include "femdem/contact/concepts.hpp"
#include "femdem/contact/narrow_phase/particle_edge.hpp"
#include "femdem/contact/narrow_phase/particle_face.hpp"
#include "femdem/contact/narrow_phase/particle_particle.hpp"
#include "femdem/dem/particle_set.hpp"

#include <algorithm>
#include <optional>
#include <span>
#include <vector>

namespace femdem::contact {

/// The block's nodes as the detector sees them (n_nodes × Dim, node-major); `force` receives the
/// contact forces on the nodes (added).
struct NodeFields {
  std::span<const Real> position;
  std::span<const Real> velocity;
  std::span<const Real> inverse_mass;  ///< per dof, 0 where constrained
  std::span<Real> force;
};

/// One step's contact energies.
struct ContactPassResult {
  Real stored_energy = 0;  ///< in the springs now
  Real slip_work = 0;      ///< dissipated by sliding this step
  Real damping_work = 0;   ///< dissipated by the dashpots this step
  bool rebuilt = false;    ///< the candidate lists were rebuilt (the stable step may change)
};

template <int Dim>
struct Contact {
  Index particle = -1;
  Index partner = -1;    ///< the other particle, or -1 for a block contact
  BlockPoint<Dim> block; ///< block contacts: the feature, its nodes and weights
  ContactHistory<Dim> history;
  Vec<Dim> normal = Vec<Dim>::Zero();
  Vec<Dim> force = Vec<Dim>::Zero();  ///< on the particle, this step
  Real overlap = 0;
  [[nodiscard]] bool with_block() const { return partner < 0; }
};

namespace detail {
/// (particle, pairs before blocks, partner or feature nodes): the order contacts are kept in.
template <int Dim>
inline int compare_keys(const Contact<Dim>& a, const Contact<Dim>& b) {
  if (a.particle != b.particle) return a.particle < b.particle ? -1 : 1;
  if (a.with_block() != b.with_block()) return a.with_block() ? 1 : -1;
  if (!a.with_block()) return a.partner == b.partner ? 0 : (a.partner < b.partner ? -1 : 1);
  for (std::size_t k = 0; k < 4; ++k)
    if (a.block.nodes[k] != b.block.nodes[k]) return a.block.nodes[k] < b.block.nodes[k] ? -1 : 1;
  return 0;
}

template <int Dim>
inline Vec<Dim> spin_velocity(std::span<const Real> w, Index i, const Vec<Dim>& r) {
  if constexpr (Dim == 2) {
    const Real wz = w[std::size_t(i)];
    return Vec<2>(-wz * r[1], wz * r[0]);
  } else {
    return Eigen::Map<const Vec<3>>(w.data() + std::size_t(i) * 3).cross(r);
  }
}

template <int Dim>
inline void add_moment(std::span<Real> moment, Index i, const Vec<Dim>& r, const Vec<Dim>& f) {
  if constexpr (Dim == 2) moment[std::size_t(i)] += r[0] * f[1] - r[1] * f[0];
  else Eigen::Map<Vec<3>>(moment.data() + std::size_t(i) * 3) += r.cross(f);
}

/// The history carried onto this step's tangent plane, its magnitude kept.
template <int Dim>
inline void rotate_onto(ContactHistory<Dim>& h, const Vec<Dim>& n) {
  const Real before2 = h.shear_force.squaredNorm();
  if (before2 == 0) return;
  h.shear_force -= h.shear_force.dot(n) * n;
  const Real after2 = h.shear_force.squaredNorm();
  h.shear_force *= after2 > 0 ? std::sqrt(before2 / after2) : 0;
}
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
  [[nodiscard]] const std::vector<Contact<Dim>>& contacts() const { return contacts_; }
  [[nodiscard]] Index size() const { return Index(contacts_.size()); }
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
  [[nodiscard]] const std::vector<Real>& node_lambda() const { return node_lambda_; }

  /// Forces of all contacts on the particles (forces(), moments(), added) and on the block's
  /// nodes (nodes.force, added), from positions at the end of the step and the velocities over it.
  ContactPassResult compute(ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeFields& nodes, Real dt) {
    ContactPassResult result;
    const auto x = p.positions();
    const auto r = p.radius();
    if (skin_ == 0 && p.size() > 0) {
      Real mean = 0;
      for (Real ri : r) mean += ri;
      skin_ = 0.25 * mean / Real(p.size());
    }
    if (needs_rebuild(p, boundary, nodes)) {
      rebuild(p, boundary, nodes);
      result.rebuilt = true;
    }
    const auto v = p.velocities();
    const auto w = p.angular_velocities();
    const auto m = p.mass();
    const auto inertia = p.inertia();
    auto f = p.forces();
    auto moment = p.moments();
    const auto& pairs = grid_->pairs();
    const auto& facet_pairs = grid_->facet_pairs();
    previous_.swap(contacts_);
    contacts_.clear();
    matched_.assign(previous_.size(), 0);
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
    auto respond = [&](Contact<Dim>& c, const ContactKinematics<Dim>& k) {
      detail::rotate_onto<Dim>(c.history, k.normal);
      const ContactResponse<Dim> resp = law_.force(k, c.history);
      result.slip_work += resp.slip_dissipation;
      result.damping_work += resp.damping_dissipation;
      if (resp.separated) return false;
      result.stored_energy += resp.stored_energy;
      c.force = resp.force;
      return true;
    };

    for (Index i = 0; i < p.size(); ++i) {
      const Vec<Dim> xi = p.position(ParticleId(i));
      const Vec<Dim> vi = p.velocity(ParticleId(i));
      const Real ri = r[std::size_t(i)], mi = m[std::size_t(i)];
      // particle pairs (i, j > i), ascending j
      for (; pair < pairs.size() && pairs[pair].first == i; ++pair) {
        const Index j = pairs[pair].second;
        const Vec<Dim> xj = p.position(ParticleId(j));
        const Real rj = r[std::size_t(j)];
        const auto g = particle_pair_geometry<Dim>(xi, ri, xj, rj);
        Contact<Dim> c;
        c.particle = i;
        c.partner = j;
        const ContactHistory<Dim>* h = find_old(c);
        if (h) c.history = *h;
        else if (g.overlap > 0) c.history.bonded = bond_new;
        if (g.overlap <= 0 && !c.history.bonded) {
          if (h) release(*h, std::min(ri, rj), result);
          continue;
        }
        const Real li = ri - 0.5 * g.overlap, lj = rj - 0.5 * g.overlap;
        ContactKinematics<Dim> k;
        k.normal = g.normal;
        k.overlap = g.overlap;
        k.point = xi - li * g.normal;
        k.relative_velocity = vi + detail::spin_velocity<Dim>(w, i, Vec<Dim>(-li * g.normal)) -
                              p.velocity(ParticleId(j)) - detail::spin_velocity<Dim>(w, j, Vec<Dim>(lj * g.normal));
        k.effective_mass = mi * m[std::size_t(j)] / (mi + m[std::size_t(j)]);
        k.effective_radius = std::min(ri, rj);
        k.area = contact_area<Dim>(k.effective_radius, thickness_);
        k.dt = dt;
        if (!respond(c, k)) continue;
        c.normal = g.normal;
        c.overlap = g.overlap;
        for (int d = 0; d < Dim; ++d) {
          f[std::size_t(i) * Dim + d] += c.force[d];
          f[std::size_t(j) * Dim + d] -= c.force[d];
        }
        detail::add_moment<Dim>(moment, i, Vec<Dim>(-li * g.normal), c.force);
        detail::add_moment<Dim>(moment, j, Vec<Dim>(lj * g.normal), Vec<Dim>(-c.force));
        contacts_.push_back(c);
      }
      // block contacts: the nearest point of every candidate facet, one contact per feature
      hits_.clear();
      for (; facet < facet_pairs.size() && facet_pairs[facet].first == i; ++facet) {
        // the facet lies within its box of the last build grown by skin/2 (its nodes moved less):
        // a particle farther than r from that is not touching it
        const Index fi = facet_pairs[facet].second;
        if (!box_within_skin<Dim>(x, r, i, box_lo_, box_hi_, fi, 0.5 * skin_)) continue;
        const BlockPoint<Dim> bp = nearest_point(boundary.facets()[std::size_t(fi)], xi, nodes);
        if (const Real d = bp.distance; d < ri && d > -ri) hits_.push_back(bp);
      }
      select_features();
      const std::size_t first_block = contacts_.size();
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
        k.relative_velocity = vi + detail::spin_velocity<Dim>(w, i, Vec<Dim>(-lever * bp.normal)) - vb;
        k.effective_mass = 1 / (1 / mi + inv_b);
        k.effective_radius = ri;
        k.area = contact_area<Dim>(ri, thickness_);
        k.dt = dt;
        if (!respond(c, k)) continue;
        c.normal = bp.normal;
        c.overlap = k.overlap;
        for (int d = 0; d < Dim; ++d) f[std::size_t(i) * Dim + d] += c.force[d];
        detail::add_moment<Dim>(moment, i, Vec<Dim>(-lever * bp.normal), c.force);
        for (int a = 0; a < bp.n_nodes; ++a) {
          const std::size_t n = std::size_t(bp.nodes[std::size_t(a)]);
          for (int d = 0; d < Dim; ++d) nodes.force[n * Dim + d] -= bp.weights[std::size_t(a)] * c.force[d];
        }
        contacts_.push_back(c);
      }
      (void)first_block;
      (void)inertia;
    }
    // contacts gone without a last call (a particle left a facet's reach): their springs relax
    for (std::size_t o = 0; o < previous_.size(); ++o)
      if (!matched_[o]) {
        const Contact<Dim>& c = previous_[o];
        release(c.history, c.with_block() ? r[std::size_t(c.particle)]
                                          : std::min(r[std::size_t(c.particle)], r[std::size_t(c.partner)]), result);
      }
    return result;
  }

 private:
  /// Books the energy of a vanished contact's shear spring as slip (it relaxes by sliding).
  void release(const ContactHistory<Dim>& h, Real radius, ContactPassResult& result) const {
    const Real ks = law_.stiffness(contact_area<Dim>(radius, thickness_)).shear;
    if (ks > 0) result.slip_work += 0.5 * h.shear_force.squaredNorm() / ks;
  }

  static Real mean_inverse_mass(const NodeFields& nodes, std::size_t n) {
    Real s = 0;
    for (int d = 0; d < Dim; ++d) s += nodes.inverse_mass[n * Dim + d];
    return s / Dim;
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
    if (!grid_ || boundary.version() != boundary_version_ || p.size() != built_particles_) return true;
    if (grid_->needs_rebuild(p.positions())) return true;
    const Real limit2 = 0.25 * skin_ * skin_;
    for (std::size_t a = 0; a < boundary_nodes_.size(); ++a) {
      const std::size_t n = std::size_t(boundary_nodes_[a]);
      Real d2 = 0;
      for (int k = 0; k < Dim; ++k) {
        const Real d = nodes.position[n * Dim + k] - node_x_at_build_[a * Dim + k];
        d2 += d * d;
      }
      if (d2 > limit2) return true;
    }
    return false;
  }

  void rebuild(const ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeFields& nodes) {
    const auto x = p.positions();
    const auto r = p.radius();
    // the nodes that particles can touch, and the facets' boxes
    if (boundary.version() != boundary_version_) {
      boundary_nodes_.clear();
      for (const Facet& fc : boundary.facets())
        for (int a = 0; a < fc.size; ++a) boundary_nodes_.push_back(fc.nodes[std::size_t(a)]);
      std::sort(boundary_nodes_.begin(), boundary_nodes_.end());
      boundary_nodes_.erase(std::unique(boundary_nodes_.begin(), boundary_nodes_.end()), boundary_nodes_.end());
      boundary_version_ = boundary.version();
    }
    node_x_at_build_.resize(boundary_nodes_.size() * Dim);
    Vec<Dim> lo = Vec<Dim>::Constant(infinity), hi = Vec<Dim>::Constant(-infinity);
    for (std::size_t a = 0; a < boundary_nodes_.size(); ++a)
      for (int k = 0; k < Dim; ++k) {
        const Real c = nodes.position[std::size_t(boundary_nodes_[a]) * Dim + k];
        node_x_at_build_[a * Dim + k] = c;
        lo[k] = std::min(lo[k], c);
        hi[k] = std::max(hi[k], c);
      }
    for (Index i = 0; i < p.size(); ++i)
      for (int k = 0; k < Dim; ++k) {
        lo[k] = std::min(lo[k], x[std::size_t(i) * Dim + k]);
        hi[k] = std::max(hi[k], x[std::size_t(i) * Dim + k]);
      }
    const Real cell = std::max<Real>(2 * p.max_radius() + skin_, 1e-12);
    if (!(lo.array() <= hi.array()).all()) lo.setZero(), hi.setConstant(cell);
    const bool inside = grid_ && (lo.array() >= grid_lo_.array()).all() && (hi.array() <= grid_hi_.array()).all();
    if (!inside) {  // a domain with room to move: a fifth of its size on each side
      const Vec<Dim> margin = (0.2 * (hi - lo)).array().max(cell);
      grid_lo_ = lo - margin;
      grid_hi_ = hi + margin;
      grid_.emplace(grid_lo_, grid_hi_, cell, skin_);
    }
    grid_->build(x, r);
    box_lo_.assign(std::size_t(boundary.size()) * Dim, 0);
    box_hi_.assign(std::size_t(boundary.size()) * Dim, 0);
    for (Index fi = 0; fi < boundary.size(); ++fi) {
      const Facet& fc = boundary.facets()[std::size_t(fi)];
      for (int k = 0; k < Dim; ++k) {
        Real a = infinity, b = -infinity;
        for (int q = 0; q < fc.size; ++q) {
          const Real c = nodes.position[std::size_t(fc.nodes[std::size_t(q)]) * Dim + k];
          a = std::min(a, c);
          b = std::max(b, c);
        }
        box_lo_[std::size_t(fi) * Dim + k] = a;
        box_hi_[std::size_t(fi) * Dim + k] = b;
      }
    }
    grid_->build_facets(x, r, box_lo_, box_hi_);
    built_particles_ = p.size();
    estimate_stiffness(p, boundary, nodes);
  }

  void estimate_stiffness(const ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary, const NodeFields& nodes) {
    const auto r = p.radius();
    const auto m = p.mass();
    const auto I = p.inertia();
    lambda_.assign(std::size_t(p.size()), 0);
    node_lambda_.assign(nodes.position.size() / Dim, 0);
    for (const auto& [i, j] : grid_->pairs()) {
      const SpringStiffness s = law_.stiffness(contact_area<Dim>(std::min(r[std::size_t(i)], r[std::size_t(j)]), thickness_));
      const Real inv = 1 / m[std::size_t(i)] + 1 / m[std::size_t(j)];
      const Real rot = r[std::size_t(i)] * r[std::size_t(i)] / I[std::size_t(i)] + r[std::size_t(j)] * r[std::size_t(j)] / I[std::size_t(j)];
      const Real l = std::max(s.normal * inv, s.shear * (inv + rot));
      lambda_[std::size_t(i)] += l;
      lambda_[std::size_t(j)] += l;
    }
    for (const auto& [i, fi] : grid_->facet_pairs()) {
      const Facet& fc = boundary.facets()[std::size_t(fi)];
      Real inv_b = 0;
      for (int q = 0; q < fc.size; ++q) inv_b = std::max(inv_b, mean_inverse_mass(nodes, std::size_t(fc.nodes[std::size_t(q)])));
      const SpringStiffness s = law_.stiffness(contact_area<Dim>(r[std::size_t(i)], thickness_));
      const Real inv = 1 / m[std::size_t(i)] + inv_b;
      const Real rot = r[std::size_t(i)] * r[std::size_t(i)] / I[std::size_t(i)];
      lambda_[std::size_t(i)] += std::max(s.normal * inv, s.shear * (inv + rot));
      for (int q = 0; q < fc.size; ++q) {
        const std::size_t n = std::size_t(fc.nodes[std::size_t(q)]);
        const Real inv_n = mean_inverse_mass(nodes, n);
        if (inv_n > 0) node_lambda_[n] += std::max(s.normal, s.shear) * (inv_n + 1 / m[std::size_t(i)]);
      }
    }
    particle_lambda_ = 0;
    for (Real l : lambda_) particle_lambda_ = std::max(particle_lambda_, l);
  }

  Law law_;
  Real thickness_ = 1, skin_ = 0;
  std::optional<CellGrid<Dim>> grid_;
  Vec<Dim> grid_lo_ = Vec<Dim>::Zero(), grid_hi_ = Vec<Dim>::Zero();
  std::vector<Contact<Dim>> contacts_, previous_;
  std::vector<char> matched_;
  std::vector<BlockPoint<Dim>> hits_, kept_;
  std::vector<Index> boundary_nodes_;
  std::vector<Real> node_x_at_build_, box_lo_, box_hi_;
  std::vector<Real> lambda_, node_lambda_;
  Real particle_lambda_ = 0;
  Index boundary_version_ = -1, built_particles_ = -1;
  bool first_pass_ = true;
};

}  // namespace femdem::contact
