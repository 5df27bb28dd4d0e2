// Pre-existing cracks: the mesh cut along element edges (2D) or faces (3D: a rectangle or a disc),
// nodes duplicated on the cut but not at an interior tip or rim, groups kept on their side; a
// pulled crack opens, a pressed one closes by p / k_n; a crack that does not follow the mesh is
// refused.
#include "femdem/femdem.hpp"
#include "femdem/mesh/skin.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <numbers>
#include <numeric>

using namespace femdem;

namespace {
/// 1 m × 0.5 m, 4 × 2 quads: the line y = 0.25 is made of element edges.
Mesh<2> plate() { return structured_rectangle(Vec<2>(1, 0.5), 4, 2, CellShape::quad); }

template <int Dim>
std::vector<Index> nodes_at(const Mesh<Dim>& m, const Vec<Dim>& x) {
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
  CHECK(cut.faces == 2);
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
}

namespace {
/// A rectangle of normal z through z = `z` over x in [x0, x1], y in [y0, y1].
CrackPlane horizontal(Real z, Real x0, Real x1, Real y0, Real y1) {
  CrackPlane c;
  c.center = Vec<3>((x0 + x1) / 2, (y0 + y1) / 2, z);
  c.normal = Vec<3>(0, 0, 2);  // any length
  c.length = x1 - x0;
  c.width = y1 - y0;
  c.where = "test";
  return c;
}

/// How many nodes of the mesh lie on the plane z = `z`, and how many distinct positions they take.
std::pair<Index, Index> nodes_on_plane(const Mesh<3>& m, Real z) {
  std::vector<std::array<Real, 2>> at;
  for (Index i = 0; i < m.n_nodes(); ++i) {
    const Vec<3> x = m.reference_position(NodeId(i));
    if (std::abs(x.z() - z) < 1e-12) at.push_back({x.x(), x.y()});
  }
  const Index n = Index(at.size());
  std::sort(at.begin(), at.end());
  at.erase(std::unique(at.begin(), at.end()), at.end());
  return {n, Index(at.size())};
}

Index hex8r_count(const Mesh<3>& m) {
  Index n = 0;
  m.for_each_block([&](const auto& b) {
    if constexpr (std::is_same_v<typename std::decay_t<decltype(b)>::Shape, Hex8R>) n = b.size();
  });
  return n;
}
}  // namespace

TEST_CASE("crack (3D): a rectangle cuts the faces on it, its front inside the body stays whole", "[unit][crack]") {
  // a 1 m cube of 4 × 4 × 4 cells, cut on z = 0.5 from the side x = 0 to x = 0.5 across its
  // whole depth: the mouth on x = 0 and the sides y = 0, 1 opens, the front x = 0.5 is bonded
  for (const CellShape cell : {CellShape::tet, CellShape::hex}) {
    const bool tet = cell == CellShape::tet;
    INFO((tet ? "Tet4" : "Hex8"));
    Mesh<3> before = structured_box(Vec<3>(1, 1, 1), 4, 4, 4, cell);
    if (!tet) before.set_hex_integration(HexIntegration::reduced);
    CrackCut cut;
    const Mesh<3> m = cut_along_cracks(before, {horizontal(0.5, 0, 0.5, 0, 1)}, &cut);
    const Index per_cell = tet ? 2 : 1;  // faces of one cell on the plane
    CHECK(cut.faces == 2 * 4 * per_cell);
    CHECK(cut.covered == Approx(0.5).epsilon(1e-12));
    CHECK(m.n_crack_faces() == cut.faces);
    // the nodes at x = 0 and 0.25 on the plane are split (2 × 5), those at x = 0.5 and beyond not
    CHECK(cut.new_nodes == 10);
    CHECK(m.n_nodes() == before.n_nodes() + 10);
    CHECK(nodes_on_plane(m, 0.5) == std::pair<Index, Index>{25 + 10, 25});
    CHECK(nodes_at(m, Vec<3>(0.25, 0.5, 0.5)).size() == 2);
    CHECK(nodes_at(m, Vec<3>(0, 1, 0.5)).size() == 2);
    CHECK(nodes_at(m, Vec<3>(0.5, 0.5, 0.5)).size() == 1);
    CHECK(nodes_at(m, Vec<3>(0.75, 0.5, 0.5)).size() == 1);
    // the crack's two faces join the skin; the hexahedra keep their integration
    CHECK(FaceIndex<3>(m).skin().size() == FaceIndex<3>(before).skin().size() + std::size_t(2 * cut.faces));
    CHECK(hex8r_count(m) == (tet ? 0 : 64));
    // groups: the side x = 0 keeps its facets, each on its side, and gains the 5 copies
    CHECK(m.group("xmin").facets.size() == before.group("xmin").facets.size());
    CHECK(m.group("xmin").nodes.size() == before.group("xmin").nodes.size() + 5);
    CHECK(m.group("body").elements.size() == before.group("body").elements.size());
  }
}

TEST_CASE("crack (3D): a disc inside the body is cut where the mesh follows it, its rim left bonded", "[unit][crack]") {
  // 8 × 8 × 8 Tet4 cells of 0.125 m; a disc of radius 0.3 on z = 0.5 at the centre: the faces
  // whose centroid lies in it are cut, a staircase within half a face of the circle
  constexpr Real R = 0.3, h = 0.125;
  const Mesh<3> before = structured_box(Vec<3>(1, 1, 1), 8, 8, 8, CellShape::tet);
  CrackPlane disc;
  disc.center = Vec<3>(0.5, 0.5, 0.5);
  disc.normal = Vec<3>(0, 0, -1);
  disc.radius = R;
  disc.where = "test";
  CrackCut cut;
  const Mesh<3> m = cut_along_cracks(before, {disc}, &cut);
  const Real area = std::numbers::pi * R * R;
  CHECK(std::abs(cut.covered - area) < 0.25 * h * 2 * std::numbers::pi * R);
  CHECK(cut.faces * h * h / 2 == Approx(cut.covered).epsilon(1e-12));  // every face on the plane is h²/2
  // only nodes strictly inside the cut are split, and every node within R − h is (their faces
  // all lie in the disc); none beyond R: the rim and the rest of the plane stay whole
  Index inside = 0;
  for (Index i = 0; i < before.n_nodes(); ++i) {
    const Vec<3> x = before.reference_position(NodeId(i));
    if (std::abs(x.z() - 0.5) > 1e-12) continue;
    const Real r = std::hypot(x.x() - 0.5, x.y() - 0.5);
    const auto copies = nodes_at(m, x).size();
    if (r > R) CHECK(copies == 1);
    if (r < R - h) CHECK(copies == 2);
    inside += copies == 2;
  }
  CHECK(cut.new_nodes == inside);
  CHECK(inside >= 9);  // a 3 × 3 patch at least
  // a bonded rim: the elements above and below still form one piece
  std::vector<Index> parent(std::size_t(m.n_nodes()));
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](Index i) {
    while (parent[std::size_t(i)] != i) i = parent[std::size_t(i)] = parent[std::size_t(parent[std::size_t(i)])];
    return i;
  };
  m.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    for (Index e = 0; e < b.size(); ++e)
      for (int a = 1; a < S::n_nodes; ++a) parent[std::size_t(find(b.nodes(e)[a]))] = find(b.nodes(e)[0]);
  });
  Index pieces = 0;
  for (Index i = 0; i < m.n_nodes(); ++i) pieces += find(i) == i;
  CHECK(pieces == 1);
}

