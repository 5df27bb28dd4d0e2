#pragma once
/// \file contact/broad_phase/cell_grid.hpp
/// The seed's broad phase, done well: a static cell grid over a fixed domain, whose main loop runs
/// over the particles (not the cells): each particle looks into its own and the 3^Dim − 1
/// neighbouring cells. Cells are at least 2 r_max + skin wide, so that every candidate pair lies in
/// neighbouring cells; particles outside the domain are clamped into the edge cells (clamping is
/// monotone, so neighbours stay neighbours). With a skin the list is a Verlet list: it stays valid
/// until some particle has moved skin/2 since the build, and update() rebuilds only then.
#include "femdem/contact/broad_phase/candidate_pairs.hpp"
#include "femdem/core/communicator.hpp"
#include "femdem/core/error.hpp"
#include "femdem/core/parallel.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace femdem::contact {

template <int Dim>
class CellGrid {
  static_assert(Dim == 2 || Dim == 3, "femdem::contact::CellGrid<Dim>: Dim must be 2 or 3");

 public:
  /// The grid covers [lo, hi]; cell_size is grown at a build when 2 r_max + skin exceeds it.
  CellGrid(const Vec<Dim>& lo, const Vec<Dim>& hi, Real cell_size, Real skin) : lo_(lo), hi_(hi), skin_(skin) {
    if (!(skin >= 0) || !std::isfinite(skin))
      throw InputError("CellGrid", fmt::format("the skin must be non-negative (got {})", skin), "give it in m, e.g. 0.1 r_min");
    if (!((hi - lo).array() > 0).all())
      throw InputError("CellGrid", "the domain's upper corner must lie above its lower corner in every direction",
                       "give lo < hi");
    resize(cell_size);
  }

