#include "capture/board_line.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/config.h"
#include "core/error.h"
#include "core/numeric.h"

namespace divelab::capture {

void BoardLineOptions::Check() const {
  if (!(near_m > 0 && far_m > near_m && far_m <= 3))
    throw ConfigError("must satisfy 0 < near_m < far_m <= 3 m",
                      {.key = "calibration.board_line.near_m"});
  if (columns < 3 || columns > 50)
    throw ConfigError("must be in [3, 50]", {.key = "calibration.board_line.columns"});
  if (!(search_down_m > 0 && search_down_m <= 2))
    throw ConfigError("must be in (0, 2] m", {.key = "calibration.board_line.search_down_m"});
  if (!(search_up_m > 0 && search_up_m <= 1))
    throw ConfigError("must be in (0, 1] m", {.key = "calibration.board_line.search_up_m"});
  if (!(strip_half_height_m >= 0.03 && strip_half_height_m <= 0.5))
    throw ConfigError("must be in [0.03, 0.5] m",
                      {.key = "calibration.board_line.strip_half_height_m"});
  if (!(min_score > 0 && min_score < 1))
    throw ConfigError("must be in (0, 1)", {.key = "calibration.board_line.min_score"});
  if (min_columns < 2 || min_columns > columns)
    throw ConfigError("must be in [2, calibration.board_line.columns]",
                      {.key = "calibration.board_line.min_columns"});
}

BoardLineOptions ReadBoardLineOptions(const ConfigSection& root) {
  const ConfigSection s = root.Section("calibration").Section("board_line");
  BoardLineOptions o;
  o.enabled = s.GetBool("enabled", o.enabled);
  o.near_m = s.GetDouble("near_m", o.near_m);
  o.far_m = s.GetDouble("far_m", o.far_m);
  o.columns = s.GetInt("columns", o.columns);
  o.search_down_m = s.GetDouble("search_down_m", o.search_down_m);
  o.search_up_m = s.GetDouble("search_up_m", o.search_up_m);
  o.strip_half_height_m = s.GetDouble("strip_half_height_m", o.strip_half_height_m);
  o.min_score = s.GetDouble("min_score", o.min_score);
  o.min_columns = s.GetInt("min_columns", o.min_columns);
  o.Check();
  return o;
}

namespace {

// The least-squares line y = intercept + slope x through `points`; none
// when their x do not spread.
struct Line {
  double intercept = 0, slope = 0;
};
std::optional<Line> FitLine(const std::vector<cv::Point2d>& points) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(points.size());
  for (const auto& p : points) sx += p.x, sy += p.y, sxx += p.x * p.x, sxy += p.x * p.y;
  const double det = n * sxx - sx * sx;
  if (!(std::abs(det) > 1e-12)) return std::nullopt;
  const double slope = (n * sxy - sx * sy) / det;
  return Line{(sy - slope * sx) / n, slope};
}

// The grey strip 3 px wide centred on column x from row y0 to y1, clipped
// to the picture (empty when the column leaves it), and its top row.
struct GreyStrip {
  cv::Mat pixels;
  int top = 0;
};
// Only the strips are made grey: the whole picture's conversion would be
// most of the work (a 1280x720 frame's takes a millisecond).
GreyStrip Strip(const cv::Mat& image, double x, double y0, double y1) {
  const int cx = static_cast<int>(std::lround(x));
  const int top = std::max(0, static_cast<int>(std::floor(y0)));
  const int bottom = std::min(image.rows - 1, static_cast<int>(std::ceil(y1)));
  if (cx - 1 < 0 || cx + 1 >= image.cols || bottom <= top) return {};
  const cv::Mat roi = image(cv::Rect(cx - 1, top, 3, bottom - top + 1));
  GreyStrip s{{}, top};
  if (roi.channels() == 3)
    cv::cvtColor(roi, s.pixels, cv::COLOR_BGR2GRAY);
  else
    s.pixels = roi.clone();
  return s;
}

}  // namespace

