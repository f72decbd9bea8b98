// The person detector: its anchors and decoding against MediaPipe's
// definitions, weighted non-maximum suppression by hand, and the model on
// real footage (Pose2Sim) turned and shrunk.
#include "digitize/person_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "tests/digitize/pose2sim.h"
#include "tests/support/error_of.h"

namespace divelab::digitize {
namespace {

using namespace pose2sim;  // NOLINT: the shared test helpers
using divelab::testing_support::ErrorOf;

TEST(DetectorAnchors, FollowTheModelsGridsAndOrder) {
  const auto anchors = PoseDetectorAnchors();
  ASSERT_EQ(anchors.size(), 2254u);
  // Stride 8: 28x28 cells, two anchors each, rows then columns.
  EXPECT_DOUBLE_EQ(anchors[0].x, 0.5 / 28);
  EXPECT_DOUBLE_EQ(anchors[1].x, 0.5 / 28);
  EXPECT_DOUBLE_EQ(anchors[2].x, 1.5 / 28);
  EXPECT_DOUBLE_EQ(anchors[2 * 28].y, 1.5 / 28);
  // Stride 16 starts after 1568: 14x14 cells.
  EXPECT_DOUBLE_EQ(anchors[1568].x, 0.5 / 14);
  EXPECT_DOUBLE_EQ(anchors[1568 + 2 * 14].y, 1.5 / 14);
  // Stride 32 (three layers merged): 7x7 cells, six anchors each.
  EXPECT_DOUBLE_EQ(anchors[1960].x, 0.5 / 7);
  EXPECT_DOUBLE_EQ(anchors[1960 + 6].x, 1.5 / 7);
  EXPECT_DOUBLE_EQ(anchors[2253].x, 6.5 / 7);
  EXPECT_DOUBLE_EQ(anchors[2253].y, 6.5 / 7);
}

TEST(DetectorDecoding, OffsetsAreInputPixelsFromTheAnchorAndScoresASigmoid) {
  const auto anchors = PoseDetectorAnchors();
  std::vector<float> boxes(anchors.size() * 12, 0.0f), scores(anchors.size(), -10.0f);
  const std::size_t a = 1568 + 2 * (3 * 14 + 5);  // stride 16, row 3, column 5
  const float raw[12] = {4, -2, 30, 40, 1, 2, 3, -50, 5, 6, 7, 8};
  std::copy(raw, raw + 12, boxes.begin() + static_cast<long>(a * 12));
  scores[a] = 2.0f;
  scores[7] = 1e6f;  // clipped, not overflowing
  boxes[7 * 12 + 2] = boxes[7 * 12 + 3] = 10;
  const auto found = DecodePoseDetections(boxes, scores, anchors, 0.5);
  ASSERT_EQ(found.size(), 2u);
  const PersonDetection& d = found[0].score < 0.99 ? found[0] : found[1];
  const double ax = 5.5 / 14 * 224, ay = 3.5 / 14 * 224;
  EXPECT_NEAR(d.score, 1 / (1 + std::exp(-2.0)), 1e-12);
  EXPECT_NEAR(d.box_px.x + d.box_px.width / 2, ax + 4, 1e-4);
  EXPECT_NEAR(d.box_px.y + d.box_px.height / 2, ay - 2, 1e-4);
  EXPECT_NEAR(d.box_px.width, 30, 1e-4);
  EXPECT_NEAR(d.box_px.height, 40, 1e-4);
  EXPECT_NEAR(d.keypoints_px[0].x, ax + 1, 1e-4);
  EXPECT_NEAR(d.keypoints_px[1].y, ay - 50, 1e-4);
  EXPECT_NEAR(d.keypoints_px[3].y, ay + 8, 1e-4);
  // The crop: centred on the hip, side 2 x hip-to-axis-point x scale, and
  // turned so that the axis (here up and a little to the right) points up.
  const RegionOfInterest r = d.Roi(1.25);
  const cv::Point2d axis = d.keypoints_px[1] - d.keypoints_px[0];
  EXPECT_NEAR(r.side_px, 2 * std::hypot(axis.x, axis.y) * 1.25, 1e-9);
  EXPECT_NEAR(r.rotation_rad, std::atan2(2.0, 52.0), 1e-9);
  EXPECT_THROW(DecodePoseDetections(boxes, {1.0f}, anchors, 0.5), Error);
}

PersonDetection At(double x, double y, double side, double score) {
  PersonDetection d;
  d.box_px = {x, y, side, side};
  d.score = score;
  for (auto& k : d.keypoints_px) k = {x, y};
  return d;
}

TEST(DetectorSuppression, OverlapsMergeIntoTheirScoreWeightedMean) {
  // Two overlapping (IoU 0.67), one apart; the best of the pair keeps its score.
  const auto kept = WeightedNonMaxSuppression(
      {At(10, 0, 100, 0.6), At(0, 0, 100, 0.9), At(500, 500, 50, 0.7)}, 0.3);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_DOUBLE_EQ(kept[0].score, 0.9);
  EXPECT_NEAR(kept[0].box_px.x, 0.6 * 10 / 1.5, 1e-12);
  EXPECT_NEAR(kept[0].keypoints_px[2].x, 4, 1e-12);
  EXPECT_NEAR(kept[0].box_px.width, 100, 1e-12);
  EXPECT_DOUBLE_EQ(kept[1].score, 0.7);
  EXPECT_DOUBLE_EQ(kept[1].box_px.x, 500);
  // Below the threshold of overlap, both stay.
  EXPECT_EQ(WeightedNonMaxSuppression({At(0, 0, 100, 0.9), At(70, 0, 100, 0.8)}, 0.3).size(), 2u);
}

// cam02's frame 10 on a square canvas, turned by `degrees` (anticlockwise)
// and scaled by `scale` about the canvas centre; returns the frame and the
// transform.
struct Turned {
  cv::Mat image;
  cv::Mat transform;
  cv::Point2d Map(cv::Point2d p) const {
    return {transform.at<double>(0, 0) * p.x + transform.at<double>(0, 1) * p.y +
                transform.at<double>(0, 2),
            transform.at<double>(1, 0) * p.x + transform.at<double>(1, 1) * p.y +
                transform.at<double>(1, 2)};
  }
};

Turned TurnedFrame(double degrees, double scale, int canvas) {
  cv::VideoCapture in((kData / "videos/cam02.mp4").string());
  cv::Mat frame;
  for (int i = 0; i <= 10; ++i) in >> frame;
  Turned t;
  t.transform = cv::getRotationMatrix2D(cv::Point2f(static_cast<float>((frame.cols - 1) / 2.0),
                                                    static_cast<float>((frame.rows - 1) / 2.0)),
                                        degrees, scale);
  t.transform.at<double>(0, 2) += (canvas - frame.cols) / 2.0;
  t.transform.at<double>(1, 2) += (canvas - frame.rows) / 2.0;
  cv::warpAffine(frame, t.image, t.transform, {canvas, canvas}, cv::INTER_AREA, cv::BORDER_CONSTANT,
                 cv::Scalar(70, 80, 90));
  return t;
}

class DetectorOnRealFootage : public testing::TestWithParam<double> {};

// At any turn, the detector finds the person with the hip centre within 8 %
// of their height (measured: 4-7 %) and the body axis within 10 degrees
// (measured: under 5), so that a fresh search needs no guess of the turn.
TEST_P(DetectorOnRealFootage, FindsTheHipAndTheBodyAxisAtAnyTurn) {
  const double degrees = GetParam();
  const Reference ref = ReadReference("cam02");
  const auto& p = ref.at(10);
  const cv::Point2d hip = 0.5 * (p.at("RHip") + p.at("LHip"));
  const cv::Point2d head = p.at("Head"), ankle = 0.5 * (p.at("RAnkle") + p.at("LAnkle"));
  const double height = cv::norm(head - ankle);
  const Turned t = TurnedFrame(degrees, 1.0, 2000);
  PersonDetector detector({});
  const auto found = detector.Detect(t.image, PersonDetector::WholeFrame(t.image), 0.5);
  ASSERT_FALSE(found.empty());
  EXPECT_GT(found[0].score, 0.8);
  EXPECT_LT(cv::norm(found[0].keypoints_px[0] - t.Map(hip)), 0.08 * height);
  // Up in the source, turned anticlockwise on screen by `degrees`: our
  // rotation (toward +x positive) is minus that, plus the person's own lean.
  const cv::Point2d up = t.Map(head) - t.Map(hip);
  const double want = std::atan2(up.x, -up.y);
  const double got = found[0].Roi(1.25).rotation_rad;
  EXPECT_LT(std::abs(std::remainder(got - want, 2 * CV_PI)), 10 * CV_PI / 180);
}

INSTANTIATE_TEST_SUITE_P(Turns, DetectorOnRealFootage, testing::Values(0.0, 90.0, 180.0, 250.0));

// A person 100 px tall in a 1280-px-wide picture is too small for the
// detector's 224-px input when the whole picture is letterboxed into it, and
// found in a window three times their height around them.
TEST(DetectorOnRealFootage, ASmallPersonIsFoundInAWindowAroundThem) {
  const Reference ref = ReadReference("cam02");
  const auto& p = ref.at(10);
  const double height = cv::norm(p.at("Head") - 0.5 * (p.at("RAnkle") + p.at("LAnkle")));
  const double scale = 100 / height;
  const Turned t = TurnedFrame(0, scale, 1280);
  const cv::Point2d hip = t.Map(0.5 * (p.at("RHip") + p.at("LHip")));
  PersonDetector detector({});
  EXPECT_TRUE(detector.Detect(t.image, PersonDetector::WholeFrame(t.image), 0.5).empty());
  const auto found = detector.Detect(t.image, {hip.x - 150, hip.y - 150, 300, 300}, 0.5);
  ASSERT_FALSE(found.empty());
  // The detector's hip is a crop centre (measured: 12 % of height off here);
  // the landmark model on that crop measures the joints.
  EXPECT_LT(cv::norm(found[0].keypoints_px[0] - hip), 0.15 * 100);
}

TEST(DetectorBadInput, MissingOrCorruptModelIsANamedError) {
  const auto empty = TempDir("no_detector");
  std::string message = ErrorOf([&] { PersonDetector d(empty); });
  EXPECT_NE(message.find("pose_detection.tflite"), std::string::npos) << message;
  EXPECT_NE(message.find("scripts/setup"), std::string::npos) << message;
  {
    std::ifstream in(PersonDetectorPath({}), std::ios::binary);
    ASSERT_TRUE(in.good()) << "run scripts/setup: the person detector is missing";
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream out(empty / "pose_detection.tflite", std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  message = ErrorOf([&] { PersonDetector d(empty); });
  EXPECT_NE(message.find("corrupt or truncated"), std::string::npos) << message;
  // A landmark model where the detector should be: the wrong model, named.
  std::filesystem::copy_file(PoseModelPath(FullModel()), empty / "pose_detection.tflite",
                             std::filesystem::copy_options::overwrite_existing);
  message = ErrorOf([&] { PersonDetector d(empty); });
  EXPECT_NE(message.find("not the BlazePose person detector"), std::string::npos) << message;
}

}  // namespace
}  // namespace divelab::digitize
