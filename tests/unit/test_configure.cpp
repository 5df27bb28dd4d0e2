// io::configure: a scene file applied to a Simulator the test owns, which then runs its own
// loop — a grain settles on a [[wall]] under gravity and rests on it with its weight and the
// closed-form overlap, with the scene's linear spring and with a Hertz-Mindlin law the caller
// chose instead (δ = (3W / (4 E* √R))^{2/3}); a wrong material count is refused. Face contact
// has one default for the API and for scenes.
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
template <class Sim>
concept can_set_material = requires(Sim& s, const typename Sim::Material& m) { s.set_material("body", m); };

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
    ParticleSimulator<2, Law> sim(io::simulator_options<2>(sc));  // particles only: no material to name
    io::configure(sim, sc, {});
    CHECK(sim.contact_detector().law().parameters().normal_stiffness == 2e9);
    const auto [force, overlap] = settle(sim, sc);
    CHECK(force[1] == Approx(-weight).epsilon(1e-4));
    CHECK(overlap == Approx(weight / (2e9 * 2 * r * 0.05)).epsilon(1e-4));
  }
  SECTION("the caller's Hertz-Mindlin law: overlap (3W / (4 E* sqrt(R)))^(2/3)") {
    using Law = contact::HertzMindlin<2>;
    ParticleSimulator<2, Law> sim(io::simulator_options<2>(sc));
    io::configure(sim, sc, {});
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

TEST_CASE("A particles-only Simulator names no material and refuses elements", "[unit][configure]") {
  using Law = contact::LinearSpringMohrCoulomb<2>;
  static_assert(!can_set_material<ParticleSimulator<2, Law>>, "a particles-only Simulator has no set_material()");
  static_assert(can_set_material<Simulator<2, LinearElastic, Law>>);
  CHECK_THROWS_WITH((Simulator<2, NoMaterial, Law>(structured_rectangle(Vec<2>(1, 1), 2, 3))),
                    Contains("the mesh has 6 elements and no material for them") && Contains("ParticleSimulator"));
  // a grain dropped from rest: after t, it has fallen g t^2 / 2 (central differences are exact for constant force)
  ParticleSimulator<2, Law> sim({.gravity = Vec<2>(0, -9.81)});
  sim.set_contact_law(Law({.normal_stiffness = 1e9}));
  sim.particles().add(Vec<2>(0, 1), 0.01, 2000);
  sim.set_time_step(1e-4);
  for (int i = 0; i < 1000; ++i) sim.step();
  CHECK(sim.particles().position(ParticleId(0))[1] == Approx(1 - 0.5 * 9.81 * sim.time() * sim.time()).epsilon(1e-6));
}

TEST_CASE("Face contact: the same default in the API and in scenes", "[unit][configure][face]") {
  // on where the body can touch itself (a crack, or a conversion rule that opens voids), off otherwise
  using Law = contact::LinearSpringMohrCoulomb<2>;
  const Mesh<2> plate = structured_rectangle(Vec<2>(1, 0.5), 4, 2);
  const Mesh<2> cracked = cut_along_cracks(plate, {{Vec<2>(0, 0.25), Vec<2>(0.5, 0.25), "test"}});
  const auto api = [&]<class Rule>(const Mesh<2>& mesh, Rule*) {
    Simulator<2, MohrCoulombSoftening, Law, Rule> sim(mesh);
    sim.set_contact_law(Law({.normal_stiffness = 1e9}));
    return sim.face_contact() != nullptr;
  };
  const auto scene = [](const std::string& rule, bool crack) {
    std::string text = "[mesh]\nfile = \"plate.msh\"\n[contact]\nnormal_stiffness = 1e9\n[conversion]\nrule = \"" + rule +
                       "\"\n[time]\nsteps = 1\n";
    if (crack) text += "[[crack]]\nfrom = [0.0, 0.25]\nto = [0.5, 0.25]\n";
    return io::face_contact_wanted(io::parse_scene(text, "scene.toml"));
  };
  CHECK_FALSE(api(plate, static_cast<NoConversion*>(nullptr)));
  CHECK_FALSE(scene("none", false));
  CHECK(api(cracked, static_cast<NoConversion*>(nullptr)));
  CHECK(scene("none", true));
  CHECK(api(plate, static_cast<DeleteElement*>(nullptr)));
  CHECK(scene("delete", false));
  CHECK(api(plate, static_cast<InscribedParticle*>(nullptr)));
  CHECK(scene("inscribed-particle", false));
  // a scene without a mesh has no faces, whatever [contact] face_contact says
  CHECK_FALSE(io::face_contact_wanted(io::parse_scene(
      "[[particles]]\ndensity = 2000.0\ngenerate = { box_min = [0.0, 0.0], box_max = [1.0, 1.0], radius_min = 0.1, "
      "radius_max = 0.1, count = 4 }\n[contact]\nnormal_stiffness = 1e9\nface_contact = true\n[time]\nsteps = 1\n",
      "scene.toml")));
  // and set_face_contact() overrides the default both ways
  Simulator<2, MohrCoulombSoftening, Law, DeleteElement> off(plate);
  off.set_face_contact(false);
  off.set_contact_law(Law({.normal_stiffness = 1e9}));
  CHECK(off.face_contact() == nullptr);
}

TEST_CASE("[parallel] balance_interval and balance_tolerance: 1000 steps and 5 % by default, checked, not a label",
          "[unit][scene][configure]") {
  const std::string base = test::grain_on_wall_scene("end_time = 0.05\n");
  const io::Scene by_default = io::parse_scene(base, "scene.toml");
  const SimulatorOptions<2> defaults = io::simulator_options<2>(by_default);
  CHECK(defaults.balance_interval == SimulatorOptions<2>{}.balance_interval);
  CHECK(defaults.balance_interval == 1000);
  CHECK(defaults.balance_tolerance == 0.05);
  const std::string parallel = base + "\n[parallel]\nbalance_interval = 500\nbalance_tolerance = 0.1\n";
  const io::Scene set = io::parse_scene(parallel, "scene.toml");
  CHECK(io::simulator_options<2>(set).balance_interval == 500);
  CHECK(io::simulator_options<2>(set).balance_tolerance == 0.1);
  CHECK(io::simulator_options<2>(io::parse_scene(base + "\n[parallel]\nbalance_interval = 0\n", "scene.toml"))
            .balance_interval == 0);  // off
  // the balance changes no result's bits: a checkpoint's labels leave [parallel] out, as [output]
  CHECK(set.table_digests == by_default.table_digests);
  REQUIRE_THROWS_WITH(io::parse_scene(base + "\n[parallel]\nbalance_interval = -1\n", "scene.toml"),
                      Contains("scene.toml:24:") && Contains("balance_interval: must be 0 (no balance) or a number of steps"));
  REQUIRE_THROWS_WITH(io::parse_scene(base + "\n[parallel]\nbalance_tolerance = -0.5\n", "scene.toml"),
                      Contains("scene.toml:24:") && Contains("balance_tolerance: must be a non-negative fraction"));
  REQUIRE_THROWS_WITH(io::parse_scene(base + "\n[parallel]\nbalance_every = 10\n", "scene.toml"),
                      Contains("scene.toml:24:") && Contains("balance_interval"));
}
