// A material without the nested State type must be rejected with one message naming State.
#include "femdem/simulator.hpp"

struct NoStateMaterial {
  static constexpr bool is_elastic = true;
  static constexpr std::array<std::string_view, 0> state_field_names{};
  femdem::Real density() const { return 1; }
  femdem::ElasticModuli elastic_moduli() const { return {1, 1}; }
};

static_assert(sizeof(femdem::Simulator<2, NoStateMaterial>) > 0);
