// Parameters declared with their policies (core/parameters.hpp): the scene reader reads each
// declared key into the member it names; a bad value gets the same words from the scene (at
// its file and line) as from the policy's constructor, since both run the policy's validate().
#include "femdem/contact/laws/linear_spring_mohr_coulomb.hpp"
#include "femdem/core/parameters.hpp"
#include "femdem/io/scene.hpp"
#include "femdem/material/linear_elastic.hpp"
#include "femdem/material/mohr_coulomb_softening.hpp"

#include "support_rock.hpp"

#include <catch2/catch.hpp>

#include <fmt/format.h>

#include <variant>

using namespace femdem;
using Catch::Matchers::Contains;

namespace {
const std::string scene_head = R"([model]
dimension = 2

[mesh]
file = "sample.msh"

[[material]]
group = "rock"
)";
const std::string scene_tail = R"(
[time]
steps = 10
)";
const std::string mohr_coulomb = R"(model = "mohr-coulomb-softening"
density = 2700.0
young_modulus = 30e9
poisson_ratio = 0.25
cohesion = 3e6
tensile_strength = 1e6
friction_angle = 40.0
shear_strain_limit = 0.01
tensile_strain_limit = 0.001
)";

/// The problem() of the ParameterError that f throws ("" when it throws none).
template <class F>
std::string parameter_problem(F&& f) {
  try {
    f();
  } catch (const ParameterError& e) {
    return e.problem();
  }
  return {};
}

/// The message of the InputError that parsing the scene throws ("" when it parses).
std::string scene_error(const std::string& material_keys) {
  try {
    (void)io::parse_scene(scene_head + material_keys + scene_tail, "scene.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}
}  // namespace

TEST_CASE("ParameterRange: membership at open and closed ends, and its words", "[unit][parameters]") {
  CHECK_FALSE(above(0).contains(0));
  CHECK(above(0).contains(1e-300));
  CHECK(at_least(0).contains(0));
  CHECK_FALSE(at_least(0).contains(-1e-300));
  CHECK(from_below(0, 90).contains(0));
  CHECK_FALSE(from_below(0, 90).contains(90));
  CHECK_FALSE(at_least(0).contains(std::numeric_limits<Real>::quiet_NaN()));
  CHECK(above(0).complaint(-2) == "must be positive (got -2)");
  CHECK(at_least(0).complaint(-2) == "must not be negative (got -2)");
  CHECK(from_below(0, 90).complaint(95) == "must lie in [0, 90) (got 95)");
  CHECK(solid_density.complaint(1e13) == "= 1e+13 lies outside the densities of solids, mass scaling included (0.1 to 1e+12)");
}

TEST_CASE("Every key a policy declares reaches its member through a scene", "[unit][parameters][scene]") {
  // each number key in turn gets a value of its own (inside its range and the rules between
  // keys): the scene's material holds exactly that value in that member
  using P = MohrCoulombSoftening::Parameters;
  int n_numbers = 0;
  for (const auto& k : MohrCoulombSoftening::parameter_keys()) {
    const auto* member = std::get_if<Real P::*>(&k.member);
    if (!member) continue;
    ++n_numbers;
    const Real value = k.key == "density" ? 2650.0 : k.key == "young_modulus" ? 31e9 : k.key == "poisson_ratio" ? 0.21
                     : k.key == "friction_angle" ? 41.0 : k.key == "dilation_angle" ? 7.0 : k.key.ends_with("_limit") ? 0.0123
                     : k.key == "strength_weibull_modulus" ? 4.5 : 1234.5;
    std::string keys = mohr_coulomb;
    const std::string line = fmt::format("{} = ", k.key);
    if (const auto at = keys.find(line); at != std::string::npos) keys.erase(at, keys.find('\n', at) - at + 1);
    keys += fmt::format("{} = {:.17g}\n", k.key, value);
    INFO(k.key);
    const io::Scene sc = io::parse_scene(scene_head + keys + scene_tail, "scene.toml");
    CHECK(sc.materials.at(0).parameters.**member == value);
  }
  CHECK(n_numbers == 12);  // 3 elastic + 9 of Mohr-Coulomb (tables, seed: below)
  const io::Scene sc = io::parse_scene(scene_head + mohr_coulomb + "cohesion_table = [[0.0, 3e6], [0.01, 0.0]]\n" +
                                           "strength_weibull_modulus = 4\nstrength_seed = 77\n" + scene_tail,
                                       "scene.toml");
  const P& p = sc.materials.at(0).parameters;
  CHECK(p.strength_seed == 77);
  REQUIRE(p.cohesion_table.points().size() == 2);
  CHECK(p.cohesion_table(0.005) == Approx(1.5e6));
}

TEST_CASE("A bad value: the same words from the scene and from the constructor", "[unit][parameters][scene]") {
  SECTION("a key's range (friction angle of 95 degrees)") {
    MohrCoulombSoftening::Parameters p = test::seed_rock();
    p.friction_angle = 95;
    const std::string api = parameter_problem([&] { (void)MohrCoulombSoftening(p); });
    CHECK(api == "must lie in [0, 90) (got 95)");
    std::string keys = mohr_coulomb;
    keys.replace(keys.find("friction_angle = 40.0"), 21, "friction_angle = 95.0");
    const std::string scene = scene_error(keys);
    CHECK_THAT(scene, Contains("scene.toml:15: [[material]] friction_angle: " + api));
  }
  SECTION("a rule between keys (dilation above friction)") {
    MohrCoulombSoftening::Parameters p = test::seed_rock();
    p.dilation_angle = p.friction_angle + 1;
    const std::string api = parameter_problem([&] { (void)MohrCoulombSoftening(p); });
    CHECK_THAT(api, Contains("must lie in [0, friction_angle]"));
    const std::string scene = scene_error(mohr_coulomb + fmt::format("dilation_angle = {}\n", p.friction_angle + 1));
    CHECK_THAT(scene, Contains("scene.toml:18: [[material]] dilation_angle: " + api.substr(0, api.find(" (got"))));
  }
  SECTION("the elastic constants, shared by both materials (a P-wave speed of 3e5 m/s)") {
    const std::string api = parameter_problem([] { (void)LinearElastic(1.0, 1e11, 0.25); });
    CHECK_THAT(api, Contains("P-wave speed of 3.46e+05 m/s"));
    const std::string scene = scene_error("density = 1.0\nyoung_modulus = 1e11\npoisson_ratio = 0.25\n");
    CHECK_THAT(scene, Contains("scene.toml:10: [[material]] young_modulus: and density = 1"));
    CHECK_THAT(scene, Contains("P-wave speed of 3.46e+05 m/s"));
  }
  SECTION("the contact law: a shear stiffness beyond the range of contacts") {
    contact::LinearSpringParameters c;
    c.normal_stiffness = 1e9;
    c.shear_stiffness = 1e20;
    const std::string api = parameter_problem([&] { (void)contact::LinearSpringMohrCoulomb<2>(c); });
    CHECK(api == "must lie in [0, 1e+19] (got 1e+20)");
    const std::string text = scene_head + mohr_coulomb + "\n[contact]\nnormal_stiffness = 1e9\nshear_stiffness = 1e20\n" + scene_tail;
    CHECK_THROWS_WITH(io::parse_scene(text, "scene.toml"), Contains("scene.toml:21: [contact] shear_stiffness: " + api));
  }
}
