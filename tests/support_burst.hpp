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
  sim.set_checks({.energy_interval = 13});
}

template <int Dim>
Mesh<Dim> block() {
  if constexpr (Dim == 2) return structured_rectangle({0.02, 0.04}, 6, 12, CellShape::triangle);
  else return structured_box({0.02, 0.02, 0.04}, 3, 3, 6, CellShape::tet);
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
  const EnergyLedger e = sim.energy();
  for (Real v : {e.initial, e.external_work, e.kinetic, e.strain, e.plastic, e.damping, e.contact, e.friction, e.conversion,
                 e.internal_work, sim.time(), sim.time_step(), Real(sim.step_count()), Real(sim.n_converted()),
                 Real(sim.n_contacts()), Real(sim.n_particles())})
    f.push_back(v);
  return f;
}

}  // namespace femdem::test
