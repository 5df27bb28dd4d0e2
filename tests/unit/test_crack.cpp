// Pre-existing cracks: the mesh cut along element edges, nodes duplicated on the cut but not at
// an interior tip, groups kept on their side; a crack that does not follow edges is refused.
#include "femdem/femdem.hpp"
#include "femdem/mesh/skin.hpp"

#include <catch2/catch.hpp>

using namespace femdem;

namespace {
/// 1 m × 0.5 m, 4 × 2 quads: the line y = 0.25 is made of element edges.
Mesh<2> plate() { return structured_rectangle(Vec<2>(1, 0.5), 4, 2, CellShape::quad); }

std::vector<Index> nodes_at(const Mesh<2>& m, const Vec<2>& x) {
  std::vector<Index> found;
  for (Index i = 0; i < m.n_nodes(); ++i)
    if ((m.reference_position(NodeId(i)) - x).norm() < 1e-12) found.push_back(i);
  return found;
}
}  // namespace

TEST_CASE("crack: the mesh is cut along the edges on the segment", "[unit][crack]") {
  const Mesh<2> before = plate();
  CrackCut cut;
  const Mesh<2> m = cut_along_cracks(before, {{Vec<2>(0, 0.25), Vec<2>(0.5, 0.25), "test"}}, &cut);
  CHECK(cut.edges == 2);
  CHECK(before.n_crack_faces() == 0);
  CHECK(m.n_crack_faces() == 2);  // recorded in the mesh: its faces may touch (face contact's default)
  // the mouth (on the left edge) and the middle node are split; the tip (inside the body) is not
  CHECK(cut.new_nodes == 2);
  CHECK(m.n_nodes() == before.n_nodes() + 2);
  CHECK(m.n_elements() == before.n_elements());
  CHECK(nodes_at(m, Vec<2>(0, 0.25)).size() == 2);
  CHECK(nodes_at(m, Vec<2>(0.25, 0.25)).size() == 2);
  CHECK(nodes_at(m, Vec<2>(0.5, 0.25)).size() == 1);
  // the two crack faces join the skin: 12 outer edges + 2 × 2 crack faces
  CHECK(FaceIndex<2>(m).skin().size() == 12 + 4);
  CHECK(FaceIndex<2>(before).skin().size() == 12);
  // groups: the left edge keeps its two facets, each on its own side (4 nodes now, 3 before)
  CHECK(before.group("left").nodes.size() == 3);
  CHECK(m.group("left").nodes.size() == 4);
  CHECK(m.group("left").facets.size() == 2);
  CHECK(m.group("body").elements.size() == 8);
}

TEST_CASE("crack: pulled apart, the crack opens and its tip stays closed", "[unit][crack]") {
  const Mesh<2> m = cut_along_cracks(plate(), {{Vec<2>(0, 0.25), Vec<2>(0.5, 0.25), "test"}});
  Simulator<2, LinearElastic> sim{Mesh<2>(m)};
  sim.set_material("body", LinearElastic(2700, 30e9, 0.25));
  sim.fix("bottom", {Axis::x, Axis::y});
  sim.prescribe_velocity("top", Axis::y, 0.01, 1e-4);
  sim.set_damping(LocalDamping{0.8});
  sim.run_until(2e-3);
  const auto mouth = nodes_at(sim.mesh(), Vec<2>(0, 0.25));
  const auto tip = nodes_at(sim.mesh(), Vec<2>(0.5, 0.25));
  REQUIRE(mouth.size() == 2);
  const Real opening = std::abs(sim.displacement(NodeId(mouth[0])).y() - sim.displacement(NodeId(mouth[1])).y());
  // the cracked left half carries nothing across: the mouth opens by about what the top moved
  // (the flap above the crack also tilts about the tip, which opens the mouth a little more)
  const Real top = sim.displacement(NodeId(nodes_at(sim.mesh(), Vec<2>(0, 0.5))[0])).y();
  CHECK(top == Approx(0.01 * (sim.time() - 0.5e-4)).epsilon(1e-3));
  CHECK(opening > 0.8 * top);
  CHECK(opening < 1.2 * top);
  // the same plate without the crack: the two nodes at the mouth are one
  Simulator<2, LinearElastic> whole{plate()};
  whole.set_material("body", LinearElastic(2700, 30e9, 0.25));
  CHECK(nodes_at(whole.mesh(), Vec<2>(0, 0.25)).size() == 1);
  CHECK(tip.size() == 1);
}

TEST_CASE("crack: a segment that does not follow element edges is refused", "[unit][crack]") {
  try {
    (void)cut_along_cracks(plate(), {{Vec<2>(0, 0.3), Vec<2>(0.5, 0.3), "scene.toml:7"}});
    FAIL("no error");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("scene.toml:7") != std::string::npos);
    CHECK(what.find("cover 0 m of its 0.5 m") != std::string::npos);
    CHECK(what.find("In Surface") != std::string::npos);
  }
  Mesh<3> box = structured_box(Vec<3>(1, 1, 1), 1, 1, 1);
  CHECK_THROWS_AS(cut_along_cracks(box, {{Vec<3>::Zero(), Vec<3>(1, 0, 0), "x"}}), InputError);
}
