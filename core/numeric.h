// Numeric constants shared by every stage.
#pragma once

#include <algorithm>
#include <limits>
#include <numbers>
#include <vector>

namespace divelab {

/// A value that was not measured: a gap in a track, an undefined angle.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Multiply radians by this to get degrees.
inline constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;
/// Multiply degrees by this to get radians.
inline constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

/// The median (the upper one of an even count); NaN for no values.
inline double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace divelab
