// MohrCoulombSoftening: the return mapping in every zone against hand-computed corrections.
// Rock of the seed: E 30 GPa, ν 0.25 (α1 = 36 GPa, α2 = 12 GPa), C0 3 MPa, T0 1 MPa, φ 40°, ψ 10°.
#include "femdem/femdem.hpp"
#include "support_rock.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <numbers>
#include <random>
#include <vector>

using namespace femdem;

namespace {
using test::seed_rock;

const Real a1 = 36e9, a2 = 12e9;
const Real n_phi = (1 + std::sin(40 * std::numbers::pi / 180)) / (1 - std::sin(40 * std::numbers::pi / 180));
const Real n_psi = (1 + std::sin(10 * std::numbers::pi / 180)) / (1 - std::sin(10 * std::numbers::pi / 180));
const Real C0 = 3e6, T0 = 1e6;

Real f_shear(const std::array<Real, 3>& s, Real C = C0) { return s[0] - s[2] * n_phi + 2 * C * std::sqrt(n_phi); }

/// Applies the material to a principal (diagonal) trial stress with no strain increment.
struct Result {
  std::array<Real, 3> s;
  Real work;
  MohrCoulombSoftening::State state;
};
Result correct(const std::array<Real, 3>& trial) {
  const MohrCoulombSoftening m(seed_rock());
  auto st = m.initial_state({0.01});
  Voigt<3> s;
  s << trial[0], trial[1], trial[2], 0, 0, 0;
  const Real w = m.update(s, Voigt<3>(Voigt<3>::Zero()), st);
  return {{s[0], s[1], s[2]}, w, st};
}

void check_close(const std::array<Real, 3>& got, const std::array<Real, 3>& expected) {
  for (int i = 0; i < 3; ++i) CHECK(got[std::size_t(i)] == Approx(expected[std::size_t(i)]).margin(1e-6 * 1e6));
}
}  // namespace

TEST_CASE("Mohr-Coulomb: inside the surface the response is elastic", "[unit][mohr_coulomb]") {
  const auto r = correct({-10e6, -5e6, -1e6});
  check_close(r.s, {-10e6, -5e6, -1e6});
  CHECK(r.work == 0);
  CHECK(r.state.e_ps == 0);
  CHECK(r.state.mode == 0);
  CHECK(MohrCoulombSoftening(seed_rock()).unconfined_strength() == Approx(12.867e6).epsilon(1e-4));
}

TEST_CASE("Mohr-Coulomb: a shear violation returns to f^s = 0 with non-associated flow", "[unit][mohr_coulomb]") {
  const std::array<Real, 3> t{-20e6, -5e6, -1e6};
  const Real fs = f_shear(t);
  REQUIRE(fs < 0);
  const Real ls = fs / ((a1 - a2 * n_psi) - (a2 - a1 * n_psi) * n_phi);
  const std::array<Real, 3> expected{t[0] - ls * (a1 - a2 * n_psi), t[1] - ls * a2 * (1 - n_psi), t[2] - ls * (a2 - a1 * n_psi)};
  const auto r = correct(t);
  check_close(r.s, expected);
  CHECK(std::abs(f_shear(r.s)) < 1e-6 * 1e6);
  // e^ps of pure shear flow: |λ^s| sqrt((1 + N_ψ + N_ψ²)/3), about 1.216 |λ^s| at ψ = 10°
  CHECK(r.state.e_ps == Approx(std::abs(ls) * std::sqrt((1 + n_psi + n_psi * n_psi) / 3)).epsilon(1e-12));
  CHECK(std::sqrt((1 + n_psi + n_psi * n_psi) / 3) == Approx(1.216).epsilon(1e-3));
  CHECK(r.state.e_pt == 0);
  CHECK(r.work == Approx(r.s[0] * ls + r.s[2] * (-ls * n_psi)).epsilon(1e-12));
  CHECK(r.work > 0);
  CHECK((r.state.mode & MohrCoulombSoftening::shear_now));
}

