#pragma once
/// \file material/principal_stress.hpp
/// Principal stresses of a Voigt tensor, sorted σ1 ≤ σ2 ≤ σ3 (compression negative, σ1 the most
/// compressive), and the tensor rebuilt from new principal values on the same principal axes.
/// In 2D (plane strain) σ_zz is a principal stress and takes part in the ordering.
#include "femdem/core/sym_tensor.hpp"
#include "femdem/core/symmetric_eigen3.hpp"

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
    symmetric_eigen3(s, raw, p.vectors);  // ascending already: the sort below keeps it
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
