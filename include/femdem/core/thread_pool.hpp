#pragma once
/// \file core/thread_pool.hpp
/// The threads behind parallel::for_chunks (core/parallel.hpp): a pool whose calling thread never
/// waits for a thread that has not started. A loop of T threads cuts its chunks into T
/// contiguous blocks, block k owned by thread k (the caller is 0, worker w is w + 1), the same in
/// every loop of the same size — so that each thread works on the same elements and nodes step
/// after step, in its own cache. A thread claims its block's chunks one at a time, then takes
/// the chunks left in the others' blocks (a late or absent thread's). The caller waits only for
/// chunks a worker has claimed and not finished. On a machine shared with other work (or with
/// more threads than cores) a worker that the scheduler keeps off the cores then costs nothing:
/// the caller runs its chunks; and where workers are preempted with chunks in hand, the pool
/// backs off to the calling thread for a while (watch_waiting()). OpenMP's `parallel for
/// schedule(static)` gives every thread its share up front and ends in a barrier for all of
/// them, and its threads spin between loops: one descheduled thread stalls every loop of every
/// step (measured: with one other busy process on the 2 cores, 2 threads 2.5× slower than one).
///
/// Which thread runs a chunk does not change the results: callers keep per-chunk results and
/// combine them in chunk order. Workers spin briefly for the next loop (a step's loops come
/// microseconds apart), then sleep on a condition variable, so that an idle pool uses no CPU.
/// A loop started from inside a chunk, or while another thread's loop holds the pool, runs on
/// the calling thread alone.
#include "femdem/core/types.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__linux__)
#include <sched.h>
#endif
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace femdem::parallel {

/// The cores this process may run on (its CPU affinity mask; std::thread::hardware_concurrency()
/// where the mask cannot be read), at least 1. `taskset`, cgroups' cpusets and batch systems
/// narrow the mask: this is what a run can use, not what the machine has.
[[nodiscard]] inline int available_cores() {
#if defined(__linux__)
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
#endif
  return std::max(1u, std::thread::hardware_concurrency());
}

namespace detail {
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}
/// Set while a thread runs chunks: a loop started from a chunk runs serially.
inline thread_local bool in_chunk_loop = false;
}  // namespace detail

class ChunkPool {
 public:
  /// How long a worker spins for the next loop before it sleeps, unless the environment's
  /// FEMDEM_SPIN_US says otherwise (0: sleep at once). Long enough to bridge the serial parts of
  /// a step, so that a worker is awake when the next loop starts (waking a sleeping one costs
  /// tens of microseconds on a virtual machine); short enough that an idle pool soon stops.
  static constexpr std::chrono::microseconds default_spin_time{200};

  /// The process's pool (started on first use, one worker fewer than the most threads asked).
  static ChunkPool& instance() {
    static ChunkPool pool;
    return pool;
  }

