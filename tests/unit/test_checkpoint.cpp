// Checkpoint and restart through the library: a run saved half-way and restored into a freshly
// set-up Simulator ends in the same bits as the run that never stopped — nodes, stresses,
// particles, contact forces, every energy term — with conversions and contacts, 2D and 3D, 1
// and 2 threads; damaged, truncated and foreign checkpoints are refused, naming what differs.
#include "femdem/femdem.hpp"
#include "support.hpp"
#include "support_burst.hpp"

#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>

using namespace femdem;
using femdem::test::RockSim;
using femdem::test::block;
using femdem::test::fingerprint;
using femdem::test::same_bits;
using femdem::test::set_up;

namespace {

template <int Dim, class Rule>
void check_restart_bits(int threads, Index steps, Index checkpoint_at, bool hexahedra = false) {
  SimulatorOptions<Dim> opt;
  opt.threads = threads;
  opt.gravity[Dim - 1] = -9.81;
  Index observed_straight = 0, observed_restarted = 0;
  RockSim<Dim, Rule> straight(block<Dim>(hexahedra), opt);
  set_up(straight);
  straight.add_observer(every_steps(10), [&](const SimulatorView<Dim>&) { ++observed_straight; });
  std::string checkpoint;
  for (Index s = 0; s < steps; ++s) {
    straight.step();
    if (s + 1 == checkpoint_at) checkpoint = straight.save_checkpoint({{"scene", "test"}});
  }

  RockSim<Dim, Rule> restarted(block<Dim>(hexahedra), opt);
  set_up(restarted);
  restarted.add_observer(every_steps(10), [&](const SimulatorView<Dim>&) { ++observed_restarted; });
  const CheckpointHeader h = restarted.restore_checkpoint(checkpoint, "test checkpoint", {{"scene", "test"}});
  CHECK(h.step == checkpoint_at);
  CHECK(restarted.step_count() == checkpoint_at);
  const Index converted_at_checkpoint = restarted.n_converted(), contacts_at_checkpoint = restarted.n_contacts();
  Index most_contacts_after = 0;
  while (restarted.step_count() < steps) {
    restarted.step();
    most_contacts_after = std::max(most_contacts_after, restarted.n_contacts());
  }
  INFO(fmt::format("{}D, {} threads: {} conversions ({} by the checkpoint), {} contacts at the checkpoint, up to {} after",
                   Dim, threads, straight.n_converted(), converted_at_checkpoint, contacts_at_checkpoint, most_contacts_after));
  // the test means something: conversions before and after the checkpoint, contacts across it
  CHECK(converted_at_checkpoint > 0);
  CHECK(converted_at_checkpoint < straight.n_converted());
  CHECK(contacts_at_checkpoint > 0);
  CHECK(most_contacts_after > 0);
  const auto a = fingerprint(straight), b = fingerprint(restarted);
  CHECK(same_bits<Real>(a, b));
  CHECK(restarted.conversions().size() == straight.conversions().size());
  // the schedule continues: the straight run observed its start and every 10 steps
  CHECK(observed_straight == 1 + steps / 10);
  CHECK(observed_restarted == (steps - checkpoint_at) / 10);
}

}  // namespace

TEST_CASE("a restored run continues to the same bits (2D, particle clusters, 1 and 2 threads)", "[unit][checkpoint]") {
  check_restart_bits<2, ParticleCluster>(1, 600, 300);
  check_restart_bits<2, ParticleCluster>(2, 600, 300);
}

TEST_CASE("a restored run continues to the same bits (3D Tet4, inscribed spheres, 1 and 2 threads)", "[unit][checkpoint]") {
  check_restart_bits<3, InscribedParticle>(1, 450, 300);
  check_restart_bits<3, InscribedParticle>(2, 450, 300);
}

TEST_CASE("a restored run continues to the same bits (3D Hex8R: hourglass resultants, 1 and 2 threads)", "[unit][checkpoint]") {
  check_restart_bits<3, InscribedParticle>(1, 200, 110, true);  // larger elements, a larger step: failure by step 100
  check_restart_bits<3, InscribedParticle>(2, 200, 110, true);
}

