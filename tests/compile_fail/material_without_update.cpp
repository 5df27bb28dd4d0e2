// A material without update() must be rejected with one message naming update.
#include "femdem/simulator.hpp"

struct NoUpdateMaterial {
  struct State {};
  static constexpr bool is_elastic = true;
  static constexpr std::array<std::string_view, 0> state_field_names{};
  femdem::Real density() const { return 1; }
  femdem::ElasticModuli elastic_moduli() const { return {1, 1}; }
  State initial_state(const femdem::PointInfo&) const { return {}; }
};

static_assert(sizeof(femdem::Simulator<3, NoUpdateMaterial>) > 0);
