// What a hostile user finds (issue #15 §1): energy at the last conversions, a model that runs out
// of elements, empty and absurd models, a group given two materials, particles that start
// overlapping, stale and partial outputs, inputs that are not files, and the messages and exit
// codes of the contract. Each case asserts the exact behaviour or a number.
#include "support.hpp"
#include "support_rock.hpp"

#include "femdem/contact/laws/linear_spring_mohr_coulomb.hpp"
#include "femdem/femdem.hpp"
#include "femdem/mesh/generators.hpp"

#include <fmt/format.h>

#include <chrono>

using namespace femdem;
using Catch::Matchers::Contains;

namespace {
// a 0.1 m square of 68 Tri3 (gmsh, size 0.02)
const char* square_geo = R"(
Point(1) = {0, 0, 0, 0.02}; Point(2) = {0.1, 0, 0, 0.02}; Point(3) = {0.1, 0.1, 0, 0.02}; Point(4) = {0, 0.1, 0, 0.02};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Physical Surface("rock") = {1}; Physical Curve("bottom") = {1}; Physical Curve("top") = {3};
)";

/// The square of weak Mohr–Coulomb rock; `material` adds keys, `rest` adds tables.
std::string square_scene(const std::string& material, const std::string& rest, const std::string& time = "end_time = 2e-3") {
  return fmt::format(R"([model]
dimension = 2
[mesh]
file = "square.geo"
[[material]]
group = "rock"
model = "mohr-coulomb-softening"
density = 2700.0
young_modulus = 30e9
poisson_ratio = 0.25
cohesion = 1e4
tensile_strength = 1e3
friction_angle = 30.0
{}
{}
[time]
{}
[output]
vtk_interval = 0
)",
                     material, rest, time);
}

/// Every number of a JSON or CSV text is finite: no nan, inf or null.
bool all_finite(const std::string& text) {
  for (const char* bad : {"nan", "inf", "null", "NaN", "Inf"})
    if (text.find(bad) != std::string::npos) return false;
  return true;
}

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }
}  // namespace

TEST_CASE("the last elements converting to particle clusters create no energy", "[unit][hostile][conversion]") {
  // A block pressed between platens, particles of its converted elements on its faces; then
  // every element converts at once, while particles press on the faces of the last ones. Before
  // the fix, nodes left with ~1e-17 of their mass took their last contact forces: 1e11 J.
  using Sim = Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>, ParticleCluster>;
  Sim sim(structured_rectangle(Vec<2>(0.1, 0.1), 6, 6, CellShape::triangle), {.plane = Plane::strain});
  auto rock = test::seed_rock();
  rock.cohesion = 1e4;
  rock.tensile_strength = 1e3;
  rock.friction_angle = 30;
  rock.dilation_angle = 0;
  rock.shear_strain_limit = rock.tensile_strain_limit = 1e-3;
  sim.set_material("body", MohrCoulombSoftening(rock));
  contact::LinearSpringMohrCoulomb<2>::Parameters c;
  c.normal_stiffness = 1e13;
  c.shear_stiffness = 4e12;
  c.friction_angle = 40;
  sim.set_contact_law(contact::LinearSpringMohrCoulomb<2>(c));
  sim.set_face_contact(true);
  sim.fix("bottom", Axis::y);
  sim.prescribe_velocity("top", Axis::y, -0.5);
  sim.set_damping(LocalDamping{0.8});
  NumericalChecks checks;
  checks.energy_interval = 1;
  sim.set_checks(checks);
  auto block_contacts = [&] {
    Index n = 0;
    for (const auto& k : sim.contact_detector().contacts()) n += k.with_block();
    return n;
  };
  for (int s = 0; s < 5000 && (sim.n_converted() == 0 || block_contacts() == 0); ++s) sim.step();
  REQUIRE(block_contacts() > 0);
  std::vector<ElementId> all;
  for (Index e = 0; e < sim.mesh().n_elements(); ++e) all.push_back(ElementId(e));
  sim.convert_elements(all);
  REQUIRE(sim.n_elements_alive() == 0);
  for (Index n = 0; n < sim.mesh().n_nodes(); ++n) CHECK(sim.nodal_mass(NodeId(n)) == 0);  // exactly: no element left
  const EnergyLedger before = sim.energy();
  Real damping = before.damping, largest_kinetic = before.kinetic;
  for (int s = 0; s < 200; ++s) {
    sim.step();
    CHECK(sim.energy().damping >= damping - 1e-12 * before.work_in());  // damping never gives energy back
    damping = sim.energy().damping;
    largest_kinetic = std::max(largest_kinetic, sim.energy().kinetic);
  }
  CHECK(largest_kinetic <= before.kinetic + before.contact + 1e-9);  // the particles' motion only slows
  CHECK(sim.energy().balance_error() < 1e-2);
}

