#pragma once
/// \file contact/face_contact.hpp
/// FaceContact<Dim>: contact between the block's own faces — the two faces of a crack, the
/// faces of a void left by a converted element, two parts of the body pressed together — so
/// that closing cracks carry compression and friction instead of passing through each other.
///
/// The method: node to facet, both passes. Every boundary node is checked against the boundary
/// facets near it (not those it belongs to); it touches a facet when its projection falls on the
/// facet (barycentric or edge coordinates in [0, 1], with a margin of 1 % of the facet: see
/// detail::facet_margin), it lies behind the facet's plane and the two face each other (the
/// node's outward normal, the mean of its facets', against the facet's: a corner's node does not
/// catch the other block's side it slides past). Each node keeps at most one contact: the facet
/// it penetrates least (the nearest surface). Both faces' nodes look for the other face, so each
/// carries half of the contact area around it: A = ½ Σ (|f| / f's nodes) max(0, −n_f · n) over
/// the node's facets f (× thickness in 2D), its share of the boundary that faces the touched
/// facet (of normal n), projected on it.
/// Closing a flat interface by δ then presses it with normal_stiffness × δ per unit area, the
/// meaning normal_stiffness has for particles. The force goes to the node (+F) and to the facet's
/// nodes in proportion to the weights of the projection (−w_b F): the pair is momentum-neutral.
/// The springs and friction are the [contact] law's (Coulomb slip, dashpot); faces never bond.
///
/// Which pairs may touch. A node near the tip of a sharp corner lies behind the plane of the
/// corner's other side without any contact (its own body is there). So a (node, facet) pair is
/// judged once, the first time the node's projection falls on the facet: it is *admissible*
/// when the node is then in front of the facet or behind it by less than 1 % of the facet's size
/// (two faces meeting), or when the facet shares a node with the facet the node touched last
/// (sliding on along the same surface); otherwise it is excluded for as long as the pair stays a
/// candidate. Crack faces start coincident (gap 0) and are admissible; a wedge sharper than
/// about 0.6° is treated as a crack. A node more than half a facet's size behind a facet is not
/// pushed (it came through from elsewhere, or the mesh is tangled). See
/// docs/concepts/face_contact.md.
///
/// The lists: boundary nodes against the facets' boxes (CellGrid, a Verlet skin of a fifth of
/// the mean facet size), rebuilt when the boundary changes or a boundary node moved skin/2.
#include "femdem/contact/boundary.hpp"
#include "femdem/contact/broad_phase/cell_grid.hpp"
#include "femdem/contact/concepts.hpp"
#include "femdem/contact/contact_pass.hpp"
#include "femdem/contact/node_fields.hpp"

#include <algorithm>
#include <array>
#include <compare>
#include <cstdint>
#include <optional>
#include <vector>

