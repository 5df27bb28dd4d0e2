#pragma once
/// \file fem/element_ranks.hpp
/// The element pass spread over ranks (MPI): each rank computes the elements it owns (a part of
/// mesh/partition.hpp) and the ranks then complete the internal forces they need with a halo
/// exchange between neighbouring parts. A node whose elements all belong to one rank is summed
/// there alone; a node on a boundary between parts is summed by each rank of its elements from
/// their forces, which the other ranks of the node send it. Both sums run over the node's elements
/// in ascending id, as on one rank — the same bits for any number of ranks.
///
/// The nodes follow: a rank updates the nodes its elements use (a shared node from the same
/// complete forces on each of its ranks: the same bits), and its step's sums count its own nodes
/// and the shared ones of which it is the lowest rank. The other nodes go stale there, except the
/// watched ones (what every rank reads in a step — the blocks' boundary for the contacts, the
/// loaded facets), whose positions and velocities the rank that counts them sends with its forces
/// to the ranks that do not update them. Every rank's pass and node values (counts, the kinetic energy,
/// kernel seconds) travel in one small all-gather. share_whole_nodes() brings every node to every
/// rank when the whole model is read (outputs, conversion, checkpoints); share_states() does so
/// for the elements' stresses and states. What is sent per step: a force per element corner on
/// the parts' boundaries to each other rank of its node, a position and velocity per watched node
/// to each rank that does not update it, and n_values per rank.
#include "femdem/core/communicator.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/fem/internal_force.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

namespace femdem::fem {

class ElementRanks {
 public:
  ElementRanks() = default;
  ElementRanks(const parallel::Communicator& comm, std::vector<int> owner) : comm_(&comm), owner_(std::move(owner)) {}

  [[nodiscard]] bool distributed() const { return comm_ && comm_->distributed(); }
  [[nodiscard]] const parallel::Communicator& communicator() const { return comm_ ? *comm_ : parallel::single_rank(); }
  [[nodiscard]] int rank() const { return communicator().rank(); }
  [[nodiscard]] int owner(Index element) const { return owner_.empty() ? 0 : owner_[std::size_t(element)]; }
  [[nodiscard]] bool owns(Index element) const { return owner(element) == rank(); }
  /// Every element's rank (empty before distribute()).
  [[nodiscard]] const std::vector<int>& parts() const { return owner_; }

  /// Per element: alive and computed by this rank — the kernels' and the energy sums' flags,
  /// set by plan() (the alive flags change only with the topology, which plans again).
  [[nodiscard]] const std::uint8_t* active() const { return active_.data(); }
  /// Per element: this rank's elements at a shared node, whose forces it sends (and sums there):
  /// the buffer slots a one-thread rank fills (fem/element_forces.hpp).
  [[nodiscard]] const std::uint8_t* buffered() const { return buffered_.data(); }

