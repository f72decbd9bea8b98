// Numeric constants shared by every stage.
#pragma once

#include <limits>
#include <numbers>

namespace divelab {

/// A value that was not measured: a gap in a track, an undefined angle.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Multiply radians by this to get degrees.
inline constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;
/// Multiply degrees by this to get radians.
inline constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

}  // namespace divelab