TEST_CASE("Mohr-Coulomb: a tension violation returns σ3 to the cutoff", "[unit][mohr_coulomb]") {
  const std::array<Real, 3> t{-1e6, 0.5e6, 2e6};
  REQUIRE(f_shear(t) > 0);
  const Real lt = (T0 - t[2]) / a1;
  const auto r = correct(t);
  check_close(r.s, {t[0] + lt * a2, t[1] + lt * a2, T0});
  CHECK(r.state.e_pt == Approx(-lt).epsilon(1e-12));
  CHECK(r.state.e_ps == 0);
  CHECK(r.work == Approx(T0 * -lt).epsilon(1e-12));
}

TEST_CASE("Mohr-Coulomb: both violated, the domain function h picks the correction", "[unit][mohr_coulomb]") {
  const Real alpha_p = std::sqrt(1 + n_phi * n_phi) + n_phi, sigma_p = T0 * n_phi - 2 * C0 * std::sqrt(n_phi);
  auto h = [&](const std::array<Real, 3>& s) { return s[2] - T0 + alpha_p * (s[0] - sigma_p); };
  {
    const std::array<Real, 3> t{-25e6, 0, 1.2e6};  // far along the compressive side: h < 0, shear
    REQUIRE(f_shear(t) < 0);
    REQUIRE(t[2] > T0);
    REQUIRE(h(t) <= 0);
    const auto r = correct(t);
    CHECK(std::abs(f_shear(r.s)) < 1.0);
    CHECK(r.s[2] < T0);
    CHECK(r.state.e_pt == 0);
    CHECK(r.state.e_ps > 0);
  }
  {
    const std::array<Real, 3> t{-7e6, 0, 2.5e6};  // near the apex of the two surfaces: h > 0, tension
    REQUIRE(f_shear(t) < 0);
    REQUIRE(h(t) > 0);
    const Real lt = (T0 - t[2]) / a1;
    const auto r = correct(t);
    check_close(r.s, {t[0] + lt * a2, t[1] + lt * a2, T0});
    CHECK(f_shear(r.s) >= -1.0);  // the tension return lands inside the shear surface
    CHECK(r.state.e_ps == 0);
  }
}

TEST_CASE("Mohr-Coulomb: a shear return that overshoots the cutoff goes to the corner", "[unit][mohr_coulomb]") {
  const std::array<Real, 3> t{-8.5e6, 0, 3e6};
  const auto r = correct(t);
  CHECK(std::abs(f_shear(r.s)) < 1.0);
  CHECK(r.s[2] == Approx(T0).margin(1.0));
  CHECK(r.state.e_ps > 0);
  CHECK(r.state.e_pt > 0);
  CHECK(r.work > 0);
}

TEST_CASE("Mohr-Coulomb: two- and three-axis tension, and the tension apex", "[unit][mohr_coulomb]") {
  {
    const std::array<Real, 3> t{-0.5e6, 1.8e6, 2e6};  // σ2 exceeds σ^t after the σ3 return
    const Real r2 = T0 - t[1], r3 = T0 - t[2], det = a1 * a1 - a2 * a2;
    const Real l2 = (a1 * r2 - a2 * r3) / det, l3 = (a1 * r3 - a2 * r2) / det;
    const auto r = correct(t);
    check_close(r.s, {t[0] + a2 * (l2 + l3), T0, T0});
    CHECK(r.state.e_pt == Approx(-(l2 + l3)).epsilon(1e-12));
  }
  {
    const std::array<Real, 3> t{1.5e6, 1.8e6, 2e6};  // all three above σ^t: the apex
    const auto r = correct(t);
    check_close(r.s, {T0, T0, T0});
    const Real sum = (3 * T0 - (t[0] + t[1] + t[2])) / (a1 + 2 * a2);  // Σλ
    CHECK(r.state.e_pt == Approx(-sum).epsilon(1e-12));
  }
}

