// The cell grid finds exactly the pairs brute force finds, on random scenes in 2D and 3D, with
// particles on cell boundaries and outside the domain; the Verlet skin keeps the list valid until
// a particle has moved skin/2. The packing generator places particles without overlap. A detector
// on either model of BroadPhase gives the same lists and the same force bits.
#include "femdem/contact/broad_phase/brute_force.hpp"
#include "femdem/contact/broad_phase/cell_grid.hpp"
#include "femdem/contact/contact_detector.hpp"
#include "femdem/contact/laws/linear_spring_mohr_coulomb.hpp"
#include "femdem/dem/generators.hpp"
#include "support_ranks.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace femdem;
using namespace femdem::contact;
using Catch::Matchers::Contains;

namespace {
/// n particles, radii in [0.5, 1.5] r, centres uniform in a box holding a solid fraction of about
/// `fill` (overlaps allowed: the broad phase does not care).
template <int Dim>
std::pair<std::vector<Real>, std::vector<Real>> random_scene(Index n, unsigned seed, Real fill = 0.4, Real r = 0.01) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<Real> u(0, 1);
  const Real volume = Real(n) * (Dim == 2 ? 3.1416 * r * r : 4.19 * r * r * r) / fill;
  const Real side = std::pow(volume, 1.0 / Dim);
  std::vector<Real> x(static_cast<std::size_t>(n) * Dim), radius(static_cast<std::size_t>(n));
  for (auto& v : x) v = side * u(rng);
  for (auto& v : radius) v = r * (0.5 + u(rng));
  return {x, radius};
}

template <int Dim>
void check_against_brute_force(const std::vector<Real>& x, const std::vector<Real>& r, Real skin, int threads = 1) {
  auto grid = CellGrid<Dim>::around(x, r, skin);
  grid.set_threads(threads);
  grid.build(x, r);
  const auto expected = brute_force_pairs<Dim>(x, r, skin);
  CHECK(grid.pairs().size() == expected.size());
  CHECK(grid.pairs() == expected);
  CHECK(expected.size() > r.size() / 2);  // a scene with contacts to find
}
}  // namespace

TEMPLATE_TEST_CASE_SIG("cell grid equals brute force on random scenes", "[unit][broad_phase]", ((int Dim), Dim), 2, 3) {
  for (Index n : {1000, 10000}) {
    const auto [x, r] = random_scene<Dim>(n, unsigned(n + Dim));
    check_against_brute_force<Dim>(x, r, 0.001);
    check_against_brute_force<Dim>(x, r, 0.0);
    check_against_brute_force<Dim>(x, r, 0.001, 3);  // chunks of particles on three threads: the same list
  }
}

TEMPLATE_TEST_CASE_SIG("cell grid equals brute force at 1e5 particles", "[validation][broad_phase][slow]", ((int Dim), Dim), 2, 3) {
  const auto [x, r] = random_scene<Dim>(100000, 7);
  check_against_brute_force<Dim>(x, r, 0.001);
}

TEMPLATE_TEST_CASE_SIG("particles on cell boundaries and outside the domain are not lost", "[unit][broad_phase]", ((int Dim), Dim),
                       2, 3) {
  auto [x, r] = random_scene<Dim>(3000, 17);
  const Real skin = 0.001, r_max = *std::max_element(r.begin(), r.end()), cell = 2 * r_max + skin;
  // a third of the coordinates snapped exactly onto cell faces (the particle straddles two cells)
  for (std::size_t i = 0; i < x.size(); i += 3) x[i] = cell * std::round(x[i] / cell);
  // and a few particles far outside the domain (clamped into the edge cells), two in contact
  Vec<Dim> hi = Vec<Dim>::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) hi[int(i % Dim)] = std::max(hi[int(i % Dim)], x[i]);
  for (Real offset : {-5.0, -5.0 + 1.5 * r_max, 7.0}) {
    for (int k = 0; k < Dim; ++k) x.push_back(k == 0 ? offset : 0.5 * hi[k]);
    r.push_back(r_max);
  }
  CellGrid<Dim> grid(Vec<Dim>::Zero(), hi, cell, skin);
  grid.build(x, r);
  REQUIRE(grid.cell_size() == cell);
  const auto expected = brute_force_pairs<Dim>(x, r, skin);
  CHECK(grid.pairs() == expected);
  CHECK(std::find(expected.begin(), expected.end(), CandidatePair(Index(r.size()) - 3, Index(r.size()) - 2)) != expected.end());
}

