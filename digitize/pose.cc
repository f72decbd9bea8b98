#include "digitize/pose.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <memory>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/camera_registration.h"
#include "capture/frame_prefetcher.h"
#include "core/data_path.h"
#include "core/error.h"
#include "core/numeric.h"
#include "digitize/median_background.h"
#include "digitize/person_detector.h"

namespace divelab::digitize {
namespace {

// Output tensors of the BlazePose landmark models that the backend reads: 39
// landmarks x (x, y, z, visibility logit, presence logit) in crop pixels, the
// person score, and 64x64 heatmaps (one per landmark, logits).
constexpr const char* kLandmarksOutput = "Identity";
constexpr const char* kScoreOutput = "Identity_1";
constexpr const char* kHeatmapOutput = "Identity_3";
constexpr int kModelLandmarks = 39;
// The two extra points the model predicts for the next crop: the hip centre
// and a point whose distance from it gives the body's size and axis.
constexpr int kHipCentre = 33;
constexpr int kBodyAxisPoint = 34;
constexpr int kHeatmapRadius = 3;  // 7x7 window, as MediaPipe refines
constexpr double kRefineMinConfidence = 0.5;
// A track turning faster than this (8 degrees a frame: a somersault) has its
// crops turned by the person detector (see ProcessFrame).
constexpr double kFastTurnRadPerFrame = 8 * CV_PI / 180;

double Sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

TfliteModel LoadPoseModel(const PoseOptions& options) {
  options.Check();  // before the file: a bad model name is a config error, not a missing file
  const std::filesystem::path path = PoseModelPath(options);
  if (!std::filesystem::exists(path)) {
    throw ModelError(
        fmt::format("the BlazePose {} model is missing: {} does not exist", options.model,
                    path.string()),
        {.file = path.string(), .key = "digitize.pose.model"},
        "run scripts/setup, which fetches the npm package @mediapipe/pose into models/ and checks "
        "its SHA-256 (or set digitize.pose.model_dir)");
  }
  TfliteModel model = TfliteModel::Load(path, {kLandmarksOutput, kScoreOutput, kHeatmapOutput},
                                        options.pointwise_kernel);
  const auto& in = model.input().shape;
  if (in != std::vector<int>{1, 256, 256, 3} || model.outputs().size() != 3 ||
      model.outputs()[0].shape != std::vector<int>{1, kModelLandmarks * 5} ||
      model.outputs()[2].shape != std::vector<int>{1, 64, 64, kModelLandmarks})
    throw ModelError(fmt::format("{} is not a BlazePose landmark model (input [{}])", path.string(),
                                 fmt::format("{}", fmt::join(in, ","))),
                     {.file = path.string()},
                     "use pose_landmark_lite/full/heavy.tflite from @mediapipe/pose");
  return model;
}

// Moving regions against a median background of frames sampled over the
// whole video (a median ignores a diver who passes through).
class PersonFinder {
 public:
  PersonFinder(const std::filesystem::path& video, const capture::VideoOptions& video_options,
               const PoseOptions& options)
      : options_(options) {
    capture::VideoSource source(video, video_options);
    const long count = std::max<long>(source.info().container_frame_count, 1);
    const long step = std::max<long>(count / std::max(options.background_frames, 1), 1);
    std::vector<cv::Mat> samples;
    long i = 0;
    for (;;) {
      const bool wanted =
          i++ % step == 0 && static_cast<int>(samples.size()) < options.background_frames;
      auto frame = source.Next(wanted);
      if (!frame) break;
      if (wanted) samples.push_back(Small(frame->image));
    }
    if (samples.size() < 3) return;  // too few frames to tell motion from background
    background_ = PerPixelMedian(samples);
  }

  // Bounding boxes (full-resolution pixels) of moving regions, largest first.
  std::vector<cv::Rect2d> Candidates(const cv::Mat& bgr) const {
    std::vector<cv::Rect2d> boxes;
    if (background_.empty()) return boxes;
    const cv::Mat small = Small(bgr);
    cv::Mat mask = ColourDifference(small, background_);
    cv::threshold(mask, mask, options_.foreground_threshold, 255, cv::THRESH_BINARY);
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3});
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
    // Join the pieces of one body (limbs separated by thin gaps).
    cv::dilate(mask, mask, kernel, {-1, -1}, 3);
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8);
    const double min_area = options_.min_person_area * small.rows * small.cols;
    std::vector<std::pair<int, cv::Rect2d>> found;
    for (int k = 1; k < n; ++k) {
      const int area = stats.at<int>(k, cv::CC_STAT_AREA);
      if (area < min_area) continue;
      const double f = 1.0 / Scale(bgr);
      found.push_back({area, cv::Rect2d(stats.at<int>(k, cv::CC_STAT_LEFT) * f,
                                        stats.at<int>(k, cv::CC_STAT_TOP) * f,
                                        stats.at<int>(k, cv::CC_STAT_WIDTH) * f,
                                        stats.at<int>(k, cv::CC_STAT_HEIGHT) * f)});
    }
    std::sort(found.begin(), found.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& [area, box] : found) boxes.push_back(box);
    return boxes;
  }

 private:
  static double Scale(const cv::Mat& bgr) {
    return std::min(1.0, 320.0 / std::max(bgr.cols, bgr.rows));
  }
  static cv::Mat Small(const cv::Mat& bgr) {
    cv::Mat small;
    cv::resize(bgr, small, {}, Scale(bgr), Scale(bgr), cv::INTER_AREA);
    return small;
  }

  PoseOptions options_;
  cv::Mat background_;
};

bool Usable(const RegionOfInterest& roi) {
  return std::isfinite(roi.centre_px.x) && std::isfinite(roi.centre_px.y) &&
         std::isfinite(roi.rotation_rad) && roi.side_px >= 16;
}

}  // namespace

