#pragma once
/// \file material/principal_stress.hpp
/// Principal stresses of a Voigt tensor, sorted σ1 ≤ σ2 ≤ σ3 (compression negative, σ1 the most
/// compressive), and the tensor rebuilt from new principal values on the same principal axes.
/// In 2D (plane strain) σ_zz is a principal stress and takes part in the ordering.
#include "femdem/core/sym_tensor.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace femdem {

template <int N>
struct PrincipalStress {
  std::array<Real, 3> value{};  ///< σ1 ≤ σ2 ≤ σ3
  std::array<int, 3> axis{};    ///< 2D: 0 in-plane minimum, 1 in-plane maximum, 2 zz; 3D: eigenvector column
  // 2D: cos 2θ, sin 2θ of the in-plane maximum's direction; 3D: the eigenvectors
  Real cos2 = 1, sin2 = 0;
  Mat<3> vectors = Mat<3>::Identity();
};

namespace detail {

/// Eigenvalues (ascending) and orthonormal eigenvectors (the columns of V) of a symmetric 3 × 3
/// Voigt tensor: the trigonometric root of the characteristic cubic for the eigenvalue lying
/// apart from the other two, its vector from the best-conditioned cross product of the rows of
/// s − λI, the other two from the 2 × 2 block of s in the plane normal to it; the values are the
/// Rayleigh quotients of the vectors. As fast as Eigen's closed-form `computeDirect` (139 against
/// 135 ns here) and exact to rounding where it is not: with two principal values 1e-9 apart it
/// rebuilds the tensor to 1e-15 of its norm, `computeDirect` to 2e-9 (test_mohr_coulomb.cpp).
inline void symmetric_eigen3(const VoigtN<6>& s, std::array<Real, 3>& value, Mat<3>& V) {
  const Real a00 = s[0], a11 = s[1], a22 = s[2], a01 = s[3], a12 = s[4], a02 = s[5];
  const Real q = (a00 + a11 + a22) * (1.0 / 3);
  const Real off = a01 * a01 + a02 * a02 + a12 * a12;
  const Real b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
  const Real p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2 * off;
  if (!(p2 > 0)) { value = {a00, a11, a22}; V.setIdentity(); return; }
  const Real p = std::sqrt(p2 * (1.0 / 6));
  const Real det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02);
  const Real r = std::clamp(det / (2 * p * p * p), Real(-1), Real(1));
  const Real phi = std::acos(r) * (1.0 / 3);
  const Real c = std::cos(phi), sn = std::sqrt(std::max(Real(0), 1 - c * c));
  // cos(φ + 2π/3) = −½ cos φ − (√3/2) sin φ, φ ∈ [0, π/3]
  const Real high = q + 2 * p * c, low = q + p * (-c - 1.7320508075688772935 * sn);
  const Real mid = 3 * q - high - low;
  const Real first = high - mid >= mid - low ? high : low;
  const Real r00 = a00 - first, r11 = a11 - first, r22 = a22 - first;
  // cross products of the rows (r00 a01 a02), (a01 r11 a12), (a02 a12 r22)
  const Real c0x = a01 * a12 - a02 * r11, c0y = a02 * a01 - r00 * a12, c0z = r00 * r11 - a01 * a01;  // row0 × row1
  const Real c1x = a01 * r22 - a02 * a12, c1y = a02 * a02 - r00 * r22, c1z = r00 * a12 - a01 * a02;  // row0 × row2
  const Real c2x = r11 * r22 - a12 * a12, c2y = a12 * a02 - a01 * r22, c2z = a01 * a12 - r11 * a02;  // row1 × row2
  const Real n0 = c0x * c0x + c0y * c0y + c0z * c0z, n1 = c1x * c1x + c1y * c1y + c1z * c1z, n2 = c2x * c2x + c2y * c2y + c2z * c2z;
  Real vx = c0x, vy = c0y, vz = c0z, nv = n0;
  if (n1 > nv) vx = c1x, vy = c1y, vz = c1z, nv = n1;
  if (n2 > nv) vx = c2x, vy = c2y, vz = c2z, nv = n2;
  const Real iv = 1 / std::sqrt(nv);
  vx *= iv, vy *= iv, vz *= iv;
  // u ⟂ v
  Real ux, uy, uz;
  if (std::abs(vx) > std::abs(vy)) { const Real k = 1 / std::sqrt(vx * vx + vz * vz); ux = -vz * k, uy = 0, uz = vx * k; }
  else { const Real k = 1 / std::sqrt(vy * vy + vz * vz); ux = 0, uy = vz * k, uz = -vy * k; }
  const Real wx = vy * uz - vz * uy, wy = vz * ux - vx * uz, wz = vx * uy - vy * ux;
  const Real Aux = a00 * ux + a01 * uy + a02 * uz, Auy = a01 * ux + a11 * uy + a12 * uz, Auz = a02 * ux + a12 * uy + a22 * uz;
  const Real Awx = a00 * wx + a01 * wy + a02 * wz, Awy = a01 * wx + a11 * wy + a12 * wz, Awz = a02 * wx + a12 * wy + a22 * wz;
  const Real m00 = ux * Aux + uy * Auy + uz * Auz, m11 = wx * Awx + wy * Awy + wz * Awz, m01 = ux * Awx + uy * Awy + uz * Awz;
  const Real half = 0.5 * (m00 - m11), rad = std::sqrt(half * half + m01 * m01), mean = 0.5 * (m00 + m11);
  Real x = rad + half, y = m01;
  if (half < 0) x = m01, y = rad - half;
  const Real n = x * x + y * y;
  Real bx = ux, by = uy, bz = uz;
  if (n > 0) { const Real k = 1 / std::sqrt(n); bx = (x * ux + y * wx) * k, by = (x * uy + y * wy) * k, bz = (x * uz + y * wz) * k; }
  const Vec<3> v(vx, vy, vz), big(bx, by, bz), small(vy * bz - vz * by, vz * bx - vx * bz, vx * by - vy * bx);
  // v's value: its Rayleigh quotient = trace − the other two (exact for the trace)
  const Real lbig = mean + rad, lsmall = mean - rad, lv = (a00 + a11 + a22) - m00 - m11;
  // order: lsmall ≤ lbig; place lv
  if (lv <= lsmall) { value = {lv, lsmall, lbig}; V.col(0) = v, V.col(1) = small, V.col(2) = big; }
  else if (lv <= lbig) { value = {lsmall, lv, lbig}; V.col(0) = small, V.col(1) = v, V.col(2) = big; }
  else { value = {lsmall, lbig, lv}; V.col(0) = small, V.col(1) = big, V.col(2) = v; }
}


}  // namespace detail

