#pragma once
/// \file fem/element_ranks.hpp
/// The element pass spread over ranks (MPI): each rank computes the elements it owns (a part of
/// mesh/partition.hpp) and the ranks then complete the internal forces they need with one
/// all-gather. A node whose elements all belong to one rank is summed there alone; a node on a
/// boundary between parts is summed by every rank from its elements' forces, which their owners
/// send. Both sums run over the node's elements in ascending id, as on one rank — the same bits
/// for any number of ranks.
///
/// The nodes follow: a rank updates the nodes only its elements use and every shared node (from
/// the same complete forces everywhere: the same bits), and its step's sums count its own nodes
/// (the shared ones count on the first rank). The other ranks' own nodes go stale there, except
/// the watched ones (what every rank reads in a step — the blocks' boundary for the contacts, the
/// loaded facets), whose positions and velocities their owner sends with its forces.
/// share_whole_nodes() brings every node to every rank when the whole model is read (outputs,
/// conversion, checkpoints); share_states() does so for the elements' stresses and states. What is
/// sent per step: a position and velocity per watched node plus a force per element corner on the
/// parts' boundaries.
#include "femdem/core/communicator.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/fem/internal_force.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <type_traits>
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
    own_nodes_.clear(), shared_nodes_.clear();
    buffered_.assign(alive.size(), 0);
    boundary_nodes_ = 0;
    whole_.assign(std::size_t(ranks), {}), slots_.assign(std::size_t(ranks), {});
    for (Index i = 0; i < n_nodes; ++i) {
      const Index b = g.offsets[std::size_t(i)], e = g.offsets[std::size_t(i) + 1];
      int only = b < e ? owner(slot_element[std::size_t(b)]) : -1;
      for (Index s = b; s < e && only >= 0; ++s)
        if (owner(slot_element[std::size_t(s)]) != only) only = -1;
      if (only >= 0) {
        whole_[std::size_t(only)].push_back(i);
        if (only == me) own_nodes_.push_back(i);
        continue;
      }
      shared_nodes_.push_back(i);  // (a node without elements too: its sum is 0 everywhere)
      if (b < e) ++boundary_nodes_;
      for (Index s = b; s < e; ++s) {
        const int q = owner(slot_element[std::size_t(s)]);
        slots_[std::size_t(q)].push_back(g.slots[std::size_t(s)]);
        if (q == me) buffered_[std::size_t(slot_element[std::size_t(s)])] = 1;
      }
    }
    // the step's node sums: own nodes here, the shared ones on the first rank
    counted_nodes_ = own_nodes_;
    uncounted_nodes_.clear();
    if (me == 0) {
      counted_nodes_.insert(counted_nodes_.end(), shared_nodes_.begin(), shared_nodes_.end());
      std::sort(counted_nodes_.begin(), counted_nodes_.end());
    } else {
      uncounted_nodes_ = shared_nodes_;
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

  /// Values of a rank's pass that travel with its forces (its energies, its first inverted
  /// element, how many elements reached their limit, the seconds its kernels took since the
  /// ranks were set up), and of its node update (node_values): the step needs one collective,
  /// not three.
  static constexpr std::size_t n_pass_values = 8;
  static constexpr std::size_t n_node_values = 8;
  static constexpr std::size_t n_values = n_pass_values + n_node_values;

  /// After this rank's pass put its elements' forces in element_forces (and, when
  /// `own_nodes_complete`, also added them to f_int, which completes the nodes only its elements
  /// use): the internal force of every node this rank updates, the positions and velocities of
  /// the other ranks' watched nodes, and every rank's pass and node values, rank after rank
  /// (pass_values()).
  template <int Dim>
  void complete_forces(const ForceGather& g, Real* element_forces, Real* f_int, Real* position, Real* velocity,
                       int threads, bool own_nodes_complete, const std::array<Real, n_pass_values>& pass,
                       const std::array<Real, n_node_values>& node_values) {
    if (!own_nodes_complete)
      parallel::for_chunks(Index(own_nodes_.size()), threads, [&](Index lo, Index hi) {
        for (Index k = lo; k < hi; ++k) gather_node<Dim>(g, element_forces, f_int, own_nodes_[std::size_t(k)]);
      });
    const auto& sent = sent_[std::size_t(rank())];
    const auto& slots = slots_[std::size_t(rank())];
    send_.resize(n_values + sent.size() * 2 * Dim + slots.size() * Dim);
    Real* out = std::copy(node_values.begin(), node_values.end(), std::copy(pass.begin(), pass.end(), send_.data()));
    for (Index i : sent) {
      for (int k = 0; k < Dim; ++k) *out++ = position[std::size_t(i) * Dim + k];
      for (int k = 0; k < Dim; ++k) *out++ = velocity[std::size_t(i) * Dim + k];
    }
    for (std::int64_t s : slots)
      for (int k = 0; k < Dim; ++k) *out++ = element_forces[s + k];
    communicator().all_gather_known(std::as_bytes(std::span<const Real>(send_)), std::as_writable_bytes(std::span<Real>(received_)),
                                    bytes_);
    const std::vector<Real>& all = received_;
    std::size_t at = 0;
    pass_values_.resize(whole_.size() * n_values);
    for (std::size_t q = 0; q < whole_.size(); ++q) {
      const bool mine = int(q) == rank();
      for (std::size_t k = 0; k < n_values; ++k) pass_values_[q * n_values + k] = all[at++];
      for (Index i : sent_[q]) {
        if (!mine)
          for (int k = 0; k < Dim; ++k) {
            position[std::size_t(i) * Dim + k] = all[at + std::size_t(k)];
            velocity[std::size_t(i) * Dim + k] = all[at + std::size_t(Dim + k)];
          }
        at += 2 * Dim;
      }
      for (std::int64_t s : slots_[q]) {
        if (!mine)
          for (int k = 0; k < Dim; ++k) element_forces[s + k] = all[at + std::size_t(k)];
        at += Dim;
      }
    }
    for (Index i : shared_nodes_) gather_node<Dim>(g, element_forces, f_int, i);
  }

  /// Brings `fields` (each n_nodes × Dim, node-major) of every node from the rank that updates it
  /// alone to every rank (one collective; the shared nodes are the same everywhere already).
  template <int Dim>
  void share_whole_nodes(std::span<Real* const> fields) const {
    const std::size_t width = fields.size() * Dim;
    std::vector<std::size_t> counts(whole_.size());
    std::size_t total = 0;
    for (std::size_t q = 0; q < whole_.size(); ++q) counts[q] = whole_[q].size() * width * sizeof(Real), total += counts[q];
    std::vector<Real> mine, all(total / sizeof(Real));
    mine.reserve(own_nodes_.size() * width);
    for (Index i : own_nodes_)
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

  /// values[e] of every element alive in `alive` from the rank that owns it, on every rank
  /// (this rank sends those of its own; one collective).
  template <class T>
  void share_per_element(std::vector<T>& values, const std::vector<std::uint8_t>& alive) const {
    static_assert(std::is_trivially_copyable_v<T>, "femdem: share_per_element sends the bytes of trivially copyable values");
    const int me = rank();
    std::vector<std::size_t> counts(std::size_t(communicator().size()), 0);
    std::vector<T> mine;
    for (std::size_t e = 0; e < alive.size(); ++e) {
      if (!alive[e]) continue;
      counts[std::size_t(owner_[e])] += sizeof(T);
      if (owner_[e] == me) mine.push_back(values[e]);
    }
    std::vector<std::size_t> at(counts.size(), 0);
    std::size_t total = 0;
    for (std::size_t q = 0; q < counts.size(); ++q) at[q] = total / sizeof(T), total += counts[q];
    std::vector<T> all(total / sizeof(T));
    communicator().all_gather_known(std::as_bytes(std::span<const T>(mine)), std::as_writable_bytes(std::span<T>(all)), counts);
    for (std::size_t e = 0; e < alive.size(); ++e)
      if (alive[e]) values[e] = all[at[std::size_t(owner_[e])]++];
  }

  /// The bytes all ranks send per step (for the run's summary).
  [[nodiscard]] std::size_t bytes_per_step() const {
    std::size_t total = 0;
    for (std::size_t b : bytes_) total += b;
    return total;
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
  /// Nodes whose elements lie on more than one rank (every rank sums them), and the element
  /// corners there: what a halo exchange between neighbouring parts would carry.
  [[nodiscard]] std::size_t shared_nodes() const { return boundary_nodes_; }
  [[nodiscard]] std::size_t shared_corners() const {
    std::size_t n = 0;
    for (const auto& s : slots_) n += s.size();
    return n;
  }

 private:
  const parallel::Communicator* comm_ = nullptr;
  std::vector<int> owner_;
  std::vector<std::uint8_t> active_, buffered_;
  std::vector<Index> own_nodes_, shared_nodes_;  ///< summed here alone; summed by every rank
  std::size_t boundary_nodes_ = 0;               ///< of shared_nodes_, those with elements
  double kernel_seconds_ = 0;
  std::vector<std::vector<Index>> whole_;          ///< per rank: the nodes it sums whole
  std::vector<std::vector<std::int64_t>> slots_;   ///< per rank: its element slots at shared nodes
  std::vector<Index> counted_nodes_, uncounted_nodes_;
  std::vector<std::uint8_t> counted_, watched_;
  std::vector<std::vector<Index>> sent_;  ///< per rank: its watched nodes, whose motion it sends
  std::vector<Real> send_, received_, pass_values_;
  std::vector<std::size_t> bytes_;  ///< per rank: what it sends per step

  template <int Dim>
  void plan_messages() {
    sent_.assign(whole_.size(), {});
    for (std::size_t q = 0; q < whole_.size(); ++q)
      for (Index i : whole_[q])
        if (std::size_t(i) < watched_.size() && watched_[std::size_t(i)]) sent_[q].push_back(i);
    bytes_.resize(whole_.size());
    std::size_t total = 0;
    for (std::size_t q = 0; q < whole_.size(); ++q) {
      bytes_[q] = (n_values + sent_[q].size() * 2 * Dim + slots_[q].size() * Dim) * sizeof(Real);
      total += bytes_[q];
    }
    received_.resize(total / sizeof(Real));
  }
};

}  // namespace femdem::fem