void PoseOptions::Check() const {
  if (model != "lite" && model != "full" && model != "heavy")
    throw Error(fmt::format("'{}' is not a model; use lite, full or heavy", model),
                {.key = "digitize.pose.model"});
  if (threads < 0) throw Error("must be >= 0 (0 = all cores)", {.key = "digitize.pose.threads"});
  if (!(min_presence > 0 && min_presence < 1))
    throw Error("must be in (0, 1)", {.key = "digitize.pose.min_presence"});
  if (!(min_detection_score >= min_presence && min_detection_score < 1))
    throw Error("must be in [min_presence, 1)", {.key = "digitize.pose.min_detection_score"});
  if (!(min_detection_visibility >= 0 && min_detection_visibility < 1))
    throw Error("must be in [0, 1)", {.key = "digitize.pose.min_detection_visibility"});
  if (!(crop_scale >= 1 && crop_scale <= 3))
    throw Error("must be in [1, 3]", {.key = "digitize.pose.crop_scale"});
  if (near_side != "right" && near_side != "left" && near_side != "auto")
    throw Error("must be right, left or auto", {.key = "digitize.pose.near_side"});
  if (!(min_person_area > 0 && min_person_area < 1))
    throw Error("must be in (0, 1)", {.key = "digitize.pose.min_person_area"});
  if (!(foreground_threshold > 0 && foreground_threshold < 255))
    throw Error("must be in (0, 255)", {.key = "digitize.pose.foreground_threshold"});
  if (background_frames < 3)
    throw Error("must be >= 3", {.key = "digitize.pose.background_frames"});
  if (search_every_frames < 1)
    throw Error("must be >= 1", {.key = "digitize.pose.search_every_frames"});
  if (!(min_detector_score > 0 && min_detector_score < 1))
    throw Error("must be in (0, 1)", {.key = "digitize.pose.min_detector_score"});
  if (prediction != "physics" && prediction != "constant_speed")
    throw Error("must be physics or constant_speed", {.key = "digitize.pose.prediction"});
  if (!(track_horizon_s > 0 && track_horizon_s <= 5))
    throw Error("must be in (0, 5] s", {.key = "digitize.pose.track_horizon_s"});
}

PoseOptions ReadPoseOptions(const ConfigSection& root) {
  const ConfigSection s = root.Section("digitize").Section("pose");
  PoseOptions o;
  o.model = s.GetEnum("model", o.model, {"lite", "full", "heavy"});
  o.model_dir = s.GetString("model_dir", "");
  o.threads = s.GetInt("threads", o.threads);
  o.min_presence = s.GetDouble("min_presence", o.min_presence);
  o.min_detection_score = s.GetDouble("min_detection_score", o.min_detection_score);
  o.min_detection_visibility = s.GetDouble("min_detection_visibility", o.min_detection_visibility);
  o.crop_scale = s.GetDouble("crop_scale", o.crop_scale);
  o.refine_with_heatmap = s.GetBool("refine_with_heatmap", o.refine_with_heatmap);
  o.near_side = s.GetEnum("near_side", o.near_side, {"right", "left", "auto"});
  o.min_person_area = s.GetDouble("min_person_area", o.min_person_area);
  o.foreground_threshold = s.GetDouble("foreground_threshold", o.foreground_threshold);
  o.background_frames = s.GetInt("background_frames", o.background_frames);
  o.search_every_frames = s.GetInt("search_every_frames", o.search_every_frames);
  o.detector = s.GetBool("detector", o.detector);
  o.min_detector_score = s.GetDouble("min_detector_score", o.min_detector_score);
  o.prediction = s.GetEnum("prediction", o.prediction, {"physics", "constant_speed"});
  o.track_horizon_s = s.GetDouble("track_horizon_s", o.track_horizon_s);
  o.Check();
  return o;
}

std::filesystem::path PoseModelPath(const PoseOptions& options) {
  const std::filesystem::path dir =
      options.model_dir.empty() ? DataPath("models") : options.model_dir;
  return dir / fmt::format("pose_landmark_{}.tflite", options.model);
}

PoseEstimator::PoseEstimator(const PoseOptions& options)
    : options_(options), model_(LoadPoseModel(options)) {}

std::unique_ptr<PoseEstimator> PoseEstimator::Replica() const {
  return std::unique_ptr<PoseEstimator>(new PoseEstimator(options_, model_.Replica()));
}

// The affine map from crop pixels to image pixels: crop pixel (u, v) has its
// centre at u + 0.5 in the crop's continuous coordinates, and those scale by
// side / N and turn by the rotation about the crop's centre.
static cv::Matx23d CropToImage(const RegionOfInterest& roi, int n) {
  const double s = roi.side_px / n, c = std::cos(roi.rotation_rad), sn = std::sin(roi.rotation_rad);
  // Image up (0, -1) of the crop goes to (sin, -cos): the rotation turns the
  // crop's up toward +x for positive angles.
  const cv::Matx22d a(s * c, -s * sn, s * sn, s * c);
  const cv::Vec2d offset = a * cv::Vec2d(-n / 2.0, -n / 2.0);
  return {a(0, 0), a(0, 1), roi.centre_px.x + offset[0],
          a(1, 0), a(1, 1), roi.centre_px.y + offset[1]};
}

