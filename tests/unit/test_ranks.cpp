// The element pass spread over ranks (fem/element_ranks.hpp) gives the one-process bits. The
// ranks here are threads of this process that talk through an in-process communicator (the
// same collectives as MPI's, in rank order), so that the exchange is tested in the unit suite and
// under the sanitizers; tests/cli_ranks.py runs the command under mpirun.
#include "femdem/core/communicator.hpp"
#include "femdem/femdem.hpp"
#include "support_burst.hpp"
#include "support_ranks.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <string>

using namespace femdem;
using femdem::testing::InProcessRanks;

namespace {

/// What a rank holds before its nodes are shared: the nodes it counts, those it keeps current
/// (the nodes it updates and the blocks' boundary, ascending) and its positions and velocities.
struct HeldNodes {
  std::vector<Index> counted, current;
  std::vector<Real> x, v;
};

/// How burst() runs: to `steps`, from a checkpoint (restore), saving one after checkpoint_at steps.
struct BurstRun {
  Index steps = 0;
  bool hexahedra = false;
  int threads = 1;
  const std::string* restore = nullptr;
  Index checkpoint_at = -1;
  std::string* checkpoint = nullptr;  ///< (every rank saves; the first rank's bytes land here)
  std::vector<HeldNodes>* held = nullptr;  ///< per rank, when given
  Index balance_interval = 0;              ///< SimulatorOptions' (0: the parts of the start)
  Real balance_tolerance = 0;
  std::vector<Index>* balances = nullptr;  ///< per rank, when given: how often it balanced
  Index* intervals_alive = nullptr;        ///< when given: the balance intervals that end with elements alive
  Index probes_after = 0;                  ///< the mean stresses probed every 25 steps after this one
  std::vector<int>* saved_parts = nullptr;     ///< when given: the elements' ranks at the checkpoint (first rank's)
  std::vector<int>* restored_parts = nullptr;  ///< when given: the elements' ranks just restored (first rank's)
  Index* restored_balances = nullptr;          ///< when given: the balances counted just after the restore
};

/// The fingerprint's last 17 values are the ledger and the run's counts (support_burst.hpp).
constexpr std::size_t ledger_values = 17;

/// The mean stresses of the block (its group "body"), xx and the last normal component, as
/// io::Probe evaluates them: on ranks every rank alike, each summing its own elements.
template <int Dim, class Rule>
std::array<Real, 2> mean_stresses(const test::RockSim<Dim, Rule>& sim) {
  const io::Probe<Dim> xx(sim.mesh(), "sxx", "body", "stress_xx"), last(sim.mesh(), "s", "body", Dim == 2 ? "stress_yy" : "stress_zz");
  return {xx.evaluate(sim), last.evaluate(sim)};
}

/// The same means added naively in element order (one process): within rounding of the probes'.
template <int Dim, class Rule>
std::array<Real, 2> naive_mean_stresses(const test::RockSim<Dim, Rule>& sim) {
  Real sxx = 0, slast = 0, volume = 0;
  sim.mesh().for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    for (Index e = 0; e < b.size(); ++e) {
      if (!sim.mesh().alive(ElementId(b.first + e))) continue;
      Eigen::Matrix<Real, Dim, S::n_nodes> xe;
      for (int a = 0; a < S::n_nodes; ++a)
        for (int k = 0; k < Dim; ++k) xe(k, a) = sim.positions()[std::size_t(b.nodes(e)[a]) * Dim + std::size_t(k)];
      const Real V = element_volume<S, Dim>(xe, 1);
      const auto s = sim.element_stress(ElementId(b.first + e));
      sxx += V * s[0], slast += V * s[Dim - 1], volume += V;
    }
  });
  return {sxx / volume, slast / volume};
}

