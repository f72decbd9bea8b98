#include "digitize/person_detector.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "core/data_path.h"
#include "core/error.h"

namespace divelab::digitize {
namespace {

constexpr int kDetectorInput = 224;
constexpr int kAnchors = 2254;
constexpr int kBoxValues = 12;  // box centre x, y, width, height; 4 keypoints x, y
// The model's logits are clipped before the sigmoid, as MediaPipe does, so
// that a saturated output cannot overflow.
constexpr double kScoreClip = 100;

double DetectorSigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-std::clamp(x, -kScoreClip, kScoreClip)));
}

double IntersectionOverUnion(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0;
}

TfliteModel LoadDetector(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) {
    throw ModelError(
        fmt::format("the BlazePose person detector is missing: {} does not exist", path.string()),
        {.file = path.string(), .key = "digitize.pose.model_dir"},
        "run scripts/setup, which extracts it from the npm package @mediapipe/pose into models/ "
        "and checks its SHA-256 (or set digitize.pose.model_dir)");
  }
  TfliteModel model = TfliteModel::Load(path);
  const auto& outs = model.outputs();
  if (model.input().shape != std::vector<int>{1, kDetectorInput, kDetectorInput, 3} ||
      outs.size() != 2 || outs[0].shape != std::vector<int>{1, kAnchors, kBoxValues} ||
      outs[1].shape != std::vector<int>{1, kAnchors, 1})
    throw ModelError(fmt::format("{} is not the BlazePose person detector (input [{}])",
                                 path.string(), fmt::join(model.input().shape, ",")),
                     {.file = path.string()},
                     "use pose_detection.tflite as scripts/setup extracts it from @mediapipe/pose");
  return model;
}

}  // namespace

RegionOfInterest PersonDetection::Roi(double crop_scale) const {
  const cv::Point2d d = keypoints_px[1] - keypoints_px[0];
  return {keypoints_px[0], 2.0 * std::hypot(d.x, d.y) * crop_scale, std::atan2(d.x, -d.y)};
}

std::vector<cv::Point2d> PoseDetectorAnchors() {
  // MediaPipe's SSD anchor layout for this model: five layers of strides 8,
  // 16, 32, 32, 32; layers of one stride share a grid, and each layer puts
  // two anchors (aspect ratio 1 and the interpolated scale) in every cell.
  // The anchors have a fixed size of 1, so only their centres matter.
  std::vector<cv::Point2d> anchors;
  anchors.reserve(kAnchors);
  for (const auto& [stride, per_cell] : {std::pair{8, 2}, std::pair{16, 2}, std::pair{32, 6}}) {
    const int cells = (kDetectorInput + stride - 1) / stride;
    for (int y = 0; y < cells; ++y)
      for (int x = 0; x < cells; ++x)
        for (int k = 0; k < per_cell; ++k)
          anchors.emplace_back((x + 0.5) / cells, (y + 0.5) / cells);
  }
  return anchors;
}

std::vector<PersonDetection> DecodePoseDetections(const std::vector<float>& boxes,
                                                  const std::vector<float>& scores,
                                                  const std::vector<cv::Point2d>& anchors,
                                                  double min_score) {
  if (boxes.size() != anchors.size() * kBoxValues || scores.size() != anchors.size())
    throw Error(fmt::format("the person detector gave {} box values and {} scores for {} anchors",
                            boxes.size(), scores.size(), anchors.size()));
  std::vector<PersonDetection> out;
  const double n = kDetectorInput;
  for (std::size_t a = 0; a < anchors.size(); ++a) {
    const double score = DetectorSigmoid(scores[a]);
    if (!(score >= min_score)) continue;
    const float* r = &boxes[a * kBoxValues];
    // Offsets are in input pixels relative to the anchor's centre.
    const double cx = r[0] + anchors[a].x * n, cy = r[1] + anchors[a].y * n;
    const double w = r[2], h = r[3];
    if (!(w > 0 && h > 0) || !std::isfinite(cx) || !std::isfinite(cy)) continue;
    PersonDetection d;
    d.box_px = {cx - w / 2, cy - h / 2, w, h};
    d.score = score;
    for (int k = 0; k < 4; ++k)
      d.keypoints_px[static_cast<std::size_t>(k)] = {r[4 + 2 * k] + anchors[a].x * n,
                                                     r[5 + 2 * k] + anchors[a].y * n};
    out.push_back(d);
  }
  return out;
}

