// io::configure: a scene file applied to a Simulator the test owns, which then runs its own
// loop — a grain settles on a [[wall]] under gravity and rests on it with its weight and the
// closed-form overlap, with the scene's linear spring and with a Hertz-Mindlin law the caller
// chose instead (δ = (3W / (4 E* √R))^{2/3}); a wrong material count is refused.
#include "femdem/contact/laws/hertz_mindlin.hpp"
#include "femdem/femdem.hpp"
#include "femdem/io/configure.hpp"

#include "support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace femdem;
using Catch::Matchers::Contains;

namespace {
/// Runs the caller's loop to the scene's end time; returns the wall's force and the contact's overlap.
template <class Sim>
std::pair<Vec<2>, Real> settle(Sim& sim, const io::Scene& sc) {
  sim.prepare();
  while (sim.time() < *sc.end_time) sim.step();
  REQUIRE(sim.n_contacts() == 1);
  return {sim.contact_detector().wall_force(0), sim.contact_detector().contacts().front().overlap};
}
}  // namespace

TEST_CASE("io::configure: a custom loop on a scene file, with the scene's law or the caller's", "[unit][scene][configure]") {
  test::TempDir dir("configure");
  dir.write("grain.csv", "x,y,radius\n0.0,0.0102,0.01\n");
  const io::Scene sc = io::parse_scene(test::grain_on_wall_scene("end_time = 0.05\n"), dir.path() / "scene.toml");
  const Real r = 0.01, m = 2000 * std::numbers::pi * r * r * 0.05, weight = m * 9.81;

  SECTION("the scene's linear spring: the weight on the wall, overlap W / (k_n 2 r t)") {
    using Law = contact::LinearSpringMohrCoulomb<2>;
    Simulator<2, LinearElastic, Law> sim(io::scene_mesh<2>(sc, dir.path()), io::simulator_options<2>(sc));
    io::configure(sim, sc, io::scene_materials<LinearElastic>(sc));
    CHECK(sim.contact_detector().law().parameters().normal_stiffness == 2e9);
    const auto [force, overlap] = settle(sim, sc);
    CHECK(force[1] == Approx(-weight).epsilon(1e-4));
    CHECK(overlap == Approx(weight / (2e9 * 2 * r * 0.05)).epsilon(1e-4));
  }
  SECTION("the caller's Hertz-Mindlin law: overlap (3W / (4 E* sqrt(R)))^(2/3)") {
    using Law = contact::HertzMindlin<2>;
    Simulator<2, LinearElastic, Law> sim(io::scene_mesh<2>(sc, dir.path()), io::simulator_options<2>(sc));
    io::configure(sim, sc, io::scene_materials<LinearElastic>(sc));
    Law::Parameters p;
    p.young_modulus = 1e9;
    p.restitution = 0.2;
    sim.set_contact_law(Law(p));
    const auto [force, overlap] = settle(sim, sc);
    CHECK(force[1] == Approx(-weight).epsilon(1e-4));
    const Real e_star = sim.contact_detector().law().effective_modulus();
    CHECK(overlap == Approx(std::pow(3 * weight / (4 * e_star * std::sqrt(r)), 2.0 / 3.0)).epsilon(1e-4));
  }
  SECTION("materials that do not match the scene's tables are refused") {
    Simulator<2, LinearElastic, contact::LinearSpringMohrCoulomb<2>> sim(io::scene_mesh<2>(sc, dir.path()),
                                                                         io::simulator_options<2>(sc));
    CHECK_THROWS_WITH(io::configure(sim, sc, std::vector<LinearElastic>{LinearElastic{2000, 1e9, 0.2}}),
                      Contains("1 materials for 0 [[material]] tables"));
  }
}