namespace femdem::contact {

/// One face contact of the last pass: node `node` pressed into facet `facet` (its nodes).
/// History: the contact law's (contact/concepts.hpp).
template <int Dim, class History = ContactHistory<Dim>>
struct FaceContactRecord {
  Index node = -1;
  Facet facet;
  std::array<Real, 4> weights{};  ///< of the facet's nodes, at the node's projection
  Vec<Dim> normal = Vec<Dim>::Zero();  ///< the facet's outward normal
  Vec<Dim> force = Vec<Dim>::Zero();   ///< on the node (the facet's nodes take −w_b × force)
  Real overlap = 0;                    ///< how far the node is behind the facet
  History history;
};

namespace detail {
/// Where a node projects onto a facet.
template <int Dim>
struct FaceProjection {
  bool on_facet = false;  ///< the projection lies on the facet (coordinates in [0, 1])
  Real gap = 0;           ///< signed distance along the outward normal (negative: behind)
  Real size = 0;          ///< the facet's length (2D) or √area (3D)
  Vec<Dim> normal = Vec<Dim>::Zero();
  std::array<Real, 4> weights{};
};

/// How far beyond its edges (a fraction of the facet, in its coordinates) a facet still catches a
/// node. The two faces of a flat interface whose blocks spread a little differently (Poisson's
/// ratio, a transient) overhang each other at the rim by a tiny fraction of a facet (1e-5 to 1e-3
/// under rock strains); without the margin the overhanging node of each rim pair touches nothing,
/// the rim is half as stiff, and which node of a pair touches flips from step to step, each flip
/// making or losing spring energy. The weights are clamped to the facet.
inline constexpr Real facet_margin = 1e-2;

/// A coordinate on the facet, within the margin.
inline bool on_unit(Real t) { return t >= -facet_margin && t <= 1 + facet_margin; }

template <int Dim>
FaceProjection<Dim> project_on_facet(const Facet& facet, const Vec<Dim>& x, std::span<const Real> position) {
  auto at = [&](int a) {
    return Vec<Dim>(Eigen::Map<const Vec<Dim>>(position.data() + std::size_t(facet.nodes[std::size_t(a)]) * Dim));
  };
  FaceProjection<Dim> p;
  if constexpr (Dim == 2) {
    const Vec<2> a = at(0), e = at(1) - a;
    const Real l2 = e.squaredNorm();
    if (!(l2 > 0)) return p;
    p.size = std::sqrt(l2);
    p.normal = Vec<2>(e[1], -e[0]) / p.size;  // outward: to the right of a→b, as the skin orders it
    const Real t = (x - a).dot(e) / l2;
    p.on_facet = on_unit(t);
    p.gap = (x - a).dot(p.normal);
    const Real tc = std::clamp<Real>(t, 0, 1);
    p.weights = {1 - tc, tc, 0, 0};
  } else {
    // a quadrilateral as its two triangles (0 1 2) and (0 2 3); barycentric coordinates
    const int n_triangles = facet.size == 4 ? 2 : 1;
    const Vec<3> c0 = at(0);
    Real area = 0;
    Vec<3> normal_sum = Vec<3>::Zero();
    for (int q = 0; q < n_triangles; ++q) {
      const Vec<3> n = (at(q + 1) - c0).cross(at(q + 2) - c0);
      normal_sum += n;
      area += 0.5 * n.norm();
    }
    if (!(area > 0)) return p;
    p.size = std::sqrt(area);
    p.normal = normal_sum.normalized();
    for (int q = 0; q < n_triangles && !p.on_facet; ++q) {
      const Vec<3> b = at(q + 1), c = at(q + 2);
      const Vec<3> n = (b - c0).cross(c - c0);
      const Real n2 = n.squaredNorm();
      if (!(n2 > 0)) continue;
      // the sub-triangles' areas opposite each corner (the same for x and its projection)
      const Real la = (b - x).cross(c - x).dot(n) / n2, lb = (c - x).cross(c0 - x).dot(n) / n2;
      const Real lc = 1 - la - lb;
      if (!(on_unit(la) && on_unit(lb) && on_unit(lc))) continue;
      p.on_facet = true;
      p.gap = (x - c0).dot(n) / std::sqrt(n2);
      p.normal = n / std::sqrt(n2);
      auto clamp01 = [](Real v) { return std::clamp<Real>(v, 0, 1); };
      const Real wa = clamp01(la), wb = clamp01(lb), wc = clamp01(lc), s = wa + wb + wc;
      p.weights = {};
      p.weights[0] = wa / s;
      p.weights[std::size_t(q + 1)] = wb / s;
      p.weights[std::size_t(q + 2)] = wc / s;
    }
  }
  return p;
}

inline bool facet_has(const Facet& f, Index n) {
  for (int a = 0; a < f.size; ++a)
    if (f.nodes[std::size_t(a)] == n) return true;
  return false;
}

inline bool facets_share_node(const Facet& f, const Facet& g) {
  for (int a = 0; a < f.size; ++a)
    if (facet_has(g, f.nodes[std::size_t(a)])) return true;
  return false;
}

/// A facet's identity across boundary rebuilds (its index changes, its nodes do not).
inline std::array<Index, 4> facet_key(const Facet& f) {
  std::array<Index, 4> k = f.nodes;
  for (int a = 1; a < f.size; ++a)  // insertion sort of at most four
    for (int b = a; b > 0 && k[std::size_t(b)] < k[std::size_t(b - 1)]; --b) std::swap(k[std::size_t(b)], k[std::size_t(b - 1)]);
  return k;
}
}  // namespace detail

template <int Dim, class History = ContactHistory<Dim>>
class FaceContact {
 public:
  using Record = FaceContactRecord<Dim, History>;

