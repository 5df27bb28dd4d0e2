// Outputs read back: VTU by meshio (the reader ParaView users script with), PVD, CSV, JSON.
#include "femdem/femdem.hpp"
#include "femdem/io/history.hpp"
#include "femdem/io/vtk.hpp"

#include "support.hpp"

using namespace femdem;
using Catch::Matchers::Contains;

TEST_CASE("a VTU series is read back by meshio and by VTK (ParaView's reader) with the values femdem holds", "[unit][output]") {
  test::TempDir dir("vtu");
  Simulator<2, LinearElastic> sim(structured_rectangle({1, 0.5}, 4, 2, CellShape::triangle));
  sim.set_material("body", LinearElastic(2000, 1e9, 0.3));
  sim.fix("left", {Axis::x, Axis::y});
  sim.prescribe_velocity("right", Axis::x, 0.01);
  sim.add_observer(io::VtkSeries<2>(dir.path(), every_steps(10)));
  for (int s = 0; s < 25; ++s) sim.step();
  sim.finish();
  const auto files = {"vtk/blocks_000000.vtu", "vtk/blocks_000001.vtu", "vtk/blocks_000002.vtu", "vtk/blocks_000003.vtu"};
  for (const char* f : files) CHECK(std::filesystem::exists(dir.path() / f));
  CHECK(!std::filesystem::exists(dir.path() / "vtk/blocks_000004.vtu"));
  const std::string pvd = test::read_text(dir.path() / "blocks.pvd");
  CHECK_THAT(pvd, Contains("file=\"vtk/blocks_000003.vtu\""));
  // the last state as meshio sees it
  const NodeId n(3);
  const auto u = sim.displacement(n);
  const auto s = sim.element_stress(ElementId(5));
  const std::string script = fmt::format(
      "import meshio, sys\n"
      "m = meshio.read('{}')\n"
      "u = m.point_data['displacement'][3]\n"
      "s = m.cell_data['stress'][0][5]\n"
      "print(len(m.points), sum(len(c.data) for c in m.cells), '%.17g %.17g %.17g %.17g' % (u[0], u[1], s[0], s[4]))\n",
      (dir.path() / "vtk/blocks_000003.vtu").string());
  const auto py = dir.write("read.py", script);
  const auto r = test::run_command(std::string(FEMDEM_SYSTEM_PYTHON) + " '" + py.string() + "'");
  INFO(r.output);
  REQUIRE(r.status == 0);
  std::istringstream in(r.output);
  long points = 0, cells = 0;
  double u0, u1, s0, s4;
  in >> points >> cells >> u0 >> u1 >> s0 >> s4;
  CHECK(points == sim.mesh().n_nodes());
  CHECK(cells == sim.mesh().n_elements());
  CHECK(u0 == u[0]);
  CHECK(u1 == u[1]);
  CHECK(s0 == s[0]);  // σ_xx
  CHECK(s4 == s[1]);  // σ_yy is (1, 1) of the 3 × 3 tensor
  CHECK(std::abs(u0) > 0);
  // VTK's own XML reader, the one ParaView uses
  const auto vtk_script = dir.write("read_vtk.py", fmt::format(
      "import vtk\n"
      "from vtk.util.numpy_support import vtk_to_numpy\n"
      "r = vtk.vtkXMLUnstructuredGridReader()\n"
      "r.SetFileName('{}')\n"
      "r.Update()\n"
      "g = r.GetOutput()\n"
      "u = vtk_to_numpy(g.GetPointData().GetArray('displacement'))[3]\n"
      "s = vtk_to_numpy(g.GetCellData().GetArray('stress'))[5]\n"
      "print(r.GetErrorCode(), g.GetNumberOfPoints(), g.GetNumberOfCells(), '%.17g %.17g' % (u[0], s[4]))\n",
      (dir.path() / "vtk/blocks_000003.vtu").string()));
  const auto rv = test::run_command(std::string(FEMDEM_SYSTEM_PYTHON) + " '" + vtk_script.string() + "'");
  INFO(rv.output);
  REQUIRE(rv.status == 0);
  std::istringstream vin(rv.output);
  long error = -1, vpoints = 0, vcells = 0;
  double vu0 = 0, vs4 = 0;
  vin >> error >> vpoints >> vcells >> vu0 >> vs4;
  CHECK(error == 0);
  CHECK(vpoints == sim.mesh().n_nodes());
  CHECK(vcells == sim.mesh().n_elements());
  CHECK(vu0 == u[0]);
  CHECK(vs4 == s[1]);
}

TEST_CASE("history.csv has the contract's columns, then femdem's, and one row per interval", "[unit][output]") {
  test::TempDir dir("history");
  Simulator<2, LinearElastic> sim(structured_rectangle({1, 1}, 2, 2));
  sim.set_material("body", LinearElastic(2000, 1e9, 0.3));
  sim.fix("bottom", Axis::y);
  sim.prescribe_velocity("top", Axis::y, -0.01);
  std::vector<io::Probe<2>> probes;
  probes.emplace_back(sim.mesh(), "top_force", "top", "reaction_y");
  probes.emplace_back(sim.mesh(), "syy", "body", "stress_yy");
  CHECK_FALSE(probes[0].collective());
  CHECK(probes[1].collective());
  io::HistoryRecorder<2> history(dir.path() / "history.csv", every_steps(5), probes);
  // no history needs the elements' states of other ranks: a mean stress is summed on every rank
  // (a collective observer), a history of node probes alone on the first
  CHECK_FALSE(history.observer().reads_element_states);
  CHECK(history.observer().collective);
  const auto of_nodes = io::HistoryRecorder<2>(dir.path() / "h.csv", every_steps(5), {probes[0]}).observer();
  CHECK_FALSE(of_nodes.reads_element_states);
  CHECK_FALSE(of_nodes.collective);
  sim.add_observer(history);
  for (int s = 0; s < 20; ++s) sim.step();
  sim.finish();
  const std::string csv = test::read_text(dir.path() / "history.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  CHECK(header ==
        "step,time,top_force,syy,kinetic,strain,plastic,damping,contact,friction,external_work,n_elements,n_particles,"
        "n_contacts,conversion,balance_error,unbalanced_ratio,dt,hourglass");
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 1 + 5);  // steps 0, 5, 10, 15, 20
  const auto last = history.last_probe_values();
  REQUIRE(last.size() == 2);
  CHECK(last[0].second == Approx(io::group_reaction<2>(sim, sim.mesh().group("top"))[1]));
  CHECK(last[1].second < 0);  // compressed
  REQUIRE_THROWS_WITH(io::Probe<2>(sim.mesh(), "p", "top", "reaction_z"), Contains("unknown quantity 'reaction_z'"));
}
