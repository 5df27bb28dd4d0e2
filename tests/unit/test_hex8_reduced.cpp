// The one-point hexahedron (fem/hex8_reduced.hpp) against independent oracles: its closed-form
// volume and uniform gradient against the 2 × 2 × 2 Gauss integrals on distorted elements; its
// forces against the stiffness K = V Bᵀ D B + κ Σ γ γᵀ assembled by hand; an hourglass mode
// strains nothing and is held by κ alone; a rigid rotation carries stress and hourglass
// resultants with the body; the stable-step bound against a dense eigen-solve; the same bits
// for 1, 2 and 3 threads.
#include "femdem/fem/internal_force.hpp"
#include "femdem/material/linear_elastic.hpp"
#include "femdem/mesh/generators.hpp"
#include "femdem/time/stable_time_step.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <random>

using namespace femdem;

namespace {

using Corners = Eigen::Matrix<Real, 3, 8>;

/// The unit cube's corners moved at random by up to `amount` (warped faces, a valid element).
Corners distorted_hexahedron(unsigned seed, Real amount = 0.25) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> r(-amount, amount);
  Corners x;
  for (int a = 0; a < 8; ++a)
    for (int k = 0; k < 3; ++k) x(k, a) = 0.5 * (1 + Hex8::reference_nodes[std::size_t(a)][std::size_t(k)]) + r(rng);
  return x;
}

/// ∫ ∇N_a dV and V by Hex8's 2 × 2 × 2 rule (exact for the trilinear map).
Corners gauss_volume_gradients(const Corners& x, Real& V) {
  Corners out = Corners::Zero();
  V = 0;
  for (int g = 0; g < 8; ++g) {
    const Eigen::Matrix<Real, 3, 8> dN = ShapeTables<Hex8>::gradient_matrix(g);
    const Mat<3> J = x * dN.transpose();
    V += J.determinant();
    out += J.determinant() * J.transpose().inverse() * dN;
  }
  return out;
}

/// The element stiffness V Bᵀ D B + κ (Γᵀ Γ ⊗ I) (24 × 24, node-major) on configuration x.
Eigen::Matrix<Real, 24, 24> stiffness(const Corners& x, const ElasticModuli& em, Real kappa) {
  Real V;
  const Corners b = fem::hex8r::volume_gradients(x, V) / V;
  const auto B = time::strain_displacement<3, 8>(b);
  const Eigen::Matrix<Real, 24, 24> Ku = V * B.transpose() * time::engineering_elasticity<3>(em, false) * B;
  const Eigen::Matrix<Real, 4, 8> gamma = fem::hex8r::stabilisation_vectors(x);
  const Eigen::Matrix<Real, 8, 8> gg = gamma.transpose() * gamma;
  Eigen::Matrix<Real, 24, 24> Kh = Eigen::Matrix<Real, 24, 24>::Zero();
  for (int a = 0; a < 8; ++a)
    for (int c = 0; c < 8; ++c) Kh.block<3, 3>(3 * a, 3 * c) = kappa * gg(a, c) * Mat<3>::Identity();
  return Ku + Kh;
}

/// A Hex8R box of nx × ny × nz cells with positions, velocities and a block state.
struct HexScene {
  Mesh<3> mesh;
  std::vector<Real> x, u, v, f, f_ext, m, im;
  std::vector<std::uint8_t> alive;
  HexScene(Index nx, Index ny, Index nz, Real jitter, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<Real> r(-1, 1);
    mesh = structured_box({0.6, 0.5, 0.4}, nx, ny, nz, CellShape::hex, Vec<3>::Zero(), [&](const Vec<3>& X) {
      return Vec<3>(X + jitter * Vec<3>(r(rng), r(rng), r(rng)));
    });
    mesh.set_hex_integration(HexIntegration::reduced);
    x = mesh.reference_positions();
    const std::size_t nd = x.size();
    u.assign(nd, 0), v.assign(nd, 0), f.assign(nd, 0), f_ext.assign(nd, 0), im.assign(nd, 1), m.assign(nd / 3, 1);
    alive.assign(std::size_t(mesh.n_elements()), 1);
  }
  fem::BlockState<Hex8R, LinearElastic> block_state(const LinearElastic& mat, Real coefficient) const {
    fem::BlockState<Hex8R, LinearElastic> bs;
    const auto& b = mesh.block<Hex8R>();
    bs.stress.assign(std::size_t(b.size()) * 6, 0);
    bs.material.assign(std::size_t(b.size()), 0);
    bs.hourglass.assign(std::size_t(b.size()) * 12, 0);
    for (Index e = 0; e < b.size(); ++e) {
      Corners X;
      for (int a = 0; a < 8; ++a) X.col(a) = mesh.reference_position(NodeId(b.nodes(e)[a]));
      bs.hourglass_stiffness.push_back(fem::hex8r::hourglass_stiffness(X, mat.elastic_moduli(), coefficient));
    }
    return bs;
  }
  NodeView nodes() { return NodeView{x, u, v, f, f_ext, m, im}; }
  template <bool Energy>
  fem::ElementPassResult pass(fem::BlockState<Hex8R, LinearElastic>& bs, const LinearElastic& mat, Real dt, int threads,
                              Real* element_forces = nullptr) {
    const auto& b = mesh.block<Hex8R>();
    std::fill(f.begin(), f.end(), 0.0);
    return fem::element_pass<Hex8R, 3, fem::PlaneMode::solid, Energy>(b.first, b.size(), b.connectivity.data(), alive.data(),
                                                                      bs, &mat, nodes(), dt, 1, threads, element_forces);
  }
};

}  // namespace

