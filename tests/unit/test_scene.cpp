// Scene files: the contract's keys parse; misspelt keys, wrong types and bad values are
// rejected with the file, the line and a fix.
#include "femdem/core/error.hpp"
#include "femdem/io/particles_csv.hpp"
#include "femdem/io/scene.hpp"

#include "support.hpp"

using namespace femdem;
using Catch::Matchers::Contains;

namespace {
const std::string good = R"([model]
dimension = 2
plane = "strain"
thickness = 1.0
gravity = [0.0, -9.81]

[mesh]
file = "sample.msh"

[[material]]
group = "rock"
model = "linear-elastic"
density = 2700.0
young_modulus = 30e9
poisson_ratio = 0.25

[[boundary]]
group = "bottom"
fix = ["y"]

[[boundary]]
group = "top"
velocity = { y = -0.05 }
ramp_time = 1e-4

[[boundary]]
group = "left"
traction = [1e6, 0.0]

[[boundary]]
group = "right"
pressure = 2e5

[contact]
normal_stiffness = 2e9
shear_stiffness = 0.83e9
friction_angle = 26.0
cohesion = 0.0
tensile_strength = 0.0
damping_ratio = 0.0

[conversion]
rule = "inscribed-particle"

[damping]
type = "local"
alpha = 0.8

[time]
end_time = 0.004
dt = "auto"
safety = 0.5

[output]
directory = "out"
vtk_interval = 1e-4
history_interval = 1e-6

[[probe]]
name = "top_force_y"
group = "top"
quantity = "reaction_y"
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  REQUIRE(p != std::string::npos);
  return s.replace(p, from.size(), to);
}
}  // namespace

TEST_CASE("the scene-format contract's example parses into the values it states", "[unit][scene]") {
  const io::Scene sc = io::parse_scene(good, "/data/case/scene.toml");
  CHECK(sc.dimension == 2);
  CHECK(sc.plane == Plane::strain);
  CHECK(sc.gravity[1] == -9.81);
  CHECK(sc.mesh_file->string() == "/data/case/sample.msh");
  REQUIRE(sc.materials.size() == 1);
  CHECK(sc.materials[0].parameters.young_modulus == 30e9);
  CHECK(sc.materials[0].line == 11);  // the line of its group key
  REQUIRE(sc.boundaries.size() == 4);
  CHECK(sc.boundaries[0].fix == std::vector<int>{1});
  CHECK(*sc.boundaries[1].velocity[1] == -0.05);
  CHECK(!sc.boundaries[1].velocity[0]);
  CHECK(sc.boundaries[1].ramp_time == 1e-4);
  CHECK((*sc.boundaries[2].traction)[0] == 1e6);
  CHECK(*sc.boundaries[3].pressure == 2e5);
  CHECK(sc.contact->law.shear_stiffness == 0.83e9);
  CHECK(sc.conversion_rule == "inscribed-particle");
  CHECK(sc.damping == "local");
  CHECK(*sc.end_time == 0.004);
  CHECK(!sc.dt);
  CHECK(sc.output_directory.string() == "/data/case/out");
  CHECK(sc.probes.at(0).quantity == "reaction_y");
}

TEST_CASE("an unknown scene key is reported with its line and the nearest known key", "[unit][scene][errors]") {
  const auto bad = replace(good, "young_modulus = 30e9", "youngs_modulus = 30e9");
  REQUIRE_THROWS_AS(io::parse_scene(bad, "scene.toml"), InputError);
  REQUIRE_THROWS_WITH(io::parse_scene(bad, "scene.toml"),
                      Contains("scene.toml:14:") && Contains("unknown key 'youngs_modulus' in [[material]]") &&
                          Contains("did you mean 'young_modulus'?"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(good, "[damping]", "[dampening]"), "scene.toml"),
                      Contains("unknown key 'dampening' in the scene") && Contains("did you mean 'damping'?"));
}

TEST_CASE("a scene value of the wrong type is reported with its line", "[unit][scene][errors]") {
  REQUIRE_THROWS_WITH(io::parse_scene(replace(good, "density = 2700.0", "density = \"2700\""), "scene.toml"),
                      Contains("scene.toml:13:") && Contains("[[material]] density: must be a number, not a string"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(good, "fix = [\"y\"]", "fix = \"y\""), "scene.toml"),
                      Contains("scene.toml:19:") && Contains("fix: must be an array"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(good, "gravity = [0.0, -9.81]", "gravity = [0.0, -9.81, 0.0]"), "scene.toml"),
                      Contains("scene.toml:5:") && Contains("must have 2 components"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(good, "dimension = 2", "dimension = 2.5"), "scene.toml"),
                      Contains("dimension: must be an integer"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(good, "end_time = 0.004", "end_time = 0.004\nsteps = 10"), "scene.toml"),
                      Contains("exactly one of end_time and steps"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(good, "[model]", "model]"), "scene.toml"),
                      Contains("scene.toml:1:") && Contains("not valid TOML"));
}