std::vector<BoardLineSample> TrackBoardLine(const std::filesystem::path& video,
                                            const VideoOptions& video_options,
                                            const CalibrationResult& calibration,
                                            const BoardLineOptions& o) {
  o.Check();
  VideoSource source(video, video_options);
  const double m_per_px = calibration.scale_m_per_px;
  if (!(m_per_px > 0)) throw InternalError("board line without a scale");
  // The columns' rest positions along the board (metres behind the tip).
  std::vector<double> behind;
  for (int j = 0; j < o.columns; ++j)
    behind.push_back(o.near_m + (o.far_m - o.near_m) * j / (o.columns - 1));
  // The tip at rest is the plane's origin and the board lies at x < 0.
  const double half = o.strip_half_height_m / m_per_px;
  const double down = o.search_down_m / m_per_px, up = o.search_up_m / m_per_px;
  std::vector<cv::Mat> strips;  // the first frame's, one per column
  std::vector<double> inside;   // the board's rest row within its strip
  std::vector<BoardLineSample> out;
  while (auto frame = source.Next()) {
    const cv::Mat& image = frame->image;
    BoardLineSample s;
    s.frame = frame->index;
    s.time_s = frame->time_s;
    // A moving camera's frame that its calibration does not map has no tip.
    const auto to_pixel = [&](double behind_m) {
      return calibration.PlaneToPixel({-behind_m, 0}, frame->index);
    };
    if (!to_pixel(0)) {
      out.push_back(s);
      continue;
    }
    if (strips.empty()) {
      // The first frame: the board at rest, the tip at the origin.
      for (const double d : behind) {
        const cv::Point2d p = *to_pixel(d);
        // A strip cut by the picture's edge would hold the board off its
        // centre: such a column is not used.
        const GreyStrip strip = Strip(image, p.x, p.y - half, p.y + half);
        const bool whole = strip.pixels.rows == static_cast<int>(std::ceil(p.y + half)) -
                                                    static_cast<int>(std::floor(p.y - half)) + 1;
        strips.push_back(whole ? strip.pixels : cv::Mat());
        inside.push_back(p.y - strip.top);
      }
      s.found = true;
      s.columns = o.columns;
      out.push_back(s);
      continue;
    }
    // Each column: its strip searched for from `up` above the board's rest
    // row to `down` below it, in this frame's picture.
    std::vector<cv::Point2d> points;  // metres
    std::vector<double> along;        // the column's rest distance behind the tip
    for (size_t j = 0; j < behind.size(); ++j) {
      if (strips[j].empty()) continue;
      const cv::Point2d rest = *to_pixel(behind[j]);
      const GreyStrip search = Strip(image, rest.x, rest.y - half - up, rest.y + half + down);
      const cv::Mat& region = search.pixels;
      if (region.empty() || region.rows <= strips[j].rows) continue;
      cv::Mat score;
      cv::matchTemplate(region, strips[j], score, cv::TM_CCOEFF_NORMED);
      double best = 0;
      cv::Point at;
      cv::minMaxLoc(score, nullptr, &best, nullptr, &at);
      if (!(best >= o.min_score)) continue;
      // The peak to a fraction of a pixel: a parabola through it and its
      // neighbours.
      double offset = at.y;
      if (at.y > 0 && at.y + 1 < score.rows) {
        const double a = score.at<float>(at.y - 1, 0), b = score.at<float>(at.y, 0),
                     c = score.at<float>(at.y + 1, 0);
        const double curve = a - 2 * b + c;
        if (curve < 0) offset += 0.5 * (a - c) / curve;
      }
      const double row = search.top + offset + inside[j];
      points.push_back(
          calibration.PixelToPlane({static_cast<double>(std::lround(rest.x)), row}, frame->index));
      along.push_back(behind[j]);
    }
    if (static_cast<int>(points.size()) >= o.min_columns) {
      // The straight end, robustly: Theil-Sen's line (the median of the
      // pairwise slopes; a heel over the nearest column matches 0.4 m off
      // and would pull a least-squares line far enough to keep itself), the
      // columns within 3 robust sds (at least 2 px) of it kept, and a
      // least-squares line through those.
      std::vector<double> slopes, intercepts;
      for (size_t p = 0; p < points.size(); ++p)
        for (size_t q = p + 1; q < points.size(); ++q)
          if (std::abs(points[q].x - points[p].x) > 1e-9)
            slopes.push_back((points[q].y - points[p].y) / (points[q].x - points[p].x));
      const double b0 = slopes.empty() ? 0.0 : Median(slopes);
      for (const auto& p : points) intercepts.push_back(p.y - b0 * p.x);
      const double a0 = Median(intercepts);
      std::vector<double> off;
      for (const auto& p : points) off.push_back(std::abs(p.y - (a0 + b0 * p.x)));
      const double spread = std::max(2 * m_per_px, 3 * 1.4826 * Median(off));
      std::vector<cv::Point2d> kept;
      std::vector<double> kept_along;
      for (size_t p = 0; p < points.size(); ++p) {
        if (off[p] > spread) continue;
        kept.push_back(points[p]);
        kept_along.push_back(along[p]);
      }
      if (static_cast<int>(kept.size()) >= o.min_columns) {
        const std::optional<Line> fit = FitLine(kept);
        const double b = fit ? fit->slope : b0;
        const double n = static_cast<double>(kept.size());
        double a = 0;
        for (const auto& p : kept) a += (p.y - b * p.x) / n;
        double sum = 0;
        for (const auto& p : kept) sum += std::pow(p.y - (a + b * p.x), 2) / (1 + b * b);
        // The tip: the nearest column's point carried along the line by its
        // rest distance (the board does not stretch).
        const size_t nearest = static_cast<size_t>(
            std::min_element(kept_along.begin(), kept_along.end()) - kept_along.begin());
        const cv::Point2d u = cv::Point2d(1, b) * (1 / std::sqrt(1 + b * b));
        const cv::Point2d on(kept[nearest].x, a + b * kept[nearest].x);
        s.tip_m = on + kept_along[nearest] * u;
        // A cantilever loaded near its end is not quite straight over the
        // columns: s behind the tip it is down by w (1 - 1.5 s/L + 0.5
        // (s/L)^3), L its free length, and a line through the columns meets
        // the end short by the line's end through the cubic term (2 % of the
        // depression over 0.3..0.9 m of a 2 m board, 0.6 % of a 3 m one).
        if (o.free_length_m > 0) {
          std::vector<cv::Point2d> cubic;
          for (const double d : kept_along)
            cubic.emplace_back(-d, 0.5 * std::pow(d / o.free_length_m, 3));
          if (const auto short_by = FitLine(cubic)) s.tip_m.y = a / (1 + short_by->intercept);
        }
        s.found = true;
        s.columns = static_cast<int>(kept.size());
        s.rms_m = std::sqrt(sum / n);
      }
    }
    out.push_back(s);
  }
  if (out.empty())
    throw Error("no frame of the video could be read to follow the board",
                {.file = video.string()});
  return out;
}

}  // namespace divelab::capture