cv::Mat PoseEstimator::Crop(const cv::Mat& bgr, const RegionOfInterest& roi) const {
  // Continuous crop coordinate q maps to image pixel centre convention, so
  // the pixel (u, v) samples the image at CropToImage((u + 0.5, v + 0.5)).
  cv::Matx23d m = CropToImage(roi, input_size_);
  m(0, 2) += 0.5 * (m(0, 0) + m(0, 1));
  m(1, 2) += 0.5 * (m(1, 0) + m(1, 1));
  cv::Mat crop;
  cv::warpAffine(bgr, crop, m, {input_size_, input_size_}, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return crop;
}

BlazePoseLandmarks PoseEstimator::Estimate(const cv::Mat& bgr, const RegionOfInterest& roi) {
  const cv::Mat crop = Crop(bgr, roi);
  const cv::Mat blob =
      cv::dnn::blobFromImage(crop, 1.0 / 255.0, {}, {}, /*swapRB=*/true, false, CV_32F);
  const std::vector<Tensor> out = model_.RunBlob(blob);
  const std::vector<float>& raw = out[0].values;
  const std::vector<float>& heat = out[2].values;
  const cv::Matx23d to_image = CropToImage(roi, input_size_);
  const int n = input_size_, hn = 64;

  BlazePoseLandmarks result;
  result.person_score = out[1].values[0];
  std::array<cv::Point2d, kModelLandmarks> crop_px;
  for (int j = 0; j < kModelLandmarks; ++j) {
    double x = raw[j * 5], y = raw[j * 5 + 1];
    if (options_.refine_with_heatmap && j < BlazePoseLandmarks::kCount && std::isfinite(x) &&
        std::isfinite(y) && std::abs(x) < 1e6 && std::abs(y) < 1e6) {
      // A weighted mean of heatmap cells around the regressed position; the
      // heatmap resolves joint centres better than the regression alone.
      const int cx = static_cast<int>(std::floor(x / n * hn)),
                cy = static_cast<int>(std::floor(y / n * hn));
      double sw = 0, sx = 0, sy = 0, best = 0;
      for (int r = std::max(cy - kHeatmapRadius, 0); r <= std::min(cy + kHeatmapRadius, hn - 1);
           ++r)
        for (int c = std::max(cx - kHeatmapRadius, 0); c <= std::min(cx + kHeatmapRadius, hn - 1);
             ++c) {
          const double w =
              Sigmoid(heat[(static_cast<std::size_t>(r) * hn + c) * kModelLandmarks + j]);
          // Cell (c, r) stands for crop position (c, r) * N / 64, as in
          // MediaPipe's refinement (the models were trained with it).
          sw += w, sx += w * c, sy += w * r, best = std::max(best, w);
        }
      if (best >= kRefineMinConfidence && sw > 0) x = sx / sw * n / hn, y = sy / sw * n / hn;
    }
    crop_px[j] = {x, y};
  }
  auto image = [&](const cv::Point2d& q) {
    return cv::Point2d(to_image(0, 0) * q.x + to_image(0, 1) * q.y + to_image(0, 2),
                       to_image(1, 0) * q.x + to_image(1, 1) * q.y + to_image(1, 2));
  };
  for (int j = 0; j < BlazePoseLandmarks::kCount; ++j) {
    result.position_px[j] = image(crop_px[j]);
    result.visibility[j] = Sigmoid(raw[j * 5 + 3]);
    result.presence[j] = Sigmoid(raw[j * 5 + 4]);
    result.mean_visibility +=
        result.visibility[j] * result.presence[j] / BlazePoseLandmarks::kCount;
  }
  const cv::Point2d hip = image(crop_px[kHipCentre]), axis = image(crop_px[kBodyAxisPoint]);
  const cv::Point2d d = axis - hip;
  result.next_roi = {hip, 2.0 * std::hypot(d.x, d.y) * options_.crop_scale, std::atan2(d.x, -d.y)};
  return result;
}

CropPredictor::CropPredictor(std::string mode, double gravity_px_per_frame2, long horizon_frames)
    : mode_(std::move(mode)),
      gravity_px_per_frame2_(gravity_px_per_frame2),
      horizon_frames_(horizon_frames) {}

void CropPredictor::Seen(long frame, const RegionOfInterest& roi) {
  double unwrapped = roi.rotation_rad;
  if (!seen_.empty())
    unwrapped = seen_.back().unwrapped_rotation_rad +
                std::remainder(roi.rotation_rad - seen_.back().unwrapped_rotation_rad, 2 * CV_PI);
  // A sighting after a gap longer than the fit window starts a new path.
  if (!seen_.empty() && frame - seen_.back().frame > 8) seen_.clear();
  seen_.push_back({frame, roi, unwrapped});
  constexpr std::size_t kWindow = 6;  // ~0.1 s at 60 fps: short enough for one phase
  if (seen_.size() > kWindow) seen_.erase(seen_.begin());
}

namespace {

// Least squares of y on the basis functions of t (each row: basis values).
std::vector<double> FitLeastSquares(const std::vector<std::vector<double>>& rows,
                                    const std::vector<double>& y, double* rms = nullptr) {
  const std::size_t n = rows.size(), m = rows.empty() ? 0 : rows[0].size();
  cv::Mat a(static_cast<int>(n), static_cast<int>(m), CV_64F), b(static_cast<int>(n), 1, CV_64F), x;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < m; ++j)
      a.at<double>(static_cast<int>(i), static_cast<int>(j)) = rows[i][j];
    b.at<double>(static_cast<int>(i)) = y[i];
  }
  cv::solve(a, b, x, cv::DECOMP_SVD);
  if (rms != nullptr) {
    const cv::Mat r = a * x - b;
    *rms = n > m ? std::sqrt(r.dot(r) / static_cast<double>(n - m)) : 0.0;
  }
  return {x.begin<double>(), x.end<double>()};
}

}  // namespace

double CropPredictor::TurnRate() const {
  if (seen_.size() < 2) return 0;
  const Sighting &a = seen_.front(), &b = seen_.back();
  return (b.unwrapped_rotation_rad - a.unwrapped_rotation_rad) /
         static_cast<double>(b.frame - a.frame);
}