/// The burst of support_burst.hpp run on the given ranks (null: one process); its fingerprint
/// after every rank got every element's state, with the mean-stress probes every 25 steps (every
/// rank holding only its own elements' stresses then) just ahead of the ledger.
template <int Dim, class Rule>
std::vector<Real> burst(const parallel::Communicator* ranks, const BurstRun& how) {
  SimulatorOptions<Dim> opt;
  opt.gravity[Dim - 1] = -9.81;
  opt.ranks = ranks;
  opt.threads = how.threads;
  opt.balance_interval = how.balance_interval;
  opt.balance_tolerance = how.balance_tolerance;
  test::RockSim<Dim, Rule> sim(test::block<Dim>(how.hexahedra), opt);
  test::set_up(sim);
  const bool first = !ranks || ranks->rank() == 0;
  if (how.restore) sim.restore_checkpoint(*how.restore, "checkpoint");
  if (how.restored_parts && first) *how.restored_parts = sim.element_ranks().parts();
  if (how.restored_balances && first) *how.restored_balances = sim.n_balances();
  std::vector<Real> probes;  // every 25 steps after probes_after while elements are alive
  while (sim.step_count() < how.steps) {
    sim.step();
    if (sim.step_count() % 25 == 0 && sim.step_count() > how.probes_after && sim.n_elements_alive() > 0) {
      const std::array<Real, 2> p = mean_stresses(sim);
      probes.insert(probes.end(), p.begin(), p.end());
      if (!ranks) {
        const std::array<Real, 2> naive = naive_mean_stresses(sim);
        for (int k : {0, 1}) CHECK(std::abs(p[k] - naive[k]) <= 1e-13 * std::abs(naive[k]));
      }
    }
    if (how.intervals_alive && sim.step_count() % 60 == 0 && sim.n_elements_alive() > 0) ++*how.intervals_alive;
    if (sim.step_count() == how.checkpoint_at) {
      std::string bytes = sim.save_checkpoint();
      if (first) *how.checkpoint = std::move(bytes);
      if (how.saved_parts && first) *how.saved_parts = sim.element_ranks().parts();
    }
  }
  if (ranks && how.held) {
    HeldNodes& h = (*how.held)[std::size_t(ranks->rank())];
    const fem::ElementRanks& split = sim.element_ranks();
    h.counted.assign(split.counted_nodes().begin(), split.counted_nodes().end());
    h.current = h.counted;
    h.current.insert(h.current.end(), split.uncounted_nodes().begin(), split.uncounted_nodes().end());
    h.current.insert(h.current.end(), sim.block_boundary().nodes().begin(), sim.block_boundary().nodes().end());
    std::sort(h.current.begin(), h.current.end());
    h.current.erase(std::unique(h.current.begin(), h.current.end()), h.current.end());
    h.x.assign(sim.positions().begin(), sim.positions().end());
    h.v.assign(sim.velocities().begin(), sim.velocities().end());
  }
  if (ranks && how.balances) (*how.balances)[std::size_t(ranks->rank())] = sim.n_balances();
  sim.share_element_states();
  sim.share_node_states();
  std::vector<Real> f = test::fingerprint(sim);
  f.insert(f.end() - std::ptrdiff_t(ledger_values), probes.begin(), probes.end());
  if (!ranks && how.steps >= 400) CHECK(probes.size() >= 2 * 4);  // (the bursts: 4 to 8 rows)
  return f;
}

/// Every rank's fingerprint against the one-process one: the state and the ledger the same bits
/// (the ledger's sums over nodes and elements are exact, whatever the parts: they may differ
/// from run to run when the balance follows measured times).
void check_same(const std::vector<Real>& one, const std::vector<std::vector<Real>>& got, const std::string& what) {
  for (std::size_t r = 0; r < got.size(); ++r) {
    INFO(what << ", rank " << r);
    const auto& f = got[r];
    REQUIRE(f.size() == one.size());
    const std::size_t state = one.size() - ledger_values;
    CHECK(test::same_bits(std::span<const Real>(f.data(), state), std::span<const Real>(one.data(), state)));
    for (std::size_t k = state; k < one.size(); ++k) {
      INFO("ledger value " << k - state << ": " << fmt::format("{:.17g} vs {:.17g}", f[k], one[k]));
      CHECK(test::same_bits(std::span<const Real>(f.data() + k, 1), std::span<const Real>(one.data() + k, 1)));
    }
  }
}

