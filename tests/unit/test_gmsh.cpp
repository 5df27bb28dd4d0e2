// Gmsh .msh 4.1 and 2.2 reader: groups, and a clear error for every kind of bad file.
#include "femdem/io/gmsh.hpp"
#include "femdem/mesh/element.hpp"

#include "support.hpp"

using namespace femdem;
using Catch::Matchers::Contains;

namespace {
const std::string msh41 = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
3
1 1 "bottom"
1 2 "top"
2 3 "plate"
$EndPhysicalNames
$Entities
4 4 1 0
1 0 0 0 0
2 1 0 0 0
3 1 1 0 0
4 0 1 0 0
1 0 0 0 1 0 0 1 1 2 1 -2
2 1 0 0 1 1 0 0 2 2 -3
3 0 1 0 1 1 0 1 2 2 3 -4
4 0 0 0 0 1 0 0 2 4 -1
1 0 0 0 1 1 0 1 3 4 1 2 3 4
$EndEntities
$Nodes
1 4 1 4
2 1 0 4
1
2
3
4
0 0 0
1 0 0
1 1 0
0 1 0
$EndNodes
$Elements
3 4 1 4
1 1 1 1
1 1 2
1 3 1 1
2 3 4
2 1 2 2
3 1 2 3
4 1 3 4
$EndElements
)";

const std::string msh22 = R"($MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
3
1 1 "bottom"
1 2 "top"
2 3 "plate"
$EndPhysicalNames
$Nodes
4
1 0 0 0
2 1 0 0
3 1 1 0
4 0 1 0
$EndNodes
$Elements
4
1 1 2 1 1 1 2
2 1 2 2 3 3 4
3 2 2 3 1 1 2 3
4 2 2 3 1 1 3 4
$EndElements
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  REQUIRE(p != std::string::npos);
  return s.replace(p, from.size(), to);
}

void check_square(const Mesh<2>& m) {
  CHECK(m.n_nodes() == 4);
  CHECK(m.n_elements() == 2);
  CHECK(m.group("plate").elements.size() == 2);
  CHECK(m.group("bottom").facets.size() == 1);
  CHECK(m.group("top").nodes.size() == 2);
  for (NodeId n : m.group("top").nodes) CHECK(m.reference_position(n)[1] == 1.0);
  CHECK(Element<2>(m, ElementId(0)).measure() + Element<2>(m, ElementId(1)).measure() == Approx(1.0));
}
}  // namespace

TEST_CASE("Gmsh 4.1 and 2.2 files of the same mesh read alike", "[unit][gmsh]") {
  check_square(io::parse_gmsh<2>(msh41, "square41.msh"));
  check_square(io::parse_gmsh<2>(msh22, "square22.msh"));
  const Mesh<2> m = io::parse_gmsh<2>(msh22, "square22.msh", false);
  CHECK(m.node_tag(NodeId(2)) == 3);
  CHECK(m.element_tag(ElementId(1)) == 4);
}

TEST_CASE("a .geo script meshed by gmsh in 4.1 and 2.2 gives the same mesh", "[unit][gmsh]") {
  test::TempDir dir("gmsh");
  const auto geo = dir.write("plate.geo", R"(
Point(1) = {0, 0, 0, 0.25}; Point(2) = {1, 0, 0, 0.25}; Point(3) = {1, 0.5, 0, 0.25}; Point(4) = {0, 0.5, 0, 0.25};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Physical Surface("plate") = {1}; Physical Curve("left") = {4}; Physical Point("corner") = {1};
)");
  io::mesh_geo(geo, dir.path() / "plate41.msh", 2);
  const auto r = test::run_command("gmsh -2 -format msh22 -o '" + (dir.path() / "plate22.msh").string() + "' '" +
                                   geo.string() + "' -v 0");
  REQUIRE(r.status == 0);
  const Mesh<2> a = io::read_gmsh<2>(dir.path() / "plate41.msh");
  const Mesh<2> b = io::read_gmsh<2>(dir.path() / "plate22.msh");
  CHECK(a.n_nodes() == b.n_nodes());
  CHECK(a.n_elements() == b.n_elements());
  CHECK(a.n_elements() > 8);
  for (const char* g : {"plate", "left", "corner"}) {
    CHECK(a.group(g).nodes.size() == b.group(g).nodes.size());
    CHECK(a.group(g).elements.size() == b.group(g).elements.size());
  }
  CHECK(a.group("corner").nodes.size() == 1);
  Real area = 0;
  for (Index e = 0; e < a.n_elements(); ++e) area += Element<2>(a, ElementId(e)).measure();
  CHECK(area == Approx(0.5).epsilon(1e-12));
}