std::vector<PersonDetection> WeightedNonMaxSuppression(std::vector<PersonDetection> detections,
                                                       double min_iou) {
  std::stable_sort(detections.begin(), detections.end(),
                   [](const auto& a, const auto& b) { return a.score > b.score; });
  std::vector<PersonDetection> kept;
  std::vector<bool> used(detections.size(), false);
  for (std::size_t i = 0; i < detections.size(); ++i) {
    if (used[i]) continue;
    double total = 0;
    cv::Point2d tl, br;
    std::array<cv::Point2d, 4> keypoints{};
    for (std::size_t j = i; j < detections.size(); ++j) {
      if (used[j] || IntersectionOverUnion(detections[i].box_px, detections[j].box_px) <= min_iou)
        continue;
      used[j] = true;
      const double w = detections[j].score;
      total += w;
      tl += w * detections[j].box_px.tl();
      br += w * detections[j].box_px.br();
      for (std::size_t k = 0; k < 4; ++k) keypoints[k] += w * detections[j].keypoints_px[k];
    }
    PersonDetection merged = detections[i];
    if (total > 0) {
      merged.box_px = cv::Rect2d(tl / total, br / total);
      for (std::size_t k = 0; k < 4; ++k) merged.keypoints_px[k] = keypoints[k] / total;
    }
    kept.push_back(merged);
  }
  return kept;
}

std::filesystem::path PersonDetectorPath(const std::filesystem::path& model_dir) {
  return (model_dir.empty() ? DataPath("models") : model_dir) / "pose_detection.tflite";
}

PersonDetector::PersonDetector(const std::filesystem::path& model_dir)
    : model_(LoadDetector(PersonDetectorPath(model_dir))), anchors_(PoseDetectorAnchors()) {}

std::unique_ptr<PersonDetector> PersonDetector::Replica() const {
  return std::unique_ptr<PersonDetector>(new PersonDetector(model_.Replica(), anchors_));
}

cv::Rect2d PersonDetector::WholeFrame(const cv::Mat& bgr) {
  const double side = std::max(bgr.cols, bgr.rows);
  return {(bgr.cols - side) / 2, (bgr.rows - side) / 2, side, side};
}

std::vector<PersonDetection> PersonDetector::Detect(const cv::Mat& bgr, const cv::Rect2d& window,
                                                    double min_score) {
  if (!(window.width > 1 && window.height > 1)) return {};
  // Input pixel (u, v) samples image position window.tl + (u + 0.5) * s - 0.5.
  const double s = std::max(window.width, window.height) / kDetectorInput;
  const cv::Matx23d to_image(s, 0, window.x + 0.5 * s - 0.5, 0, s, window.y + 0.5 * s - 0.5);
  cv::Mat input;
  cv::warpAffine(bgr, input, to_image, {kDetectorInput, kDetectorInput},
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  // The detector takes RGB in [-1, 1].
  const cv::Mat blob = cv::dnn::blobFromImage(input, 2.0 / 255.0, {}, cv::Scalar::all(127.5),
                                              /*swapRB=*/true, false, CV_32F);
  const std::vector<Tensor> out = model_.RunBlob(blob);
  std::vector<PersonDetection> found = WeightedNonMaxSuppression(
      DecodePoseDetections(out[0].values, out[1].values, anchors_, min_score), 0.3);
  // Input pixel positions (continuous, 0..224) to image pixels.
  auto image = [&](const cv::Point2d& q) {
    return cv::Point2d(window.x + q.x * s - 0.5, window.y + q.y * s - 0.5);
  };
  for (PersonDetection& d : found) {
    d.box_px = cv::Rect2d(image(d.box_px.tl()), image(d.box_px.br()));
    for (cv::Point2d& k : d.keypoints_px) k = image(k);
  }
  return found;
}

}  // namespace divelab::digitize