/// burst() on n in-process ranks: every rank's fingerprint.
template <int Dim, class Rule>
std::vector<std::vector<Real>> on_ranks(int n, const BurstRun& how) {
  InProcessRanks ranks(n);
  std::vector<std::vector<Real>> got(static_cast<std::size_t>(n));
  ranks.run([&](const parallel::Communicator& comm, int r) { got[std::size_t(r)] = burst<Dim, Rule>(&comm, how); });
  return got;
}

template <int Dim, class Rule>
void check_ranks(Index steps, Real min_conversions, bool hexahedra = false) {
  const std::vector<Real> one = burst<Dim, Rule>(nullptr, {.steps = steps, .hexahedra = hexahedra});
  REQUIRE(one.size() > ledger_values);
  const Real converted = one[one.size() - 3];
  CHECK(converted >= min_conversions);
  for (int n : {2, 3})
    check_same(one, on_ranks<Dim, Rule>(n, {.steps = steps, .hexahedra = hexahedra}), fmt::format("{}D, {} ranks", Dim, n));
}

/// A checkpoint saved on 2 ranks halfway through the burst restores on 3 ranks, on one process
/// and on 2 threads, and each goes on to the one-process bits (so does one saved on one process
/// restored on 2 ranks).
template <int Dim, class Rule>
void check_ranks_restart(Index steps, Real min_conversions_after) {
  const Index half_way = steps / 2;  // (the probes are compared after it: a restart runs from there)
  const std::vector<Real> one = burst<Dim, Rule>(nullptr, {.steps = steps, .probes_after = half_way});
  std::string of_ranks, of_one;
  check_same(one, on_ranks<Dim, Rule>(2, {.steps = steps, .checkpoint_at = half_way, .checkpoint = &of_ranks, .probes_after = half_way}),
             fmt::format("{}D, 2 ranks saving", Dim));
  const std::vector<Real> half = burst<Dim, Rule>(nullptr, {.steps = half_way, .checkpoint_at = half_way, .checkpoint = &of_one});
  CHECK(one[one.size() - 3] - half[half.size() - 3] >= min_conversions_after);  // conversions after the checkpoint
  REQUIRE(!of_ranks.empty());
  check_same(one, on_ranks<Dim, Rule>(3, {.steps = steps, .restore = &of_ranks, .probes_after = half_way}),
             fmt::format("{}D, 3 ranks from 2", Dim));
  check_same(one, {burst<Dim, Rule>(nullptr, {.steps = steps, .restore = &of_ranks, .probes_after = half_way})},
             fmt::format("{}D, 1 rank from 2", Dim));
  check_same(one, {burst<Dim, Rule>(nullptr, {.steps = steps, .threads = 2, .restore = &of_ranks, .probes_after = half_way})},
             fmt::format("{}D, 2 threads from 2 ranks", Dim));
  check_same(one, on_ranks<Dim, Rule>(2, {.steps = steps, .restore = &of_one, .probes_after = half_way}),
             fmt::format("{}D, 2 ranks from 1", Dim));
}

