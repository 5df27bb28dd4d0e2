#pragma once
/// \file dem/generators.hpp
/// Particle generators: a random non-overlapping packing in a box (random sequential addition).
#include "femdem/dem/particle_set.hpp"

#include <cstdint>
#include <random>

namespace femdem {

struct PackingSpec {
  Index count = 0;
  Real min_radius = 0, max_radius = 0;  ///< radii uniform in [min, max]
  Real density = 0;
  std::uint64_t seed = 1;
  int attempts_per_particle = 2000;  ///< tries before the box is declared full
};

/// count particles with uniform random radii, each placed at a uniform random position inside
/// [lo, hi] (the whole disk/sphere inside) not overlapping any placed before. The same seed gives
/// the same packing on every machine (the random numbers are formed by hand from mt19937_64).
/// Throws InputError when the box is too full to place them all.
template <int Dim>
ParticleSet<Dim> random_packing(const Vec<Dim>& lo, const Vec<Dim>& hi, const PackingSpec& spec, Real thickness = 1) {
  if (!(spec.min_radius > 0) || !(spec.max_radius >= spec.min_radius))
    throw InputError("random packing", fmt::format("the radius range [{}, {}] is empty or not positive", spec.min_radius,
                                                   spec.max_radius),
                     "give 0 < radius_min <= radius_max");
  if (!((hi - lo).array() > 2 * spec.max_radius).all())
    throw InputError("random packing", "the box is narrower than the largest particle", "enlarge the box or the radii");
  ParticleSet<Dim> set(thickness);
  std::mt19937_64 rng(spec.seed);
  auto uniform = [&](Real a, Real b) { return a + (b - a) * Real(rng() >> 11) * 0x1.0p-53; };
  // a grid of cells 2 r_max wide holding the placed particles, for the overlap test
  const Real cell = 2 * spec.max_radius;
  std::array<Index, Dim> n{};
  std::size_t total = 1;
  for (int k = 0; k < Dim; ++k) {
    n[std::size_t(k)] = std::max<Index>(1, Index((hi[k] - lo[k]) / cell) + 1);
    total *= std::size_t(n[std::size_t(k)]);
  }
  if (total > (std::size_t(1) << 26))
    throw InputError("random packing", "the box holds more than 2^26 cells of the largest particle",
                     "use a smaller box or larger particles");
  std::vector<std::vector<Index>> cells(total);
  auto coordinate = [&](const Vec<Dim>& x, int k) {
    return std::clamp<Index>(Index((x[k] - lo[k]) / cell), 0, n[std::size_t(k)] - 1);
  };
  auto cell_id = [&](const std::array<Index, Dim>& c) {
    std::size_t id = std::size_t(c[Dim - 1]);
    for (int k = Dim - 2; k >= 0; --k) id = id * std::size_t(n[std::size_t(k)]) + std::size_t(c[std::size_t(k)]);
    return id;
  };
  auto overlaps = [&](const Vec<Dim>& x, Real r) {
    std::array<Index, Dim> c, a, b;
    for (int k = 0; k < Dim; ++k) {
      c[std::size_t(k)] = coordinate(x, k);
      a[std::size_t(k)] = std::max<Index>(0, c[std::size_t(k)] - 1);
      b[std::size_t(k)] = std::min<Index>(n[std::size_t(k)] - 1, c[std::size_t(k)] + 1);
    }
    std::array<Index, Dim> q = a;
    while (true) {
      for (Index j : cells[cell_id(q)]) {
        const Real reach = r + set.radius()[std::size_t(j)];
        if ((set.position(ParticleId(j)) - x).squaredNorm() < reach * reach) return true;
      }
      int k = 0;
      for (; k < Dim; ++k) {
        if (++q[std::size_t(k)] <= b[std::size_t(k)]) break;
        q[std::size_t(k)] = a[std::size_t(k)];
      }
      if (k == Dim) return false;
    }
  };
  for (Index p = 0; p < spec.count; ++p) {
    const Real r = uniform(spec.min_radius, spec.max_radius);
    bool placed = false;
    for (int attempt = 0; attempt < spec.attempts_per_particle && !placed; ++attempt) {
      Vec<Dim> x;
      for (int k = 0; k < Dim; ++k) x[k] = uniform(lo[k] + r, hi[k] - r);
      if (overlaps(x, r)) continue;
      set.add(x, r, spec.density);
      std::array<Index, Dim> c;
      for (int k = 0; k < Dim; ++k) c[std::size_t(k)] = coordinate(x, k);
      cells[cell_id(c)].push_back(p);
      placed = true;
    }
    if (!placed) {
      Real volume = 1;
      for (int k = 0; k < Dim; ++k) volume *= hi[k] - lo[k];
      Real solid = 0;
      for (Real ri : set.radius()) solid += Dim == 2 ? std::numbers::pi * ri * ri : 4.0 / 3.0 * std::numbers::pi * ri * ri * ri;
      throw InputError("random packing",
                       fmt::format("placed only {} of {} particles: the box is too full (solid fraction {:.3f}; random "
                                   "sequential addition jams near {})",
                                   p, spec.count, solid / volume, Dim == 2 ? "0.55" : "0.38"),
                       "enlarge the box, lower the count, or narrow the radius range");
    }
  }
  return set;
}

}  // namespace femdem