  /// The exchange for a gather whose slot s belongs to element slot_element[s], the nodes this
  /// rank updates, and the active elements, for the topology whose alive flags are given.
  template <int Dim>
  void plan(const ForceGather& g, const std::vector<Index>& slot_element, Index n_nodes, const std::vector<std::uint8_t>& alive) {
    const int ranks = communicator().size(), me = rank();
    active_.resize(alive.size());
    for (std::size_t e = 0; e < alive.size(); ++e) active_[e] = std::uint8_t(alive[e] && owner_[e] == me);
    own_nodes_.clear(), shared_nodes_.clear(), counted_nodes_.clear(), uncounted_nodes_.clear();
    buffered_.assign(alive.size(), 0);
    boundary_nodes_ = corners_ = corner_messages_ = 0;
    whole_.assign(std::size_t(ranks), {});
    slots_out_.assign(std::size_t(ranks), {}), slots_in_.assign(std::size_t(ranks), {});
    node_ranks_.clear(), node_ranks_start_.assign(std::size_t(n_nodes) + 1, 0);
    std::vector<Index> listed_at(std::size_t(ranks), -1);  // per rank: the last node whose list holds it
    for (Index i = 0; i < n_nodes; ++i) {
      const Index b = g.offsets[std::size_t(i)], e = g.offsets[std::size_t(i) + 1];
      const std::size_t first = node_ranks_.size();
      // each rank once (a Tet4 node has some 20 elements and one or two ranks), then sorted
      for (Index s = b; s < e; ++s)
        if (const int q = owner(slot_element[std::size_t(s)]); listed_at[std::size_t(q)] != i)
          listed_at[std::size_t(q)] = i, node_ranks_.push_back(q);
      std::sort(node_ranks_.begin() + std::ptrdiff_t(first), node_ranks_.end());
      node_ranks_start_[std::size_t(i) + 1] = node_ranks_.size();
      const std::span<const int> of = ranks_of(i);
      // a node without elements is the same everywhere (at rest): every rank updates it, the first counts it
      const bool here = of.empty() || std::binary_search(of.begin(), of.end(), me);
      const int counter = of.empty() ? 0 : of.front();
      if (!of.empty()) whole_[std::size_t(counter)].push_back(i);
      if (of.size() > 1) ++boundary_nodes_, corners_ += std::size_t(e - b), corner_messages_ += std::size_t(e - b) * (of.size() - 1);
      if (!here) continue;
      (counter == me ? counted_nodes_ : uncounted_nodes_).push_back(i);
      if (of.size() == 1) {
        own_nodes_.push_back(i);
        continue;
      }
      shared_nodes_.push_back(i);
      // the halo: this rank's corners at the node go to its other ranks, theirs come here
      for (Index s = b; s < e; ++s) {
        const int q = owner(slot_element[std::size_t(s)]);
        if (q != me) {
          slots_in_[std::size_t(q)].push_back(g.slots[std::size_t(s)]);
          continue;
        }
        buffered_[std::size_t(slot_element[std::size_t(s)])] = 1;
        for (int r : of)
          if (r != me) slots_out_[std::size_t(r)].push_back(g.slots[std::size_t(s)]);
      }
    }
    counted_.assign(std::size_t(n_nodes), 0);
    for (Index i : counted_nodes_) counted_[std::size_t(i)] = 1;
    plan_messages<Dim>();
  }

  /// The nodes every rank reads in a step (watched[i] != 0): their owners send their positions
  /// and velocities with the forces. Kept across plan()s; give it again when it changes.
  template <int Dim>
  void watch(std::vector<std::uint8_t> watched) {
    watched_ = std::move(watched);
    plan_messages<Dim>();
  }

  /// Values of a rank's pass that travel with its forces (its first inverted element, how many
  /// elements reached their limit, the seconds its kernels took since the ranks were set up),
  /// and of its node update (node_values: the kinetic energy of the nodes it counts, which every
  /// rank's check for a blow-up reads): the step needs one collective, not three. (The ledger's
  /// sums travel only when it is due, exact: Simulator::evaluate_ledger.)
  static constexpr std::size_t n_pass_values = 3;
  static constexpr std::size_t n_node_values = 1;
  static constexpr std::size_t n_values = n_pass_values + n_node_values;

