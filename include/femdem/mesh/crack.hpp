#pragma once
/// \file mesh/crack.hpp
/// Pre-existing cracks ([[crack]] in a scene): the mesh is cut along the element edges that lie
/// on a segment. Each node on the cut is duplicated once per side, so that the elements on the
/// two sides no longer share it and the crack can open; a node at a crack tip inside the body
/// stays whole (the crack ends there). The faces of the cut join the block's skin: particles
/// touch them, and with face contact (contact/face_contact.hpp) they touch each other.
#include "femdem/mesh/mesh.hpp"

#include <array>
#include <string>
#include <vector>

namespace femdem {

template <int Dim>
struct CrackSegment {
  Vec<Dim> from = Vec<Dim>::Zero(), to = Vec<Dim>::Zero();
  std::string where;  ///< for messages ("scene.toml:12")
};

/// What cut_along_cracks did.
struct CrackCut {
  Index edges = 0;       ///< element edges cut
  Index new_nodes = 0;   ///< nodes added (the duplicates)
};

/// The mesh cut along the segments (2D). Node and element tags are kept, duplicates get new tags
/// above the largest; groups keep their elements, facets (on the side of their element) and
/// nodes (a duplicated node is in every group of the original). Throws InputError when the
/// element edges on a segment do not cover it (the crack must be a line of the mesh: embed it,
/// e.g. Gmsh's `Line{..} In Surface{..}`), and for 3D meshes (crack planes are not available yet).
[[nodiscard]] Mesh<2> cut_along_cracks(const Mesh<2>& mesh, const std::vector<CrackSegment<2>>& cracks,
                                       CrackCut* report = nullptr);
[[nodiscard]] Mesh<3> cut_along_cracks(const Mesh<3>& mesh, const std::vector<CrackSegment<3>>& cracks,
                                       CrackCut* report = nullptr);

}  // namespace femdem
