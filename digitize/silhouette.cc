#include "digitize/silhouette.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/error.h"
#include "core/numeric.h"
#include "digitize/median_background.h"

namespace divelab::digitize {

void SilhouetteOptions::Check() const {
  if (background_frames < 3)
    throw Error("must be >= 3", {.key = "digitize.silhouette.background_frames"},
                "a median needs at least three pictures; 15 is the default");
  if (!(min_difference > 0 && min_difference < 255))
    throw Error("must be in (0, 255)", {.key = "digitize.silhouette.min_difference"});
  if (!(reference_window_s > 0 && reference_window_s <= 2))
    throw Error("must be in (0, 2] s", {.key = "digitize.silhouette.reference_window_s"});
}

SilhouetteOptions ReadSilhouetteOptions(const ConfigSection& root) {
  const ConfigSection s = root.Section("digitize").Section("silhouette");
  SilhouetteOptions o;
  o.enabled = s.GetBool("enabled", o.enabled);
  o.background_frames = s.GetInt("background_frames", o.background_frames);
  o.min_difference = s.GetDouble("min_difference", o.min_difference);
  o.reference_window_s = s.GetDouble("reference_window_s", o.reference_window_s);
  o.Check();
  return o;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Box {
  double min_x = INFINITY, max_x = -INFINITY, min_y = INFINITY, max_y = -INFINITY;
  int count = 0;
  cv::Point2d centre() const { return {(min_x + max_x) / 2, (min_y + max_y) / 2}; }
  double diagonal() const { return std::hypot(max_x - min_x, max_y - min_y); }
};

// The box round the landmarks seen in sample k (m).
Box LandmarkBox(const LandmarkTrack& t, size_t k) {
  Box b;
  if (t.lost(k)) return b;
  for (int l = 0; l < kLandmarkCount; ++l) {
    const double x = t.x_m[l][k], y = t.y_m[l][k];
    if (!std::isfinite(x) || !std::isfinite(y) || !(t.confidence[l][k] > 0)) continue;
    b.min_x = std::min(b.min_x, x);
    b.max_x = std::max(b.max_x, x);
    b.min_y = std::min(b.min_y, y);
    b.max_y = std::max(b.max_y, y);
    ++b.count;
  }
  return b;
}

// One frame to measure: where the diver should be, the window round it.
struct Target {
  size_t k = 0;
  bool lost = false;
  cv::Point2d centre_m;
  cv::Rect window_px;     // in the frame's own picture
  cv::Mat picture;        // the window's pixels
  double body_px = 0;     // the body's length in the picture
  double work_scale = 1;  // the worked window's size over the picture's
};

constexpr double kWorkPx = 120;

// A frame's undistorted pixels -> plane metres, or none where the
// calibration does not map the frame.
std::optional<cv::Matx33d> FrameToPlane(const capture::CalibrationResult& c, long frame) {
  if (!c.moving_camera) return c.pixel_to_plane;
  const auto* f = c.FrameAt(frame);
  if (f == nullptr || !f->calibrated) return std::nullopt;
  return f->pixel_to_plane;
}

struct Measured {
  cv::Point2d centroid_px;
  double area_px = 0;
};

// The body in one window: the moving region nearest the window's centre,
// with the pieces beside it (an arm parted from the trunk by a thin gap).
std::optional<Measured> Silhouette(const cv::Mat& picture, const cv::Mat& background,
                                   const cv::Mat& seen, const SilhouetteOptions& o,
                                   double body_px) {
  cv::Mat diff = ColourDifference(picture, background);
  diff.setTo(0, seen == 0);
  std::vector<unsigned char> values;
  values.reserve(static_cast<size_t>(diff.total()));
  for (int i = 0; i < static_cast<int>(diff.total()); ++i)
    if (seen.data[i] != 0) values.push_back(diff.data[i]);
  if (values.size() < diff.total() / 2) return std::nullopt;  // most of the window unseen
  std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2),
                   values.end());
  // The background's own noise: the median absolute difference is 0.67 sd
  // of Gaussian noise, so six of it is four sd.
  const double threshold = std::max(o.min_difference, 6.0 * values[values.size() / 2]);
  cv::Mat mask;
  cv::threshold(diff, mask, threshold, 255, cv::THRESH_BINARY);
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  const int close = std::max(3, 2 * static_cast<int>(body_px / 50) + 1);
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, {close, close}));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8);
  const cv::Point2d middle(picture.cols / 2.0, picture.rows / 2.0);
  int best = 0;
  double best_score = 0;
  for (int c = 1; c < n; ++c) {
    const double area = stats.at<int>(c, cv::CC_STAT_AREA);
    const double d =
        cv::norm(cv::Point2d(centroids.at<double>(c, 0), centroids.at<double>(c, 1)) - middle);
    // Large and near the predicted place: area discounted by distance in
    // body lengths.
    const double score = area / (1 + std::pow(d / (0.5 * body_px), 2));
    if (score > best_score) best_score = score, best = c;
  }
  if (best == 0) return std::nullopt;
  const auto rect = [&](int c) {
    return cv::Rect(stats.at<int>(c, cv::CC_STAT_LEFT), stats.at<int>(c, cv::CC_STAT_TOP),
                    stats.at<int>(c, cv::CC_STAT_WIDTH), stats.at<int>(c, cv::CC_STAT_HEIGHT));
  };
  const int gap = static_cast<int>(std::lround(0.15 * body_px));
  cv::Rect reach = rect(best);
  reach -= cv::Point(gap, gap);
  reach += cv::Size(2 * gap, 2 * gap);
  const double best_area = stats.at<int>(best, cv::CC_STAT_AREA);
  double sx = 0, sy = 0, area = 0;
  cv::Rect all = rect(best);
  for (int c = 1; c < n; ++c) {
    const double a = stats.at<int>(c, cv::CC_STAT_AREA);
    if (c != best && (a < 0.05 * best_area || (rect(c) & reach).empty())) continue;
    sx += a * centroids.at<double>(c, 0);
    sy += a * centroids.at<double>(c, 1);
    area += a;
    all |= rect(c);
  }
  // A region that fills the window from side to side is not a body (a
  // splash, the water's glitter, a change of light).
  if (all.width >= picture.cols - 2 && all.height >= picture.rows - 2) return std::nullopt;
  return Measured{{sx / area, sy / area}, area};
}

}  // namespace

