// Pixel -> metre calibration from AprilTag targets in the plane of the dive.
//
// The config gives each target's id, edge size and position in the plane
// (x toward the water, y up, origin at the board tip at rest). Every visible
// tag corner is a point correspondence; a plane homography is fitted with
// RANSAC (point outliers) and then by least squares over the inlier tags. A
// static camera gets one homography from all frames, a moving camera one per
// frame. With lens intrinsics configured, corner points are undistorted first
// (points, not whole frames).
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "capture/apriltag.h"
#include "capture/board_tag_follower.h"
#include "capture/video_source.h"
#include "core/config.h"

namespace divelab::capture {

/// A fixed target: a tag in the plane of the dive.
struct TagTarget {
  int id = -1;
  double size_m = 0;  // edge of the black square
  cv::Point2d centre_m;
  double rotation_deg = 0;  // in-plane rotation, counter-clockwise
};

/// A tag on the board's side: it moves with the board, and the tip is at a
/// known offset from its centre.
struct BoardTag {
  int id = -1;
  double size_m = 0;
  cv::Point2d tip_offset_m;  // tip minus tag centre, in the plane
};

/// Lens model (OpenCV's pinhole with k1, k2, p1, p2, k3). fx == 0: none.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;  // k1, k2, p1, p2[, k3]
  bool valid() const { return fx > 0; }
};

/// A homography applied to a point (divided through by its third coordinate).
cv::Point2d Apply(const cv::Matx33d& h, const cv::Point2d& p);
/// Applies the lens model to an ideal (undistorted) pixel; identity without one.
cv::Point2d DistortPoint(const Intrinsics& lens, const cv::Point2d& undistorted_px);
/// Removes the lens model from recorded pixels; identity without one.
std::vector<cv::Point2d> UndistortPoints(const Intrinsics& lens,
                                         const std::vector<cv::Point2d>& px);

/// Where metres come from (config key calibration.scale).
enum class ScaleSource {
  kAuto,     // the tags when configured, else the flight's fall
  kTags,     // the AprilTags of calibration.tags (an error without them)
  kGravity,  // the flight's fall at g, after the landmarks (tags ignored)
  kStature,  // athlete.height_m and the body's proportions, after the landmarks
  kLength,   // calibration.length: two points in the picture and the metres between them
};

/// A known length in the plane of the dive (config calibration.length), as a
/// line calibration: its two ends in the picture and the metres between them
/// (the board from tip to fulcrum, a lane rope's float spacing). `metres` 0: none.
struct KnownLength {
  cv::Point2d from_px, to_px;
  double metres = 0;
  double sd_m = 0.005;       // the length's own uncertainty (a tape's reading)
  double point_sd_px = 1.0;  // each end's, as picked in the picture
  bool given() const { return metres > 0; }
};

/// Options of the registration (config section calibration.registration).
struct RegistrationOptions {
  int features = 3000;               // ORB features looked for in each frame
  double ransac_threshold_px = 1.5;  // a match farther off the homography is an outlier
  int min_inliers = 40;              // fewer: the frame is not registered
  void Check() const;                // keys: calibration.registration.*
};

/// Reads section calibration.registration.
RegistrationOptions ReadRegistrationOptions(const ConfigSection& root);

/// calibration.board_line: the board's end followed in the picture where no
/// board tag is (capture/board_line.h).
struct BoardLineOptions {
  bool enabled = true;
  double near_m = 0.30, far_m = 0.90;  // the columns, behind the tip at rest
  int columns = 7;
  double search_down_m = 0.85, search_up_m = 0.35;  // from the board at rest
  double strip_half_height_m = 0.15;                // the matched strip: board and around it
  double min_score = 0.75;  // a column matched worse (a body in front) is left out
  int min_columns = 3;      // fewer: the frame has no tip
  /// The board's free end to its fulcrum (m), from the board model; 0:
  /// unknown, the end taken as straight over the columns.
  double free_length_m = 0;
  void Check() const;  // keys: calibration.board_line.*
};

/// Reads section calibration.board_line.
BoardLineOptions ReadBoardLineOptions(const ConfigSection& root);

/// Options of the calibration (config section `calibration`).
struct CalibrationOptions {
  ScaleSource scale = ScaleSource::kAuto;
  std::string family = "tag36h11";
  bool water_right = true;  // the plane's +x points to the image's right
  bool moving_camera = false;
  /// calibration.camera: registered: a camera that pans, tilts or zooms,
  /// its frames registered to the first (capture/camera_registration.h); the
  /// tags calibrate the first frame's pixels.
  bool registered_camera = false;
  RegistrationOptions registration;
  BoardLineOptions board_line;
  // A static camera looks for its fixed tags in every n-th frame; board tags
  // are followed in every frame (in a window around their last position).
  int frame_step = 5;
  double ransac_threshold_px = 2.0;
  double max_tag_error_px = 1.0;  // a tag reprojecting worse is inconsistent
  double size_tolerance = 0.02;   // relative: measured vs configured size
  std::vector<TagTarget> tags;
  std::vector<BoardTag> board_tags;
  // The board tip at rest when no board tag is used: in metres (in the tags'
  // frame) or in pixels. The output frame puts the tip at the origin.
  std::optional<cv::Point2d> board_tip_m;
  std::optional<cv::Point2d> board_tip_px;
  KnownLength length;
  Intrinsics intrinsics;
  DetectorOptions detector;
  BoardTagFollowOptions board_follow;
  void Check() const;
};