  /// The judgement of a (node, facet) candidate: not yet made, may touch, may not.
  enum class Admission : std::uint8_t { undecided = 0, admitted = 1, excluded = 2 };

  explicit FaceContact(Real thickness = 1) : thickness_(Dim == 2 ? thickness : 1) {}

  /// The contacts of the last pass, in ascending node order.
  [[nodiscard]] const std::vector<Record>& contacts() const { return contacts_; }
  [[nodiscard]] Index size() const { return Index(contacts_.size()); }
  /// The candidate (node, facet index) pairs of the last build, ascending.
  [[nodiscard]] const std::vector<CandidatePair>& candidates() const { return candidates_; }
  [[nodiscard]] Index n_builds() const { return n_builds_; }
  [[nodiscard]] Real skin() const { return skin_; }
  /// Pairs excluded so far (a node behind a facet of its own corner when first over it).
  [[nodiscard]] Index n_excluded() const {
    return Index(std::count(admission_.begin(), admission_.end(), Admission::excluded));
  }
  /// Each node's stable-step share (as ContactDetector::node_lambda()), of the last build.
  [[nodiscard]] const std::vector<Real>& node_lambda() const { return node_lambda_; }

  /// Rebuilds the candidate lists when the boundary changed or a boundary node moved more than
  /// skin/2 since the last build; returns whether it did.
  template <class Law>
  bool update_lists(const Law& law, const BlockBoundary<Dim>& boundary, const NodeView& nodes) {
    if (!needs_rebuild(boundary, nodes)) return false;
    rebuild(boundary, nodes);
    estimate_stiffness(law, boundary, nodes);
    return true;
  }

  /// The face contacts' forces on the nodes (nodes.force, added) and their energies (added to
  /// `result`). Call update_lists() first. Chunks of boundary nodes run on set_threads()
  /// threads; the forces are added in node order afterwards (the same bits for any number).
  /// clock: the position step just taken, the velocity step of that update, whether the stored
  /// energy is wanted.
  template <class Law>
  void compute(const Law& law, const BlockBoundary<Dim>& boundary, const NodeView& nodes, const PassClock& clock,
               ContactPassResult& result);

  /// The threads of the passes (at least 1).
  void set_threads(int threads) { threads_ = std::max(1, threads); }
  /// The ranks that share a rebuild's candidate search (CellGrid::set_ranks: the same list on
  /// every rank); null, one process.
  void set_ranks(const parallel::Communicator* ranks) { ranks_ = ranks; }

 private:
  /// What one chunk of boundary nodes' pass produced, combined in chunk order.
  struct ChunkPart {
    Real stored = 0, slip = 0, damping = 0;
    std::vector<Record> contacts;
  };
  /// The contacts of slots [lo, hi): each node against the facet it penetrates least.
  template <class Law>
  void pass_chunk(ChunkPart& part, std::size_t lo, std::size_t hi, const Law& law, const BlockBoundary<Dim>& boundary,
                  const NodeView& nodes, const PassClock& clock);

  struct Key {
    Index node;
    std::array<Index, 4> facet;
    auto operator<=>(const Key&) const = default;
  };

  static Real mean_inverse_mass(const NodeView& nodes, std::size_t n) { return nodes.mean_inverse_mass<Dim>(n); }