TEST_CASE("crack (3D): pulled apart, the crack opens and its front stays closed", "[unit][crack]") {
  // 1 × 0.5 × 1 m of 4 × 2 × 4 Tet4 cells cut on z = 0.5 from x = 0 to 0.5: the top pulled up,
  // the flap above the crack lifts off the part below it
  const Mesh<3> m = cut_along_cracks(structured_box(Vec<3>(1, 0.5, 1), 4, 2, 4, CellShape::tet),
                                     {horizontal(0.5, 0, 0.5, 0, 0.5)});
  Simulator<3, LinearElastic> sim{Mesh<3>(m)};
  sim.set_material("body", LinearElastic(2700, 30e9, 0.25));
  sim.fix("zmin", {Axis::x, Axis::y, Axis::z});
  sim.prescribe_velocity("zmax", Axis::z, 0.01, 1e-4);
  sim.set_damping(LocalDamping{0.8});
  sim.run_until(2e-3);
  const auto mouth = nodes_at(sim.mesh(), Vec<3>(0, 0.25, 0.5));
  const auto front = nodes_at(sim.mesh(), Vec<3>(0.5, 0.25, 0.5));
  REQUIRE(mouth.size() == 2);
  CHECK(front.size() == 1);
  const Real opening = std::abs(sim.displacement(NodeId(mouth[0])).z() - sim.displacement(NodeId(mouth[1])).z());
  const Real top = sim.displacement(NodeId(nodes_at(sim.mesh(), Vec<3>(0, 0.25, 1))[0])).z();
  CHECK(top == Approx(0.01 * (sim.time() - 0.5e-4)).epsilon(1e-3));
  // the flap carries nothing across the crack: the mouth opens by about what the top moved
  CHECK(opening > 0.8 * top);
  CHECK(opening < 1.2 * top);
}

