#pragma once
/// \file core/communicator.hpp
/// The ranks a run is spread over (MPI), as the few collective operations the step needs. Every
/// operation is collective: every rank calls it, in the same order. Results never depend on
/// timing — what is gathered comes in rank order, and sums are formed in rank order on every rank
/// (not by MPI_Allreduce, whose order the library chooses), so every rank holds the same bits.
///
/// A Simulator without a communicator, or with `single_rank()`, is one process; `world()` is
/// MPI_COMM_WORLD when femdem was built with MPI and the process was started by mpirun (see
/// `start_ranks()`), else the single rank. The calls are per step, never per element: virtual.
#include "femdem/core/error.hpp"
#include "femdem/core/exact_sum.hpp"
#include "femdem/core/parallel.hpp"
#include "femdem/core/types.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>
#include <exception>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

namespace femdem::parallel {

class Communicator {
 public:
  virtual ~Communicator() = default;
  [[nodiscard]] virtual int rank() const = 0;
  [[nodiscard]] virtual int size() const = 0;
  /// Every rank's bytes, concatenated in rank order, on every rank; counts[q]: rank q's bytes.
  virtual void all_gather(std::span<const std::byte> mine, std::vector<std::byte>& all,
                          std::vector<std::size_t>& counts) const = 0;
  /// all_gather() when every rank knows every rank's size beforehand (counts[q] bytes from rank
  /// q; `all` holds their sum): one collective instead of two.
  virtual void all_gather_known(std::span<const std::byte> mine, std::span<std::byte> all,
                                std::span<const std::size_t> counts) const = 0;
  /// The largest of every rank's value (exact: no rounding).
  [[nodiscard]] virtual long max(long mine) const = 0;

  /// Bytes for, or from, one other rank in exchange().
  struct Outgoing {
    int rank = 0;
    std::span<const std::byte> bytes;
  };
  struct Incoming {
    int rank = 0;
    std::span<std::byte> bytes;
  };
  /// A halo exchange, point to point: this rank's messages go to the ranks they name and those
  /// it expects arrive, each of the size both ranks planned (a rank named in no message is not
  /// waited for). Every rank calls it at the same point of the step, with or without messages,
  /// as it calls the collectives.
  virtual void exchange(std::span<const Outgoing> sends, std::span<const Incoming> receives) const = 0;

