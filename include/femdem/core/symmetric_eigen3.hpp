#pragma once
/// \file core/symmetric_eigen3.hpp
/// Eigenvalues and eigenvectors of a symmetric 3 × 3 tensor in closed form (principal stresses,
/// the stable step's element eigenvalue).
#include "femdem/core/sym_tensor.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace femdem {

/// The eigenvalues of a symmetric 3 × 3 tensor s in Voigt order (xx, yy, zz, xy, yz, xz), ascending:
/// the trigonometric roots of the characteristic cubic: to rounding of the tensor's norm where the
/// values lie apart, within about 1e-8 of it where two nearly coincide (the acos of an argument
/// near ±1 keeps half the digits; symmetric_eigen3's Rayleigh quotients keep them all).
inline std::array<Real, 3> symmetric_eigenvalues3(const VoigtN<6>& s) {
  const Real a00 = s[0], a11 = s[1], a22 = s[2], a01 = s[3], a12 = s[4], a02 = s[5];
  const Real q = (a00 + a11 + a22) * (1.0 / 3);
  const Real b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
  const Real p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2 * (a01 * a01 + a02 * a02 + a12 * a12);
  if (!(p2 > 0)) return {q, q, q};  // isotropic
  const Real p = std::sqrt(p2 * (1.0 / 6));
  const Real det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02);
  const Real phi = std::acos(std::clamp(det / (2 * p * p * p), Real(-1), Real(1))) * (1.0 / 3);
  const Real c = std::cos(phi), sn = std::sqrt(std::max(Real(0), 1 - c * c));
  // cos(φ + 2π/3) = −½ cos φ − (√3/2) sin φ, φ ∈ [0, π/3]
  const Real high = q + 2 * p * c, low = q + p * (-c - 1.7320508075688772935 * sn);
  return {low, 3 * q - high - low, high};
}

/// Eigenvalues (ascending) and orthonormal eigenvectors (the columns of V) of a symmetric 3 × 3
/// tensor s in Voigt order: the eigenvalue lying apart from the other two from the cubic
/// (symmetric_eigenvalues3), its vector from the best-conditioned cross product of the rows of
/// s − λI, the other two from the 2 × 2 block of s in the plane normal to it; the values are the
/// Rayleigh quotients of the vectors. As fast as Eigen's closed-form `computeDirect` (139 against
/// 135 ns here) and exact to rounding where it is not: with two principal values 1e-9 apart it
/// rebuilds the tensor to 1e-15 of its norm, `computeDirect` to 2e-9 (test_mohr_coulomb.cpp).
inline void symmetric_eigen3(const VoigtN<6>& s, std::array<Real, 3>& value, Mat<3>& V) {
  const Real a00 = s[0], a11 = s[1], a22 = s[2], a01 = s[3], a12 = s[4], a02 = s[5];
  if (a01 == 0 && a12 == 0 && a02 == 0 && a00 == a11 && a11 == a22) {  // isotropic: every direction is principal
    value = {a00, a11, a22};
    V.setIdentity();
    return;
  }
  const auto [low, mid, high] = symmetric_eigenvalues3(s);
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
  if (std::abs(vx) > std::abs(vy)) {
    const Real k = 1 / std::sqrt(vx * vx + vz * vz);
    ux = -vz * k, uy = 0, uz = vx * k;
  } else {
    const Real k = 1 / std::sqrt(vy * vy + vz * vz);
    ux = 0, uy = vz * k, uz = -vy * k;
  }
  const Real wx = vy * uz - vz * uy, wy = vz * ux - vx * uz, wz = vx * uy - vy * ux;
  const Real Aux = a00 * ux + a01 * uy + a02 * uz, Auy = a01 * ux + a11 * uy + a12 * uz, Auz = a02 * ux + a12 * uy + a22 * uz;
  const Real Awx = a00 * wx + a01 * wy + a02 * wz, Awy = a01 * wx + a11 * wy + a12 * wz, Awz = a02 * wx + a12 * wy + a22 * wz;
  const Real m00 = ux * Aux + uy * Auy + uz * Auz, m11 = wx * Awx + wy * Awy + wz * Awz, m01 = ux * Awx + uy * Awy + uz * Awz;
  const Real half = 0.5 * (m00 - m11), rad = std::sqrt(half * half + m01 * m01), mean = 0.5 * (m00 + m11);
  Real x = rad + half, y = m01;
  if (half < 0) x = m01, y = rad - half;
  const Real n = x * x + y * y;
  Real bx = ux, by = uy, bz = uz;
  if (n > 0) {
    const Real k = 1 / std::sqrt(n);
    bx = (x * ux + y * wx) * k, by = (x * uy + y * wy) * k, bz = (x * uz + y * wz) * k;
  }
  const Vec<3> v(vx, vy, vz), big(bx, by, bz), small(vy * bz - vz * by, vz * bx - vx * bz, vx * by - vy * bx);
  // v's value: its Rayleigh quotient = trace − the other two (exact for the trace)
  const Real lbig = mean + rad, lsmall = mean - rad, lv = (a00 + a11 + a22) - m00 - m11;
  // order: lsmall ≤ lbig; place lv
  if (lv <= lsmall) {
    value = {lv, lsmall, lbig};
    V << v, small, big;
  } else if (lv <= lbig) {
    value = {lsmall, lv, lbig};
    V << small, v, big;
  } else {
    value = {lsmall, lbig, lv};
    V << small, big, v;
  }
}


}  // namespace femdem
