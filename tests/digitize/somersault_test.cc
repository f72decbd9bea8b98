// A real person somersaulting: Pose2Sim's balancing footage warped so that
// the person turns at diving rates (20, 30 and 40 degrees a frame) while the
// hip follows a parabola across a 1280x720 picture and the body shrinks to
// 80 px tall, the reference keypoints moved by the same warp; and the same
// in a broadcast's 456x256 at 25 fps, panning and blurred. This is the
// part of a dive where the markerless chain used to lose the diver.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "digitize/pose.h"
#include "tests/digitize/pose2sim.h"

namespace divelab::digitize {
namespace {

using namespace pose2sim;  // NOLINT: the shared test helpers

constexpr int kFrames = 60;

// The picture the person is put into, and how: the hip's parabola (its
// start and span across, its top and drop), the body's height from its
// largest to its smallest over the first two thirds, a camera panning
// (the backdrop and the person move left in the picture by pan_px a frame),
// and the shutter (each frame the mean of `blur_samples` warps spread over
// `shutter_frames` of a frame's turn and travel).
struct Footage {
  cv::Size picture{1280, 720};
  double hip_x0 = 160, hip_span = 960, hip_top = 170, hip_drop = 420;
  double largest_px = 320, smallest_px = 80;
  double pan_px = 0;
  int blur_samples = 1;
  double shutter_frames = 0;
  double rate_hz = 60;  // the footage was filmed at 60 fps; the AVI says 30
};

// Where the source person goes at (fractional) frame i: hip centre on a
// parabola (apex in the middle of the flight), height shrinking over the
// first two thirds, turned by rate x i.
struct Warp {
  double rate_deg;
  Footage footage;
  cv::Point2d Hip(double i) const {
    const double u = (i - (kFrames - 1) / 2.0) / ((kFrames - 1) / 2.0);
    return {footage.hip_x0 + footage.hip_span * i / (kFrames - 1) - footage.pan_px * i,
            footage.hip_top + footage.hip_drop * u * u};
  }
  double Height(double i) const {
    return std::max(
        footage.smallest_px,
        footage.largest_px - (footage.largest_px - footage.smallest_px) * i / (2 * kFrames / 3.0));
  }
  // Source pixel -> picture pixel, about the source hip `hip`, for a source
  // person `height_px` tall.
  cv::Matx23d Map(double i, cv::Point2d hip, double height_px) const {
    const double s = Height(i) / height_px, a = rate_deg * i * CV_PI / 180;
    const double c = s * std::cos(a), n = s * std::sin(a);
    const cv::Point2d to = Hip(i);
    return {c, -n, to.x - (c * hip.x - n * hip.y), n, c, to.y - (n * hip.x + c * hip.y)};
  }
};

cv::Point2d Apply(const cv::Matx23d& m, cv::Point2d p) {
  return {m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2), m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2)};
}

// A textured backdrop (a pool hall's wall is not flat grey either), wide
// enough for the pan.
cv::Mat Backdrop(const Footage& f) {
  const int travel = f.pan_px > 0 ? static_cast<int>(std::ceil(f.pan_px * kFrames)) + 1 : 0;
  const cv::Size size(f.picture.width + travel, f.picture.height);
  cv::Mat noise(size, CV_8UC3);
  cv::RNG rng(17);
  rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(40), cv::Scalar::all(160));
  cv::GaussianBlur(noise, noise, {0, 0}, 9 * f.picture.width / 1280.0);
  return noise;
}

struct SomersaultResult {
  double found_fraction = 0;
  double median_error_percent = 0;  // of the body's height in the picture, found frames
  long rejected = 0;
};