std::optional<RegionOfInterest> CropPredictor::Predict(long frame) const {
  if (seen_.empty() || frame - seen_.back().frame > horizon_frames_) return std::nullopt;
  const Sighting& last = seen_.back();
  RegionOfInterest r = last.roi;
  const double ahead = static_cast<double>(frame - last.frame);
  if (seen_.size() < 2 || ahead <= 0) return r;
  if (mode_ == "constant_speed" || seen_.size() < 4) {
    const Sighting& a = seen_[seen_.size() - 2];
    const double steps = ahead / static_cast<double>(last.frame - a.frame);
    if (steps > 3 && mode_ == "constant_speed") return r;
    r.centre_px += steps * (last.roi.centre_px - a.roi.centre_px);
    r.side_px += steps * (last.roi.side_px - a.roi.side_px);
    r.rotation_rad += steps * std::clamp(last.unwrapped_rotation_rad - a.unwrapped_rotation_rad,
                                         -CV_PI / 4, CV_PI / 4);
    return r.side_px >= 16 ? std::optional(r) : std::optional(last.roi);
  }
  // Times relative to the last sighting, so that the fits' constant terms are
  // positions there.
  std::vector<std::vector<double>> line, parabola;
  std::vector<double> xs, ys, ys_less_gravity, turns;
  const bool g_known = std::isfinite(gravity_px_per_frame2_);
  for (const Sighting& s : seen_) {
    const double t = static_cast<double>(s.frame - last.frame);
    line.push_back({1.0, t});
    parabola.push_back({1.0, t, t * t});
    xs.push_back(s.roi.centre_px.x);
    ys.push_back(s.roi.centre_px.y);
    ys_less_gravity.push_back(s.roi.centre_px.y -
                              (g_known ? 0.5 * gravity_px_per_frame2_ * t * t : 0));
    turns.push_back(s.unwrapped_rotation_rad);
  }
  const auto x = FitLeastSquares(line, xs);
  double rms_line = 0, rms_fall = 0;
  const auto y_line = FitLeastSquares(line, ys, &rms_line);
  // Falling with g, where that is known; otherwise a fitted curvature, which
  // must be downward (a thrown body) and needs more points to trust.
  std::vector<double> y_fall;
  double curvature = 0;
  if (g_known) {
    y_fall = FitLeastSquares(line, ys_less_gravity, &rms_fall);
    curvature = 0.5 * gravity_px_per_frame2_;
  } else if (seen_.size() >= 5) {
    y_fall = FitLeastSquares(parabola, ys, &rms_fall);
    if (y_fall[2] > 0)
      curvature = y_fall[2];
    else
      y_fall.clear();
  }
  const bool falls = !y_fall.empty() && rms_fall < rms_line;
  r.centre_px.x = x[0] + x[1] * ahead;
  r.centre_px.y = falls ? y_fall[0] + y_fall[1] * ahead + curvature * ahead * ahead
                        : y_line[0] + y_line[1] * ahead;
  const auto rot = FitLeastSquares(line, turns);
  // A somersault turns less than a quarter turn a frame at any usual frame rate.
  r.rotation_rad = rot[0] + std::clamp(rot[1], -CV_PI / 2, CV_PI / 2) * ahead;
  return r;
}

bool CropPredictor::Falling(double sides_per_frame) const {
  if (seen_.size() < 2) return false;
  const Sighting& a = seen_.front();
  const Sighting& b = seen_.back();
  const double frames = static_cast<double>(b.frame - a.frame);
  return frames > 0 &&
         (b.roi.centre_px.y - a.roi.centre_px.y) / frames > sides_per_frame * b.roi.side_px;
}

bool ConsistentWithTrack(const RegionOfInterest& found, const RegionOfInterest& predicted,
                         long frames_since_seen) {
  const double side = predicted.side_px;
  const double allowed =
      side * std::min(0.35 + 0.1 * static_cast<double>(std::max(frames_since_seen, 1L)), 2.0);
  const double ratio = found.side_px / side;
  return cv::norm(found.centre_px - predicted.centre_px) <= allowed && ratio >= 0.5 && ratio <= 2.0;
}

std::array<int, kLandmarkCount> BlazePoseIndices(const std::string& near_side) {
  // BlazePose: 7/8 ears, 11/12 shoulders, 13/14 elbows, 15/16 wrists, 19/20
  // index finger tips, 23/24 hips, 25/26 knees, 27/28 ankles, 31/32 foot
  // index (toe tips); odd = left, even = right.
  const bool right = near_side != "left";
  auto near = [&](int left_index) { return right ? left_index + 1 : left_index; };
  auto far = [&](int left_index) { return right ? left_index : left_index + 1; };
  std::array<int, kLandmarkCount> idx{};
  idx[Index(Landmark::kEarR)] = near(7);
  idx[Index(Landmark::kShoulderR)] = near(11);
  idx[Index(Landmark::kElbowR)] = near(13);
  idx[Index(Landmark::kWristR)] = near(15);
  idx[Index(Landmark::kFingertipR)] = near(19);
  idx[Index(Landmark::kShoulderL)] = far(11);
  idx[Index(Landmark::kElbowL)] = far(13);
  idx[Index(Landmark::kWristL)] = far(15);
  idx[Index(Landmark::kFingertipL)] = far(19);
  idx[Index(Landmark::kHipR)] = near(23);
  idx[Index(Landmark::kKneeR)] = near(25);
  idx[Index(Landmark::kAnkleR)] = near(27);
  idx[Index(Landmark::kToeR)] = near(31);
  idx[Index(Landmark::kKneeL)] = far(25);
  idx[Index(Landmark::kAnkleL)] = far(27);
  idx[Index(Landmark::kToeL)] = far(31);
  return idx;
}

// The model on crop `r`, run once more on the crop its own landmarks give;
// the second run if it passes as a detection (person score and visibility).
static std::optional<BlazePoseLandmarks> ConfirmedAt(PoseEstimator& estimator,
                                                     const PoseOptions& options,
                                                     const cv::Mat& image,
                                                     const RegionOfInterest& r) {
  const BlazePoseLandmarks first = estimator.Estimate(image, r);
  if (first.person_score < options.min_presence || !Usable(first.next_roi)) return std::nullopt;
  BlazePoseLandmarks second = estimator.Estimate(image, first.next_roi);
  if (second.person_score < options.min_detection_score ||
      second.mean_visibility < options.min_detection_visibility)
    return std::nullopt;
  return second;
}