/// Reads section `calibration` (and validates it; errors name the key).
CalibrationOptions ReadCalibrationOptions(const ConfigSection& root);

/// The tags found in one frame.
struct FrameTags {
  long frame = 0;
  double time_s = 0;
  std::vector<TagDetection> tags;
};

/// The plane corners of a tag (in libapriltag's corner order).
std::array<cv::Point2d, 4> TargetCorners(const cv::Point2d& centre_m, double size_m,
                                         double rotation_deg, bool water_right);

/// What was found about one configured tag.
struct TagReport {
  int id = -1;
  long frames_seen = 0;
  double rms_error_px = 0, max_error_px = 0;
  double measured_size_m = 0;   // from the other tags' homography (0: not measurable)
  double position_error_m = 0;  // measured minus configured centre, length
  bool used = false;            // in the final fit
  bool consistent = true;
  std::string warning;
};

/// The calibration: a homography (per frame for a moving camera).
struct CalibrationResult {
  bool moving_camera = false;  // a homography per frame (from tags or registered)
  bool registered_camera = false;
  double registration_rms_px = 0;    // the registration's inliers, largest frame's
  double registration_focal_px = 0;  // the turn model's focal length (0: none fitted)
  cv::Size image_size;
  Intrinsics intrinsics;
  cv::Matx33d plane_to_pixel = cv::Matx33d::eye();  // metres -> undistorted pixels
  cv::Matx33d pixel_to_plane = cv::Matx33d::eye();
  struct PerFrame {
    long frame;
    double time_s;
    int tags;
    bool calibrated;
    cv::Matx33d pixel_to_plane;
  };
  std::vector<PerFrame> frames;  // every frame looked at
  std::vector<TagReport> tag_reports;
  std::vector<int> unexpected_ids;  // seen but not configured
  std::vector<int> never_seen;      // configured but never seen
  double rms_error_px = 0, max_error_px = 0;
  long points_used = 0;
  double scale_m_per_px = 0;  // at the image centre
  /// "tags", or "gravity" (the flight's fall; then its sd, m/px).
  std::string scale_source = "tags";
  double scale_sd_m_per_px = 0;
  cv::Point2d board_tip_m{0, 0};
  cv::Point2d board_tip_px;
  std::string board_tip_source;
  cv::Point2d origin_shift_m{0, 0};  // subtracted from the tags' frame to put the tip at 0
  struct TipSample {
    long frame;
    double time_s;
    cv::Point2d tip_m;
  };
  std::vector<TipSample> board_tip_track;  // from a board tag
  /// Of those, the frames where the tag was partly hidden and followed by
  /// its appearance (calibration.board_follow).
  std::vector<long> board_tip_followed_frames;
  std::vector<std::string> warnings;

  /// Pixel (as recorded, distorted) -> plane metres, for `frame` (a static
  /// camera ignores it). Throws for a frame a moving camera could not calibrate.
  cv::Point2d PixelToPlane(const cv::Point2d& px, long frame = -1) const;
  /// Plane metres -> recorded pixel (distortion applied), static camera.
  cv::Point2d PlaneToPixel(const cv::Point2d& m) const;
  /// The same in `frame`'s picture (a moving or registered camera; the
  /// first frame's, or a static camera's, for frame < 0); none for a frame
  /// the calibration does not map.
  std::optional<cv::Point2d> PlaneToPixel(const cv::Point2d& m, long frame) const;
  /// `frame`'s entry in `frames`, or none.
  const PerFrame* FrameAt(long frame) const;
};

/// Calibrates from tag detections (all frames looked at, in order).
CalibrationResult Calibrate(const CalibrationOptions& options, const std::vector<FrameTags>& frames,
                            cv::Size image_size);

/// Streams a video, detects tags and calibrates. Memory holds detections only.
CalibrationResult CalibrateVideo(const std::filesystem::path& video,
                                 const VideoOptions& video_options,
                                 const CalibrationOptions& options);

/// calibration.json.
nlohmann::json CalibrationJson(const CalibrationResult& result);

/// Reads a calibration.json written by `divelab calibrate` (the homographies,
/// the lens model and the frames); errors name the file and the field.
CalibrationResult LoadCalibrationJson(const std::filesystem::path& path);

}  // namespace divelab::capture
