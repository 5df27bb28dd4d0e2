#pragma once
/// \file tests/fuzz/targets.hpp
/// What each fuzz target feeds its bytes to. A femdem::Error is the reader doing its job (bad
/// input named and refused); any other exception, a crash, a sanitizer report, a leak or a hang
/// is a finding. The libFuzzer entry points (fuzz_*.cpp) and the regression test that replays
/// tests/fuzz/regressions/ (tests/unit/test_fuzz_regressions.cpp) call the same functions.
#include "femdem/core/error.hpp"
#include "femdem/io/gmsh.hpp"
#include "femdem/io/particles_csv.hpp"
#include "femdem/io/scene.hpp"

#include <string_view>

namespace femdem::fuzz {

/// The scene reader (TOML, then every table's keys and values).
inline void scene(std::string_view text) {
  try {
    (void)io::parse_scene(text, "fuzz.toml");
  } catch (const Error&) {
  }
}

/// The Gmsh reader, 2.2 and 4.1 ASCII (it tells them apart by $MeshFormat), as a 2D and a 3D mesh.
inline void gmsh(std::string_view text) {
  try {
    (void)io::parse_gmsh<2>(text, "fuzz.msh");
  } catch (const Error&) {
  }
  try {
    (void)io::parse_gmsh<3>(text, "fuzz.msh");
  } catch (const Error&) {
  }
}

/// The particle table reader, 2D and 3D.
inline void particles(std::string_view text) {
  try {
    (void)io::parse_particles_csv<2>(text, "fuzz.csv");
  } catch (const Error&) {
  }
  try {
    (void)io::parse_particles_csv<3>(text, "fuzz.csv");
  } catch (const Error&) {
  }
}

}  // namespace femdem::fuzz