TEST_CASE("Mohr-Coulomb: plane strain orders σzz with the in-plane stresses, keeps the axes", "[unit][mohr_coulomb]") {
  const MohrCoulombSoftening m(seed_rock());
  // in-plane principal values −20 MPa and −1 MPa on axes turned by 30°, σzz = −5 MPa (σ2)
  const Real c = std::cos(std::numbers::pi / 3), s2 = std::sin(std::numbers::pi / 3);
  const Real mean = -10.5e6, r = 9.5e6;  // in-plane: mean ± r
  Voigt<2> s;
  s << mean - r * c, mean + r * c, -5e6, -r * s2;  // the most compressive axis at 30° from x
  auto st = m.initial_state({0.01});
  m.update(s, Voigt<2>(Voigt<2>::Zero()), st);
  const auto expected = correct({-20e6, -5e6, -1e6}).s;
  const auto p = principal_stress<4>(s);
  check_close(p.value, expected);
  CHECK(s[2] == Approx(expected[1]).margin(1.0));  // σzz stayed the intermediate principal stress
  // the in-plane axes are the trial's: the most compressive still at 30° from x
  const Real angle = 0.5 * std::atan2(-2 * s[3], -(s[0] - s[1]));
  CHECK(angle == Approx(std::numbers::pi / 6).margin(1e-12));
}

TEST_CASE("principal stresses in 3D: values, orthonormal axes and the tensor rebuilt, degenerate states included",
          "[unit][mohr_coulomb]") {
  // against Eigen's iterative solver (QR on the tridiagonal form): random tensors, and the states
  // a rock meets where two or three principal values coincide
  std::mt19937 rng(11);
  std::uniform_real_distribution<Real> u(-1, 1);
  std::vector<Voigt<3>> cases;
  for (int k = 0; k < 2000; ++k) {
    Voigt<3> s;
    for (int c = 0; c < 6; ++c) s[c] = 1e7 * u(rng);
    cases.push_back(s);
  }
  const Mat<3> R = Eigen::AngleAxis<Real>(0.7, Vec<3>(1, -2, 0.5).normalized()).toRotationMatrix();
  auto rotated = [&](Real a, Real b, Real c) {  // principal values a, b, c on turned axes
    const Mat<3> m = R * Vec<3>(a, b, c).asDiagonal() * R.transpose();
    Voigt<3> s;
    s << m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(1, 2), m(0, 2);
    return s;
  };
  for (const auto& v : std::vector<std::array<Real, 3>>{{-12e6, 0, 0}, {-12e6, -3e6, -3e6}, {-5e6, -5e6, -5e6}, {1e6, 1e6, -2e7},
                                                        {-1e7, -1e7 * (1 + 1e-9), 3e6}, {0, 0, 0}, {-1e6, 0, 1e6}}) {
    cases.push_back(rotated(v[0], v[1], v[2]));
    Voigt<3> axial = Voigt<3>::Zero();
    axial[0] = v[0], axial[1] = v[1], axial[2] = v[2];
    cases.push_back(axial);
  }
  Real worst_value = 0, worst_rebuild = 0, worst_orthonormal = 0;
  for (const Voigt<3>& s : cases) {
    Mat<3> A;
    A << s[0], s[3], s[5], s[3], s[1], s[4], s[5], s[4], s[2];
    const Real scale = std::max(A.norm(), Real(1));
    const auto p = principal_stress<6>(s);
    const Eigen::Vector3d reference = Eigen::SelfAdjointEigenSolver<Mat<3>>(A, Eigen::EigenvaluesOnly).eigenvalues();
    CHECK(p.value[0] <= p.value[1]);
    CHECK(p.value[1] <= p.value[2]);
    for (int k = 0; k < 3; ++k) worst_value = std::max(worst_value, std::abs(p.value[std::size_t(k)] - reference[k]) / scale);
    Voigt<3> back = s;
    rebuild_from_principal<6>(back, p, p.value);
    worst_rebuild = std::max(worst_rebuild, (back - s).cwiseAbs().maxCoeff() / scale);
    worst_orthonormal = std::max(worst_orthonormal, (p.vectors.transpose() * p.vectors - Mat<3>::Identity()).cwiseAbs().maxCoeff());
  }
  WARN("principal stresses: worst value error " << worst_value << ", rebuild " << worst_rebuild << ", orthonormality "
                                                << worst_orthonormal << " (of the tensor's norm)");
  CHECK(worst_value <= 1e-14);
  CHECK(worst_rebuild <= 1e-14);
  CHECK(worst_orthonormal <= 1e-14);
}

