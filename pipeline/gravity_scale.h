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
#include <optional>
#include <string>

#include "capture/calibration.h"
#include "capture/camera_registration.h"
#include "core/landmark_track.h"
#include "pipeline/options.h"

namespace divelab::pipeline {

/// The scale from the athlete's stature: ankle to shoulder (the near side's
/// ankle-knee-hip-shoulder chain, its median over the frames the pose model
/// is sure of) is 0.779 of standing height on average; bodies differ by about
/// 5 %, which is most of its sd.
struct StatureScale {
  double m_per_px = 0, sd_m_per_px = 0;
  double chain_px = 0;
  int frames = 0;
};

/// The scale from a known length in the picture (calibration.length): its
/// sd from the length's own and from each end's as picked in the picture.
struct LengthScale {
  double m_per_px = 0, sd_m_per_px = 0;
  double length_px = 0;
};

/// The scale the flight gave (and, with athlete.height_m or
/// calibration.length, the second source's).
struct GravityScale {
  capture::CalibrationResult calibration;  // a similarity: no tags, no lens model
  double scale_m_per_px = 0, scale_sd_m_per_px = 0;
  /// The proportions' first guess, and the fall it measured in its units.
  double provisional_m_per_px = 0;
  double fitted_gravity = 0, fitted_gravity_sd = 0;
  int flight_samples = 0;
  /// "gravity", "stature", "length", or "gravity+stature" / "gravity+length"
  /// (the two agreed and were combined).
  std::string source;
  std::optional<StatureScale> stature;
  std::optional<LengthScale> length;
  /// Set when the fall's and the second source's scales disagree (the warning).
  std::string disagreement;
  /// The camera's turn about its axis from the vertical the fall shows
  /// (deg, the image's down toward its right positive): as measured, its
  /// sd, and as applied (0 when within max(1 deg, 2 sd)).
  double roll_measured_deg = 0, roll_sd_deg = 0, roll_deg = 0;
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
                             LandmarkTrack& track, double roll_rad = 0);

/// The stature's scale alone. Throws divelab::Error (key calibration.scale)
/// when fewer than 10 frames show the chain.
StatureScale ScaleFromStature(double height_m, const LandmarkTrack& track);

/// The known length's scale. Throws ConfigError (key calibration.length.*)
/// for an end outside the picture.
LengthScale ScaleFromLength(const capture::KnownLength& length, cv::Size image);
/// Metres without targets as calibration.scale says: stature (athlete.height_m
/// required) or length (calibration.length required) alone, or gravity (auto
/// without tags) and, with calibration.length or else athlete.height_m, that
/// as a second source: combined when they agree within twice their sd, else
/// a warning that names the likelier cause (a slow-motion file: the fall
/// scales as the square of the time base) and the fall's scale stands.
GravityScale ScaleWithoutTargets(const PipelineOptions& options, cv::Size image_size,
                                 LandmarkTrack& track);

/// The same for a camera that pans, tilts or zooms (calibration.camera:
/// registered): the scale is found in the first frame's pixels, each
/// frame's landmarks carried there by its registration, and the calibration
/// maps every frame's own pixels (those `track` keeps) to the plane.
GravityScale ScaleWithoutTargets(const PipelineOptions& options, cv::Size image_size,
                                 LandmarkTrack& track,
                                 const capture::CameraRegistration& registration);

}  // namespace divelab::pipeline
