// The markerless backend: MediaPipe's BlazePose landmark models (lite, full,
// heavy; from the npm package @mediapipe/pose, fetched by scripts/setup) run
// through divelab's TFLite loader.
//
// Per frame: a 256x256 crop around the person, rotated so that the body axis
// points up (a diver inverts and tucks; the model was trained upright), then
// the model's 33 landmarks mapped back to the image and to our 16. The crop
// follows the previous frame's landmarks as MediaPipe does (hip centre and
// the model's body-size point); when the person is lost, or at the start, the
// person is found by background subtraction against the median of frames
// sampled over the video (the diver is the largest moving region), and the
// whole frame is tried when nothing moves.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "capture/calibration.h"
#include "capture/video_source.h"
#include "core/config.h"
#include "core/landmark_track.h"
#include "core/progress.h"
#include "digitize/region_of_interest.h"
#include "digitize/tflite/tflite_model.h"

namespace divelab::digitize {

/// Options of the BlazePose backend (config section `digitize.pose`).
struct PoseOptions {
  std::string model = "full";       // lite | full | heavy: speed against accuracy
  std::filesystem::path model_dir;  // empty: <divelab>/models (where scripts/setup puts them)
  int threads = 0;                  // OpenCV worker threads; 0 = all cores
  double min_presence = 0.5;        // 0..1: the model's person score below this = person lost
  // 0..1: a fresh detection (no previous frame to follow) needs this score on
  // both of its passes; stricter, because moving objects can score ~0.6 once.
  double min_detection_score = 0.9;
  // 0..1: and the mean visibility x presence of its 33 landmarks (people:
  // 0.86-0.98, divelab's synthetic divers 0.45-0.9, a moving box ~0.3).
  double min_detection_visibility = 0.5;
  double crop_scale = 1.25;         // crop side / body size (MediaPipe's margin)
  bool refine_with_heatmap = true;  // refine positions from the model's heatmaps
  // right | left | auto: the body side facing the camera (our *_r
  // landmarks). auto: the side the model sees better over the clip, since
  // a diver facing the board shows the camera the other side from one
  // facing the water, and the coach should not have to say which.
  std::string near_side = "auto";
  double min_person_area =
      0.002;  // fraction of the frame a moving region must cover to be a person
  double foreground_threshold =
      30;  // 0..255: colour difference from the background that counts as motion
  // >= 1: while nobody is found, a fresh search (up to 24 model runs) runs on
  // every n-th frame only, so that footage without the person (the diver
  // under water) stays fast.
  int search_every_frames = 4;
  int background_frames = 31;  // frames sampled over the video for the median background
  // The person detector (pose_detection.tflite) finds the person afresh and
  // after a loss; off: the landmark model alone, at quarter turns.
  bool detector = true;
  double min_detector_score = 0.5;  // 0..1: the detector's person score to try a detection
  // physics | constant_speed: how the next crop is predicted from the last
  // ones (physics: the centre on a parabola, the turn at a constant rate).
  std::string prediction = "physics";
  // Seconds a lost track is predicted and searched for along its path
  // before it ends (falling: the entry) or is given up (found afresh).
  double track_horizon_s = 0.5;
  // Not a config key: the water's height in the plane (m, board tip at 0),
  // which the pipeline sets from board.height_above_water_m; NaN: unknown.
  // With a calibration, the track ends at the entry: the first frame whose
  // hip centre is below it.
  double water_y_m = std::numeric_limits<double>::quiet_NaN();
  // Not a config key: how the landmark model's convolutions other than
  // the depthwise ones are computed (bench/pose_bench compares them; the landmarks agree to float
  // rounding).
  PointwiseKernel pointwise_kernel = PointwiseKernel::kOpenBlas;
  void Check() const;  // error keys: digitize.pose.*
};
PoseOptions ReadPoseOptions(const ConfigSection& root);

/// The model file for `options` (model_dir / pose_landmark_<model>.tflite).
std::filesystem::path PoseModelPath(const PoseOptions& options);

/// BlazePose's 33 landmarks in image pixels with visibility and presence (0..1).
struct BlazePoseLandmarks {
  static constexpr int kCount = 33;
  std::array<cv::Point2d, kCount> position_px{};
  std::array<double, kCount> visibility{}, presence{};
  double person_score = 0;     // the model's "pose present" output
  double mean_visibility = 0;  // mean visibility x presence of the 33 landmarks
  RegionOfInterest next_roi;   // the crop the next frame should use
};

/// One model, ready to run on frames.
class PoseEstimator {
 public:
  /// Loads the model named by `options` (errors: missing file → run
  /// scripts/setup; corrupt or truncated file).
  explicit PoseEstimator(const PoseOptions& options);

  /// An estimator for a second frame in flight: the same model, whose
  /// weights it shares (TfliteModel::Replica), not loaded again.
  std::unique_ptr<PoseEstimator> Replica() const;

