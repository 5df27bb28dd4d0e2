// A material without elastic_moduli() must be rejected with one message naming it.
#include "femdem/simulator.hpp"

struct NoModuliMaterial {
  struct State {};
  static constexpr bool is_elastic = true;
  static constexpr std::array<std::string_view, 0> state_field_names{};
  femdem::Real density() const { return 1; }
};

static_assert(sizeof(femdem::Simulator<2, NoModuliMaterial>) > 0);
