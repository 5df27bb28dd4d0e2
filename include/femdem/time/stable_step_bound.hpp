#pragma once
/// \file time/stable_step_bound.hpp
/// StableStepBound<Dim>: the stable step of a model in one place — the elements' bound (the
/// eigenvalue inequality with each node's mass split by stiffness demand, time/stable_time_step.hpp),
/// the contacts' bound (their stiffness at the particles and at the nodes they touch, added to
/// the elements' there), the damping's factor, and the step that resolves the fastest collision.
/// It says what sets the bound and refuses a fixed step above it.
#include "femdem/core/error.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/dem/particle_set.hpp"
#include "femdem/fem/solid.hpp"
#include "femdem/mesh/mesh.hpp"
#include "femdem/time/stable_time_step.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace femdem::time {

/// What the contacts contribute to the bound (ContactDetector's figures of its candidates).
struct ContactStiffness {
  Real particle_lambda = 0;             ///< the largest Σ k/m over a particle's candidates
  Index stiffest_particle = -1;         ///< whose candidates give particle_lambda
  std::span<const Real> node_lambda;    ///< per node: Σ k/m of the contacts that may touch it
  Real collision_step = infinity;       ///< the step that resolves the fastest collision
  Real dashpot_factor = 1;              ///< the contact dashpots' reduction of the bound
};

template <int Dim>
class StableStepBound {
 public:
  /// The bound (safety 1, damping included) and the element that sets it (-1: the contacts).
  [[nodiscard]] StableStep bound() const { return stable_; }
  [[nodiscard]] Real dt() const { return stable_.dt; }
  [[nodiscard]] bool set_by_contacts() const { return by_contacts_; }
  [[nodiscard]] Real collision_step() const { return collision_dt_; }