TEST_CASE("the cubic's principal values keep half the digits where two nearly coincide, all elsewhere",
          "[unit][mohr_coulomb]") {
  // symmetric_eigenvalues3 (the cubic's roots) against long-double QR, on turned tensors whose
  // values lie apart, two of them 1e-16 to 1 of the scale apart, or all three nearly equal
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<Real> u(-1, 1);
  Real worst = 0, worst_apart = 0;  // (apart: every two values at least 10 % of the norm apart)
  for (int k = 0; k < 200000; ++k) {
    const Mat<3> R = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    const Real a = 1e7 * u(rng), gap = 1e7 * std::pow(10.0, -16 * std::abs(u(rng)));
    const Real third = k % 2 ? a + 1e7 * std::pow(10.0, -16 * std::abs(u(rng))) : a + 3e6 * u(rng);
    const Mat<3> A = R * Vec<3>(a, a + (k % 4 < 2 ? gap : -gap), third).asDiagonal() * R.transpose();
    const VoigtN<6> s{A(0, 0), A(1, 1), A(2, 2), A(0, 1), A(1, 2), A(0, 2)};
    Eigen::Matrix<long double, 3, 3> L = A.cast<long double>();
    const auto exact = Eigen::SelfAdjointEigenSolver<decltype(L)>(L, Eigen::EigenvaluesOnly).eigenvalues();
    const auto cubic = symmetric_eigenvalues3(s);
    const Real norm = A.norm();
    const bool apart = std::min(exact[1] - exact[0], exact[2] - exact[1]) >= 0.1 * norm;
    for (int i = 0; i < 3; ++i) {
      const Real error = std::abs(cubic[std::size_t(i)] - Real(exact[i])) / norm;
      worst = std::max(worst, error);
      if (apart) worst_apart = std::max(worst_apart, error);
    }
  }
  WARN("the cubic's worst principal value error: " << worst << " of the tensor's norm, " << worst_apart
                                                   << " where the values lie apart");
  CHECK(worst <= 2e-8);  // symmetric_eigenvalues3's documented "about 1e-8" (9.9e-9 measured)
  CHECK(worst_apart <= 1e-14);  // (7.8e-16 measured)
}

TEST_CASE("Mohr-Coulomb: cohesion softens linearly with e^ps and the limit flags the point", "[unit][mohr_coulomb]") {
  const MohrCoulombSoftening m(seed_rock());
  auto st = m.initial_state({0.01});
  Voigt<3> s = Voigt<3>::Zero();
  // uniaxial compression along x in steps, lateral stresses kept at 0 by hand (stress path)
  Real previous_c = C0;
  for (int k = 0; k < 4000 && !m.reached_limit(st); ++k) {
    Voigt<3> de = Voigt<3>::Zero();
    de[0] = -2e-6;
    m.update(s, de, st);
    s[1] = s[2] = 0;  // as if the lateral faces were free
    const Real c = m.cohesion(st);
    CHECK(c <= previous_c);
    CHECK(c == Approx(C0 * std::max(0.0, 1 - st.e_ps / double(st.shear_limit))).margin(1e-6));  // Eq. 3
    previous_c = c;
  }
  CHECK(m.reached_limit(st));
  CHECK(st.e_ps >= 0.01);
  CHECK(m.cohesion(st) == 0);
  CHECK((st.mode & MohrCoulombSoftening::limit_reached));
}

TEST_CASE("Mohr-Coulomb: crack band limits scale with the element size", "[unit][mohr_coulomb]") {
  auto p = seed_rock();
  p.tensile_fracture_energy = 50;  // J/m²
  p.shear_fracture_energy = 500;
  const MohrCoulombSoftening m(p);
  const auto a = m.initial_state({0.002}), b = m.initial_state({0.004});
  CHECK(a.tensile_limit == Approx(2 * 50 / (T0 * 0.002)).epsilon(1e-6));
  CHECK(b.tensile_limit == Approx(0.5 * a.tensile_limit).epsilon(1e-6));
  CHECK(a.shear_limit == Approx(2 * 500 / (C0 * 0.002)).epsilon(1e-6));
  // too large an element would snap back: 2 G_f E / T0² = 3 m here
  REQUIRE_THROWS_WITH(m.initial_state({5.0}), Catch::Matchers::Contains("snaps back"));
}

