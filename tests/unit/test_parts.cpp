// The Simulator's parts on their own: NodeSet, Solid, StableStepBound, Converter, ObserverList
// and the facet geometry, each against closed forms (a custom driver composes them the same way).
#include "support_fem.hpp"

#include "femdem/conversion/converter.hpp"
#include "femdem/fem/node_set.hpp"
#include "femdem/fem/solid.hpp"
#include "femdem/geometry/facet.hpp"
#include "femdem/observer.hpp"
#include "femdem/time/stable_step_bound.hpp"

#include <catch2/catch.hpp>

using namespace femdem;

TEST_CASE("NodeSet: kinetic energy, FLAC's unbalanced-force ratio, the first bad node, a checkpoint", "[unit][parts]") {
  NodeSet<2> n;
  n.reset(std::vector<Real>{0, 0, 1, 0, 0, 1});
  REQUIRE(n.size() == 3);
  CHECK(n.x == std::vector<Real>{0, 0, 1, 0, 0, 1});
  n.mass = {2, 3, 4};
  n.v = {1, 0, 0, 2, 3, 4};
  CHECK(n.kinetic_energy() == Approx(0.5 * (2 * 1 + 3 * 4 + 4 * 25)));
  // node 0 free with |f_ext - f_int| = 5, node 1 fixed (inv_mass 0), node 2 balanced
  n.inv_mass = {0.5, 0.5, 0, 0, 0.25, 0.25};
  n.f_ext = {3, 4, 0, 0, 1, 0};
  n.f_int = {0, 0, 6, 8, 1, 0};
  const Real mean_internal = (0 + 10 + 1) / 3.0;
  CHECK(n.unbalanced_force_ratio() == Approx(5 / mean_internal));
  CHECK(n.first_not_finite() == -1);
  n.v[5] = std::nan("");
  CHECK(n.first_not_finite() == 2);
  n.v[5] = 4;
  CheckpointWriter w;
  n.serialize(w);
  NodeSet<2> back;
  back.reset(std::vector<Real>(6, 9.0));
  CheckpointReader r(w.bytes(), "nodes");
  back.serialize(r);
  r.expect_end();
  CHECK(back.v == n.v);
  CHECK(back.mass == n.mass);
  CHECK(back.f_int == n.f_int);
  // a checkpoint of another mesh's size is refused
  NodeSet<2> other;
  other.reset(std::vector<Real>(8, 0.0));
  CheckpointReader r2(w.bytes(), "nodes");
  CHECK_THROWS_AS(other.serialize(r2), InputError);
}

TEST_CASE("Solid: masses, a uniform shear stress's strain energy, queries by name", "[unit][parts]") {
  const Mesh<2> mesh = structured_rectangle(Vec<2>(2, 1), 4, 2, CellShape::triangle);
  const Real E = 30e9, nu = 0.25, rho = 2700, t = 0.5, G = E / (2 * (1 + nu));
  Solid<2, LinearElastic> solid(mesh, {Plane::strain, t, 1});
  CHECK_THROWS_WITH(solid.check_materials(mesh), Catch::Contains("has no material"));
  solid.set_material(mesh, "body", LinearElastic(rho, E, nu));
  solid.check_materials(mesh);
  solid.allocate(mesh);
  NodeSet<2> nodes;
  nodes.reset(mesh.reference_positions());
  solid.add_masses(mesh, nodes);
  Real total = 0;
  for (Real m : nodes.mass) total += m;
  CHECK(total == Approx(rho * 2 * 1 * t).epsilon(1e-12));
  int node_element_count = 0;  // each Tri3 counted at its three nodes
  for (auto c : nodes.n_elements) node_element_count += c;
  CHECK(node_element_count == 3 * mesh.n_elements());
  // τ on every element: w = τ² / (2G) per unit volume
  const Real tau = 1e6;
  Voigt<2> s = Voigt<2>::Zero();
  s[3] = tau;
  solid.set_stress(mesh, mesh.group("body"), s);
  CHECK(solid.strain_energy(mesh, nodes.x) == Approx(tau * tau / (2 * G) * 2 * t).epsilon(1e-12));
  CHECK(solid.element_stress(mesh, ElementId(3))[3] == tau);
  CHECK(solid.stress(mesh, ElementId(0), 0)[3] == tau);
  CHECK(solid.energy_floor(mesh) == Approx(1e-14 * E * 2 * t));
  // the element pass of a rigid translation leaves the stress and gives no net force
  std::fill(nodes.f_int.begin(), nodes.f_int.end(), 0);
  for (std::size_t i = 0; i < nodes.v.size(); i += 2) nodes.v[i] = 1;
  const auto pass = solid.element_pass<true>(mesh, nodes, 1e-6);
  Real fx = 0;
  for (std::size_t i = 0; i < nodes.f_int.size(); i += 2) fx += nodes.f_int[i];
  CHECK(std::abs(fx) < 1e-9 * tau);
  CHECK(pass.inverted == -1);
  CHECK(Solid<2, MohrCoulombSoftening>::state_field_index("cohesion") == 2);
  CHECK(Solid<2, MohrCoulombSoftening>::state_field_index("no such field") == -1);
  CHECK_THROWS_WITH(solid.set_material(mesh, "left", LinearElastic(rho, E, nu)), Catch::Contains("has no elements"));
}