  /// A contact that ended (the node left the facet, or found another surface): the law sees it
  /// once more, apart, with the node's and the facet's velocities now, so that it books the last
  /// step of its dashpot and releases its shear spring (as slip).
  template <class Pass>
  void last_call(Pass& pass, std::size_t s, const Record& c, const NodeView& nodes) const {
    const CarriedPoint<Dim> on_facet = carried_point<Dim>(nodes, c.facet.nodes, c.weights, c.facet.size);
    const Real inv = mean_inverse_mass(nodes, std::size_t(c.node)) + on_facet.inverse_mass;
    const auto k = make_kinematics<Dim>(
        ContactKind::face, c.normal, 0, Eigen::Map<const Vec<Dim>>(nodes.position.data() + std::size_t(c.node) * Dim),
        Vec<Dim>(Eigen::Map<const Vec<Dim>>(nodes.velocity.data() + std::size_t(c.node) * Dim) - on_facet.velocity),
        inv > 0 ? 1 / inv : 0, share_length(s), infinity, contact_area_of(s, c.normal), pass.clock);
    History h = c.history;
    pass.last_call(h, k);
  }

  /// The node's contact area against a facet of normal n: half (both faces' nodes take part)
  /// of its facets' shares projected on the contact plane, of those that face the facet.
  [[nodiscard]] Real contact_area_of(std::size_t s, const Vec<Dim>& n) const {
    Real area = 0;
    for (std::size_t q = share_start_[s]; q < share_start_[s + 1]; ++q) area += std::max<Real>(0, -shares_[q].dot(n));
    return 0.5 * area;
  }

  /// A length of the node's boundary share (the radius a law that wants one sees): the share's
  /// length in 2D, its square root in 3D.
  [[nodiscard]] Real share_length(std::size_t s) const {
    const Real a = largest_contact_area(s);
    if constexpr (Dim == 2) return a / thickness_;
    else return std::sqrt(a);
  }

  /// The most contact_area_of() can give: a facet facing all of the node's boundary share.
  [[nodiscard]] Real largest_contact_area(std::size_t s) const {
    Real area = 0;
    for (std::size_t q = share_start_[s]; q < share_start_[s + 1]; ++q) area += shares_[q].norm();
    return 0.5 * area;
  }

  bool needs_rebuild(const BlockBoundary<Dim>& boundary, const NodeView& nodes) const {
    if (boundary.version() != boundary_version_ || n_builds_ == 0) return true;
    return moved_beyond<Dim>(slot_node_, nodes.position, x_at_build_, 0.5 * skin_);
  }

  void rebuild(const BlockBoundary<Dim>& boundary, const NodeView& nodes) {
    const auto& facets = boundary.facets();
    const std::size_t n_nodes = nodes.n_nodes<Dim>();
    if (boundary.version() != boundary_version_) {
      // the boundary nodes (slots, ascending) and the contacts they keep
      std::vector<Index> old_nodes = slot_node_;
      slot_node_ = boundary.nodes();
      slot_of_.assign(n_nodes, -1);
      for (std::size_t s = 0; s < slot_node_.size(); ++s) slot_of_[std::size_t(slot_node_[s])] = Index(s);
      std::vector<std::optional<Record>> current(slot_node_.size());
      std::vector<std::optional<Facet>> last(slot_node_.size());
      for (std::size_t o = 0; o < old_nodes.size(); ++o)
        if (const Index s = slot_of_[std::size_t(old_nodes[o])]; s >= 0) {
          current[std::size_t(s)] = current_[o];
          last[std::size_t(s)] = last_facet_[o];
        }
      current_.swap(current);
      last_facet_.swap(last);
      boundary_version_ = boundary.version();
    }
    // each node's facet shares (for its contact area), its outward normal (their sum, kept for
    // the contact loop), and the facets' sizes and boxes
    slot_normal_.assign(slot_node_.size(), Vec<Dim>::Zero());
    share_start_.assign(slot_node_.size() + 1, 0);
    for (const Facet& f : facets)
      for (int a = 0; a < f.size; ++a) ++share_start_[std::size_t(slot_of_[std::size_t(f.nodes[std::size_t(a)])]) + 1];
    for (std::size_t s = 0; s < slot_node_.size(); ++s) share_start_[s + 1] += share_start_[s];
    shares_.resize(share_start_.back());
    std::vector<std::size_t> fill(share_start_.begin(), share_start_.end() - 1);
    Real total_size = 0;
    for (std::size_t fi = 0; fi < facets.size(); ++fi) {
      const Facet& f = facets[fi];
      const Real measure = facet_measure(f, nodes.position);
      total_size += Dim == 2 ? measure : std::sqrt(measure);
      const Vec<Dim> normal = facet_normal(f, nodes.position);
      for (int a = 0; a < f.size; ++a) {
        const std::size_t s = std::size_t(slot_of_[std::size_t(f.nodes[std::size_t(a)])]);
        const Real share = measure * thickness_ / f.size;
        slot_normal_[s] += share * normal;
        shares_[fill[s]++] = share * normal;
      }
    }
    facet_boxes<Dim>(boundary, nodes.position, box_lo_, box_hi_, threads_);
    const Real mean_size = facets.empty() ? 0 : total_size / Real(facets.size());
    if (skin_ == 0) skin_ = 0.2 * mean_size;
    // the boundary nodes as points (radius 0) against the facets' boxes grown by the skin
    Vec<Dim> lo = Vec<Dim>::Constant(infinity), hi = Vec<Dim>::Constant(-infinity);
    gather_positions<Dim>(slot_node_, nodes.position, x_at_build_, lo, hi);
    std::vector<Key> old_keys;
    old_keys.swap(key_at_build_);
    std::vector<Admission> old_admission;
    old_admission.swap(admission_);
    std::vector<std::size_t> order(old_keys.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return old_keys[a] < old_keys[b]; });