  [[nodiscard]] bool distributed() const { return size() > 1; }
};

/// One process: the collectives are copies.
class SingleRank final : public Communicator {
 public:
  [[nodiscard]] int rank() const override { return 0; }
  [[nodiscard]] int size() const override { return 1; }
  void all_gather(std::span<const std::byte> mine, std::vector<std::byte>& all, std::vector<std::size_t>& counts) const override {
    all.assign(mine.begin(), mine.end());
    counts.assign(1, mine.size());
  }
  void all_gather_known(std::span<const std::byte> mine, std::span<std::byte> all, std::span<const std::size_t>) const override {
    std::memcpy(all.data(), mine.data(), mine.size());
  }
  [[nodiscard]] long max(long mine) const override { return mine; }
  void exchange(std::span<const Outgoing>, std::span<const Incoming>) const override {}  // (no other rank)
};

/// The one-process communicator.
[[nodiscard]] const Communicator& single_rank();
/// MPI_COMM_WORLD after start_ranks() under mpirun; else single_rank().
[[nodiscard]] const Communicator& world();
/// Starts MPI when femdem was built with it and the process was launched by mpirun (or another
/// MPI launcher: OMPI_*, PMI_* or PMIX_* in the environment); a plain run stays one process and
/// never touches MPI. Call once, first thing in main(); stop_ranks() at its end.
void start_ranks(int& argc, char**& argv);
void stop_ranks();
/// The ranks an MPI launcher started this process among (OMPI_COMM_WORLD_SIZE, PMI_SIZE in the
/// environment), and those on this machine (OMPI_COMM_WORLD_LOCAL_SIZE); 1 without a launcher.
[[nodiscard]] int launched_ranks();
[[nodiscard]] int launched_ranks_on_this_machine();
/// Whether this femdem was built with MPI.
[[nodiscard]] bool built_with_mpi();

// ------------------------------------------------------------------ typed helpers --------

/// Every rank's values of a trivially copyable T, concatenated in rank order; counts[q]: rank q's.
template <class T>
[[nodiscard]] std::vector<T> all_gather(const Communicator& comm, std::span<const T> mine,
                                        std::vector<std::size_t>* counts = nullptr) {
  static_assert(std::is_trivially_copyable_v<T>, "femdem: all_gather sends the bytes of trivially copyable values");
  std::vector<std::byte> all;
  std::vector<std::size_t> bytes;
  comm.all_gather(std::as_bytes(mine), all, bytes);
  std::vector<T> out(all.size() / sizeof(T));
  if (!all.empty()) std::memcpy(out.data(), all.data(), all.size());
  if (counts) {
    counts->resize(bytes.size());
    for (std::size_t q = 0; q < bytes.size(); ++q) (*counts)[q] = bytes[q] / sizeof(T);
  }
  return out;
}

/// Every rank's N values on every rank, rank after rank (N × ranks values).
template <std::size_t N>
[[nodiscard]] std::vector<Real> values_of_ranks(const Communicator& comm, const std::array<Real, N>& mine) {
  std::vector<Real> all(std::size_t(comm.size()) * N);
  const std::vector<std::size_t> counts(std::size_t(comm.size()), N * sizeof(Real));
  comm.all_gather_known(std::as_bytes(std::span<const Real>(mine)), std::as_writable_bytes(std::span<Real>(all)), counts);
  return all;
}

/// Σ over ranks of each of N values, added in rank order (the same bits on every rank).
template <std::size_t N>
[[nodiscard]] std::array<Real, N> sum_over_ranks(const Communicator& comm, const std::array<Real, N>& mine) {
  if (!comm.distributed()) return mine;
  const std::vector<Real> all = values_of_ranks(comm, mine);
  std::array<Real, N> total{};
  for (std::size_t q = 0; q * N < all.size(); ++q)
    for (std::size_t k = 0; k < N; ++k) total[k] += all[q * N + k];
  return total;
}

/// Σ over ranks of each of N exact sums, still exact: the same on every rank, and what one
/// process that added every term itself holds, however the terms were parted (core/exact_sum.hpp).
template <std::size_t N>
[[nodiscard]] std::array<ExactSum, N> exact_total_over_ranks(const Communicator& comm, const std::array<ExactSum, N>& mine) {
  if (!comm.distributed()) return mine;
  const std::vector<ExactSum> all = all_gather(comm, std::span<const ExactSum>(mine));
  std::array<ExactSum, N> total{};
  for (std::size_t k = 0; k < all.size(); ++k) total[k % N] += all[k];
  return total;
}
/// The same, each rounded once.
template <std::size_t N>
[[nodiscard]] std::array<Real, N> exact_over_ranks(const Communicator& comm, const std::array<ExactSum, N>& mine) {
  const std::array<ExactSum, N> total = exact_total_over_ranks(comm, mine);
  std::array<Real, N> values{};
  for (std::size_t k = 0; k < N; ++k) values[k] = total[k].value();
  return values;
}

namespace detail {
/// How a value travels between ranks: as its bytes when trivially copyable, a std::pair of such
/// members as a plain struct of the two (std::pair's assignment makes it not trivially copyable).
template <class T>
struct Wire {
  using type = T;
  static T to(const T& v) { return v; }
  static T from(const T& w) { return w; }
};
template <class A, class B>
struct Wire<std::pair<A, B>> {
  struct type {
    A first;
    B second;
  };
  static type to(const std::pair<A, B>& v) { return {v.first, v.second}; }
  static std::pair<A, B> from(const type& w) { return {w.first, w.second}; }
};
}  // namespace detail

/// Every rank's list, joined in rank order (one all-gather; a std::pair travels as its two
/// members); counts[q]: how many entries rank q sent.
template <class T>
[[nodiscard]] std::vector<T> all_gather_list(const Communicator& comm, const std::vector<T>& mine,
                                             std::vector<std::size_t>* counts = nullptr) {
  using Wire = detail::Wire<T>;
  std::vector<typename Wire::type> sent(mine.size());
  std::transform(mine.begin(), mine.end(), sent.begin(), Wire::to);
  const auto all = all_gather<typename Wire::type>(comm, std::span<const typename Wire::type>(sent), counts);
  std::vector<T> out(all.size());
  std::transform(all.begin(), all.end(), out.begin(), Wire::from);
  return out;
}

/// The first item of rank q's even share when n items are split over `ranks` ranks into equal
/// ascending ranges: rank q takes [n q / ranks, n (q + 1) / ranks).
[[nodiscard]] inline std::size_t even_share_start(std::size_t n, std::size_t q, std::size_t ranks) { return n * q / ranks; }

/// A list made item by item in ascending order — fill(first, last, out) appends the entries of
/// items [first, last) to out — each rank making that of its even share of the n items (cut into
/// chunks on `threads` threads), joined in chunk and rank order on every rank (one all-gather):
/// the list one process makes whole, the same bits. Without ranks (comm null or one rank) the
/// process makes it all. Collective on ranks.
template <class T, class Fill>
void make_over_ranks(const Communicator* comm, Index n, int threads, std::vector<T>& out, Fill&& fill) {
  auto make = [&](Index first, Index last, std::vector<T>& list) {
    const auto parts = map_chunks<std::vector<T>>(last - first, threads, [&](Index lo, Index hi) {
      std::vector<T> part;
      fill(first + lo, first + hi, part);
      return part;
    });
    for (const auto& part : parts) list.insert(list.end(), part.begin(), part.end());
  };
  out.clear();
  if (!comm || !comm->distributed()) return make(Index(0), n, out);
  const std::size_t ranks = std::size_t(comm->size()), me = std::size_t(comm->rank());
  std::vector<T> mine;
  make(Index(even_share_start(std::size_t(n), me, ranks)), Index(even_share_start(std::size_t(n), me + 1, ranks)), mine);
  out = all_gather_list(*comm, mine);
}

/// Runs f on every rank (collective) and, when it threw on any rank, throws on every rank: the
/// rank's own exception where it had one, elsewhere one of the same kind (InputError,
/// NumericalError, OutputError, Error: the exit status) that points to the rank that failed.
/// What only some ranks do — the first rank writing the outputs — would otherwise leave the
/// others waiting for it in the next collective.
template <class F>
void agree_on_failure(const Communicator& comm, F&& f) {
  if (!comm.distributed()) return f();
  long kind = 0;  // 1 input, 2 numerical, 3 output, 4 any other
  std::exception_ptr error;
  try {
    f();
  } catch (const InputError&) {
    kind = 1, error = std::current_exception();
  } catch (const NumericalError&) {
    kind = 2, error = std::current_exception();
  } catch (const OutputError&) {
    kind = 3, error = std::current_exception();
  } catch (...) {
    kind = 4, error = std::current_exception();
  }
  kind = comm.max(kind);
  if (error) std::rethrow_exception(error);
  const char* where = "MPI";
  const char* what = "another rank failed (the first rank's message says why)";
  if (kind == 1) throw InputError(where, what);
  if (kind == 2) throw NumericalError(where, what);
  if (kind == 3) throw OutputError(where, what);
  if (kind == 4) throw Error(where, what);
}

}  // namespace femdem::parallel
