#pragma once
/// \file conversion/converter.hpp
/// Converter<Dim, Rule>: what conversion keeps between steps — the events, the counts, the
/// elements whose initial stress took them to their limit, the stress releases of converted
/// elements (set_release_time()) — and its two jobs in a step: making the particles of a
/// converted element (queued, with its material, id and stress) and placing them in their void
/// so that none starts overlapping. Removing the element from the mesh, the nodes and the ledger
/// is the Simulator's (it owns them).
#include "femdem/conversion/inherit_motion.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/dem/particle_set.hpp"
#include "femdem/mesh/mesh.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace femdem {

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

/// A converted element's last nodal forces, being released (Simulator::set_release_time()).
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

template <int Dim, class Rule>
class Converter {
 public:
  Index n_reached_limit = 0;  ///< elements whose material reached its limit (removed or not)
  Index n_removed = 0;        ///< elements converted
  Index n_limited = 0;        ///< new particles made smaller than their void (place())
  Real release_time = 0;      ///< s; 0: an element's forces vanish with it
  std::vector<ConversionEvent<Dim>> events;
  std::vector<Index> reached_at_rest;  ///< elements whose initial stress took them to their limit
  std::vector<StressRelease> releases;

  // -------------------------------------------------------------------- releases --------
  /// Adds factor × the power F·v of the released forces now acting on each node with
  /// counted[node] != 0 (all when null) to work[node] (per node): the released work, node by
  /// node, for the energy ledger (NodeSet::work_released). (A node without mass takes no force:
  /// it is at rest.)
  void book_release_work(const std::vector<Real>& v, Real factor, Real* work, const std::uint8_t* counted = nullptr) const {
    for (const auto& r : releases)
      for (std::size_t a = 0; a < r.nodes.size(); ++a) {
        if (counted && !counted[r.nodes[a]]) continue;
        Real p = 0;
        for (int k = 0; k < Dim; ++k)
          p += r.scale * r.force[a * Dim + std::size_t(k)] * v[std::size_t(r.nodes[a]) * Dim + std::size_t(k)];
        work[r.nodes[a]] += factor * p;
      }
  }
  /// Adds the released forces at time t to f_int (1 − (t − start) / release time of each
  /// element's last forces); drops those that reached zero. Serial, in conversion order.
  void apply_releases(Real t, const std::vector<Real>& mass, std::vector<Real>& f_int) {
    std::erase_if(releases, [&](const StressRelease& r) { return t - r.start >= release_time; });
    for (auto& r : releases) {
      r.scale = 1 - (t - r.start) / release_time;
      for (std::size_t a = 0; a < r.nodes.size(); ++a) {
        const std::size_t i = std::size_t(r.nodes[a]);
        if (mass[i] > 0)
          for (int k = 0; k < Dim; ++k) f_int[i * Dim + std::size_t(k)] += r.scale * r.force[a * Dim + std::size_t(k)];
      }
    }
  }

  // ------------------------------------------------------------------- particles --------
  /// Forgets the particles queued by an earlier step.
  void clear_queue() { made_.clear(); }
  /// Queues the particles `Rule` makes of a converted element (mass, momentum and angular
  /// momentum exactly, conversion/inherit_motion.hpp) and books the event. `first_id`: the id
  /// its first particle will have once placed. Returns their kinetic energy.
  template <ElementShape S>
  Real queue_particles(Index step, Real time, ElementId element, std::uint16_t material, Index first_id,
                       const conversion::Corners<S, Dim>& xe, const conversion::Corners<S, Dim>& ve,
                       const Eigen::Matrix<Real, S::n_nodes, 1>& share, std::vector<Real> state, const Voigt<Dim>& stress) {
    const std::size_t first = made_.size();
    const Real kinetic = conversion::make_particles<Rule, S, Dim>(xe, ve, share, seeds_, made_);
    events.push_back({step, time, element, first_id + Index(first), Index(made_.size() - first),
                      conversion::mass_centre<S, Dim>(xe, share), share.sum(), std::move(state)});
    for (std::size_t i = first; i < made_.size(); ++i) {
      made_[i].material = material;
      made_[i].element = element.value;
      made_[i].stress = stress;
    }
    return kinetic;
  }