TEST_CASE("a bad .msh file is rejected with its line and a fix", "[unit][gmsh][errors]") {
  SECTION("truncated") {
    const std::string t = msh22.substr(0, msh22.find("3 1 1 0"));
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>(t, "cut.msh"),
                        Contains("cut.msh:") && Contains("unexpected end of file") && Contains("regenerate"));
  }
  SECTION("a count larger than the content") {
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>(replace(msh22, "$Nodes\n4\n", "$Nodes\n5\n"), "count.msh"),
                        Contains("count.msh:16:") && Contains("$Nodes declares 5 nodes but ends after 4"));
  }
  SECTION("a 4.1 block count that does not add up") {
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>(replace(msh41, "3 4 1 4\n1 1 1 1", "3 5 1 4\n1 1 1 1"), "blocks.msh"),
                        Contains("$Elements declares 5 elements but its blocks hold 4"));
  }
  SECTION("an unsupported element type") {
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>(replace(msh22, "3 2 2 3 1 1 2 3", "3 9 2 3 1 1 2 3 1 2 3"), "tri6.msh"),
                        Contains("tri6.msh:21:") && Contains("element type 9 (6-node second-order triangle) is not supported") &&
                            Contains("Mesh.ElementOrder = 1"));
  }
  SECTION("a missing $EndNodes") {
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>(replace(msh22, "$EndNodes\n", ""), "end.msh"),
                        Contains("end.msh:16:") && Contains("expected $EndNodes") && Contains("found '$Elements'"));
  }
  SECTION("a node referenced but not defined") {
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>(replace(msh22, "4 2 2 3 1 1 3 4", "4 2 2 3 1 1 3 7"), "ref.msh"),
                        Contains("ref.msh:22:") && Contains("element tag 4 references node tag 7, which $Nodes does not define"));
  }
  SECTION("a NaN or infinite coordinate") {
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>(replace(msh22, "2 1 0 0", "2 nan 0 0"), "nan.msh"),
                        Contains("nan.msh:13:") && Contains("node tag 2 has a non-finite coordinate"));
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>(replace(msh22, "3 1 1 0", "3 1 inf 0"), "inf.msh"),
                        Contains("node tag 3 has a non-finite coordinate"));
  }
  SECTION("an inverted element") {
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>(replace(msh22, "3 2 2 3 1 1 2 3", "3 2 2 3 1 1 3 2"), "inv.msh"),
                        Contains("inv.msh") && Contains("element tag 3 (Tri3) has negative area"));
  }
  SECTION("binary, or another format version") {
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>(replace(msh22, "2.2 0 8", "2.2 1 8"), "bin.msh"), Contains("binary"));
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>(replace(msh22, "2.2 0 8", "3.0 0 8"), "v3.msh"),
                        Contains("unsupported .msh format version 3"));
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>("hello", "text.msh"), Contains("does not start with $MeshFormat"));
  }
  SECTION("a 3D mesh read as 2D, and a 2D mesh off the z = 0 plane") {
    REQUIRE_THROWS_WITH(io::parse_gmsh<2>(replace(msh22, "3 1 1 0", "3 1 1 0.5"), "z.msh"),
                        Contains("has z = 0.5, but a 2D model lies in the z = 0 plane"));
  }
  SECTION("a missing file") {
    REQUIRE_THROWS_WITH(io::read_gmsh<2>("/nonexistent/mesh.msh"), Contains("cannot open the mesh file"));
  }
}
