/// \file core/communicator.cpp
/// The communicators of core/communicator.hpp: one process always; MPI_COMM_WORLD when femdem
/// is built with MPI (FEMDEM_WITH_MPI) and the process was launched by an MPI launcher.
#include "femdem/core/communicator.hpp"

#include "femdem/core/error.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <string>

#ifdef FEMDEM_WITH_MPI
#include <mpi.h>
#endif

namespace femdem::parallel {

int launched_ranks() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* n = std::getenv(v)) return std::max(1, std::atoi(n));
  return 1;
}

int launched_ranks_on_this_machine() {
  const char* local = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
  return local ? std::max(1, std::atoi(local)) : 1;
}

const Communicator& single_rank() {
  static const SingleRank one;
  return one;
}

bool built_with_mpi() {
#ifdef FEMDEM_WITH_MPI
  return true;
#else
  return false;
#endif
}

#ifdef FEMDEM_WITH_MPI
namespace {

/// MPI counts are ints: a message beyond 2 GiB is refused with a message, not truncated.
int checked_count(std::size_t n) {
  if (n > std::size_t(std::numeric_limits<int>::max()))
    throw Error("MPI", "a rank's message exceeds 2 GiB", "use more ranks, so that each holds less");
  return int(n);
}

class MpiWorld final : public Communicator {
 public:
  MpiWorld() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  [[nodiscard]] int rank() const override { return rank_; }
  [[nodiscard]] int size() const override { return size_; }
  void all_gather(std::span<const std::byte> mine, std::vector<std::byte>& all, std::vector<std::size_t>& counts) const override {
    int n = checked_count(mine.size());
    const auto ranks = static_cast<std::size_t>(size_);
    std::vector<int> sizes(ranks, 0), offsets(ranks, 0);
    MPI_Allgather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, MPI_COMM_WORLD);
    std::size_t total = 0;
    counts.resize(std::size_t(size_));
    for (int q = 0; q < size_; ++q) {
      offsets[std::size_t(q)] = checked_count(total);
      counts[std::size_t(q)] = std::size_t(sizes[std::size_t(q)]);
      total += counts[std::size_t(q)];
    }
    (void)checked_count(total);
    all.resize(total);
    MPI_Allgatherv(mine.data(), n, MPI_BYTE, all.data(), sizes.data(), offsets.data(), MPI_BYTE, MPI_COMM_WORLD);
  }
  void all_gather_known(std::span<const std::byte> mine, std::span<std::byte> all, std::span<const std::size_t> counts) const override {
    const auto ranks = static_cast<std::size_t>(size_);
    std::vector<int> sizes(ranks, 0), offsets(ranks, 0);
    std::size_t total = 0;
    for (std::size_t q = 0; q < ranks; ++q) {
      offsets[q] = checked_count(total);
      sizes[q] = checked_count(counts[q]);
      total += counts[q];
    }
    if (total != all.size() || counts[std::size_t(rank_)] != mine.size())
      throw Error("MPI all-gather", "the sizes the ranks agreed on differ from the buffers", "report this as a bug");
    MPI_Allgatherv(mine.data(), sizes[std::size_t(rank_)], MPI_BYTE, all.data(), sizes.data(), offsets.data(), MPI_BYTE,
                   MPI_COMM_WORLD);
  }
  [[nodiscard]] long max(long mine) const override {
    long out = 0;
    MPI_Allreduce(&mine, &out, 1, MPI_LONG, MPI_MAX, MPI_COMM_WORLD);
    return out;
  }
  void exchange(std::span<const Outgoing> sends, std::span<const Incoming> receives) const override {
    // the receives first (no message waits for a buffer); one tag: MPI keeps each pair's order
    constexpr int tag = 19;
    std::vector<MPI_Request> requests(receives.size() + sends.size());
    std::size_t r = 0;
    for (const Incoming& in : receives)
      MPI_Irecv(in.bytes.data(), checked_count(in.bytes.size()), MPI_BYTE, in.rank, tag, MPI_COMM_WORLD, &requests[r++]);
    for (const Outgoing& out : sends)
      MPI_Isend(out.bytes.data(), checked_count(out.bytes.size()), MPI_BYTE, out.rank, tag, MPI_COMM_WORLD, &requests[r++]);
    std::vector<MPI_Status> statuses(requests.size());
    MPI_Waitall(int(requests.size()), requests.data(), statuses.data());
    for (std::size_t q = 0; q < receives.size(); ++q) {
      int got = 0;
      MPI_Get_count(&statuses[q], MPI_BYTE, &got);
      if (std::size_t(got) != receives[q].bytes.size())
        throw Error("MPI exchange", "a rank sent another size than this rank planned for", "report this as a bug");
    }
  }

 private:
  int rank_ = 0, size_ = 1;
};

bool launched_by_mpi() { return launched_ranks() > 1 || std::getenv("PMIX_RANK") || std::getenv("PMI_RANK"); }

const MpiWorld* mpi_world = nullptr;

}  // namespace

void start_ranks(int& argc, char**& argv) {
  if (mpi_world || !launched_by_mpi()) return;
  // funneled: the ranks' own threads (ChunkPool) never call MPI
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  static const MpiWorld world_instance;
  mpi_world = &world_instance;
}

void stop_ranks() {
  int started = 0, finished = 0;
  MPI_Initialized(&started);
  MPI_Finalized(&finished);
  if (started && !finished) MPI_Finalize();
}

const Communicator& world() { return mpi_world ? static_cast<const Communicator&>(*mpi_world) : single_rank(); }

#else

void start_ranks(int&, char**&) {}
void stop_ranks() {}
const Communicator& world() { return single_rank(); }

#endif

}  // namespace femdem::parallel
