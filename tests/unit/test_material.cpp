// LinearElastic: Hooke's law in Voigt form, its energy, and parameter checks.
#include "femdem/material/linear_elastic.hpp"

#include <catch2/catch.hpp>

using namespace femdem;
using Catch::Matchers::Contains;

TEST_CASE("LinearElastic adds λ tr(Δε) I + 2G Δε and stores ½ σ:C⁻¹:σ", "[unit][material]") {
  const Real E = 30e9, nu = 0.25;
  const LinearElastic m(2700, E, nu);
  const Real lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), G = E / (2 * (1 + nu));
  CHECK(m.elastic_moduli().lame() == Approx(lambda).epsilon(1e-14));
  CHECK(m.elastic_moduli().shear == Approx(G).epsilon(1e-14));
  CHECK(m.elastic_moduli().young() == Approx(E).epsilon(1e-14));
  CHECK(m.elastic_moduli().poisson() == Approx(nu).epsilon(1e-14));
  // 3D: a general strain increment from zero stress
  Voigt<3> s = Voigt<3>::Zero(), de;
  de << 1e-4, -2e-4, 0.5e-4, 3e-4, -1e-4, 2e-4;
  LinearElastic::State st;
  CHECK(m.update(s, de, st) == 0.0);
  const Real tr = de[0] + de[1] + de[2];
  for (int k = 0; k < 3; ++k) CHECK(s[k] == Approx(lambda * tr + 2 * G * de[k]).epsilon(1e-14));
  for (int k = 3; k < 6; ++k) CHECK(s[k] == Approx(2 * G * de[k]).epsilon(1e-14));
  // the stored energy is ½ σ : ε
  CHECK(m.strain_energy_density(s, st) == Approx(0.5 * double_dot<3>(s, de)).epsilon(1e-13));
  // 2D plane strain: ε_zz = 0 yet σ_zz = λ tr
  Voigt<2> s2 = Voigt<2>::Zero(), de2;
  de2 << 1e-4, 0, 0, 0;
  m.update(s2, de2, st);
  CHECK(s2[0] == Approx((lambda + 2 * G) * 1e-4).epsilon(1e-14));
  CHECK(s2[2] == Approx(lambda * 1e-4).epsilon(1e-14));
  CHECK(m.strain_energy_density(s2, st) == Approx(0.5 * s2[0] * 1e-4).epsilon(1e-13));
}

TEST_CASE("LinearElastic rejects non-physical parameters with the fix", "[unit][material][errors]") {
  REQUIRE_THROWS_WITH(LinearElastic(-1, 1e9, 0.2), Contains("LinearElastic density: must be positive (got -1)"));
  REQUIRE_THROWS_WITH(LinearElastic(1000, 0, 0.2), Contains("LinearElastic young_modulus: must be positive (got 0)"));
  REQUIRE_THROWS_WITH(LinearElastic(1000, 1e9, 0.5), Contains("LinearElastic poisson_ratio: must lie in (-1, 0.5) (got 0.5)") && Contains("0.49"));
  REQUIRE_THROWS_AS(LinearElastic(1000, 1e9, -1.0), InputError);
}
