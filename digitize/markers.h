// The marker backend: coloured markers on the 16 landmarks, found per frame
// as colour blobs with sub-pixel centroids and kept on the right landmark by
// continuity over time.
//
// Each landmark has its own hue (by default the convention `divelab synth`
// draws with `scene.markers: true`: landmark i at hue i * 180 / 16 on
// OpenCV's 0-180 scale, fully saturated). Blobs must be saturated and bright
// enough, of marker size, and near the landmark's previous position.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include "capture/calibration.h"
#include "capture/video_source.h"
#include "core/config.h"
#include "core/landmark_track.h"
#include "core/progress.h"

namespace divelab::digitize {

struct MarkerOptions {
  std::array<double, kLandmarkCount> hue{};  // OpenCV hue (0-180) per landmark
  double hue_tolerance = 4.0;
  double min_saturation = 150;
  double min_value = 60;
  double min_area_px = 8;
  double max_area_px = 400;
  double max_jump_px = 80;  // per frame, from the previous position
  // A blob whose every chain segment differs from that segment's median image
  // length by more than this fraction is dropped.
  double max_length_change = 0.35;
  void Check() const;
};

/// Reads `digitize.markers` (hues default to the synth convention).
MarkerOptions ReadMarkerOptions(const ConfigSection& root);

/// Finds the markers in one frame; nullopt for a landmark not found.
/// `previous` (px) guides the choice among candidate blobs.
std::array<std::optional<cv::Point2d>, kLandmarkCount> FindMarkers(
    const cv::Mat& bgr, const MarkerOptions& options,
    const std::array<std::optional<cv::Point2d>, kLandmarkCount>& previous);

/// Runs the marker backend over a video: pixels for every frame, metres
/// through `calibration`. Confidence is 1 where a marker was seen.
LandmarkTrack DigitizeMarkers(const std::filesystem::path& video,
                              const capture::VideoOptions& video_options,
                              const MarkerOptions& options,
                              const capture::CalibrationResult& calibration,
                              ProgressSink* progress = nullptr);

/// Writes the video with the skeleton and the landmarks drawn, each coloured
/// by its confidence (green seen, orange filled, red low), for checking by eye.
void WriteOverlay(const std::filesystem::path& video, const capture::VideoOptions& video_options,
                  const LandmarkTrack& track, const std::filesystem::path& out);

}  // namespace divelab::digitize
