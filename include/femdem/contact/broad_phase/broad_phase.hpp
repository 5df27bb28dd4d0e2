#pragma once
/// \file contact/broad_phase/broad_phase.hpp
/// The BroadPhase concept: what ContactDetector<Dim, Law, Broad> needs of its candidate search.
/// A model owns its Verlet lists (particle pairs and particle–facet pairs) over a domain the
/// detector gives it, and produces the one list every broad phase produces
/// (candidate_pairs.hpp): the same pairs in the same (i, j) order, so that the forces are the
/// same bits whichever broad phase found them.
///
///     struct MyBroadPhase {
///       MyBroadPhase(const Vec<Dim>& lo, const Vec<Dim>& hi, Real cell_size, Real skin);
///       void build(std::span<const Real> x, std::span<const Real> r);              // pairs
///       void build_facets(std::span<const Real> x, std::span<const Real> r,
///                         std::span<const Real> box_lo, std::span<const Real> box_hi); // after build
///       const std::vector<CandidatePair>& pairs() const;
///       const std::vector<CandidatePair>& facet_pairs() const;
///       bool needs_rebuild(std::span<const Real> x) const;  // a particle moved skin/2
///       Index n_builds() const;
///       Real cell_size() const;   // the detector makes a new one when its particles outgrow it
///     };
///
/// Models: CellGrid (cell_grid.hpp, the default), BruteForcePairs (brute_force.hpp, the oracle).
/// A checkpointing program also needs `template <class Archive> void serialize(Archive&)`.
#include "femdem/contact/broad_phase/candidate_pairs.hpp"

#include <concepts>
#include <span>
#include <vector>

namespace femdem::contact {

template <class B, int Dim>
concept BroadPhase = std::constructible_from<B, const Vec<Dim>&, const Vec<Dim>&, Real, Real> &&
                     requires(B& b, const B& cb, std::span<const Real> x) {
                       b.build(x, x);
                       b.build_facets(x, x, x, x);
                       { cb.pairs() } -> std::same_as<const std::vector<CandidatePair>&>;
                       { cb.facet_pairs() } -> std::same_as<const std::vector<CandidatePair>&>;
                       { cb.needs_rebuild(x) } -> std::convertible_to<bool>;
                       { cb.n_builds() } -> std::convertible_to<Index>;
                       { cb.cell_size() } -> std::convertible_to<Real>;
                     };

/// Checks a detector's broad phase once, with a readable message.
template <class B, int Dim>
constexpr bool check_broad_phase() {
  static_assert(BroadPhase<B, Dim>,
                "femdem::contact::BroadPhase: the broad phase must model femdem::contact::BroadPhase<Dim>: a "
                "constructor (lo, hi, cell_size, skin), build(x, r), build_facets(x, r, box_lo, box_hi), "
                "pairs() and facet_pairs() returning const std::vector<CandidatePair>&, needs_rebuild(x), "
                "n_builds() and cell_size() (see contact/broad_phase/broad_phase.hpp)");
  return BroadPhase<B, Dim>;
}

}  // namespace femdem::contact
