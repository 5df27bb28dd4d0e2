// A material whose density() exists with another signature must be rejected with one message
// that says so and gives the signature it must have.
#include "femdem/simulator.hpp"

struct DensityOfTemperature {
  struct State {};
  static constexpr bool is_elastic = true;
  static constexpr std::array<std::string_view, 0> state_field_names{};
  femdem::Real density(femdem::Real temperature) const { return 2700 - temperature; }
};

static_assert(sizeof(femdem::Simulator<2, DensityOfTemperature>) > 0);
