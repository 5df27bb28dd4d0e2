#pragma once
/// \file core/sym_tensor.hpp
/// Symmetric tensors (stress, strain) stored in Voigt order; see voigt_size in core/dim.hpp.
#include "femdem/core/dim.hpp"
#include "femdem/core/types.hpp"

namespace femdem {

/// A symmetric tensor in Voigt order: 2D [xx, yy, zz, xy], 3D [xx, yy, zz, xy, yz, xz].
/// Shear entries are tensor components (ε_xy = γ_xy / 2).
template <int Dim>
using Voigt = Eigen::Matrix<Real, voigt_size<Dim>, 1>;

/// The same vector named by its size N (4 in 2D, 6 in 3D): a template parameter that can be
/// deduced, for materials that serve both dimensions with one function template.
template <int N>
using VoigtN = Eigen::Matrix<Real, N, 1>;

/// Index of component (i, j) in Voigt storage; (2, 2) is zz in both dimensions.
template <int Dim>
[[nodiscard]] constexpr int voigt_index(int i, int j) {
  if (i == j) return i;
  const int a = i < j ? i : j, b = i < j ? j : i;
  if constexpr (Dim == 2) {
    return 3;  // only xy exists in 2D
  } else {
    return a == 0 ? (b == 1 ? 3 : 5) : 4;
  }
}

/// The full 3 × 3 tensor of a Voigt vector (2D: xz = yz = 0).
template <int Dim>
[[nodiscard]] inline Eigen::Matrix3d to_matrix3(const Voigt<Dim>& v) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m(0, 0) = v[0];
  m(1, 1) = v[1];
  m(2, 2) = v[2];
  m(0, 1) = m(1, 0) = v[3];
  if constexpr (Dim == 3) {
    m(1, 2) = m(2, 1) = v[4];
    m(0, 2) = m(2, 0) = v[5];
  }
  return m;
}

/// Voigt vector of the symmetric part of a 3 × 3 tensor (2D keeps xx, yy, zz, xy).
template <int Dim>
[[nodiscard]] inline Voigt<Dim> from_matrix3(const Eigen::Matrix3d& m) {
  Voigt<Dim> v;
  v[0] = m(0, 0);
  v[1] = m(1, 1);
  v[2] = m(2, 2);
  v[3] = 0.5 * (m(0, 1) + m(1, 0));
  if constexpr (Dim == 3) {
    v[4] = 0.5 * (m(1, 2) + m(2, 1));
    v[5] = 0.5 * (m(0, 2) + m(2, 0));
  }
  return v;
}

/// Double contraction a : b of two symmetric tensors in Voigt storage.
template <int Dim>
[[nodiscard]] inline Real double_dot(const Voigt<Dim>& a, const Voigt<Dim>& b) {
  Real s = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  for (int k = 3; k < voigt_size<Dim>; ++k) s += 2 * a[k] * b[k];
  return s;
}

/// Names of the Voigt components, for output headers and messages.
template <int Dim>
inline constexpr const char* voigt_names[voigt_size<Dim>] = {};
template <>
inline constexpr const char* voigt_names<2>[4] = {"xx", "yy", "zz", "xy"};
template <>
inline constexpr const char* voigt_names<3>[6] = {"xx", "yy", "zz", "xy", "yz", "xz"};

}  // namespace femdem
