#pragma once
// A conversion burst: a brittle block of the seed's rock compressed fast between platens, whose
// elements convert within a few hundred steps while the particles touch each other, the
// block's faces and a wall — conversion, the three kinds of contact and face contact in one
// small run. Shared by the checkpoint and determinism tests, with the fingerprint they compare.
#include "femdem/femdem.hpp"
#include "support_rock.hpp"

#include <cstring>
#include <span>
#include <vector>

namespace femdem::test {

template <int Dim>
using BurstLaw = contact::LinearSpringMohrCoulomb<Dim>;
template <int Dim, class Rule>
using RockSim = Simulator<Dim, MohrCoulombSoftening, BurstLaw<Dim>, Rule>;

/// The burst's set-up (the same for a run and its restart).
template <int Dim, class Rule>
void set_up(RockSim<Dim, Rule>& sim) {
  auto rock = test::seed_rock();
  rock.shear_strain_limit = 2e-4;
  rock.tensile_strain_limit = 5e-5;
  sim.set_material("body", MohrCoulombSoftening(rock));
  typename BurstLaw<Dim>::Parameters prm;
  prm.normal_stiffness = 2e13;
  prm.shear_stiffness = 8e12;
  prm.friction_angle = 40;
  prm.damping_ratio = 0.1;
  sim.set_contact_law(BurstLaw<Dim>(prm));
  sim.set_face_contact(true);
  const char* top = Dim == 2 ? "top" : "zmax";
  const char* bottom = Dim == 2 ? "bottom" : "zmin";
  sim.prescribe_velocity(top, Axis(Dim - 1), -0.5, 2e-5);
  sim.prescribe_velocity(bottom, Axis(Dim - 1), 0.5, 2e-5);
  sim.fix(bottom, Axis::x);
  Vec<Dim> wall_point = Vec<Dim>::Zero(), wall_normal = Vec<Dim>::Zero();
  wall_point[0] = -0.002;
  wall_normal[0] = 1;
  sim.add_wall(wall_point, wall_normal);
  sim.set_damping(LocalDamping{0.7});
  sim.set_release_time(2e-6);
  // the stable bound evaluated every 50 steps, not only at conversions (when every rank holds
  // every node): on ranks the periodic one reads the other parts' nodes too
  sim.set_checks({.energy_interval = 13, .time_step_interval = 50});
}

/// The block: Tri3 in 2D; Tet4 in 3D, or one-point hexahedra (Hex8R) with `hexahedra`.
template <int Dim>
Mesh<Dim> block(bool hexahedra = false) {
  if constexpr (Dim == 2) {
    (void)hexahedra;
    return structured_rectangle({0.02, 0.04}, 6, 12, CellShape::triangle);
  } else {
    if (!hexahedra) return structured_box({0.02, 0.02, 0.04}, 3, 3, 6, CellShape::tet);
    // nodes moved by up to 15 % of a cell (a fixed pattern), so that the elements fail one by one
    Mesh<3> m = structured_box({0.02, 0.02, 0.04}, 4, 4, 8, CellShape::hex, Vec<3>::Zero(), [](const Vec<3>& X) {
      const Real h = 0.005, inside = X[0] > 1e-9 && X[0] < 0.02 - 1e-9 && X[1] > 1e-9 && X[1] < 0.02 - 1e-9 ? 1 : 0;
      return Vec<3>(X + 0.15 * h * inside * Vec<3>(std::sin(1e3 * X[1] + 2e3 * X[2]), std::cos(1.3e3 * X[0] + 7e2 * X[2]), 0));
    });
    m.set_hex_integration(HexIntegration::reduced);
    return m;
  }
}

template <class T>
bool same_bits(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

/// Everything the comparison looks at, as bytes.
template <int Dim, class Rule>
std::vector<Real> fingerprint(const RockSim<Dim, Rule>& sim) {
  std::vector<Real> f(sim.positions().begin(), sim.positions().end());
  f.insert(f.end(), sim.velocities().begin(), sim.velocities().end());
  for (Index e = 0; e < sim.mesh().n_elements(); ++e) {
    const auto s = sim.element_stress(ElementId(e));
    f.insert(f.end(), s.data(), s.data() + s.size());
    f.push_back(sim.element_state_field(ElementId(e), 0));
  }
  const auto& p = sim.particles();
  f.insert(f.end(), p.positions().begin(), p.positions().end());
  f.insert(f.end(), p.velocities().begin(), p.velocities().end());
  f.insert(f.end(), p.angular_velocities().begin(), p.angular_velocities().end());
  f.insert(f.end(), p.forces().begin(), p.forces().end());
  for (const auto& c : sim.contact_detector().contacts()) f.insert(f.end(), c.force.data(), c.force.data() + Dim);
  // the stable bound and the element that sets it (on ranks each evaluates an equal share)
  f.push_back(sim.stable_time_step().dt);
  f.push_back(Real(sim.stable_time_step().element));
  const EnergyLedger e = sim.energy();
  for (Real v : {e.initial, e.external_work, e.kinetic, e.strain, e.hourglass, e.plastic, e.damping, e.contact, e.friction, e.conversion,
                 e.internal_work, sim.time(), sim.time_step(), Real(sim.step_count()), Real(sim.n_converted()),
                 Real(sim.n_contacts()), Real(sim.n_particles())})
    f.push_back(v);
  return f;
}

}  // namespace femdem::test
