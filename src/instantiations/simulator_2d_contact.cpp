// Explicit instantiations: the shipped 2D Simulators with the spring contact law (shipped_simulators.hpp).
// One file per group, so that a build spreads them over its cores.
#include "femdem/shipped_simulators.hpp"

#if FEMDEM_EXPLICIT_SIMULATORS
namespace femdem {
template class Simulator<2, LinearElastic, contact::LinearSpringMohrCoulomb<2>>;
template class Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>>;
template class Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>, DeleteElement>;
}  // namespace femdem
#endif
