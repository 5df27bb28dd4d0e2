#pragma once
/// \file io/gmsh.hpp
/// Gmsh meshes: the ASCII .msh formats 4.1 and 2.2 in, and .geo scripts meshed by the gmsh
/// program. Physical groups become named groups: of the model's dimension they hold elements
/// (material regions), one dimension lower boundary facets (loads) and their nodes, lower
/// still nodes only (constraints on points or curves in 3D).
#include "femdem/mesh/mesh.hpp"

#include <filesystem>
#include <string>
#include <string_view>

namespace femdem::io {

/// Reads a .msh file (4.1 or 2.2, ASCII). Throws InputError naming the line and a fix.
template <int Dim>
[[nodiscard]] Mesh<Dim> read_gmsh(const std::filesystem::path& file, bool spatial_order = true);

/// Parses .msh text; `source` names it in messages.
template <int Dim>
[[nodiscard]] Mesh<Dim> parse_gmsh(std::string_view text, const std::string& source, bool spatial_order = true);

/// Meshes a .geo script with the gmsh program into `msh` (format 4.1) in `dim` dimensions.
/// Throws InputError when gmsh is missing or fails (its log is quoted).
void mesh_geo(const std::filesystem::path& geo, const std::filesystem::path& msh, int dim);

extern template Mesh<2> read_gmsh<2>(const std::filesystem::path&, bool);
extern template Mesh<3> read_gmsh<3>(const std::filesystem::path&, bool);
extern template Mesh<2> parse_gmsh<2>(std::string_view, const std::string&, bool);
extern template Mesh<3> parse_gmsh<3>(std::string_view, const std::string&, bool);

}  // namespace femdem::io