// What one frame's search knows of the track, and what it counts.
struct FrameSearch {
  std::optional<RegionOfInterest> prediction;  // the crop the track expects
  long frames_since_seen = 0;                  // with a prediction: frames since the last sighting
  bool global = true;                          // a fresh search over the whole picture is due
  double prior_rotation_rad = 0;               // the body axis last seen
  bool turning = false;                        // the track turns fast (a somersault)
  long redetections = 0, rejected = 0, detector_runs = 0;
};

// The person detector's candidates in `window`, each tried as a landmark
// crop (confirmed by a second run); the first that passes `accept`.
template <typename Accept>
static std::optional<BlazePoseLandmarks> FromDetector(
    PoseEstimator& estimator, PersonDetector& detector, const PoseOptions& options,
    const cv::Mat& image, const std::vector<cv::Rect2d>& windows,
    const std::vector<cv::Rect2d>& moving, FrameSearch& search, Accept accept) {
  std::vector<PersonDetection> found;
  for (const cv::Rect2d& w : windows) {
    ++search.detector_runs;
    for (PersonDetection& d : detector.Detect(image, w, options.min_detector_score)) {
      // The same person from two windows: keep the better reading.
      bool duplicate = false;
      for (PersonDetection& e : found)
        if (cv::norm(e.keypoints_px[0] - d.keypoints_px[0]) < 0.25 * e.Roi(1).side_px) {
          if (d.score > e.score) e = d;
          duplicate = true;
        }
      if (!duplicate) found.push_back(d);
    }
  }
  // A diver moves; a judge or a spectator who sits still is part of the
  // median background. People inside a moving region go first.
  auto moves = [&](const PersonDetection& d) {
    for (const cv::Rect2d& m : moving)
      if (m.contains(d.keypoints_px[0])) return true;
    return false;
  };
  std::stable_sort(found.begin(), found.end(), [&](const auto& a, const auto& b) {
    if (moves(a) != moves(b)) return moves(a);
    return a.score > b.score;
  });
  constexpr std::size_t kMaxTried = 3;  // each try is two landmark runs
  for (std::size_t k = 0; k < found.size() && k < kMaxTried; ++k) {
    const RegionOfInterest r = found[k].Roi(options.crop_scale);
    if (!Usable(r)) continue;
    if (auto f = ConfirmedAt(estimator, options, image, r)) {
      if (accept(*f)) return f;
      ++search.rejected;
    }
  }
  return std::nullopt;
}

// One frame: follow the crop the track predicts; when the person is not
// there, search along the track (detector around the prediction, then the
// landmark model at other turns and sizes), and where a fresh search is due,
// the whole picture. While a track goes on, anything found must be
// consistent with it (ConsistentWithTrack): a bystander, a judge or the
// splash is rejected, and the frame stays a gap.
static std::optional<BlazePoseLandmarks> ProcessFrame(PoseEstimator& estimator,
                                                      PersonDetector* detector,
                                                      const PersonFinder& finder,
                                                      const PoseOptions& options,
                                                      const cv::Mat& image, FrameSearch& search) {
  const std::optional<RegionOfInterest>& predicted = search.prediction;
  auto accept = [&](const BlazePoseLandmarks& f) {
    return !predicted || ConsistentWithTrack(f.next_roi, *predicted, search.frames_since_seen);
  };
  if (predicted) {
    RegionOfInterest crop = *predicted;
    bool detector_crop = false;
    // The landmark model reads a body's axis with a strong pull towards its
    // crop's axis (on the warped Pose2Sim somersault at 30 degrees a frame:
    // within 5-13 degrees of the crop, whatever the body did), so in a fast
    // somersault the readings, and the turn rate fitted to them, lag the body
    // further each frame until the model reads it upside down. The detector
    // measures the axis from an upright window, free of that pull: while
    // the track turns fast, its crop of the person on the track is used.
    // (On every such frame: on the first of each pair only, the warped
    // somersault's error rose from 2.07 to 2.24 % of height and the rendered
    // pike's track at 360p went on past the entry.)
    if (search.turning && detector != nullptr) {
      const double side = std::max(2.0 * predicted->side_px, 96.0);
      const cv::Rect2d window(predicted->centre_px.x - side / 2, predicted->centre_px.y - side / 2,
                              side, side);
      ++search.detector_runs;
      double nearest = std::numeric_limits<double>::infinity();
      for (const PersonDetection& d : detector->Detect(image, window, options.min_detector_score)) {
        const RegionOfInterest r = d.Roi(options.crop_scale);
        const double distance = cv::norm(r.centre_px - predicted->centre_px);
        if (Usable(r) && distance < nearest &&
            ConsistentWithTrack(r, *predicted, search.frames_since_seen))
          nearest = distance, crop = r, detector_crop = true;
      }
    }
    BlazePoseLandmarks tracked = estimator.Estimate(image, crop);
    if (detector_crop && (tracked.person_score < options.min_presence || !Usable(tracked.next_roi)))
      tracked = estimator.Estimate(image, *predicted);  // the detector's crop did not hold
    if (tracked.person_score >= options.min_presence && Usable(tracked.next_roi)) {
      if (accept(tracked)) return tracked;
      ++search.rejected;
    }
    // Lost where the track said the body would be: a turn or a size the
    // prediction missed (a tight tuck turns fast and shrinks). The detector
    // around the prediction first: it says which way the body points.
    if (detector != nullptr) {
      const double side = std::max(2.0 * predicted->side_px, 96.0);
      const cv::Rect2d window(predicted->centre_px.x - side / 2, predicted->centre_px.y - side / 2,
                              side, side);
      if (auto f = FromDetector(estimator, *detector, options, image, {window}, {}, search, accept))
        return f;
    }
    for (const auto& [turn, scale] : {std::pair{CV_PI / 2, 1.0}, std::pair{-CV_PI / 2, 1.0},
                                      std::pair{0.0, 1.4}, std::pair{CV_PI, 1.0}}) {
      RegionOfInterest r = *predicted;
      r.rotation_rad += turn;
      r.side_px *= scale;
      if (!Usable(r)) continue;
      if (auto found = ConfirmedAt(estimator, options, image, r)) {
        if (accept(*found)) return found;
        ++search.rejected;
      }
    }
  }
  if (!search.global) return std::nullopt;
  ++search.redetections;
  const std::vector<cv::Rect2d> moving = finder.Candidates(image);
  if (detector != nullptr) {
    // The whole picture letterboxed, and windows around the largest moving
    // regions, in which a small diver (60-100 px in a wide shot) is large
    // enough for the detector's 224-pixel input.
    std::vector<cv::Rect2d> windows{PersonDetector::WholeFrame(image)};
    for (std::size_t k = 0; k < moving.size() && k < 2; ++k) {
      const cv::Rect2d& m = moving[k];
      const double side = std::max(2.5 * std::max(m.width, m.height), 96.0);
      if (side < 0.6 * std::max(image.cols, image.rows))
        windows.push_back(
            {m.x + m.width / 2 - side / 2, m.y + m.height / 2 - side / 2, side, side});
    }
    if (auto f =
            FromDetector(estimator, *detector, options, image, windows, moving, search, accept))
      return f;
  }
  // Without the detector, or where it finds nobody (it was trained on real
  // people; a rendered or odd-looking body may escape it): the landmark model
  // on the moving regions and the whole frame. It cannot tell which way a
  // body points: its score is as high for some wrong turns as for the right
  // one (measured on real footage cut off at the knees: 0.9993 upside down
  // against 0.9948 upright). So the crop is tried at quarter turns in order
  // of distance from the last known body axis (upright at the start, as a
  // diver stands on the board), each try run once more on the crop its own
  // landmarks give, and the first turn that passes wins; within a turn, the
  // regions compete by the person score of their second run.
  std::vector<RegionOfInterest> regions;
  for (const cv::Rect2d& box : moving) {
    if (regions.size() >= 2) break;
    regions.push_back({{box.x + box.width / 2, box.y + box.height / 2},
                       std::max(box.width, box.height) * options.crop_scale,
                       0});
  }
  regions.push_back({{(image.cols - 1) / 2.0, (image.rows - 1) / 2.0},
                     1.0 * std::max(image.cols, image.rows),
                     0});
  const double quarter = CV_PI / 2;
  const double prior = quarter * std::round(search.prior_rotation_rad / quarter);
  for (double turn : {prior, prior + quarter, prior - quarter, prior + 2 * quarter}) {
    std::optional<BlazePoseLandmarks> best;
    for (RegionOfInterest r : regions) {
      r.rotation_rad = turn;
      auto found = ConfirmedAt(estimator, options, image, r);
      if (found && !accept(*found)) {
        ++search.rejected;
        continue;
      }
      if (found && (!best || found->person_score > best->person_score)) best = std::move(found);
    }
    if (best) return best;
  }
  return std::nullopt;
}