TEST_CASE("Hex8R: the closed-form volume and uniform gradient equal the 2 x 2 x 2 Gauss integrals", "[unit][kernel][hex8r]") {
  Real worst_volume = 0, worst_gradient = 0, worst_identity = 0, worst_sum = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Corners x = distorted_hexahedron(seed);
    Real V, Vg;
    const Corners dV = fem::hex8r::volume_gradients(x, V);
    const Corners dVg = gauss_volume_gradients(x, Vg);
    worst_volume = std::max(worst_volume, std::abs(V / Vg - 1));
    worst_gradient = std::max(worst_gradient, (dV - dVg).cwiseAbs().maxCoeff() / dVg.cwiseAbs().maxCoeff());
    // Σ_a x_a ⊗ b_a = I and Σ_a b_a = 0: what makes the patch test pass on distorted elements
    worst_identity = std::max(worst_identity, (x * dV.transpose() / V - Mat<3>::Identity()).cwiseAbs().maxCoeff());
    worst_sum = std::max(worst_sum, dV.rowwise().sum().cwiseAbs().maxCoeff() / dV.cwiseAbs().maxCoeff());
    CHECK(element_volume<Hex8R, 3>(x, 1) == Approx(Vg).epsilon(1e-14));
  }
  WARN("volume " << worst_volume << ", gradient " << worst_gradient << ", sum x (x) b - I " << worst_identity << ", sum b "
                 << worst_sum);
  CHECK(worst_volume < 1e-14);
  CHECK(worst_gradient < 1e-14);
  CHECK(worst_identity < 1e-14);
  CHECK(worst_sum < 1e-15);
  // the stabilisation vectors are orthogonal to the constant and linear fields
  const Corners x = distorted_hexahedron(7);
  const Eigen::Matrix<Real, 4, 8> gamma = fem::hex8r::stabilisation_vectors(x);
  CHECK((gamma * Eigen::Matrix<Real, 8, 1>::Ones()).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((gamma * x.transpose()).cwiseAbs().maxCoeff() < 1e-14);
}

namespace {
/// Runs one step of a one-element scene from rest at zero stress with Δu = du (Δt = 1): the
/// forces at the element's nodes and the pass's result.
std::pair<Eigen::Matrix<Real, 24, 1>, fem::ElementPassResult> one_step(HexScene& s, fem::BlockState<Hex8R, LinearElastic>& bs,
                                                                       const LinearElastic& mat,
                                                                       const Eigen::Matrix<Real, 24, 1>& du) {
  const Index* en = s.mesh.block<Hex8R>().nodes(0);
  s.x = s.mesh.reference_positions();
  for (int a = 0; a < 8; ++a)
    for (int k = 0; k < 3; ++k) {
      s.x[3 * std::size_t(en[a]) + k] += du[3 * a + k];
      s.v[3 * std::size_t(en[a]) + k] = du[3 * a + k];
    }
  bs = s.block_state(mat, 0.05);
  const auto r = s.pass<true>(bs, mat, 1.0, 1);
  Eigen::Matrix<Real, 24, 1> f;
  for (int a = 0; a < 8; ++a)
    for (int k = 0; k < 3; ++k) f[3 * a + k] = s.f[3 * std::size_t(en[a]) + k];
  return {f, r};
}
Corners corners_of(const HexScene& s) {
  Corners X;
  for (int a = 0; a < 8; ++a) X.col(a) = s.mesh.reference_position(NodeId(s.mesh.block<Hex8R>().nodes(0)[a]));
  return X;
}
}  // namespace

