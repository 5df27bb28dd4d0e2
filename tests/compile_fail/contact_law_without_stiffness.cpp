// A contact law without stiffness() (the stable step needs it) must be rejected with one message.
#include "femdem/material/linear_elastic.hpp"
#include "femdem/simulator.hpp"

struct SpringOnly {
  femdem::contact::ContactResponse<2> force(const femdem::contact::ContactKinematics<2>&,
                                            femdem::contact::ContactHistory<2>&) const {
    return {};
  }
  bool bonds_initial_contacts() const { return false; }
};

static_assert(sizeof(femdem::Simulator<2, femdem::LinearElastic, SpringOnly>) > 0);