namespace {
/// Weibull of modulus m normalised to mean 1: P(w ≤ x) = 1 − exp(−(x Γ(1 + 1/m))^m).
Real weibull_cdf(Real m, Real x) { return 1 - std::exp(-std::pow(x * std::tgamma(1 + 1 / m), m)); }
}  // namespace

TEST_CASE("heterogeneity: the elements' strength factors follow a Weibull law of mean 1", "[unit][mohr_coulomb]") {
  const Index n = 20000;
  for (const Real m : {1.5, 4.0, 10.0}) {
    CAPTURE(m);
    auto p = seed_rock();
    p.strength_weibull_modulus = m;
    p.strength_seed = 7;
    const MohrCoulombSoftening rock(p);
    std::vector<Real> w(static_cast<std::size_t>(n));
    Real sum = 0, sum2 = 0;
    for (Index e = 0; e < n; ++e) {
      w[std::size_t(e)] = rock.strength_factor(e);
      sum += w[std::size_t(e)];
      sum2 += w[std::size_t(e)] * w[std::size_t(e)];
    }
    // mean 1 and variance Γ(1 + 2/m)/Γ(1 + 1/m)² − 1, to four standard errors of the sample
    const Real g1 = std::tgamma(1 + 1 / m), variance = std::tgamma(1 + 2 / m) / (g1 * g1) - 1;
    const Real mean = sum / n, sample_variance = sum2 / n - mean * mean;
    CHECK(std::abs(mean - 1) < 4 * std::sqrt(variance / n));
    CHECK(sample_variance == Approx(variance).epsilon(0.06));
    // the whole law: Kolmogorov–Smirnov distance below its 0.1 % critical value 1.95/√n
    std::sort(w.begin(), w.end());
    Real ks = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      const Real F = weibull_cdf(m, w[i]);
      ks = std::max({ks, std::abs(F - Real(i) / n), std::abs(F - Real(i + 1) / n)});
    }
    CHECK(ks < 1.95 / std::sqrt(Real(n)));
  }
}

TEST_CASE("heterogeneity: an element's factor depends only on the seed and its index", "[unit][mohr_coulomb]") {
  auto p = seed_rock();
  p.strength_weibull_modulus = 4;
  p.strength_seed = 3;
  const MohrCoulombSoftening a(p), b(p);
  p.strength_seed = 4;
  const MohrCoulombSoftening other(p);
  const Index n = 4000;
  Real sa = 0, so = 0, sao = 0, saa = 0, soo = 0;
  for (Index e = n - 1; e >= 0; --e) {  // in reverse: the order of the draws does not matter
    const Real wa = a.strength_factor(e), wo = other.strength_factor(e);
    REQUIRE(b.strength_factor(e) == wa);
    sa += wa, so += wo, sao += wa * wo, saa += wa * wa, soo += wo * wo;
  }
  // another seed is another, uncorrelated realisation: |r| below four standard errors
  const Real r = (sao / n - sa / n * so / n) / std::sqrt((saa / n - sa / n * sa / n) * (soo / n - so / n * so / n));
  CHECK(std::abs(r) < 4 / std::sqrt(Real(n)));
  // and a uniform material is exactly the seed's (factor 1, the same bits as without the option)
  const MohrCoulombSoftening uniform(seed_rock());
  const auto st = uniform.initial_state({0.01, 17});
  CHECK(st.strength == 1.0f);
  CHECK(uniform.cohesion(st) == C0);
  CHECK(uniform.tensile_strength(st) == T0);
}