namespace {

// The person followed from frame to frame: where the next crop should be,
// when a fresh search of the picture is due, and when the track has ended
// (the diver in the water: nobody found later is taken for them).
class TrackFollower {
 public:
  TrackFollower(const PoseOptions& options, const capture::CalibrationResult* calibration,
                double gravity_px, double rate_hz)
      : options_(options),
        calibration_(calibration),
        predictor_(options.prediction, gravity_px,
                   std::max<long>(2, std::lround(options.track_horizon_s * rate_hz))),
        // A diver lost while falling faster than about two body heights a
        // second has reached the water.
        falling_sides_per_frame_(1.6 / rate_hz),
        // While searches keep failing (the diver under water, out of the
        // picture) they come at longer and longer intervals, up to 8 x
        // search_every_frames: a search is up to 24 model runs.
        search_interval_(options.search_every_frames) {}

  /// Nobody to follow: the next frames need a fresh search.
  bool idle() const { return predictor_.empty() || ended_; }
  /// The frame the track ended at (the entry); -1 while it goes on.
  long end_frame() const { return end_frame_; }

  /// One frame's search: along the track when there is one; a fresh search
  /// over the picture at the search interval.
  FrameSearch Plan(long frame) const {
    FrameSearch f;
    f.prior_rotation_rad = last_rotation_;
    f.prediction = ended_ ? std::nullopt : predictor_.Predict(frame);
    f.frames_since_seen = predictor_.empty() ? 0 : frame - predictor_.last_frame();
    f.turning = std::abs(predictor_.TurnRate()) > kFastTurnRadPerFrame;
    // A person lost falling is searched for along their path only: whoever
    // a fresh search would find in the picture is not them.
    f.global = !ended_ && frame - last_search_ >= search_interval_ &&
               (!f.prediction || (f.frames_since_seen > 2 && !lost_falling_));
    return f;
  }

  /// A search done: the interval to the next fresh one.
  void Searched(long frame, const FrameSearch& f, bool found) {
    if (!f.global) return;
    last_search_ = frame;
    search_interval_ =
        found ? options_.search_every_frames
              : std::min<long>(2 * search_interval_, 8L * options_.search_every_frames);
  }

  /// What a frame gave, in frame order; drops a pose that is not the
  /// diver's (after the entry, or in the water).
  void Remember(long frame, std::optional<BlazePoseLandmarks>& found) {
    if (ended_) {
      found.reset();
      return;
    }
    if (found && UnderWater(*found, frame)) {
      // The diver's legs above the water are not a pose to measure, and
      // anyone found later is not the diver.
      found.reset();
      End(frame);
      return;
    }
    if (found && Usable(found->next_roi)) {
      predictor_.Seen(frame, found->next_roi);
      last_rotation_ = found->next_roi.rotation_rad;
      lost_falling_ = false;
      return;
    }
    if (predictor_.empty()) return;
    if (frame - predictor_.last_frame() == 1)
      lost_falling_ = predictor_.Falling(falling_sides_per_frame_);
    if (!predictor_.Predict(frame + 1)) {
      // Past the horizon: a track lost falling has reached the water and
      // ends; another is given up (the next search takes whoever it finds).
      if (lost_falling_) End(frame);
      predictor_.Clear();
    }
  }

