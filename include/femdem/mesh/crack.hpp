#pragma once
/// \file mesh/crack.hpp
/// Pre-existing cracks ([[crack]] in a scene): the mesh is cut along the element faces (edges
/// in 2D) that lie on a segment (2D) or on a planar rectangle or disc (3D). Each node on the cut
/// is duplicated once per side, so that the elements on the two sides no longer share it and the
/// crack can open; a node on the crack's front inside the body (a tip in 2D, the rim in 3D) stays
/// whole: the elements around it are still joined through the uncut faces beyond the front. The
/// faces of the cut join the block's skin: particles touch them, and with face contact
/// (contact/face_contact.hpp) they touch each other.
#include "femdem/mesh/mesh.hpp"

#include <string>
#include <vector>

namespace femdem {

/// A 2D crack: the segment from `from` to `to`.
template <int Dim>
struct CrackSegment {
  Vec<Dim> from = Vec<Dim>::Zero(), to = Vec<Dim>::Zero();
  std::string where;  ///< for messages ("scene.toml:12")
};

/// A 3D crack: a rectangle or a disc in the plane through `center` of normal `normal`.
struct CrackPlane {
  Vec<3> center = Vec<3>::Zero();
  Vec<3> normal = Vec<3>::UnitZ();  ///< any length but zero
  /// The rectangle's first side, projected on the plane; zero: the projection of x (of y when
  /// the normal is within 25° of x).
  Vec<3> axis = Vec<3>::Zero();
  Real length = 0, width = 0;  ///< the rectangle's sides: along `axis`, along normal × axis
  Real radius = 0;             ///< > 0: a disc of this radius (length and width unused)
  std::string where;           ///< for messages ("scene.toml:12")

  /// The in-plane unit axes (u along `axis`, v = n × u) and the unit normal n.
  void frame(Vec<3>& u, Vec<3>& v, Vec<3>& n) const;
  /// Whether x (on the plane) lies inside the shape, within `tol`.
  [[nodiscard]] bool contains(const Vec<3>& x, Real tol) const;
  [[nodiscard]] Real area() const;
  [[nodiscard]] Real perimeter() const;
};

/// What cut_along_cracks did.
struct CrackCut {
  Index faces = 0;      ///< interior element faces (edges in 2D) cut
  Index new_nodes = 0;  ///< nodes added (the duplicates)
  Real covered = 0;     ///< the length (2D) or area (3D) of the mesh faces on the cracks
};

/// The mesh cut along the segments (2D). Node and element tags are kept, duplicates get new tags
/// above the largest; groups keep their elements, facets (on the side of their element) and
/// nodes (a duplicated node is in every group of the original). Throws InputError when the
/// element edges on a segment do not cover it (the crack must be a line of the mesh: embed it,
/// e.g. Gmsh's `Line{..} In Surface{..}`).
[[nodiscard]] Mesh<2> cut_along_cracks(const Mesh<2>& mesh, const std::vector<CrackSegment<2>>& cracks,
                                       CrackCut* report = nullptr);

/// The mesh cut along planar cracks (3D), as in 2D: the element faces cut are those whose nodes
/// lie on the crack's plane (within 1e-6 of its size) and whose centroid lies inside the shape.
/// A surface of the mesh that follows the shape's outline covers it exactly; faces that only
/// approximate it (a disc on a structured mesh) must cover its area to within a quarter of a face
/// along its perimeter, else InputError (the crack must be a surface of the mesh: embed it, e.g. Gmsh's
/// `Surface{..} In Volume{..}`). Any element shape: Tet4 faces are triangles, Hex8's quadrilaterals.
[[nodiscard]] Mesh<3> cut_along_cracks(const Mesh<3>& mesh, const std::vector<CrackPlane>& cracks,
                                       CrackCut* report = nullptr);

}  // namespace femdem