  /// After this rank's pass put its elements' forces in element_forces (and, when
  /// `own_nodes_complete`, also added them to f_int, which completes the nodes only its elements
  /// use): the internal force of every node this rank updates, the positions and velocities of
  /// the watched nodes it does not update, and every rank's pass and node values, rank after rank
  /// (pass_values()). The halo's messages, then the values' all-gather.
  template <int Dim>
  void complete_forces(const ForceGather& g, Real* element_forces, Real* f_int, Real* position, Real* velocity,
                       int threads, bool own_nodes_complete, const std::array<Real, n_pass_values>& pass,
                       const std::array<Real, n_node_values>& node_values) {
    if (!own_nodes_complete)
      parallel::for_chunks(Index(own_nodes_.size()), threads, [&](Index lo, Index hi) {
        for (Index k = lo; k < hi; ++k) gather_node<Dim>(g, element_forces, f_int, own_nodes_[std::size_t(k)]);
      });
    for (const Peer& p : sends_) {  // (each message: the watched nodes' motion, then the corners' forces)
      Real* out = halo_.data() + p.at;
      for (Index i : watched_out_[std::size_t(p.rank)]) {
        for (int k = 0; k < Dim; ++k) *out++ = position[std::size_t(i) * Dim + k];
        for (int k = 0; k < Dim; ++k) *out++ = velocity[std::size_t(i) * Dim + k];
      }
      for (std::int64_t s : slots_out_[std::size_t(p.rank)])
        for (int k = 0; k < Dim; ++k) *out++ = element_forces[s + k];
    }
    outgoing_.clear(), incoming_.clear();
    for (const Peer& p : sends_) outgoing_.push_back({p.rank, std::as_bytes(std::span<const Real>(halo_.data() + p.at, p.size))});
    for (const Peer& p : receives_) incoming_.push_back({p.rank, std::as_writable_bytes(std::span<Real>(halo_.data() + p.at, p.size))});
    communicator().exchange(outgoing_, incoming_);
    for (const Peer& p : receives_) {
      const Real* in = halo_.data() + p.at;
      for (Index i : watched_in_[std::size_t(p.rank)]) {
        for (int k = 0; k < Dim; ++k) position[std::size_t(i) * Dim + k] = *in++;
        for (int k = 0; k < Dim; ++k) velocity[std::size_t(i) * Dim + k] = *in++;
      }
      for (std::int64_t s : slots_in_[std::size_t(p.rank)])
        for (int k = 0; k < Dim; ++k) element_forces[s + k] = *in++;
    }
    std::array<Real, n_values> mine;
    std::copy(node_values.begin(), node_values.end(), std::copy(pass.begin(), pass.end(), mine.begin()));
    pass_values_.resize(whole_.size() * n_values);
    communicator().all_gather_known(std::as_bytes(std::span<const Real>(mine)), std::as_writable_bytes(std::span<Real>(pass_values_)),
                                    values_bytes_);
    for (Index i : shared_nodes_) gather_node<Dim>(g, element_forces, f_int, i);
  }

  /// Brings `fields` (each n_nodes × Dim, node-major) of every node from the rank that counts it
  /// to every rank (one collective; a node without elements is the same everywhere already).
  template <int Dim>
  void share_whole_nodes(std::span<Real* const> fields) const {
    const std::size_t width = fields.size() * Dim;
    std::vector<std::size_t> counts(whole_.size());
    std::size_t total = 0;
    for (std::size_t q = 0; q < whole_.size(); ++q) counts[q] = whole_[q].size() * width * sizeof(Real), total += counts[q];
    std::vector<Real> mine, all(total / sizeof(Real));
    const std::vector<Index>& counted_whole = whole_[std::size_t(rank())];
    mine.reserve(counted_whole.size() * width);
    for (Index i : counted_whole)
      for (Real* f : fields) mine.insert(mine.end(), f + std::size_t(i) * Dim, f + std::size_t(i) * Dim + Dim);
    communicator().all_gather_known(std::as_bytes(std::span<const Real>(mine)), std::as_writable_bytes(std::span<Real>(all)),
                                    counts);
    std::size_t at = 0;
    for (std::size_t q = 0; q < whole_.size(); ++q) {
      if (int(q) == rank()) {
        at += whole_[q].size() * width;
        continue;
      }
      for (Index i : whole_[q])
        for (Real* f : fields)
          for (int k = 0; k < Dim; ++k) f[std::size_t(i) * Dim + k] = all[at++];
    }
  }

  /// For work that costs the same for every element (the stable step's eigenvalues), unlike the
  /// pass, whose parts weigh yielding elements more: the alive elements split into equal counts
  /// in ascending id, this rank's share as the ids [first, last) (alive ones only count).
  [[nodiscard]] std::pair<Index, Index> even_share(const std::vector<std::uint8_t>& alive) const {
    const std::size_t n = alive_count(alive);
    const std::size_t me = std::size_t(rank()), ranks = std::size_t(communicator().size());
    // alive ordinals [from, to): parallel::even_share_start's rule, as share_even's
    const std::size_t from = parallel::even_share_start(n, me, ranks), to = parallel::even_share_start(n, me + 1, ranks);
    Index first = Index(alive.size()), last = Index(alive.size());
    std::size_t ordinal = 0;
    for (std::size_t e = 0; e < alive.size(); ++e) {
      if (!alive[e]) continue;
      if (ordinal == from) first = Index(e);
      if (ordinal == to) {
        last = Index(e);
        break;
      }
      ++ordinal;
    }
    return {std::min(first, last), last};
  }