TEST_CASE("the Verlet skin: no rebuild while every particle moved less than skin/2, and the list holds", "[unit][broad_phase]") {
  auto [x, r] = random_scene<2>(5000, 11);
  const Real skin = 0.002;
  auto grid = CellGrid<2>::around(x, r, skin);
  grid.build(x, r);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<Real> angle(0, 6.283185307179586);
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Real a = angle(rng);
    x[2 * i] += 0.499 * skin * std::cos(a);
    x[2 * i + 1] += 0.499 * skin * std::sin(a);
  }
  CHECK_FALSE(grid.update(x, r));
  CHECK(grid.n_builds() == 1);
  // every pair in contact now was in the list built before the motion
  const auto touching = brute_force_pairs<2>(x, r, 0.0);
  REQUIRE(touching.size() > 1000);
  for (const auto& p : touching) CHECK(std::binary_search(grid.pairs().begin(), grid.pairs().end(), p));
  x[0] += 1.2 * skin;  // now at least 0.7 skin from where it was built
  CHECK(grid.update(x, r));
  CHECK(grid.n_builds() == 2);
  CHECK(grid.pairs() == brute_force_pairs<2>(x, r, skin));
}

TEST_CASE("the cell grid grows its cells when a larger particle appears", "[unit][broad_phase]") {
  auto [x, r] = random_scene<3>(2000, 5);
  CellGrid<3> grid(Vec<3>::Zero(), Vec<3>::Constant(0.2), 0.005, 0.0);  // cells too small for r_max
  grid.build(x, r);
  CHECK(grid.cell_size() >= 2 * *std::max_element(r.begin(), r.end()));
  CHECK(grid.pairs() == brute_force_pairs<3>(x, r, 0.0));
}

TEMPLATE_TEST_CASE_SIG("random packing: no overlaps, radii in range, inside the box, the same for the same seed",
                       "[unit][packing]", ((int Dim), Dim), 2, 3) {
  const Vec<Dim> lo = Vec<Dim>::Zero(), hi = Vec<Dim>::Constant(Dim == 2 ? 0.6 : 0.3);  // solid fraction 0.25 / 0.12
  const PackingSpec spec{.count = Dim == 2 ? 181 : 400, .min_radius = 0.01, .max_radius = 0.015, .density = 2000, .seed = 42};
  const auto a = random_packing<Dim>(lo, hi, spec), b = random_packing<Dim>(lo, hi, spec);
  REQUIRE(a.size() == spec.count);
  CHECK(brute_force_pairs<Dim>(a.positions(), a.radius(), 0.0).empty());
  for (Index i = 0; i < a.size(); ++i) {
    const Real ri = a.radius()[std::size_t(i)];
    CHECK(ri >= spec.min_radius);
    CHECK(ri <= spec.max_radius);
    for (int k = 0; k < Dim; ++k) {
      CHECK(a.position(ParticleId(i))[k] - ri >= lo[k]);
      CHECK(a.position(ParticleId(i))[k] + ri <= hi[k]);
    }
    const Real expected_mass = Dim == 2 ? 2000 * std::numbers::pi * ri * ri : 2000 * 4.0 / 3.0 * std::numbers::pi * ri * ri * ri;
    CHECK(a.mass()[std::size_t(i)] == Approx(expected_mass).epsilon(1e-14));
    CHECK(a.inertia()[std::size_t(i)] == Approx((Dim == 2 ? 0.5 : 0.4) * expected_mass * ri * ri).epsilon(1e-14));
  }
  CHECK(std::equal(a.positions().begin(), a.positions().end(), b.positions().begin()));
  // a box too full to hold the count is refused with the reason and the cure
  PackingSpec full = spec;
  full.count = 100000;
  full.attempts_per_particle = 200;
  CHECK_THROWS_WITH(random_packing<Dim>(lo, hi, full), Contains("the box is too full") && Contains("enlarge the box"));
}

namespace {
/// Random boundary segments (2D) or triangles (3D) of size about `h` scattered over the scene.
template <int Dim>
std::pair<std::vector<Real>, std::vector<Real>> random_facet_boxes(Index n, unsigned seed, Real side, Real h) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<Real> u(0, 1);
  std::vector<Real> lo(std::size_t(n) * Dim), hi(std::size_t(n) * Dim);
  for (Index f = 0; f < n; ++f)
    for (int k = 0; k < Dim; ++k) {
      const Real a = side * u(rng), b = a + h * (u(rng) - 0.5) * 2;
      lo[std::size_t(f) * Dim + k] = std::min(a, b);
      hi[std::size_t(f) * Dim + k] = std::max(a, b);
    }
  return {lo, hi};
}