/// Before the nodes are shared: every node is counted by exactly one rank, every node a rank
/// updates or watches has the one-process position and velocity, and (`split`: before the
/// conversions leave most nodes on the boundary or without elements) no rank holds them all.
template <int Dim, class Rule>
void check_node_split(Index steps, bool split) {
  const std::vector<Real> one = burst<Dim, Rule>(nullptr, {.steps = steps});
  const std::size_t n_nodes = std::size_t(test::block<Dim>(false).n_nodes()), n_dofs = n_nodes * Dim;
  for (int n : {2, 3}) {
    INFO(Dim << "D, " << n << " ranks");
    std::vector<HeldNodes> held(static_cast<std::size_t>(n));
    check_same(one, on_ranks<Dim, Rule>(n, {.steps = steps, .held = &held}), "shared");
    std::vector<int> counted(n_nodes, 0);
    for (const HeldNodes& h : held) {
      if (split) {
        CHECK(h.counted.size() < n_nodes);
        CHECK(h.current.size() < n_nodes);
      }
      for (Index i : h.counted) ++counted[std::size_t(i)];
      std::size_t differ = 0;
      for (Index i : h.current)
        for (int k = 0; k < Dim; ++k) {
          const std::size_t d = std::size_t(i) * Dim + std::size_t(k);
          if (std::memcmp(&h.x[d], &one[d], sizeof(Real)) != 0 || std::memcmp(&h.v[d], &one[n_dofs + d], sizeof(Real)) != 0)
            ++differ;
        }
      CHECK(differ == 0);
    }
    CHECK(std::count(counted.begin(), counted.end(), 1) == std::ptrdiff_t(n_nodes));
  }
}

}  // namespace

TEST_CASE("on ranks each node is updated by the ranks of its elements, the blocks' boundary is current everywhere",
          "[unit][ranks]") {
  check_node_split<2, ParticleCluster>(20, true);
  check_node_split<3, InscribedParticle>(20, true);
  check_node_split<2, ParticleCluster>(500, false);
  check_node_split<3, InscribedParticle>(400, false);
}

TEST_CASE("the elements parted again by the measured load give the one-process bits", "[unit][ranks]") {
  // (a tolerance below zero balances at every interval: the parts follow the measured speeds,
  // which differ from run to run; the results must not)
  Index intervals = 0;  // (of 60 steps) that end with elements alive: each balances
  const std::vector<Real> one = burst<2, ParticleCluster>(nullptr, {.steps = 500, .intervals_alive = &intervals});
  CHECK(intervals >= 3);
  for (int n : {2, 3}) {
    std::vector<Index> balances(static_cast<std::size_t>(n), 0);
    check_same(one,
               on_ranks<2, ParticleCluster>(
                   n, {.steps = 500, .balance_interval = 60, .balance_tolerance = -1, .balances = &balances}),
               fmt::format("2D, {} ranks balancing", n));
    // every rank balanced alike, at each of steps 60, 120, … while any element is alive — also
    // once a rank's region is all converted: it is given the measured ranks' mean speed, and
    // elements again
    CHECK(balances == std::vector<Index>(static_cast<std::size_t>(n), intervals));
  }
  Index intervals_3d = 0;
  const std::vector<Real> one_3d = burst<3, InscribedParticle>(nullptr, {.steps = 400, .intervals_alive = &intervals_3d});
  std::vector<Index> balances(2, 0);
  check_same(one_3d,
             on_ranks<3, InscribedParticle>(2, {.steps = 400, .balance_interval = 60, .balance_tolerance = -1, .balances = &balances}),
             "3D, 2 ranks balancing");
  CHECK(intervals_3d == 6);
  CHECK(balances == std::vector<Index>{6, 6});
}

TEST_CASE("a conversion burst over 2 and 3 ranks gives the one-process bits (2D clusters, 3D spheres, Hex8R)",
          "[unit][ranks]") {
  check_ranks<2, ParticleCluster>(500, 10);
  check_ranks<3, InscribedParticle>(400, 10);
  check_ranks<3, InscribedParticle>(400, 1, true);
}

TEST_CASE("a checkpoint of 2 ranks restores on 3 ranks, one process and 2 threads to the one-process bits", "[unit][ranks]") {
  check_ranks_restart<2, ParticleCluster>(500, 5);
  check_ranks_restart<3, InscribedParticle>(400, 5);
}

