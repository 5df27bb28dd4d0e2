#pragma once
/// \file core/piecewise_linear.hpp
/// A piecewise-linear function y(x) from (x, y) points, constant beyond the first and last.
#include "femdem/core/error.hpp"
#include "femdem/core/types.hpp"

#include <string>
#include <utility>
#include <vector>

namespace femdem {

class PiecewiseLinear {
 public:
  PiecewiseLinear() = default;
  /// Points sorted by strictly increasing x; throws InputError otherwise.
  explicit PiecewiseLinear(std::vector<std::pair<Real, Real>> points, const std::string& name = "table")
      : points_(std::move(points)) {
    if (points_.empty()) throw InputError(name, "a table needs at least one point", "give [[x, y], ...]");
    for (std::size_t i = 1; i < points_.size(); ++i)
      if (!(points_[i].first > points_[i - 1].first))
        throw InputError(name, "the x values must increase strictly", "sort the points by plastic strain");
  }
  [[nodiscard]] bool empty() const { return points_.empty(); }
  [[nodiscard]] const std::vector<std::pair<Real, Real>>& points() const { return points_; }

  [[nodiscard]] Real operator()(Real x) const {
    if (x <= points_.front().first) return points_.front().second;
    for (std::size_t i = 1; i < points_.size(); ++i)
      if (x <= points_[i].first) {
        const auto& [x0, y0] = points_[i - 1];
        const auto& [x1, y1] = points_[i];
        return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
      }
    return points_.back().second;
  }

 private:
  std::vector<std::pair<Real, Real>> points_;
};

}  // namespace femdem
