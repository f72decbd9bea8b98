#include "capture/board_tag_follower.h"

#include <fmt/format.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.h"

namespace divelab::capture {

void BoardTagFollowOptions::Check() const {
  if (!(min_correlation > 0 && min_correlation < 1)) {
    throw ConfigError(fmt::format("must be in (0, 1), got {}", min_correlation),
                      {.key = "calibration.board_follow.min_correlation"});
  }
  if (max_frames < 1 || max_frames > 1000) {
    throw ConfigError(fmt::format("must be 1..1000, got {}", max_frames),
                      {.key = "calibration.board_follow.max_frames"});
  }
  if (!(max_turn_deg >= 0 && max_turn_deg <= 30)) {
    throw ConfigError(fmt::format("must be in [0, 30] deg, got {}", max_turn_deg),
                      {.key = "calibration.board_follow.max_turn_deg"});
  }
}

namespace {

cv::Mat Grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

double EdgePx(const TagDetection& t) {
  double side = 0;
  for (size_t k = 0; k < 4; ++k)
    side = std::max(side, cv::norm(t.corners[k] - t.corners[(k + 1) % 4]));
  return side;
}

// The vertex of the parabola through (-1, a), (0, b), (1, c): an offset in (-1, 1).
double ParabolaPeak(double a, double b, double c) {
  const double d = a - 2 * b + c;
  return d < 0 ? std::clamp(0.5 * (a - c) / d, -1.0, 1.0) : 0.0;
}

// A correlation map's peak between its samples: where (sub-pixel) and how
// high. The turns are told apart by this height: at the whole-pixel peak a
// half-pixel misplacement costs more correlation than a degree of turn.
struct Peak {
  cv::Point2d at;
  double score = -1;
};
Peak PeakOf(const cv::Mat& m) {
  cv::Point i;
  double b;
  cv::minMaxLoc(m, nullptr, &b, nullptr, &i);
  Peak p{cv::Point2d(i), b};
  auto refine = [&](double a, double c, double& at) {
    const double off = ParabolaPeak(a, b, c);
    at += off;
    p.score += 0.25 * (c - a) * off;  // the parabola's rise to its vertex
  };
  if (i.x > 0 && i.x + 1 < m.cols)
    refine(m.at<float>(i.y, i.x - 1), m.at<float>(i.y, i.x + 1), p.at.x);
  if (i.y > 0 && i.y + 1 < m.rows)
    refine(m.at<float>(i.y - 1, i.x), m.at<float>(i.y + 1, i.x), p.at.y);
  return p;
}

}  // namespace

void BoardTagFollower::Decoded(const cv::Mat& image, long frame, const TagDetection& tag) {
  // The template holds the black square and the white ring around it, which
  // gives its edges contrast; the reference patch is wider, so that turning
  // it leaves no empty corners in the template.
  half_side_px_ = std::max(4.0, 0.65 * EdgePx(tag));
  const int r = static_cast<int>(std::ceil(1.5 * half_side_px_)) + 2;
  // Only the patch's neighbourhood is turned grey: the whole frame's
  // conversion, every frame, was most of the calibration's time.
  const cv::Rect around =
      cv::Rect(static_cast<int>(std::floor(tag.centre.x)) - r - 2,
               static_cast<int>(std::floor(tag.centre.y)) - r - 2, 2 * r + 6, 2 * r + 6) &
      cv::Rect(0, 0, image.cols, image.rows);
  const cv::Mat grey = Grey(image(around));
  cv::getRectSubPix(grey, {2 * r + 1, 2 * r + 1},
                    cv::Point2f(tag.centre - cv::Point2d(around.x, around.y)), reference_, CV_32F);
  reference_centre_ = {static_cast<double>(r), static_cast<double>(r)};
  last_ = tag;
  last_frame_ = frame;
  search_centre_ = tag.centre;
}

std::optional<TagDetection> BoardTagFollower::Find(const cv::Mat& image, long frame) {
  if (!o_.enabled || last_frame_ < 0 || frame - last_frame_ > o_.max_frames) return std::nullopt;
  const int h = static_cast<int>(std::round(half_side_px_));
  // Around where the tag was last seen, followed or decoded: the tip moves at
  // most a few m/s, a few pixels per frame.
  const int margin = 2 * h + 20;
  const cv::Rect window = cv::Rect(static_cast<int>(search_centre_.x) - h - margin,
                                   static_cast<int>(search_centre_.y) - h - margin,
                                   2 * (h + margin) + 1, 2 * (h + margin) + 1) &
                          cv::Rect(0, 0, image.cols, image.rows);
  if (window.width <= 2 * h + 2 || window.height <= 2 * h + 2) return std::nullopt;
  cv::Mat search;  // the window only, grey (as in Decoded)
  Grey(image(window)).convertTo(search, CV_32F);
  const int c = static_cast<int>(reference_centre_.x);
  const cv::Rect whole(c - h, c - h, 2 * h + 1, 2 * h + 1);
  // The whole template and its halves: the half a heel does not cover
  // matches as well as the whole tag would.
  const std::array<cv::Rect, 5> parts = {
      cv::Rect(0, 0, whole.width, whole.height), cv::Rect(0, 0, whole.width, h + 1),
      cv::Rect(0, h, whole.width, h + 1), cv::Rect(0, 0, h + 1, whole.height),
      cv::Rect(h, 0, h + 1, whole.height)};
  struct Best {
    double score = -1, turn_deg = 0;
    cv::Point2d at;
    int part = 0;
  } best;
  const int turns = o_.turn_step_deg > 0 ? static_cast<int>(o_.max_turn_deg / o_.turn_step_deg) : 0;
  auto templ = [&](double turn_deg) {
    const cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(reference_centre_), turn_deg, 1.0);
    cv::Mat turned;
    cv::warpAffine(reference_, turned, m, reference_.size(), cv::INTER_LINEAR);
    return cv::Mat(turned(whole));
  };
  for (int i = -turns; i <= turns; ++i) {
    const double turn = i * o_.turn_step_deg;
    const cv::Mat t = templ(turn);
    for (size_t p = 0; p < parts.size(); ++p) {
      cv::Mat map;
      cv::matchTemplate(search, t(parts[p]), map, cv::TM_CCOEFF_NORMED);
      const Peak peak = PeakOf(map);
      if (peak.score > best.score) best = {peak.score, turn, peak.at, static_cast<int>(p)};
    }
  }
  if (best.score < o_.min_correlation) return std::nullopt;
  // The turn, finer: halving steps about the best on the grid.
  const cv::Rect& part = parts[static_cast<size_t>(best.part)];
  auto match = [&](double turn_deg) {
    cv::Mat map;
    cv::matchTemplate(search, templ(turn_deg)(part), map, cv::TM_CCOEFF_NORMED);
    const Peak peak = PeakOf(map);
    return Best{peak.score, turn_deg, peak.at, best.part};
  };
  for (double step = 0.5 * o_.turn_step_deg; turns > 0 && step >= 0.1; step *= 0.5) {
    for (double turn : {best.turn_deg - step, best.turn_deg + step}) {
      if (std::abs(turn) > o_.max_turn_deg) continue;
      const Best b = match(turn);
      if (b.score > best.score) best = b;
    }
  }
  const cv::Point2d at = best.at;
  const double turn = best.turn_deg;
  // The part's top-left in the frame, back to the template's centre (the
  // tag's), and the decoded corners turned and moved with it.
  const cv::Point2d centre =
      cv::Point2d(window.x, window.y) + at - cv::Point2d(part.x, part.y) + cv::Point2d(h, h);
  const double a = turn * std::numbers::pi / 180.0, ca = std::cos(a), sa = std::sin(a);
  TagDetection found = last_;
  for (size_t k = 0; k < 4; ++k) {
    // getRotationMatrix2D's sense: [cos sin; -sin cos] in image coordinates.
    const cv::Point2d d = last_.corners[k] - last_.centre;
    found.corners[k] = centre + cv::Point2d(ca * d.x + sa * d.y, -sa * d.x + ca * d.y);
  }
  found.centre = centre;
  found.decision_margin = best.score;
  found.hamming = -1;
  search_centre_ = centre;
  return found;
}

}  // namespace divelab::capture
