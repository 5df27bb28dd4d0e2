#pragma once
/// \file contact/laws/linear_spring_parameters.hpp
/// The parameters of the seed's contact law (LinearSpringMohrCoulomb, of either dimension) and
/// their keys (core/parameters.hpp): what a scene's [contact] table gives the law.
#include "femdem/core/parameters.hpp"

namespace femdem::contact {

struct LinearSpringParameters {
  Real normal_stiffness = 0;  ///< Pa/m (force per overlap per contact area)
  Real shear_stiffness = 0;   ///< Pa/m
  Real friction_angle = 0;    ///< degrees
  Real cohesion = 0;          ///< Pa, of a bonded contact
  Real tensile_strength = 0;  ///< Pa, of a bonded contact
  Real damping_ratio = 0;     ///< normal dashpot, fraction of critical
  bool dashpot_may_pull = false;
};

/// Contact stiffnesses per area a scene may give: about E / h (1e13 Pa/m for rock and 3 mm).
inline constexpr ParameterRange contact_stiffness_range =
    between(1, 1e19, "the stiffnesses per area of contacts (about E / h: 1e13 Pa/m for rock and 3 mm)");

[[nodiscard]] constexpr auto linear_spring_parameter_keys() {
  using K = ParameterKey<LinearSpringParameters>;
  using P = LinearSpringParameters;
  return std::array{
      K::number("normal_stiffness", &P::normal_stiffness, required, contact_stiffness_range,
                "give the normal stiffness per unit area in Pa/m"),
      K::number("shear_stiffness", &P::shear_stiffness, optional_key,
                {0, contact_stiffness_range.hi, false, false, {}},
                "give the shear stiffness per unit area in Pa/m, of the order of the normal one (0: frictionless)"),
      K::number("friction_angle", &P::friction_angle, optional_key, from_below(0, 90), "give the friction angle in degrees"),
      K::number("cohesion", &P::cohesion, optional_key, finite_at_least(0), "give the cohesion of a bonded contact in Pa (0: none)"),
      K::number("tensile_strength", &P::tensile_strength, optional_key, finite_at_least(0),
                "give the tensile strength of a bonded contact in Pa (0: none)"),
      K::number("damping_ratio", &P::damping_ratio, optional_key, from_below(0, 1),
                "give the fraction of critical damping of the normal dashpot, in [0, 1)"),
      K::flag("dashpot_may_pull", &P::dashpot_may_pull, "let the normal dashpot pull (true) or clip the force at 0")};
}

/// The ranges of linear_spring_parameter_keys(). Throws ParameterError.
inline void validate_linear_spring(const LinearSpringParameters& p) {
  check_parameter_ranges(p, linear_spring_parameter_keys(), "contact law");
}

}  // namespace femdem::contact
