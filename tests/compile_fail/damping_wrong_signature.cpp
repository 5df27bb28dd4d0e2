// A damping model whose update() exists with another signature must be told so (not "lacks").
#include "femdem/material/linear_elastic.hpp"
#include "femdem/simulator.hpp"

struct VelocityOnlyDamping {
  femdem::DampedUpdate update(femdem::Real v) const { return {0.9 * v, 0}; }  // no force, mass or step
  femdem::Real time_step_factor() const { return 1; }
};

static_assert(sizeof(femdem::Simulator<2, femdem::LinearElastic, femdem::NoContact, femdem::NoConversion, VelocityOnlyDamping>) > 0);
