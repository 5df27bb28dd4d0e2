// The femdem command: exit codes, messages and outputs of the scene-format contract.
#include "support.hpp"
#include "support_rock.hpp"

#include <fmt/format.h>

#include <algorithm>

using namespace femdem;
using Catch::Matchers::Contains;

namespace {
const char* plate_geo = R"(
Point(1) = {0, 0, 0, 0.05}; Point(2) = {0.1, 0, 0, 0.05}; Point(3) = {0.1, 0.2, 0, 0.05}; Point(4) = {0, 0.2, 0, 0.05};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Physical Surface("rock") = {1}; Physical Curve("bottom") = {1}; Physical Curve("top") = {3};
)";

std::string plate_scene(const std::string& extra_material = "", const std::string& time = "end_time = 2e-4") {
  return fmt::format(R"([model]
dimension = 2
plane = "strain"

[mesh]
file = "plate.geo"

[[material]]
group = "rock"
density = 2700.0
young_modulus = 30e9
poisson_ratio = 0.25
{}
[[boundary]]
group = "bottom"
fix = ["x", "y"]

[[boundary]]
group = "top"
velocity = {{ y = -0.05 }}
ramp_time = 5e-5

[damping]
type = "local"

[time]
{}

[output]
vtk_interval = 1e-4

[[probe]]
name = "top_force_y"
group = "top"
quantity = "reaction_y"
)",
                     extra_material, time);
}
}  // namespace

TEST_CASE("femdem --version and usage errors", "[unit][cli]") {
  auto r = test::run_femdem("--version");
  CHECK(r.status == 0);
  CHECK_THAT(r.output, Contains("femdem 0.1"));
  r = test::run_femdem("frobnicate");
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Contains("unknown command 'frobnicate'") && Contains("usage:"));
  r = test::run_femdem("run");
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Contains("run needs a scene file"));
  r = test::run_femdem("run /nonexistent.toml");
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Contains("cannot open the scene file"));
  // a mistyped option: the fix names the option meant (by its beginning, or the nearest spelling)
  for (const auto& [typed, meant] : std::vector<std::pair<std::string, std::string>>{
           {"--output", "--out"}, {"--thread", "--threads"}, {"--quite", "--quiet"}, {"--restrat", "--restart"}}) {
    r = test::run_femdem("run scene.toml " + typed + " x");
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Contains("unknown option '" + typed + "'") && Contains("did you mean " + meant + "?") && Contains("usage:"));
  }
  // --threads takes a whole positive integer, not its first digits
  for (const char* threads : {"2x", "1e3", "0", "-2", "", "99999999999", "two"}) {
    r = test::run_femdem(std::string("run scene.toml --threads '") + threads + "'");
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Contains(std::string("--threads ") + threads + " is not a positive integer"));
  }
  r = test::run_femdem("run scene.toml --frobnicate");
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Contains("unknown option '--frobnicate'") && !Contains("did you mean") && Contains("the options are:\nusage:"));
  for (const char* help : {"--help", "run --help", "check scene.toml -h"}) {
    r = test::run_femdem(help);
    CHECK(r.status == 0);
    CHECK_THAT(r.output, Contains("usage: femdem run SCENE.toml") && !Contains("error"));
  }
}

TEST_CASE("femdem check accepts every example scene", "[unit][cli]") {
  int n = 0;
  for (const auto& dir : std::filesystem::directory_iterator(test::source_dir / "examples")) {
    if (!dir.is_directory()) continue;  // examples/outputs.py, the scripts' shared readers
    for (const auto& f : std::filesystem::directory_iterator(dir.path()))
      if (f.path().extension() == ".toml") {
        const auto r = test::run_femdem("check '" + f.path().string() + "'");
        INFO(f.path() << "\n" << r.output);
        CHECK(r.status == 0);
        CHECK_THAT(r.output, Contains("stable Δt") && Contains("OK"));
        ++n;
      }
  }
  CHECK(n >= 1);
}