TEST_CASE("heterogeneity: an element yields at its own strength, w C0 and w T0", "[unit][mohr_coulomb]") {
  auto p = seed_rock();
  p.strength_weibull_modulus = 3;
  p.tensile_fracture_energy = 50;
  const MohrCoulombSoftening rock(p);
  const Real ucs = MohrCoulombSoftening(seed_rock()).unconfined_strength();
  for (const Index e : {0, 1, 2, 3, 4, 5}) {
    const auto st0 = rock.initial_state({0.002, e});
    const Real w = rock.strength_factor(e);
    CAPTURE(e, w);
    CHECK(st0.strength == float(w));
    CHECK(rock.cohesion(st0) == Approx(C0 * w).epsilon(1e-7));
    CHECK(rock.tensile_strength(st0) == Approx(T0 * w).epsilon(1e-7));
    CHECK(st0.tensile_limit == Approx(2 * 50 / (T0 * w * 0.002)).epsilon(1e-6));  // crack band: its own T0
    // σ3 = −1 MPa, σ2 = −2 MPa and σ1 0.1 % short of and past its strength σ3 N_φ − 2 w C0 √N_φ
    const Real sigma1 = -1e6 * n_phi - w * ucs;
    for (const Real k : {0.999, 1.001}) {
      auto st = st0;
      Voigt<3> s;
      s << k * sigma1, -2e6, -1e6, 0, 0, 0;
      const Real work = rock.update(s, Voigt<3>(Voigt<3>::Zero()), st);
      if (k < 1) {
        CHECK(work == 0);
        CHECK(s[0] == k * sigma1);
      } else {
        CHECK(work > 0);
        const std::array<Real, 3> after{s[0], s[1], s[2]};
        CHECK(std::abs(f_shear(after, Real(st0.strength) * C0)) < 1e-6 * C0);
      }
    }
  }
}

namespace {
/// Each element of a prepared Simulator holds its own draw: C = C0 w(e), T = T0 w(e) at every point.
template <int Dim>
void check_elements_draw(Mesh<Dim> mesh) {
  auto p = seed_rock();
  p.strength_weibull_modulus = 4;
  p.strength_seed = 9;
  const MohrCoulombSoftening rock(p);
  Simulator<Dim, MohrCoulombSoftening> sim{std::move(mesh)};
  sim.set_material("body", rock);
  sim.prepare();
  Real lo = infinity, hi = 0;
  for (Index e = 0; e < sim.mesh().n_elements(); ++e) {
    const Real w = Real(float(rock.strength_factor(e)));
    CAPTURE(e);
    CHECK(sim.element_state_field(ElementId(e), 2) == Approx(C0 * w).epsilon(1e-12));
    CHECK(sim.element_state_field(ElementId(e), 3) == Approx(T0 * w).epsilon(1e-12));
    lo = std::min(lo, w), hi = std::max(hi, w);
  }
  CHECK(hi - lo > 0.3);  // the draws differ from element to element
}
}  // namespace

TEST_CASE("heterogeneity: a Simulator gives each element its own draw (Tri3, Quad4, Tet4, Hex8)", "[unit][mohr_coulomb]") {
  check_elements_draw<2>(structured_rectangle({0.1, 0.1}, 4, 4, CellShape::triangle));
  check_elements_draw<2>(structured_rectangle({0.1, 0.1}, 4, 4, CellShape::quad));
  check_elements_draw<3>(structured_box({0.1, 0.1, 0.1}, 2, 2, 2, CellShape::tet));
  check_elements_draw<3>(structured_box({0.1, 0.1, 0.1}, 3, 3, 3, CellShape::hex));
}

TEST_CASE("heterogeneity: a Weibull modulus below 1 is refused", "[unit][mohr_coulomb]") {
  auto p = seed_rock();
  p.strength_weibull_modulus = 0.5;
  REQUIRE_THROWS_WITH(MohrCoulombSoftening(p), Catch::Matchers::Contains("strength_weibull_modulus") && Catch::Matchers::Contains("at least 1"));
  p.strength_weibull_modulus = infinity;
  REQUIRE_THROWS_WITH(MohrCoulombSoftening(p), Catch::Matchers::Contains("strength_weibull_modulus"));
}