TEST_CASE("Hex8R: the kernel's forces are K du on a distorted element", "[unit][kernel][hex8r]") {
  const LinearElastic mat(2700, 30e9, 0.25);
  HexScene s(1, 1, 1, 0.04, 3);
  auto bs = s.block_state(mat, 0.05);
  const auto K = stiffness(corners_of(s), mat.elastic_moduli(), bs.hourglass_stiffness[0]);
  std::mt19937 rng(11);
  std::uniform_real_distribution<Real> r(-1, 1);
  Eigen::Matrix<Real, 24, 1> du;
  for (int i = 0; i < 24; ++i) du[i] = 1e-9 * r(rng);
  const auto [f, res] = one_step(s, bs, mat, du);
  const Eigen::Matrix<Real, 24, 1> expected = K * du;  // to first order in du
  CHECK((f - expected).norm() < 1e-7 * expected.norm());
  // the ledger's half-step terms: ½ Δuᵀ K Δu = shadow + hourglass shadow
  CHECK(res.shadow.value() + res.hourglass_shadow.value() == Approx(0.5 * du.dot(expected)).epsilon(1e-7));
  CHECK(res.hourglass_energy.value() == Approx(res.hourglass_shadow.value()).epsilon(1e-9));  // from Q = 0, one step
}

TEST_CASE("Hex8R: an hourglass mode strains nothing and is held by kappa alone", "[unit][kernel][hex8r]") {
  const LinearElastic mat(2700, 30e9, 0.25);
  HexScene s(1, 1, 1, 0.0, 3);  // a box: its hourglass modes are orthogonal to the gradients
  auto bs = s.block_state(mat, 0.05);
  const Real kappa = bs.hourglass_stiffness[0];
  const Corners X = corners_of(s);
  // ξη in x and ηζ in z
  Eigen::Matrix<Real, 24, 1> mode = Eigen::Matrix<Real, 24, 1>::Zero();
  for (int a = 0; a < 8; ++a) {
    const auto& p = Hex8::reference_nodes[std::size_t(a)];
    mode[3 * a] = 1e-9 * p[0] * p[1];
    mode[3 * a + 2] = 0.5e-9 * p[1] * p[2];
  }
  const auto [f, r] = one_step(s, bs, mat, mode);
  const Real stress_scale = mat.elastic_moduli().young() * 1e-9;
  for (int c = 0; c < 6; ++c) CHECK(std::abs(bs.stress[std::size_t(c)]) < 1e-6 * stress_scale);
  const Eigen::Matrix<Real, 24, 1> held = stiffness(X, mat.elastic_moduli(), kappa) * mode;
  CHECK((f - held).norm() < 1e-6 * held.norm());
  // on a box γ = h: Q = κ (h · u) = 8 κ × amplitude, and node a feels h_a Q
  CHECK(f[0] == Approx(8 * kappa * 1e-9 * Hex8::reference_nodes[0][0] * Hex8::reference_nodes[0][1]).epsilon(1e-6));
  // the energy it stores: Σ |Q|² / 2κ = ½ κ Σ |γ · u|² = ½ κ ((8e-9)² + (4e-9)²)
  CHECK(r.hourglass_energy.value() == Approx(0.5 * kappa * 80e-18).epsilon(1e-6));
  CHECK(r.strain_energy.value() < 1e-9 * r.hourglass_energy.value());
}

TEST_CASE("Hex8R: a rigid rotation carries stress and hourglass resultants with the body", "[unit][kernel][hex8r]") {
  const LinearElastic mat(2700, 30e9, 0.25);
  HexScene s(3, 2, 2, 0.01, 5);
  auto bs = s.block_state(mat, 0.05);
  std::mt19937 rng(4);
  std::uniform_real_distribution<Real> r(-1, 1);
  for (Real& c : bs.stress) c = 1e6 * r(rng);
  for (Real& c : bs.hourglass) c = 1e3 * r(rng);
  const std::vector<Real> stress0 = bs.stress, hourglass0 = bs.hourglass;
  const Vec<3> axis = Vec<3>(1, 2, 3).normalized();
  const Real theta = 0.05;
  const Mat<3> R = Eigen::AngleAxis<Real>(theta, axis).toRotationMatrix();
  const int steps = 4;
  for (int step = 0; step < steps; ++step) {
    for (std::size_t i = 0; i < s.x.size(); i += 3) {
      const Vec<3> xi(s.x[i], s.x[i + 1], s.x[i + 2]), next = R * xi;
      for (int k = 0; k < 3; ++k) s.v[i + k] = next[k] - xi[k], s.x[i + k] = next[k];
    }
    s.pass<false>(bs, mat, 1.0, 1);
  }
  const Mat<3> Rn = Eigen::AngleAxis<Real>(steps * theta, axis).toRotationMatrix();
  Real worst_stress = 0, worst_hourglass = 0;
  for (std::size_t e = 0; e < stress0.size() / 6; ++e) {
    const Real* o = stress0.data() + 6 * e;
    const Real* n = bs.stress.data() + 6 * e;
    const Mat<3> S0 = to_matrix3<3>(Voigt<3>(o)), S1 = to_matrix3<3>(Voigt<3>(n));
    worst_stress = std::max(worst_stress, (Rn * S0 * Rn.transpose() - S1).cwiseAbs().maxCoeff());
    for (int h = 0; h < 4; ++h) {
      const Vec<3> q0 = Eigen::Map<const Vec<3>>(hourglass0.data() + 12 * e + 3 * std::size_t(h));
      const Vec<3> q1 = Eigen::Map<const Vec<3>>(bs.hourglass.data() + 12 * e + 3 * std::size_t(h));
      worst_hourglass = std::max(worst_hourglass, (Rn * q0 - q1).cwiseAbs().maxCoeff());
    }
  }
  CHECK(worst_stress <= 1e-9 * 1e6);
  CHECK(worst_hourglass <= 1e-9 * 1e3);
}

