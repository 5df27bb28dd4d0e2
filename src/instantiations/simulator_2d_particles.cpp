// Explicit instantiations: the shipped 2D Simulators whose conversion makes particles, and the particles-only one (shipped_simulators.hpp).
// One file per group, so that a build spreads them over its cores.
#include "femdem/shipped_simulators.hpp"

#if FEMDEM_EXPLICIT_SIMULATORS
namespace femdem {
template class Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>, InscribedParticle>;
template class Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>, ParticleCluster>;
template class Simulator<2, NoMaterial, contact::LinearSpringMohrCoulomb<2>>;
}  // namespace femdem
#endif
