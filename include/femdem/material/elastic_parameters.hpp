#pragma once
/// \file material/elastic_parameters.hpp
/// The isotropic elastic constants every shipped material takes (density, E, ν), declared once
/// (core/parameters.hpp): the ranges of real solids, and the P-wave speed they give, which sets
/// the stable step (outside its range the step is absurd: 1e149 s, or 1e-20 s).
#include "femdem/core/parameters.hpp"

#include <cmath>

namespace femdem {

/// The ranges of the elastic constants (SI): wide enough for every solid and for mass scaling
/// (density × 1e8), narrow enough that no arithmetic of the model overflows.
inline constexpr ParameterRange solid_density = between(1e-1, 1e12, "the densities of solids, mass scaling included");
inline constexpr ParameterRange solid_modulus = between(1, 1e14, "the moduli of solids (diamond: 1.2e12 Pa)");
inline constexpr ParameterRange poisson_ratio_range = {-1, 0.5, true, true, {}};
inline constexpr Real min_wave_speed = 1e-3, max_wave_speed = 1e5;  // m/s

/// The keys density, young_modulus, poisson_ratio of a Parameters P with those members.
template <class P>
[[nodiscard]] constexpr std::array<ParameterKey<P>, 3> elastic_parameter_keys() {
  using K = ParameterKey<P>;
  return {K::number("density", &P::density, required, solid_density, "give the mass density in kg/m^3 (e.g. 2700)"),
          K::number("young_modulus", &P::young_modulus, required, solid_modulus, "give Young's modulus in Pa (e.g. 30e9)"),
          K::number("poisson_ratio", &P::poisson_ratio, required, poisson_ratio_range,
                    "0.5 is incompressible, which explicit elements cannot represent: use at most 0.49")};
}

/// The P-wave speed √(E(1−ν)/((1+ν)(1−2ν))/ρ) within the range of solids (after the keys' ranges).
template <class P>
void check_wave_speed(const P& p, std::string_view policy) {
  const Real nu = p.poisson_ratio;
  const Real cp = std::sqrt(p.young_modulus * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) / p.density);
  if (!(cp >= min_wave_speed && cp <= max_wave_speed))
    throw ParameterError(policy, "young_modulus",
                         fmt::format("and density = {:g} give a P-wave speed of {:.3g} m/s, outside {:g} to {:g} m/s "
                                     "(rock: 2000 to 6000 m/s)",
                                     p.density, cp, min_wave_speed, max_wave_speed),
                         "check the units of young_modulus (Pa) and density (kg/m^3)");
}

}  // namespace femdem
