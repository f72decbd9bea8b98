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
#include <memory>
#include <string>
#include <string_view>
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

/// Whether a camera taken as still (calibration.camera: static) moved: a
/// frame every `every_s` seconds is registered to the first with the same
/// features and matching as RegisterCamera, and the measure is how far the
/// picture's corners moved. A few milliseconds a look; fed the frames of a
/// pass that decodes them anyway.
class CameraMotionCheck {
 public:
  explicit CameraMotionCheck(const RegistrationOptions& options = {}, const Intrinsics& lens = {},
                             double every_s = 0.5);
  ~CameraMotionCheck();
  CameraMotionCheck(const CameraMotionCheck&) = delete;
  CameraMotionCheck& operator=(const CameraMotionCheck&) = delete;

  /// Registers `image` to the first frame looked at, when one is due.
  void Look(const cv::Mat& image, long frame, double time_s);
  /// The picture's corners' largest shift against the first frame (px), and
  /// in which frame.
  double moved_px() const;
  long moved_at_frame() const;
  /// A warning saying what to set when the picture moved more than
  /// `limit_px`; empty otherwise.
  std::string Warning(double limit_px = kCameraMovedPx) const;

  /// A still camera's picture moves less (a rendered still clip: its
  /// features' noise, 0.2 px; a phone on a tripod in the wind, a pixel or
  /// two); 5 px is 3.5 cm in the plane of a dive filmed at 0.007 m/px.
  static constexpr double kCameraMovedPx = 5.0;
  /// How Warning() begins (a calibration that already says it, the
  /// landmarks need not say it again).
  static constexpr std::string_view kWarningStart = "the picture moved by up to";

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// A calibration of the first frame's pixels made one of every frame's:
/// each frame's pixels reach the first's through its registration. Adds
/// the registration's warnings, and one for frames registered only through
/// the frames before them (their error adds up).
void ExtendToEveryFrame(const CameraRegistration& registration, CalibrationResult& calibration);

}  // namespace divelab::capture
