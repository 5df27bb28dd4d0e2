// Explicit instantiations: the shipped 3D Simulators without contacts (shipped_simulators.hpp).
// One file per group, so that a build spreads them over its cores.
#include "femdem/shipped_simulators.hpp"

#if FEMDEM_EXPLICIT_SIMULATORS
namespace femdem {
template class Simulator<3, LinearElastic>;
template class Simulator<3, MohrCoulombSoftening>;
template class Simulator<3, MohrCoulombSoftening, NoContact, DeleteElement>;
}  // namespace femdem
#endif