  /// The elements' bound with each node's mass split among its elements in proportion to their
  /// stiffness demand: pass 1 finds every element's λ with its own mass share, pass 2 with the
  /// redistributed masses. Masses are those of the reference configuration (mass is conserved);
  /// stiffness that of the current one, x. Then combines it with the contacts' (combine()).
  template <class Material>
  void evaluate(const Mesh<Dim>& mesh, const Solid<Dim, Material>& solid, const std::vector<Real>& x,
                Real damping_factor, const ContactStiffness* contacts) {
    using SolidT = Solid<Dim, Material>;
    const SolidSettings& set = solid.settings();
    const bool plane_stress = Dim == 2 && set.plane == Plane::stress;
    const auto& X = mesh.reference_positions();
    // on ranks each computes the eigenvalues (pass 1 and 2) of an equal count of elements — not
    // of its pass's part, which weighs yielding elements more than their eigenvalues cost — and
    // the ranks share pass 1's and take the smallest step of pass 2: the one-process result,
    // the element too
    const fem::ElementRanks& ranks = solid.ranks();
    const std::vector<std::uint8_t>& alive = mesh.alive_flags();
    const auto [first, last] = ranks.distributed() ? ranks.even_share(alive) : std::pair<Index, Index>{0, mesh.n_elements()};
    // the first and the end of this process's share in block b, by block-local index
    auto share_begin = [&](const auto& b) { return std::clamp<Index>(first - b.first, 0, b.size()); };
    auto share_end = [&](const auto& b) { return std::clamp<Index>(last - b.first, 0, b.size()); };
    element_lambda_.assign(std::size_t(mesh.n_elements()), 0);
    solid.for_each_block(mesh, [&](const auto& b, const auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      const Index from = share_begin(b);
      parallel::for_chunks(share_end(b) - from, set.threads, [&](Index lo, Index hi) {
        for (Index e = from + lo; e < from + hi; ++e) {
          if (!alive[std::size_t(b.first + e)]) continue;
          const Material& m = solid.material_of(bs, e);
          element_lambda_[std::size_t(b.first + e)] = element_max_eigenvalue<S, Dim>(
              SolidT::template gather<S>(x, b.nodes(e)), m.elastic_moduli(),
              fem::lumped_mass<S, Dim>(SolidT::template gather<S>(X, b.nodes(e)), m.density(), 1), plane_stress,
              SolidT::hourglass_stiffness(bs, e));
        }
      });
    });
    if (ranks.distributed()) ranks.share_even(element_lambda_, alive);
    StableStep inverted;
    for (std::size_t e = 0; e < element_lambda_.size() && inverted.element < 0; ++e)
      if (!std::isfinite(element_lambda_[e])) inverted = {0, Index(e)};
    if (inverted.element >= 0) {
      stable_ = element_stable_ = inverted;
      by_contacts_ = false;
      return;
    }
    // node totals and stiffness-weighted totals of the own shares, summed in element order
    node_mass_.assign(std::size_t(mesh.n_nodes()), 0);
    node_demand_.assign(std::size_t(mesh.n_nodes()), 0);
    // an alive element's shares of its nodes' mass and demand, corner by corner
    auto for_each_share = [&](const auto& b, const auto& bs, Index e, auto&& take) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      const auto m0 = fem::lumped_mass<S, Dim>(SolidT::template gather<S>(X, b.nodes(e)), solid.material_of(bs, e).density(), 1);
      for (int a = 0; a < S::n_nodes; ++a) take(a, m0[a], element_lambda_[std::size_t(b.first + e)] * m0[a]);
    };
    if (const fem::ForceGather* by_node = solid.corner_gather(mesh)) {
      // on threads: each corner's two terms where its element force goes, then each node's sums
      // over its corners in the gather's order — ascending element id, the serial loop's bits
      corner_terms_.resize(solid.force_buffer_size());
      std::size_t offset = 0;
      solid.for_each_block(mesh, [&](const auto& b, const auto& bs) {
        using S = typename std::decay_t<decltype(b)>::Shape;
        parallel::for_chunks(b.size(), set.threads, [&](Index lo, Index hi) {
          for (Index e = lo; e < hi; ++e) {
            if (!mesh.alive(ElementId(b.first + e))) continue;
            Real* corners = corner_terms_.data() + offset + std::size_t(e) * S::n_nodes * Dim;
            for_each_share(b, bs, e, [&](int a, Real mass, Real demand) {
              Real* t = corners + std::size_t(a) * Dim;
              t[0] = mass, t[1] = demand;
              if constexpr (Dim == 3) t[2] = 0;
            });
          }
        });
        offset += std::size_t(b.size()) * S::n_nodes * Dim;
      });
      node_terms_.resize(std::size_t(mesh.n_nodes()) * Dim);
      fem::gather_forces<Dim>(*by_node, corner_terms_.data(), node_terms_.data(), mesh.n_nodes(), set.threads);
      for (std::size_t i = 0; i < node_mass_.size(); ++i) node_mass_[i] = node_terms_[i * Dim], node_demand_[i] = node_terms_[i * Dim + 1];
    } else {
      solid.for_each_block(mesh, [&](const auto& b, const auto& bs) {
        for (Index e = 0; e < b.size(); ++e) {
          if (!mesh.alive(ElementId(b.first + e))) continue;
          for_each_share(b, bs, e, [&](int a, Real mass, Real demand) {
            const std::size_t i = std::size_t(b.nodes(e)[a]);
            node_mass_[i] += mass, node_demand_[i] += demand;
          });
        }
      });
    }
    StableStep best;
    solid.for_each_block(mesh, [&](const auto& b, const auto& bs) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      const Index from = share_begin(b);
      const auto parts = parallel::map_chunks<StableStep>(share_end(b) - from, set.threads, [&](Index lo, Index hi) {
        StableStep st;
        for (Index e = from + lo; e < from + hi; ++e) {
          const ElementId id(b.first + e);
          if (!alive[std::size_t(id.value)]) continue;
          const Material& mat = solid.material_of(bs, e);
          auto m = fem::lumped_mass<S, Dim>(SolidT::template gather<S>(X, b.nodes(e)), mat.density(), 1);
          const Real lambda0 = element_lambda_[std::size_t(id.value)];
          for (int a = 0; a < S::n_nodes; ++a) {
            const std::size_t i = std::size_t(b.nodes(e)[a]);
            m[a] = node_mass_[i] * lambda0 * m[a] / node_demand_[i];
          }
          const Real lmax = element_max_eigenvalue<S, Dim>(SolidT::template gather<S>(x, b.nodes(e)), mat.elastic_moduli(), m,
                                                           plane_stress, SolidT::hourglass_stiffness(bs, e));
          const Real dt = 2 / std::sqrt(lmax);
          if (dt < st.dt) st = {dt, id.value};
        }
        return st;
      });
      for (const auto& p : parts) best = min_step(best, p);
    });
    if (ranks.distributed()) best = smallest_over_ranks(ranks.communicator(), best);
    best.dt *= damping_factor;
    element_stable_ = best;
    combine(mesh, damping_factor, contacts);
  }

  /// The smallest of every rank's step; of equal steps the lowest element id's (one process
  /// meets the elements in ascending id and keeps the first).
  [[nodiscard]] static StableStep smallest_over_ranks(const parallel::Communicator& comm, StableStep mine) {
    const std::vector<Real> all = parallel::values_of_ranks<2>(comm, {mine.dt, Real(mine.element)});
    StableStep best;
    for (std::size_t q = 0; q < std::size_t(comm.size()); ++q) {
      const StableStep s{all[2 * q], Index(all[2 * q + 1])};
      if (s.element >= 0 && (s.dt < best.dt || (s.dt == best.dt && (best.element < 0 || s.element < best.element)))) best = s;
    }
    return best;
  }

  /// bound = min(the elements' bound, the contacts' bound). The contacts' bound adds, at each
  /// node a particle may touch, the contact share to the largest element eigenvalue there.
  void combine(const Mesh<Dim>& mesh, Real damping_factor, const ContactStiffness* contacts) {
    stable_ = element_stable_;
    by_contacts_ = false;
    if (!contacts) return;
    Real lambda = contacts->particle_lambda;
    Index particle = contacts->stiffest_particle, node = -1;
    const auto& node_lambda = contacts->node_lambda;
    if (!node_lambda.empty()) {
      std::vector<Real> node_element(std::size_t(mesh.n_nodes()), 0);
      mesh.for_each_block([&](const auto& b) {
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
    collision_dt_ = contacts->collision_step;
    if (lambda > 0) {
      const Real dt = 2 / std::sqrt(lambda) * damping_factor * contacts->dashpot_factor;
      if (dt < stable_.dt) {
        stable_ = {dt, -1};
        by_contacts_ = true;
        particle_ = particle;
        node_ = node;
      }
    }
  }

  /// What sets the bound, for messages: "element 40 (Tri3, tag 40)", "the contacts of particle
  /// 12 (radius 0.001 m at (0.05, 0.1))" or "the contacts at node 7 (tag 8)".
  [[nodiscard]] std::string cause(const Mesh<Dim>& mesh, const ParticleSet<Dim>* particles) const {
    if (!by_contacts_)
      return stable_.element >= 0 ? mesh.describe(ElementId(stable_.element)) : std::string("nothing (no element, no contact)");
    if (particles && particle_ >= 0 && particle_ < particles->size()) {
      const Vec<Dim> x = particles->position(ParticleId(particle_));
      return fmt::format("the contacts of particle {} (radius {:.4g} m, mass {:.4g} kg, at ({:.4g}{}))", particle_,
                         particles->radius()[std::size_t(particle_)], particles->mass()[std::size_t(particle_)], x[0],
                         Dim == 2 ? fmt::format(", {:.4g}", x[1]) : fmt::format(", {:.4g}, {:.4g}", x[1], x[Dim - 1]));
    }
    if (particles && node_ >= 0) return "the contacts at " + mesh.describe(NodeId(node_));
    return "the contacts";
  }

  /// Refuses an inverted element, and a fixed step above the bound when `enforce` (at `step`).
  void check(const Mesh<Dim>& mesh, const ParticleSet<Dim>* particles, bool automatic, Real fixed_dt, bool enforce,
             Index step) const {
    if (by_contacts_) {
      if (!automatic && enforce && fixed_dt > stable_.dt)
        throw NumericalError(
            fmt::format("step {}", step),
            fmt::format("the time step {:.6g} s exceeds the stable step bound {:.6g} s set by {}", fixed_dt, stable_.dt,
                        cause(mesh, particles)),
            fmt::format("use dt = \"auto\" (safety × the bound), or a step below {:.6g} s; the bound is "
                        "2/√(Σ k/m) over each particle's candidate contacts: stiffer contacts or lighter "
                        "particles lower it",
                        stable_.dt));
      return;
    }
    if (stable_.element < 0) return;  // no element: nothing bounds the step
    if (stable_.dt <= 0)
      throw NumericalError(fmt::format("step {}", step), mesh.describe(ElementId(stable_.element)) + " is inverted",
                           "reduce the time step or the loading rate; a collapsed element cannot continue");
    if (!automatic && enforce && fixed_dt > stable_.dt)
      throw NumericalError(
          fmt::format("step {}", step),
          fmt::format("the time step {:.6g} s exceeds the stable step bound {:.6g} s set by {}", fixed_dt, stable_.dt,
                      mesh.describe(ElementId(stable_.element))),
          fmt::format("use dt = \"auto\" (safety × the bound), or a step below {:.6g} s; a sliver element "
                      "lowers the bound: remesh it",
                      stable_.dt));
  }

  /// The state a run changes (the checkpoint's order: bounds, cause, collision step, element λ).
  template <class Archive>
  void serialize(Archive& ar) {
    ar(stable_, element_stable_, by_contacts_, particle_, node_, collision_dt_, element_lambda_);
  }

 private:
  StableStep stable_, element_stable_;
  bool by_contacts_ = false;
  Index particle_ = -1, node_ = -1;  ///< whose contacts set the bound (by_contacts_)
  Real collision_dt_ = infinity;
  std::vector<Real> element_lambda_;
  std::vector<Real> node_mass_, node_demand_;  // scratch of evaluate()
  std::vector<Real> corner_terms_, node_terms_;  // (on threads)
};

}  // namespace femdem::time
