#pragma once
/// \file time/step_profile.hpp
/// Where the wall-clock time of a run's steps went, per phase (Simulator::profile(), the
/// "profile" of summary.json).
#include <array>
#include <string_view>
#include <utility>

namespace femdem {

/// Wall-clock seconds of each part of the steps so far.
struct StepProfile {
  double fem = 0;                ///< loads, constraints, node update, element pass
  double particles = 0;          ///< particle update (DEM motion)
  double contact_detection = 0;  ///< candidate-list builds (broad phase)
  double contact_forces = 0;     ///< narrow phase and contact law (one fused loop), force scatter
  double conversion = 0;         ///< removing elements, making particles, skin and list updates
  double time_step = 0;          ///< stable-step evaluations
  double output = 0;             ///< observers (files, probes, callbacks)
  /// (name, seconds) of each part, in the order above (the names of summary.json's "profile").
  [[nodiscard]] std::array<std::pair<std::string_view, double>, 7> parts() const {
    return {{{"fem", fem}, {"particles", particles}, {"contact_detection", contact_detection},
             {"contact_forces", contact_forces}, {"conversion", conversion}, {"time_step", time_step}, {"output", output}}};
  }
  [[nodiscard]] double total() const {
    double t = 0;
    for (const auto& [name, seconds] : parts()) t += seconds;
    return t;
  }
};

}  // namespace femdem
