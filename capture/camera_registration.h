// A camera that pans, tilts or zooms while it films (calibration.camera:
// registered): every frame registered to the first.
//
// A camera turning about its centre moves the whole picture by one
// homography per frame (a camera that also moves sideways sees the stands
// shift against the pool: parallax, which no homography holds). ORB features
// of each frame are matched to the first frame's, and where the view has
// moved too far from it to the previous frame's, chained; a RANSAC fit keeps
// the pool, the board, the walls and the tags and leaves out what moves on
// its own (the diver, the splash, people walking), which are few of the
// features and disagree with the picture's motion.
#pragma once

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "capture/calibration.h"
#include "capture/video_source.h"

namespace divelab::capture {

/// One frame's registration: its (undistorted) pixels -> the first frame's.
struct FrameRegistration {
  long frame = 0;
  double time_s = 0;
  cv::Matx33d to_first = cv::Matx33d::eye();
  int inliers = 0;
  double rms_px = 0;     // the inliers' residual
  bool chained = false;  // through the previous frame (the first frame's view left behind)
};

/// Every frame of the video registered to the first.
struct CameraRegistration {
  std::vector<FrameRegistration> frames;
  double focal_px = 0;           // the turn model's focal length (0: not fitted)
  double largest_motion_px = 0;  // how far the image centre moved, at most
  /// Frames whose picture moves two ways, parting further frame by frame
  /// (parallax: the camera moved sideways); set, with a warning, when many.
  std::vector<long> parallax_frames;
  std::vector<std::string> warnings;
};

/// Registers each frame of `video` to its first, streaming (two frames'
/// features in memory). `lens` undistorts the features (none: an ideal
/// lens). Throws divelab::Error naming the frame where a frame cannot be
/// registered (the camera moved too fast, or the picture has too little
/// that stands still).
CameraRegistration RegisterCamera(const std::filesystem::path& video,
                                  const VideoOptions& video_options,
                                  const RegistrationOptions& options, const Intrinsics& lens);

/// A calibration of the first frame's pixels made one of every frame's:
/// each frame's pixels reach the first's through its registration. Adds
/// the registration's warnings, and one for frames registered only through
/// the frames before them (their error adds up).
void ExtendToEveryFrame(const CameraRegistration& registration, CalibrationResult& calibration);

}  // namespace divelab::capture
