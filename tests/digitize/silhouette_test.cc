// The silhouette fallback on a drawn clip: a coloured body crossing a
// textured background, filmed by a camera that pans, with the pose taken
// away in some frames. Its centroid must come back in the plane where the
// body is, through the camera's motion.
#include "digitize/silhouette.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "core/error.h"
#include "digitize/median_background.h"

namespace divelab::digitize {
namespace silhouette_unit_test {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 40, kWidth = 320, kHeight = 240;
constexpr double kMetresPerPx = 0.01;

// The body's centre in the background's (canvas) pixels in frame k: a
// throw across the picture.
cv::Point2d BodyCentre(int k) { return {90.0 + 4.0 * k, 70.0 + 0.12 * (k - 20) * (k - 20)}; }
// How far the camera has panned in frame k (px of the canvas).
double Pan(int k, bool panning) { return panning ? 1.5 * k : 0.0; }

// Canvas pixel -> plane metres (y up).
cv::Point2d Plane(cv::Point2d canvas) {
  return {canvas.x * kMetresPerPx, -canvas.y * kMetresPerPx};
}

struct Clip {
  fs::path video;
  capture::CalibrationResult calibration;
  LandmarkTrack track;
};

Clip Draw(bool panning, const std::string& name) {
  Clip c;
  c.video =
      fs::temp_directory_path() / fmt::format("divelab_silhouette_{}_{}.avi", name, ::getpid());
  cv::Mat canvas(kHeight, kWidth + 80, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(canvas, cv::RNG::UNIFORM, cv::Scalar::all(40), cv::Scalar::all(200));
  cv::GaussianBlur(canvas, canvas, {0, 0}, 3);  // texture a real wall or water has, not pixel noise
  cv::VideoWriter writer(c.video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                         {kWidth, kHeight});
  writer.set(cv::VIDEOWRITER_PROP_QUALITY, 95);
  c.calibration.moving_camera = panning;
  c.calibration.image_size = {kWidth, kHeight};
  const cv::Matx33d to_plane(kMetresPerPx, 0, 0, 0, -kMetresPerPx, 0, 0, 0, 1);
  c.calibration.pixel_to_plane = to_plane;
  c.calibration.plane_to_pixel = to_plane.inv();
  c.track.source = name;
  c.track.pose.assign(kFrames, PoseStatus::kSeen);
  for (int l = 0; l < kLandmarkCount; ++l) {
    c.track.x_m[l].assign(kFrames, NAN);
    c.track.y_m[l].assign(kFrames, NAN);
    c.track.confidence[l].assign(kFrames, 0.9);
  }
  for (int k = 0; k < kFrames; ++k) {
    cv::Mat world = canvas.clone();
    const cv::Point2d centre = BodyCentre(k);
    // A body 60 px long turning as it flies, in a colour the texture has not.
    const double turn = 9.0 * k;
    cv::ellipse(world, cv::RotatedRect(centre, {18, 60}, static_cast<float>(turn)),
                cv::Scalar(30, 220, 250), cv::FILLED, cv::LINE_AA);
    const double pan = Pan(k, panning);
    cv::Mat frame;
    const cv::Matx23d shift(1, 0, -pan, 0, 1, 0);
    cv::warpAffine(world, frame, cv::Mat(shift), {kWidth, kHeight}, cv::INTER_LINEAR);
    writer.write(frame);
    const cv::Matx33d frame_to_canvas(1, 0, pan, 0, 1, 0, 0, 0, 1);
    c.calibration.frames.push_back({k, k / 25.0, 0, true, to_plane * frame_to_canvas});
    c.track.time_s.push_back(k / 25.0);
    c.track.frame.push_back(k);
    // The landmarks round the body's outline (their box's centre is the body's).
    const double a = turn * M_PI / 180;
    for (int l = 0; l < kLandmarkCount; ++l) {
      const double s = l * 2 * M_PI / kLandmarkCount;
      const cv::Point2d local(9 * std::cos(s), 30 * std::sin(s));
      const cv::Point2d p(centre.x + local.x * std::cos(a) - local.y * std::sin(a),
                          centre.y + local.x * std::sin(a) + local.y * std::cos(a));
      const cv::Point2d m = Plane(p);
      c.track.x_m[l][static_cast<size_t>(k)] = m.x;
      c.track.y_m[l][static_cast<size_t>(k)] = m.y;
    }
  }
  return c;
}

void Lose(LandmarkTrack& track, int from, int to) {
  for (int k = from; k <= to; ++k) {
    track.pose[static_cast<size_t>(k)] = PoseStatus::kLost;
    for (int l = 0; l < kLandmarkCount; ++l) {
      track.x_m[l][static_cast<size_t>(k)] = track.y_m[l][static_cast<size_t>(k)] = NAN;
      track.confidence[l][static_cast<size_t>(k)] = 0;
    }
  }
}

class Silhouette : public ::testing::TestWithParam<bool> {};

TEST_P(Silhouette, ALostFramesCentroidIsWhereTheBodyIsThroughTheCamerasPan) {
  Clip c = Draw(GetParam(), GetParam() ? "panning" : "still");
  Lose(c.track, 18, 22);
  const SilhouetteReport report =
      MeasureSilhouettes(c.video, {}, SilhouetteOptions{}, c.calibration, c.track);
  fs::remove(c.video);
  EXPECT_EQ(report.lost_frames, (std::vector<long>{18, 19, 20, 21, 22}));
  EXPECT_TRUE(report.missed_frames.empty());
  // The seen frames within 0.3 s (7 frames at 25 fps) either side.
  EXPECT_EQ(report.reference_frames.size(), 14u);
  ASSERT_TRUE(c.track.has_silhouette());
  for (int k = 11; k <= 29; ++k) {
    const cv::Point2d truth = Plane(BodyCentre(k));
    // An ellipse's centroid is its centre; the antialiased edge and the
    // JPEG's ringing move it by a fraction of a pixel (0.5 px = 5 mm).
    EXPECT_NEAR(c.track.silhouette_x_m[static_cast<size_t>(k)], truth.x, 0.5 * kMetresPerPx)
        << "frame " << k;
    EXPECT_NEAR(c.track.silhouette_y_m[static_cast<size_t>(k)], truth.y, 0.5 * kMetresPerPx)
        << "frame " << k;
  }
  // Frames neither lost nor beside a lost one are not measured.
  EXPECT_TRUE(std::isnan(c.track.silhouette_x_m[2]));
}

INSTANTIATE_TEST_SUITE_P(Camera, Silhouette, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "Panning" : "Still"; });

TEST(SilhouetteFallback, NothingLostMeansNoSilhouette) {
  Clip c = Draw(false, "nothing_lost");
  const SilhouetteReport report =
      MeasureSilhouettes(c.video, {}, SilhouetteOptions{}, c.calibration, c.track);
  fs::remove(c.video);
  EXPECT_FALSE(c.track.has_silhouette());
  EXPECT_TRUE(report.lost_frames.empty());
}

TEST(SilhouetteFallback, ABodyEnteringTheWaterIsNotMeasured) {
  Clip c = Draw(false, "water");
  Lose(c.track, 18, 22);
  SilhouetteOptions o;
  // The water just below the body's lowest point in the lost frames: within
  // half its length.
  o.water_y_m = Plane(BodyCentre(20)).y - 0.2;
  const SilhouetteReport report = MeasureSilhouettes(c.video, {}, o, c.calibration, c.track);
  fs::remove(c.video);
  EXPECT_TRUE(report.lost_frames.empty());
  EXPECT_FALSE(c.track.has_silhouette());
}

TEST(SilhouetteFallback, BadOptionsNameTheirKey) {
  SilhouetteOptions o;
  o.background_frames = 2;
  try {
    o.Check();
    FAIL() << "two background frames accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "digitize.silhouette.background_frames");
  }
  o = {};
  o.min_difference = 0;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.reference_window_s = 0;
  EXPECT_THROW(o.Check(), Error);
}

TEST(MedianBackground, APixelSeenByTooFewPicturesIsLeftOut) {
  std::vector<cv::Mat> pictures, masks;
  for (int v : {10, 200, 30, 20, 250}) {
    pictures.emplace_back(2, 2, CV_8UC3, cv::Scalar::all(v));
    masks.emplace_back(2, 2, CV_8U, cv::Scalar(255));
  }
  // Pixel (0, 0) seen only by the first two pictures.
  for (size_t i = 2; i < masks.size(); ++i) masks[i].at<uchar>(0, 0) = 0;
  cv::Mat seen;
  const cv::Mat median = PerPixelMedian(pictures, masks, 3, &seen);
  EXPECT_EQ(seen.at<uchar>(0, 0), 0);
  EXPECT_EQ(seen.at<uchar>(1, 1), 255);
  // Of 10, 200, 30, 20, 250 the median is 30: a diver passing in two of five is not in it.
  EXPECT_EQ(median.at<cv::Vec3b>(1, 1)[0], 30);
  EXPECT_EQ(median.at<cv::Vec3b>(1, 1)[2], 30);
}

}  // namespace
}  // namespace silhouette_unit_test
}  // namespace divelab::digitize
