#pragma once
/// \file particle_simulator.hpp
/// A Simulator of particles only (DEM without a mesh), with no material to name:
///
///     ParticleSimulator<3, contact::HertzMindlin<3>> sim({.gravity = {0, 0, -9.81}});
///     sim.set_contact_law(contact::HertzMindlin<3>(params));
///     sim.particles().add(x, radius, density);
///     while (sim.time() < 1.0) sim.step();
#include "femdem/material/concepts.hpp"
#include "femdem/simulator.hpp"

namespace femdem {

template <int Dim, class ContactLaw, class DampingPolicy = ShippedDamping>
using ParticleSimulator = Simulator<Dim, NoMaterial, ContactLaw, NoConversion, DampingPolicy>;

}  // namespace femdem
