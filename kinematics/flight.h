// The flight phase: a free-fall parabola (g fixed) fitted to the body CG, its
// uncertainty, and the entry into the water.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace divelab::kinematics {

inline constexpr double kGravity_m_per_s2 = 9.81;

struct FlightOptions {
  /// Fewest flight samples for the fit.
  int min_frames = 5;
  /// Samples skipped after take-off (the feet may still brush the board).
  int skip_frames = 1;
  /// A flight frame takes part in the fit only when its CG is known with at
  /// least this confidence (the landmarks' confidences weighted by their share
  /// of the CG; 0 where the pose was lost).
  double min_cg_confidence = 0.5;
  /// Robust fit: residuals beyond this many robust standard deviations get no
  /// weight (Tukey's biweight); 0 = plain least squares.
  double robust_cutoff_sd = 4.685;
  /// Pin the parabola at take-off with the CG measured there (interpolated
  /// between the last contact frame and the first flight frame, double weight):
  /// the extended body of the take-off is read better than a tight somersault.
  bool pin_takeoff = true;
  /// An entry predicted further than this beyond the last frame with a pose
  /// (s) has no distance or body angle: the diver opens for the entry in that
  /// time, and the body last seen is not the one that goes in.
  double max_entry_prediction_s = 0.25;
  /// The CG's height is known no better than this (m), whatever the fit's
  /// residuals say: the segment model's CG differs from a body's own by
  /// about a centimetre, and a pose model's keypoints sit off the joint
  /// centres it assumes. Added in quadrature to the take-off height's and
  /// the apex height's sd; and, as an offset that may differ by sqrt(2)
  /// times this between the two ends of the fitted span, to the velocity's.
  double cg_systematic_sd_m = 0.01;
  void Check() const;  // key: flight.*
};

struct FlightFit {
  bool valid = false;
  int first_index = -1, last_index = -1;
  /// Flight frames in the fitting range, those used, those skipped because the
  /// pose was lost or uncertain, and those the robust fit gave no weight.
  int candidate_samples = 0, samples = 0, skipped_samples = 0, rejected_samples = 0;
  double takeoff_time_s = 0;
  // Fitted free fall: y(t) = y0 + vy0 (t - t0) - g/2 (t - t0)^2, x(t) = x0 + vx0 (t - t0).
  double y0_m = 0, vy0_m_per_s = 0, x0_m = 0, vx0_m_per_s = 0;
  double apex_height_m = 0, apex_time_s = 0;
  double rms_residual_m = 0;
  /// How much the residuals' correlation in time widened the vertical
  /// variances (a Newey-West estimate over the independent one; >= 1).
  double correlation_inflation = 1;
  /// One standard deviation: from the fit's residuals and, for the take-off
  /// velocity, the take-off time's uncertainty (a uniform frame).
  double y0_sd_m = 0, vy0_sd_m_per_s = 0, x0_sd_m = 0, vx0_sd_m_per_s = 0, apex_height_sd_m = 0;
  /// g from a free parabola through the same samples and weights, and its sd:
  /// a check of the scale (metres), the clock and the digitising.
  double fitted_gravity_m_per_s2 = 0, fitted_gravity_sd_m_per_s2 = 0;
  // The thesis's criterion h = v^2 / 2g + y from the smoothed CG at take-off.
  double criterion_y_m = 0, criterion_vy_m_per_s = 0, criterion_height_m = 0;
  /// criterion_height_m - apex_height_m.
  double difference_m = 0;

  /// The fitted CG at time t.
  double CgY(double t) const;
  double CgX(double t) const;
};

/// What the fit is made from: per sample, the CG as measured (NaN where
/// unknown) and its confidence, and the smoothed CG for the criterion.
struct FlightData {
  const std::vector<double>* time_s = nullptr;
  const std::vector<double>* cg_x_m = nullptr;
  const std::vector<double>* cg_y_m = nullptr;
  const std::vector<double>* cg_confidence = nullptr;  // null: every known sample counts fully
  const std::vector<double>* smoothed_y_m = nullptr;
  const std::vector<double>* smoothed_vy_m_per_s = nullptr;
  // Per sample, a weight beside the confidence (a CG from the silhouette
  // is less certain than one from the pose); null: 1. Not a threshold.
  const std::vector<double>* sample_weight = nullptr;
};

/// Fits the flight parabola to the CG samples after take-off, from
/// `takeoff_index + 1 + skip_frames` to `last_index`, weighting each by its
/// confidence, skipping samples below min_cg_confidence and (robust fit)
/// outliers.
FlightFit FitFlight(const FlightOptions& options, const FlightData& data, int takeoff_index,
                    double takeoff_time_s, int last_index);

/// Linear interpolation of a sampled series at time t.
double InterpolateAt(const std::vector<double>& time_s, const std::vector<double>& v, double t);

/// A clip's clock `slowing` times real time in words: "as slow motion at
/// about 1/2.0" (slowing 2: its timestamps twice as far apart as the
/// moments they show) or "2.0 times faster than real time" (slowing 0.5).
/// A flight falls at g / slowing^2 on such a clock.
std::string ClockInWords(double slowing);

}  // namespace divelab::kinematics