TEST_CASE("Hex8R: the stable-step eigenvalue bounds the dense one of M^-1 K, and closely", "[unit][kernel][hex8r][stable_step]") {
  const LinearElastic mat(2700, 30e9, 0.25);
  const ElasticModuli em = mat.elastic_moduli();
  Real worst_low = infinity, worst_high = 0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const Corners x = seed == 1 ? distorted_hexahedron(seed, 0.0) : distorted_hexahedron(seed, 0.15);
    const auto m = fem::lumped_mass<Hex8R, 3>(x, mat.density(), 1);
    const Real kappa = fem::hex8r::hourglass_stiffness(x, em, 0.05);
    const auto K = stiffness(x, em, kappa);
    Eigen::Matrix<Real, 24, 1> s;
    for (int a = 0; a < 8; ++a) s.segment<3>(3 * a).setConstant(1 / std::sqrt(m[a]));
    const Eigen::Matrix<Real, 24, 24> A = s.asDiagonal() * K * s.asDiagonal();
    const Real dense = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Real, 24, 24>>(A, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
    const Real bound = time::element_max_eigenvalue<Hex8R, 3>(x, em, m, false, kappa);
    worst_low = std::min(worst_low, bound / dense);
    worst_high = std::max(worst_high, bound / dense);
    if (seed == 1) CHECK(bound == Approx(dense).epsilon(1e-12));  // the cube: the modes part, the bound is exact
  }
  WARN("Hex8R bound / dense eigenvalue in [" << worst_low << ", " << worst_high << "]");
  CHECK(worst_low >= 1 - 1e-12);  // never below: the step it gives is stable
  CHECK(worst_high < 1.15);
}

TEST_CASE("Hex8R: the same bits for 1, 2 and 3 threads, and an inverted element found", "[unit][kernel][hex8r][parallel]") {
  const LinearElastic mat(2700, 30e9, 0.25);
  HexScene s(5, 4, 3, 0.008, 9);
  std::mt19937 rng(6);
  std::uniform_real_distribution<Real> r(-1, 1);
  for (Real& c : s.v) c = 0.5 * r(rng);
  for (std::size_t e = 0; e < s.alive.size(); e += 7) s.alive[e] = 0;
  const std::size_t n_forces = std::size_t(s.mesh.n_elements()) * 24;
  std::vector<Real> first(n_forces), other(n_forces);
  auto bs1 = s.block_state(mat, 0.05);
  for (Real& c : bs1.stress) c = 1e6 * r(rng);
  for (Real& c : bs1.hourglass) c = 1e3 * r(rng);
  const auto start = bs1;
  const auto r1 = s.pass<true>(bs1, mat, 1e-4, 1, first.data());
  CHECK(r1.inverted < 0);
  CHECK(r1.hourglass_energy.value() > 0);
  for (int threads : {2, 3}) {
    auto bs = start;
    const auto rt = s.pass<true>(bs, mat, 1e-4, threads, other.data());
    CHECK(std::memcmp(first.data(), other.data(), n_forces * sizeof(Real)) == 0);
    CHECK(std::memcmp(bs1.stress.data(), bs.stress.data(), bs.stress.size() * sizeof(Real)) == 0);
    CHECK(std::memcmp(bs1.hourglass.data(), bs.hourglass.data(), bs.hourglass.size() * sizeof(Real)) == 0);
    CHECK(rt.strain_energy.value() == r1.strain_energy.value());
    CHECK(rt.hourglass_energy.value() == r1.hourglass_energy.value());
  }
  // collapse element 20 through itself: the pass names it
  const Index* en = s.mesh.block<Hex8R>().nodes(20);
  for (int k = 0; k < 3; ++k) std::swap(s.x[3 * std::size_t(en[0]) + k], s.x[3 * std::size_t(en[6]) + k]);
  s.alive[20] = 1;
  auto bs = start;
  CHECK(s.pass<false>(bs, mat, 1e-4, 2).inverted >= 0);
}