TEST_CASE("damaged, truncated and foreign checkpoints are refused, naming what differs", "[unit][checkpoint]") {
  using Sim = RockSim<2, ParticleCluster>;
  Sim sim(block<2>());
  set_up(sim);
  for (int s = 0; s < 5; ++s) sim.step();
  const std::string good = sim.save_checkpoint({{"[[material]]", "00ab"}, {"[time]", "0001"}});
  auto refusal = [&](const std::string& bytes, const CheckpointLabels& labels = {}) -> std::string {
    Sim fresh(block<2>());
    set_up(fresh);
    try {
      fresh.restore_checkpoint(bytes, "run/checkpoints/checkpoint_000005.femdem", labels);
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  };
  CHECK(refusal(good) == "accepted");
  CHECK(refusal(good, {{"[[material]]", "00ab"}}) == "accepted");
  // one changed byte of the state
  std::string flipped = good;
  flipped[flipped.size() - 100] = char(flipped[flipped.size() - 100] ^ 0x10);
  CHECK_THAT(refusal(flipped), Catch::Contains("checkpoint_000005.femdem") && Catch::Contains("checksum"));
  // cut short
  CHECK_THAT(refusal(good.substr(0, good.size() - 1000)), Catch::Contains("truncated"));
  CHECK_THAT(refusal(good.substr(0, 20)), Catch::Contains("damaged"));
  CHECK_THAT(refusal("not a checkpoint at all"), Catch::Contains("not a femdem checkpoint"));
  CHECK_THAT(refusal(""), Catch::Contains("not a femdem checkpoint"));
  // another format version
  std::string future = good;
  future[8] = char(CheckpointHeader::current_version + 1);
  CHECK_THAT(refusal(future), Catch::Contains(fmt::format("format version {}", CheckpointHeader::current_version + 1)));
  // another scene: the differing label is named
  CHECK_THAT(refusal(good, {{"[[material]]", "00ac"}}), Catch::Contains("[[material]] differs") && Catch::Contains("00ab"));
  CHECK_THAT(refusal(good, {{"[[boundary]]", "1234"}}), Catch::Contains("[[boundary]] differs"));
  // another policy (rule) and another dimension
  {
    RockSim<2, InscribedParticle> other(block<2>());
    set_up(other);
    try {
      other.restore_checkpoint(good, "c.femdem");
      FAIL("accepted");
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Catch::Contains("ParticleCluster") && Catch::Contains("InscribedParticle"));
    }
    RockSim<3, ParticleCluster> three(block<3>());
    set_up(three);
    CHECK_THROWS_WITH(three.restore_checkpoint(good, "c.femdem"), Catch::Contains("2D model; this one is 3D"));
  }
  // a model of other sizes (the same types, another mesh)
  {
    Sim bigger(structured_rectangle({0.02, 0.04}, 6, 13, CellShape::triangle));
    set_up(bigger);
    CHECK_THROWS_WITH(bigger.restore_checkpoint(good, "c.femdem"), Catch::Contains("where this model has"));
  }
  // a started run cannot be restored into
  CHECK_THROWS_WITH(sim.restore_checkpoint(good, "c.femdem"), Catch::Contains("after the run started"));
}

TEST_CASE("the archive refuses lengths beyond its bytes instead of allocating them", "[unit][checkpoint]") {
  CheckpointWriter w;
  w.put(std::uint64_t(1) << 60);  // a vector "of 2^60 doubles"
  std::vector<double> v;
  CheckpointReader r(w.bytes(), "x");
  CHECK_THROWS_WITH(r(v), Catch::Contains("more than the 0 bytes left"));
  // round trip of the kinds of members the components use
  std::vector<std::optional<Vec<3>>> opt{Vec<3>(1, 2, 3), std::nullopt};
  std::string s = "text";
  std::tuple<int, std::vector<float>> t{4, {0.5f}};
  CheckpointWriter w2;
  w2(opt, s, t);
  std::vector<std::optional<Vec<3>>> opt2;
  std::string s2;
  std::tuple<int, std::vector<float>> t2;
  CheckpointReader r2(w2.bytes(), "y");
  r2(opt2, s2, t2);
  r2.expect_end();
  REQUIRE(opt2.size() == 2);
  CHECK(*opt2[0] == Vec<3>(1, 2, 3));
  CHECK(!opt2[1]);
  CHECK(s2 == "text");
  CHECK(std::get<0>(t2) == 4);
  CHECK(std::get<1>(t2) == std::vector<float>{0.5f});
}

