#pragma once
/// \file mesh/generators.hpp
/// Structured meshes of rectangles and boxes, built in code (tests, benchmarks, custom drivers).
#include "femdem/mesh/mesh.hpp"

#include <functional>

namespace femdem {

enum class CellShape {
  quad,      ///< 2D: one Quad4 per cell
  triangle,  ///< 2D: two Tri3 per cell (diagonal from lower left to upper right)
  hex,       ///< 3D: one Hex8 per cell
  tet,       ///< 3D: six Tet4 per cell (Kuhn split, conforming between cells)
};

/// nx × ny cells over [origin, origin + size]. Groups: "body" (elements); "left", "right",
/// "bottom", "top" (boundary edges, also named "xmin", "xmax", "ymin", "ymax"), "boundary"
/// (all of them); the corners
/// "corner_ll", "corner_lr", "corner_ul", "corner_ur" (points). `map` moves nodes after
/// placement (distorted meshes); it must keep every element's orientation.
[[nodiscard]] Mesh<2> structured_rectangle(const Vec<2>& size, Index nx, Index ny, CellShape cell = CellShape::quad,
                                           const Vec<2>& origin = Vec<2>::Zero(),
                                           const std::function<Vec<2>(const Vec<2>&)>& map = {},
                                           bool spatial_order = true);

/// nx × ny × nz cells. Groups: "body"; "xmin", "xmax", "ymin", "ymax", "zmin", "zmax" (faces),
/// "boundary" (all of them).
[[nodiscard]] Mesh<3> structured_box(const Vec<3>& size, Index nx, Index ny, Index nz, CellShape cell = CellShape::hex,
                                     const Vec<3>& origin = Vec<3>::Zero(),
                                     const std::function<Vec<3>(const Vec<3>&)>& map = {},
                                     bool spatial_order = true);

}  // namespace femdem