TEST_CASE("femdem run writes the contract's outputs and exits 0", "[unit][cli]") {
  test::TempDir dir("run");
  dir.write("plate.geo", plate_geo);
  const auto scene = dir.write("scene.toml", plate_scene());
  const auto r = test::run_femdem("run '" + scene.string() + "' --out '" + (dir.path() / "res").string() + "' --quiet");
  INFO(r.output);
  REQUIRE(r.status == 0);
  for (const char* f : {"summary.json", "history.csv", "blocks.pvd", "vtk/blocks_000000.vtu", "vtk/blocks_000002.vtu"})
    CHECK(std::filesystem::exists(dir.path() / "res" / f));
  // summary.json: every key of the contract, read by Python's json module
  const auto py = dir.write("keys.py", fmt::format(R"(import json
s = json.load(open('{}'))
keys = ["status", "message", "steps", "time", "wall_seconds", "dt", "n_nodes", "n_elements", "n_elements_deleted",
        "n_particles", "n_contacts", "element_steps_per_second", "energy", "probes"]
energy = ["external_work", "kinetic", "strain", "plastic", "damping", "contact", "friction", "conversion", "balance_error"]
missing = [k for k in keys if k not in s] + [k for k in energy if k not in s["energy"]]
print(s["status"], len(missing), s["probes"]["top_force_y"] < 0, s["energy"]["balance_error"] < 1e-3, s["time"] >= 2e-4 * (1 - 1e-9))
)",
                                                        (dir.path() / "res/summary.json").string()));
  const auto p = test::run_command(std::string(FEMDEM_SYSTEM_PYTHON) + " '" + py.string() + "'");
  INFO(p.output);
  CHECK(p.status == 0);
  CHECK_THAT(p.output, Contains("finished 0 True True True"));
}

TEST_CASE("bad scene input exits 1 with the file, line and fix, computing nothing", "[unit][cli][errors]") {
  test::TempDir dir("bad");
  dir.write("plate.geo", plate_geo);
  SECTION("a physical group named in the scene but absent from the mesh") {
    std::string s = plate_scene();
    s.replace(s.find("group = \"top\""), 13, "group = \"lid\"");
    const auto scene = dir.write("scene.toml", s);
    const auto r = test::run_femdem("run '" + scene.string() + "'");
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Contains("scene.toml:19") && Contains("no group named 'lid'") && Contains("'top'"));
    CHECK(!std::filesystem::exists(dir.path() / "out" / "summary.json"));
  }
  SECTION("a particle file with a bad row") {
    dir.write("grains.csv", "x,y,radius\n0.05,0.3,0.01\n0.05,0.35\n");
    const auto scene = dir.write("scene.toml", plate_scene() + "\n[[particles]]\nfile = \"grains.csv\"\ndensity = 2000.0\n");
    const auto r = test::run_femdem("check '" + scene.string() + "'");
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Contains("grains.csv:3:") && Contains("the row has 2 fields"));
  }
  SECTION("a negative modulus") {
    std::string s = plate_scene();
    s.replace(s.find("young_modulus = 30e9"), 20, "young_modulus = -30e9");
    const auto r = test::run_femdem("check '" + dir.write("scene.toml", s).string() + "'");
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Contains("scene.toml:11:") && Contains("young_modulus: must be positive"));
  }
  SECTION("a rule that makes particles without a [contact] table") {
    const auto r = test::run_femdem("check '" + dir.write("scene.toml", plate_scene() + "\n[conversion]\nrule = \"inscribed-particle\"\n").string() + "'");
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Contains("scene.toml") && Contains("makes particles") && Contains("add [contact]"));
  }
  SECTION("a [[crack]] that does not follow element edges") {
    const std::string s = plate_scene() + "\n[[crack]]\nfrom = [0.0, 0.1037]\nto = [0.05, 0.1037]\n";
    const int line = int(std::count(s.begin(), s.begin() + std::ptrdiff_t(s.find("[[crack]]")), '\n')) + 1;
    const auto r = test::run_femdem("check '" + dir.write("scene.toml", s).string() + "'");
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Contains(fmt::format("scene.toml:{}", line)) && Contains("cover 0 m of its 0.05 m") &&
                             Contains("In Surface"));
  }
  SECTION("a mesh file that does not exist") {
    std::string s = plate_scene();
    s.replace(s.find("plate.geo"), 9, "missing.msh");
    const auto r = test::run_femdem("check '" + dir.write("scene.toml", s).string() + "'");
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Contains("missing.msh") && Contains("cannot open the mesh file"));
  }
}

