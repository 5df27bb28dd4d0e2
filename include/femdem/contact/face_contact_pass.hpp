#pragma once
/// \file contact/face_contact_pass.hpp
/// FaceContact members defined out of the class (face_contact.hpp includes this file at its
/// end): the pass, in chunks of boundary nodes, and the forces added to the nodes in node order.
#include "femdem/contact/face_contact.hpp"
#include "femdem/contact/partner_index.hpp"
#include "femdem/core/parallel.hpp"

namespace femdem::contact {

template <int Dim, class History>
template <class Law>
void FaceContact<Dim, History>::compute(const Law& law, const BlockBoundary<Dim>& boundary, const NodeView& nodes,
                                        const PassClock& clock, ContactPassResult& result) {
  static_assert(std::is_same_v<history_t<Law, Dim>, History>, "femdem::contact::FaceContact: keep the law's History");
  const Index n_slots = Index(slot_node_.size());
  parts_.resize(std::size_t(parallel::chunk_count(n_slots)));
  parallel::for_each_chunk(n_slots, threads_, [&](Index c, Index lo, Index hi) {
    pass_chunk(parts_[std::size_t(c)], std::size_t(lo), std::size_t(hi), law, boundary, nodes, clock);
  });
  // the sums go on from the particles' (in chunk order); the contacts in node order
  contacts_.clear();
  for (const ChunkPart& part : parts_) {
    result.stored_energy += part.stored;
    result.slip_work += part.slip;
    result.damping_work += part.damping;
    contacts_.insert(contacts_.end(), part.contacts.begin(), part.contacts.end());
  }
  // a node and the facet it touches may lie in different chunks: their forces in node order
  for (const Record& c : contacts_) {
    for (int d = 0; d < Dim; ++d) nodes.force[std::size_t(c.node) * Dim + d] += c.force[d];
    for (int a = 0; a < c.facet.size; ++a) {
      const std::size_t b = std::size_t(c.facet.nodes[std::size_t(a)]);
      for (int d = 0; d < Dim; ++d) nodes.force[b * Dim + d] -= c.weights[std::size_t(a)] * c.force[d];
    }
  }
}

template <int Dim, class History>
template <class Law>
void FaceContact<Dim, History>::pass_chunk(ChunkPart& part, std::size_t lo, std::size_t hi, const Law& law,
                                           const BlockBoundary<Dim>& boundary, const NodeView& nodes,
                                           const PassClock& clock) {
  ContactPass<Dim, Law> pass{law, clock};
  part.contacts.clear();
  const auto& facets = boundary.facets();
  std::size_t q = detail::first_of_particle(candidates_, Index(lo), [](const CandidatePair& c) { return c.first; });
  for (std::size_t s = lo; s < hi; ++s) {
    const Index n = slot_node_[s];
    const Vec<Dim> x = Eigen::Map<const Vec<Dim>>(nodes.position.data() + std::size_t(n) * Dim);
    std::optional<Record>& current = current_[s];
    // the facet it penetrates least, of the admitted pairs
    Index best = -1;
    detail::FaceProjection<Dim> best_p;
    for (; q < candidates_.size() && candidates_[q].first == Index(s); ++q) {
      const Facet& facet = facets[std::size_t(candidates_[q].second)];
      const detail::FaceProjection<Dim> p = detail::project_on_facet<Dim>(facet, x, nodes.position);
      if (!p.on_facet) continue;
      Admission& admission = admission_[q];
      if (admission == Admission::undecided)
        admission = p.gap >= -0.01 * p.size || (last_facet_[s] && detail::facets_share_node(*last_facet_[s], facet))
                        ? Admission::admitted
                        : Admission::excluded;
      if (admission != Admission::admitted || !(p.gap < 0) || p.gap < -0.5 * p.size) continue;
      if (!(slot_normal_[s].dot(p.normal) < 0)) continue;  // the faces must face each other
      if (best < 0 || p.gap > best_p.gap) best = candidates_[q].second, best_p = p;
    }
    if (best < 0) {
      if (current) last_call(pass, s, *current, nodes);
      current.reset();
      continue;
    }
    const Facet& facet = facets[std::size_t(best)];
    const std::array<Real, 4> weights = best_p.weights;
    // the same surface (the facet or one beside it) keeps its shear spring; a new one starts fresh
    History history;
    if (current && detail::facets_share_node(current->facet, facet)) history = current->history;
    else if (current) last_call(pass, s, *current, nodes);
    history.bonded = false;
    const CarriedPoint<Dim> on_facet = carried_point<Dim>(nodes, facet.nodes, weights, facet.size);
    const Real inv = mean_inverse_mass(nodes, std::size_t(n)) + on_facet.inverse_mass;
    if (!(inv > 0)) {  // both sides held: nothing moves, no force is needed
      current.reset();
      continue;
    }
    const auto k = make_kinematics<Dim>(
        ContactKind::face, best_p.normal, -best_p.gap, x,
        Vec<Dim>(Eigen::Map<const Vec<Dim>>(nodes.velocity.data() + std::size_t(n) * Dim) - on_facet.velocity), 1 / inv,
        share_length(s), infinity, contact_area_of(s, best_p.normal), pass.clock);
    Vec<Dim> force;
    if (!pass.respond(history, k, force)) {
      current.reset();
      continue;
    }
    Record c;
    c.node = n;
    c.facet = facet;
    c.weights = weights;
    c.normal = k.normal;
    c.force = force;
    c.overlap = k.overlap;
    c.history = history;
    current = c;
    last_facet_[s] = facet;
    part.contacts.push_back(c);
  }
  part.stored = pass.stored, part.slip = pass.slip, part.damping = pass.damping;
}

}  // namespace femdem::contact
