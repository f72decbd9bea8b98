#include "synth/camera.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/numeric.h"

namespace divelab::synth {

namespace {

cv::Matx33d RotX(double a) {
  return {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)};
}
cv::Matx33d RotY(double a) {
  return {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)};
}
cv::Matx33d RotZ(double a) {
  return {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1};
}
}  // namespace

void CameraOptions::Check() const {
  if (width < 64 || height < 64 || width > 7680 || height > 4320) {
    throw Error(fmt::format("image size {}x{} outside 64x64 .. 7680x4320", width, height),
                {.key = "scene.width"});
  }
  if (!(focal_px > 0)) throw Error("must be > 0", {.key = "scene.focal_px"});
  if (!(distance_m > 0)) throw Error("must be > 0", {.key = "scene.distance_m"});
  for (double a : {tilt_deg, pan_deg, roll_deg}) {
    if (std::abs(a) > 30)
      throw Error("camera rotations must be within 30 degrees", {.key = "scene.tilt_deg"});
  }
  if (!distortion.empty() && distortion.size() != 4 && distortion.size() != 5) {
    throw Error("needs 4 or 5 values: k1, k2, p1, p2[, k3]", {.key = "scene.distortion"});
  }
}

CameraModel::CameraModel(const CameraOptions& options) : o_(options) {
  o_.Check();
  // Camera axes: x right, y down, z forward. Seen with the water to the
  // right, the camera stands on the +z side of the plane looking toward -z.
  const double sx = o_.water_right ? 1.0 : -1.0;
  const cv::Matx33d base(sx, 0, 0, 0, -1, 0, 0, 0, -sx);
  const cv::Matx33d r = RotZ(o_.roll_deg * kRadiansPerDegree) *
                        RotX(o_.tilt_deg * kRadiansPerDegree) *
                        RotY(o_.pan_deg * kRadiansPerDegree) * base;
  const cv::Vec3d centre(o_.aim_x_m, o_.aim_y_m, sx * o_.distance_m);
  const cv::Vec3d t = -(r * centre);
  const cv::Matx33d rt(r(0, 0), r(0, 1), t[0], r(1, 0), r(1, 1), t[1], r(2, 0), r(2, 1), t[2]);
  h_ = CameraMatrix() * rt;
  h_ = h_ * (1.0 / h_(2, 2));
  h_inv_ = h_.inv();
}

cv::Matx33d CameraModel::CameraMatrix() const {
  return {o_.focal_px, 0, (o_.width - 1) / 2.0, 0, o_.focal_px, (o_.height - 1) / 2.0, 0, 0, 1};
}

cv::Point2d CameraModel::ProjectUndistorted(const cv::Point2d& m) const {
  const cv::Vec3d v = h_ * cv::Vec3d(m.x, m.y, 1.0);
  return {v[0] / v[2], v[1] / v[2]};
}

capture::Intrinsics CameraModel::Lens() const {
  if (o_.distortion.empty()) return {};
  return {o_.focal_px, o_.focal_px, (o_.width - 1) / 2.0, (o_.height - 1) / 2.0, o_.distortion};
}

cv::Point2d CameraModel::Project(const cv::Point2d& m) const {
  return capture::DistortPoint(Lens(), ProjectUndistorted(m));
}

std::vector<cv::Point2d> CameraModel::Unproject(const std::vector<cv::Point2d>& pixels) const {
  const std::vector<cv::Point2d> undistorted = capture::UndistortPoints(Lens(), pixels);
  std::vector<cv::Point2d> out;
  out.reserve(undistorted.size());
  for (const auto& p : undistorted) {
    const cv::Vec3d v = h_inv_ * cv::Vec3d(p.x, p.y, 1.0);
    out.emplace_back(v[0] / v[2], v[1] / v[2]);
  }
  return out;
}

double CameraModel::ScaleAtCentre() const {
  const cv::Point2d c((o_.width - 1) / 2.0, (o_.height - 1) / 2.0);
  auto plane = [&](cv::Point2d p) {
    const cv::Vec3d v = h_inv_ * cv::Vec3d(p.x, p.y, 1.0);
    return cv::Point2d(v[0] / v[2], v[1] / v[2]);
  };
  const cv::Point2d a = plane(c);
  return 0.5 *
         (cv::norm(plane(c + cv::Point2d(1, 0)) - a) + cv::norm(plane(c + cv::Point2d(0, 1)) - a));
}

}  // namespace divelab::synth