  /// values[e] of every alive element from the rank whose even_share() holds it (one collective).
  template <class T>
  void share_even(std::vector<T>& values, const std::vector<std::uint8_t>& alive) const {
    const std::size_t n = alive_count(alive), ranks = std::size_t(communicator().size());
    std::vector<int> holder(alive.size(), 0);
    std::size_t ordinal = 0, q = 0;
    for (std::size_t e = 0; e < alive.size(); ++e) {
      if (!alive[e]) continue;
      while (ordinal >= parallel::even_share_start(n, q + 1, ranks)) ++q;
      holder[e] = int(q), ++ordinal;
    }
    share_by(values, alive, holder);
  }

  /// The bytes that travel between the ranks per step, each counted once per rank that
  /// receives it (for the run's summary): the halo's messages, and the values' all-gather
  /// (n_values of each rank to every other).
  [[nodiscard]] std::size_t bytes_per_step() const { return bytes_per_step_; }
  /// The ranks this rank sends to and receives from in a step, ascending: its part's neighbours,
  /// and with watched nodes every rank that does not update some of them.
  [[nodiscard]] std::vector<int> peers() const {
    std::vector<int> p;
    for (const Peer& q : sends_) p.push_back(q.rank);
    for (const Peer& q : receives_) p.push_back(q.rank);
    std::sort(p.begin(), p.end());
    p.erase(std::unique(p.begin(), p.end()), p.end());
    return p;
  }
  /// Every rank's pass and node values of the last complete_forces(), n_values per rank in rank order.
  [[nodiscard]] const std::vector<Real>& pass_values() const { return pass_values_; }
  /// The element kernels' seconds on this rank since the ranks were set up or the count was
  /// restarted (sent with the forces), and those of rank q as the last complete_forces() brought
  /// them — the measured load that Simulator's balance compares.
  void add_kernel_seconds(double seconds) { kernel_seconds_ += seconds; }
  /// Counts the kernels' seconds from 0 again (every rank at the same step: the next pass
  /// sends those since then).
  void restart_kernel_seconds() { kernel_seconds_ = 0; }
  [[nodiscard]] double kernel_seconds() const { return kernel_seconds_; }
  [[nodiscard]] double kernel_seconds_of(int q) const {
    const std::size_t at = std::size_t(q) * n_values + (n_pass_values - 1);
    return at < pass_values_.size() ? pass_values_[at] : 0;
  }
  /// The nodes this rank updates whose step sums it counts (ascending), those it updates
  /// without counting them (the shared nodes off the first rank), and per node whether it counts
  /// it — what the constraints' and releases' sums go over.
  [[nodiscard]] std::span<const Index> counted_nodes() const { return counted_nodes_; }
  [[nodiscard]] std::span<const Index> uncounted_nodes() const { return uncounted_nodes_; }
  [[nodiscard]] const std::uint8_t* counted() const { return counted_.data(); }
  /// Nodes whose elements lie on more than one rank (each of those ranks sums them), and the
  /// element corners there, whose forces the halo exchange carries.
  [[nodiscard]] std::size_t shared_nodes() const { return boundary_nodes_; }
  [[nodiscard]] std::size_t shared_corners() const { return corners_; }
  /// The ranks whose elements use node i, ascending (none: a node without elements).
  [[nodiscard]] std::span<const int> ranks_of(Index i) const {
    return {node_ranks_.data() + node_ranks_start_[std::size_t(i)], node_ranks_.data() + node_ranks_start_[std::size_t(i) + 1]};
  }

 private:
  /// How many elements are alive (a nonzero flag, as Mesh::alive() reads it).
  static std::size_t alive_count(const std::vector<std::uint8_t>& alive) {
    return std::size_t(std::count_if(alive.begin(), alive.end(), [](std::uint8_t a) { return a != 0; }));
  }

