// The BlazePose backend on real footage (Pose2Sim's balancing trial, with
// reference keypoints) and on bad input.
#include "digitize/pose.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "core/error.h"
#include "tests/digitize/pose2sim.h"
#include "tests/support/error_of.h"

namespace divelab::digitize {
namespace {

using namespace pose2sim;  // NOLINT: the shared test helpers
using divelab::testing_support::ErrorOf;

// The track against the reference on frames 0 .. frames-1, over the shared
// landmarks, with reference points mapped into the video by `to_video`. A
// missed landmark counts as a large error. The person's height is the median
// extent of the reference points, top of the head to the lowest foot point.
struct Comparison {
  std::map<std::string, std::vector<double>> by_landmark;  // px
  std::vector<double> all;                                 // px
  double height_px = 0;
};

Comparison Compare(const Reference& ref, const LandmarkTrack& track, int frames,
                   const std::function<cv::Point2d(int, cv::Point2d)>& to_video) {
  Comparison c;
  std::vector<double> heights;
  for (int frame = 0; frame < frames; ++frame) {
    const auto& points = ref.at(frame);
    double top = INFINITY, bottom = -INFINITY;
    for (const auto& [name, p] : points) top = std::min(top, p.y), bottom = std::max(bottom, p.y);
    heights.push_back(bottom - top);
    for (const auto& [name, landmark] : kShared) {
      const cv::Point2d want = to_video(frame, points.at(name));
      const int l = Index(landmark);
      const double d = std::hypot(track.x_px[l][frame] - want.x, track.y_px[l][frame] - want.y);
      const double e = std::isfinite(d) ? d : 1e9;
      c.by_landmark[name].push_back(e);
      c.all.push_back(e);
    }
  }
  c.height_px = Median(heights);
  return c;
}

class RealVideo : public testing::TestWithParam<std::string> {};

// The criterion: on frames with the person fully in view, the median
// error over the shared landmarks is below 3 % of the person's height in the
// picture (the reference itself is good to 5-15 px of a ~900 px person).
TEST_P(RealVideo, FullModelIsWithinThreePercentOfBodyHeight) {
  const std::string camera = GetParam();
  const Reference ref = ReadReference(camera);
  ASSERT_EQ(ref.size(), 100u);
  PoseReport report;
  const LandmarkTrack track =
      DigitizePose(kData / "videos" / (camera + ".mp4"), {}, FullModel(), nullptr, &report);
  ASSERT_EQ(track.size(), 100u);
  EXPECT_EQ(report.frames_with_person, 100);

  const Comparison c =
      Compare(ref, track, static_cast<int>(ref.size()), [](int, cv::Point2d p) { return p; });
  const double height = c.height_px;
  std::string table;
  for (const auto& [name, errors] : c.by_landmark)
    table += fmt::format("  {:10s} median {:6.1f} px  ({:.1f} %)\n", name, Median(errors),
                         100 * Median(errors) / height);
  const double median = Median(c.all);
  std::printf("%s: person height %.0f px; median error %.1f px = %.2f %% of height\n%s",
              camera.c_str(), height, median, 100 * median / height, table.c_str());
  EXPECT_LT(median, 0.03 * height) << table;
}

INSTANTIATE_TEST_SUITE_P(Pose2Sim, RealVideo, testing::Values("cam01", "cam02", "cam04"));

// A diver turns head over heels: the real person turned a little more every
// frame (9 degrees, a full turn in 40 frames: a somersault at 1.5 turns per
// second filmed at 60 fps) must be followed by the body's axis, with about
// the accuracy of the upright footage.
TEST(TurningVideo, FullModelFollowsTheBodyAxisThroughAWholeTurn) {
  const Reference ref = ReadReference("cam04");
  cv::VideoCapture in((kData / "videos/cam04.mp4").string());
  ASSERT_TRUE(in.isOpened());
  const double w = in.get(cv::CAP_PROP_FRAME_WIDTH), h = in.get(cv::CAP_PROP_FRAME_HEIGHT);
  const int side = static_cast<int>(std::ceil(std::hypot(w, h)));
  const int frames = 40;
  auto turn = [&](int frame) {  // source pixel -> canvas pixel; OpenCV's angle is anticlockwise
    cv::Mat m = cv::getRotationMatrix2D(
        cv::Point2f(static_cast<float>((w - 1) / 2), static_cast<float>((h - 1) / 2)), -9.0 * frame,
        1.0);
    m.at<double>(0, 2) += (side - w) / 2, m.at<double>(1, 2) += (side - h) / 2;
    return m;
  };
  const auto video =
      WriteVideo(TempDir("turning") / "turning.avi", frames, {side, side}, [&](int f) {
        cv::Mat frame, turned;
        in >> frame;
        cv::warpAffine(frame, turned, turn(f), {side, side}, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                       cv::Scalar(60, 70, 80));
        return turned;
      });
  PoseReport report;
  const LandmarkTrack track = DigitizePose(video, {}, FullModel(), nullptr, &report);
  EXPECT_EQ(report.frames_with_person, frames);
  const Comparison c = Compare(ref, track, frames, [&](int f, cv::Point2d p) {
    const cv::Mat m = turn(f);
    return cv::Point2d(m.at<double>(0, 0) * p.x + m.at<double>(0, 1) * p.y + m.at<double>(0, 2),
                       m.at<double>(1, 0) * p.x + m.at<double>(1, 1) * p.y + m.at<double>(1, 2));
  });
  const double median = Median(c.all), height = c.height_px;
  std::printf("cam04 turning 9 degrees a frame: median error %.1f px = %.2f %% of height\n", median,
              100 * median / height);
  EXPECT_LT(median, 0.03 * height);
}

TEST(PoseBadInput, MissingModelSaysToRunSetup) {
  PoseOptions o = FullModel();
  o.model_dir = TempDir("no_models");
  const std::string message = ErrorOf([&] { PoseEstimator estimator(o); });
  EXPECT_NE(message.find("scripts/setup"), std::string::npos) << message;
  EXPECT_NE(message.find("pose_landmark_full.tflite"), std::string::npos) << message;
}

TEST(PoseBadInput, TruncatedModelFileIsRejected) {
  const auto dir = TempDir("truncated");
  {
    std::ifstream in(PoseModelPath(FullModel()), std::ios::binary);
    ASSERT_TRUE(in.good()) << "run scripts/setup: the BlazePose models are missing";
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream out(dir / "pose_landmark_full.tflite", std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 3));
  }
  PoseOptions o = FullModel();
  o.model_dir = dir;
  const std::string message = ErrorOf([&] { PoseEstimator estimator(o); });
  EXPECT_NE(message.find("corrupt or truncated"), std::string::npos) << message;
}

TEST(PoseBadInput, NoPersonInAnyFrameIsAnError) {
  const auto video = WriteVideo(TempDir("empty") / "empty.avi", 12, {320, 240}, [](int i) {
    cv::Mat m(240, 320, CV_8UC3, cv::Scalar(90, 120, 140));
    cv::rectangle(m, {10 + 5 * i, 150}, {60 + 5 * i, 200}, cv::Scalar(30, 200, 30),
                  cv::FILLED);  // a moving box
    return m;
  });
  const std::string message = ErrorOf([&] { DigitizePose(video, {}, FullModel(), nullptr); });
  EXPECT_NE(message.find("no person found in any of the 12 frames"), std::string::npos) << message;
}

TEST(PoseBadInput, PersonPartlyOutOfFrameIsReportedWithTheFrames) {
  // cam02 with the picture cut above the knees: the legs leave the frame.
  cv::VideoCapture in((kData / "videos/cam02.mp4").string());
  ASSERT_TRUE(in.isOpened());
  const auto video = WriteVideo(TempDir("cut") / "cut.avi", 20, {1080, 820}, [&](int) {
    cv::Mat frame;
    in >> frame;
    return frame(cv::Rect(0, 0, 1080, 820)).clone();
  });
  PoseReport report;
  const LandmarkTrack track = DigitizePose(video, {}, FullModel(), nullptr, &report);
  // A fresh detection of half a person may need a frame or two.
  EXPECT_GE(report.frames_with_person, 18);
  bool ankle = false;
  for (const auto& w : report.warnings)
    ankle = ankle || (w.find("partly out of frame") != std::string::npos &&
                      w.find("ankle_r") != std::string::npos && w.find("-19") != std::string::npos);
  EXPECT_TRUE(ankle) << (report.warnings.empty() ? "no warning" : report.warnings.front());
  // Out-of-picture landmarks are gaps; the upper body is still measured.
  EXPECT_TRUE(std::isnan(track.x_px[Index(Landmark::kAnkleR)][5]));
  EXPECT_TRUE(std::isfinite(track.x_px[Index(Landmark::kShoulderR)][5]));
}

// Frames run two at a time on two cores; the pairing is fixed, so one and
// two threads give the same numbers, bit for bit.
TEST(PoseDeterminism, OneAndTwoThreadsGiveTheSameTrack) {
  capture::VideoOptions first_frames;
  first_frames.end_frame = 24;
  PoseOptions one = FullModel(), two = FullModel();
  one.threads = 1, two.threads = 2;
  // OpenCV's own loops on one thread, as `divelab digitize` runs them on two
  // cores: the frame pairs are then the only threads, and ThreadSanitizer
  // (scripts/test) sees all of them (OpenCV's pool runs on TBB, which it
  // cannot see into).
  const int opencv_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const auto video = kData / "videos/cam02.mp4";
  const LandmarkTrack a = DigitizePose(video, first_frames, one, nullptr);
  const LandmarkTrack b = DigitizePose(video, first_frames, two, nullptr);
  cv::setNumThreads(opencv_threads);
  ASSERT_EQ(a.size(), 24u);
  ASSERT_EQ(b.size(), a.size());
  for (int l = 0; l < kLandmarkCount; ++l)
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(std::isnan(a.x_px[l][i]), std::isnan(b.x_px[l][i]));
      if (!std::isnan(a.x_px[l][i])) {
        EXPECT_EQ(a.x_px[l][i], b.x_px[l][i]);
        EXPECT_EQ(a.y_px[l][i], b.y_px[l][i]);
        EXPECT_EQ(a.confidence[l][i], b.confidence[l][i]);
      }
    }
}

TEST(PoseMapping, NearSideChoosesWhichBodySideIsOursRight) {
  const auto right = BlazePoseIndices("right"), left = BlazePoseIndices("left");
  EXPECT_EQ(right[Index(Landmark::kFingertipR)], 20);  // right index finger tip
  EXPECT_EQ(right[Index(Landmark::kToeR)], 32);        // right foot index
  EXPECT_EQ(right[Index(Landmark::kShoulderL)], 11);
  EXPECT_EQ(left[Index(Landmark::kHipR)], 23);
  EXPECT_EQ(left[Index(Landmark::kEarR)], 7);
  EXPECT_EQ(FrameRanges({0, 1, 2, 5, 7, 8}), "0-2, 5, 7-8");
}

}  // namespace
}  // namespace divelab::digitize