  /// Runs the model on the crop `roi` of `bgr`.
  BlazePoseLandmarks Estimate(const cv::Mat& bgr, const RegionOfInterest& roi);

  /// The crop that Estimate feeds the model (RGB float 0..1, 256x256), for tests.
  cv::Mat Crop(const cv::Mat& bgr, const RegionOfInterest& roi) const;

  TfliteModel& model() { return model_; }

 private:
  PoseEstimator(const PoseOptions& options, TfliteModel model)
      : options_(options), model_(std::move(model)) {}
  PoseOptions options_;
  TfliteModel model_;
  int input_size_ = 256;
};

/// Where the person's crop should be in a coming frame, from the crops of
/// the frames where the person was seen. "physics": in flight the centre of
/// mass falls with g and the somersault rate is nearly constant (angular
/// momentum is conserved), so the centre is fitted with a parabola of known
/// curvature (g in pixels per frame squared, from the calibration) or, where
/// that does not fit better than a straight line (on the board), a line; the
/// turn with a constant rate. "constant_speed": the last two crops extrapolated.
class CropPredictor {
 public:
  /// `gravity_px_per_frame2`: NaN when unknown (no calibration): the
  /// curvature is then fitted. `horizon_frames`: how far past the last
  /// sighting a prediction is made.
  CropPredictor(std::string mode, double gravity_px_per_frame2, long horizon_frames);
  void Seen(long frame, const RegionOfInterest& roi);
  void Clear() { seen_.clear(); }
  bool empty() const { return seen_.empty(); }
  long last_frame() const { return seen_.empty() ? -1 : seen_.back().frame; }
  /// The predicted crop; nullopt when nothing was seen or `frame` is beyond
  /// the horizon.
  std::optional<RegionOfInterest> Predict(long frame) const;
  /// Whether the last sightings move down faster than `sides_per_frame` crop
  /// sides a frame (a diver falling toward the water).
  bool Falling(double sides_per_frame) const;
  /// The mean turn of the body axis over the last sightings (rad a frame);
  /// 0 with fewer than two.
  double TurnRate() const;

 private:
  struct Sighting {
    long frame;
    RegionOfInterest roi;
    double unwrapped_rotation_rad;
  };
  std::string mode_;
  double gravity_px_per_frame2_;
  long horizon_frames_;
  std::vector<Sighting> seen_;  // the last few, oldest first
};

/// Whether `found` can be the person predicted at `predicted`,
/// `frames_since_seen` frames after the last sighting: its centre near the
/// predicted path (the allowance growing with the time unseen) and its size
/// within what a body can change to (tucking halves it).
bool ConsistentWithTrack(const RegionOfInterest& found, const RegionOfInterest& predicted,
                         long frames_since_seen);

/// What the backend saw, beyond the track.
struct PoseReport {
  long frames = 0;
  long frames_with_person = 0;
  long frames_predicted = 0;     // lost while the track went on (searched along its path)
  long redetections = 0;         // times the person was searched for afresh
  long rejected_candidates = 0;  // people found where the tracked person could not be
  long track_end_frame = -1;     // the track ended (the person fell out of reach) here
  long detector_runs = 0;
  // Wall-clock seconds, where the time went: the median background (a pass
  // over the video), decoding, and the frames' crops + model runs (two frames
  // at a time on two cores).
  double background_s = 0, decode_s = 0, estimate_s = 0;
  std::vector<std::string> warnings;  // person partly out of frame, lost, ...
  // How far the picture moved against the first frame (capture's
  // CameraMotionCheck, a frame every half second), and what to say of it
  // where the calibration takes the camera as still (empty: it did not move).
  double camera_moved_px = 0;
  std::string camera_moved_warning;
};

/// Runs the backend over a video. Pixels for every frame; metres through
/// `calibration` when given (NaN otherwise). Throws when no person is found in
/// any frame.
///
/// Frames of the person found are "seen" in track.pose; frames lost while the
/// track goes on (searched for along the predicted path) "predicted"; the
/// others (before the person is found, after the track ended) "lost".
/// Uses up to two frames in flight on two threads (digitize.pose.threads);
/// the OpenCV thread count inside each is the caller's (process-wide) setting
/// (see PoseThreadsPerFrame). Warnings go into the report, not to a log.
LandmarkTrack DigitizePose(const std::filesystem::path& video,
                           const capture::VideoOptions& video_options, const PoseOptions& options,
                           const capture::CalibrationResult* calibration,
                           PoseReport* report = nullptr, ProgressSink* progress = nullptr);

/// The OpenCV worker threads each frame of DigitizePose should get so that
/// its frames in flight share the cores (for cv::setNumThreads, which the
/// program sets once: it is process-wide).
int PoseThreadsPerFrame(const PoseOptions& options);

/// BlazePose index for each of our 16 landmarks, for the near side given
/// ("right": our *_r landmarks are the body's right side).
std::array<int, kLandmarkCount> BlazePoseIndices(const std::string& near_side);

}  // namespace divelab::digitize
