#pragma once
/// \file contact/contact_record.hpp
/// What the detector keeps of a contact: the record of one contact of a particle (Contact), the
/// order contacts are kept in, the state of a candidate list kept in arrays aligned with it
/// (AlignedContacts), and the spin algebra of 2D and 3D (a scalar about z, a vector).
#include "femdem/contact/kinematics.hpp"
#include "femdem/contact/broad_phase/candidate_pairs.hpp"
#include "femdem/contact/narrow_phase/block_point.hpp"
#include "femdem/core/error.hpp"
#include "femdem/core/parallel.hpp"

#include <algorithm>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

namespace femdem::contact {

/// One contact of a particle; History: the law's (contact/concepts.hpp).
template <int Dim, class History = ContactHistory<Dim>>
struct Contact {
  Index particle = -1;
  Index partner = -1;    ///< the other particle, or -1
  Index wall = -1;       ///< the plane wall, or -1
  BlockPoint<Dim> block; ///< block contacts: the feature, its nodes and weights
  History history;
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
template <int Dim, class History>
inline int compare_keys(const Contact<Dim, History>& a, const Contact<Dim, History>& b) {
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
template <int Dim, class History = ContactHistory<Dim>>
struct AlignedContacts {
  struct Output {
    Vec<Dim> normal, force;
    Real overlap;
  };
  std::vector<History> history;  ///< empty (default) unless active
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
  /// contact that is no longer a candidate is handed to released(candidate, history), in the
  /// order of `before`. Chunks of `before` run on `threads`, each from its first candidate's
  /// place in `after` (the merge's position there: the same moves for any chunks).
  template <class Released>
  void carry(const std::vector<CandidatePair>& before, const std::vector<CandidatePair>& after, Released&& released,
             int threads = 1) {
    old_history_.swap(history);
    old_active_.swap(active);
    history.assign(after.size(), History{});
    active.assign(after.size(), 0);
    output.resize(after.size());
    const auto lost = parallel::map_chunks<std::vector<std::size_t>>(Index(old_active_.size()), threads, [&](Index lo, Index hi) {
      std::vector<std::size_t> gone;
      std::size_t q = std::size_t(std::lower_bound(after.begin(), after.end(), before[std::size_t(lo)]) - after.begin());
      for (std::size_t o = std::size_t(lo); o < std::size_t(hi); ++o) {
        if (!old_active_[o]) continue;
        while (q < after.size() && after[q] < before[o]) ++q;
        if (q < after.size() && after[q] == before[o]) {
          history[q] = old_history_[o];
          active[q] = 1;
        } else {
          gone.push_back(o);
        }
      }
      return gone;
    });
    for (const auto& part : lost)
      for (std::size_t o : part) released(before[o], old_history_[o]);
  }

 private:
  std::vector<History> old_history_;
  std::vector<std::uint8_t> old_active_;
};
}  // namespace detail

}  // namespace femdem::contact