TEST_CASE("a checkpoint keeps the balanced parts for a restart on as many ranks, another number parts afresh", "[unit][ranks]") {
  const Index steps = 500, half_way = 250;
  const std::vector<Real> one = burst<2, ParticleCluster>(nullptr, {.steps = steps, .probes_after = half_way});
  // saved on 2 ranks balancing at every 60 steps: the parts at step 250 follow the measured
  // speeds and the elements alive at step 240
  std::string checkpoint;
  std::vector<int> saved;
  std::vector<Index> balances(2, 0);
  check_same(one,
             on_ranks<2, ParticleCluster>(2, {.steps = steps, .checkpoint_at = half_way, .checkpoint = &checkpoint,
                                              .balance_interval = 60, .balance_tolerance = -1, .balances = &balances,
                                              .probes_after = half_way, .saved_parts = &saved}),
             "2 ranks balancing, saving");
  const Mesh<2> block = test::block<2>();
  const std::vector<int> even2 = partition_elements(block, 2), even3 = partition_elements(block, 3);
  REQUIRE(saved.size() == std::size_t(block.n_elements()));
  CHECK(saved != even2);  // (the balances moved elements)
  // restored on 2 ranks: the saved parts and the 4 balances before step 250 (60, 120, 180, 240)
  std::vector<int> restored;
  Index restored_balances = -1;
  check_same(one,
             on_ranks<2, ParticleCluster>(2, {.steps = steps, .restore = &checkpoint, .probes_after = half_way,
                                              .restored_parts = &restored, .restored_balances = &restored_balances}),
             "2 ranks from 2 balanced");
  CHECK(restored == saved);
  CHECK(restored_balances == 4);
  // on 3 ranks: parted afresh, as a run on 3 ranks starts
  check_same(one, on_ranks<2, ParticleCluster>(3, {.steps = steps, .restore = &checkpoint, .probes_after = half_way, .restored_parts = &restored}),
             "3 ranks from 2 balanced");
  CHECK(restored == even3);
  // one process: no parts
  check_same(one, {burst<2, ParticleCluster>(nullptr, {.steps = steps, .restore = &checkpoint, .probes_after = half_way, .restored_parts = &restored})},
             "1 rank from 2 balanced");
  CHECK(restored.empty());
}

TEST_CASE("an error on one rank ends every rank with the same kind of error", "[unit][ranks]") {
  InProcessRanks ranks(3);
  std::vector<int> kinds(3, 0);
  ranks.run([&](const parallel::Communicator& comm, int r) {
    try {
      parallel::agree_on_failure(comm, [&] {
        if (r == 0) throw OutputError("out", "disk full");
      });
    } catch (const OutputError& e) {
      kinds[std::size_t(r)] = std::string(e.what()).find("disk full") != std::string::npos ? 1 : 2;
    }
  });
  CHECK(kinds == std::vector<int>{1, 2, 2});  // the first rank its own error, the others the same kind
}

namespace {

/// Six two-node elements in a row (nodes 0 … 6) parted 0 0 | 1 1 | 2 2 over 3 ranks: node 2 is
/// shared by ranks 0 and 1, node 4 by ranks 1 and 2; ranks 0 and 2 share nothing. Corner a of
/// element e lies at slot (2e + a)·Dim of the element forces; a node gathers its corners in
/// ascending element id.
struct RowOfSix {
  static constexpr int Dim = 2;
  fem::ForceGather gather;
  std::vector<Index> slot_element;
  std::vector<int> owner{0, 0, 1, 1, 2, 2};
  RowOfSix() {
    gather.offsets.push_back(0);
    for (Index i = 0; i <= 6; ++i) {
      for (Index e = std::max<Index>(i - 1, 0); e <= std::min<Index>(i, 5); ++e) {
        gather.slots.push_back((2 * e + (i == e ? 0 : 1)) * Dim);
        slot_element.push_back(e);
      }
      gather.offsets.push_back(Index(gather.slots.size()));
    }
  }
  /// Element e's force on its corner a, component k: distinct for each.
  static Real force(Index e, int a, int k) { return 100.0 * Real(e) + 10.0 * a + k + 0.25; }
};

}  // namespace