template <int Dim>
void check_facets_against_brute_force(Index n, Index n_facets, unsigned seed, int threads = 1) {
  auto [x, r] = random_scene<Dim>(n, seed);
  Real side = 0;
  for (Real v : x) side = std::max(side, v);
  // facets from a tenth of a radius to ten cells long, some outside the particles' box
  auto [lo, hi] = random_facet_boxes<Dim>(n_facets, seed + 1, 1.2 * side, 0.2);
  const Real skin = 0.002;
  auto grid = CellGrid<Dim>::around(x, r, skin);
  grid.set_threads(threads);
  grid.build(x, r);
  grid.build_facets(x, r, lo, hi);
  const auto expected = brute_force_facet_pairs<Dim>(x, r, lo, hi, skin);
  CHECK(grid.facet_pairs().size() == expected.size());
  CHECK(grid.facet_pairs() == expected);
  CHECK(expected.size() > std::size_t(n_facets));
}
/// The lists of a grid from make_grid() when each of n_ranks ranks builds its share of them
/// (joined in rank order): brute force's on every rank.
template <int Dim, class MakeGrid>
void check_shared_lists(const std::vector<Real>& x, const std::vector<Real>& r, const std::vector<Real>& lo,
                        const std::vector<Real>& hi, Real skin, int n_ranks, MakeGrid&& make_grid) {
  const auto pairs = brute_force_pairs<Dim>(x, r, skin);
  const auto facet_pairs = brute_force_facet_pairs<Dim>(x, r, lo, hi, skin);
  REQUIRE((pairs.size() > r.size() / 2 && facet_pairs.size() > lo.size() / Dim));
  testing::InProcessRanks ranks(n_ranks);
  std::vector<std::vector<CandidatePair>> got_pairs(static_cast<std::size_t>(n_ranks)), got_facets(static_cast<std::size_t>(n_ranks));
  ranks.run([&](const parallel::Communicator& comm, int q) {
    CellGrid<Dim> grid = make_grid();
    grid.set_ranks(&comm);
    grid.build(x, r);
    grid.build_facets(x, r, lo, hi);
    got_pairs[std::size_t(q)] = grid.pairs();
    got_facets[std::size_t(q)] = grid.facet_pairs();
  });
  for (int q = 0; q < n_ranks; ++q) {
    INFO(n_ranks << " ranks, rank " << q);
    CHECK(got_pairs[std::size_t(q)] == pairs);
    CHECK(got_facets[std::size_t(q)] == facet_pairs);
  }
}

/// check_shared_lists on a random scene, in a grid around the particles.
template <int Dim>
void check_shared_builds(Index n, Index n_facets, unsigned seed, int n_ranks, bool flat = false) {
  auto [x, r] = random_scene<Dim>(n, seed);
  // flat: the particles in a layer thinner than a cell, so fewer planes of cells than ranks
  // (some ranks' shares of the planes are empty)
  if (flat)
    for (std::size_t i = 0; i < r.size(); ++i) x[i * Dim + Dim - 1] *= 1e-3;
  Real side = 0;
  for (Real v : x) side = std::max(side, v);
  auto [lo, hi] = random_facet_boxes<Dim>(n_facets, seed + 1, 1.2 * side, 0.2);
  const Real skin = 0.002;
  if (flat) REQUIRE(CellGrid<Dim>::around(x, r, skin).cells()[Dim - 1] < n_ranks);
  check_shared_lists<Dim>(x, r, lo, hi, skin, n_ranks, [&] { return CellGrid<Dim>::around(x, r, skin); });
}