  /// values[e] of every alive element from rank holder[e] on every rank: each rank sends its
  /// own in ascending e, one all-gather.
  template <class T>
  void share_by(std::vector<T>& values, const std::vector<std::uint8_t>& alive, const std::vector<int>& holder) const {
    static_assert(std::is_trivially_copyable_v<T>, "femdem: the ranks share the bytes of trivially copyable values");
    const int me = rank();
    std::vector<std::size_t> counts(std::size_t(communicator().size()), 0);
    std::vector<T> mine;
    for (std::size_t e = 0; e < alive.size(); ++e) {
      if (!alive[e]) continue;
      counts[std::size_t(holder[e])] += sizeof(T);
      if (holder[e] == me) mine.push_back(values[e]);
    }
    std::vector<std::size_t> at(counts.size(), 0);
    std::size_t total = 0;
    for (std::size_t q = 0; q < counts.size(); ++q) at[q] = total / sizeof(T), total += counts[q];
    std::vector<T> all(total / sizeof(T));
    communicator().all_gather_known(std::as_bytes(std::span<const T>(mine)), std::as_writable_bytes(std::span<T>(all)), counts);
    for (std::size_t e = 0; e < alive.size(); ++e)
      if (alive[e]) values[e] = all[at[std::size_t(holder[e])]++];
  }

  const parallel::Communicator* comm_ = nullptr;
  std::vector<int> owner_;
  std::vector<std::uint8_t> active_, buffered_;
  std::vector<Index> own_nodes_, shared_nodes_;  ///< updated here: summed here alone; summed with other ranks
  std::size_t boundary_nodes_ = 0, corners_ = 0;  ///< (all ranks') nodes with elements on several ranks, their corners
  std::size_t corner_messages_ = 0;  ///< (all ranks') corner forces sent per step
  std::size_t bytes_per_step_ = 0;
  double kernel_seconds_ = 0;
  std::vector<std::vector<Index>> whole_;  ///< per rank: the nodes it counts (sends whole), but those without elements
  std::vector<int> node_ranks_;            ///< per node, from node_ranks_start_: its elements' ranks, ascending
  std::vector<std::size_t> node_ranks_start_;
  std::vector<std::vector<std::int64_t>> slots_out_, slots_in_;  ///< per rank: the corner slots sent to it, received from it
  std::vector<std::vector<Index>> watched_out_, watched_in_;   ///< per rank: the watched nodes whose motion goes to it, comes from it
  std::vector<Index> counted_nodes_, uncounted_nodes_;
  std::vector<std::uint8_t> counted_, watched_;
  struct Peer {
    int rank = 0;
    std::size_t at = 0, size = 0;  ///< where its message lies in halo_, and its values
  };
  std::vector<Peer> sends_, receives_;
  std::vector<parallel::Communicator::Outgoing> outgoing_;  // (scratch of complete_forces: spans into halo_)
  std::vector<parallel::Communicator::Incoming> incoming_;
  std::vector<Real> halo_, pass_values_;
  std::vector<std::size_t> values_bytes_;

  template <int Dim>
  void plan_messages() {
    const std::size_t ranks = whole_.size();
    const int me = rank();
    // a watched node's motion goes from the rank that counts it to each rank that does not update it
    watched_out_.assign(ranks, {}), watched_in_.assign(ranks, {});
    std::size_t watched_messages = 0;  // (all ranks')
    for (std::size_t q = 0; q < ranks; ++q)
      for (Index i : whole_[q]) {
        if (std::size_t(i) >= watched_.size() || !watched_[std::size_t(i)]) continue;
        const std::span<const int> of = ranks_of(i);
        watched_messages += ranks - of.size();
        for (std::size_t r = 0; r < ranks; ++r) {
          if (std::binary_search(of.begin(), of.end(), int(r))) continue;
          if (int(q) == me) watched_out_[r].push_back(i);
          if (int(r) == me) watched_in_[q].push_back(i);
        }
      }
    sends_.clear(), receives_.clear();
    std::size_t size = 0;
    for (std::size_t r = 0; r < ranks; ++r) {
      const std::size_t out = watched_out_[r].size() * 2 * Dim + slots_out_[r].size() * Dim;
      if (out > 0) sends_.push_back({int(r), size, out}), size += out;
    }
    for (std::size_t r = 0; r < ranks; ++r) {
      const std::size_t in = watched_in_[r].size() * 2 * Dim + slots_in_[r].size() * Dim;
      if (in > 0) receives_.push_back({int(r), size, in}), size += in;
    }
    halo_.assign(size, 0);
    values_bytes_.assign(ranks, n_values * sizeof(Real));
    bytes_per_step_ = (corner_messages_ * Dim + watched_messages * 2 * Dim + ranks * (ranks - 1) * n_values) * sizeof(Real);
  }
};

}  // namespace femdem::fem
