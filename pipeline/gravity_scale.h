// Metres without calibration targets: the scale from the flight's fall.
//
// In flight the whole-body CG falls at g whatever the diver does, so the
// CG's vertical acceleration in pixels gives metres per pixel along the
// vertical, with the video's own timestamps. The landmarks come first (in
// pixels), the scale after: a provisional one from an average body's
// proportions puts them near metres, the kinematics' flight fit (per-landmark
// spline, no free-fall prior, gravity left free) measures the fall in those
// units, and the ratio to g corrects the scale. The board tip, with no tag
// to mark it, is given in pixels (calibration.board_tip).
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "capture/calibration.h"
#include "core/landmark_track.h"
#include "pipeline/options.h"

namespace divelab::pipeline {

/// The scale the flight gave.
struct GravityScale {
  capture::CalibrationResult calibration;  // a similarity: no tags, no lens model
  double scale_m_per_px = 0, scale_sd_m_per_px = 0;
  /// The proportions' first guess, and the fall it measured in its units.
  double provisional_m_per_px = 0;
  double fitted_gravity = 0, fitted_gravity_sd = 0;
  int flight_samples = 0;
};

/// The stature the provisional scale assumes (m): only its guess depends on
/// it; the flight sets the scale.
inline constexpr double kProvisionalStature_m = 1.75;

/// Fills `track`'s metres (x toward the water, y up, the board tip at rest
/// at the origin) from its pixels and returns the calibration that maps them.
/// Throws divelab::Error when the board tip is not given (with the toes'
/// pixel where the CG shows the board contact, as a suggestion), or the clip
/// shows no flight to scale from or no body to guess a first scale from.
GravityScale ScaleFromFlight(const PipelineOptions& options, cv::Size image_size,
                             LandmarkTrack& track);

}  // namespace divelab::pipeline
