// The board's end followed in the picture without a tag
// (capture/board_line.h): a drawn cantilever pressed 0.5 m deep with a foot
// standing on its end is followed to a fraction of a pixel, a foot over the
// nearest column does not pull the line, and the options name their keys.
#include "capture/board_line.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"

namespace divelab::capture {
namespace {
namespace board_line {  // (the unity build shares the file scope)

namespace fs = std::filesystem;

constexpr int kWidth = 640, kHeight = 360;
constexpr double kMetresPerPx = 0.005;
const cv::Point2d kTipPx(500, 200);    // at rest
constexpr double kFreeLength_m = 2.0;  // tip to fulcrum
constexpr int kFrames = 30;

// The tip's depression in frame k (m, down positive): a press 0.5 m deep
// from frame 5 to 25.
double Depression(int k) { return k < 5 || k > 25 ? 0.0 : 0.5 * std::sin(CV_PI * (k - 5) / 20.0); }

// A cantilever loaded at its end: s metres behind the tip it is down by
// w_tip (1 - 1.5 s/L + 0.5 (s/L)^3).
cv::Point2d BoardPx(double s, double w_tip) {
  const double u = s / kFreeLength_m;
  const double w = w_tip * (1 - 1.5 * u + 0.5 * u * u * u);
  return {kTipPx.x - s / kMetresPerPx, kTipPx.y + w / kMetresPerPx};
}

// The board (light, 9 px thick) on a textured wall, a dark foot on its last
// 0.25 m while it is pressed, and a heel over 0.3..0.4 m in `heel` frames.
fs::path Film(const std::string& name, bool heel) {
  const fs::path path =
      fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + ".avi");
  cv::VideoWriter out(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                      {kWidth, kHeight});
  cv::Mat wall(kHeight, kWidth, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(wall, cv::RNG::UNIFORM, cv::Scalar::all(60), cv::Scalar::all(150));
  cv::GaussianBlur(wall, wall, {0, 0}, 6);
  for (int k = 0; k < kFrames; ++k) {
    cv::Mat frame = wall.clone();
    const double w = Depression(k);
    std::vector<cv::Point> top, bottom;
    for (double s = 0; s <= kFreeLength_m; s += 0.02) {
      const cv::Point2d p = BoardPx(s, w);
      top.emplace_back(cvRound(p.x), cvRound(p.y));
      bottom.emplace_back(cvRound(p.x), cvRound(p.y + 9));
    }
    std::vector<cv::Point> outline(top.begin(), top.end());
    outline.insert(outline.end(), bottom.rbegin(), bottom.rend());
    cv::fillPoly(frame, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(235, 240, 240),
                 cv::LINE_AA);
    if (w > 0) {
      const cv::Point2d toe = BoardPx(0.02, w), back = BoardPx(heel ? 0.38 : 0.24, w);
      cv::rectangle(frame, cv::Point(cvRound(back.x), cvRound(back.y - 25)),
                    cv::Point(cvRound(toe.x), cvRound(toe.y)), cv::Scalar(40, 60, 120), cv::FILLED);
    }
    out.write(frame);
  }
  return path;
}

// The plane: x toward the water (the picture's right), y up, the tip at
// rest at the origin.
CalibrationResult Plane() {
  CalibrationResult c;
  c.image_size = {kWidth, kHeight};
  c.pixel_to_plane = cv::Matx33d(kMetresPerPx, 0, -kMetresPerPx * kTipPx.x, 0, -kMetresPerPx,
                                 kMetresPerPx * kTipPx.y, 0, 0, 1);
  c.plane_to_pixel = c.pixel_to_plane.inv();
  c.scale_m_per_px = kMetresPerPx;
  return c;
}

void ExpectFollowed(bool heel) {
  const fs::path video = Film(heel ? "board_line_heel" : "board_line", heel);
  BoardLineOptions options;
  options.free_length_m = kFreeLength_m;
  const auto track = TrackBoardLine(video, {}, Plane(), options);
  fs::remove(video);
  ASSERT_EQ(track.size(), static_cast<size_t>(kFrames));
  double worst = 0;
  for (int k = 0; k < kFrames; ++k) {
    ASSERT_TRUE(track[static_cast<size_t>(k)].found) << "frame " << k;
    worst = std::max(worst, std::abs(track[static_cast<size_t>(k)].tip_m.y + Depression(k)));
  }
  // A pixel: each column's strip is matched to a fraction of one, and the
  // line is carried 0.3 m to the end (the cantilever's curvature over the
  // columns, 2 % of the depression on this 2 m board, is allowed for).
  EXPECT_LT(worst, kMetresPerPx) << "m, the tip's worst error";
}

TEST(BoardLine, APressedBoardUnderAFootIsFollowedToItsEnd) { ExpectFollowed(false); }

TEST(BoardLine, AHeelOverTheNearestColumnDoesNotPullTheLine) { ExpectFollowed(true); }

TEST(BoardLine, OptionsNameTheirKeys) {
  BoardLineOptions o;
  o.far_m = 0.2;
  try {
    o.Check();
    FAIL() << "far_m below near_m accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("calibration.board_line.near_m"), std::string::npos);
  }
  o = {};
  o.min_columns = 9;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace board_line
}  // namespace
}  // namespace divelab::capture