 private:
  // Whether the person's hip centre is below the water (the entry has
  // happened): only with a calibration and a known water height.
  bool UnderWater(const BlazePoseLandmarks& f, long frame) const {
    if (calibration_ == nullptr || !std::isfinite(options_.water_y_m)) return false;
    const cv::Point2d hip = 0.5 * (f.position_px[23] + f.position_px[24]);
    try {
      return calibration_->PixelToPlane(hip, frame).y < options_.water_y_m;
    } catch (const Error&) {
      return false;  // a frame a moving camera could not calibrate
    }
  }
  void End(long frame) {
    ended_ = true;
    end_frame_ = frame;
    predictor_.Clear();
  }

  const PoseOptions& options_;
  const capture::CalibrationResult* calibration_;
  CropPredictor predictor_;
  const double falling_sides_per_frame_;
  bool ended_ = false;
  long end_frame_ = -1;
  double last_rotation_ = 0;  // the body axis last seen (upright before anyone is found)
  long last_search_ = std::numeric_limits<long>::min() / 2;  // frame of the last fresh search
  long search_interval_;
  bool lost_falling_ = false;  // the track was lost while the person fell fast
};

// g in pixels per frame squared, from the calibration's scale at the
// picture's centre (the diver's plane); NaN without a calibration.
double GravityPx(const capture::CalibrationResult* calibration, const capture::VideoInfo& info,
                 double rate_hz) {
  if (calibration == nullptr) return kNaN;
  const cv::Point2d c(info.width / 2.0, info.height / 2.0);
  const cv::Point2d a = calibration->PixelToPlane(c),
                    b = calibration->PixelToPlane(c + cv::Point2d(0, 100));
  const double metres = std::hypot(a.x - b.x, a.y - b.y);
  if (metres > 0 && std::isfinite(metres)) return 9.81 * (100 / metres) / (rate_hz * rate_hz);
  return kNaN;
}

// The 16 landmarks of the track from the model's 33 per frame, on the near
// side; a landmark outside the picture is left out and reported.
void FillLandmarks(const std::vector<std::optional<BlazePoseLandmarks>>& per_frame,
                   const PoseOptions& options, const capture::CalibrationResult* calibration,
                   int width, int height, const std::filesystem::path& video, LandmarkTrack& track,
                   PoseReport& report) {
  std::string side = options.near_side;
  if (side == "auto") {
    // The side facing the camera is the one the model sees better.
    double left = 0, right = 0;
    for (const auto& f : per_frame)
      if (f)
        for (int j : {11, 13, 23, 25, 27}) left += f->visibility[j], right += f->visibility[j + 1];
    side = right >= left ? "right" : "left";
  }
  const auto indices = BlazePoseIndices(side);
  std::array<std::vector<long>, kLandmarkCount> outside;
  for (std::size_t i = 0; i < per_frame.size(); ++i) {
    const auto& f = per_frame[i];
    for (int l = 0; l < kLandmarkCount; ++l) {
      const int j = indices[static_cast<std::size_t>(l)];
      double x = kNaN, y = kNaN, conf = 0;
      if (f) {
        const cv::Point2d p = f->position_px[j];
        // A landmark outside the picture is the model's guess, not a
        // measurement: it is left out (and reported).
        if (p.x >= 0 && p.y >= 0 && p.x <= width - 1 && p.y <= height - 1) {
          x = p.x, y = p.y;
          conf = f->visibility[j] * f->presence[j];
        } else {
          outside[static_cast<std::size_t>(l)].push_back(track.frame[i]);
        }
      }
      track.x_px[l].push_back(x);
      track.y_px[l].push_back(y);
      cv::Point2d m(kNaN, kNaN);
      if (calibration != nullptr && std::isfinite(x))
        m = calibration->PixelToPlane({x, y}, track.frame[i]);
      track.x_m[l].push_back(m.x);
      track.y_m[l].push_back(m.y);
      track.confidence[l].push_back(conf);
    }
  }
  for (int l = 0; l < kLandmarkCount; ++l)
    if (!outside[static_cast<std::size_t>(l)].empty())
      report.warnings.push_back(
          fmt::format("{}: the person is partly out of frame: {} outside the picture in frames {}",
                      video.string(), LandmarkName(static_cast<Landmark>(l)),
                      FrameRanges(outside[static_cast<std::size_t>(l)])));
}

}  // namespace