TEST_CASE("a model whose every element is deleted stops cleanly: status nothing_left, finite outputs",
          "[unit][hostile][cli]") {
  test::TempDir dir("nothing-left");
  dir.write("square.geo", square_geo);
  // an initial stress beyond the strength: every element yields at once, reaches its limit and is deleted
  const auto scene = dir.write("scene.toml", square_scene("shear_strain_limit = 1e-7\ntensile_strain_limit = 1e-7",
                                                          "[[initial_stress]]\ngroup = \"rock\"\nstress = { xx = -2e5, yy = 1e4 }\n"
                                                          "[conversion]\nrule = \"delete\"\n"));
  const auto r = test::run_femdem("run " + quoted(scene) + " --out " + quoted(dir.path() / "out") + " --quiet");
  CHECK(r.status == 0);
  CHECK_THAT(r.output, Contains("nothing is left to simulate after step 1"));
  const std::string summary = test::read_text(dir.path() / "out" / "summary.json");
  CHECK_THAT(summary, Contains("\"status\": \"nothing_left\""));
  CHECK(test::json_number(summary, "steps") == 1);
  CHECK(test::json_number(summary, "n_elements_deleted") == 68);
  CHECK(std::isfinite(test::json_number(summary, "time")));
  CHECK(all_finite(summary));
  CHECK(all_finite(test::read_text(dir.path() / "out" / "history.csv")));
  // and the library: nothing_left(), a step refused with the reason
  using Sim = Simulator<2, MohrCoulombSoftening, NoContact, DeleteElement>;
  Sim sim(structured_rectangle(Vec<2>(0.1, 0.1), 2, 2, CellShape::triangle), {.plane = Plane::strain});
  sim.set_material("body", MohrCoulombSoftening(test::seed_rock()));
  sim.prepare();
  std::vector<ElementId> all;
  for (Index e = 0; e < sim.mesh().n_elements(); ++e) all.push_back(ElementId(e));
  sim.convert_elements(all);
  CHECK(sim.nothing_left());
  CHECK(std::isfinite(sim.time_step()));
  CHECK_THROWS_WITH(sim.step(), Contains("nothing is left to simulate"));
}

