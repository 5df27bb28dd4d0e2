// A damping model without update() must be rejected with one message naming it.
#include "femdem/material/linear_elastic.hpp"
#include "femdem/simulator.hpp"

struct SilentDamping {
  double coefficient = 0.1;
};

static_assert(sizeof(femdem::Simulator<2, femdem::LinearElastic, femdem::NoContact, femdem::NoConversion, SilentDamping>) > 0);