TEST_CASE("femdem check: [conversion] release_time reaches the model", "[unit][cli]") {
  test::TempDir dir("release");
  dir.write("plate.geo", plate_geo);
  const std::string rock = "model = \"mohr-coulomb-softening\"\ncohesion = 3e6\ntensile_strength = 1e6\nfriction_angle = 40.0\n"
                           "dilation_angle = 10.0\nshear_strain_limit = 0.01\ntensile_strain_limit = 0.001\n";
  const auto released = test::run_femdem(
      "check '" + dir.write("released.toml", plate_scene(rock) + "\n[conversion]\nrule = \"delete\"\nrelease_time = 1e-4\n").string() + "'");
  CHECK(released.status == 0);
  CHECK_THAT(released.output, Contains("conversion delete, a converted element's forces fall to zero over 0.0001 s"));
  const auto at_once =
      test::run_femdem("check '" + dir.write("at_once.toml", plate_scene(rock) + "\n[conversion]\nrule = \"delete\"\n").string() + "'");
  CHECK(at_once.status == 0);
  CHECK_THAT(at_once.output, Contains("conversion delete, a converted element's forces vanish at once"));
}

TEST_CASE("femdem check: a heterogeneous rock's strength factors reach the elements", "[unit][cli]") {
  test::TempDir dir("heterogeneous");
  dir.write("plate.geo", plate_geo);
  const std::string rock = "model = \"mohr-coulomb-softening\"\ncohesion = 3e6\ntensile_strength = 1e6\nfriction_angle = 40.0\n"
                           "shear_strain_limit = 0.01\ntensile_strain_limit = 0.001\nstrength_weibull_modulus = 4\nstrength_seed = 5\n";
  const auto r = test::run_femdem("check '" + dir.write("scene.toml", plate_scene(rock)).string() + "'");
  INFO(r.output);
  REQUIRE(r.status == 0);
  // the factors the driver reads back from the elements' states are the material's draws for
  // the element indices 0 .. n-1 (the plate is one group)
  const auto at = r.output.find(" elements (");
  REQUIRE(at != std::string::npos);
  const Index n = Index(std::stol(r.output.substr(r.output.rfind(' ', at - 1) + 1)));
  MohrCoulombSoftening::Parameters p = test::seed_rock();
  p.strength_weibull_modulus = 4;
  p.strength_seed = 5;
  const MohrCoulombSoftening m(p);
  Real lo = infinity, hi = 0, sum = 0;
  for (Index e = 0; e < n; ++e) {
    const Real w = Real(float(m.strength_factor(e)));
    lo = std::min(lo, w), hi = std::max(hi, w), sum += w;
  }
  CHECK(lo < 0.9);  // a plate of a few dozen elements already scatters
  CHECK_THAT(r.output, Contains(fmt::format("strength   rock: Weibull modulus 4, seed 5: factors {:.3f} to {:.3f}, mean {:.4f} over {} elements",
                                            lo, hi, sum / Real(n), n)));
}

TEST_CASE("a fixed step above the stable bound stops the run with exit 2 and a failed summary", "[unit][cli]") {
  test::TempDir dir("unstable");
  dir.write("plate.geo", plate_geo);
  const auto scene = dir.write("scene.toml", plate_scene("", "end_time = 2e-4\ndt = 1e-5"));
  const auto r = test::run_femdem("run '" + scene.string() + "' --quiet");
  CHECK(r.status == 2);
  CHECK_THAT(r.output, Contains("exceeds the stable step bound") && Contains("dt = \"auto\""));
  const std::string summary = test::read_text(dir.path() / "out" / "summary.json");
  CHECK_THAT(summary, Contains("\"status\": \"failed\"") && Contains("exceeds the stable step bound"));
}