TEST_CASE("empty and absurd models are refused by check and run, naming the key", "[unit][hostile][cli]") {
  test::TempDir dir("absurd");
  dir.write("square.geo", square_geo);
  SECTION("a particle file with a header only, and no mesh") {
    dir.write("none.csv", "x,y,radius\n");
    const auto scene = dir.write("scene.toml", "[model]\ndimension = 2\n[[particles]]\nfile = \"none.csv\"\ndensity = 2000.0\n"
                                               "[contact]\nnormal_stiffness = 1e9\n[time]\nend_time = 1e-3\n");
    for (const char* cmd : {"check ", "run "}) {
      const auto r = test::run_femdem(cmd + quoted(scene));
      CHECK(r.status == 1);
      CHECK_THAT(r.output, Contains("none.csv") && Contains("a header row but no particles"));
    }
  }
  SECTION("densities and moduli beyond any solid") {
    struct Case {
      const char* key;
      const char* value;
      const char* message;
    };
    for (const Case& c : {Case{"density", "1e308", "density"}, Case{"density", "1e-300", "density"},
                          Case{"young_modulus", "1e308", "young_modulus"}, Case{"young_modulus", "1e-300", "young_modulus"},
                          Case{"density", "1e12", "P-wave speed"}}) {
      std::string s = square_scene("shear_strain_limit = 1e-3\ntensile_strain_limit = 1e-3", "");
      const std::string from = std::string(c.key) + (std::string(c.key) == "density" ? " = 2700.0" : " = 30e9");
      std::string to = std::string(c.key) + " = " + c.value;
      if (std::string(c.message) == "P-wave speed") s.replace(s.find("young_modulus = 30e9"), 20, "young_modulus = 1.0");
      s.replace(s.find(from), from.size(), to);
      const auto r = test::run_femdem("check " + quoted(dir.write("scene.toml", s)));
      INFO(c.key << " = " << c.value << ": " << r.output);
      CHECK(r.status == 1);
      CHECK_THAT(r.output, Contains("scene.toml:") && Contains(c.message) && Contains("Fix:"));
    }
  }
  SECTION("a contact stiffness beyond any contact") {
    const auto r = test::run_femdem("check " + quoted(dir.write("scene.toml", square_scene(
        "shear_strain_limit = 1e-3\ntensile_strain_limit = 1e-3",
        "[conversion]\nrule = \"inscribed-particle\"\n[contact]\nnormal_stiffness = 1e30\n"))));
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Contains("normal_stiffness") && Contains("1e+30"));
  }
}

TEST_CASE("two [[material]] tables for one group are refused, naming both lines", "[unit][hostile][cli]") {
  test::TempDir dir("two-materials");
  dir.write("square.geo", square_geo);
  const std::string s = square_scene("shear_strain_limit = 1e-3\ntensile_strain_limit = 1e-3",
                                     "[[material]]\ngroup = \"rock\"\ndensity = 2000.0\nyoung_modulus = 1e9\npoisson_ratio = 0.2\n");
  const auto r = test::run_femdem("check " + quoted(dir.write("scene.toml", s)));
  CHECK(r.status == 1);
  auto line_of = [&](std::size_t at) { return 1 + std::count(s.begin(), s.begin() + std::ptrdiff_t(at), '\n'); };
  const auto first = s.find("group = \"rock\""), second = s.find("group = \"rock\"", first + 1);
  CHECK_THAT(r.output, Contains(fmt::format("scene.toml:{}", line_of(second))) &&
                           Contains(fmt::format("group 'rock' is given a material a second time (the first at line {})", line_of(first))));
}

