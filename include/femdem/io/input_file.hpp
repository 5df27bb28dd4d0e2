#pragma once
/// \file io/input_file.hpp
/// Reading an input file (scene, mesh, particle table) whole, after checking that it is one:
/// a directory, a device (/dev/urandom), a pipe or a file beyond the size limit of its kind is
/// refused with an InputError that says which, instead of a read that never ends.
#include <cstdint>
#include <filesystem>
#include <string>

namespace femdem::io {

/// What the file is, for messages ("scene file") and its size limit in bytes.
struct InputKind {
  const char* name;
  std::uintmax_t max_bytes;
};
inline constexpr InputKind scene_file{"scene file", std::uintmax_t(64) << 20};        // 64 MiB of TOML
inline constexpr InputKind mesh_file{"mesh file", std::uintmax_t(16) << 30};          // 16 GiB of Gmsh ASCII
inline constexpr InputKind particle_file{"particle file", std::uintmax_t(8) << 30};   // 8 GiB of CSV
inline constexpr InputKind checkpoint_file{"checkpoint file", std::uintmax_t(64) << 30};  // 64 GiB of state

/// The file's content. Throws InputError (the path, what it is instead, the fix).
[[nodiscard]] std::string read_input_file(const std::filesystem::path& file, const InputKind& kind);

/// The same checks without reading (a .geo that gmsh will read).
void check_input_file(const std::filesystem::path& file, const InputKind& kind);

}  // namespace femdem::io