TEST_CASE("femdem run: a particle settles on a [[wall]], and a bad wall is refused with its line", "[unit][cli]") {
  test::TempDir dir("wall");
  dir.write("grain.csv", "x,y,radius\n0.0,0.02,0.01\n");
  const std::string scene = test::grain_on_wall_scene("end_time = 0.2\n\n[output]\nhistory_interval = 0.01\n");
  SECTION("runs, and ends at rest on the wall with one contact") {
    const auto r = test::run_femdem("run '" + dir.write("scene.toml", scene).string() + "' --quiet");
    INFO(r.output);
    REQUIRE(r.status == 0);
    const std::string summary = test::read_text(dir.path() / "out" / "summary.json");
    CHECK_THAT(summary, Contains("\"n_contacts\": 1") && Contains("\"n_particles\": 1"));
  }
  SECTION("a zero normal") {
    std::string s = scene;
    s.replace(s.find("normal = [0.0, 1.0]"), 19, "normal = [0.0, 0.0]");
    const auto r = test::run_femdem("check '" + dir.write("scene.toml", s).string() + "'");
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Contains("scene.toml:12") && Contains("normal") && Contains("non-zero"));
  }
}

TEST_CASE("femdem run: a [[crack]] across the plate carries the load through face contact", "[unit][cli][face_contact]") {
  // the plate cut at mid-height from side to side: two blocks. With [contact] their faces touch
  // (face contact, on by default with cracks) and the bottom block carries the top's load as the
  // uncut plate does; without it the top block moves down freely and a warning says why
  test::TempDir dir("crack_contact");
  dir.write("plate.geo", R"(
Point(1) = {0, 0, 0, 0.025}; Point(2) = {0.1, 0, 0, 0.025}; Point(3) = {0.1, 0.2, 0, 0.025}; Point(4) = {0, 0.2, 0, 0.025};
Point(5) = {0, 0.1, 0, 0.025}; Point(6) = {0.1, 0.1, 0, 0.025};
Line(1) = {1, 2}; Line(2) = {2, 6}; Line(3) = {6, 3}; Line(4) = {3, 4}; Line(5) = {4, 5}; Line(6) = {5, 1};
Line(7) = {5, 6};
Curve Loop(1) = {1, 2, 3, 4, 5, 6}; Plane Surface(1) = {1}; Line{7} In Surface{1};
Physical Surface("rock") = {1}; Physical Curve("bottom") = {1}; Physical Curve("top") = {4};
)");
  const std::string crack = "\n[[crack]]\nfrom = [0.0, 0.1]\nto = [0.1, 0.1]\n";
  const std::string contact = "\n[contact]\nnormal_stiffness = 1e13\nshear_stiffness = 4e12\nfriction_angle = 30.0\n";
  auto run = [&](const std::string& name, const std::string& extra) {
    const auto scene = dir.write(name + ".toml", plate_scene("", "end_time = 3e-4") + extra);
    const auto r = test::run_femdem("run '" + scene.string() + "' --out '" + (dir.path() / name).string() + "' --quiet");
    INFO(r.output);
    REQUIRE(r.status == 0);
    return std::pair{test::read_text(dir.path() / name / "summary.json"), r.output};
  };
  const auto [whole, whole_err] = run("whole", "");
  const auto [closed, closed_err] = run("closed", crack + contact);
  const auto [open, open_err] = run("open", crack);
  const double f_whole = test::json_number(whole, "top_force_y"), f_closed = test::json_number(closed, "top_force_y");
  CHECK(f_whole < -1e4);
  CHECK(f_closed == Approx(f_whole).epsilon(0.05));
  CHECK_THAT(closed, Contains("\"face_contact\": true"));
  CHECK(test::json_number(closed, "n_face_contacts") > 4);
  // without contact the top force only drives the free upper block (a quarter of the load by then)
  CHECK(std::abs(test::json_number(open, "top_force_y")) < 0.5 * std::abs(f_whole));
  CHECK_THAT(open, Contains("\"face_contact\": false") && Contains("do not touch each other"));
  CHECK_THAT(open_err, Contains("warning") && Contains("add [contact]"));
  CHECK(test::json_number(closed, "balance_error") < 1e-2);
  const auto check = test::run_femdem("check '" + (dir.path() / "closed.toml").string() + "'");
  CHECK(check.status == 0);
  CHECK_THAT(check.output, Contains("faces touch each other (face contact)"));
}