  /// A grid sized to the particles' bounding box (what a scene without a given domain uses).
  static CellGrid around(std::span<const Real> x, std::span<const Real> r, Real skin) {
    Vec<Dim> lo = Vec<Dim>::Constant(infinity), hi = Vec<Dim>::Constant(-infinity);
    Real r_max = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      for (int k = 0; k < Dim; ++k) {
        lo[k] = std::min(lo[k], x[i * Dim + k]);
        hi[k] = std::max(hi[k], x[i * Dim + k]);
      }
      r_max = std::max(r_max, r[i]);
    }
    if (r.empty()) lo.setZero(), hi.setOnes();
    const Real cell = std::max(2 * r_max + skin, Real(1e-12));
    return CellGrid(lo, (hi.array().max(lo.array() + cell)).matrix(), cell, skin);
  }

  /// Finds all candidate pairs from scratch.
  void build(std::span<const Real> x, std::span<const Real> r) {
    const Index n = Index(r.size());
    bin(x, r);
    // the main loop over particles: own and neighbouring cells, partners j > i, in ascending j;
    // chunks of particles in parallel (on ranks, each its share), their lists joined in order
    parallel::make_over_ranks(ranks_, n, threads_, pairs_, [&](Index lo, Index hi, std::vector<CandidatePair>& out) {
      std::vector<Index> found;
      for (Index i = lo; i < hi; ++i) {
        const auto c = cell_coordinates(x, i);
        found.clear();
        for_each_neighbour_cell(c, [&](std::int64_t cell) {
          for (std::int64_t s = cell_start_[std::size_t(cell)]; s < cell_start_[std::size_t(cell) + 1]; ++s) {
            const Index j = members_[std::size_t(s)];
            if (j > i && within_skin<Dim>(x, r, i, j, skin_)) found.push_back(j);
          }
        });
        std::sort(found.begin(), found.end());
        for (Index j : found) out.emplace_back(i, j);
      }
    });
    x_at_build_.assign(x.begin(), x.end());
    ++n_builds_;
  }

  /// Sorts the particles into their cells (stable: ascending ids within a cell), growing the
  /// cells when 2 r_max + skin exceeds them: what build() and build_facets() start from. Enough
  /// for build_facets() alone (points against facets, without their pairs among themselves).
  void bin(std::span<const Real> x, std::span<const Real> r) {
    const Index n = Index(r.size());
    Real r_max = 0;
    for (Real ri : r) r_max = std::max(r_max, ri);
    if (2 * r_max + skin_ > cell_size_) resize(2 * r_max + skin_);
    cell_of_.resize(std::size_t(n));
    parallel::for_chunks(n, threads_, [&](Index lo, Index hi) {
      for (Index i = lo; i < hi; ++i) cell_of_[std::size_t(i)] = linear(cell_coordinates(x, i));
    });
    std::fill(cell_start_.begin(), cell_start_.end(), 0);
    for (Index i = 0; i < n; ++i) ++cell_start_[std::size_t(cell_of_[std::size_t(i)]) + 1];
    for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
    members_.resize(std::size_t(n));
    fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (Index i = 0; i < n; ++i) members_[std::size_t(fill_[std::size_t(cell_of_[std::size_t(i)])]++)] = i;
  }

  /// Candidate (particle, facet) pairs from the facets' bounding boxes (n_facets × Dim corners):
  /// the pairs whose box lies closer than r + skin to the centre, in ascending (particle, facet)
  /// order. Each facet is registered in every cell its box, grown by r_max + skin, overlaps; a
  /// particle then looks into its own cell only. Call after build() or bin() (which size the cells).
  void build_facets(std::span<const Real> x, std::span<const Real> r, std::span<const Real> box_lo,
                    std::span<const Real> box_hi) {
    Real r_max = 0;
    for (Real ri : r) r_max = std::max(r_max, ri);
    const Real reach = r_max + skin_;
    const Index n_facets = Index(box_lo.size() / Dim);
    // each facet's block of cells (its box grown by the reach), then the registration over slabs
    // of cell planes (the last coordinate) in parallel: a slab's cells are a contiguous range of
    // linear ids, and each slab visits the facets in ascending order, so every cell's list is the
    // same whatever the slabs — their number follows the threads. On ranks each rank registers
    // and queries the cells of its share of the planes only (the others' lists stay empty here),
    // and the lists are joined particle by particle from the rank of each one's plane.
    facet_cells_.resize(std::size_t(n_facets) * 2 * Dim);
    parallel::for_chunks(n_facets, threads_, [&](Index lo, Index hi) {
      for (Index f = lo; f < hi; ++f)
        for (int k = 0; k < Dim; ++k) {
          facet_cells_[std::size_t(f) * 2 * Dim + std::size_t(k)] = clamp_cell(box_lo[std::size_t(f) * Dim + k] - reach, k);
          facet_cells_[std::size_t(f) * 2 * Dim + Dim + std::size_t(k)] = clamp_cell(box_hi[std::size_t(f) * Dim + k] + reach, k);
        }
    });
    const std::int64_t planes = n_cells_[Dim - 1], plane_cells = std::int64_t(cell_start_.size() - 1) / planes;
    const bool shared = ranks_ && ranks_->distributed();
    const std::size_t n_ranks = shared ? std::size_t(ranks_->size()) : 1, me = shared ? std::size_t(ranks_->rank()) : 0;
    const std::vector<std::int64_t> rank_first = shared ? plane_shares(n_facets, n_ranks) : std::vector<std::int64_t>{0, planes};
    const std::int64_t my_first = rank_first[me], my_planes = rank_first[me + 1] - my_first;
    const Index n_slabs = threads_ == 1 ? 1 : Index(std::clamp<std::int64_t>(my_planes, 1, 4 * threads_));
    auto first_plane = [&](Index slab) { return my_first + my_planes * slab / n_slabs; };
    auto for_registrations = [&](Index slab, auto&& g) {
      const std::int64_t p0 = first_plane(slab), p1 = first_plane(slab + 1) - 1;
      for (Index f = 0; f < n_facets; ++f) {
        std::array<std::int64_t, Dim> lo, hi;
        std::copy_n(facet_cells_.begin() + std::ptrdiff_t(f) * 2 * Dim, Dim, lo.begin());
        std::copy_n(facet_cells_.begin() + std::ptrdiff_t(f) * 2 * Dim + Dim, Dim, hi.begin());
        lo[Dim - 1] = std::max(lo[Dim - 1], p0);
        hi[Dim - 1] = std::min(hi[Dim - 1], p1);
        if (lo[Dim - 1] <= hi[Dim - 1]) for_each_cell(lo, hi, [&](std::int64_t c) { g(c, f); });
      }
    };
    facet_start_.assign(cell_start_.size(), 0);
    fill_.resize(cell_start_.size() - 1);
    std::vector<std::int64_t> slab_total(std::size_t(n_slabs) + 1, 0);
    auto count = [&](Index slab) {  // facet_start_[c + 1]: the facets of cells ≤ c within the slab
      for_registrations(slab, [&](std::int64_t c, Index) { ++facet_start_[std::size_t(c) + 1]; });
      const std::int64_t a = first_plane(slab) * plane_cells, b = first_plane(slab + 1) * plane_cells;
      for (std::int64_t c = a + 1; c < b; ++c) facet_start_[std::size_t(c) + 1] += facet_start_[std::size_t(c)];
      slab_total[std::size_t(slab) + 1] = facet_start_[std::size_t(b)];
    };
    parallel::ChunkPool::instance().run(n_slabs, threads_, count);
    for (std::size_t q = 1; q < slab_total.size(); ++q) slab_total[q] += slab_total[q - 1];
    auto enter = [&](Index slab) {  // (facet_start_[a], the previous slab's end, is its to write)
      const std::int64_t a = first_plane(slab) * plane_cells, b = first_plane(slab + 1) * plane_cells;
      if (a == b) return;  // (a rank's empty share, which may begin past the last cell)
      for (std::int64_t c = a; c < b; ++c) facet_start_[std::size_t(c) + 1] += slab_total[std::size_t(slab)];
      fill_[std::size_t(a)] = slab_total[std::size_t(slab)];
      for (std::int64_t c = a + 1; c < b; ++c) fill_[std::size_t(c)] = facet_start_[std::size_t(c)];
      for_registrations(slab, [&](std::int64_t c, Index f) { facet_members_[std::size_t(fill_[std::size_t(c)]++)] = f; });
    };
    facet_members_.resize(std::size_t(slab_total.back()));
    parallel::ChunkPool::instance().run(n_slabs, threads_, enter);
    const Index n = Index(r.size());
    // each particle's cell plane, which tells the ranks' join whose list holds it (one process: none)
    std::vector<std::int64_t> plane_of(shared ? static_cast<std::size_t>(n) : 0);
    const auto found = parallel::map_chunks<std::vector<CandidatePair>>(n, threads_, [&](Index lo, Index hi) {
      std::vector<CandidatePair> out;
      for (Index i = lo; i < hi; ++i) {
        const std::int64_t c = linear(cell_coordinates(x, i));
        const std::int64_t plane = c / plane_cells;
        if (shared) plane_of[std::size_t(i)] = plane;
        if (plane < my_first || plane >= my_first + my_planes) continue;  // another rank's
        // facets are registered in ascending order, so each cell's list is sorted already
        for (std::int64_t s = facet_start_[std::size_t(c)]; s < facet_start_[std::size_t(c) + 1]; ++s) {
          const Index f = facet_members_[std::size_t(s)];
          if (box_within_skin<Dim>(x, r, i, box_lo, box_hi, f, skin_)) out.emplace_back(i, f);
        }
      }
      return out;
    });
    facet_pairs_.clear();
    for (const auto& part : found) facet_pairs_.insert(facet_pairs_.end(), part.begin(), part.end());
    if (!shared) return;
    // every rank's list (ascending particle), then particle by particle from its plane's rank
    std::vector<std::size_t> counts;
    const auto all = parallel::all_gather_list(*ranks_, facet_pairs_, &counts);
    std::vector<std::size_t> at(n_ranks, 0), end(n_ranks, 0);
    for (std::size_t q = 0; q < n_ranks; ++q) end[q] = (q > 0 ? end[q - 1] : 0) + counts[q], at[q] = end[q] - counts[q];
    facet_pairs_.clear();
    facet_pairs_.reserve(all.size());
    for (Index i = 0; i < n; ++i) {
      // the rank whose planes hold i's: the last one starting at or below its plane
      const std::size_t q = std::size_t(std::upper_bound(rank_first.begin() + 1, rank_first.end() - 1, plane_of[std::size_t(i)]) -
                                        (rank_first.begin() + 1));
      for (; at[q] < end[q] && all[at[q]].first == i; ++at[q]) facet_pairs_.push_back(all[at[q]]);
    }
  }

  /// The (particle, facet) candidates of the last build_facets().
  [[nodiscard]] const std::vector<CandidatePair>& facet_pairs() const { return facet_pairs_; }

  /// Whether some particle moved more than skin/2 since the last build (or the count changed).
  [[nodiscard]] bool needs_rebuild(std::span<const Real> x) const { return moved_half_skin<Dim>(x, x_at_build_, skin_, threads_); }

  /// Rebuilds when needed; returns whether it did.
  bool update(std::span<const Real> x, std::span<const Real> r) {
    if (!needs_rebuild(x)) return false;
    build(x, r);
    return true;
  }

  [[nodiscard]] const std::vector<CandidatePair>& pairs() const { return pairs_; }
  [[nodiscard]] Index n_builds() const { return n_builds_; }
  [[nodiscard]] Real cell_size() const { return cell_size_; }
  [[nodiscard]] Real skin() const { return skin_; }
  [[nodiscard]] std::array<std::int64_t, Dim> cells() const { return n_cells_; }
  /// Threads of the builds (the lists are the same for any number).
  void set_threads(int threads) { threads_ = std::max(1, threads); }
  /// The ranks that share the builds (the same lists on every rank): build()'s queries by even
  /// shares of the particles, build_facets()' registration and queries by shares of the cell
  /// planes of equal weight (plane_shares()); null, one process. Every rank then builds
  /// together (collective).
  void set_ranks(const parallel::Communicator* ranks) { ranks_ = ranks; }

 private:
  /// The first cell plane of each rank's share (n_ranks + 1 entries, the last = the planes):
  /// cuts at equal cumulative weight, a plane weighing its facet registrations (each facet's
  /// block of cells in it) and its particles' expected candidates (its particles × the
  /// registrations per cell there) — the two loops the shares split. From the facets' blocks
  /// and the binned particles, which every rank holds whole: the same cuts on every rank.
  [[nodiscard]] std::vector<std::int64_t> plane_shares(Index n_facets, std::size_t n_ranks) const {
    const std::int64_t planes = n_cells_[Dim - 1], plane_cells = std::int64_t(cell_start_.size() - 1) / planes;
    std::vector<std::int64_t> registrations(std::size_t(planes) + 1, 0);  // (a difference array, then the counts)
    for (Index f = 0; f < n_facets; ++f) {
      const std::int64_t* block = facet_cells_.data() + std::ptrdiff_t(f) * 2 * Dim;
      std::int64_t area = 1;
      for (int k = 0; k < Dim - 1; ++k) area *= block[Dim + k] - block[k] + 1;
      registrations[std::size_t(block[Dim - 1])] += area;
      registrations[std::size_t(block[2 * Dim - 1]) + 1] -= area;
    }
    std::vector<std::int64_t> cumulative(std::size_t(planes) + 1, 0);
    std::int64_t in_plane = 0;
    for (std::int64_t p = 0; p < planes; ++p) {
      in_plane += registrations[std::size_t(p)];
      const std::int64_t particles = cell_start_[std::size_t((p + 1) * plane_cells)] - cell_start_[std::size_t(p * plane_cells)];
      cumulative[std::size_t(p) + 1] = cumulative[std::size_t(p)] + in_plane + particles * in_plane / plane_cells;
    }
    // rank q starts at the first plane whose cumulative weight reaches q / n_ranks of the total
    const std::int64_t total = cumulative.back();
    std::vector<std::int64_t> first(n_ranks + 1, planes);
    for (std::size_t q = 0; q < n_ranks; ++q) {
      const auto target = std::int64_t(parallel::even_share_start(std::size_t(total), q, n_ranks));
      first[q] = std::int64_t(std::lower_bound(cumulative.begin(), cumulative.end() - 1, target) - cumulative.begin());
    }
    return first;
  }

  void resize(Real cell_size) {
    if (!(cell_size > 0) || !std::isfinite(cell_size))
      throw InputError("CellGrid", fmt::format("the cell size must be positive (got {})", cell_size),
                       "use at least 2 r_max + skin");
    cell_size_ = cell_size;
    std::int64_t total = 1;
    for (int k = 0; k < Dim; ++k) {
      n_cells_[std::size_t(k)] = std::max<std::int64_t>(1, std::int64_t(std::floor((hi_[k] - lo_[k]) / cell_size)) + 1);
      total *= n_cells_[std::size_t(k)];
      if (total > (std::int64_t(1) << 28))
        throw InputError("CellGrid",
                         fmt::format("the domain holds more than 2^28 cells of size {:.4g} m", cell_size),
                         "shrink the domain to where the particles can go, or use larger cells");
    }
    cell_start_.assign(std::size_t(total) + 1, 0);
  }

  std::int64_t clamp_cell(Real coordinate, int k) const {
    const Real t = std::floor((coordinate - lo_[k]) / cell_size_);
    return std::int64_t(std::clamp<Real>(t, 0, Real(n_cells_[std::size_t(k)] - 1)));
  }

  std::array<std::int64_t, Dim> cell_coordinates(std::span<const Real> x, Index i) const {
    std::array<std::int64_t, Dim> c;
    for (int k = 0; k < Dim; ++k) {
      const Real t = std::floor((x[std::size_t(i) * Dim + k] - lo_[k]) / cell_size_);
      c[std::size_t(k)] = std::int64_t(std::clamp<Real>(t, 0, Real(n_cells_[std::size_t(k)] - 1)));
    }
    return c;
  }

  std::int64_t linear(const std::array<std::int64_t, Dim>& c) const {
    std::int64_t id = c[Dim - 1];
    for (int k = Dim - 2; k >= 0; --k) id = id * n_cells_[std::size_t(k)] + c[std::size_t(k)];
    return id;
  }

  template <class F>
  void for_each_neighbour_cell(const std::array<std::int64_t, Dim>& c, F&& f) const {
    std::array<std::int64_t, Dim> lo, hi;
    for (int k = 0; k < Dim; ++k) {
      lo[std::size_t(k)] = std::max<std::int64_t>(0, c[std::size_t(k)] - 1);
      hi[std::size_t(k)] = std::min<std::int64_t>(n_cells_[std::size_t(k)] - 1, c[std::size_t(k)] + 1);
    }
    for_each_cell(lo, hi, f);
  }

  /// The cells of the block [lo, hi] (cell coordinates, inclusive), in ascending linear order.
  template <class F>
  void for_each_cell(const std::array<std::int64_t, Dim>& lo, const std::array<std::int64_t, Dim>& hi, F&& f) const {
    if constexpr (Dim == 2) {
      for (std::int64_t b = lo[1]; b <= hi[1]; ++b)
        for (std::int64_t a = lo[0]; a <= hi[0]; ++a) f(b * n_cells_[0] + a);
    } else {
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
        for (std::int64_t b = lo[1]; b <= hi[1]; ++b)
          for (std::int64_t a = lo[0]; a <= hi[0]; ++a) f((z * n_cells_[1] + b) * n_cells_[0] + a);
    }
  }


 public:
  /// The grid and its lists, for checkpoints (core/checkpoint.hpp): a restored grid decides its
  /// next rebuild as the saved one would have.
  template <class Archive>
  void serialize(Archive& ar) {
    ar(lo_, hi_, skin_, cell_size_, n_cells_, cell_start_, fill_, cell_of_, members_, pairs_, facet_start_,
       facet_members_, facet_pairs_, x_at_build_, n_builds_);
  }

 private:
  Vec<Dim> lo_, hi_;
  Real skin_ = 0, cell_size_ = 0;
  std::array<std::int64_t, Dim> n_cells_{};
  std::vector<std::int64_t> cell_start_, fill_, cell_of_;
  std::vector<Index> members_;
  std::vector<CandidatePair> pairs_;
  std::vector<std::int64_t> facet_start_;
  std::vector<Index> facet_members_;
  std::vector<std::int64_t> facet_cells_;  ///< scratch of build_facets(): each facet's cell block
  std::vector<CandidatePair> facet_pairs_;
  int threads_ = 1;
  const parallel::Communicator* ranks_ = nullptr;
  std::vector<Real> x_at_build_;
  Index n_builds_ = 0;
};

}  // namespace femdem::contact