TEST_CASE("StableStepBound: below the assembled critical step, the contacts' bound, the refusal", "[unit][parts]") {
  const LinearElastic mat(2700, 30e9, 0.25);
  const Mesh<2> mesh = test::jittered_mesh<2>(CellShape::triangle, 6, 1);
  Solid<2, LinearElastic> solid(mesh, {Plane::strain, 1, 1});
  solid.set_material(mesh, "body", mat);
  solid.allocate(mesh);
  time::StableStepBound<2> bound;
  bound.evaluate(mesh, solid, mesh.reference_positions(), 1, nullptr);
  const Real exact = 2 / std::sqrt(test::assembled_max_eigenvalue<2>(mesh, mat, false));
  CHECK(bound.dt() <= exact * (1 + 1e-12));
  CHECK(bound.dt() >= 0.8 * exact);
  CHECK(!bound.set_by_contacts());
  CHECK_THAT(bound.cause(mesh, nullptr), Catch::Contains("element"));
  // the damping factor scales the elements' bound
  time::StableStepBound<2> damped;
  damped.evaluate(mesh, solid, mesh.reference_positions(), 0.5, nullptr);
  CHECK(damped.dt() == Approx(0.5 * bound.dt()).epsilon(1e-14));
  // stiffer particle contacts take over: dt = 2 / √λ × the dashpot factor
  const Real lambda = 4 / (0.1 * bound.dt() * 0.1 * bound.dt());
  const time::ContactStiffness contacts{lambda, 0, {}, 1.0, 0.9};
  ParticleSet<2> particles(1);
  particles.add(Vec<2>(0.5, 0.5), 0.01, 2700);
  bound.combine(mesh, 1, &contacts);
  CHECK(bound.set_by_contacts());
  CHECK(bound.dt() == Approx(2 / std::sqrt(lambda) * 0.9).epsilon(1e-12));
  CHECK(bound.collision_step() == 1.0);
  CHECK_THAT(bound.cause(mesh, &particles), Catch::Contains("the contacts of particle 0"));
  CHECK_THROWS_WITH(bound.check(mesh, &particles, false, 2 * bound.dt(), true, 7),
                    Catch::Contains("exceeds the stable step bound"));
  bound.check(mesh, &particles, false, 0.5 * bound.dt(), true, 7);
  bound.check(mesh, &particles, true, 2 * bound.dt(), true, 7);  // the automatic step is not refused
}