  /// Adds the queued particles. A particle fills its element's void without touching its sides;
  /// if something else reaches into the void (a neighbour's face pushed across it, a particle
  /// pressed into the element) its radius shrinks to clear it, so that no particle starts with
  /// an overlap (an impulse the ledger would not see). Its mass and motion stay; such particles
  /// are counted (n_limited).
  ///
  /// The room against the faces and against the particles there before the batch is measured in
  /// chunks of faces and of particles, on `threads`, each chunk for the whole queue (a batch is
  /// often a handful of particles against 1e4–1e6 faces); the chunks' rooms combine by minimum,
  /// which is exact: the same bits in any order. Against the batch's particles placed before it
  /// (whose radii may have shrunk) in queue order.
  void place(std::span<const Facet> facets, const std::vector<Real>& x, ParticleSet<Dim>& particles, int threads = 1) {
    if (made_.empty()) return;
    const Index before = particles.size();
    std::vector<Real> rooms(made_.size());
    for (std::size_t q = 0; q < made_.size(); ++q) rooms[q] = made_[q].radius / (1 - conversion::radius_clearance);
    auto take_smaller = [&](const std::vector<std::vector<Real>>& parts) {
      for (const auto& part : parts)
        for (std::size_t q = 0; q < rooms.size(); ++q) rooms[q] = std::min(rooms[q], part[q]);
    };
    take_smaller(parallel::map_chunks<std::vector<Real>>(Index(facets.size()), threads, [&](Index lo, Index hi) {
      std::vector<Real> room = rooms;
      for (Index fi = lo; fi < hi; ++fi) {
        const Facet& f = facets[std::size_t(fi)];
        Vec<Dim> low = Vec<Dim>::Constant(std::numeric_limits<Real>::infinity()), high = -low;
        for (int a = 0; a < f.size; ++a) {
          const auto c = Eigen::Map<const Vec<Dim>>(x.data() + std::size_t(f.nodes[std::size_t(a)]) * Dim);
          low = low.cwiseMin(c);
          high = high.cwiseMax(c);
        }
        for (std::size_t q = 0; q < made_.size(); ++q) {
          // cheap reject: the facet's box is farther than the room left (its distance is no less)
          const Vec<Dim>& c = made_[q].position;
          if (((c.array() > low.array() - room[q]) && (c.array() < high.array() + room[q])).all())
            room[q] = std::min(room[q], conversion::distance_to_facet<Dim>(c, f, x));
        }
      }
      return room;
    }));
    take_smaller(parallel::map_chunks<std::vector<Real>>(before, threads, [&](Index lo, Index hi) {
      std::vector<Real> room(made_.size());
      for (std::size_t q = 0; q < made_.size(); ++q) room[q] = gap_to_particles(made_[q], particles, lo, hi);
      return room;
    }));
    for (std::size_t q = 0; q < made_.size(); ++q) {
      InheritedParticle<Dim>& p = made_[q];
      const Real room = std::min(rooms[q], gap_to_particles(p, particles, before, particles.size()));
      const Real r = (1 - conversion::radius_clearance) * room;
      if (r < (1 - 1e-6) * p.radius) {  // (not the round-off of the void's own sides)
        ++n_limited;
        // a centre inside another body (faces that crossed): a token radius, the rest is overlap
        p.radius = std::max(r, 1e-3 * p.radius);
      }
      particles.add(p);
    }
  }

  /// The state a run changes (the queue is scratch of one step).
  template <class Archive>
  void serialize(Archive& ar) {
    ar(n_reached_limit, n_removed, n_limited, events, reached_at_rest, releases);
  }

 private:
  /// The smallest gap between p's centre and the surfaces of particles [from, to).
  static Real gap_to_particles(const InheritedParticle<Dim>& p, const ParticleSet<Dim>& particles, Index from, Index to) {
    Real gap = std::numeric_limits<Real>::infinity();
    for (Index j = from; j < to; ++j)
      gap = std::min(gap, (particles.position(ParticleId(j)) - p.position).norm() - particles.radius()[std::size_t(j)]);
    return gap;
  }

  std::vector<ParticleSeed<Dim>> seeds_;  // scratch of queue_particles()
  std::vector<InheritedParticle<Dim>> made_;
};

}  // namespace femdem
