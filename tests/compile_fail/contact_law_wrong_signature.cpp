// A contact law whose stiffness() exists with another signature must be rejected with one message
// that says so (not "lacks").
#include "femdem/material/linear_elastic.hpp"
#include "femdem/simulator.hpp"

struct AreaAndRadiusLaw {
  femdem::contact::ContactResponse<2> force(const femdem::contact::ContactKinematics<2>&,
                                            femdem::contact::ContactHistory<2>&) const {
    return {};
  }
  femdem::contact::SpringStiffness stiffness(femdem::Real area, femdem::Real radius) const { return {area, radius}; }
  bool bonds_initial_contacts() const { return false; }
};

static_assert(sizeof(femdem::Simulator<2, femdem::LinearElastic, AreaAndRadiusLaw>) > 0);