template <int N>
[[nodiscard]] inline PrincipalStress<N> principal_stress(const VoigtN<N>& s) {
  PrincipalStress<N> p;
  std::array<Real, 3> raw;
  if constexpr (N == 4) {
    const Real mean = 0.5 * (s[0] + s[1]), half = 0.5 * (s[0] - s[1]);
    const Real r = std::sqrt(half * half + s[3] * s[3]);
    if (r > 0) {
      p.cos2 = half / r;
      p.sin2 = s[3] / r;
    }
    raw = {mean - r, mean + r, s[2]};
  } else {
    detail::symmetric_eigen3(s, raw, p.vectors);  // ascending already: the sort below keeps it
  }
  p.axis = {0, 1, 2};
  // sort the three (three compare-exchanges)
  auto order = [&](int i, int j) {
    if (raw[std::size_t(p.axis[std::size_t(j)])] < raw[std::size_t(p.axis[std::size_t(i)])]) std::swap(p.axis[std::size_t(i)], p.axis[std::size_t(j)]);
  };
  order(0, 1);
  order(1, 2);
  order(0, 1);
  for (int k = 0; k < 3; ++k) p.value[std::size_t(k)] = raw[std::size_t(p.axis[std::size_t(k)])];
  return p;
}

/// The tensor with principal values `value` (σ1 ≤ σ2 ≤ σ3 order of p) on the axes of p.
template <int N>
inline void rebuild_from_principal(VoigtN<N>& s, const PrincipalStress<N>& p, const std::array<Real, 3>& value) {
  std::array<Real, 3> raw{};
  for (int k = 0; k < 3; ++k) raw[std::size_t(p.axis[std::size_t(k)])] = value[std::size_t(k)];
  if constexpr (N == 4) {
    const Real mean = 0.5 * (raw[0] + raw[1]), r = 0.5 * (raw[1] - raw[0]);
    s[0] = mean + r * p.cos2;
    s[1] = mean - r * p.cos2;
    s[3] = r * p.sin2;
    s[2] = raw[2];
  } else {
    const Mat<3>& V = p.vectors;
    Mat<3> m = V * Eigen::Vector3d(raw[0], raw[1], raw[2]).asDiagonal() * V.transpose();
    s[0] = m(0, 0);
    s[1] = m(1, 1);
    s[2] = m(2, 2);
    s[3] = m(0, 1);
    s[4] = m(1, 2);
    s[5] = m(0, 2);
  }
}

}  // namespace femdem