/// Every particle and facet in the last of eleven planes of cells: the weight of the planes
/// lies in one, which the first rank takes; the later ranks' shares are empty, at the end.
template <int Dim>
void check_all_in_last_plane(int n_ranks) {
  std::mt19937_64 rng(41 + Dim);
  std::uniform_real_distribution<Real> u(0, 1);
  std::vector<Real> x, r, lo, hi;
  for (int i = 0; i < 300; ++i) {
    for (int k = 0; k < Dim - 1; ++k) x.push_back(u(rng));
    x.push_back(1.04 + 0.02 * u(rng));  // (beyond the grid's top, in its last plane)
    r.push_back(0.02 + 0.01 * u(rng));
  }
  for (int f = 0; f < 60; ++f) {
    for (int k = 0; k < Dim - 1; ++k) {
      const Real a = u(rng), b = a + 0.1 * u(rng);
      lo.push_back(a), hi.push_back(b);
    }
    lo.push_back(1.02), hi.push_back(1.08);
  }
  check_shared_lists<Dim>(x, r, lo, hi, 0.002, n_ranks, [] { return CellGrid<Dim>(Vec<Dim>::Zero(), Vec<Dim>::Ones(), 0.1, 0.002); });
}
}  // namespace

TEST_CASE("the cell grid's lists with each rank querying its share of the particles equal brute force on every rank",
          "[unit][broad_phase][ranks]") {
  for (const int n_ranks : {2, 3, 4}) {
    check_shared_builds<2>(3000, 1000, 31, n_ranks);
    check_shared_builds<3>(3000, 1000, 32, n_ranks);
  }
  check_shared_builds<2>(1000, 300, 33, 3, true);
  check_shared_builds<3>(1000, 300, 34, 3, true);
  check_all_in_last_plane<2>(3);
  check_all_in_last_plane<3>(3);
}

TEST_CASE("particle-facet candidates of the cell grid equal brute force", "[unit][broad_phase]") {
  check_facets_against_brute_force<2>(1000, 300, 11);
  check_facets_against_brute_force<3>(1000, 300, 12);
  check_facets_against_brute_force<2>(5000, 2000, 13);
  check_facets_against_brute_force<3>(5000, 2000, 14);
  check_facets_against_brute_force<3>(5000, 2000, 14, 3);
  // the facets are registered in slabs of cell planes, their number set by the threads
  check_facets_against_brute_force<2>(5000, 2000, 13, 2);
  check_facets_against_brute_force<2>(5000, 2000, 13, 7);
  check_facets_against_brute_force<3>(5000, 2000, 14, 2);
  check_facets_against_brute_force<3>(5000, 2000, 14, 7);
}

namespace {
/// A detector's forces after `passes` steps of a loose random packing falling onto a floor edge
/// or face (simple explicit updates), and its candidate lists: the same bits for any broad phase.
template <int Dim, class Broad>
std::pair<std::vector<Real>, std::vector<CandidatePair>> packing_forces(int passes, const parallel::Communicator* ranks = nullptr) {
  auto [x, r] = random_scene<Dim>(300, 7, 0.5);
  ParticleSet<Dim> p(0.05);
  for (std::size_t i = 0; i < r.size(); ++i) {
    Vec<Dim> xi, vi = Vec<Dim>::Zero();
    for (int k = 0; k < Dim; ++k) xi[k] = x[i * Dim + std::size_t(k)];
    vi[Dim - 1] = -0.5;
    p.add(xi, r[i], 2500, vi);
  }
  typename LinearSpringMohrCoulomb<Dim>::Parameters prm;
  prm.normal_stiffness = 1e9;
  prm.shear_stiffness = 4e8;
  prm.friction_angle = 25;
  prm.damping_ratio = 0.1;
  ContactDetector<Dim, LinearSpringMohrCoulomb<Dim>, Broad> det(LinearSpringMohrCoulomb<Dim>(prm), 0.05, 0.002);
  det.set_ranks(ranks);  // (on ranks: a thread each here, and Catch's checks are the caller's)
  // a floor facet under the packing (its nodes held), a plane wall on one side
  BlockBoundary<Dim> boundary;
  Facet floor;
  std::vector<Real> X;
  if constexpr (Dim == 2) {
    floor.nodes = {0, 1, -1, -1};
    floor.size = 2;
    X = {1, 0, -1, 0};
  } else {
    floor.nodes = {0, 1, 2, -1};
    floor.size = 3;
    X = {-1, -1, 0, 3, -1, 0, -1, 3, 0};
  }
  boundary.set({floor});
  Vec<Dim> normal = Vec<Dim>::Zero();
  normal[0] = 1;
  det.add_wall(PlaneWall<Dim>(Vec<Dim>::Zero(), normal));
  std::vector<Real> V(X.size(), 0), inv(X.size(), 0), F(X.size(), 0);
  const Real dt = 2e-6;
  for (int s = 0; s < passes; ++s) {
    auto f = p.forces();
    std::fill(f.begin(), f.end(), 0);
    std::fill(p.moments().begin(), p.moments().end(), 0);
    det.compute(p, boundary, NodeView::for_contact(X, V, inv, F), dt);
    auto xs = p.positions();
    auto vs = p.velocities();
    for (std::size_t i = 0; i < p.radius().size(); ++i)
      for (int k = 0; k < Dim; ++k) {
        vs[i * Dim + std::size_t(k)] += dt * f[i * Dim + std::size_t(k)] / p.mass()[i];
        xs[i * Dim + std::size_t(k)] += dt * vs[i * Dim + std::size_t(k)];
      }
  }
  if (!ranks) REQUIRE(det.size() > Index(r.size() / 4));  // a packing with contacts of every kind
  std::vector<Real> out(p.forces().begin(), p.forces().end());
  out.insert(out.end(), p.moments().begin(), p.moments().end());
  out.insert(out.end(), F.begin(), F.end());
  std::vector<CandidatePair> lists = det.candidate_pairs();
  lists.insert(lists.end(), det.candidate_facets().begin(), det.candidate_facets().end());
  return {out, lists};
}
}  // namespace