SomersaultResult RunSomersault(const std::string& camera, double rate_deg,
                               const PoseOptions& options, const Footage& footage = {}) {
  const Reference ref = ReadReference(camera);
  std::vector<cv::Point2d> hips;
  std::vector<double> heights;
  for (int i = 0; i < kFrames; ++i) {
    const auto& p = ref.at(i);
    hips.push_back(0.5 * (p.at("RHip") + p.at("LHip")));
    double top = INFINITY, bottom = -INFINITY;
    for (const auto& [name, q] : p) top = std::min(top, q.y), bottom = std::max(bottom, q.y);
    heights.push_back(bottom - top);
  }
  const double height_px = Median(heights);
  const Warp warp{rate_deg, footage};
  cv::VideoCapture in((kData / "videos" / (camera + ".mp4")).string());
  EXPECT_TRUE(in.isOpened());
  const cv::Mat backdrop = Backdrop(footage);
  const cv::Size picture = footage.picture;
  const auto video = WriteVideo(
      TempDir(fmt::format("somersault_{}_{}_{}", camera, rate_deg, picture.width)) /
          "somersault.avi",
      kFrames, picture, [&](int i) {
        cv::Mat frame, moved, mask_moved;
        in >> frame;
        // The person cut out with a soft disc around the hip, pasted on the
        // backdrop (where the pan has brought it), once per shutter sample.
        const cv::Point2d hip = hips[static_cast<std::size_t>(i)];
        cv::Mat mask(frame.size(), CV_32F, cv::Scalar(0));
        cv::circle(mask, hip, static_cast<int>(0.62 * height_px), cv::Scalar(1), cv::FILLED);
        cv::GaussianBlur(mask, mask, {0, 0}, 0.03 * height_px);
        const int shift = static_cast<int>(std::lround(footage.pan_px * i));
        const cv::Mat still = backdrop(cv::Rect(shift, 0, picture.width, picture.height));
        cv::Mat sum(picture, CV_32FC3, cv::Scalar::all(0));
        const int n = footage.blur_samples;
        for (int k = 0; k < n; ++k) {
          const double at = i + (n > 1 ? footage.shutter_frames * (k / (n - 1.0) - 0.5) : 0.0);
          const cv::Matx23d m = warp.Map(at, hip, height_px);
          cv::warpAffine(frame, moved, m, picture, cv::INTER_AREA);
          cv::warpAffine(mask, mask_moved, m, picture, cv::INTER_LINEAR);
          cv::Mat out = still.clone();
          for (int y = 0; y < out.rows; ++y)
            for (int x = 0; x < out.cols; ++x) {
              const float a = mask_moved.at<float>(y, x);
              if (a <= 0) continue;
              cv::Vec3b& o = out.at<cv::Vec3b>(y, x);
              const cv::Vec3b v = moved.at<cv::Vec3b>(y, x);
              for (int c = 0; c < 3; ++c)
                o[c] = cv::saturate_cast<uchar>(a * v[c] + (1 - a) * o[c]);
            }
          cv::accumulate(out, sum);
        }
        cv::Mat out;
        sum.convertTo(out, CV_8UC3, 1.0 / n);
        return out;
      });
  capture::VideoOptions timing;
  timing.frame_rate_hz = footage.rate_hz;
  PoseReport report;
  const LandmarkTrack track = DigitizePose(video, timing, options, nullptr, &report);
  EXPECT_EQ(track.size(), static_cast<std::size_t>(kFrames));
  SomersaultResult r;
  r.rejected = report.rejected_candidates;
  std::vector<double> errors;
  long found = 0;
  for (int i = 0; i < kFrames; ++i) {
    if (track.lost(static_cast<std::size_t>(i))) continue;
    ++found;
    const cv::Matx23d m = warp.Map(i, hips[static_cast<std::size_t>(i)], height_px);
    for (const auto& [name, landmark] : kShared) {
      const cv::Point2d want = Apply(m, ref.at(i).at(name));
      const int l = Index(landmark);
      const double d = std::hypot(track.x_px[l][static_cast<std::size_t>(i)] - want.x,
                                  track.y_px[l][static_cast<std::size_t>(i)] - want.y);
      errors.push_back(std::isfinite(d) ? 100 * d / warp.Height(i) : 1e9);
    }
  }
  r.found_fraction = static_cast<double>(found) / kFrames;
  r.median_error_percent = Median(errors);
  std::printf(
      "%s at %.0f deg/frame in %dx%d (%s, %s): found in %.1f %% of frames, median error %.2f "
      "%% of height, %ld rejected\n",
      camera.c_str(), rate_deg, picture.width, picture.height, options.prediction.c_str(),
      options.detector ? "detector" : "no detector", 100 * r.found_fraction, r.median_error_percent,
      r.rejected);
  return r;
}

// The targets at 30 degrees a frame: found in at least 95 % of
// frames, median error under 4 % of height. (20 and 40 degrees a frame give
// the same, measured by the test below; CI runs the middle rate only.)
TEST(Somersault, RealPersonIsFoundAndMeasuredThroughTheTurns) {
  const SomersaultResult r = RunSomersault("cam04", 30, FullModel());
  EXPECT_GE(r.found_fraction, 0.95);
  EXPECT_LT(r.median_error_percent, 4.0);
}

// Issue 26's broadcast clip: the same footage in a 456x256 picture at 25 fps
// (30 deg a frame is 750 deg/s, a 2 1/2 somersault's), the body 110 px tall
// shrinking to 64 px (a 3 m diver in a picture 7 m high), a camera panning
// 1.5 px a frame (the person's path and the backdrop move left by 90 px
// over the clip), a shutter open for 0.3 of a frame (12 ms at 25 fps: 9 deg
// of turn smeared, drawn as 5 samples). Found in at least 95 % of frames,
// median error under 5 % of the height.
TEST(Somersault, RealPersonInABroadcastSizedPanningBlurredPictureAt25Fps) {
  Footage broadcast;
  broadcast.picture = {456, 256};
  broadcast.hip_x0 = 60;
  broadcast.hip_span = 380;
  broadcast.hip_top = 70;
  broadcast.hip_drop = 130;
  broadcast.largest_px = 110;
  broadcast.smallest_px = 64;
  broadcast.pan_px = 1.5;
  broadcast.blur_samples = 5;
  broadcast.shutter_frames = 0.3;
  broadcast.rate_hz = 25;
  const SomersaultResult r = RunSomersault("cam04", 30, FullModel(), broadcast);
  EXPECT_GE(r.found_fraction, 0.95);
  EXPECT_LT(r.median_error_percent, 5.0);
}

// The measurement behind the defaults (run by hand:
// --gtest_also_run_disabled_tests --gtest_filter='*MeasurePredictions*'):
// which crop prediction keeps the person in the most frames, with and
// without the detector.
TEST(SomersaultMeasurement, DISABLED_MeasurePredictions) {
  for (const double rate : {20.0, 30.0, 40.0})
    for (const std::string mode : {"physics", "constant_speed"})
      for (const bool detector : {true, false}) {
        PoseOptions o = FullModel();
        o.prediction = mode;
        o.detector = detector;
        RunSomersault("cam04", rate, o);
      }
}

}  // namespace
}  // namespace divelab::digitize
