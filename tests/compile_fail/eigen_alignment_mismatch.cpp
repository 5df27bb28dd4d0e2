// A program compiled with another Eigen static alignment than the library (here: none, as
// EIGEN_MAX_STATIC_ALIGN_BYTES=0 gives; -march=native on an AVX machine gives 32) must fail to
// link, naming the alignment, instead of corrupting fixed-size vectors across the boundary.
#include "femdem/core/eigen_alignment.hpp"

int main() { return 0; }
