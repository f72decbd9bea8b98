// The flight phase: a free-fall parabola (g fixed) fitted to the body CG.
#pragma once

#include <vector>

namespace divelab::kinematics {

inline constexpr double kGravity_m_per_s2 = 9.81;

struct FlightOptions {
  /// Fewest flight samples for the fit.
  int min_frames = 5;
  /// Samples skipped after take-off (the feet may still brush the board).
  int skip_frames = 1;
  void Check() const;  // key: flight.*
};

struct FlightFit {
  bool valid = false;
  int first_index = -1, last_index = -1, samples = 0;
  double takeoff_time_s = 0;
  // Fitted free fall: y(t) = y0 + vy0 (t - t0) - g/2 (t - t0)^2, x(t) = x0 + vx0 (t - t0).
  double y0_m = 0, vy0_m_per_s = 0, x0_m = 0, vx0_m_per_s = 0;
  double apex_height_m = 0, apex_time_s = 0;
  double rms_residual_m = 0;
  // The thesis's criterion h = v^2 / 2g + y from the smoothed CG at take-off.
  double criterion_y_m = 0, criterion_vy_m_per_s = 0, criterion_height_m = 0;
  /// criterion_height_m - apex_height_m.
  double difference_m = 0;
};

/// Fits the flight parabola to the (unsmoothed) CG samples after take-off, from
/// `takeoff_index + 1 + skip_frames` to `last_index`. Samples with NaN are skipped.
/// `smoothed_y`, `smoothed_vy` give the criterion at `takeoff_time_s`.
FlightFit FitFlight(const FlightOptions& options, const std::vector<double>& time_s,
                    const std::vector<double>& cg_x, const std::vector<double>& cg_y,
                    int takeoff_index, double takeoff_time_s, int last_index,
                    const std::vector<double>& smoothed_y, const std::vector<double>& smoothed_vy);

/// Linear interpolation of a sampled series at time t.
double InterpolateAt(const std::vector<double>& time_s, const std::vector<double>& v, double t);

}  // namespace divelab::kinematics
