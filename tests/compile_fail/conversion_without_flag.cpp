// A conversion rule that does not say whether it removes elements must be rejected with one message.
#include "femdem/material/linear_elastic.hpp"
#include "femdem/simulator.hpp"

struct VagueRule {
  int particles_per_element = 1;
};

static_assert(sizeof(femdem::Simulator<2, femdem::LinearElastic, femdem::NoContact, VagueRule>) > 0);
