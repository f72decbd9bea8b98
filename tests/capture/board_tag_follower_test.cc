#include "capture/board_tag_follower.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <numbers>

#include "capture/apriltag.h"
#include "core/error.h"

namespace divelab::capture {
namespace {

constexpr int kWidth = 320, kHeight = 240, kUp = 4;  // drawn 4x finer, then averaged down
constexpr double kCellPx = 5.0;

// A frame with tag 20 of tag36h11 centred at `centre` (px), turned by
// `turn_deg` (getRotationMatrix2D's sense), on a mid-grey wall; `heel`
// draws a dark disc over the tag's top-left corner, as a diver's heel.
cv::Mat Frame(const TagFamily& family, cv::Point2d centre, double turn_deg, bool heel,
              bool cover_all = false) {
  const cv::Mat pattern = family.Pattern(20);
  cv::Mat fine(kHeight * kUp, kWidth * kUp, CV_8U, cv::Scalar(128));
  const double cells = pattern.cols, scale = kCellPx * kUp;
  // Each cell a square of `scale` fine pixels about the centre, turned.
  const double a = turn_deg * std::numbers::pi / 180.0;
  const cv::Point2d c = centre * kUp;
  for (int r = 0; r < pattern.rows; ++r) {
    for (int q = 0; q < pattern.cols; ++q) {
      std::array<cv::Point, 4> quad;
      const double u0 = (q - cells / 2) * scale, v0 = (r - cells / 2) * scale;
      const std::array<cv::Point2d, 4> local = {
          cv::Point2d(u0, v0), {u0 + scale, v0}, {u0 + scale, v0 + scale}, {u0, v0 + scale}};
      for (size_t k = 0; k < 4; ++k) {
        const cv::Point2d p = local[k];
        // [cos sin; -sin cos], as getRotationMatrix2D.
        const cv::Point2d t(std::cos(a) * p.x + std::sin(a) * p.y,
                            -std::sin(a) * p.x + std::cos(a) * p.y);
        quad[k] = cv::Point(static_cast<int>(std::lround(c.x + t.x)),
                            static_cast<int>(std::lround(c.y + t.y)));
      }
      cv::fillConvexPoly(fine, quad.data(), 4, cv::Scalar(pattern.at<uint8_t>(r, q)));
    }
  }
  if (heel || cover_all) {
    const double reach = cells / 2 * scale;
    const cv::Point2d corner = cover_all ? c : c + cv::Point2d(-reach, -reach) * 0.8;
    cv::circle(fine, cv::Point(static_cast<int>(corner.x), static_cast<int>(corner.y)),
               static_cast<int>(cover_all ? 1.6 * reach : 0.55 * reach), cv::Scalar(60),
               cv::FILLED);
  }
  cv::Mat frame;
  cv::resize(fine, frame, {kWidth, kHeight}, 0, 0, cv::INTER_AREA);
  return frame;
}

struct Moved {
  cv::Point2d centre;
  std::array<cv::Point2d, 4> corners;
};

// Where a decoded tag's corners go when the tag moves to `centre` and turns
// by `turn_deg` from the decoded pose.
Moved MovedTag(const TagDetection& d, cv::Point2d centre, double turn_deg) {
  const double a = turn_deg * std::numbers::pi / 180.0;
  Moved m{centre, {}};
  for (size_t k = 0; k < 4; ++k) {
    const cv::Point2d p = d.corners[k] - d.centre;
    m.corners[k] = centre + cv::Point2d(std::cos(a) * p.x + std::sin(a) * p.y,
                                        -std::sin(a) * p.x + std::cos(a) * p.y);
  }
  return m;
}

class BoardTagFollowerTest : public ::testing::Test {
 protected:
  TagFamily family{"tag36h11"};
  TagDetector detector{family, DetectorOptions{}};
  const cv::Point2d start{150.3, 100.6};

  TagDetection DecodedAtStart() {
    const auto found = detector.Detect(Frame(family, start, 0.0, false));
    EXPECT_EQ(found.size(), 1u);
    return found.empty() ? TagDetection{} : found[0];
  }
};

// The board went down 14.3 px and turned 4 deg while a heel covered a
// corner: libapriltag decodes nothing, the follower puts every corner within
// 0.3 px of where the tag is (0.3 px is 2 mm at the scenes' 7 mm per pixel).
TEST_F(BoardTagFollowerTest, AHeelOverACornerLosesTheDecodingButNotTheTag) {
  const TagDetection decoded = DecodedAtStart();
  BoardTagFollower follower{BoardTagFollowOptions{}};
  follower.Decoded(Frame(family, start, 0.0, false), 10, decoded);
  // On its way down over three frames.
  const std::array<double, 3> drop = {4.1, 9.2, 14.3}, turn = {1.2, 2.7, 4.0};
  for (size_t i = 0; i < drop.size(); ++i) {
    const cv::Point2d centre = start + cv::Point2d(0.6 * static_cast<double>(i), drop[i]);
    const cv::Mat frame = Frame(family, centre, turn[i], true);
    EXPECT_TRUE(detector.Detect(frame).empty()) << "the heel should hide the tag from decoding";
    const auto found = follower.Find(frame, 11 + static_cast<long>(i));
    ASSERT_TRUE(found.has_value()) << i;
    // The decoded centre is the tag's as libapriltag saw it; the truth moves it.
    const Moved truth = MovedTag(decoded, decoded.centre + (centre - start), turn[i]);
    EXPECT_NEAR(found->centre.x, truth.centre.x, 0.3) << i;
    EXPECT_NEAR(found->centre.y, truth.centre.y, 0.3) << i;
    for (size_t k = 0; k < 4; ++k) {
      EXPECT_LT(cv::norm(found->corners[k] - truth.corners[k]), 0.5) << i << " corner " << k;
    }
    EXPECT_EQ(found->hamming, -1);
    EXPECT_GE(found->decision_margin, 0.9);
  }
}

TEST_F(BoardTagFollowerTest, ATagHiddenWholeOrLongAgoIsNotGuessed) {
  const TagDetection decoded = DecodedAtStart();
  BoardTagFollower follower{BoardTagFollowOptions{}};
  follower.Decoded(Frame(family, start, 0.0, false), 10, decoded);
  EXPECT_FALSE(follower.Find(Frame(family, start + cv::Point2d(0, 3), 0, false, true), 11));
  // Seen, but the appearance is from more than max_frames ago.
  EXPECT_FALSE(follower.Find(Frame(family, start, 0, true), 10 + 41));
  BoardTagFollower never{BoardTagFollowOptions{}};
  EXPECT_FALSE(never.Find(Frame(family, start, 0, true), 0));
  BoardTagFollower off{BoardTagFollowOptions{.enabled = false}};
  off.Decoded(Frame(family, start, 0.0, false), 10, decoded);
  EXPECT_FALSE(off.Find(Frame(family, start, 0, true), 11));
}

TEST(BoardTagFollowOptions, BadValuesNameTheirKey) {
  try {
    BoardTagFollowOptions{.min_correlation = 1.5}.Check();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("calibration.board_follow.min_correlation"),
              std::string::npos);
  }
  EXPECT_THROW(BoardTagFollowOptions{.max_frames = 0}.Check(), Error);
  EXPECT_THROW(BoardTagFollowOptions{.max_turn_deg = 45}.Check(), Error);
}

}  // namespace
}  // namespace divelab::capture
