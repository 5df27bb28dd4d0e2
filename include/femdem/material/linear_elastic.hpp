#pragma once
/// \file material/linear_elastic.hpp
/// Isotropic linear elasticity (incremental Hooke's law on the objective stress rate).
#include "femdem/core/error.hpp"
#include "femdem/material/concepts.hpp"
#include "femdem/material/elastic_parameters.hpp"

#include <array>
#include <cmath>
#include <string>

namespace femdem {

class LinearElastic {
 public:
  struct State {};
  static constexpr bool is_elastic = true;
  static constexpr std::array<std::string_view, 0> state_field_names{};

  struct Parameters {
    Real density = 0, young_modulus = 0, poisson_ratio = 0;
  };
  /// The keys of a scene's `model = "linear-elastic"` table (core/parameters.hpp).
  static constexpr std::string_view scene_model = "linear-elastic";
  static constexpr auto parameter_keys() { return elastic_parameter_keys<Parameters>(); }
  /// Throws ParameterError for a density, modulus or P-wave speed outside the range of solids,
  /// or ν outside (-1, 0.5).
  static void validate(const Parameters& p) {
    check_parameter_ranges(p, parameter_keys(), "LinearElastic");
    check_wave_speed(p, "LinearElastic");
  }

  explicit LinearElastic(const Parameters& p) : LinearElastic(p.density, p.young_modulus, p.poisson_ratio) {}
  /// Throws ParameterError as validate() does.
  LinearElastic(Real density, Real young_modulus, Real poisson_ratio)
      : density_(density), young_(young_modulus), poisson_(poisson_ratio) {
    validate({density, young_modulus, poisson_ratio});
    moduli_ = ElasticModuli::from_young_poisson(young_modulus, poisson_ratio);
    lambda_ = moduli_.lame();
    two_mu_ = 2 * moduli_.shear;
  }

  [[nodiscard]] Real density() const { return density_; }
  [[nodiscard]] Real young_modulus() const { return young_; }
  [[nodiscard]] Real poisson_ratio() const { return poisson_; }
  [[nodiscard]] ElasticModuli elastic_moduli() const { return moduli_; }
  [[nodiscard]] State initial_state(const PointInfo&) const { return {}; }

  /// N = voigt_size<Dim>: 4 in 2D, 6 in 3D (a template on N deduces both).
  template <int N>
  Real update(VoigtN<N>& stress, const VoigtN<N>& dstrain, State&) const {
    const Real lt = lambda_ * (dstrain[0] + dstrain[1] + dstrain[2]);
    for (int k = 0; k < 3; ++k) stress[k] += lt + two_mu_ * dstrain[k];
    for (int k = 3; k < N; ++k) stress[k] += two_mu_ * dstrain[k];
    return 0;
  }

  /// ½ σ : C⁻¹ : σ; valid for 3D, plane strain (ε_zz = 0 follows) and plane stress (σ_zz = 0).
  template <int N>
  [[nodiscard]] Real strain_energy_density(const VoigtN<N>& s, const State&) const {
    Real shear2 = 0;
    for (int k = 3; k < N; ++k) shear2 += s[k] * s[k];
    return ((s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) -
            2 * poisson_ * (s[0] * s[1] + s[1] * s[2] + s[2] * s[0]) + 2 * (1 + poisson_) * shear2) /
           (2 * young_);
  }

  [[nodiscard]] Real state_field(const State&, int) const { return 0; }
  [[nodiscard]] bool reached_limit(const State&) const { return false; }

 private:
  Real density_, young_, poisson_;
  ElasticModuli moduli_;
  Real lambda_ = 0, two_mu_ = 0;
};

static_assert(Material<LinearElastic, 2> && Material<LinearElastic, 3>);

}  // namespace femdem