namespace {

namespace fs = std::filesystem;

/// A rock column (2D: Tri3 of a .geo; 3D: Tet4) crushed between fast platens: particle clusters,
/// contacts between them and with the faces, and conversions before and after each checkpoint.
std::string column_scene(int dim, const std::string& output) {
  const bool two = dim == 2;
  return fmt::format(R"([model]
dimension = {0}
gravity = {1}
[mesh]
file = "{2}"
[[material]]
group = "rock"
model = "mohr-coulomb-softening"
density = 2700.0
young_modulus = 30e9
poisson_ratio = 0.25
cohesion = 5e6
tensile_strength = 1e6
friction_angle = 30.0
shear_strain_limit = 3e-3
tensile_strain_limit = 1e-3
[[boundary]]
group = "top"
velocity = {{ {3} = -0.3 }}
ramp_time = 2e-5
[[boundary]]
group = "bottom"
velocity = {{ {3} = 0.3 }}
fix = ["x"]
ramp_time = 2e-5
[contact]
normal_stiffness = 2e13
shear_stiffness = 8e12
friction_angle = 40.0
damping_ratio = 0.1
[conversion]
rule = "particle-cluster"
release_time = 2e-6
[damping]
type = "local"
[time]
end_time = 3e-4
[output]
vtk_interval = 5e-5
{4}
)",
                     dim, two ? "[0.0, -9.81]" : "[0.0, 0.0, -9.81]", two ? "column.geo" : "column3.geo", two ? "y" : "z",
                     output);
}

void write_meshes(const test::TempDir& dir) {
  dir.write("column.geo", R"(
Point(1) = {0, 0, 0, 0.004}; Point(2) = {0.02, 0, 0, 0.004}; Point(3) = {0.02, 0.04, 0, 0.004}; Point(4) = {0, 0.04, 0, 0.004};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Physical Surface("rock") = {1}; Physical Curve("bottom") = {1}; Physical Curve("top") = {3};
)");
  dir.write("column3.geo", R"(
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 0.02, 0.02, 0.04};
Physical Volume("rock") = {1}; Physical Surface("bottom") = {5}; Physical Surface("top") = {6};
Mesh.CharacteristicLengthMax = 0.007;
)");
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

/// The last file of a VTU series (vtk/blocks_NNNNNN.vtu), by name.
fs::path last_vtu(const fs::path& out, const std::string& prefix) {
  fs::path last;
  for (const auto& e : fs::directory_iterator(out / "vtk"))
    if (e.path().filename().string().starts_with(prefix) && (last.empty() || e.path().filename() > last.filename())) last = e.path();
  return last;
}