  ChunkPool() : spin_time_(spin_time_from_environment()) {}
  ChunkPool(const ChunkPool&) = delete;
  ChunkPool& operator=(const ChunkPool&) = delete;
  ~ChunkPool() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
  }

  /// Runs body(c) for every c in [0, n_chunks), on the calling thread and on up to threads − 1
  /// workers. Returns when every chunk has run; rethrows the exception of the lowest chunk
  /// that threw (the others still run).
  template <class Body>
  void run(Index n_chunks, int threads, Body& body) {
    if (threads <= 1 || n_chunks <= 1 || detail::in_chunk_loop || !dispatch_.try_lock()) {
      run_serially(n_chunks, body);
      return;
    }
    std::lock_guard dispatch(dispatch_, std::adopt_lock);
    if (serial_loops_left_ > 0) {  // backing off: the workers did not get the cores lately
      --serial_loops_left_;
      ++statistics_.loops_backed_off;
      run_serially(n_chunks, body);
      return;
    }
    ++statistics_.loops_shared;
    const auto started = std::chrono::steady_clock::now();
    start_workers(threads - 1);
    Job job;
    job.call = [](void* b, Index c) { (*static_cast<Body*>(b))(c); };
    job.body = &body;
    job.team = threads;
    job.blocks = blocks(threads);
    for (int k = 0; k < threads; ++k) {
      job.blocks[k].next.store(n_chunks * k / threads, std::memory_order_relaxed);
      job.blocks[k].end = n_chunks * (k + 1) / threads;
    }
    {
      std::lock_guard lock(mutex_);
      job_ = &job;
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    detail::in_chunk_loop = true;
    work(job, 0);
    detail::in_chunk_loop = false;
    {
      std::lock_guard lock(mutex_);
      job_ = nullptr;  // no worker joins from now on
    }
    // the chunks are all claimed: wait for the workers still running one (a preempted one gets
    // this core by the yield)
    const auto claimed = std::chrono::steady_clock::now();
    for (int spins = 0; job.inside.load(std::memory_order_acquire) > 0; ++spins) {
      if (spins < 1000) detail::cpu_relax();
      else std::this_thread::yield();
    }
    watch_waiting(started, claimed, std::chrono::steady_clock::now());
    if (job.error) std::rethrow_exception(job.error);
  }

  /// What the pool did since it started: loops shared with the workers, loops it ran alone while
  /// backing off, and how often it backed off (summary.json's thread_pool; a quiet machine: 0).
  struct Statistics {
    std::uint64_t loops_shared = 0, loops_backed_off = 0, back_offs = 0;
  };
  [[nodiscard]] Statistics statistics() {
    std::lock_guard dispatch(dispatch_);
    return statistics_;
  }

 private:
  /// A thread's share of a loop: chunks [next, end), claimed from the front.
  struct alignas(64) Block {
    std::atomic<Index> next{0};
    Index end = 0;
  };
  struct Job {
    void (*call)(void*, Index) = nullptr;
    void* body = nullptr;
    int team = 1;                  ///< the caller and the workers 1 … team − 1
    Block* blocks = nullptr;
    std::atomic<int> inside{0};    ///< workers in work(): the job outlives them
    std::mutex error_mutex;
    std::exception_ptr error;
    Index error_chunk = std::numeric_limits<Index>::max();
  };

  /// Where other processes hold the cores (a shared machine, more threads than cores), a worker
  /// is preempted while it holds a chunk and the caller waits for the scheduler to give it its
  /// core back. When those waits take a fifth of the loops' time, over a window of loops, the
  /// pool runs the next loops on the calling thread alone (back_off_loops, a fraction of a
  /// second of a run), then tries its workers again. The results do not change, only who works.
  void watch_waiting(std::chrono::steady_clock::time_point started, std::chrono::steady_clock::time_point claimed,
                     std::chrono::steady_clock::time_point done) {
    waited_ += done - claimed;
    looped_ += done - started;
    if (++loops_watched_ < watch_window) return;
    if (waited_ > looped_ / 5) serial_loops_left_ = back_off_loops, ++statistics_.back_offs;
    waited_ = looped_ = {};
    loops_watched_ = 0;
  }
  static constexpr int watch_window = 256, back_off_loops = 4096;

  /// The pool's blocks for a team of `n` (under dispatch_: one loop at a time).
  Block* blocks(int n) {
    if (int(block_store_.size()) < n) block_store_ = std::vector<Block>(std::size_t(n));
    return block_store_.data();
  }

  template <class Body>
  static void run_serially(Index n_chunks, Body& body) {
    const bool outer = !detail::in_chunk_loop;
    detail::in_chunk_loop = true;
    std::exception_ptr error;  // the first chunk's to throw; the others still run, as in parallel
    for (Index c = 0; c < n_chunks; ++c) {
      try {
        body(c);
      } catch (...) {
        if (!error) error = std::current_exception();
      }
    }
    if (outer) detail::in_chunk_loop = false;
    if (error) std::rethrow_exception(error);
  }

  /// Thread k's part of a loop: its own block, then what is left of the others'.
  static void work(Job& job, int k) {
    for (int d = 0; d < job.team; ++d) {
      Block& b = job.blocks[(k + d) % job.team];
      for (Index c = b.next.fetch_add(1, std::memory_order_relaxed); c < b.end; c = b.next.fetch_add(1, std::memory_order_relaxed)) {
        try {
          job.call(job.body, c);
        } catch (...) {
          std::lock_guard lock(job.error_mutex);
          if (c < job.error_chunk) job.error = std::current_exception(), job.error_chunk = c;
        }
      }
    }
  }

  void start_workers(int n) {
    if (int(workers_.size()) >= n) return;
    std::lock_guard lock(mutex_);
    while (int(workers_.size()) < n) {
      const int member = int(workers_.size()) + 1;  // its block in every loop it joins
      workers_.emplace_back([this, member] { worker_loop(member); });
    }
  }

  void worker_loop(int member) {
    detail::in_chunk_loop = true;  // a worker never starts a loop of its own
    std::uint64_t seen = generation_.load(std::memory_order_acquire);
    for (;;) {
      const auto spin_until = std::chrono::steady_clock::now() + spin_time_;
      while (generation_.load(std::memory_order_acquire) == seen && std::chrono::steady_clock::now() < spin_until)
        for (int k = 0; k < 16; ++k) detail::cpu_relax();
      Job* job = nullptr;
      {
        std::unique_lock lock(mutex_);
        // stop_ too: a worker that started after the pool's last loop (or its end) has seen its generation
        wake_.wait(lock, [&] { return stop_ || generation_.load(std::memory_order_relaxed) != seen; });
        if (stop_) return;
        seen = generation_.load(std::memory_order_relaxed);
        job = job_;
        if (!job || member >= job->team) continue;
        job->inside.fetch_add(1, std::memory_order_relaxed);
      }
      work(*job, member);
      job->inside.fetch_sub(1, std::memory_order_release);  // the worker's last touch of the job
    }
  }

  static std::chrono::microseconds spin_time_from_environment() {
    const char* text = std::getenv("FEMDEM_SPIN_US");
    if (!text || !*text) return default_spin_time;
    char* end = nullptr;
    const long us = std::strtol(text, &end, 10);
    return *end == 0 && us >= 0 && us <= 10'000'000 ? std::chrono::microseconds(us) : default_spin_time;
  }

  const std::chrono::microseconds spin_time_;
  std::mutex dispatch_;  ///< one loop at a time uses the workers
  std::mutex mutex_;     ///< guards job_, stop_, workers_
  std::condition_variable wake_;
  std::atomic<std::uint64_t> generation_{0};
  Job* job_ = nullptr;
  bool stop_ = false;
  std::vector<std::thread> workers_;
  std::vector<Block> block_store_;
  // watch_waiting()'s window (under dispatch_)
  std::chrono::steady_clock::duration waited_{}, looped_{};
  int loops_watched_ = 0, serial_loops_left_ = 0;
  Statistics statistics_;  // (under dispatch_)
};

}  // namespace femdem::parallel