TEST_CASE("particles that start overlapping are reported, and refused beyond 5 % unless the scene allows it",
          "[unit][hostile][cli]") {
  test::TempDir dir("overlap");
  const std::string contact = "[contact]\nnormal_stiffness = 2e9\nshear_stiffness = 0.83e9\nfriction_angle = 26.0\n";
  SECTION("three particles 0.1 mm apart (r = 1 cm)") {
    dir.write("three.csv", "x,y,radius\n0.0,0.0,0.01\n0.0001,0.0,0.01\n0.0002,0.0,0.01\n");
    const std::string s = "[model]\ndimension = 2\nthickness = 0.05\n[[particles]]\nfile = \"three.csv\"\ndensity = 2000.0\n" + contact +
                          "[time]\nend_time = 1e-3\n";
    for (const char* cmd : {"check ", "run "}) {
      const auto r = test::run_femdem(cmd + quoted(dir.write("scene.toml", s)));
      CHECK(r.status == 1);
      CHECK_THAT(r.output, Contains("scene.toml:7") && Contains("3 contacts start overlapping") &&
                               Contains("particles 0 at (0, 0) and 1 at (0.0001, 0) by 0.0199 m (199 % of the smaller radius)") &&
                               Contains("allow_initial_overlap = true"));
    }
    // allowed: the springs throw them apart; the run is stable and balanced at the automatic step
    const auto allowed = dir.write("allowed.toml", s + "\n");
    std::string text = test::read_text(allowed);
    text.replace(text.find("[contact]\n"), 10, "[contact]\nallow_initial_overlap = true\n");
    std::ofstream(allowed) << text;
    const auto c = test::run_femdem("check " + quoted(allowed));
    CHECK(c.status == 0);
    CHECK_THAT(c.output, Contains("overlap    3 contacts start overlapping"));
    const auto r = test::run_femdem("run " + quoted(allowed) + " --quiet --out " + quoted(dir.path() / "allowed"));
    CHECK(r.status == 0);
    // springs compressed to 199 % throw the three apart within a few steps: the ledger's half-step
    // measure is exact for a spring of fixed normal; here 1.4 %, far below the alarm's 0.1
    CHECK(test::json_number(test::read_text(dir.path() / "allowed" / "summary.json"), "balance_error") < 0.03);
  }
  SECTION("a disk started 1e-4 m into a block face: reported, and the run is stable") {
    dir.write("block.geo", R"(
Point(1) = {0, 0, 0, 0.02}; Point(2) = {0.1, 0, 0, 0.02}; Point(3) = {0.1, 0.05, 0, 0.02}; Point(4) = {0, 0.05, 0, 0.02};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Physical Surface("block") = {1}; Physical Curve("bottom") = {1};
)");
    dir.write("disk.csv", "x,y,radius\n0.05,0.0599,0.01\n");
    const std::string s = "[model]\ndimension = 2\nthickness = 0.05\n[mesh]\nfile = \"block.geo\"\n[[material]]\ngroup = \"block\"\n"
                          "density = 2000.0\nyoung_modulus = 1e8\npoisson_ratio = 0.3\n[[boundary]]\ngroup = \"bottom\"\n"
                          "fix = [\"x\", \"y\"]\n[[particles]]\nfile = \"disk.csv\"\ndensity = 2000.0\n" + contact +
                          "[time]\nend_time = 2e-3\n";
    const auto scene = dir.write("scene.toml", s);
    const auto c = test::run_femdem("check " + quoted(scene));
    CHECK(c.status == 0);
    CHECK_THAT(c.output, Contains("1 contact starts overlapping") && Contains("particle 0 at (0.05, 0.0599) and a face of the block") &&
                             Contains("(1 % of the particle's radius)"));
    const auto r = test::run_femdem("run " + quoted(scene) + " --quiet --out " + quoted(dir.path() / "out"));
    CHECK(r.status == 0);
    CHECK(test::json_number(test::read_text(dir.path() / "out" / "summary.json"), "balance_error") < 1e-3);
  }
}

TEST_CASE("a run starts from a clean folder, and TERM or INT leave an interrupted summary", "[unit][hostile][cli]") {
  test::TempDir dir("stale");
  dir.write("square.geo", square_geo);
  const std::string elastic = square_scene("shear_strain_limit = 1e-3\ntensile_strain_limit = 1e-3",
                                           "[[boundary]]\ngroup = \"bottom\"\nfix = [\"x\", \"y\"]\n[[boundary]]\ngroup = \"top\"\n"
                                           "velocity = { y = -0.01 }\n[damping]\ntype = \"local\"\n");
  const auto out = dir.path() / "out";
  SECTION("the previous run's files are removed first") {
    std::filesystem::create_directories(out / "vtk");
    std::ofstream(out / "summary.json") << "{ \"status\": \"finished\", \"steps\": 999999 }\n";
    std::ofstream(out / "conversions.csv") << "old\n";
    std::ofstream(out / "vtk" / "blocks_000099.vtu") << "old\n";
    std::ofstream(out / "history.csv.tmp4242") << "torn\n";  // what a KILL leaves
    std::ofstream(out / "notes.txt") << "the user's\n";
    const auto r = test::run_femdem("run " + quoted(dir.write("scene.toml", elastic)) + " --quiet --out " + quoted(out));
    CHECK(r.status == 0);
    CHECK(test::json_number(test::read_text(out / "summary.json"), "steps") < 999999);
    CHECK_FALSE(std::filesystem::exists(out / "vtk" / "blocks_000099.vtu"));
    CHECK_FALSE(std::filesystem::exists(out / "history.csv.tmp4242"));
    CHECK_FALSE(std::filesystem::exists(out / "conversions.csv"));
    CHECK(std::filesystem::exists(out / "notes.txt"));  // not femdem's: left alone
    CHECK(std::filesystem::exists(out / "vtk" / "blocks_000000.vtu"));
  }
  SECTION("TERM and INT stop the run after a step, with an interrupted summary") {
    const auto scene = dir.write("long.toml", square_scene("shear_strain_limit = 1e-3\ntensile_strain_limit = 1e-3",
                                                           "[[boundary]]\ngroup = \"bottom\"\nfix = [\"x\", \"y\"]\n",
                                                           "end_time = 100.0"));
    for (const auto& [signal, code] : {std::pair<std::string, int>{"TERM", 143}, {"INT", 130}}) {
      std::ofstream(out / "summary.json") << "{ \"status\": \"finished\" }\n";
      const auto r = test::run_command("timeout --preserve-status -s " + signal + " 1.5 '" + FEMDEM_EXECUTABLE + "' run " + quoted(scene) +
                                       " --quiet --out " + quoted(out));
      CHECK(r.status == code);
      const std::string summary = test::read_text(out / "summary.json");
      CHECK_THAT(summary, Contains("\"status\": \"interrupted\"") && Contains("stopped by signal"));
      CHECK(test::json_number(summary, "steps") > 0);
      CHECK(all_finite(summary));
      const auto history = test::read_csv_columns(out / "history.csv");
      CHECK(history.at("step").back() <= test::json_number(summary, "steps"));
      for (const auto& f : std::filesystem::directory_iterator(out))
        CHECK(f.path().string().find(".tmp") == std::string::npos);
    }
  }
}