TEST_CASE("Converter: released forces fall linearly, a new particle shrinks to clear a face in its void", "[unit][parts]") {
  Converter<2, InscribedParticle> c;
  c.release_time = 1;
  c.releases.push_back({0, 1, {0, 1}, {2, 0, 0, -4}});
  const std::vector<Real> v{1, 0, 0, 0.5};
  std::vector<Real> work{0.25, 0};  // per node, added to: node 0's force (2, 0), node 1's (0, -4)
  c.book_release_work(v, 0.5, work.data());
  CHECK(work == std::vector<Real>{0.25 + 0.5 * 2 * 1, 0.5 * (-4) * 0.5});
  const std::uint8_t counted[2] = {0, 1};  // (on ranks: the nodes this rank counts)
  c.book_release_work(v, 1, work.data(), counted);
  CHECK(work == std::vector<Real>{0.25 + 0.5 * 2 * 1, 0.5 * (-4) * 0.5 + (-4) * 0.5});
  std::vector<Real> f_int(4, 0);
  const std::vector<Real> mass{1, 1};
  c.apply_releases(0.25, mass, f_int);
  CHECK(c.releases.front().scale == Approx(0.75));
  CHECK(f_int == std::vector<Real>{1.5, 0, 0, -3});
  c.apply_releases(1.0, mass, f_int);  // reached zero: dropped
  CHECK(c.releases.empty());
  // an element's particle, queued and placed next to a facet that reaches into its void
  const Mesh<2> mesh = structured_rectangle(Vec<2>(1, 1), 1, 1, CellShape::triangle);
  const auto& b = mesh.block<Tri3>();
  conversion::Corners<Tri3, 2> xe, ve = conversion::Corners<Tri3, 2>::Zero();
  for (int a = 0; a < 3; ++a) xe.col(a) = mesh.reference_position(NodeId(b.nodes(0)[a]));
  const Eigen::Matrix<Real, 3, 1> share = Eigen::Matrix<Real, 3, 1>::Constant(1);
  c.queue_particles<Tri3>(5, 0.1, ElementId(0), 0, 0, xe, ve, share, {}, Voigt<2>::Zero());
  REQUIRE(c.events.size() == 1);
  CHECK(c.events[0].mass == 3);
  CHECK(c.events[0].step == 5);
  // the seed's particle sits at the centroid, its radius the distance to the nearest side
  const Vec<2> centroid = (xe.col(0) + xe.col(1) + xe.col(2)) / 3;
  const Real r0 = conversion::distance_to_faces<Tri3, 2>(xe, centroid);
  // a facet crossing the void at r0 / 2 from the centre
  std::vector<Real> x{centroid.x() - 1, centroid.y() + 0.5 * r0, centroid.x() + 1, centroid.y() + 0.5 * r0};
  Facet f;
  f.size = 2;
  f.nodes = {0, 1, -1, -1};
  const std::vector<Facet> facets{f};
  ParticleSet<2> particles(1);
  c.place(facets, x, particles);
  REQUIRE(particles.size() == 1);
  CHECK(c.n_limited == 1);
  CHECK((particles.position(ParticleId(0)) - centroid).norm() < 1e-15);
  CHECK(particles.radius()[0] == Approx((1 - conversion::radius_clearance) * 0.5 * r0).epsilon(1e-12));
  CHECK(particles.mass()[0] == Approx(3));
}

TEST_CASE("ObserverList: due by seconds and by steps, initial, finish", "[unit][parts]") {
  Simulator<2, LinearElastic> sim(structured_rectangle(Vec<2>(1, 1), 1, 1));
  ObserverList<2> list;
  int by_time = 0, by_steps = 0, finished = 0;
  list.add({every_seconds(0.1), [&](const SimulatorView<2>&) { ++by_time; }, {}, {}, {}});
  list.add({every_steps(3), [&](const SimulatorView<2>&) { ++by_steps; }, [&](const SimulatorView<2>&) { ++finished; }, {}, {}});
  list.add({at_end(), [&](const SimulatorView<2>&) { FAIL("an at_end observer is not observed"); }, {}, {}, {}});
  list.restart();
  list.observe_due(sim, 0, 0, true);
  CHECK(by_time == 1);
  CHECK(by_steps == 1);
  const Real dt = 0.03;
  int due_steps = 0;
  for (Index s = 0; s < 34; ++s) {  // to t = 1.02
    const bool due = list.due_after_step(Real(s) * dt, dt, s);
    const int calls_before = by_time + by_steps;
    list.observe_due(sim, Real(s + 1) * dt, s + 1, false);
    CHECK(due == (by_time + by_steps > calls_before));  // announced exactly when a call follows
    due_steps += due;
  }
  CHECK(by_time == 1 + 10);   // t = 0.1, 0.2, ..., 1.0 (the first step at or past each)
  CHECK(by_steps == 1 + 11);  // steps 3, 6, ..., 33
  CHECK(due_steps == 18);     // the union: 10 time marks and 11 step marks, three shared (steps 24, 27, 30)
  list.finish(sim);
  CHECK(finished == 1);
}

TEST_CASE("ObserverList on the ranks after the first: only every-rank observers are called, all schedules move", "[unit][parts]") {
  Simulator<2, LinearElastic> sim(structured_rectangle(Vec<2>(1, 1), 1, 1));
  ObserverList<2> list;
  int first_only = 0, every = 0, finished_first = 0, finished_every = 0;
  list.add({every_steps(2), [&](const SimulatorView<2>&) { ++first_only; }, [&](const SimulatorView<2>&) { ++finished_first; }, {}, {}});
  list.add({every_steps(2), [&](const SimulatorView<2>&) { ++every; }, [&](const SimulatorView<2>&) { ++finished_every; }, {}, {}},
           ObservedOn::every_rank);
  list.restart();
  for (Index s = 0; s <= 10; ++s) list.observe_due(sim, 0, s, s == 0, false);  // a rank after the first
  CHECK(first_only == 0);
  CHECK(every == 6);  // steps 0, 2, 4, 6, 8, 10
  list.finish(sim, false);
  CHECK(finished_first == 0);
  CHECK(finished_every == 1);
  list.observe_due(sim, 0, 11, false, true);  // the schedules moved on there too: step 12 is next
  CHECK(first_only == 0);
  list.observe_due(sim, 0, 12, false, true);
  CHECK(first_only == 1);
  CHECK(every == 7);
}

