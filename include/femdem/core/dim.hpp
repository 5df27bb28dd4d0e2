#pragma once
/// \file core/dim.hpp
/// Compile-time facts that depend only on the spatial dimension.
#include <concepts>

namespace femdem {

/// femdem models are two- or three-dimensional; everything templated on Dim checks this.
template <int Dim>
concept SpatialDimension = (Dim == 2 || Dim == 3);

/// Number of stored components of a symmetric tensor (stress, strain) in Voigt order.
/// 2D keeps the out-of-plane normal component: [xx, yy, zz, xy]; 3D: [xx, yy, zz, xy, yz, xz].
/// Shear entries hold tensor components (ε_xy, not the engineering γ_xy = 2 ε_xy).
template <int Dim>
inline constexpr int voigt_size = Dim == 2 ? 4 : 6;

}  // namespace femdem