TEST_CASE("[conversion] release_time: seconds, 0 by default, not negative", "[unit][scene][errors]") {
  CHECK(io::parse_scene(good, "scene.toml").release_time == 0);
  const std::string released = replace(good, "rule = \"inscribed-particle\"", "rule = \"inscribed-particle\"\nrelease_time = 2e-4");
  CHECK(io::parse_scene(released, "scene.toml").release_time == 2e-4);
  REQUIRE_THROWS_WITH(io::parse_scene(replace(released, "release_time = 2e-4", "release_time = -1.0"), "scene.toml"),
                      Contains("scene.toml:44:") && Contains("release_time: must not be negative"));
  // kept (and unused) when the rule converts nothing, so that switching the rule is one line
  CHECK(io::parse_scene(replace(released, "rule = \"inscribed-particle\"", "rule = \"none\""), "scene.toml").release_time == 2e-4);
}

TEST_CASE("[[material]] strength_weibull_modulus and strength_seed: heterogeneity, checked", "[unit][scene][errors]") {
  const std::string mc = replace(good, "model = \"linear-elastic\"",
                                 "model = \"mohr-coulomb-softening\"\ncohesion = 3e6\ntensile_strength = 1e6\n"
                                 "friction_angle = 40.0\nshear_strain_limit = 0.01\ntensile_strain_limit = 0.001");
  const auto uniform = io::parse_scene(mc, "scene.toml").materials.at(0);
  CHECK(uniform.parameters.strength_weibull_modulus == 0);
  CHECK(uniform.parameters.strength_seed == 1);
  const std::string het = replace(mc, "tensile_strain_limit = 0.001", "tensile_strain_limit = 0.001\nstrength_weibull_modulus = 4\nstrength_seed = 12");
  const auto m = io::parse_scene(het, "scene.toml").materials.at(0);
  CHECK(m.parameters.strength_weibull_modulus == 4);
  CHECK(m.parameters.strength_seed == 12);
  REQUIRE_THROWS_WITH(io::parse_scene(replace(het, "strength_weibull_modulus = 4", "strength_weibull_modulus = 0.5"), "scene.toml"),
                      Contains("scene.toml:18:") && Contains("strength_weibull_modulus: must be 0 (a uniform material) or at least 1"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(het, "strength_seed = 12", "strength_seed = -3"), "scene.toml"),
                      Contains("scene.toml:19:") && Contains("strength_seed: must not be negative"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(het, "strength_weibull_modulus = 4\n", ""), "scene.toml"),
                      Contains("strength_seed: draws nothing without strength_weibull_modulus"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(good, "poisson_ratio = 0.25", "poisson_ratio = 0.25\nstrength_weibull_modulus = 4"), "scene.toml"),
                      Contains("strength_weibull_modulus: belongs to model = \"mohr-coulomb-softening\""));
}

TEST_CASE("negative density or modulus and Poisson's ratio of 0.5 or more are rejected", "[unit][scene][errors]") {
  REQUIRE_THROWS_WITH(io::parse_scene(replace(good, "density = 2700.0", "density = -2700.0"), "scene.toml"),
                      Contains("scene.toml:13:") && Contains("density: must be positive (got -2700)"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(good, "young_modulus = 30e9", "young_modulus = -1"), "scene.toml"),
                      Contains("scene.toml:14:") && Contains("young_modulus: must be positive"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(good, "poisson_ratio = 0.25", "poisson_ratio = 0.5"), "scene.toml"),
                      Contains("scene.toml:15:") && Contains("poisson_ratio: must lie in (-1, 0.5) (got 0.5)") &&
                          Contains("incompressible"));
}

TEST_CASE("a particle file with a bad row is rejected with its line and column", "[unit][scene][errors]") {
  const std::string ok = "x,y,radius\n0.0,0.0,0.01\n0.1,0.0,0.012\n";
  CHECK(io::parse_particles_csv<2>(ok, "p.csv").size() == 2);
  const auto p3 = io::parse_particles_csv<3>("x,y,z,radius,vx,vy,vz\n1,2,3,0.5,0,0,-1\n", "p3.csv");
  CHECK(p3.at(0).velocity[2] == -1.0);
  REQUIRE_THROWS_WITH(io::parse_particles_csv<2>("x,y,radius\n0.0,0.0,0.01\n0.1,abc,0.012\n", "p.csv"),
                      Contains("p.csv:3:") && Contains("column 'y' holds 'abc', which is not a finite number"));
  REQUIRE_THROWS_WITH(io::parse_particles_csv<2>("x,y,radius\n0.0,0.0\n", "p.csv"),
                      Contains("p.csv:2:") && Contains("the row has 2 fields, the header 3"));
  REQUIRE_THROWS_WITH(io::parse_particles_csv<2>("x,y,radius\n0.0,0.0,-0.01\n", "p.csv"),
                      Contains("p.csv:2:") && Contains("the radius must be positive"));
  REQUIRE_THROWS_WITH(io::parse_particles_csv<2>("x,y,r\n", "p.csv"), Contains("unknown column 'r'"));
}

