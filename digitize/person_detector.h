// MediaPipe's person detector for BlazePose (pose_detection.tflite, from the
// npm package @mediapipe/pose, extracted by scripts/setup): finds people in a
// square window of the picture and says which way each body points, so that
// a fresh search needs no guessing of the turn and finds small divers when
// the window is drawn around where the diver should be.
//
// The model is an SSD: 2254 fixed anchors on 28x28, 14x14 and 7x7 grids of
// its 224x224 input, each regressing a box and four keypoints (hip centre, a
// point whose distance from it is half the body's extent and whose direction
// is the body axis, and the same pair for the upper body) with a person
// score. Detections are decoded from the anchors and merged by weighted
// non-maximum suppression, as MediaPipe does.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <filesystem>
#include <memory>
#include <vector>

#include "digitize/region_of_interest.h"
#include "digitize/tflite/tflite_model.h"

namespace divelab::digitize {

/// One person found by the detector, in image pixels.
struct PersonDetection {
  cv::Rect2d box_px;
  double score = 0;  // 0..1
  // 0: hip centre; 1: full-body size and axis point; 2: shoulder centre;
  // 3: upper-body size and axis point.
  std::array<cv::Point2d, 4> keypoints_px{};

  /// The landmark model's crop for this person: centred on the hip, side
  /// twice the hip-to-axis-point distance times `crop_scale`, turned so that
  /// the body axis points up (MediaPipe's detection-to-crop rule).
  RegionOfInterest Roi(double crop_scale) const;
};

/// The anchor centres of the detector's 224x224 input, normalised to 0..1, in
/// the order of the model's outputs (2254: grid rows, columns, then anchors
/// per cell: 2 on the stride-8 and stride-16 grids, 6 on the stride-32 grid).
std::vector<cv::Point2d> PoseDetectorAnchors();

/// The raw outputs (`boxes`: 12 values per anchor, `scores`: one logit per
/// anchor) decoded to detections in the detector input's pixels (0..224),
/// keeping those with a score of at least `min_score`.
std::vector<PersonDetection> DecodePoseDetections(const std::vector<float>& boxes,
                                                  const std::vector<float>& scores,
                                                  const std::vector<cv::Point2d>& anchors,
                                                  double min_score);

/// Weighted non-maximum suppression: the best remaining detection absorbs
/// all that overlap it by more than `min_iou` (intersection over union), its
/// box and keypoints becoming their score-weighted mean; best first.
std::vector<PersonDetection> WeightedNonMaxSuppression(std::vector<PersonDetection> detections,
                                                       double min_iou);

/// The detector model, ready to run on windows of frames.
class PersonDetector {
 public:
  /// Loads pose_detection.tflite from `model_dir` (empty: <divelab>/models).
  /// Errors: missing file → run scripts/setup; corrupt or truncated file.
  explicit PersonDetector(const std::filesystem::path& model_dir);

  /// A detector for a second frame in flight, sharing this one's weights
  /// (TfliteModel::Replica) instead of loading them again.
  std::unique_ptr<PersonDetector> Replica() const;

  /// People in the square `window` of `bgr` (image pixels; parts outside the
  /// picture are black, as MediaPipe letterboxes), best first, with a score
  /// of at least `min_score`.
  std::vector<PersonDetection> Detect(const cv::Mat& bgr, const cv::Rect2d& window,
                                      double min_score);

  /// The whole picture, letterboxed into the model's square input.
  static cv::Rect2d WholeFrame(const cv::Mat& bgr);

  TfliteModel& model() { return model_; }

 private:
  PersonDetector(TfliteModel model, std::vector<cv::Point2d> anchors)
      : model_(std::move(model)), anchors_(std::move(anchors)) {}
  TfliteModel model_;
  std::vector<cv::Point2d> anchors_;
};

/// The detector's file in `model_dir` (empty: <divelab>/models).
std::filesystem::path PersonDetectorPath(const std::filesystem::path& model_dir);

}  // namespace divelab::digitize
