#pragma once
// Ranks as threads of one process, for the unit suite: an in-process parallel::Communicator whose
// collectives are MPI's (every rank calls them in the same order; what is gathered comes in rank
// order), so that what femdem does on ranks is tested without mpirun and under the sanitizers.
#include "femdem/core/communicator.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <span>
#include <stdexcept>
#include <thread>
#include <vector>

namespace femdem::testing {

/// A barrier of n threads on a mutex and a condition variable (libstdc++ 12's std::barrier can
/// miss a wake-up and hang: it did under ctest here). A rank that waits longer than `patience`
/// for the others throws, and so does every later wait: ranks whose collectives diverged (one
/// calls a collective the others do not) fail the test instead of hanging it.
class Barrier {
 public:
  explicit Barrier(int n, std::chrono::seconds patience = std::chrono::seconds(300)) : n_(n), patience_(patience) {}
  void arrive_and_wait() {
    std::unique_lock lock(mutex_);
    if (broken_) throw std::runtime_error("in-process ranks: another rank gave up waiting in a collective");
    const long generation = generation_;
    if (++arrived_ == n_) {
      arrived_ = 0, ++generation_;
      woken_.notify_all();
      return;
    }
    woken_.wait_for(lock, patience_, [&] { return generation_ != generation || broken_; });
    if (generation_ != generation) return;
    broken_ = true;
    woken_.notify_all();
    throw std::runtime_error(
        "in-process ranks: a rank waited for the others in a collective in vain: the ranks called different "
        "collectives (their states diverged, or one failed)");
  }

 private:
  int n_, arrived_ = 0;
  long generation_ = 0;
  std::chrono::seconds patience_;
  bool broken_ = false;
  std::mutex mutex_;
  std::condition_variable woken_;
};

/// N ranks in one process: each collective waits for all, reads the others' parts, waits again.
class InProcessRanks {
  class Rank final : public parallel::Communicator {
   public:
    Rank(InProcessRanks& all, int rank) : all_(&all), rank_(rank) {}
    [[nodiscard]] int rank() const override { return rank_; }
    [[nodiscard]] int size() const override { return all_->n_; }
    void all_gather(std::span<const std::byte> mine, std::vector<std::byte>& all, std::vector<std::size_t>& counts) const override {
      all_->parts_[std::size_t(rank_)].assign(mine.begin(), mine.end());
      all_->sync_.arrive_and_wait();
      all.clear(), counts.clear();
      for (const auto& p : all_->parts_) all.insert(all.end(), p.begin(), p.end()), counts.push_back(p.size());
      all_->sync_.arrive_and_wait();
    }
    void all_gather_known(std::span<const std::byte> mine, std::span<std::byte> all, std::span<const std::size_t> counts) const override {
      std::vector<std::byte> joined;
      std::vector<std::size_t> sizes;
      all_gather(mine, joined, sizes);
      if (!std::equal(sizes.begin(), sizes.end(), counts.begin(), counts.end()))
        throw std::logic_error("all_gather_known: the ranks' sizes differ from the agreed ones");
      std::copy(joined.begin(), joined.end(), all.begin());
    }
    [[nodiscard]] long max(long mine) const override {
      std::vector<std::byte> joined;
      std::vector<std::size_t> sizes;
      all_gather(std::as_bytes(std::span<const long>(&mine, 1)), joined, sizes);
      long m = mine;
      for (std::size_t q = 0; q < sizes.size(); ++q) m = std::max(m, reinterpret_cast<const long*>(joined.data())[q]);
      return m;
    }
    void exchange(std::span<const Outgoing> sends, std::span<const Incoming> receives) const override {
      auto& from_me = all_->mail_[std::size_t(rank_)];
      for (auto& box : from_me) box.clear();
      for (const Outgoing& out : sends) from_me[std::size_t(out.rank)].assign(out.bytes.begin(), out.bytes.end());
      all_->sync_.arrive_and_wait();
      for (const Incoming& in : receives) {
        const auto& box = all_->mail_[std::size_t(in.rank)][std::size_t(rank_)];
        if (box.size() != in.bytes.size()) throw std::logic_error("exchange: a rank sent another size than this rank planned for");
        std::copy(box.begin(), box.end(), in.bytes.begin());
      }
      all_->sync_.arrive_and_wait();
    }

   private:
    InProcessRanks* all_;
    int rank_;
  };

 public:
  explicit InProcessRanks(int n)
      : n_(n), sync_(n), parts_(std::size_t(n)), mail_(std::size_t(n), std::vector<std::vector<std::byte>>(std::size_t(n))) {
    for (int r = 0; r < n; ++r) ranks_.push_back(std::make_unique<Rank>(*this, r));
  }
  /// Runs f(rank's communicator, rank) on n threads at once; rethrows the first failure.
  template <class F>
  void run(F&& f) {
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n_));
    std::vector<std::thread> threads;
    for (int r = 0; r < n_; ++r)
      threads.emplace_back([&, r] {
        try {
          f(static_cast<const parallel::Communicator&>(*ranks_[std::size_t(r)]), r);
        } catch (...) {
          errors[std::size_t(r)] = std::current_exception();
        }
      });
    for (auto& t : threads) t.join();
    for (auto& e : errors)
      if (e) std::rethrow_exception(e);
  }

 private:
  int n_;
  Barrier sync_;
  std::vector<std::vector<std::byte>> parts_;
  std::vector<std::vector<std::vector<std::byte>>> mail_;  ///< [from][to]: the last exchange's messages
  std::vector<std::unique_ptr<Rank>> ranks_;
};

}  // namespace femdem::testing
