#pragma once
/// \file contact/contact_detector_pass.hpp
/// ContactDetector members defined out of the class (contact_detector.hpp includes this file at
/// its end): the particles' pass over one chunk of particles, and the gather of the reactions
/// from other chunks.
///
/// The order in which a particle j's forces are added, the same for every thread count (so the
/// same bits): the reactions of its pairs (i, j) with i in j's chunk (ascending i), its own
/// pairs' and walls' sum, its block contacts — all added by the pass over j's chunk — then the
/// sum, from zero, of the reactions of its pairs with i in earlier chunks (ascending i). On one
/// thread the pass accumulates that sum as it goes (cross_force_); on more, a gather computes
/// it after the pass from the pairs' forces, through the partner index of the crossing pairs.
#include "femdem/contact/contact_detector.hpp"

namespace femdem::contact {

template <int Dim, class Law, class Broad>
void ContactDetector<Dim, Law, Broad>::pass_chunk(ChunkPart& part, Index lo, Index hi, ParticleSet<Dim>& p,
                                                const BlockBoundary<Dim>& boundary, const NodeView& nodes,
                                                const PassClock& clock, bool bond_new) {
  ContactPass<Dim, Law> pass{law_, clock};
  // one thread: the reactions from other chunks are summed here too, without the gather's second
  // pass over the pairs (the same sums, so the same bits)
  const bool direct = threads_ == 1;
  // the block contacts in particle order: on one thread the chunks run in order, so they go
  // straight to the pass's list; on more, to the chunk's, joined in chunk order after the pass
  std::vector<Record>& blocks = direct ? block_contacts_ : part.blocks;
  auto f = p.forces();
  auto moment = p.moments();
  const auto x = p.positions();
  const auto r = p.radius();
  const auto w = p.angular_velocities();
  const auto m = p.mass();
  const auto& pairs = grid_->pairs();
  const auto& facet_pairs = reachable_facets_;
  std::size_t pair = detail::first_of_particle(pairs, lo, [](const CandidatePair& c) { return c.first; });
  std::size_t wall_pair = detail::first_of_particle(wall_pairs_, lo, [](const CandidatePair& c) { return c.first; });
  std::size_t facet = detail::first_of_particle(facet_pairs, lo, [](const CandidatePair& c) { return c.first; });
  std::size_t old = detail::first_of_particle(previous_, lo, [](const Record& c) { return c.particle; });
  part.n_pairs = part.n_walls = 0;
  part.blocks.clear();
  auto find_old = [&](const Record& c) -> History* {
    while (old < previous_.size() && detail::compare_keys(previous_[old], c) < 0) ++old;
    if (old < previous_.size() && detail::compare_keys(previous_[old], c) == 0) {
      matched_[old] = 1;
      return &previous_[old].history;
    }
    return nullptr;
  };

  for (Index i = lo; i < hi; ++i) {
    const Vec<Dim> xi = p.position(ParticleId(i));
    const Vec<Dim> vi = p.velocity(ParticleId(i));
    const Real ri = r[std::size_t(i)], mi = m[std::size_t(i)];
    const detail::Spin<Dim> wi = detail::spin_of<Dim>(w, i);
    // particle i's pair and wall forces are summed here, then added once
    Vec<Dim> force_i = Vec<Dim>::Zero();
    detail::Spin<Dim> moment_i = detail::zero_spin<Dim>();
    int n_contacts_i = 0;
    // particle pairs (i, j > i), ascending j; the state of candidate q is pair_*_[q]
    for (; pair < pairs.size() && pairs[pair].first == i; ++pair) {
      const Index j = pairs[pair].second;
      const Vec<Dim> xj = p.position(ParticleId(j));
      const Real rj = r[std::size_t(j)];
      std::uint8_t& active = pair_state_.active[pair];
      if (!active && clearly_apart<Dim>(xi, ri, xj, rj)) continue;  // and was: no square root
      const auto g = particle_pair_geometry<Dim>(xi, ri, xj, rj);
      if (!pair_state_.engage(pair, g.overlap > 0, bond_new)) continue;
      History& h = pair_state_.history[pair];
      const Real li = ri - 0.5 * g.overlap, lj = rj - 0.5 * g.overlap;
      // v_i + ω_i × (−l_i n) − v_j − ω_j × (l_j n)
      const auto k = make_kinematics<Dim>(
          ContactKind::particle_pair, g.normal, g.overlap, xi - li * g.normal,
          vi - p.velocity(ParticleId(j)) - detail::spin_cross<Dim>(li * wi + lj * detail::spin_of<Dim>(w, j), g.normal),
          mi * m[std::size_t(j)] / (mi + m[std::size_t(j)]), ri, rj, contact_area<Dim>(std::min(ri, rj), thickness_), clock);
      Vec<Dim> force;
      active = pass.respond(h, k, force);
      if (!active) continue;  // the law separated it (and emptied its history)
      ++part.n_pairs, ++n_contacts_i;
      pair_state_.output[pair] = {g.normal, force, g.overlap};
      force_i += force;
      const detail::Spin<Dim> nf = detail::moment_of<Dim>(g.normal, force);
      moment_i -= li * nf;  // (−l_i n) × F
      // the reaction on j, (l_j n) × (−F): on j's force if j is in this chunk, else later
      if (j < hi) {
        for (int d = 0; d < Dim; ++d) f[std::size_t(j) * Dim + d] -= force[d];
        detail::add_spin<Dim>(moment, j, detail::Spin<Dim>(-lj * nf));
      } else if (direct) {
        for (int d = 0; d < Dim; ++d) cross_force_[std::size_t(j)][d] -= force[d];
        cross_moment_[std::size_t(j)] += detail::Spin<Dim>(-lj * nf);
      }
    }
    // plane walls, ascending wall
    for (; wall_pair < wall_pairs_.size() && wall_pairs_[wall_pair].first == i; ++wall_pair) {
      const PlaneWall<Dim>& wall = walls_[std::size_t(wall_pairs_[wall_pair].second)];
      const Real d = wall.distance(xi);
      if (!wall_state_.engage(wall_pair, d < ri, bond_new)) continue;
      History& h = wall_state_.history[wall_pair];
      std::uint8_t& active = wall_state_.active[wall_pair];
      const auto k = make_kinematics<Dim>(ContactKind::particle_wall, wall.normal(), ri - d, xi - d * wall.normal(),
                                          vi - d * detail::spin_cross<Dim>(wi, wall.normal()), mi, ri, infinity,
                                          contact_area<Dim>(ri, thickness_), clock);
      Vec<Dim> force;
      active = pass.respond(h, k, force);
      if (!active) continue;
      ++part.n_walls, ++n_contacts_i;
      wall_state_.output[wall_pair] = {wall.normal(), force, k.overlap};
      force_i += force;
      moment_i -= d * detail::moment_of<Dim>(wall.normal(), force);
    }
    // (a particle without pair or wall contacts adds zeros: skipped, the same bits — its force
    // and moment are never −0, they start at +0)
    if (n_contacts_i > 0) {
      for (int d = 0; d < Dim; ++d) f[std::size_t(i) * Dim + d] += force_i[d];
      detail::add_spin<Dim>(moment, i, moment_i);
    }
    // block contacts: the nearest point of every candidate facet, one contact per feature
    if (facet == facet_pairs.size() || facet_pairs[facet].first != i) continue;
    part.hits.clear();
    // how far i moved since the build: with the nodes' motion, what a facet's distance then can
    // have shrunk by (a facet still farther than r is skipped, its geometry not computed)
    const Real moved2 = (xi - Eigen::Map<const Vec<Dim>>(particle_x_at_build_.data() + std::size_t(i) * Dim)).squaredNorm();
    const Real reach = ri * (1 + 1e-9) + node_motion_;
    for (; facet < facet_pairs.size() && facet_pairs[facet].first == i; ++facet) {
      if (const Real slack = reachable_distance_[facet] - reach; slack > 0 && slack * slack > moved2)
        continue;
      const Index fi = facet_pairs[facet].second;
      const Facet& facet_i = boundary.facets()[std::size_t(fi)];
      // a quad has no cheap distance bound: its box of the last build grown by skin/2 (its nodes
      // moved less) spares it when the particle is farther than r from that
      if (facet_i.size == 4 && !box_within_skin<Dim>(x, r, i, box_lo_, box_hi_, fi, 0.5 * skin_)) continue;
      if (touching<Dim>(facet_i, xi, ri, nodes.position, part.point)) part.hits.push_back(part.point);
    }
    select_features(part.hits, part.kept);
    // particle i's records of the last pass start here (the cursor may still be at an earlier
    // particle's unmatched ones): a vanished contact of i is found from its first record
    while (old < previous_.size() && previous_[old].particle < i) ++old;
    const std::size_t old_begin = old;
    for (const BlockPoint<Dim>& bp : part.hits) {
      Record& c = blocks.emplace_back();  // (built in place; dropped if the law separates it)
      c.particle = i;
      c.block = bp;
      const History* h = find_old(c);
      if (h) c.history = *h;
      else c.history = inherited(i, old_begin, bp, part.hits, bond_new);
      const CarriedPoint<Dim> b = carried_point<Dim>(nodes, bp.nodes, bp.weights, bp.n_nodes);
      const auto k = make_kinematics<Dim>(ContactKind::particle_facet, bp.normal, ri - bp.distance, bp.point,
                                          vi - bp.distance * detail::spin_cross<Dim>(wi, bp.normal) - b.velocity,
                                          1 / (1 / mi + b.inverse_mass), ri, infinity, contact_area<Dim>(ri, thickness_),
                                          clock);
      if (!pass.respond(c.history, k, c.force)) {
        blocks.pop_back();
        continue;
      }
      c.normal = bp.normal;
      c.overlap = k.overlap;
      for (int d = 0; d < Dim; ++d) f[std::size_t(i) * Dim + d] += c.force[d];
      detail::add_spin<Dim>(moment, i, detail::Spin<Dim>(-c.block.distance * detail::moment_of<Dim>(c.normal, c.force)));
      if (direct) add_to_nodes(c, nodes);  // (on more threads, after the pass: the same order)
    }
  }
  part.stored = pass.stored, part.slip = pass.slip, part.damping = pass.damping;
}

template <int Dim, class Law, class Broad>
void ContactDetector<Dim, Law, Broad>::add_cross_chunk_reactions(ParticleSet<Dim>& p) {
  if (!grid_ || p.size() == 0) return;
  if (partners_.offsets.empty()) partners_.build(grid_->pairs(), p.size());  // the lists were rebuilt
  const std::vector<Index>& receivers = partners_.receivers;
  auto f = p.forces();
  auto moment = p.moments();
  if (threads_ == 1) {  // summed by the pass: added, and the sums emptied for the next pass
    for (const Index i : receivers) {
      const std::size_t is = std::size_t(i);
      for (int d = 0; d < Dim; ++d) f[is * Dim + d] += cross_force_[is][d];
      detail::add_spin<Dim>(moment, i, cross_moment_[is]);
      cross_force_[is] = Vec<Dim>::Zero();
      cross_moment_[is] = detail::zero_spin<Dim>();
    }
    return;
  }
  const auto r = p.radius();
  parallel::for_chunks(Index(receivers.size()), threads_, [&](Index lo, Index hi) {
    for (Index s_i = lo; s_i < hi; ++s_i) {
      const Index i = receivers[std::size_t(s_i)];
      const std::size_t is = std::size_t(i);
      Vec<Dim> sum = Vec<Dim>::Zero();
      detail::Spin<Dim> moment_sum = detail::zero_spin<Dim>();
      for (Index s = partners_.offsets[is]; s < partners_.offsets[is + 1]; ++s) {
        const std::size_t q = std::size_t(partners_.pairs[std::size_t(s)]);
        if (!pair_state_.active[q]) continue;
        const auto& out = pair_state_.output[q];
        for (int d = 0; d < Dim; ++d) sum[d] -= out.force[d];
        // (l_j n) × (−F) on the second particle
        const Real lj = r[is] - 0.5 * out.overlap;
        moment_sum += detail::Spin<Dim>(-lj * detail::moment_of<Dim>(out.normal, out.force));
      }
      for (int d = 0; d < Dim; ++d) f[is * Dim + d] += sum[d];
      detail::add_spin<Dim>(moment, i, moment_sum);
    }
  });
}

}  // namespace femdem::contact
