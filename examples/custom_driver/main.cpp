// A custom driver: build a mesh in code, compose a Simulator, own the loop, print a result.
// An end-loaded cantilever (1 m x 0.1 m, plane stress) relaxed to rest with local damping;
// beam theory gives a tip deflection of P L^3 / (3 E I) + P L / (k G A).
#include <femdem/femdem.hpp>

#include <fmt/format.h>

using namespace femdem;

int main() {
  const Real L = 1.0, H = 0.1, E = 10e9, nu = 0.3, P = 1e4;
  Mesh<2> mesh = structured_rectangle({L, H}, 40, 4, CellShape::quad);  // groups: body, left, right, ...

  Simulator<2, LinearElastic> sim(std::move(mesh), {.plane = Plane::stress, .thickness = 1.0});
  sim.set_material("body", LinearElastic(/*density*/ 2000, E, nu));
  sim.fix("left", {Axis::x, Axis::y});
  sim.apply_traction("right", Vec<2>(0, -P / H), /*ramp_time*/ 5e-3);
  sim.set_damping(LocalDamping{0.8});
  sim.use_automatic_time_step(0.9);

  while (sim.time() < 5e-3 || sim.unbalanced_force_ratio() > 1e-6) sim.step();  // the user owns the loop

  Real tip = 0;
  const Group& right = sim.mesh().group("right");
  for (NodeId n : right.nodes) tip += sim.displacement(n)[1] / Real(right.nodes.size());
  const Real I = H * H * H / 12, G = E / (2 * (1 + nu));
  const Real beam = P * L * L * L / (3 * E * I) + P * L / (5.0 / 6 * G * H);
  fmt::print("custom driver: tip deflection {:.4f} mm after {} steps (beam theory {:.4f} mm, {:.1f} %)\n", -1e3 * tip,
             sim.step_count(), 1e3 * beam, 100 * (-tip - beam) / beam);
  return 0;
}
