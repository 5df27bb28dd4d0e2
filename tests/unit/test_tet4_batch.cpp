// The batched Tet4 kernel (fem/tet4_batch.hpp) against the per-element kernel (element_step):
// the same stresses, forces, energies, yield events and inverted element, on a distorted mesh
// with dead elements, elastic and softening Mohr–Coulomb; a rigid rotation carries the stress
// with the body exactly (σ' = R σ Rᵀ); the same bits for 1, 2, 3 and 7 threads.
#include "femdem/fem/internal_force.hpp"
#include "femdem/material/linear_elastic.hpp"
#include "femdem/material/mohr_coulomb_softening.hpp"
#include "femdem/mesh/generators.hpp"

#include <catch2/catch.hpp>

#include <cstring>
#include <random>

using namespace femdem;

namespace {

/// A 6 × 5 × 4-cell Tet4 box (720 tetrahedra) with its nodes moved at random by up to 8 % of
/// a cell, random velocities and stresses; every eleventh element dead.
struct Tet4Scene {
  Mesh<3> mesh = structured_box({0.6, 0.5, 0.4}, 6, 5, 4, CellShape::tet);
  std::vector<Real> x, u, v, f, f_ext, m, im;
  std::vector<std::uint8_t> alive;
  explicit Tet4Scene(Real velocity, Real stress, unsigned seed = 1) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<Real> r(-1, 1);
    x = mesh.reference_positions();
    for (Real& c : x) c += 0.008 * r(rng);
    const std::size_t nd = x.size();
    u.assign(nd, 0), f.assign(nd, 0), f_ext.assign(nd, 0), im.assign(nd, 1), m.assign(nd / 3, 1);
    v.resize(nd);
    for (Real& c : v) c = velocity * r(rng);
    alive.assign(std::size_t(mesh.n_elements()), 1);
    for (std::size_t e = 0; e < alive.size(); e += 11) alive[e] = 0;
    stress_scale = stress;
  }
  Real stress_scale;
  template <class M>
  fem::BlockState<Tet4, M> block_state(const M& mat, unsigned seed = 2) const {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<Real> r(-1, 1);
    fem::BlockState<Tet4, M> bs;
    const std::size_t ne = std::size_t(mesh.n_elements());
    bs.stress.resize(ne * 6);
    for (Real& s : bs.stress) s = stress_scale * r(rng);
    bs.material.assign(ne, 0);
    if constexpr (fem::BlockState<Tet4, M>::stores_state) bs.state.assign(ne, mat.initial_state({0.01}));
    return bs;
  }
  NodeView nodes() { return NodeView{x, u, v, f, f_ext, m, im}; }
};

template <bool Energy, bool Batched, class M>
fem::ElementPassResult pass(Tet4Scene& s, fem::BlockState<Tet4, M>& bs, const M& mat, Real dt, int threads,
                            Real* element_forces = nullptr) {
  const auto& b = s.mesh.block<Tet4>();
  std::fill(s.f.begin(), s.f.end(), 0.0);
  if constexpr (Batched)
    return fem::element_pass<Tet4, 3, fem::PlaneMode::solid, Energy>(b.first, b.size(), b.connectivity.data(), s.alive.data(),
                                                                     bs, &mat, s.nodes(), dt, 1, threads, element_forces);
  else
    return fem::element_pass_per_element<Tet4, 3, fem::PlaneMode::solid, Energy>(
        b.first, b.size(), b.connectivity.data(), s.alive.data(), bs, &mat, s.nodes(), dt, 1, threads, element_forces);
}

Real max_abs(const std::vector<Real>& a) {
  Real m = 0;
  for (Real x : a) m = std::max(m, std::abs(x));
  return m;
}
Real max_diff(const std::vector<Real>& a, const std::vector<Real>& b) {
  Real m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

}  // namespace

TEST_CASE("batched Tet4 kernel equals the per-element kernel (elastic, with energies)", "[unit][kernel][tet4]") {
  const LinearElastic mat(2700, 30e9, 0.25);
  Tet4Scene s(/*velocity*/ 0.5, /*stress*/ 5e6);
  auto a = s.block_state(mat), b = s.block_state(mat);
  const Real dt = 1e-4;  // Δu up to 5e-5 m on 0.1 m cells, spins of 1e-3: the rotation matters
  for (int step = 0; step < 5; ++step) {
    const auto ra = pass<true, true>(s, a, mat, dt, 1);
    const std::vector<Real> fa = s.f;
    const auto rb = pass<true, false>(s, b, mat, dt, 1);
    CHECK(max_diff(a.stress, b.stress) <= 1e-12 * max_abs(b.stress));
    CHECK(max_diff(fa, s.f) <= 1e-12 * max_abs(s.f));
    CHECK(ra.strain_energy.value() == Approx(rb.strain_energy.value()).epsilon(1e-12));
    CHECK(ra.shadow.value() == Approx(rb.shadow.value()).epsilon(1e-10));
    CHECK(ra.inverted == -1);
    CHECK(rb.inverted == -1);
    for (std::size_t e = 0; e < s.alive.size(); e += 11) CHECK(a.stress[e * 6] == b.stress[e * 6]);  // dead: untouched
  }
}

