#pragma once
/// \file contact/partner_index.hpp
/// The candidate pairs that cross chunks, seen from their second particle, and the sorted lists'
/// starts. A pass over chunks of particles computes each pair (i, j > i) once, on i's side; the
/// reaction on j is added there when j is in i's chunk (one thread owns both), and afterwards,
/// when j's forces are gathered, when it is not — so that no two threads add to one particle and
/// every thread count adds each particle's forces in one order (contact_detector_pass.hpp).
#include "femdem/contact/broad_phase/candidate_pairs.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/core/types.hpp"

#include <algorithm>
#include <vector>

namespace femdem::contact::detail {

/// Whether pair c's particles lie in different chunks of `chunk_size` (parallel::ChunkPlan's size):
/// then its reaction waits for the gather.
[[nodiscard]] inline bool crosses_chunks(const CandidatePair& c, Index chunk_size) {
  return c.first / chunk_size != c.second / chunk_size;
}

/// For particle j, pairs[offsets[j]] … pairs[offsets[j + 1] − 1] are the candidates (i, j),
/// i < j, whose i lies in an earlier chunk of parallel::ChunkPlan(n_particles) than j, in
/// ascending candidate index; receivers are those j that have any, ascending (the gather visits
/// them only: the others get nothing from other chunks). Empty offsets: not built for the
/// current lists.
struct PartnerIndex {
  std::vector<Index> offsets;
  std::vector<Index> pairs;
  std::vector<Index> receivers;

  void build(const std::vector<CandidatePair>& list, Index n_particles) {
    const Index chunk = parallel::ChunkPlan(n_particles).size;
    auto crosses = [chunk](const CandidatePair& c) { return crosses_chunks(c, chunk); };
    offsets.assign(std::size_t(n_particles) + 1, 0);
    for (const auto& c : list)
      if (crosses(c)) ++offsets[std::size_t(c.second) + 1];
    for (std::size_t j = 0; j < std::size_t(n_particles); ++j) offsets[j + 1] += offsets[j];
    pairs.resize(std::size_t(offsets.back()));
    std::vector<Index> next(offsets.begin(), offsets.end() - 1);
    for (std::size_t q = 0; q < list.size(); ++q)
      if (crosses(list[q])) pairs[std::size_t(next[std::size_t(list[q].second)]++)] = Index(q);
    receivers.clear();
    for (std::size_t j = 0; j < std::size_t(n_particles); ++j)
      if (offsets[j + 1] > offsets[j]) receivers.push_back(Index(j));
  }
};

/// The first entry of a list sorted by particle (a candidate list's `first`, a contact record's
/// `particle`) that belongs to particle `i` or a later one.
template <class List, class ParticleOf>
[[nodiscard]] std::size_t first_of_particle(const List& list, Index i, ParticleOf&& particle_of) {
  const auto it = std::partition_point(list.begin(), list.end(), [&](const auto& e) { return particle_of(e) < i; });
  return std::size_t(it - list.begin());
}

}  // namespace femdem::contact::detail
