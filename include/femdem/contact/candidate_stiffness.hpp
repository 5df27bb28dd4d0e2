#pragma once
/// \file contact/candidate_stiffness.hpp
/// The stable-step data of a detector's candidate lists (CandidateStiffness), estimated at each
/// build as if every candidate touched, so that they hold until the next build: a Gershgorin
/// bound ω² per particle — Σ over its candidates of k (1/m_i + 1/m_j) and, for the shear spring
/// with rotation, k_s (1/m_i + r_i²/I_i + 1/m_j + r_j²/I_j) — each node's share of the contacts
/// it may carry, and the fastest single contact (its duration sets the collision step). The
/// springs are the law's at each candidate's geometry (spring_stiffness()).
#include "femdem/contact/boundary.hpp"
#include "femdem/contact/broad_phase/candidate_pairs.hpp"
#include "femdem/contact/concepts.hpp"
#include "femdem/contact/node_fields.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/dem/particle_set.hpp"

#include <algorithm>
#include <vector>

namespace femdem::contact {

struct CandidateStiffness {
  std::vector<Real> lambda;       ///< per particle: its ω² bound
  std::vector<Real> node_lambda;  ///< per node: its contacts' share
  Real particle_lambda = 0;       ///< the largest of lambda
  Real contact_omega2 = 0;        ///< the fastest single candidate contact's ω²
  Index stiffest_particle = -1;   ///< the particle of particle_lambda (-1 without particles)

  /// From the law, the 2D thickness (contact areas), the particles, the boundary, the nodes and
  /// the candidate lists (particle pairs, particle–facet, particle–wall). Each candidate's
  /// springs are found on `threads`; the sums over a particle's (node's) candidates are then
  /// taken in list order, the same bits for any number.
  template <int Dim, class Law>
  void estimate(const Law& law, Real thickness, const ParticleSet<Dim>& p, const BlockBoundary<Dim>& boundary,
                const NodeView& nodes, const std::vector<CandidatePair>& pairs,
                const std::vector<CandidatePair>& facet_pairs, const std::vector<CandidatePair>& wall_pairs,
                int threads = 1) {
    const auto r = p.radius();
    const auto m = p.mass();
    const auto I = p.inertia();
    lambda.assign(std::size_t(p.size()), 0);
    node_lambda.assign(nodes.n_nodes<Dim>(), 0);
    contact_omega2 = 0;  // the fastest single contact among the candidates: its duration sets the resolution
    pair_lambda_.resize(pairs.size());
    parallel::for_chunks(Index(pairs.size()), threads, [&](Index lo, Index hi) {
      for (Index q = lo; q < hi; ++q) {
        const auto [i, j] = pairs[std::size_t(q)];
        const Real inv = 1 / m[std::size_t(i)] + 1 / m[std::size_t(j)];
        const SpringStiffness s = spring_stiffness<Dim>(
            law, {ContactKind::particle_pair, contact_area<Dim>(std::min(r[std::size_t(i)], r[std::size_t(j)]), thickness),
                   r[std::size_t(i)], r[std::size_t(j)], 1 / inv});
        const Real rot = r[std::size_t(i)] * r[std::size_t(i)] / I[std::size_t(i)] + r[std::size_t(j)] * r[std::size_t(j)] / I[std::size_t(j)];
        pair_lambda_[std::size_t(q)] = std::max(s.normal * inv, s.shear * (inv + rot));
      }
    });
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      const Real l = pair_lambda_[q];
      lambda[std::size_t(pairs[q].first)] += l;
      lambda[std::size_t(pairs[q].second)] += l;
      contact_omega2 = std::max(contact_omega2, l);
    }
    facet_lambda_.resize(facet_pairs.size());
    facet_spring_.resize(facet_pairs.size());
    parallel::for_chunks(Index(facet_pairs.size()), threads, [&](Index lo, Index hi) {
      for (Index q = lo; q < hi; ++q) {
        const auto [i, fi] = facet_pairs[std::size_t(q)];
        const Facet& fc = boundary.facets()[std::size_t(fi)];
        Real inv_b = 0;
        for (int a = 0; a < fc.size; ++a) inv_b = std::max(inv_b, nodes.mean_inverse_mass<Dim>(std::size_t(fc.nodes[std::size_t(a)])));
        const Real inv = 1 / m[std::size_t(i)] + inv_b;
        const SpringStiffness s = spring_stiffness<Dim>(
            law, {ContactKind::particle_facet, contact_area<Dim>(r[std::size_t(i)], thickness), r[std::size_t(i)], infinity,
                   1 / inv});
        const Real rot = r[std::size_t(i)] * r[std::size_t(i)] / I[std::size_t(i)];
        facet_lambda_[std::size_t(q)] = std::max(s.normal * inv, s.shear * (inv + rot));
        facet_spring_[std::size_t(q)] = std::max(s.normal, s.shear);
      }
    });
    for (std::size_t q = 0; q < facet_pairs.size(); ++q) {
      const auto [i, fi] = facet_pairs[q];
      const Facet& fc = boundary.facets()[std::size_t(fi)];
      lambda[std::size_t(i)] += facet_lambda_[q];
      contact_omega2 = std::max(contact_omega2, facet_lambda_[q]);
      for (int a = 0; a < fc.size; ++a) {
        const std::size_t n = std::size_t(fc.nodes[std::size_t(a)]);
        const Real inv_n = nodes.mean_inverse_mass<Dim>(n);
        if (inv_n > 0) node_lambda[n] += facet_spring_[q] * (inv_n + 1 / m[std::size_t(i)]);
      }
    }
    // a contact of particle i with something rigid (a plane wall)
    auto rigid = [&](Index i) {
      const Real inv = 1 / m[std::size_t(i)];
      const SpringStiffness s = spring_stiffness<Dim>(
          law, {ContactKind::particle_wall, contact_area<Dim>(r[std::size_t(i)], thickness), r[std::size_t(i)], infinity,
                 m[std::size_t(i)]});
      return std::max(s.normal * inv, s.shear * (inv + r[std::size_t(i)] * r[std::size_t(i)] / I[std::size_t(i)]));
    };
    for (const auto& [i, wi] : wall_pairs) {
      lambda[std::size_t(i)] += rigid(i);
      contact_omega2 = std::max(contact_omega2, rigid(i));
    }
    // at least one such contact: a particle without candidates (a pure DEM scene whose
    // particles start apart) still gets a finite step, until a rebuild finds some
    for (Index i = 0; i < p.size(); ++i) lambda[std::size_t(i)] = std::max(lambda[std::size_t(i)], rigid(i));
    particle_lambda = 0;
    stiffest_particle = -1;
    for (std::size_t i = 0; i < lambda.size(); ++i)
      if (lambda[i] > particle_lambda) particle_lambda = lambda[i], stiffest_particle = Index(i);
  }

 private:
  std::vector<Real> pair_lambda_, facet_lambda_, facet_spring_;  // scratch of estimate(): per candidate
};

}  // namespace femdem::contact