    candidates_.clear();
    if (!slot_node_.empty() && mean_size > 0) {
      const Real cell = std::max(mean_size, skin_);
      const Vec<Dim> margin = Vec<Dim>::Constant(cell);
      CellGrid<Dim> grid(lo - margin, hi + margin, cell, skin_);
      grid.set_threads(threads_);
      grid.set_ranks(ranks_);
      radius_.assign(slot_node_.size(), 0);
      grid.bin(x_at_build_, radius_);  // (the nodes' pairs among themselves are not wanted)
      grid.build_facets(x_at_build_, radius_, box_lo_, box_hi_);
      for (const auto& [s, f] : grid.facet_pairs()) {
        const Facet& facet = facets[std::size_t(f)];
        if (detail::facet_has(facet, slot_node_[std::size_t(s)])) continue;  // its own facet
        candidates_.emplace_back(s, f);
        key_at_build_.push_back(Key{slot_node_[std::size_t(s)], detail::facet_key(facet)});
      }
    }
    // a pair that stays a candidate keeps its judgement; a new one is judged when first over the facet
    admission_.assign(candidates_.size(), Admission::undecided);
    parallel::for_chunks(Index(candidates_.size()), threads_, [&](Index first, Index last) {
      for (std::size_t q = std::size_t(first); q < std::size_t(last); ++q) {
        const auto it = std::lower_bound(order.begin(), order.end(), key_at_build_[q],
                                         [&](std::size_t o, const Key& k) { return old_keys[o] < k; });
        if (it != order.end() && old_keys[*it] == key_at_build_[q]) admission_[q] = old_admission[*it];
      }
    });
    ++n_builds_;
  }

  static Vec<Dim> facet_normal(const Facet& f, std::span<const Real> position) {
    auto at = [&](int a) {
      return Vec<Dim>(Eigen::Map<const Vec<Dim>>(position.data() + std::size_t(f.nodes[std::size_t(a)]) * Dim));
    };
    Vec<Dim> n;
    if constexpr (Dim == 2) {
      const Vec<2> e = at(1) - at(0);
      n = Vec<2>(e[1], -e[0]);
    } else if (f.size == 3) {
      n = (at(1) - at(0)).cross(at(2) - at(0));
    } else {
      n = (at(2) - at(0)).cross(at(3) - at(1));  // a quadrilateral's: its diagonals'
    }
    const Real l = n.norm();
    return l > 0 ? Vec<Dim>(n / l) : Vec<Dim>::Zero();
  }