TEST_CASE("crack (3D): pressed shut across the body, the crack closes by p / k_n", "[unit][crack][face_contact]") {
  // a 1 × 1 × 2 cm Tet4 column cut through at z = 1 cm: two blocks. ν = 0 keeps the faces
  // coincident, each node at a vertex of the other face; face contact alone holds the top block
  constexpr Real a = 0.01, p = 1e6, kn = 1e12;
  const Mesh<3> m = cut_along_cracks(structured_box(Vec<3>(a, a, 2 * a), 2, 2, 4, CellShape::tet),
                                     {horizontal(a, 0, a, 0, a)});
  using Law = contact::LinearSpringMohrCoulomb<3>;
  Simulator<3, LinearElastic, Law> sim{Mesh<3>(m)};
  sim.set_material("body", LinearElastic(2700, 30e9, 0));
  Law::Parameters prm;
  prm.normal_stiffness = kn;
  sim.set_contact_law(Law(prm));
  REQUIRE(sim.face_contact() != nullptr);  // on by default: the mesh has crack faces
  sim.fix("zmin", {Axis::x, Axis::y, Axis::z});
  sim.apply_traction("zmax", Vec<3>(0, 0, -p), 2e-5);
  sim.set_damping(LocalDamping{0.8});
  sim.run_until(4e-4);
  Index pairs = 0;
  for (Index i = 0; i <= 2; ++i)
    for (Index j = 0; j <= 2; ++j) {
      const auto n = nodes_at(sim.mesh(), Vec<3>(i * a / 2, j * a / 2, a));
      REQUIRE(n.size() == 2);
      const Real closing = std::abs(sim.position(NodeId(n[0])).z() - sim.position(NodeId(n[1])).z());
      CHECK(closing == Approx(p / kn).epsilon(0.01));
      ++pairs;
    }
  CHECK(pairs == 9);
  Real reaction = 0;
  for (NodeId n : sim.mesh().group("zmin").nodes) reaction += sim.reaction(n).z();
  CHECK(reaction == Approx(p * a * a).epsilon(1e-3));
}

TEST_CASE("crack (3D): a crack off the mesh's faces, or ill-defined, is refused", "[unit][crack]") {
  const Mesh<3> box = structured_box(Vec<3>(1, 1, 1), 4, 4, 4, CellShape::tet);
  const auto message = [&](const CrackPlane& c) {
    try {
      (void)cut_along_cracks(box, {c});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CrackPlane off = horizontal(0.3, 0, 0.5, 0, 1);  // between the planes of nodes
  off.where = "scene.toml:7";
  const std::string between = message(off);
  CHECK(between.find("scene.toml:7") != std::string::npos);
  CHECK(between.find("cover 0 m² of its 0.5 m²") != std::string::npos);
  CHECK(between.find("In Volume") != std::string::npos);
  // on a plane of nodes but half outside the body: half of it is not covered
  const std::string outside = message(horizontal(0.5, -0.5, 0.5, 0, 1));
  CHECK(outside.find("cover 0.5 m² of its 1 m²") != std::string::npos);
  CHECK(outside.find("off its outline") != std::string::npos);
  CrackPlane flat = horizontal(0.5, 0, 0.5, 0, 1);
  flat.normal = Vec<3>::Zero();
  CHECK(message(flat).find("'normal' must be a finite non-zero vector") != std::string::npos);
  CrackPlane along = horizontal(0.5, 0, 0.5, 0, 1);
  along.axis = Vec<3>(0, 0, 1);
  CHECK(message(along).find("'axis' lies along the normal") != std::string::npos);
  CrackPlane thin = horizontal(0.5, 0, 0.5, 0, 1);
  thin.width = 0;
  CHECK(message(thin).find("both must be positive") != std::string::npos);
  // a tilted axis turns the rectangle: 0.5 × 1 m along y and x covers x in [0, 1], y in [0.25, 0.75]
  CrackPlane turned = horizontal(0.5, 0.25, 0.75, 0, 1);
  turned.center = Vec<3>(0.5, 0.5, 0.5);
  turned.axis = Vec<3>(0, 1, 0.3);  // projected on the plane: y
  CrackCut cut;
  (void)cut_along_cracks(box, {turned}, &cut);
  CHECK(cut.covered == Approx(0.5).epsilon(1e-12));
  CHECK(cut.new_nodes == 5);  // y = 0.5 across the plane; y = 0.25 and 0.75 are the fronts
}
