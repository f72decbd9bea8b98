// Numeric constants shared by every stage.
#pragma once

#include <algorithm>
#include <cmath>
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

/// The median with an even count taken as the mean of the two middle values
/// (Median takes the upper one): for a landmark's neighbours in time, k ± 1
/// and k ± 2, the upper one is a frame ahead, so a fast limb would sit a
/// frame's travel off its own median.
inline double CentredMedian(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

/// The jackknife's standard deviation of G replicates of an estimate:
/// sqrt((G - 1) / G * sum (x_g - mean)^2); NaN for fewer than two.
inline double JackknifeSd(const std::vector<double>& replicates) {
  if (replicates.size() < 2) return kNaN;
  const double g = static_cast<double>(replicates.size());
  double mean = 0, ss = 0;
  for (const double v : replicates) mean += v / g;
  for (const double v : replicates) ss += (v - mean) * (v - mean);
  return std::sqrt((g - 1) / g * ss);
}

/// The value at fraction p of the sorted values (index min(n - 1, floor(p n))); NaN for none.
inline double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return kNaN;
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(i), v.end());
  return v[i];
}

}  // namespace divelab