TEST_CASE("batched Tet4 kernel equals the per-element kernel (softening Mohr–Coulomb)", "[unit][kernel][tet4]") {
  MohrCoulombSoftening::Parameters p;
  p.density = 2700, p.young_modulus = 30e9, p.poisson_ratio = 0.25, p.cohesion = 3e6, p.tensile_strength = 1e6;
  p.friction_angle = 40, p.dilation_angle = 10, p.shear_strain_limit = 0.002, p.tensile_strain_limit = 0.0005;
  const MohrCoulombSoftening mat(p);
  Tet4Scene s(/*velocity*/ 0.3, /*stress*/ 4e6, 7);
  auto a = s.block_state(mat), b = s.block_state(mat);
  std::size_t limits = 0;
  Real plastic = 0;
  for (int step = 0; step < 20; ++step) {
    const auto ra = pass<false, true>(s, a, mat, 1e-4, 1);
    const std::vector<Real> fa = s.f;
    const auto rb = pass<false, false>(s, b, mat, 1e-4, 1);
    CHECK(max_diff(a.stress, b.stress) <= 1e-9 * max_abs(b.stress));
    CHECK(max_diff(fa, s.f) <= 1e-9 * max_abs(s.f));
    CHECK(ra.plastic_work.value() == Approx(rb.plastic_work.value()).epsilon(1e-9));
    CHECK(ra.reached_limit == rb.reached_limit);
    limits += ra.reached_limit.size();
    plastic += ra.plastic_work.value();
  }
  WARN("Mohr-Coulomb: " << limits << " limits reached, plastic work " << plastic);
  CHECK(plastic > 0);   // the random stresses start beyond the surface: the return is exercised
  CHECK(limits > 10);   // and elements reach their strain limit on the way
}

TEST_CASE("batched Tet4 kernel: a rigid rotation carries the stress with the body", "[unit][kernel][tet4]") {
  // every node turns by θ about the axis n in each step: σ' = R σ Rᵀ exactly (Hughes–Winget)
  const LinearElastic mat(2700, 30e9, 0.25);
  Tet4Scene s(0, 1e6, 3);
  std::fill(s.alive.begin(), s.alive.end(), std::uint8_t(1));
  auto bs = s.block_state(mat);
  const std::vector<Real> stress0 = bs.stress;
  const Vec<3> axis = Vec<3>(1, 2, 3).normalized();
  const Real theta = 0.05;
  const Mat<3> R = Eigen::AngleAxis<Real>(theta, axis).toRotationMatrix();
  const Real dt = 1;
  const int steps = 4;
  for (int step = 0; step < steps; ++step) {
    // v^{n+½} = (R − I) x^n / Δt, then x^{n+1} = R x^n
    for (std::size_t i = 0; i < s.x.size(); i += 3) {
      const Vec<3> xi(s.x[i], s.x[i + 1], s.x[i + 2]), next = R * xi;
      for (int k = 0; k < 3; ++k) s.v[i + k] = (next[k] - xi[k]) / dt, s.x[i + k] = next[k];
    }
    pass<false, true>(s, bs, mat, dt, 1);
  }
  const Mat<3> Rn = Eigen::AngleAxis<Real>(steps * theta, axis).toRotationMatrix();
  Real worst = 0;
  for (std::size_t e = 0; e < stress0.size() / 6; ++e) {
    const Real* o = stress0.data() + 6 * e;
    const Real* n = bs.stress.data() + 6 * e;
    const Mat<3> S0 = to_matrix3<3>(Voigt<3>(o)), S1 = to_matrix3<3>(Voigt<3>(n));
    worst = std::max(worst, (Rn * S0 * Rn.transpose() - S1).cwiseAbs().maxCoeff());
  }
  CHECK(worst <= 1e-9 * 1e6);
}

TEST_CASE("batched Tet4 kernel: the same bits for 1, 2, 3 and 7 threads, and an inverted element found",
          "[unit][kernel][tet4][parallel]") {
  const LinearElastic mat(2700, 30e9, 0.25);
  Tet4Scene s(0.5, 5e6, 5);
  // turn element 100 inside out: move its first node through the opposite face
  const Index* en = s.mesh.block<Tet4>().nodes(100);
  Vec<3> c = Vec<3>::Zero();
  for (int a = 1; a < 4; ++a) c += Vec<3>(s.x[3 * en[a]], s.x[3 * en[a] + 1], s.x[3 * en[a] + 2]) / 3;
  for (int k = 0; k < 3; ++k) s.x[3 * en[0] + k] = 2 * c[k] - s.x[3 * en[0] + k];
  s.alive[100] = 1;
  const std::size_t n_forces = std::size_t(s.mesh.n_elements()) * 12;
  std::vector<Real> one(n_forces), many(n_forces);
  auto bs0 = s.block_state(mat), bs1 = s.block_state(mat);
  const auto r0 = pass<true, false>(s, bs0, mat, 1e-4, 1);
  const auto r1 = pass<true, true>(s, bs1, mat, 1e-4, 1, one.data());
  // the smallest id of a live element of negative volume at x^{n+1} (the node moved is shared)
  Index expected = -1;
  for (Index e = 0; e < s.mesh.n_elements() && expected < 0; ++e) {
    const Index* n = s.mesh.block<Tet4>().nodes(e);
    Mat<3> J;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) J(k, c) = s.x[3 * n[c + 1] + k] - s.x[3 * n[0] + k];
    if (s.alive[std::size_t(e)] && J.determinant() <= 0) expected = e;
  }
  CHECK(expected >= 0);
  CHECK(expected <= 100);
  CHECK(r0.inverted == expected);
  CHECK(r1.inverted == expected);
  for (int threads : {2, 3, 7}) {
    auto bs = s.block_state(mat);
    const auto r = pass<true, true>(s, bs, mat, 1e-4, threads, many.data());
    CHECK(std::memcmp(one.data(), many.data(), n_forces * sizeof(Real)) == 0);
    CHECK(std::memcmp(bs1.stress.data(), bs.stress.data(), bs.stress.size() * sizeof(Real)) == 0);
    CHECK(r.strain_energy.value() == r1.strain_energy.value());
    CHECK(r.inverted == r1.inverted);
  }
}
