#pragma once
/// \file fem/yield_cost_fit.hpp
/// What an element whose material yields costs in the element pass, in elastic elements, fitted
/// to the ranks' measured kernel seconds: each rank and balance check adds a sample — the shape
/// costs (mesh/partition.hpp element_cost()) of its elements that stayed elastic and of those that
/// yielded, and its seconds — and the least-squares fit of seconds = a · elastic + b · yielding
/// over every sample so far gives b / a. The balance weighs a shear band's elements by it: their
/// material's return (a principal decomposition) is several elastic paths in 3D.
#include <algorithm>
#include <array>

namespace femdem::fem {

class YieldCostFit {
 public:
  static constexpr double lowest = 1, highest = 16;  ///< the factor's bounds (noise, no samples)

  void add(double elastic, double yielding, double seconds) {
    if (!(seconds > 0)) return;
    sums_[0] += elastic * elastic, sums_[1] += elastic * yielding, sums_[2] += yielding * yielding;
    sums_[3] += elastic * seconds, sums_[4] += yielding * seconds;
  }
  /// b / a within [lowest, highest]; `lowest` until the samples tell the two costs apart (their
  /// mixes of elastic and yielding elements differ).
  [[nodiscard]] double factor() const {
    const auto& [ee, ey, yy, et, yt] = sums_;
    const double det = ee * yy - ey * ey;
    if (!(ee > 0 && yy > 0 && det > 1e-9 * ee * yy)) return lowest;
    const double a = (et * yy - yt * ey) / det, b = (yt * ee - et * ey) / det;
    return a > 0 && b > 0 ? std::clamp(b / a, lowest, highest) : lowest;
  }
  template <class Archive>
  void serialize(Archive& ar) {
    ar(sums_);
  }

 private:
  std::array<double, 5> sums_{};  ///< Σ e², Σ e y, Σ y², Σ e t, Σ y t
};

}  // namespace femdem::fem
