// Explicit instantiations: the shipped 2D Simulators whose conversion makes particles (shipped_simulators.hpp).
// One file per group, so that a build spreads them over its cores.
#include "femdem/shipped_simulators.hpp"

#if FEMDEM_EXPLICIT_SIMULATORS
namespace femdem {
template class Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>, InscribedParticle>;
template class Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>, ParticleCluster>;
}  // namespace femdem
#endif
