#include "digitize/markers.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "core/numeric.h"

namespace divelab::digitize {

namespace {

double HueDistance(double a, double b) {
  const double d = std::abs(a - b);
  return std::min(d, 180 - d);
}
}  // namespace

void MarkerOptions::Check() const {
  if (!(hue_tolerance > 0 && hue_tolerance < 45))
    throw Error("must be in (0, 45)", {.key = "digitize.markers.hue_tolerance"});
  if (!(min_area_px >= 1 && max_area_px > min_area_px)) {
    throw Error("needs 1 <= min_area_px < max_area_px", {.key = "digitize.markers.max_area_px"});
  }
  if (!(max_jump_px > 0)) throw Error("must be > 0", {.key = "digitize.markers.max_jump_px"});
  if (!(max_length_change > 0 && max_length_change < 1)) {
    throw Error("must be in (0, 1)", {.key = "digitize.markers.max_length_change"});
  }
}

MarkerOptions ReadMarkerOptions(const ConfigSection& root) {
  const ConfigSection s = root.Section("digitize").Section("markers");
  MarkerOptions o;
  std::vector<double> def;
  for (int l = 0; l < kLandmarkCount; ++l) def.push_back(l * 180.0 / kLandmarkCount);
  const auto hues = s.GetDoubleList("hues", def);
  if (hues.size() != kLandmarkCount)
    throw Error("needs 16 hues, one per landmark", {.key = s.Path("hues")});
  std::copy(hues.begin(), hues.end(), o.hue.begin());
  o.hue_tolerance = s.GetDouble("hue_tolerance", o.hue_tolerance);
  o.min_saturation = s.GetDouble("min_saturation", o.min_saturation);
  o.min_value = s.GetDouble("min_value", o.min_value);
  o.min_area_px = s.GetDouble("min_area_px", o.min_area_px);
  o.max_area_px = s.GetDouble("max_area_px", o.max_area_px);
  o.max_jump_px = s.GetDouble("max_jump_px", o.max_jump_px);
  o.max_length_change = s.GetDouble("max_length_change", o.max_length_change);
  o.Check();
  return o;
}

std::array<std::optional<cv::Point2d>, kLandmarkCount> FindMarkers(
    const cv::Mat& bgr, const MarkerOptions& o,
    const std::array<std::optional<cv::Point2d>, kLandmarkCount>& previous) {
  // With the body found in the last frame, only the region around it can hold
  // this frame's markers: the colour conversion (most of the time) stays there.
  cv::Rect body(0, 0, bgr.cols, bgr.rows);
  {
    int known = 0;
    double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
    for (const auto& p : previous) {
      if (!p) continue;
      ++known;
      x0 = std::min(x0, p->x), y0 = std::min(y0, p->y), x1 = std::max(x1, p->x),
      y1 = std::max(y1, p->y);
    }
    if (known >= 4) {
      const double margin = o.max_jump_px + 40;
      body = cv::Rect(cv::Point(static_cast<int>(x0 - margin), static_cast<int>(y0 - margin)),
                      cv::Point(static_cast<int>(x1 + margin), static_cast<int>(y1 + margin))) &
             body;
    }
  }
  cv::Mat hsv;
  cv::cvtColor(bgr(body), hsv, cv::COLOR_BGR2HSV);
  std::vector<cv::Mat> ch;
  cv::split(hsv, ch);
  const cv::Mat saturated = (ch[1] >= o.min_saturation) & (ch[2] >= o.min_value);
  // One pass: each saturated pixel labelled with the landmark whose hue is
  // nearest (within the tolerance); 255 for none. Each landmark's blobs are
  // then searched near its previous position only (one full-frame pass of
  // 16 hue tests and labellings cost ~150 ms a frame at 720p).
  std::array<uint8_t, 256> lut;
  lut.fill(255);
  for (int h = 0; h < 256; ++h) {
    double best = o.hue_tolerance + 1e-9;
    for (int l = 0; l < kLandmarkCount; ++l) {
      const double d = HueDistance(static_cast<uint8_t>(h), o.hue[static_cast<std::size_t>(l)]);
      if (d <= best) {
        best = d;
        lut[static_cast<std::size_t>(h)] = static_cast<uint8_t>(l);
      }
    }
  }
  cv::Mat label(hsv.size(), CV_8U);
  for (int y = 0; y < hsv.rows; ++y) {
    const uint8_t* hp = ch[0].ptr<uint8_t>(y);
    const uint8_t* sp = saturated.ptr<uint8_t>(y);
    uint8_t* out = label.ptr<uint8_t>(y);
    for (int x = 0; x < hsv.cols; ++x) out[x] = sp[x] ? lut[hp[x]] : 255;
  }
  std::array<std::optional<cv::Point2d>, kLandmarkCount> found;
  for (int l = 0; l < kLandmarkCount; ++l) {
    const double h0 = o.hue[static_cast<std::size_t>(l)];
    cv::Rect roi(0, 0, hsv.cols, hsv.rows);
    if (previous[static_cast<std::size_t>(l)]) {
      const cv::Point2d p = *previous[static_cast<std::size_t>(l)] - cv::Point2d(body.x, body.y);
      const int r = static_cast<int>(std::ceil(o.max_jump_px)) + 16;
      roi = cv::Rect(static_cast<int>(p.x) - r, static_cast<int>(p.y) - r, 2 * r, 2 * r) & roi;
      if (roi.area() == 0) continue;
    }
    cv::Mat close = label(roi) == l;
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(close, labels, stats, centroids, 8, CV_32S);
    int best = -1;
    double best_score = std::numeric_limits<double>::infinity();
    for (int c = 1; c < n; ++c) {
      const int area = stats.at<int>(c, cv::CC_STAT_AREA);
      if (area < o.min_area_px || area > o.max_area_px) continue;
      // A marker is a round blob: thin slivers of blended colour along the
      // edge between two other colours are not.
      const int w = stats.at<int>(c, cv::CC_STAT_WIDTH), h = stats.at<int>(c, cv::CC_STAT_HEIGHT);
      if (area < 0.45 * w * h || std::max(w, h) > 2.5 * std::min(w, h)) continue;
      const cv::Point2d centre(centroids.at<double>(c, 0) + roi.x,
                               centroids.at<double>(c, 1) + roi.y);
      double score = -area;  // without a previous position: the largest blob
      if (previous[static_cast<std::size_t>(l)]) {
        const double jump =
            cv::norm(centre + cv::Point2d(body.x, body.y) - *previous[static_cast<std::size_t>(l)]);
        if (jump > o.max_jump_px) continue;
        score = jump;
      }
      if (score < best_score) {
        best_score = score;
        best = c;
      }
    }
    if (best < 0) continue;
    // Sub-pixel centre: weight the pixels around the blob by how close their
    // hue is and how saturated they are, so anti-aliased edges count in part.
    const cv::Rect box(stats.at<int>(best, cv::CC_STAT_LEFT) + roi.x - 2,
                       stats.at<int>(best, cv::CC_STAT_TOP) + roi.y - 2,
                       stats.at<int>(best, cv::CC_STAT_WIDTH) + 4,
                       stats.at<int>(best, cv::CC_STAT_HEIGHT) + 4);
    const cv::Rect r = box & cv::Rect(0, 0, hsv.cols, hsv.rows);
    double sw = 0, sx = 0, sy = 0;
    for (int y = r.y; y < r.y + r.height; ++y) {
      for (int x = r.x; x < r.x + r.width; ++x) {
        const double dh = HueDistance(ch[0].at<uint8_t>(y, x), h0);
        if (dh > 2 * o.hue_tolerance) continue;
        const double w = (ch[1].at<uint8_t>(y, x) / 255.0) * (ch[2].at<uint8_t>(y, x) / 255.0) *
                         std::exp(-0.5 * (dh / o.hue_tolerance) * (dh / o.hue_tolerance));
        sw += w;
        sx += w * x;
        sy += w * y;
      }
    }
    if (sw > 0)
      found[static_cast<std::size_t>(l)] = cv::Point2d(sx / sw + body.x, sy / sw + body.y);
  }
  return found;
}

LandmarkTrack DigitizeMarkers(const std::filesystem::path& video,
                              const capture::VideoOptions& video_options,
                              const MarkerOptions& options,
                              const capture::CalibrationResult& calibration,
                              ProgressSink* progress) {
  options.Check();
  capture::VideoSource source(video, video_options);
  LandmarkTrack track;
  track.source = video.string();
  std::array<std::optional<cv::Point2d>, kLandmarkCount> previous;
  long frames_with_markers = 0;
  const long total = source.info().container_frame_count;
  while (auto frame = source.Next()) {
    if (progress != nullptr) progress->StageProgress("digitize", source.frames_read(), total);
    const auto found = FindMarkers(frame->image, options, previous);
    track.time_s.push_back(frame->time_s);
    track.frame.push_back(frame->index);
    bool any = false;
    for (int l = 0; l < kLandmarkCount; ++l) {
      const auto& p = found[static_cast<std::size_t>(l)];
      if (p) {
        previous[static_cast<std::size_t>(l)] = p;
        any = true;
        const cv::Point2d m = calibration.PixelToPlane(*p, frame->index);
        track.x_px[l].push_back(p->x);
        track.y_px[l].push_back(p->y);
        track.x_m[l].push_back(m.x);
        track.y_m[l].push_back(m.y);
        track.confidence[l].push_back(1.0);
      } else {
        for (auto* v : {&track.x_px[l], &track.y_px[l], &track.x_m[l], &track.y_m[l]})
          v->push_back(kNaN);
        track.confidence[l].push_back(0.0);
      }
    }
    frames_with_markers += any;
  }
  // Along the body chain: a blob is kept only if it sits at about the right
  // distance from a neighbour on the chain (segment lengths in the image are
  // nearly constant in a side view). A marker hidden behind the body
  // otherwise picks up some other blob of its colour.
  std::array<double, kSegmentCount> median_len{};
  auto len = [&](int s, std::size_t i) {
    const SegmentEnds e = SegmentEndpoints(static_cast<Segment>(s));
    return std::hypot(track.x_px[Index(e.distal)][i] - track.x_px[Index(e.proximal)][i],
                      track.y_px[Index(e.distal)][i] - track.y_px[Index(e.proximal)][i]);
  };
  for (int s = 0; s < kSegmentCount; ++s) {
    std::vector<double> v;
    for (std::size_t i = 0; i < track.size(); ++i) {
      if (std::isfinite(len(s, i))) v.push_back(len(s, i));
    }
    if (v.empty()) continue;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    median_len[static_cast<std::size_t>(s)] = v[v.size() / 2];
  }
  for (std::size_t i = 0; i < track.size(); ++i) {
    std::array<int, kLandmarkCount> good{};
    for (int s = 0; s < kSegmentCount; ++s) {
      const double m = median_len[static_cast<std::size_t>(s)], l = len(s, i);
      if (!(m > 0) || !std::isfinite(l)) continue;
      const SegmentEnds e = SegmentEndpoints(static_cast<Segment>(s));
      const bool ok = std::abs(l - m) <= options.max_length_change * m;
      for (Landmark end : {e.proximal, e.distal}) good[static_cast<std::size_t>(Index(end))] += ok;
    }
    for (int l = 0; l < kLandmarkCount; ++l) {
      // Unverifiable (no neighbour seen) counts as not plausible too.
      if (good[static_cast<std::size_t>(l)] == 0) {
        for (auto* v : {&track.x_px[l], &track.y_px[l], &track.x_m[l], &track.y_m[l]})
          (*v)[i] = kNaN;
        track.confidence[l][i] = 0.0;
      }
    }
  }
  if (frames_with_markers == 0) {
    throw Error(
        "no marker found in any frame", {.file = video.string()},
        "check digitize.markers (hues, saturation, sizes) against the video; `divelab synth` "
        "draws markers with scene.markers: true");
  }
  std::size_t kept = 0;
  for (int l = 0; l < kLandmarkCount; ++l) {
    kept += static_cast<std::size_t>(std::count_if(track.x_px[l].begin(), track.x_px[l].end(),
                                                   [](double v) { return std::isfinite(v); }));
  }
  if (kept == 0) {
    throw Error(fmt::format("markers were found in {} frames, but none at distances a body's "
                            "segments allow",
                            frames_with_markers),
                {.file = video.string()},
                "check digitize.markers.hues (one per landmark, in file order) and "
                "digitize.markers.max_length_change");
  }
  return track;
}

void WriteOverlay(const std::filesystem::path& video, const capture::VideoOptions& video_options,
                  const LandmarkTrack& track, const std::filesystem::path& out) {
  capture::VideoSource source(video, video_options);
  const auto tmp = out.string() + ".tmp.mp4";
  cv::VideoWriter writer(tmp, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'),
                         source.info().rate_hz > 0 ? source.info().rate_hz : 25.0,
                         cv::Size(source.info().width, source.info().height));
  if (!writer.isOpened()) throw Error("cannot write the overlay video", {.file = out.string()});
  std::size_t k = 0;
  while (auto frame = source.Next()) {
    while (k < track.size() && track.frame[k] < frame->index) ++k;
    cv::Mat image = frame->image;
    if (k < track.size() && track.frame[k] == frame->index && !track.x_px[0].empty()) {
      auto px = [&](Landmark l) {
        return cv::Point2d(track.x_px[Index(l)][k], track.y_px[Index(l)][k]);
      };
      for (int s = 0; s < kSegmentCount; ++s) {
        const SegmentEnds e = SegmentEndpoints(static_cast<Segment>(s));
        const cv::Point2d a = px(e.proximal), b = px(e.distal);
        if (std::isfinite(a.x) && std::isfinite(b.x)) {
          cv::line(image, cv::Point(cvRound(a.x * 16), cvRound(a.y * 16)),
                   cv::Point(cvRound(b.x * 16), cvRound(b.y * 16)), cv::Scalar(255, 255, 255), 1,
                   cv::LINE_AA, 4);
        }
      }
      for (int l = 0; l < kLandmarkCount; ++l) {
        const cv::Point2d p = px(static_cast<Landmark>(l));
        if (!std::isfinite(p.x)) continue;
        const double c = track.confidence[l][k];
        const bool filled = !track.filled[l].empty() && track.filled[l][k];
        const cv::Scalar colour =
            filled ? cv::Scalar(0, 165, 255) : cv::Scalar(0, 255 * c, 255 * (1 - c));
        cv::circle(image, cv::Point(cvRound(p.x * 16), cvRound(p.y * 16)), 3 * 16, colour, 1,
                   cv::LINE_AA, 4);
      }
    }
    writer.write(image);
  }
  writer.release();
  std::filesystem::rename(tmp, out);
}

}  // namespace divelab::digitize