std::vector<fs::path> checkpoints_in(const fs::path& out) {
  std::vector<fs::path> files;
  if (fs::is_directory(out / "checkpoints"))
    for (const auto& e : fs::directory_iterator(out / "checkpoints")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

/// The outputs that must be the same bits: history.csv, conversions.csv, both .pvd, the last
/// VTU of each series, and the summary's numbers that describe the state.
void check_same_outputs(const fs::path& a, const fs::path& b) {
  for (const char* f : {"history.csv", "conversions.csv", "blocks.pvd", "particles.pvd"}) {
    INFO(f);
    CHECK(test::read_text(a / f) == test::read_text(b / f));
  }
  for (const char* series : {"blocks_", "particles_"}) {
    const fs::path va = last_vtu(a, series), vb = last_vtu(b, series);
    REQUIRE(!va.empty());
    CHECK(va.filename() == vb.filename());
    CHECK(test::read_text(va) == test::read_text(vb));
  }
  const std::string sa = test::read_text(a / "summary.json"), sb = test::read_text(b / "summary.json");
  for (const char* key : {"steps", "time", "dt", "n_elements_deleted", "n_particles", "n_contacts", "n_conversions", "external_work",
                          "kinetic", "strain", "plastic", "damping", "contact", "friction", "conversion", "balance_error",
                          "initial", "internal_work", "unbalanced_force_ratio", "unbalanced_force_ratio_lower_quartile"}) {
    INFO(key);
    CHECK(test::json_number(sa, key) == test::json_number(sb, key));
  }
  CHECK_THAT(sb, Catch::Contains("\"status\": \"finished\""));
}

void check_cli_restart(int dim, int threads) {
  test::TempDir dir(fmt::format("restart{}d", dim));
  write_meshes(dir);
  const auto straight = dir.write("straight.toml", column_scene(dim, ""));
  const auto saving = dir.write("saving.toml", column_scene(dim, "checkpoint_interval = 7e-5\ncheckpoint_keep = 3"));
  const std::string t = fmt::format(" --quiet --threads {}", threads);
  auto r = test::run_femdem("run " + quoted(straight) + t + " --out " + quoted(dir.path() / "a"));
  REQUIRE(r.status == 0);
  r = test::run_femdem("run " + quoted(saving) + t + " --out " + quoted(dir.path() / "b"));
  REQUIRE(r.status == 0);
  const std::string summary = test::read_text(dir.path() / "a" / "summary.json");
  INFO(fmt::format("{}D, {} threads: {} conversions, {} contacts, {} steps", dim, threads,
                   test::json_number(summary, "n_conversions"), test::json_number(summary, "n_contacts"),
                   test::json_number(summary, "steps")));
  REQUIRE(test::json_number(summary, "n_conversions") > 0);
  REQUIRE(test::json_number(summary, "n_contacts") > 0);
  check_same_outputs(dir.path() / "a", dir.path() / "b");  // writing checkpoints changes nothing
  // four were written (at 0.7, 1.4, 2.1, 2.8 × 1e-4 s): the last three are kept
  const auto kept = checkpoints_in(dir.path() / "b");
  REQUIRE(kept.size() == 3);
  CHECK(test::json_number(test::read_text(dir.path() / "b" / "summary.json"), "n_checkpoints") == 4);
  const fs::path first = kept.front();  // t ≈ 1.4e-4 s: conversions before and after it
  // into a new directory (the earlier VTU files are copied), and into the saving run's own
  r = test::run_femdem("run " + quoted(straight) + t + " --restart " + quoted(first) + " --out " + quoted(dir.path() / "c"));
  REQUIRE(r.status == 0);
  check_same_outputs(dir.path() / "a", dir.path() / "c");
  CHECK(fs::exists(dir.path() / "c" / "vtk" / "blocks_000000.vtu"));
  r = test::run_femdem("run " + quoted(saving) + t + " --restart " + quoted(first) + " --out " + quoted(dir.path() / "b"));
  REQUIRE(r.status == 0);
  check_same_outputs(dir.path() / "a", dir.path() / "b");
  CHECK_THAT(test::read_text(dir.path() / "b" / "summary.json"), Catch::Contains("\"restarted_from\": \"" + first.string()));

  // another scene: the table that differs is named
  std::string other_text = column_scene(dim, "");
  other_text.replace(other_text.find("cohesion = 5e6"), 14, "cohesion = 6e6");
  const auto other = dir.write("other.toml", other_text);
  r = test::run_femdem("run " + quoted(other) + t + " --restart " + quoted(first) + " --out " + quoted(dir.path() / "d"));
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Catch::Contains(first.string()) && Catch::Contains("[[material]] differs"));
  CHECK(!fs::exists(dir.path() / "d" / "summary.json"));
  // a truncated checkpoint; one with a byte changed
  std::string bytes = test::read_text(first);
  const auto cut = dir.write("cut.femdem", bytes.substr(0, bytes.size() / 2));
  r = test::run_femdem("run " + quoted(straight) + " --restart " + quoted(cut) + " --out " + quoted(dir.path() / "d"));
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Catch::Contains("cut.femdem") && Catch::Contains("truncated"));
  bytes[bytes.size() / 2] = char(bytes[bytes.size() / 2] ^ 1);
  const auto changed = dir.write("changed.femdem", bytes);
  r = test::run_femdem("run " + quoted(straight) + " --restart " + quoted(changed) + " --out " + quoted(dir.path() / "d"));
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Catch::Contains("checksum"));
  // a fresh run into the folder removes the earlier run's checkpoints with its other outputs
  r = test::run_femdem("run " + quoted(straight) + t + " --out " + quoted(dir.path() / "b"));
  REQUIRE(r.status == 0);
  CHECK(checkpoints_in(dir.path() / "b").empty());
}

}  // namespace

TEST_CASE("femdem run --restart continues a run's outputs to the same bits (2D on 1 thread, 3D on 2 threads)",
          "[unit][checkpoint][cli]") {
  check_cli_restart(2, 1);
  check_cli_restart(3, 2);
}