TEMPLATE_TEST_CASE_SIG("a detector on BruteForcePairs gives the same lists and the same force bits as on the cell grid",
                       "[unit][broad_phase][contact]", ((int Dim), Dim), 2, 3) {
  static_assert(BroadPhase<CellGrid<Dim>, Dim> && BroadPhase<BruteForcePairs<Dim>, Dim>);
  const auto grid = packing_forces<Dim, CellGrid<Dim>>(400);
  const auto brute = packing_forces<Dim, BruteForcePairs<Dim>>(400);
  CHECK(grid.second == brute.second);
  REQUIRE(grid.first.size() == brute.first.size());
  std::size_t differ = 0;
  for (std::size_t q = 0; q < grid.first.size(); ++q) differ += grid.first[q] != brute.first[q];
  CHECK(differ == 0);
  Real largest = 0;
  for (Real v : grid.first) largest = std::max(largest, std::abs(v));
  CHECK(largest > 0);  // forces to compare
}

TEMPLATE_TEST_CASE_SIG("a detector whose list builds 3 ranks share gives the one-process lists and force bits on every rank",
                       "[unit][broad_phase][contact][ranks]", ((int Dim), Dim), 2, 3) {
  const auto alone = packing_forces<Dim, CellGrid<Dim>>(400);
  testing::InProcessRanks ranks(3);
  std::vector<std::pair<std::vector<Real>, std::vector<CandidatePair>>> shared(3);
  ranks.run([&](const parallel::Communicator& comm, int q) { shared[std::size_t(q)] = packing_forces<Dim, CellGrid<Dim>>(400, &comm); });
  for (int q = 0; q < 3; ++q) {
    INFO("rank " << q);
    CHECK(shared[std::size_t(q)].second == alone.second);
    CHECK(shared[std::size_t(q)].first == alone.first);
  }
}