TEST_CASE("inputs that are not files are refused at once", "[unit][hostile][cli]") {
  test::TempDir dir("not-files");
  const auto started = std::chrono::steady_clock::now();
  auto r = test::run_femdem("run /dev/urandom");
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Contains("/dev/urandom: is not a regular file"));
  r = test::run_femdem("run " + quoted(dir.path()));
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Contains("is a directory, not a scene file"));
  dir.write("square.geo", square_geo);
  const auto scene = dir.write("scene.toml", square_scene("shear_strain_limit = 1e-3\ntensile_strain_limit = 1e-3", ""));
  r = test::run_femdem("run " + quoted(scene) + " --out \"\"");
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Contains("--out \"\" names no directory"));
  std::filesystem::create_directories(dir.path() / "mesh.msh");
  std::string s = test::read_text(scene);
  s.replace(s.find("square.geo"), 10, "mesh.msh");
  r = test::run_femdem("check " + quoted(dir.write("dir_mesh.toml", s)));
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Contains("mesh.msh: is a directory, not a mesh file"));
  r = test::run_femdem("check " + quoted(dir.write("zero.toml", "[model]\ndimension = 2\n[[particles]]\nfile = \"/dev/zero\"\n"
                                                                 "density = 2000.0\n[contact]\nnormal_stiffness = 1e9\n"
                                                                 "[time]\nend_time = 1e-3\n")));
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Contains("/dev/zero: is not a regular file") && Contains("particle file"));
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() < 60);  // no hang
}

TEST_CASE("messages name what sets the step, and an output that fails after the start exits 3", "[unit][hostile][cli]") {
  test::TempDir dir("messages");
  dir.write("two.csv", "x,y,radius\n0.0,0.0,0.01\n0.0201,0.0,0.01\n");
  const auto scene = dir.write("scene.toml", "[model]\ndimension = 2\nthickness = 0.05\n[[particles]]\nfile = \"two.csv\"\n"
                                             "density = 2000.0\n[contact]\nnormal_stiffness = 2e9\n[time]\nend_time = 1e-3\n");
  auto r = test::run_femdem("check " + quoted(scene));
  CHECK(r.status == 0);
  CHECK_THAT(r.output, Contains("(set by the contacts of particle 0 (radius 0.01 m"));
  CHECK_THAT(r.output, !Contains("set by -"));
  // history.csv cannot be written: a directory stands in its place
  std::filesystem::create_directories(dir.path() / "out" / "history.csv");
  r = test::run_femdem("run " + quoted(scene) + " --quiet --out " + quoted(dir.path() / "out"));
  CHECK(r.status == 3);
  CHECK_THAT(r.output, Contains("output failure") && Contains("history.csv"));
}
