#pragma once
/// \file core/eigen_alignment.hpp
/// Eigen's static alignment is part of femdem's binary interface: a fixed-size vector such as
/// Voigt<2> is 16-byte aligned with SSE and 32-byte aligned with AVX (-march=native on a machine
/// that has it), so a program and a library compiled with different flags lay the same objects
/// out differently and corrupt them across the boundary, silently. The compiled library defines
/// one symbol named by the alignment it was built with; a program that includes this header
/// (shipped_simulators.hpp and femdem.hpp do) refers to the symbol of its own alignment, so that
/// a mismatch fails at link time with the cause in the name:
///   undefined reference to `femdem::abi::eigen_static_alignment_32_bytes'
/// Fix: build the program with the flags of the library (the package records them:
/// femdem_EIGEN_MAX_STATIC_ALIGN_BYTES in femdemConfig.cmake), or rebuild femdem with the program's.
#include <Eigen/Core>

#define FEMDEM_EIGEN_ALIGNMENT_NAME_(n) eigen_static_alignment_##n##_bytes
#define FEMDEM_EIGEN_ALIGNMENT_NAME(n) FEMDEM_EIGEN_ALIGNMENT_NAME_(n)

namespace femdem::abi {
/// Defined by the library (src/core/eigen_alignment.cpp) for the alignment it was built with.
extern const int FEMDEM_EIGEN_ALIGNMENT_NAME(EIGEN_MAX_STATIC_ALIGN_BYTES);
/// This program's reference to it (kept by the compiler even though nothing reads it).
[[gnu::used]] inline const int* const eigen_alignment_of_this_program = &FEMDEM_EIGEN_ALIGNMENT_NAME(EIGEN_MAX_STATIC_ALIGN_BYTES);
}  // namespace femdem::abi