TEST_CASE("Mohr-Coulomb: takes_return names the points the cheap elastic test cannot clear, elastic ones included",
          "[unit][mohr_coulomb]") {
  // 3D principal stresses {-10, -5, -1} MPa: f^s = -10 + 1 n_phi + 2 C0 sqrt(n_phi) = 7.47 MPa > 0,
  // σ3 below T0: elastic. On the axes the Gershgorin discs are the principal values themselves;
  // turned about (1, 2, 3) by 50° they reach past the shear surface, and the point takes the
  // principal-stress return although it stays elastic (no work, no state change)
  const MohrCoulombSoftening m(seed_rock());
  const auto st0 = m.initial_state({0.01});
  const Eigen::Matrix3d principal = Eigen::Vector3d(-10e6, -5e6, -1e6).asDiagonal();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(50 * std::numbers::pi / 180, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d turned = R * principal * R.transpose();
  auto voigt = [](const Eigen::Matrix3d& t) {
    Voigt<3> s;
    s << t(0, 0), t(1, 1), t(2, 2), t(0, 1), t(1, 2), t(0, 2);
    return s;
  };
  auto gershgorin_clears = [](const Voigt<3>& s) {  // the bounds of σ1 from below, σ3 from above
    const Real r0 = std::abs(s[3]) + std::abs(s[5]), r1 = std::abs(s[3]) + std::abs(s[4]), r2 = std::abs(s[4]) + std::abs(s[5]);
    const Real lo = std::min({s[0] - r0, s[1] - r1, s[2] - r2}), hi = std::max({s[0] + r0, s[1] + r1, s[2] + r2});
    return lo - hi * n_phi + 2 * C0 * std::sqrt(n_phi) >= 0 && hi <= T0;
  };
  const Voigt<3> on_axes = voigt(principal), off_axes = voigt(turned);
  REQUIRE(gershgorin_clears(on_axes));
  REQUIRE_FALSE(gershgorin_clears(off_axes));
  CHECK_FALSE(m.takes_return(on_axes, st0));
  CHECK(m.takes_return(off_axes, st0));
  // off the axes the update is still elastic: the same stress to the bit (the return leaves a
  // stress inside both surfaces untouched, not rebuilt from its principal values), no work, the
  // state untouched
  Voigt<3> s = off_axes;
  auto st = st0;
  CHECK(m.update(s, Voigt<3>(Voigt<3>::Zero()), st) == 0);
  for (int k = 0; k < 6; ++k) CHECK(s[k] == off_axes[k]);
  CHECK(st.e_ps == 0);
  CHECK(st.e_pt == 0);
  // past the shear surface ({-20, -5, -1}: f^s < 0) it returns, on the axes too
  const Voigt<3> beyond = voigt(Eigen::Vector3d(-20e6, -5e6, -1e6).asDiagonal());
  CHECK(m.takes_return(beyond, st0));
  // a softened point: C = 0.1 C0 makes {-10, -5, -1} violate the surface
  auto softened = st0;
  softened.e_ps = 0.9f * softened.shear_limit;
  REQUIRE(f_shear({-10e6, -5e6, -1e6}, m.cohesion(softened)) < 0);
  CHECK(m.takes_return(on_axes, softened));

  // the Solid asks it of each element (any of its points): what the ranks' balance weighs
  const Mesh<3> mesh = structured_box(Vec<3>(1, 1, 1), 1, 1, 2, CellShape::tet);
  Solid<3, MohrCoulombSoftening> solid(mesh, {Plane::strain, 1, 1});
  solid.set_material(mesh, "body", m);
  solid.allocate(mesh);
  solid.set_stress(mesh, mesh.group("body"), on_axes);
  Group turned_one, beyond_one;
  turned_one.elements = {ElementId(1)};
  beyond_one.elements = {ElementId(4)};
  solid.set_stress(mesh, turned_one, off_axes);
  solid.set_stress(mesh, beyond_one, beyond);
  std::vector<std::uint8_t> expected(std::size_t(mesh.n_elements()), 0);
  expected[1] = expected[4] = 1;
  CHECK(solid.costly_elements(mesh) == expected);
  // a material that never decomposes has nothing costly
  Solid<3, LinearElastic> elastic(mesh, {Plane::strain, 1, 1});
  elastic.set_material(mesh, "body", LinearElastic(2700, 30e9, 0.25));
  elastic.allocate(mesh);
  elastic.set_stress(mesh, mesh.group("body"), beyond);
  CHECK(elastic.costly_elements(mesh) == std::vector<std::uint8_t>(std::size_t(mesh.n_elements()), 0));
}