  static Real facet_measure(const Facet& f, std::span<const Real> position) {
    auto at = [&](int a) {
      return Vec<Dim>(Eigen::Map<const Vec<Dim>>(position.data() + std::size_t(f.nodes[std::size_t(a)]) * Dim));
    };
    if constexpr (Dim == 2) {
      return (at(1) - at(0)).norm();
    } else {
      Real area = 0;
      for (int q = 0; q + 2 < f.size; ++q) area += 0.5 * (at(q + 1) - at(0)).cross(at(q + 2) - at(0)).norm();
      return area;
    }
  }

  /// A Gershgorin share per node, as if each node touched one of its candidate facets: the node
  /// gets k (1/m_n + 1/m_b,max), each facet node b it may touch k (1/m_b + 1/m_n).
  template <class Law>
  void estimate_stiffness(const Law& law, const BlockBoundary<Dim>& boundary, const NodeView& nodes) {
    node_lambda_.assign(nodes.n_nodes<Dim>(), 0);
    std::vector<Index> touched;
    std::size_t q = 0;
    for (std::size_t s = 0; s < slot_node_.size(); ++s) {
      touched.clear();
      for (; q < candidates_.size() && candidates_[q].first == Index(s); ++q) {
        const Facet& f = boundary.facets()[std::size_t(candidates_[q].second)];
        touched.insert(touched.end(), f.nodes.begin(), f.nodes.begin() + f.size);
      }
      if (touched.empty()) continue;
      std::sort(touched.begin(), touched.end());
      touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
      const std::size_t n = std::size_t(slot_node_[s]);
      const Real inv_n = mean_inverse_mass(nodes, n);
      Real inv_max = 0;
      for (Index b : touched) inv_max = std::max(inv_max, mean_inverse_mass(nodes, std::size_t(b)));
      const Real inv = inv_n + inv_max;
      const SpringStiffness st = spring_stiffness<Dim>(
          law, {ContactKind::face, largest_contact_area(s), share_length(s), infinity, inv > 0 ? 1 / inv : 0});
      const Real k = std::max(st.normal, st.shear);
      for (Index b : touched) {
        const Real inv_b = mean_inverse_mass(nodes, std::size_t(b));
        if (inv_b > 0) node_lambda_[std::size_t(b)] += k * (inv_b + inv_n);
      }
      if (inv_n > 0) node_lambda_[n] += k * (inv_n + inv_max);
    }
  }


 public:
  /// Lists, contacts and histories, for checkpoints (core/checkpoint.hpp).
  template <class Archive>
  void serialize(Archive& ar) {
    ar(skin_, slot_node_, slot_of_, x_at_build_, box_lo_, box_hi_, radius_, slot_normal_, share_start_, shares_,
       candidates_, key_at_build_, admission_, current_, last_facet_, contacts_, node_lambda_, boundary_version_,
       n_builds_);
  }

 private:
  Real thickness_ = 1, skin_ = 0;
  std::vector<Index> slot_node_, slot_of_;  ///< boundary nodes (ascending) and each node's slot
  std::vector<Real> x_at_build_, box_lo_, box_hi_, radius_;
  std::vector<Vec<Dim>> slot_normal_;       ///< each boundary node's outward normal (unnormalised)
  std::vector<std::size_t> share_start_;    ///< per slot: its facets' shares in shares_
  std::vector<Vec<Dim>> shares_;            ///< a facet's share of the node (area / its nodes) × its normal
  std::vector<CandidatePair> candidates_;   ///< (slot, facet), ascending
  std::vector<Key> key_at_build_;           ///< aligned with candidates_
  std::vector<Admission> admission_;        ///< aligned with candidates_
  std::vector<std::optional<Record>> current_;  ///< per slot: its contact
  std::vector<std::optional<Facet>> last_facet_;  ///< per slot: the facet it touched last (its surface)
  std::vector<Record> contacts_;
  std::vector<ChunkPart> parts_;
  int threads_ = 1;
  const parallel::Communicator* ranks_ = nullptr;
  std::vector<Real> node_lambda_;
  Index boundary_version_ = -1, n_builds_ = 0;
};

}  // namespace femdem::contact

#include "femdem/contact/face_contact_pass.hpp"
