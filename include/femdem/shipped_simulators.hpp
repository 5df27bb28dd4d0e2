#pragma once
/// \file shipped_simulators.hpp
/// The Simulators that femdem compiles once, in src/instantiations/: every combination of
/// policies the `femdem` command runs, in 2D and 3D. Code that includes this header (femdem.hpp
/// does) links them from the library instead of compiling them again; a Simulator of other
/// policies is compiled where it is used.
#include "femdem/contact/laws/linear_spring_mohr_coulomb.hpp"
#include "femdem/conversion/rules.hpp"
#include "femdem/core/eigen_alignment.hpp"
#include "femdem/material/linear_elastic.hpp"
#include "femdem/material/mohr_coulomb_softening.hpp"
#include "femdem/particle_simulator.hpp"
#include "femdem/simulator.hpp"

/// Whether the shipped Simulators are explicitly instantiated. clang before 16 instantiates the
/// members whose constraints fail (`requires has_contact` of a model without contacts) in an
/// explicit instantiation; there, every Simulator is compiled where it is used instead.
#if defined(__clang__) && __clang_major__ < 16
#define FEMDEM_EXPLICIT_SIMULATORS 0
#else
#define FEMDEM_EXPLICIT_SIMULATORS 1
#endif

#if FEMDEM_EXPLICIT_SIMULATORS
namespace femdem {
// 2D
extern template class Simulator<2, LinearElastic>;
extern template class Simulator<2, MohrCoulombSoftening>;
extern template class Simulator<2, MohrCoulombSoftening, NoContact, DeleteElement>;
extern template class Simulator<2, LinearElastic, contact::LinearSpringMohrCoulomb<2>>;
extern template class Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>>;
extern template class Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>, DeleteElement>;
extern template class Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>, InscribedParticle>;
extern template class Simulator<2, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<2>, ParticleCluster>;
extern template class Simulator<2, NoMaterial, contact::LinearSpringMohrCoulomb<2>>;  // particles only
// 3D
extern template class Simulator<3, LinearElastic>;
extern template class Simulator<3, MohrCoulombSoftening>;
extern template class Simulator<3, MohrCoulombSoftening, NoContact, DeleteElement>;
extern template class Simulator<3, LinearElastic, contact::LinearSpringMohrCoulomb<3>>;
extern template class Simulator<3, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<3>>;
extern template class Simulator<3, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<3>, DeleteElement>;
extern template class Simulator<3, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<3>, InscribedParticle>;
extern template class Simulator<3, MohrCoulombSoftening, contact::LinearSpringMohrCoulomb<3>, ParticleCluster>;
extern template class Simulator<3, NoMaterial, contact::LinearSpringMohrCoulomb<3>>;  // particles only
}  // namespace femdem
#endif
