#include "capture/calibration.h"

#include "capture/camera_registration.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <future>
#include <map>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <set>

#include "core/error.h"
#include "core/input_file.h"
#include "core/landmark_track.h"
#include "core/numeric.h"

namespace divelab::capture {

cv::Point2d Apply(const cv::Matx33d& h, const cv::Point2d& p) {
  const cv::Vec3d v = h * cv::Vec3d(p.x, p.y, 1.0);
  return {v[0] / v[2], v[1] / v[2]};
}

namespace {

cv::Matx33d Translation(double dx, double dy) { return {1, 0, dx, 0, 1, dy, 0, 0, 1}; }

cv::Mat CameraMatrix(const Intrinsics& k) {
  return (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
}

// A least-squares homography plane -> pixel; nullopt when degenerate.
std::optional<cv::Matx33d> FitHomography(const std::vector<cv::Point2d>& plane,
                                         const std::vector<cv::Point2d>& image, int method,
                                         double threshold, std::vector<uchar>* mask) {
  if (plane.size() < 4) return std::nullopt;
  cv::Mat m = mask != nullptr
                  ? cv::findHomography(plane, image, method, threshold, *mask, 5000, 0.999)
                  : cv::findHomography(plane, image, method, threshold);
  if (m.empty()) return std::nullopt;
  cv::Mat d;
  m.convertTo(d, CV_64F);
  const cv::Matx33d h(d.ptr<double>());
  return h * (1.0 / h(2, 2));
}

struct Correspondence {
  int id;
  long frame;
  int corner;
  cv::Point2d plane;
  cv::Point2d pixel;  // undistorted
};

std::string IdList(const std::set<int>& ids) {
  return ids.empty() ? "none" : fmt::format("{}", fmt::join(ids, ", "));
}

}  // namespace

std::vector<cv::Point2d> UndistortPoints(const Intrinsics& k, const std::vector<cv::Point2d>& px) {
  if (!k.valid() || k.distortion.empty() || px.empty()) return px;
  std::vector<cv::Point2d> out;
  const cv::Mat K = CameraMatrix(k);
  // OpenCV's default of 5 iterations leaves ~0.1 px at the edges of a
  // strongly distorting lens; iterate to convergence.
  cv::undistortPoints(
      px, out, K, k.distortion, cv::noArray(), K,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  return out;
}

cv::Point2d DistortPoint(const Intrinsics& k, const cv::Point2d& p) {
  if (!k.valid() || k.distortion.empty()) return p;
  auto d = [&](std::size_t i) { return i < k.distortion.size() ? k.distortion[i] : 0.0; };
  const double x = (p.x - k.cx) / k.fx, y = (p.y - k.cy) / k.fy;
  const double r2 = x * x + y * y;
  const double radial = 1 + d(0) * r2 + d(1) * r2 * r2 + d(4) * r2 * r2 * r2;
  const double xd = x * radial + 2 * d(2) * x * y + d(3) * (r2 + 2 * x * x);
  const double yd = y * radial + d(2) * (r2 + 2 * y * y) + 2 * d(3) * x * y;
  return {xd * k.fx + k.cx, yd * k.fy + k.cy};
}

std::array<cv::Point2d, 4> TargetCorners(const cv::Point2d& centre_m, double size_m,
                                         double rotation_deg, bool water_right) {
  // libapriltag orders corners bottom-left, bottom-right, top-right, top-left
  // in the tag's upright frame; with the plane's +x to the image's left the
  // tag's "right" is the plane's -x.
  const double h = size_m / 2, sx = water_right ? 1.0 : -1.0;
  const std::array<cv::Point2d, 4> local = {cv::Point2d{-h, -h}, cv::Point2d{h, -h},
                                            cv::Point2d{h, h}, cv::Point2d{-h, h}};
  const double c = std::cos(rotation_deg * kRadiansPerDegree),
               s = std::sin(rotation_deg * kRadiansPerDegree);
  std::array<cv::Point2d, 4> out;
  for (std::size_t i = 0; i < 4; ++i) {
    const double x = sx * local[i].x, y = local[i].y;
    out[i] = {centre_m.x + c * x - s * y, centre_m.y + s * x + c * y};
  }
  return out;
}

void CalibrationOptions::Check() const {
  const auto families = KnownTagFamilies();
  if (std::find(families.begin(), families.end(), family) == families.end()) {
    throw Error(fmt::format("unknown AprilTag family `{}`", family), {.key = "calibration.family"},
                fmt::format("use one of: {}", fmt::join(families, ", ")));
  }
  RequireRange(frame_step, 1, 10000, "calibration.frame_step", "frames");
  RequireRange(ransac_threshold_px, 0.01, 100, "calibration.ransac_threshold_px", "px");
  RequireRange(max_tag_error_px, 0.01, 100, "calibration.max_tag_error_px", "px");
  if (!(size_tolerance > 0 && size_tolerance < 0.5)) {
    throw Error("must be in (0, 0.5)", {.key = "calibration.size_tolerance"});
  }
  std::set<int> ids;
  for (std::size_t i = 0; i < tags.size(); ++i) {
    const auto key = fmt::format("calibration.tags.{}", i);
    if (tags[i].id < 0) throw Error("id must be >= 0", {.key = key + ".id"});
    RequireRange(tags[i].size_m, 0.005, 5, key + ".size_m", "m");
    RequireRange(tags[i].centre_m.x, -100, 100, key + ".x_m", "m");
    RequireRange(tags[i].centre_m.y, -100, 100, key + ".y_m", "m");
    if (!ids.insert(tags[i].id).second) {
      throw Error(fmt::format("tag id {} is listed twice", tags[i].id), {.key = key + ".id"});
    }
  }
  for (std::size_t i = 0; i < board_tags.size(); ++i) {
    const auto key = fmt::format("calibration.board_tags.{}", i);
    RequireRange(board_tags[i].size_m, 0.005, 5, key + ".size_m", "m");
    if (!ids.insert(board_tags[i].id).second) {
      throw Error(fmt::format("tag id {} is listed twice", board_tags[i].id), {.key = key + ".id"});
    }
  }
  if (board_tip_m && board_tip_px) {
    throw Error("give the board tip in metres or in pixels, not both",
                {.key = "calibration.board_tip"});
  }
  if (length.given() || scale == ScaleSource::kLength) {
    RequireRange(length.metres, 0.1, 100, "calibration.length.metres", "m");
    RequireRange(length.sd_m, 0, 0.5 * length.metres, "calibration.length.sd_m", "m");
    RequireRange(length.point_sd_px, 0, 50, "calibration.length.point_sd_px", "px");
    const double px = cv::norm(length.to_px - length.from_px);
    if (!(px >= 20)) {
      throw Error(fmt::format("the length's two ends are {:.1f} px apart: a known length must "
                              "span at least 20 px to give a scale",
                              px),
                  {.key = "calibration.length.to_px"},
                  "give its two ends' pixels (from_px, to_px) as a player's or image viewer's "
                  "cursor shows them, on a frame of the video");
    }
  }
  registration.Check();
  if (registered_camera && intrinsics.valid() &&
      std::any_of(intrinsics.distortion.begin(), intrinsics.distortion.end(),
                  [](double k) { return k != 0; })) {
    throw Error(
        "a registered camera is registered in the recorded pixels: its lens must be "
        "free of distortion",
        {.key = "calibration.intrinsics.distortion"},
        "undistort the video first (ffmpeg's lenscorrection) or use calibration.camera: "
        "moving with tags in every frame");
  }
  if (intrinsics.valid() && !(intrinsics.fy > 0)) {
    throw Error("must be > 0", {.key = "calibration.intrinsics.fy"});
  }
  const auto n = intrinsics.distortion.size();
  if (n != 0 && n != 4 && n != 5) {
    throw Error("needs 4 or 5 values: k1, k2, p1, p2[, k3]",
                {.key = "calibration.intrinsics.distortion"});
  }
  detector.Check();
  board_follow.Check();
}

CalibrationOptions ReadCalibrationOptions(const ConfigSection& root) {
  const ConfigSection s = root.Section("calibration");
  CalibrationOptions o;
  o.family = s.GetString("family", o.family);
  o.water_right = s.GetEnum("water_side", o.water_right, {{true, "right"}, {false, "left"}});
  const int camera = s.GetEnum("camera", 0, {{0, "static"}, {1, "moving"}, {2, "registered"}});
  o.moving_camera = camera == 1;
  o.registered_camera = camera == 2;
  o.registration = ReadRegistrationOptions(root);
  o.board_line = ReadBoardLineOptions(root);
  o.scale = s.GetEnum("scale", o.scale,
                      {{ScaleSource::kAuto, "auto"},
                       {ScaleSource::kTags, "tags"},
                       {ScaleSource::kGravity, "gravity"},
                       {ScaleSource::kStature, "stature"},
                       {ScaleSource::kLength, "length"}});
  o.frame_step = s.GetInt("frame_step", o.frame_step);
  o.ransac_threshold_px = s.GetDouble("ransac_threshold_px", o.ransac_threshold_px);
  o.max_tag_error_px = s.GetDouble("max_tag_error_px", o.max_tag_error_px);
  o.size_tolerance = s.GetDouble("size_tolerance", o.size_tolerance);
  for (const auto& t : s.GetMaps("tags")) {
    TagTarget target;
    target.id = t.GetInt("id", -1);
    target.size_m = t.GetDouble("size_m", 0.0);
    target.centre_m = {t.GetDouble("x_m", 0.0), t.GetDouble("y_m", 0.0)};
    target.rotation_deg = t.GetDouble("rotation_deg", 0.0);
    o.tags.push_back(target);
  }
  for (const auto& t : s.GetMaps("board_tags")) {
    BoardTag tag;
    tag.id = t.GetInt("id", -1);
    tag.size_m = t.GetDouble("size_m", 0.0);
    const auto off = t.GetDoubleList("tip_offset_m", {0.0, 0.0});
    if (off.size() != 2) throw Error("needs [dx, dy]", {.key = t.Path("tip_offset_m")});
    tag.tip_offset_m = {off[0], off[1]};
    o.board_tags.push_back(tag);
  }
  const ConfigSection tip = s.Section("board_tip");
  if (tip.Has("x_m") || tip.Has("y_m")) {
    o.board_tip_m = cv::Point2d{tip.GetDouble("x_m", 0.0), tip.GetDouble("y_m", 0.0)};
  }
  if (tip.Has("x_px") || tip.Has("y_px")) {
    o.board_tip_px = cv::Point2d{tip.GetDouble("x_px", 0.0), tip.GetDouble("y_px", 0.0)};
  }
  const ConfigSection len = s.Section("length");
  o.length.metres = len.GetDouble("metres", o.length.metres);
  o.length.sd_m = len.GetDouble("sd_m", o.length.sd_m);
  o.length.point_sd_px = len.GetDouble("point_sd_px", o.length.point_sd_px);
  for (auto [key, point] : {std::pair{"from_px", &o.length.from_px}, {"to_px", &o.length.to_px}}) {
    const auto p = len.GetDoubleList(key, {0.0, 0.0});
    if (p.size() != 2) throw Error("needs [x, y] (px)", {.key = len.Path(key)});
    *point = {p[0], p[1]};
  }
  const ConfigSection k = s.Section("intrinsics");
  o.intrinsics.fx = k.GetDouble("fx", 0.0);
  o.intrinsics.fy = k.GetDouble("fy", o.intrinsics.fx);
  o.intrinsics.cx = k.GetDouble("cx", 0.0);
  o.intrinsics.cy = k.GetDouble("cy", 0.0);
  o.intrinsics.distortion = k.GetDoubleList("distortion", {});
  const ConfigSection d = s.Section("detector");
  o.detector.quad_decimate = d.GetDouble("quad_decimate", o.detector.quad_decimate);
  o.detector.quad_sigma = d.GetDouble("quad_sigma", o.detector.quad_sigma);
  o.detector.threads = d.GetInt("threads", o.detector.threads);
  o.detector.refine_edges = d.GetBool("refine_edges", o.detector.refine_edges);
  o.detector.min_decision_margin =
      d.GetDouble("min_decision_margin", o.detector.min_decision_margin);
  o.detector.max_hamming = d.GetInt("max_hamming", o.detector.max_hamming);
  const ConfigSection f = s.Section("board_follow");
  o.board_follow.enabled = f.GetBool("enabled", o.board_follow.enabled);
  o.board_follow.min_correlation = f.GetDouble("min_correlation", o.board_follow.min_correlation);
  o.board_follow.max_frames = f.GetInt("max_frames", o.board_follow.max_frames);
  o.board_follow.max_turn_deg = f.GetDouble("max_turn_deg", o.board_follow.max_turn_deg);
  o.Check();
  return o;
}

cv::Point2d CalibrationResult::PixelToPlane(const cv::Point2d& px, long frame) const {
  const cv::Point2d u = UndistortPoints(intrinsics, {px}).front();
  // A registered camera's own pixel_to_plane is its first frame's: where no
  // frame is named (a scale at the picture's centre), that one.
  if (!moving_camera || (registered_camera && frame < 0)) return Apply(pixel_to_plane, u);
  const PerFrame* f = FrameAt(frame);
  if (!f) throw Error("frame not in the calibration", {.frame = frame});
  if (!f->calibrated) {
    throw Error("this frame has too few calibration tags for a homography", {.frame = frame});
  }
  return Apply(f->pixel_to_plane, u);
}

const CalibrationResult::PerFrame* CalibrationResult::FrameAt(long frame) const {
  // In the order the video gave them.
  const auto it = std::lower_bound(frames.begin(), frames.end(), frame,
                                   [](const PerFrame& f, long k) { return f.frame < k; });
  return it == frames.end() || it->frame != frame ? nullptr : &*it;
}

cv::Point2d CalibrationResult::PlaneToPixel(const cv::Point2d& m) const {
  return DistortPoint(intrinsics, Apply(plane_to_pixel, m));
}

std::optional<cv::Point2d> CalibrationResult::PlaneToPixel(const cv::Point2d& m, long frame) const {
  if (!moving_camera || frame < 0) return PlaneToPixel(m);
  const PerFrame* f = FrameAt(frame);
  if (!f || !f->calibrated) return std::nullopt;
  return DistortPoint(intrinsics, Apply(f->pixel_to_plane.inv(), m));
}

namespace {

using TargetsById = std::map<int, const TagTarget*>;
using BoardTagsById = std::map<int, const BoardTag*>;

// The plane and pixel points of a set of correspondences.
std::pair<std::vector<cv::Point2d>, std::vector<cv::Point2d>> Split(
    const std::vector<Correspondence>& c) {
  std::pair<std::vector<cv::Point2d>, std::vector<cv::Point2d>> out;
  for (const auto& p : c) {
    out.first.push_back(p.plane);
    out.second.push_back(p.pixel);
  }
  return out;
}

// Fits a homography to `pts`: RANSAC on the points, then least squares over
// the tags most of whose corners were inliers. `used` gets the tags used.
std::optional<cv::Matx33d> RobustHomography(const CalibrationOptions& options,
                                            const std::vector<Correspondence>& pts,
                                            std::set<int>& used) {
  const auto [plane, pixel] = Split(pts);
  std::vector<uchar> mask;
  const auto h0 = FitHomography(plane, pixel, cv::RANSAC, options.ransac_threshold_px, &mask);
  if (!h0) return std::nullopt;
  std::map<int, std::pair<int, int>> inliers;  // id -> (inlier corners, corners)
  for (std::size_t i = 0; i < pts.size(); ++i) {
    auto& c = inliers[pts[i].id];
    c.first += mask[i] != 0;
    ++c.second;
  }
  used.clear();
  for (const auto& [id, c] : inliers) {
    if (c.first * 4 >= c.second * 3) used.insert(id);
  }
  std::vector<Correspondence> kept;
  for (const auto& p : pts) {
    if (used.count(p.id)) kept.push_back(p);
  }
  const auto [kp, kx] = Split(kept);
  return FitHomography(kp, kx, 0, 0, nullptr);
}

// The configured tags' corners as seen in every frame, plane to pixel; the
// tags seen but not configured and those never seen go into `r`.
std::vector<Correspondence> CollectCorrespondences(const CalibrationOptions& options,
                                                   const std::vector<FrameTags>& frames,
                                                   const TargetsById& targets,
                                                   const BoardTagsById& board_tags,
                                                   std::map<int, long>& frames_seen,
                                                   CalibrationResult& r) {
  std::vector<Correspondence> points;
  std::set<int> seen, unexpected;
  for (const auto& f : frames) {
    for (const auto& d : f.tags) {
      seen.insert(d.id);
      const auto it = targets.find(d.id);
      if (it == targets.end()) {
        if (board_tags.count(d.id) == 0) unexpected.insert(d.id);
        continue;
      }
      ++frames_seen[d.id];
      const auto plane = TargetCorners(it->second->centre_m, it->second->size_m,
                                       it->second->rotation_deg, options.water_right);
      const auto pixel = UndistortPoints(options.intrinsics, {d.corners.begin(), d.corners.end()});
      for (int c = 0; c < 4; ++c) {
        points.push_back({d.id, f.frame, c, plane[static_cast<std::size_t>(c)],
                          pixel[static_cast<std::size_t>(c)]});
      }
    }
  }
  r.unexpected_ids.assign(unexpected.begin(), unexpected.end());
  std::set<int> expected;
  for (const auto& t : options.tags) {
    expected.insert(t.id);
    if (seen.count(t.id) == 0) r.never_seen.push_back(t.id);
  }
  if (points.empty()) {
    throw Error(fmt::format("no calibration tag found in the {} frames looked at: expected ids {} "
                            "({}), seen ids {}",
                            frames.size(), IdList(expected), options.family, IdList(seen)),
                {.key = "calibration.tags"},
                "check the tag family and ids in the config, that the tags are in view and lit, "
                "and calibration.detector (quad_decimate 1 for small tags)");
  }
  for (int id : r.unexpected_ids) {
    r.warnings.push_back(
        fmt::format("tag {} is seen but not configured (a wrong id in "
                    "calibration.tags?)",
                    id));
  }
  for (int id : r.never_seen) {
    r.warnings.push_back(fmt::format("configured tag {} is never seen", id));
  }
  return points;
}

// The homography (one for a static camera, one per frame for a moving one),
// each corner's error through it (`errors`, by tag) and the tags used.
void FitHomographies(const CalibrationOptions& options, const std::vector<FrameTags>& frames,
                     const TargetsById& targets, const std::vector<Correspondence>& points,
                     std::map<int, std::vector<double>>& errors, std::set<int>& used_ids,
                     CalibrationResult& r) {
  if (!options.moving_camera) {
    if (points.size() < 4) {
      throw Error("too few tag corners for a homography", {.key = "calibration.tags"},
                  "at least one tag must be seen in full");
    }
    const auto h = RobustHomography(options, points, used_ids);
    if (!h) {
      throw Error("the tag corners do not determine a homography (all on one line?)",
                  {.key = "calibration.tags"}, "place targets off a single line, e.g. two columns");
    }
    r.plane_to_pixel = *h;
    for (const auto& p : points) errors[p.id].push_back(cv::norm(Apply(*h, p.plane) - p.pixel));
    for (const auto& f : frames) {
      int n = 0;
      for (const auto& d : f.tags) n += targets.count(d.id) != 0;
      r.frames.push_back({f.frame, f.time_s, n, n > 0, cv::Matx33d::eye()});
    }
  } else {
    std::map<long, std::vector<Correspondence>> by_frame;
    for (const auto& p : points) by_frame[p.frame].push_back(p);
    for (const auto& f : frames) {
      const auto& pts = by_frame[f.frame];
      std::set<int> ids;
      for (const auto& p : pts) ids.insert(p.id);
      CalibrationResult::PerFrame pf{f.frame, f.time_s, static_cast<int>(ids.size()), false,
                                     cv::Matx33d::eye()};
      std::set<int> used;
      if (ids.size() >= 2) {
        if (const auto h = RobustHomography(options, pts, used)) {
          pf.calibrated = true;
          pf.pixel_to_plane = h->inv();
          used_ids.insert(used.begin(), used.end());
          for (const auto& p : pts) {
            if (used.count(p.id)) errors[p.id].push_back(cv::norm(Apply(*h, p.plane) - p.pixel));
          }
          r.plane_to_pixel = *h;  // the last calibrated frame's, for PlaneToPixel
        }
      }
      r.frames.push_back(pf);
    }
    if (std::none_of(r.frames.begin(), r.frames.end(),
                     [](const auto& f) { return f.calibrated; })) {
      throw Error("too few tags per frame for a moving-camera calibration (2 needed in a frame)",
                  {.key = "calibration.camera"}, "add targets, or use camera: static");
    }
  }
  r.pixel_to_plane = r.plane_to_pixel.inv();
}

// Per-tag reports, with the size and position measured through the
// homography of the other tags (leave one out); the overall error.
void ReportTags(const CalibrationOptions& options, const std::vector<Correspondence>& points,
                const std::map<int, std::vector<double>>& errors, const std::set<int>& used_ids,
                std::map<int, long>& frames_seen, CalibrationResult& r) {
  double sum_sq = 0;
  for (const auto& t : options.tags) {
    TagReport rep;
    rep.id = t.id;
    rep.frames_seen = frames_seen[t.id];
    rep.used = used_ids.count(t.id) != 0;
    static const std::vector<double> kNone;
    const auto found = errors.find(t.id);
    const auto& e = found == errors.end() ? kNone : found->second;
    for (double v : e) {
      rep.rms_error_px += v * v;
      rep.max_error_px = std::max(rep.max_error_px, v);
    }
    if (!e.empty()) rep.rms_error_px = std::sqrt(rep.rms_error_px / static_cast<double>(e.size()));
    if (rep.used) {
      for (double v : e)
        sum_sq += v * v, ++r.points_used, r.max_error_px = std::max(r.max_error_px, v);
    }
    if (rep.frames_seen > 0 && !options.moving_camera) {
      std::vector<Correspondence> others;
      std::set<int> other_ids;
      for (const auto& p : points) {
        if (p.id != t.id && used_ids.count(p.id)) {
          others.push_back(p);
          other_ids.insert(p.id);
        }
      }
      if (other_ids.size() >= 2) {
        const auto [op, ox] = Split(others);
        if (const auto h = FitHomography(op, ox, 0, 0, nullptr)) {
          const cv::Matx33d inv = h->inv();
          std::array<cv::Point2d, 4> mean{};
          std::array<int, 4> count{};
          for (const auto& p : points) {
            if (p.id != t.id) continue;
            mean[static_cast<std::size_t>(p.corner)] += Apply(inv, p.pixel);
            ++count[static_cast<std::size_t>(p.corner)];
          }
          cv::Point2d centre{0, 0};
          double edges = 0;
          for (std::size_t c = 0; c < 4; ++c) mean[c] *= 1.0 / std::max(count[c], 1);
          for (std::size_t c = 0; c < 4; ++c) {
            edges += cv::norm(mean[(c + 1) % 4] - mean[c]);
            centre += mean[c] * 0.25;
          }
          rep.measured_size_m = edges / 4;
          rep.position_error_m = cv::norm(centre - t.centre_m);
        }
      }
    }
    if (rep.frames_seen > 0) {
      std::vector<std::string> why;
      if (!rep.used) why.push_back("its corners do not fit the other tags (excluded from the fit)");
      if (rep.rms_error_px > options.max_tag_error_px) {
        why.push_back(fmt::format("it reprojects with {:.2f} px RMS", rep.rms_error_px));
      }
      if (rep.measured_size_m > 0 &&
          std::abs(rep.measured_size_m / t.size_m - 1) > options.size_tolerance) {
        why.push_back(fmt::format("it measures {:.4f} m across but is configured as {:.4f} m",
                                  rep.measured_size_m, t.size_m));
      }
      if (rep.measured_size_m > 0 && rep.position_error_m > t.size_m * options.size_tolerance * 2) {
        why.push_back(fmt::format("its centre is {:.4f} m from the configured position",
                                  rep.position_error_m));
      }
      if (!why.empty()) {
        rep.consistent = false;
        rep.warning = fmt::format(
            "tag {} is inconsistent with the configured geometry: {}; check "
            "its id, size_m and position in calibration.tags",
            t.id, fmt::join(why, "; "));
        r.warnings.push_back(rep.warning);
      }
    }
    r.tag_reports.push_back(rep);
  }
  if (r.points_used > 0) r.rms_error_px = std::sqrt(sum_sq / static_cast<double>(r.points_used));
  if (used_ids.size() == 1) {
    r.warnings.push_back("only one tag is used: the calibration cannot be checked against another");
  }
}

// Moves the origin to the board tip (configured, or where the tags put it).
void MoveOriginToBoardTip(const CalibrationOptions& options, CalibrationResult& r) {
  cv::Point2d tip{0, 0};
  r.board_tip_source = "configured tag positions (tip at the origin)";
  if (options.board_tip_m) {
    tip = *options.board_tip_m;
    r.board_tip_source = "calibration.board_tip (m)";
  } else if (options.board_tip_px) {
    if (options.moving_camera) {
      throw Error("a board tip in pixels needs a static camera", {.key = "calibration.board_tip"});
    }
    tip = Apply(r.pixel_to_plane,
                UndistortPoints(options.intrinsics, {*options.board_tip_px}).front());
    r.board_tip_source = "calibration.board_tip (px)";
  }
  r.origin_shift_m = tip;
  const cv::Matx33d shift = Translation(-tip.x, -tip.y);
  r.pixel_to_plane = shift * r.pixel_to_plane;
  r.plane_to_pixel = r.pixel_to_plane.inv();
  for (auto& f : r.frames) {
    if (options.moving_camera && f.calibrated) f.pixel_to_plane = shift * f.pixel_to_plane;
  }
  r.board_tip_px = r.PlaneToPixel({0, 0});
}

// The board tags: the tip's track as the board bends.
void TrackBoardTip(const CalibrationOptions& options, const std::vector<FrameTags>& frames,
                   const BoardTagsById& board_tags, CalibrationResult& r) {
  for (const auto& f : frames) {
    for (const auto& d : f.tags) {
      const auto it = board_tags.find(d.id);
      if (it == board_tags.end()) continue;
      try {
        // The tag turns with the board: its bottom edge gives the angle by
        // which the tip offset (measured at rest) turns too.
        std::array<cv::Point2d, 4> m;
        cv::Point2d centre{0, 0};
        for (std::size_t k = 0; k < 4; ++k) {
          m[k] = r.PixelToPlane(d.corners[k], f.frame);
          centre += m[k] * 0.25;
        }
        const double sx = options.water_right ? 1.0 : -1.0;
        const cv::Point2d edge = (m[1] - m[0]) * sx;
        const double a = std::atan2(edge.y, edge.x);
        const cv::Point2d off = it->second->tip_offset_m;
        const cv::Point2d tip = centre + cv::Point2d(std::cos(a) * off.x - std::sin(a) * off.y,
                                                     std::sin(a) * off.x + std::cos(a) * off.y);
        r.board_tip_track.push_back({f.frame, f.time_s, tip});
        if (d.hamming < 0) r.board_tip_followed_frames.push_back(f.frame);
      } catch (const Error&) {
        // A frame a moving camera could not calibrate has no tip.
      }
    }
  }
  if (!r.board_tip_track.empty()) {
    r.board_tip_source += "; tip tracked by board tag";
    // Not a warning: the follower's corners are those of the tag it matched
    // at a correlation of 0.9 or more, a fraction of a pixel from decoded ones.
    if (!r.board_tip_followed_frames.empty()) {
      r.board_tip_source +=
          fmt::format(", followed by its appearance where partly hidden in {} frame(s) ({})",
                      r.board_tip_followed_frames.size(), FrameRanges(r.board_tip_followed_frames));
    }
    std::vector<double> xs, ys;
    for (const auto& s : r.board_tip_track) xs.push_back(s.tip_m.x), ys.push_back(s.tip_m.y);
    std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
    std::nth_element(ys.begin(), ys.begin() + ys.size() / 2, ys.end());
    const cv::Point2d median{xs[xs.size() / 2], ys[ys.size() / 2]};
    if (cv::norm(median) > 0.03) {
      r.warnings.push_back(fmt::format(
          "the board tag puts the tip at ({:.3f}, {:.3f}) m most of the time, not at the origin: "
          "check tip_offset_m in calibration.board_tags and the tags' positions",
          median.x, median.y));
    }
  }
}

}  // namespace

CalibrationResult Calibrate(const CalibrationOptions& options, const std::vector<FrameTags>& frames,
                            cv::Size image_size) {
  options.Check();
  if (options.tags.empty()) {
    throw Error("no calibration targets configured", {.key = "calibration.tags"},
                "list the tags in the plane of the dive: id, size_m, x_m, y_m");
  }
  CalibrationResult r;
  r.moving_camera = options.moving_camera;
  r.image_size = image_size;
  r.intrinsics = options.intrinsics;
  TargetsById targets;
  for (const auto& t : options.tags) targets[t.id] = &t;
  BoardTagsById board_tags;
  for (const auto& t : options.board_tags) board_tags[t.id] = &t;

  std::map<int, long> frames_seen;
  const std::vector<Correspondence> points =
      CollectCorrespondences(options, frames, targets, board_tags, frames_seen, r);
  std::map<int, std::vector<double>> errors;  // id -> corner errors, px
  std::set<int> used_ids;
  FitHomographies(options, frames, targets, points, errors, used_ids, r);
  ReportTags(options, points, errors, used_ids, frames_seen, r);
  MoveOriginToBoardTip(options, r);
  TrackBoardTip(options, frames, board_tags, r);
  // Scale at the image centre.
  const cv::Point2d centre(image_size.width / 2.0, image_size.height / 2.0);
  if (!r.moving_camera) {
    const cv::Point2d a = r.PixelToPlane(centre);
    const cv::Point2d bx = r.PixelToPlane(centre + cv::Point2d(1, 0));
    const cv::Point2d by = r.PixelToPlane(centre + cv::Point2d(0, 1));
    r.scale_m_per_px = 0.5 * (cv::norm(bx - a) + cv::norm(by - a));
  }
  return r;
}

CalibrationResult CalibrateVideo(const std::filesystem::path& video,
                                 const VideoOptions& video_options,
                                 const CalibrationOptions& options) {
  options.Check();
  // A registered camera: every frame's motion (a pass of its own over the
  // video, on a thread beside the tags' pass: the tag detector keeps one core
  // busy, the registration's features the other), then each frame's tags
  // carried into the first frame's pixels.
  std::future<CameraRegistration> registering;
  if (options.registered_camera) {
    registering = std::async(std::launch::async, [&] {
      return RegisterCamera(video, video_options, options.registration, options.intrinsics);
    });
  }
  VideoSource source(video, video_options);
  const TagFamily family(options.family);
  const TagDetector detector(family, options.detector);
  std::vector<FrameTags> frames;
  std::set<int> board_ids;
  for (const auto& b : options.board_tags) board_ids.insert(b.id);
  // Where the board tags were last seen: between the frames searched whole,
  // a board tag is looked for in a window around it only (the whole frame
  // costs ~20 ms at 720p, the window well under one).
  cv::Rect board_window;
  bool have_window = false;
  std::map<int, BoardTagFollower> followers;
  for (int id : board_ids) followers.emplace(id, BoardTagFollower(options.board_follow));
  // A camera taken as still that moved fails the calibration in ways that
  // do not say so (the tags' corners, seen in many places, "on one line"):
  // how far the picture moved, for the error's hint.
  std::optional<CameraMotionCheck> motion;
  if (!options.moving_camera && !options.registered_camera)
    motion.emplace(options.registration, options.intrinsics);
  long n = 0;
  while (auto frame = source.Next()) {
    if (motion) motion->Look(frame->image, frame->index, frame->time_s);
    const bool whole = options.moving_camera || (n++ % options.frame_step) == 0;
    std::vector<TagDetection> tags;
    if (whole || !have_window) {
      // Without a board tag to follow, only the frames searched whole count;
      // with one lost, the whole frame is searched until it is found again.
      if (!whole && board_ids.empty()) continue;
      tags = detector.Detect(frame->image);
    } else {
      const cv::Rect roi = board_window & cv::Rect(0, 0, frame->image.cols, frame->image.rows);
      for (TagDetection d : detector.Detect(frame->image(roi))) {
        if (board_ids.count(d.id) == 0) continue;
        for (auto& c : d.corners) c += cv::Point2d(roi.x, roi.y);
        d.centre += cv::Point2d(roi.x, roi.y);
        tags.push_back(d);
      }
      // Lost in its window (it moved fast, or was hidden): the whole frame.
      if (tags.empty()) tags = detector.Detect(frame->image);
    }
    // A board tag decoded is remembered; one not decoded (a heel over a
    // corner) is looked for by its last appearance.
    for (auto& [id, follower] : followers) {
      const auto it = std::find_if(tags.begin(), tags.end(),
                                   [id = id](const TagDetection& d) { return d.id == id; });
      if (it != tags.end()) {
        follower.Decoded(frame->image, frame->index, *it);
      } else if (auto found = follower.Find(frame->image, frame->index)) {
        tags.push_back(*found);
      }
    }
    have_window = false;
    for (const auto& d : tags) {
      // Only a decoded tag opens a window: while one is only followed, the
      // whole frame is searched as before it was (where it may be decoded
      // again, and the fixed tags with it).
      if (board_ids.count(d.id) == 0 || d.hamming < 0) continue;
      cv::Rect2d box(d.corners[0], d.corners[0]);
      for (const auto& c : d.corners) box |= cv::Rect2d(c, c);
      const double margin = 1.5 * std::max(box.width, box.height) + 40;
      have_window = true;
      board_window = cv::Rect(static_cast<int>(box.x - margin), static_cast<int>(box.y - margin),
                              static_cast<int>(box.width + 2 * margin),
                              static_cast<int>(box.height + 2 * margin));
    }
    frames.push_back({frame->index, frame->time_s, std::move(tags)});
  }
  std::optional<CameraRegistration> registration;
  if (registering.valid()) {
    registration = registering.get();
    std::size_t at = 0;
    const auto& turns = registration->frames;
    for (FrameTags& f : frames) {
      while (at + 1 < turns.size() && turns[at].frame < f.frame) ++at;
      const cv::Matx33d h = turns[at].frame == f.frame ? turns[at].to_first : cv::Matx33d::eye();
      for (auto& d : f.tags) {
        for (auto& c : d.corners) c = Apply(h, c);
        d.centre = Apply(h, d.centre);
      }
    }
  }
  if (frames.empty()) {
    throw Error(fmt::format("no frame of the file could be read inside the range video.start_s.."
                            "end_s, start_frame..end_frame ({} stream)",
                            source.info().codec),
                {.file = video.string()},
                "check that the file is the recorded video (ffprobe shows its streams) and the "
                "video section's trimming");
  }
  const std::string moved = motion ? motion->Warning() : "";
  CalibrationResult r = [&] {
    try {
      return Calibrate(options, frames, {source.info().width, source.info().height});
    } catch (Error& e) {
      if (!moved.empty()) e.WithHint(moved + (e.hint().empty() ? "" : "; else: " + e.hint()));
      throw;
    }
  }();
  if (!moved.empty()) r.warnings.push_back(moved);
  if (!source.warning().empty()) r.warnings.push_back(source.warning());
  // The tags calibrated the first frame's pixels; each frame reaches them
  // through its registration.
  if (registration) ExtendToEveryFrame(*registration, r);
  return r;
}

nlohmann::json CalibrationJson(const CalibrationResult& r) {
  auto matrix = [](const cv::Matx33d& m) {
    nlohmann::json rows = nlohmann::json::array();
    for (int i = 0; i < 3; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2)});
    return rows;
  };
  nlohmann::json tags = nlohmann::json::array();
  for (const auto& t : r.tag_reports) {
    tags.push_back({{"id", t.id},
                    {"frames_seen", t.frames_seen},
                    {"rms_error_px", t.rms_error_px},
                    {"max_error_px", t.max_error_px},
                    {"measured_size_m", t.measured_size_m},
                    {"position_error_m", t.position_error_m},
                    {"used", t.used},
                    {"consistent", t.consistent},
                    {"warning", t.warning}});
  }
  nlohmann::json frames = nlohmann::json::array();
  long with_tags = 0;
  for (const auto& f : r.frames) {
    with_tags += f.tags > 0;
    nlohmann::json item = {{"frame", f.frame}, {"time_s", f.time_s}, {"tags", f.tags}};
    if (r.moving_camera) {
      item["calibrated"] = f.calibrated;
      if (f.calibrated) item["pixel_to_plane"] = matrix(f.pixel_to_plane);
    }
    frames.push_back(item);
  }
  nlohmann::json track = nlohmann::json::array();
  for (const auto& s : r.board_tip_track) {
    nlohmann::json item = {
        {"frame", s.frame}, {"time_s", s.time_s}, {"x_m", s.tip_m.x}, {"y_m", s.tip_m.y}};
    if (std::binary_search(r.board_tip_followed_frames.begin(), r.board_tip_followed_frames.end(),
                           s.frame))
      item["followed"] = true;
    track.push_back(item);
  }
  nlohmann::json k = nullptr;
  if (r.intrinsics.valid()) {
    k = {{"fx", r.intrinsics.fx},
         {"fy", r.intrinsics.fy},
         {"cx", r.intrinsics.cx},
         {"cy", r.intrinsics.cy},
         {"distortion", r.intrinsics.distortion}};
  }
  return {{"camera", r.registered_camera ? "registered"
                     : r.moving_camera   ? "moving"
                                         : "static"},
          {"registration_rms_px", r.registration_rms_px},
          {"registration_focal_px", r.registration_focal_px},
          {"image_size", {r.image_size.width, r.image_size.height}},
          {"intrinsics", k},
          {"pixel_to_plane", matrix(r.pixel_to_plane)},
          {"plane_to_pixel", matrix(r.plane_to_pixel)},
          {"note",
           "homographies act on undistorted pixels; plane metres: x toward the water, y up, "
           "origin at the board tip at rest"},
          {"scale_m_per_px", r.scale_m_per_px},
          {"scale_source", r.scale_source},
          {"scale_sd_m_per_px", r.scale_sd_m_per_px},
          {"rms_reprojection_error_px", r.rms_error_px},
          {"max_reprojection_error_px", r.max_error_px},
          {"points_used", r.points_used},
          {"tags", tags},
          {"unexpected_ids", r.unexpected_ids},
          {"never_seen", r.never_seen},
          {"frames_looked_at", r.frames.size()},
          {"frames_with_tags", with_tags},
          {"frames", frames},
          {"board_tip",
           {{"x_px", r.board_tip_px.x},
            {"y_px", r.board_tip_px.y},
            {"source", r.board_tip_source},
            {"origin_shift_m", {r.origin_shift_m.x, r.origin_shift_m.y}},
            {"track", track}}},
          {"warnings", r.warnings}};
}

CalibrationResult LoadCalibrationJson(const std::filesystem::path& path) {
  const std::string file = path.string();
  const nlohmann::json j =
      LoadJson(path, "calibration file", "give the calibration.json of `divelab calibrate`");
  auto matrix = [&](const nlohmann::json& m, const char* what) {
    if (!m.is_array() || m.size() != 3)
      throw Error(fmt::format("`{}` must be a 3x3 matrix", what), {.file = file});
    cv::Matx33d h;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        h(r, c) = m.at(static_cast<std::size_t>(r)).at(static_cast<std::size_t>(c)).get<double>();
    }
    return h;
  };
  CalibrationResult r;
  try {
    r.registered_camera = j.at("camera").get<std::string>() == "registered";
    r.moving_camera = r.registered_camera || j.at("camera").get<std::string>() == "moving";
    r.registration_rms_px = j.value("registration_rms_px", 0.0);
    r.registration_focal_px = j.value("registration_focal_px", 0.0);
    r.image_size = {j.at("image_size").at(0).get<int>(), j.at("image_size").at(1).get<int>()};
    r.pixel_to_plane = matrix(j.at("pixel_to_plane"), "pixel_to_plane");
    r.plane_to_pixel = matrix(j.at("plane_to_pixel"), "plane_to_pixel");
    if (!j.at("intrinsics").is_null()) {
      const auto& k = j.at("intrinsics");
      r.intrinsics = {k.at("fx").get<double>(), k.at("fy").get<double>(), k.at("cx").get<double>(),
                      k.at("cy").get<double>(), k.at("distortion").get<std::vector<double>>()};
    }
    r.scale_m_per_px = j.value("scale_m_per_px", 0.0);
    r.scale_source = j.value("scale_source", std::string("tags"));
    r.scale_sd_m_per_px = j.value("scale_sd_m_per_px", 0.0);
    if (j.contains("board_tip") && j.at("board_tip").is_object()) {
      const auto& tip = j.at("board_tip");
      r.board_tip_px = {tip.value("x_px", 0.0), tip.value("y_px", 0.0)};
      r.board_tip_source = tip.value("source", std::string());
    }
    r.rms_error_px = j.value("rms_reprojection_error_px", 0.0);
    for (const auto& f : j.at("frames")) {
      CalibrationResult::PerFrame pf{f.at("frame").get<long>(), f.at("time_s").get<double>(),
                                     f.at("tags").get<int>(), true, r.pixel_to_plane};
      if (r.moving_camera) {
        pf.calibrated = f.value("calibrated", false);
        if (pf.calibrated)
          pf.pixel_to_plane = matrix(f.at("pixel_to_plane"), "frames[].pixel_to_plane");
      }
      r.frames.push_back(pf);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("malformed calibration.json: {}", e.what()), {.file = file},
                "use the file `divelab calibrate` wrote");
  }
  return r;
}

}  // namespace divelab::capture
