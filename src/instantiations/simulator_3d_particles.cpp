// Explicit instantiations: the shipped 3D Simulators whose conversion makes particles, and the particles-only one (shipped_simulators.hpp).
// One file per group, so that a build spreads them over its cores.
#include "femdem/shipped_simulators.hpp"

#if FEMDEM_EXPLICIT_SIMULATORS
namespace femdem {
template class Simulator<3, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<3>, InscribedParticle>;
template class Simulator<3, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<3>, ParticleCluster>;
template class Simulator<3, NoMaterial, contact::LinearSpringMohrCoulomb<3>>;
}  // namespace femdem
#endif