TEST_CASE("ObserverList: which due observers read element states (a run on ranks shares them only then)", "[unit][parts]") {
  ObserverList<2> list;
  Observer<2> nodes_only{every_steps(4), [](const SimulatorView<2>&) {}, {}, {}, {}, false};
  Observer<2> stresses{every_steps(6), [](const SimulatorView<2>&) {}, {}, {}, {}, true};
  list.add(nodes_only);
  list.add(stresses);
  list.restart();
  CHECK(list.due_now(0, 0, true));
  CHECK(list.due_now(0, 0, true, true));  // initially every observer is due
  Simulator<2, LinearElastic> sim(structured_rectangle(Vec<2>(1, 1), 1, 1));
  std::vector<Index> due, due_reading;
  for (Index s = 0; s <= 12; ++s) {
    if (list.due_now(0, s, s == 0)) due.push_back(s);
    if (list.due_now(0, s, s == 0, true)) due_reading.push_back(s);
    list.observe_due(sim, 0, s, s == 0);
  }
  CHECK(due == std::vector<Index>{0, 4, 6, 8, 12});
  CHECK(due_reading == std::vector<Index>{0, 6, 12});
  CHECK(Observer<2>{}.reads_element_states);  // an observer that does not say may read any
}

TEST_CASE("facet geometry: nearest points of segments, loops, bilinear patches, distance to a triangle", "[unit][parts]") {
  using geometry::segment_parameter;
  CHECK(segment_parameter<2>(Vec<2>(0.25, 1), Vec<2>(0, 0), Vec<2>(1, 0)) == 0.25);
  CHECK(segment_parameter<2>(Vec<2>(-1, 1), Vec<2>(0, 0), Vec<2>(1, 0)) == 0);
  CHECK(segment_parameter<2>(Vec<2>(3, 1), Vec<2>(0, 0), Vec<2>(2, 0)) == 1);
  const Vec<3> a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  CHECK(geometry::squared_distance_to_triangle(Vec<3>(0.2, 0.2, 0.5), a, b, c) == Approx(0.25));
  CHECK(geometry::squared_distance_to_triangle(Vec<3>(2, 0, 0), a, b, c) == Approx(1));
  CHECK(geometry::squared_distance_to_triangle(Vec<3>(1, 1, 0), a, b, c) == Approx(0.5));
  // a warped quadrilateral: corners at z = 0 except one at z = 0.4
  const std::array<Vec<3>, 4> q{Vec<3>(0, 0, 0), Vec<3>(1, 0, 0), Vec<3>(1, 1, 0.4), Vec<3>(0, 1, 0)};
  const Vec<3> x(0.5, 0.5, 1);
  const geometry::PatchPoint p = geometry::nearest_on_patch(x, q);
  // at the nearest point of the patch, x − X is normal to both tangents
  CHECK(std::abs((x - p.point).dot(p.tangent_xi)) < 1e-10);
  CHECK(std::abs((x - p.point).dot(p.tangent_eta)) < 1e-10);
  Real w = 0;
  for (Real wi : p.weights) w += wi;
  CHECK(w == Approx(1));
  // outside the quad: its nearest edge point, and its corner
  const std::array<Vec<3>, 4> flat{Vec<3>(0, 0, 0), Vec<3>(1, 0, 0), Vec<3>(1, 1, 0), Vec<3>(0, 1, 0)};
  CHECK((geometry::nearest_on_quad(Vec<3>(0.3, -1, 0.5), flat) - Vec<3>(0.3, 0, 0)).norm() < 1e-15);
  CHECK((geometry::nearest_on_quad(Vec<3>(2, 2, 0), flat) - Vec<3>(1, 1, 0)).norm() == 0);
  CHECK((geometry::nearest_on_quad(Vec<3>(0.3, 0.6, 0.5), flat) - Vec<3>(0.3, 0.6, 0)).norm() < 1e-15);
}
