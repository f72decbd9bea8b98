// The springboard's free end followed in the picture, without a tag on it
// (a coach's video: issue 26, section 1).
//
// A springboard is a cantilever past its fulcrum: the bending moment, and
// with it the curvature, vanish at its free end, so the last metre of the
// board stays straight however deep the press. Columns of the picture
// across that stretch (from near_m to far_m behind the tip, clear of the
// diver's feet, which stand on the last 0.25 m) are each matched, as a thin
// vertical strip, against the first frame's: where the board is in each
// column. A line through them, carried to the end, is where the tip is.
// Each strip is the board's own look (its colour, its edges, what is behind
// it), so any board against any background will do as long as the first
// frame shows it unloaded.
#pragma once

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "capture/calibration.h"
#include "capture/video_source.h"

namespace divelab::capture {

/// One frame's board end.
struct BoardLineSample {
  long frame = 0;
  double time_s = 0;
  bool found = false;
  cv::Point2d tip_m;  // in the calibration's plane (the tip at rest at the origin)
  int columns = 0;    // the columns that agreed
  double rms_m = 0;   // their scatter about the line
};

/// Follows the board's end through `video`, whose first frame shows the
/// board unloaded. `calibration` maps each frame's pixels to the plane (the
/// tip at rest at the origin, x toward the water, y up; a registered camera
/// per frame). Streams the video (one frame and the first frame's strips in
/// memory).
std::vector<BoardLineSample> TrackBoardLine(const std::filesystem::path& video,
                                            const VideoOptions& video_options,
                                            const CalibrationResult& calibration,
                                            const BoardLineOptions& options);

}  // namespace divelab::capture