TEST_CASE("the halo exchange sends a part's corner forces to the ranks of their nodes alone, watched motion to the ranks without it",
          "[unit][ranks]") {
  constexpr int Dim = RowOfSix::Dim;
  const RowOfSix row;
  const std::vector<std::uint8_t> alive(6, 1);
  constexpr std::size_t values = fem::ElementRanks::n_values;
  for (const bool watch_first : {false, true}) {
    INFO((watch_first ? "node 0 watched" : "nothing watched"));
    InProcessRanks ranks(3);
    std::vector<std::vector<int>> peers(3);
    std::vector<std::vector<Real>> f_int(3), x(3), v(3), pass_values(3);
    std::vector<std::vector<Index>> counted(3);
    std::vector<std::size_t> bytes(3);
    ranks.run([&](const parallel::Communicator& comm, int r) {
      fem::ElementRanks split(comm, row.owner);
      split.plan<Dim>(row.gather, row.slot_element, 7, alive);
      std::vector<std::uint8_t> watched(7, 0);
      watched[0] = watch_first;
      split.watch<Dim>(watched);
      // each rank knows only its own elements' forces and its own nodes' motion: the rest is NaN
      const Real nan = std::numeric_limits<Real>::quiet_NaN();
      std::vector<Real> forces(6 * 2 * Dim, nan);
      for (Index e = 0; e < 6; ++e)
        if (split.owns(e))
          for (int a = 0; a < 2; ++a)
            for (int k = 0; k < Dim; ++k) forces[std::size_t((2 * e + a) * Dim + k)] = RowOfSix::force(e, a, k);
      std::vector<Real>& position = x[std::size_t(r)];
      std::vector<Real>& velocity = v[std::size_t(r)];
      position.assign(7 * Dim, nan), velocity.assign(7 * Dim, nan);
      for (Index i : split.counted_nodes())
        for (int k = 0; k < Dim; ++k) position[std::size_t(i * Dim + k)] = Real(i) + 0.5 * k, velocity[std::size_t(i * Dim + k)] = -Real(i);
      f_int[std::size_t(r)].assign(7 * Dim, nan);
      std::array<Real, fem::ElementRanks::n_pass_values> pass{};
      std::array<Real, fem::ElementRanks::n_node_values> node{};
      pass[0] = Real(r + 1), node[0] = Real(10 * (r + 1));
      split.complete_forces<Dim>(row.gather, forces.data(), f_int[std::size_t(r)].data(), position.data(), velocity.data(), 1,
                                 false, pass, node);
      peers[std::size_t(r)] = split.peers();
      counted[std::size_t(r)].assign(split.counted_nodes().begin(), split.counted_nodes().end());
      pass_values[std::size_t(r)] = split.pass_values();
      bytes[std::size_t(r)] = split.bytes_per_step();
    });
    // neighbours alone exchange forces; a watched node's motion goes to every rank without it
    if (watch_first) CHECK(peers == std::vector<std::vector<int>>{{1, 2}, {0, 2}, {0, 1}});
    else CHECK(peers == std::vector<std::vector<int>>{{1}, {0, 2}, {1}});
    // each node counted once: a shared one by its lowest rank
    CHECK(counted == std::vector<std::vector<Index>>{{0, 1, 2}, {3, 4}, {5, 6}});
    // every node a rank updates has the one-process force: its corners summed in element order
    const std::vector<std::vector<Index>> updated{{0, 1, 2}, {2, 3, 4}, {4, 5, 6}};
    for (int r = 0; r < 3; ++r)
      for (Index i = 0; i <= 6; ++i)
        for (int k = 0; k < Dim; ++k) {
          const Real got = f_int[std::size_t(r)][std::size_t(i * Dim + k)];
          if (std::find(updated[std::size_t(r)].begin(), updated[std::size_t(r)].end(), i) == updated[std::size_t(r)].end()) {
            CHECK(std::isnan(got));  // (never gathered there)
            continue;
          }
          Real want = 0;
          for (Index e = std::max<Index>(i - 1, 0); e <= std::min<Index>(i, 5); ++e) want += RowOfSix::force(e, i == e ? 0 : 1, k);
          CHECK(got == want);
        }
    // node 0's motion reached ranks 1 and 2 when watched, and only then
    for (int r = 1; r < 3; ++r) {
      CHECK(std::isnan(x[std::size_t(r)][0]) == !watch_first);
      if (watch_first) CHECK((x[std::size_t(r)][1] == 0.5 && v[std::size_t(r)][0] == 0));
    }
    // every rank's values on every rank, in rank order
    for (int r = 0; r < 3; ++r) {
      REQUIRE(pass_values[std::size_t(r)].size() == 3 * values);
      for (std::size_t q = 0; q < 3; ++q) {
        CHECK(pass_values[std::size_t(r)][q * values] == Real(q + 1));
        CHECK(pass_values[std::size_t(r)][q * values + fem::ElementRanks::n_pass_values] == Real(10 * (q + 1)));
      }
    }
    // received per step: 4 corner forces (nodes 2 and 4, one corner each way), node 0's position
    // and velocity on 2 ranks when watched, each rank's values on the 2 others
    const std::size_t want = (4 * Dim + (watch_first ? 2 * 2 * Dim : 0) + 3 * 2 * values) * sizeof(Real);
    CHECK(bytes == std::vector<std::size_t>(3, want));
  }
}

