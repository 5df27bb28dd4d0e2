#pragma once
// The seed's rock (E 30 GPa, ν 0.25, ρ 2700, C0 3 MPa, T0 1 MPa, φ 40°, ψ 10°, ē^ps 1 %, ē^pt 0.1 %),
// shared by the Mohr–Coulomb tests.
#include "femdem/material/mohr_coulomb_softening.hpp"

namespace femdem::test {

inline MohrCoulombSoftening::Parameters seed_rock() {
  MohrCoulombSoftening::Parameters p;
  p.density = 2700;
  p.young_modulus = 30e9;
  p.poisson_ratio = 0.25;
  p.cohesion = 3e6;
  p.tensile_strength = 1e6;
  p.friction_angle = 40;
  p.dilation_angle = 10;
  p.shear_strain_limit = 0.01;
  p.tensile_strain_limit = 0.001;
  return p;
}

}  // namespace femdem::test