TEST_CASE("[mesh] hexahedra and hourglass: one-point hexahedra by default, checked", "[unit][scene][errors]") {
  const std::string scene3 = "[model]\ndimension = 3\n\n[mesh]\nfile = \"box.msh\"\n\n[[material]]\ngroup = \"rock\"\n"
                             "model = \"linear-elastic\"\ndensity = 2700.0\nyoung_modulus = 30e9\npoisson_ratio = 0.25\n\n"
                             "[time]\nend_time = 1.0\n";
  const io::Scene by_default = io::parse_scene(scene3, "scene.toml");
  CHECK(by_default.hexahedra == HexIntegration::reduced);
  CHECK(by_default.hourglass == default_hourglass_coefficient);
  const io::Scene full = io::parse_scene(replace(scene3, "file = \"box.msh\"", "file = \"box.msh\"\nhexahedra = \"full\"\nhourglass = 0.1"),
                                         "scene.toml");
  CHECK(full.hexahedra == HexIntegration::full);
  CHECK(full.hourglass == 0.1);
  REQUIRE_THROWS_WITH(io::parse_scene(replace(scene3, "file = \"box.msh\"", "file = \"box.msh\"\nhexahedra = \"half\""), "scene.toml"),
                      Contains("scene.toml:6:") && Contains("hexahedra") && Contains("reduced"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(scene3, "file = \"box.msh\"", "file = \"box.msh\"\nhourglass = 0.0"), "scene.toml"),
                      Contains("scene.toml:6:") && Contains("hourglass: must be in (0, 1] (got 0)"));
  REQUIRE_THROWS_WITH(io::parse_scene(replace(good, "file = \"sample.msh\"", "file = \"sample.msh\"\nhexahedra = \"full\""), "scene.toml"),
                      Contains("hexahedra: applies to 3D meshes only"));
}

TEST_CASE("[[crack]] in 3D: a rectangle or a disc by center, normal and size or radius, checked", "[unit][scene][errors]") {
  const std::string scene3 = "[model]\ndimension = 3\n\n[mesh]\nfile = \"box.msh\"\n\n[[material]]\ngroup = \"rock\"\n"
                             "model = \"linear-elastic\"\ndensity = 2700.0\nyoung_modulus = 30e9\npoisson_ratio = 0.25\n\n"
                             "[time]\nend_time = 1.0\n\n[[crack]]\ncenter = [0.5, 0.5, 0.5]\nnormal = [0.0, 0.0, 1.0]\n";
  const io::Scene rectangle = io::parse_scene(scene3 + "size = [0.5, 1.0]\naxis = [0.0, 1.0, 0.0]\n", "scene.toml");
  REQUIRE(rectangle.cracks.size() == 1);
  const io::SceneCrack& c = rectangle.cracks.front();
  CHECK(c.line == 17);
  CHECK(c.center == std::array<Real, 3>{0.5, 0.5, 0.5});
  CHECK(c.normal == std::array<Real, 3>{0, 0, 1});
  CHECK(c.axis == std::array<Real, 3>{0, 1, 0});
  CHECK(c.size == std::array<Real, 2>{0.5, 1.0});
  CHECK(c.radius == 0);
  CHECK(io::parse_scene(scene3 + "radius = 0.25\n", "scene.toml").cracks.front().radius == 0.25);
  const auto refused = [&](const std::string& keys) {
    try {
      (void)io::parse_scene(scene3 + keys, "scene.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(refused("from = [0.0, 0.0, 0.0]\n"), Contains("scene.toml:20:") && Contains("from: is a key of 2D cracks") &&
                                                      Contains("a 3D crack is a plane"));
  CHECK_THAT(refused(""), Contains("needs one of 'size' (a rectangle) and 'radius' (a disc)"));
  CHECK_THAT(refused("size = [1.0, 1.0]\nradius = 1.0\n"), Contains("needs one of 'size'"));
  CHECK_THAT(refused("size = [1.0]\n"), Contains("size: must be an array of 2 numbers"));
  CHECK_THAT(refused("size = [1.0, -1.0]\n"), Contains("size: must hold two positive finite numbers"));
  CHECK_THAT(refused("radius = 0.0\n"), Contains("radius: must be positive (got 0)"));
  CHECK_THAT(refused("radius = 1.0\naxis = [1.0, 0.0, 0.0]\n"), Contains("axis: applies to rectangles only"));
  CHECK_THAT(refused("size = [1.0, 1.0]\naxis = [0.0, 0.0, 2.0]\n"), Contains("axis: must be a non-zero vector not along the normal"));
  CHECK_THROWS_WITH(io::parse_scene(replace(scene3, "normal = [0.0, 0.0, 1.0]", "normal = [0.0, 0.0, 0.0]") + "size = [1.0, 1.0]\n",
                                    "scene.toml"),
                    Contains("scene.toml:19:") && Contains("normal: must be a non-zero vector"));
  // a 2D crack is a segment: the 3D keys are refused there
  CHECK_THAT([&] {
    try {
      (void)io::parse_scene(good + "\n[[crack]]\nfrom = [0.0, 0.1]\nto = [0.02, 0.1]\nradius = 0.1\n", "scene.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  }(), Contains("radius: is a key of 3D cracks") && Contains("a 2D crack is a segment"));
}