SilhouetteReport MeasureSilhouettes(const std::filesystem::path& video,
                                    const capture::VideoOptions& video_options,
                                    const SilhouetteOptions& options,
                                    const capture::CalibrationResult& calibration,
                                    LandmarkTrack& track) {
  options.Check();
  SilhouetteReport report;
  const size_t n = track.size();
  std::vector<Box> boxes(n);
  std::vector<double> diagonals;
  long first = -1, last = -1;
  for (size_t k = 0; k < n; ++k) {
    boxes[k] = LandmarkBox(track, k);
    if (boxes[k].count < 4) continue;
    diagonals.push_back(boxes[k].diagonal());
    if (first < 0) first = static_cast<long>(k);
    last = static_cast<long>(k);
  }
  if (first < 0) return report;
  auto seen = [&](size_t k) { return boxes[k].count >= 4; };
  std::vector<size_t> lost;
  for (size_t k = static_cast<size_t>(first); k <= static_cast<size_t>(last); ++k)
    if (!seen(k)) lost.push_back(k);
  if (lost.empty()) return report;

  // Where the diver is in every frame: the landmarks' box, or a straight
  // line between the seen frames either side (the window is wide enough
  // for the fall's curve over a short gap).
  std::vector<cv::Point2d> centre(n, {kNaN, kNaN});
  for (size_t k = 0; k < n; ++k)
    if (seen(k)) centre[k] = boxes[k].centre();
  for (size_t k = static_cast<size_t>(first); k <= static_cast<size_t>(last); ++k) {
    if (seen(k)) continue;
    size_t a = k, b = k;
    while (!seen(a)) --a;
    while (!seen(b)) ++b;
    const double f = (track.time_s[k] - track.time_s[a]) / (track.time_s[b] - track.time_s[a]);
    centre[k] = centre[a] + f * (centre[b] - centre[a]);
  }
  // A window that holds the body turned any way: 0.55 of its longest
  // landmark box (the diagonal of a body stretched, arms overhead), with a
  // margin for the prediction, at least 0.8 m.
  std::sort(diagonals.begin(), diagonals.end());
  const double half_m =
      std::max(0.8, 0.55 * diagonals[std::min(diagonals.size() - 1, diagonals.size() * 9 / 10)]);

  capture::VideoSource source(video, video_options);
  const cv::Size picture(source.info().width, source.info().height);
  std::vector<Target> targets;
  std::map<long, size_t> target_of_frame;
  // Within the body's half-length of the water, the body is entering it.
  const double lowest_m = options.water_y_m + half_m / 0.55 / 2;
  if (std::isfinite(lowest_m)) {
    std::erase_if(lost, [&](size_t k) { return centre[k].y < lowest_m; });
    if (lost.empty()) return report;
  }
  for (size_t k = static_cast<size_t>(first); k <= static_cast<size_t>(last); ++k) {
    if (std::isfinite(lowest_m) && centre[k].y < lowest_m) continue;
    bool near = false;
    for (size_t j : lost)
      near = near || std::abs(track.time_s[j] - track.time_s[k]) <= options.reference_window_s;
    if (!near) continue;
    Target t;
    t.k = k;
    t.lost = !seen(k);
    t.centre_m = centre[k];
    const long frame = track.frame[k];
    const auto c = calibration.PlaneToPixel(t.centre_m, frame);
    const auto cx = calibration.PlaneToPixel(t.centre_m + cv::Point2d(half_m, 0), frame);
    const auto cy = calibration.PlaneToPixel(t.centre_m + cv::Point2d(0, half_m), frame);
    if (!c || !cx || !cy) continue;
    const double half_px = std::max(cv::norm(*cx - *c), cv::norm(*cy - *c));
    const cv::Rect window(cv::Point(static_cast<int>(std::floor(c->x - half_px)),
                                    static_cast<int>(std::floor(c->y - half_px))),
                          cv::Point(static_cast<int>(std::ceil(c->x + half_px)),
                                    static_cast<int>(std::ceil(c->y + half_px))));
    t.window_px = window & cv::Rect(0, 0, picture.width, picture.height);
    t.body_px = half_px / 0.55;
    if (t.window_px.area() < 16) continue;
    target_of_frame[frame] = targets.size();
    targets.push_back(std::move(t));
  }

  // The background's pictures, spread evenly over the clip.
  std::map<long, size_t> sample_of_frame;
  const int count = std::min<int>(options.background_frames, static_cast<int>(n));
  if (count < 3) return report;  // too short a clip for a background
  for (int i = 0; i < count; ++i) {
    const size_t k =
        static_cast<size_t>(std::lround(static_cast<double>(i) * (n - 1) / (count - 1)));
    sample_of_frame.emplace(track.frame[k], k);
  }
  std::vector<std::pair<size_t, cv::Mat>> samples;  // (sample index, picture)
  {
    // Only the wanted frames' pictures are converted: the next frame's
    // index is taken to follow the last one's (a stream that skips a
    // frame loses that picture, nothing else).
    long next = track.frame.front();
    for (;;) {
      const bool wanted = sample_of_frame.count(next) != 0 || target_of_frame.count(next) != 0;
      auto frame = source.Next(wanted);
      if (!frame) break;
      next = frame->index + 1;
      if (frame->image.empty()) continue;
      if (const auto s = sample_of_frame.find(frame->index); s != sample_of_frame.end())
        samples.emplace_back(s->second, frame->image);
      if (const auto t = target_of_frame.find(frame->index); t != target_of_frame.end())
        targets[t->second].picture = frame->image(targets[t->second].window_px).clone();
    }
  }

  const cv::Mat everywhere(picture, CV_8U, cv::Scalar(255));  // a sample's own view
  std::vector<std::optional<Measured>> measured(targets.size());
  std::vector<double> reference_areas;
  for (size_t i = 0; i < targets.size(); ++i) {
    Target& t = targets[i];
    if (t.picture.empty()) continue;
    const long frame = track.frame[t.k];
    const auto to_plane = FrameToPlane(calibration, frame);
    if (!to_plane) continue;
    // The window worked at most kWorkPx across: a body of a few hundred
    // pixels gives its centroid to a fraction of a pixel all the same, and
    // the median's cost falls with the square.
    const double work = std::min(1.0, kWorkPx / std::max(t.window_px.width, t.window_px.height));
    cv::Mat small;
    cv::resize(t.picture, small, {}, work, work, cv::INTER_AREA);
    t.work_scale = work;
    // Small window pixel (pixel centres) -> the frame's pixel.
    const cv::Matx33d shift(1 / work, 0, t.window_px.x + 0.5 / work - 0.5, 0, 1 / work,
                            t.window_px.y + 0.5 / work - 0.5, 0, 0, 1);
    std::vector<cv::Mat> pictures, masks;
    for (const auto& [s, picture] : samples) {
      if (s == t.k) continue;
      // A sample whose diver covers this window's middle would put them
      // into the background (one at its edge is outvoted by the median).
      if (std::isfinite(centre[s].x) && cv::norm(centre[s] - t.centre_m) < 0.5 * half_m) continue;
      const auto sample_to_plane = FrameToPlane(calibration, track.frame[s]);
      if (!sample_to_plane) continue;
      // Window pixel -> this frame's pixel -> plane -> the sample's pixel.
      // Undistorted mappings applied to recorded pictures: a lens's
      // distortion shifts the background by the difference of its
      // distortion at two places a pan apart, well under the threshold.
      const cv::Matx33d to_sample = sample_to_plane->inv() * *to_plane * shift;
      cv::Mat warped, mask;
      cv::warpPerspective(picture, warped, cv::Mat(to_sample), small.size(),
                          cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT);
      cv::warpPerspective(everywhere, mask, cv::Mat(to_sample), small.size(),
                          cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                          cv::Scalar(0));
      pictures.push_back(warped);
      masks.push_back(mask);
    }
    if (pictures.size() < 3) continue;
    cv::Mat seen_by;
    const cv::Mat background = PerPixelMedian(pictures, masks, 3, &seen_by);
    measured[i] = Silhouette(small, background, seen_by, options, t.body_px * work);
    if (measured[i] && !t.lost) reference_areas.push_back(measured[i]->area_px);
  }
  // A lost frame's region must be about as large as the body was in the
  // seen frames beside it (a splash, a shadow or half a body is not).
  const double reference_area = reference_areas.empty() ? kNaN : Median(reference_areas);

  track.silhouette_x_m.assign(n, kNaN);
  track.silhouette_y_m.assign(n, kNaN);
  for (size_t i = 0; i < targets.size(); ++i) {
    const Target& t = targets[i];
    const long frame = track.frame[t.k];
    std::optional<cv::Point2d> m;
    if (measured[i] && (!t.lost || !std::isfinite(reference_area) ||
                        (measured[i]->area_px > 0.4 * reference_area &&
                         measured[i]->area_px < 2.5 * reference_area))) {
      try {
        const cv::Point2d c = measured[i]->centroid_px;
        const double w = t.work_scale;
        m = calibration.PixelToPlane(
            {t.window_px.x + (c.x + 0.5) / w - 0.5, t.window_px.y + (c.y + 0.5) / w - 0.5}, frame);
      } catch (const Error&) {
        m.reset();
      }
    }
    if (m) {
      track.silhouette_x_m[t.k] = m->x;
      track.silhouette_y_m[t.k] = m->y;
      (t.lost ? report.lost_frames : report.reference_frames).push_back(frame);
    } else if (t.lost) {
      report.missed_frames.push_back(frame);
    }
  }
  for (size_t k : lost) {
    if (std::find_if(targets.begin(), targets.end(), [&](const Target& t) { return t.k == k; }) ==
        targets.end())
      report.missed_frames.push_back(track.frame[k]);
  }
  std::sort(report.missed_frames.begin(), report.missed_frames.end());
  if (!report.missed_frames.empty()) {
    report.warnings.push_back(fmt::format(
        "no silhouette of the diver in lost frames {} (no moving region the body's size near "
        "where the diver should be): those frames have no CG",
        FrameRanges(report.missed_frames)));
  }
  if (!report.lost_frames.empty() && report.reference_frames.size() < 3) {
    report.warnings.push_back(fmt::format(
        "the silhouette was found in lost frames {} but in only {} seen frames beside them, too "
        "few to relate it to the CG: it is not used",
        FrameRanges(report.lost_frames), report.reference_frames.size()));
  }
  return report;
}

}  // namespace divelab::digitize
