// Explicit instantiations of the Simulator for the shipped policies, in 2D and 3D: user code that
// includes femdem.hpp links these instead of compiling them again.
#include "femdem/femdem.hpp"

namespace femdem {
template class Simulator<2, LinearElastic>;
template class Simulator<3, LinearElastic>;
template class Simulator<2, MohrCoulombSoftening>;
template class Simulator<3, MohrCoulombSoftening>;
template class Simulator<2, MohrCoulombSoftening, NoContact, DeleteElement>;
template class Simulator<3, MohrCoulombSoftening, NoContact, DeleteElement>;
}  // namespace femdem
