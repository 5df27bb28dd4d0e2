// The symbol that names the Eigen static alignment the library is built with (core/eigen_alignment.hpp).
#include "femdem/core/eigen_alignment.hpp"

namespace femdem::abi {
extern const int FEMDEM_EIGEN_ALIGNMENT_NAME(EIGEN_MAX_STATIC_ALIGN_BYTES) = EIGEN_MAX_STATIC_ALIGN_BYTES;
}  // namespace femdem::abi
