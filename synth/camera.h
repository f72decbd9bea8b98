// A pinhole camera looking at the plane of the dive, with lens distortion.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "capture/calibration.h"

namespace divelab::synth {

/// Camera settings (config section `scene` of a scene).
struct CameraOptions {
  int width = 1280, height = 720;
  double focal_px = 1100;   // fx = fy
  double distance_m = 9.0;  // from the plane of the dive, along the optical axis untilted
  double aim_x_m = 0.3;     // where the untilted optical axis meets the plane
  double aim_y_m = 0.9;
  double tilt_deg = 0, pan_deg = 0, roll_deg = 0;  // small rotations of the camera
  std::vector<double> distortion;                  // OpenCV k1, k2, p1, p2[, k3]
  bool water_right = true;                         // the plane's +x points to the image's right
  void Check() const;                              // error keys: scene.*
};

/// Projection of plane points (x toward the water, y up, metres) to pixels.
class CameraModel {
 public:
  explicit CameraModel(const CameraOptions& options);
  /// Recorded pixel (distortion applied), OpenCV convention (pixel centres at integers).
  cv::Point2d Project(const cv::Point2d& plane_m) const;
  /// Pixel the ideal (undistorted) lens would give.
  cv::Point2d ProjectUndistorted(const cv::Point2d& plane_m) const;
  /// The true homography plane metres -> undistorted pixels.
  const cv::Matx33d& plane_to_pixel() const { return h_; }
  /// Recorded pixels -> plane metres (undistorts, then the inverse homography).
  std::vector<cv::Point2d> Unproject(const std::vector<cv::Point2d>& pixels) const;
  cv::Matx33d CameraMatrix() const;
  /// The lens as the calibration describes it (fx 0 when undistorted).
  capture::Intrinsics Lens() const;
  const CameraOptions& options() const { return o_; }
  /// Metres per pixel at the image centre (undistorted).
  double ScaleAtCentre() const;

 private:
  CameraOptions o_;
  cv::Matx33d h_;
  cv::Matx33d h_inv_;
};

}  // namespace divelab::synth
