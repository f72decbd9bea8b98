// The diver's silhouette where the pose model missed them: background
// subtraction in each such frame's own picture (a moving camera's other
// frames carried into it through the calibration's per-frame mapping),
// its centroid in the plane's metres. The seen frames beside those frames
// are measured too, so that the kinematics stage can relate the centroid
// to the CG (their difference depends on the body's shape and turn) and
// give the lost frames a CG with the larger sd that relation has.
#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "capture/calibration.h"
#include "capture/video_source.h"
#include "core/config.h"
#include "core/landmark_track.h"

namespace divelab::digitize {

/// Options of the silhouette fallback (config section `digitize.silhouette`).
struct SilhouetteOptions {
  bool enabled = true;
  int background_frames = 15;  // pictures sampled over the clip for the median background
  double min_difference =
      25;  // 0..255: least colour difference from the background that is the body
  // Seen frames this close (s) to a lost one are measured too, to relate
  // the silhouette's centroid to the CG.
  double reference_window_s = 0.3;
  // Not a config key: the water's height in the plane (m), which the
  // pipeline sets from board.height_above_water_m; NaN: unknown. A body
  // reaching the water shows only what is above it and throws up a
  // splash: its silhouette's centroid is not the body's.
  double water_y_m = std::numeric_limits<double>::quiet_NaN();
  void Check() const;  // error keys: digitize.silhouette.*
};
SilhouetteOptions ReadSilhouetteOptions(const ConfigSection& root);

/// What the fallback measured.
struct SilhouetteReport {
  std::vector<long> lost_frames;       // lost frames that got a centroid
  std::vector<long> reference_frames;  // seen frames measured beside them
  std::vector<long> missed_frames;     // lost frames where no plausible silhouette was found
  std::vector<std::string> warnings;
};

/// Measures the silhouette in the frames the pose lost between its first
/// and last seen frames, and in the seen frames within reference_window_s
/// of them, and writes the centroids (m) into track.silhouette_x_m/_y_m
/// (left empty when no frame was lost). One pass over the video; memory
/// holds background_frames pictures and a window round the diver per
/// measured frame.
SilhouetteReport MeasureSilhouettes(const std::filesystem::path& video,
                                    const capture::VideoOptions& video_options,
                                    const SilhouetteOptions& options,
                                    const capture::CalibrationResult& calibration,
                                    LandmarkTrack& track);

}  // namespace divelab::digitize