TEST_CASE("the stable step's eigenvalues are split into equal counts of alive elements, whatever the pass's parts",
          "[unit][ranks]") {
  // ten elements, two of them gone, all but one in rank 0's part: the pass's parts would give
  // rank 0 seven of the eight eigenvalues
  const std::vector<std::uint8_t> alive{1, 0, 1, 1, 1, 0, 1, 1, 1, 1};
  const std::vector<int> owner{0, 0, 0, 0, 0, 0, 0, 0, 0, 2};
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  for (const int n_ranks : {2, 3, 4}) {
    INFO(n_ranks << " ranks");
    InProcessRanks ranks(n_ranks);
    std::vector<std::pair<Index, Index>> share(static_cast<std::size_t>(n_ranks));
    std::vector<std::vector<Real>> values(static_cast<std::size_t>(n_ranks));
    ranks.run([&](const parallel::Communicator& comm, int r) {
      const fem::ElementRanks split(comm, owner);
      share[std::size_t(r)] = split.even_share(alive);
      // each rank knows the values of its share alone, the dead elements keep their -1
      std::vector<Real>& v = values[std::size_t(r)];
      v.assign(alive.size(), nan);
      for (std::size_t e = 0; e < alive.size(); ++e)
        if (!alive[e]) v[e] = -1;
        else if (Index(e) >= share[std::size_t(r)].first && Index(e) < share[std::size_t(r)].second) v[e] = Real(e) + 0.5;
      split.share_even(v, alive);
    });
    // the eight alive elements' ordinals [8q/N, 8(q+1)/N) as ids: 0 2 3 4 | 6 7 8 9 on 2 ranks,
    // 0 2 | 3 4 6 | 7 8 9 on 3, 0 2 | 3 4 | 6 7 | 8 9 on 4
    const std::vector<std::vector<std::pair<Index, Index>>> want{
        {{0, 6}, {6, 10}}, {{0, 3}, {3, 7}, {7, 10}}, {{0, 3}, {3, 6}, {6, 8}, {8, 10}}};
    CHECK(share == want[std::size_t(n_ranks - 2)]);
    for (int r = 0; r < n_ranks; ++r)
      for (std::size_t e = 0; e < alive.size(); ++e) CHECK(values[std::size_t(r)][e] == (alive[e] ? Real(e) + 0.5 : -1));
  }
  // more ranks than alive elements: the first shares are empty, and the values still arrive
  const std::vector<std::uint8_t> two{0, 1, 0, 1};
  InProcessRanks ranks(3);
  std::vector<std::pair<Index, Index>> share(3);
  std::vector<std::vector<Real>> values(3);
  ranks.run([&](const parallel::Communicator& comm, int r) {
    const fem::ElementRanks split(comm, std::vector<int>(4, 0));
    share[std::size_t(r)] = split.even_share(two);
    std::vector<Real>& v = values[std::size_t(r)];
    v.assign(4, 0);
    for (Index e = share[std::size_t(r)].first; e < share[std::size_t(r)].second; ++e)
      if (two[std::size_t(e)]) v[std::size_t(e)] = 10 * Real(e);
    split.share_even(v, two);
  });
  CHECK(share[0].first == share[0].second);  // empty
  CHECK((share[1] == std::pair<Index, Index>{1, 3} && share[2] == std::pair<Index, Index>{3, 4}));
  for (const auto& v : values) CHECK(v == std::vector<Real>{0, 10, 0, 30});
}