LandmarkTrack DigitizePose(const std::filesystem::path& video,
                           const capture::VideoOptions& video_options, const PoseOptions& options,
                           const capture::CalibrationResult* calibration, PoseReport* report_out,
                           ProgressSink* progress) {
  options.Check();
  // Frames go in pairs, both cropped from the last frame before the pair
  // (when there is one), so that two frames can be in flight on two cores: OpenCV's layers are too
  // small to keep two threads busy within one frame (measured in
  // bench/pose_bench). The pairing is the same for any thread count, so
  // the numbers do not depend on it.
  const int cores = options.threads > 0 ? options.threads : std::max(1, cv::getNumberOfCPUs());
  const int workers = std::min(cores, 2);
  std::vector<std::unique_ptr<PoseEstimator>> estimators;
  std::vector<std::unique_ptr<PersonDetector>> detectors;
  for (int w = 0; w < workers; ++w) {
    // One copy of the weights for both frames in flight: they run the same
    // layers at about the same time, and read the weights from the caches.
    estimators.push_back(w == 0 ? std::make_unique<PoseEstimator>(options)
                                : estimators[0]->Replica());
    if (options.detector)
      detectors.push_back(w == 0 ? std::make_unique<PersonDetector>(options.model_dir)
                                 : detectors[0]->Replica());
  }
  PoseReport report;
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point since) {
    return std::chrono::duration<double>(Clock::now() - since).count();
  };
  auto started = Clock::now();
  const PersonFinder finder(video, video_options, options);
  report.background_s = seconds(started);
  capture::VideoSource source(video, video_options);
  const long total_frames = source.info().container_frame_count;
  const double rate_hz = source.info().rate_hz > 0 ? source.info().rate_hz : 30.0;

  TrackFollower follower(options, calibration, GravityPx(calibration, source.info(), rate_hz),
                         rate_hz);
  std::vector<std::optional<BlazePoseLandmarks>> per_frame;  // 33 points per frame: ~1 kB
  std::vector<long> lost_frames;
  LandmarkTrack track;
  track.source = video.string();
  int width = 0, height = 0;
  // Decoded ahead on a thread of its own (two pairs), so that the next pair
  // is ready when this one is done; decode_s is then the time spent waiting.
  capture::FramePrefetcher frames(source, 4);
  // Whether the camera moved: a wrong calibration.camera is a coach's
  // likely mistake, and nothing downstream could tell it from the diver's
  // motion.
  capture::CameraMotionCheck motion;
  for (;;) {
    std::vector<capture::VideoFrame> pair;
    started = Clock::now();
    while (pair.size() < 2) {
      auto frame = frames.Next();
      if (!frame) break;
      pair.push_back(std::move(*frame));
    }
    report.decode_s += seconds(started);
    if (pair.empty()) break;
    started = Clock::now();
    std::array<std::optional<BlazePoseLandmarks>, 2> found;
    std::array<FrameSearch, 2> search;
    std::array<bool, 2> tracked{false, false};
    auto run = [&](int worker, std::size_t k) {
      return ProcessFrame(
          *estimators[static_cast<std::size_t>(worker)],
          detectors.empty() ? nullptr : detectors[static_cast<std::size_t>(worker)].get(), finder,
          options, pair[k].image, search[k]);
    };
    if (follower.idle()) {
      // Nobody to follow: one fresh search, on the first frame, and the
      // second frame follows it (two independent searches could settle on
      // different readings of an unusual pose; one reading is then kept).
      for (std::size_t k = 0; k < pair.size(); ++k) {
        search[k] = follower.Plan(pair[k].index);
        tracked[k] = search[k].prediction.has_value();
        if (tracked[k] || search[k].global) {
          found[k] = run(0, k);
          follower.Searched(pair[k].index, search[k], found[k].has_value());
        }
        if (k == 0) follower.Remember(pair[0].index, found[0]);
      }
    } else {
      // Both frames are cropped from the track before the pair, so that they
      // can be in flight on two cores.
      for (std::size_t k = 0; k < pair.size(); ++k) {
        search[k] = follower.Plan(pair[k].index);
        // One fresh search per pair at most: the first frame's.
        if (k == 1 && search[0].global) search[1].global = false;
        tracked[k] = search[k].prediction.has_value();
      }
      if (pair.size() == 2 && workers == 2) {
        auto second = std::async(std::launch::async, [&] { return run(1, 1); });
        found[0] = run(0, 0);
        found[1] = second.get();
      } else {
        found[0] = run(0, 0);
        if (pair.size() == 2) found[1] = run(0, 1);
      }
      for (std::size_t k = 0; k < pair.size(); ++k)
        follower.Searched(pair[k].index, search[k], found[k].has_value());
      follower.Remember(pair[0].index, found[0]);
    }
    if (pair.size() == 2) follower.Remember(pair[1].index, found[1]);
    report.estimate_s += seconds(started);
    if (progress != nullptr)
      progress->StageProgress("digitize", frames.frames_read(), total_frames);
    for (std::size_t k = 0; k < pair.size(); ++k) {
      report.redetections += search[k].redetections;
      report.rejected_candidates += search[k].rejected;
      report.detector_runs += search[k].detector_runs;
      width = pair[k].image.cols, height = pair[k].image.rows;
      motion.Look(pair[k].image, pair[k].index, pair[k].time_s);
      if (!found[k]) lost_frames.push_back(pair[k].index);
      // Frames from the track's end on are lost, whatever was tried there.
      if (follower.end_frame() >= 0 && pair[k].index >= follower.end_frame()) tracked[k] = false;
      if (!found[k] && tracked[k]) ++report.frames_predicted;
      per_frame.push_back(found[k]);
      track.pose.push_back(found[k]     ? PoseStatus::kSeen
                           : tracked[k] ? PoseStatus::kPredicted
                                        : PoseStatus::kLost);
      track.time_s.push_back(pair[k].time_s);
      track.frame.push_back(pair[k].index);
    }
  }
  report.track_end_frame = follower.end_frame();
  report.camera_moved_px = motion.moved_px();
  report.camera_moved_warning = motion.Warning();
  report.frames = static_cast<long>(per_frame.size());
  report.frames_with_person = report.frames - static_cast<long>(lost_frames.size());
  if (report.frames_with_person == 0) {
    throw Error(fmt::format("no person found in any of the {} frames", report.frames),
                {.file = video.string()},
                "the person must be in view and large enough (digitize.pose.min_person_area); "
                "check the video, or lower digitize.pose.min_presence");
  }
  if (!lost_frames.empty())
    report.warnings.push_back(
        fmt::format("{}: no person found in frames {}", video.string(), FrameRanges(lost_frames)));
  if (report.rejected_candidates > 0)
    report.warnings.push_back(fmt::format(
        "{}: {} people found where the tracked person could not be were not taken for them",
        video.string(), report.rejected_candidates));
  if (report.track_end_frame >= 0)
    report.warnings.push_back(
        fmt::format("{}: the person was lost falling at frame {} (the entry): the track ends there",
                    video.string(), report.track_end_frame));

  FillLandmarks(per_frame, options, calibration, width, height, video, track, report);
  if (report_out != nullptr) *report_out = report;
  return track;
}

int PoseThreadsPerFrame(const PoseOptions& options) {
  const int cores = options.threads > 0 ? options.threads : std::max(1, cv::getNumberOfCPUs());
  return std::max(1, cores / std::min(cores, 2));
}

}  // namespace divelab::digitize