namespace {
/// Every (particle, facet) pair that touches at a pass — found by testing all pairs with the
/// narrow phase — is in the detector's reachable_facets() of that pass, and the pass's block
/// contacts are exactly the features that testing all facets gives (so the pass's skipping of
/// facets by their distance at the build loses none), as a packing moves through a bumpy floor
/// of facets whose nodes move too (so that lists are rebuilt for both reasons). Returns the
/// touching pairs checked, and checks that the filter left out some candidates.
template <int Dim>
std::size_t check_reachable_facets(int passes) {
  auto [x, r] = random_scene<Dim>(300, 23, 0.5);
  Real side = 0;
  for (Real v : x) side = std::max(side, v);
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<Real> u(-1, 1);
  ParticleSet<Dim> p(0.05);
  for (std::size_t i = 0; i < r.size(); ++i) {
    Vec<Dim> xi, vi;
    for (int k = 0; k < Dim; ++k) xi[k] = x[i * Dim + std::size_t(k)], vi[k] = 0.5 * u(rng);
    p.add(xi, r[i], 2500, vi);
  }
  typename LinearSpringMohrCoulomb<Dim>::Parameters prm;
  prm.normal_stiffness = 1e3;  // soft: the particles move through the floor at about 1 m/s, not explode
  prm.shear_stiffness = 4e2;
  prm.friction_angle = 25;
  ContactDetector<Dim, LinearSpringMohrCoulomb<Dim>> det(LinearSpringMohrCoulomb<Dim>(prm), 0.05, 1e-4);
  // a floor of m (× m) cells across the middle of the packing, its heights jittered by ±r
  const Index m = 24;
  const Real h = 1.2 * side / Real(m), z0 = 0.5 * side;
  std::vector<Real> X, V;
  std::vector<Facet> facets;
  auto id = [&](Index a, Index b) { return b * (m + 1) + a; };
  for (Index b = 0; b <= (Dim == 3 ? m : 0); ++b)
    for (Index a = 0; a <= m; ++a) {
      X.push_back(-0.1 * side + Real(a) * h);
      if constexpr (Dim == 3) X.push_back(-0.1 * side + Real(b) * h);
      X.push_back(z0 + 0.01 * u(rng));
      for (int k = 0; k < Dim - 1; ++k) V.push_back(0);
      V.push_back(u(rng));  // the nodes move up or down at up to 1 m/s
    }
  for (Index b = 0; b < (Dim == 3 ? m : 1); ++b)
    for (Index a = 0; a < m; ++a) {
      Facet f;
      if constexpr (Dim == 2) {
        f.nodes = {a + 1, a, -1, -1};
        f.size = 2;
        facets.push_back(f);
      } else {
        f.size = 3;
        f.nodes = {id(a, b), id(a + 1, b), id(a + 1, b + 1), -1};
        facets.push_back(f);
        f.nodes = {id(a, b), id(a + 1, b + 1), id(a, b + 1), -1};
        facets.push_back(f);
      }
    }
  BlockBoundary<Dim> boundary;
  boundary.set(facets);
  std::vector<Real> inv(X.size(), 0), F(X.size(), 0);
  const Real dt = 2e-6;
  std::size_t touching = 0, left_out = 0, mismatched = 0;
  for (int s = 0; s < passes; ++s) {
    std::fill(p.forces().begin(), p.forces().end(), 0);
    std::fill(p.moments().begin(), p.moments().end(), 0);
    det.compute(p, boundary, NodeView::for_contact(X, V, inv, F), dt);
    const auto& reachable = det.reachable_facets();
    left_out = std::max(left_out, det.candidate_facets().size() - reachable.size());
    // the pass's block contacts, particle by particle, against all facets tested
    std::vector<std::vector<std::array<Index, 4>>> found(std::size_t(p.size()));
    for (const auto& c : det.contacts())
      if (c.with_block()) found[std::size_t(c.particle)].push_back(c.block.nodes);
    std::vector<BlockPoint<Dim>> hits, scratch;
    for (Index i = 0; i < p.size(); ++i) {
      hits.clear();
      for (Index f = 0; f < Index(facets.size()); ++f) {
        BlockPoint<Dim> bp;
        if (!contact::touching<Dim>(facets[std::size_t(f)], p.position(ParticleId(i)), p.radius()[std::size_t(i)], X, bp)) continue;
        hits.push_back(bp);
        ++touching;
        CHECK(std::binary_search(reachable.begin(), reachable.end(), CandidatePair{i, f}));
      }
      select_features(hits, scratch);
      std::vector<std::array<Index, 4>> expected;
      for (const auto& bp : hits) expected.push_back(bp.nodes);
      mismatched += expected != found[std::size_t(i)];
    }
    auto xs = p.positions();
    auto vs = p.velocities();
    for (std::size_t i = 0; i < p.radius().size(); ++i)
      for (int k = 0; k < Dim; ++k) {
        vs[i * Dim + std::size_t(k)] += dt * p.forces()[i * Dim + std::size_t(k)] / p.mass()[i];
        xs[i * Dim + std::size_t(k)] += dt * vs[i * Dim + std::size_t(k)];
      }
    for (std::size_t q = 0; q < X.size(); ++q) X[q] += dt * V[q];
  }
  CHECK(mismatched == 0);     // every pass found the contacts that testing every facet finds
  CHECK(det.n_builds() > 5);  // the lists were rebuilt along the way
  CHECK(left_out > 0);        // and the filter had candidates to leave out
  return touching;
}
}  // namespace

TEMPLATE_TEST_CASE_SIG("the facets the detector's pass walks hold every facet a particle touches until the next build",
                       "[unit][broad_phase][contact]", ((int Dim), Dim), 2, 3) {
  CHECK(check_reachable_facets<Dim>(400) > 2000);
}
