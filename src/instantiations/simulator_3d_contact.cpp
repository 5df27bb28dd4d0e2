// Explicit instantiations: the shipped 3D Simulators with the spring contact law (shipped_simulators.hpp).
// One file per group, so that a build spreads them over its cores.
#include "femdem/shipped_simulators.hpp"

#if FEMDEM_EXPLICIT_SIMULATORS
namespace femdem {
template class Simulator<3, LinearElastic, contact::LinearSpringMohrCoulomb<3>>;
template class Simulator<3, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<3>>;
template class Simulator<3, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<3>, DeleteElement>;
}  // namespace femdem
#endif
