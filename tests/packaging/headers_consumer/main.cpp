// Header-only femdem: a material kernel on its own. A uniaxial strain ε_xx on linear elastic
// rock gives σ_xx = (λ + 2G) ε and σ_yy = σ_zz = λ ε.
#include <femdem/material/linear_elastic.hpp>
#include <femdem/material/mohr_coulomb_softening.hpp>

#include <cmath>
#include <cstdio>

int main() {
  using namespace femdem;
  const LinearElastic rock(2700, 30e9, 0.25);
  Voigt<2> stress = Voigt<2>::Zero(), strain = Voigt<2>::Zero();
  strain[0] = 1e-4;
  LinearElastic::State state;
  rock.update(stress, strain, state);
  const ElasticModuli m = rock.elastic_moduli();
  const double error = std::abs(stress[0] - m.p_wave() * 1e-4) / (m.p_wave() * 1e-4) +
                       std::abs(stress[1] - m.lame() * 1e-4) / (m.lame() * 1e-4);
  std::printf("headers consumer: sigma_xx %.6g Pa (closed form %.6g), relative error %.1e\n", stress[0],
              m.p_wave() * 1e-4, error);
  return error < 1e-12 ? 0 : 1;
}