TEST_CASE("a list made on even shares of its items over the ranks is the one-process list on every rank", "[unit][ranks]") {
  // item i gives i mod 3 entries (i, 0), (i, 1): items 0, 3 and 6 give none
  const Index n = 7;
  auto fill = [](Index lo, Index hi, std::vector<std::pair<Index, Index>>& out) {
    for (Index i = lo; i < hi; ++i)
      for (Index k = 0; k < i % 3; ++k) out.emplace_back(i, k);
  };
  const std::vector<std::pair<Index, Index>> want{{1, 0}, {2, 0}, {2, 1}, {4, 0}, {5, 0}, {5, 1}};
  std::vector<std::pair<Index, Index>> alone;
  parallel::make_over_ranks(nullptr, n, 1, alone, fill);
  CHECK(alone == want);
  // the items each rank made, [7q/N, 7(q+1)/N): 0 1 2 | 3 4 5 6 on 2 ranks, 0 1 | 2 3 | 4 5 6 on
  // 3, and on 9 ranks shares of none or one item (7q/9 = 0 0 1 2 3 3 4 5 6 7)
  const std::vector<std::vector<std::pair<Index, Index>>> shares{
      {{0, 3}, {3, 7}}, {{0, 2}, {2, 4}, {4, 7}}, {{0, 0}, {0, 1}, {1, 2}, {2, 3}, {3, 3}, {3, 4}, {4, 5}, {5, 6}, {6, 7}}};
  for (const auto& share : shares) {
    const int n_ranks = int(share.size());
    INFO(n_ranks << " ranks");
    InProcessRanks ranks(n_ranks);
    std::vector<std::vector<std::pair<Index, Index>>> lists(share.size()), made(share.size());
    ranks.run([&](const parallel::Communicator& comm, int r) {
      lists[std::size_t(r)] = {{-1, -1}};  // what was there before goes
      parallel::make_over_ranks(&comm, n, 2, lists[std::size_t(r)], [&](Index lo, Index hi, auto& out) {
        made[std::size_t(r)].emplace_back(lo, hi);
        fill(lo, hi, out);
      });
    });
    for (int r = 0; r < n_ranks; ++r) {
      CHECK(lists[std::size_t(r)] == want);
      // a share of a few items is one chunk; an empty share makes nothing
      const auto& s = share[std::size_t(r)];
      CHECK(made[std::size_t(r)] == (s.first == s.second ? std::vector<std::pair<Index, Index>>{} : std::vector{s}));
    }
  }
  // no items: an empty list on every rank
  InProcessRanks three(3);
  std::vector<std::size_t> sizes(3, 1);
  three.run([&](const parallel::Communicator& comm, int r) {
    std::vector<std::pair<Index, Index>> list{{1, 1}};
    parallel::make_over_ranks(&comm, 0, 1, list, fill);
    sizes[std::size_t(r)] = list.size();
  });
  CHECK(sizes == std::vector<std::size_t>(3, 0));
}
