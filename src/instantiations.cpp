// Explicit instantiations of the Simulator for the shipped material, in 2D and 3D: user code that
// includes femdem.hpp links these instead of compiling them again.
#include "femdem/femdem.hpp"

namespace femdem {
template class Simulator<2, LinearElastic>;
template class Simulator<3, LinearElastic>;
}  // namespace femdem
