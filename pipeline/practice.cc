#include "pipeline/practice.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "core/error.h"

namespace divelab::pipeline {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

using Sample = ScanSample;

// A run of samples with one flag, gaps shorter than `bridge_s` closed.
struct Run {
  double start_s = 0, end_s = 0;
};
std::vector<Run> RunsOf(const std::vector<Sample>& samples, bool Sample::*flag, double bridge_s) {
  std::vector<Run> runs;
  for (const Sample& s : samples) {
    if (!(s.*flag)) continue;
    if (!runs.empty() && s.time_s - runs.back().end_s <= bridge_s)
      runs.back().end_s = s.time_s;
    else
      runs.push_back({s.time_s, s.time_s});
  }
  return runs;
}

// The rejected movements in the order they began.
void SortByStart(std::vector<RejectedActivity>& rejected) {
  std::sort(
      rejected.begin(), rejected.end(),
      [](const RejectedActivity& a, const RejectedActivity& b) { return a.start_s < b.start_s; });
}

}  // namespace

void PracticeOptions::Check() const {
  if (!(scan_rate_hz >= 4 && scan_rate_hz <= 120))
    throw ConfigError("must be in [4, 120] Hz: a flight must be seen in several frames",
                      {.key = "practice.scan.rate_hz"});
  if (scan_width_px < 160 || scan_width_px > 1920)
    throw ConfigError("must be in [160, 1920] px", {.key = "practice.scan.width_px"});
  if (!(min_person_height_m >= 0.3 && min_person_height_m <= 2.0))
    throw ConfigError("must be in [0.3, 2] m", {.key = "practice.scan.min_person_height_m"});
  if (!(max_flight_s >= 0.5 && max_flight_s <= 5))
    throw ConfigError("must be in [0.5, 5] s", {.key = "practice.scan.max_flight_s"});
  if (!(min_on_board_s >= 0 && min_on_board_s <= 5))
    throw ConfigError("must be in [0, 5] s", {.key = "practice.scan.min_on_board_s"});
  if (!(max_jump_flight_s >= 0.2 && max_jump_flight_s <= 3))
    throw ConfigError("must be in [0.2, 3] s", {.key = "practice.scan.max_jump_flight_s"});
  if (!(before_takeoff_s >= 0.5 && before_takeoff_s <= 30))
    throw ConfigError("must be in [0.5, 30] s: the analysis needs the board contact",
                      {.key = "practice.clip.before_takeoff_s"});
  if (!(after_entry_s >= 0 && after_entry_s <= 30))
    throw ConfigError("must be in [0, 30] s", {.key = "practice.clip.after_entry_s"});
  live.Check();
}

void PracticeOptions::CheckBoardHeight() const {
  if (floor) return;
  if (!(std::isfinite(board_height_above_water_m) && board_height_above_water_m > 0 &&
        board_height_above_water_m <= 10.5))
    throw ConfigError(
        "a practice is scanned for entries into the water: give the board's height above it "
        "(1 or 3 for springboards)",
        {.key = "board.height_above_water_m"});
}

PracticeOptions ReadPracticeOptions(const ConfigSection& root) {
  PracticeOptions o;
  const ConfigSection p = root.Section("practice");
  const ConfigSection scan = p.Section("scan");
  o.scan_rate_hz = scan.GetDouble("rate_hz", o.scan_rate_hz);
  o.scan_width_px = scan.GetInt("width_px", o.scan_width_px);
  o.min_person_height_m = scan.GetDouble("min_person_height_m", o.min_person_height_m);
  o.max_flight_s = scan.GetDouble("max_flight_s", o.max_flight_s);
  o.min_on_board_s = scan.GetDouble("min_on_board_s", o.min_on_board_s);
  o.max_jump_flight_s = scan.GetDouble("max_jump_flight_s", o.max_jump_flight_s);
  const ConfigSection clip = p.Section("clip");
  o.before_takeoff_s = clip.GetDouble("before_takeoff_s", o.before_takeoff_s);
  o.after_entry_s = clip.GetDouble("after_entry_s", o.after_entry_s);
  const ConfigSection live = p.Section("live");
  o.live.segment_s = live.GetDouble("segment_s", o.live.segment_s);
  o.live.stall_s = live.GetDouble("stall_s", o.live.stall_s);
  o.Check();
  return o;
}

PracticeScanner::PracticeScanner(const capture::CalibrationResult& calibration,
                                 PracticeOptions options)
    : calibration_(calibration), options_(std::move(options)) {
  options_.Check();
  options_.CheckBoardHeight();
  if (calibration_.moving_camera)
    throw ConfigError("a practice is scanned from a camera that stays still",
                      {.key = "calibration.camera"}, "set calibration.camera: static");
}

void PracticeScanner::Scan(const fs::path& video, const capture::VideoOptions& video_options,
                           double offset_s) {
  const PracticeOptions& o = options_;
  capture::VideoSource source(video, video_options);
  const auto& info = source.info();
  const double rate = info.rate_hz > 0 ? info.rate_hz : 30;
  const long step = std::max(1L, std::lround(rate / o.scan_rate_hz));
  const double shrink = static_cast<double>(o.scan_width_px) / info.width;
  const cv::Size small(o.scan_width_px,
                       std::max(1, static_cast<int>(std::lround(info.height * shrink))));
  // A stream may change its picture size (an adaptive stream, a camera
  // reconfigured): the same view at another size is scaled to the
  // calibration's pixels; another view is not this calibration's.
  const cv::Size calibrated = calibration_.image_size.area() > 0
                                  ? calibration_.image_size
                                  : cv::Size(info.width, info.height);
  const double to_calibration = static_cast<double>(calibrated.width) / info.width;
  if (std::abs(to_calibration * info.height / calibrated.height - 1) > 0.01)
    throw Error(fmt::format("the picture is {}x{} here but was calibrated at {}x{}: another "
                            "view, not the same one at another size",
                            info.width, info.height, calibrated.width, calibrated.height),
                {.file = video.string()},
                "start again so that the new picture is calibrated (a new take)");
  if (background_ && small != model_size_) {
    background_.reset();  // learnt afresh at the new size
    model_samples_ = 0;
  }
  model_size_ = small;
  const double water_y = -o.board_height_above_water_m;
  const double metres_per_px = calibration_.scale_m_per_px * to_calibration / shrink;
  // The background: a person standing still for some seconds stays
  // foreground (the background's share must fall to 60 % before a new look
  // joins it: about 14 s at this learning rate).
  const double history_s = 20;
  if (!background_) {
    background_ =
        cv::createBackgroundSubtractorMOG2(static_cast<int>(history_s * rate / step), 25.0, false);
    background_->setBackgroundRatio(0.6);
  }
  const double learning = step / (history_s * rate);
  // The picture's first second trains the model quickly.
  const long warm_up_samples = std::max(3L, std::lround(rate / step));

  cv::Mat tiny, mask;
  const cv::Mat open_kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3});
  const cv::Mat close_kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7});
  long index = 0;
  // A blob's point, small-image pixels -> plane metres.
  const auto plane = [&](double x, double y) {
    return calibration_.PixelToPlane({x / shrink * to_calibration, y / shrink * to_calibration});
  };
  while (auto frame = source.Next(index % step == 0)) {
    const long i = index++;
    const double time_s = offset_s + frame->time_s;
    duration_s_ = std::max(duration_s_, time_s);
    if (i % step != 0) continue;
    // In colour: skin and a swimsuit against a grey wall differ more in hue
    // than in brightness.
    cv::resize(frame->image, tiny, small, 0, 0, cv::INTER_AREA);
    ++frames_looked_at_;
    const long n = model_samples_++;
    background_->apply(tiny, mask, n < warm_up_samples ? 0.5 : learning);
    if (n < warm_up_samples) continue;
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, open_kernel);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, close_kernel);
    cv::Mat labels, stats, centroids;
    const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8);
    // One person shows as several blobs where parts of them look like the
    // background (legs against a grey wall) or where the board hides a band
    // of them: blobs one above the other with a gap of less than 0.6 m are
    // taken as one.
    std::vector<cv::Rect> blobs;
    for (int c = 1; c < count; ++c)
      blobs.emplace_back(stats.at<int>(c, cv::CC_STAT_LEFT), stats.at<int>(c, cv::CC_STAT_TOP),
                         stats.at<int>(c, cv::CC_STAT_WIDTH), stats.at<int>(c, cv::CC_STAT_HEIGHT));
    for (bool merged = true; merged;) {
      merged = false;
      for (size_t a = 0; a < blobs.size() && !merged; ++a) {
        for (size_t b = a + 1; b < blobs.size() && !merged; ++b) {
          const cv::Rect& p = blobs[a];
          const cv::Rect& q = blobs[b];
          const bool overlap_x = p.x < q.x + q.width && q.x < p.x + p.width;
          const int gap_px = std::max(p.y, q.y) - std::min(p.y + p.height, q.y + q.height);
          if (overlap_x && gap_px * metres_per_px < 0.6) {
            blobs[a] = p | q;
            blobs.erase(blobs.begin() + static_cast<long>(b));
            merged = true;
          }
        }
      }
    }
    Sample s;
    s.time_s = time_s;
    for (const cv::Rect& r : blobs) {
      const double cx = r.x + 0.5 * r.width;
      const cv::Point2d bottom = plane(cx, r.y + r.height), upper = plane(cx, r.y);
      const double height_m = upper.y - bottom.y,
                   width_m = std::abs(plane(r.x + r.width, r.y + r.height).x -
                                      plane(r.x, r.y + r.height).x);
      // Noise, a ripple, a bird: smaller than a forearm.
      if (height_m < 0.25 && width_m < 0.25) continue;
      if (o.floor) {
        // The floor is y = 0: feet within a hand's breadth of it stand on
        // it (the blob's foot is blurred by a pixel or two of the small
        // picture); a jump's feet clear it by more within 0.1 s.
        constexpr double kOnFloor_m = 0.1;
        if (std::abs(bottom.y) <= kOnFloor_m && height_m >= o.min_person_height_m) {
          s.on_board = true;
          s.on_board_x_m = bottom.x;
        } else if (bottom.y > kOnFloor_m && bottom.y < 2.5 && height_m >= 0.4 && r.x > 1 &&
                   r.x + r.width < small.width - 1) {
          // (Not at the picture's side: there part of someone walking in or
          // out, an arm or a back, shows without their feet.)
          s.in_air = true;
          s.in_air_x_m = bottom.x;
        } else if (bottom.y < -kOnFloor_m && height_m >= o.min_person_height_m) {
          s.on_deck = true;
        }
        continue;
      }
      if (bottom.x > -5.5 && bottom.x < 0.6 && bottom.y > -0.8 && bottom.y < 0.35 &&
          height_m >= o.min_person_height_m) {
        s.on_board = true;
        s.on_board_x_m = bottom.x;
      } else if (bottom.y >= 0.35 && bottom.x > -1.5 && bottom.x < 5 && height_m >= 0.4) {
        s.in_air = true;
      }
      if (bottom.y <= water_y + 0.4 && upper.y >= water_y - 0.2 && bottom.x > -0.8 &&
          bottom.x < 6 && !(height_m >= 1.2 && bottom.y >= water_y - 0.15)) {
        s.in_water = true;  // at the water line, not standing on the deck
      } else if (bottom.y < water_y + 0.4 && height_m >= 1.2) {
        s.on_deck = true;
      }
    }
    samples_.push_back(s);
  }
  if (!source.warning().empty())
    warnings_.push_back(fmt::format("{}: {}", video.filename().string(), source.warning()));
}

PracticeScan PracticeScanner::Started() const {
  PracticeScan scan;
  scan.duration_s = duration_s_;
  scan.frames_looked_at = frames_looked_at_;
  for (const std::string& w : warnings_)
    scan.rejected.push_back({duration_s_, duration_s_, "recording", w});
  return scan;
}

PracticeScan PracticeScanner::FloorResult(bool still_recording) const {
  const PracticeOptions& o = options_;
  const std::vector<Sample>& samples = samples_;
  PracticeScan scan = Started();
  const double open_from_s = still_recording
                                 ? duration_s_ - o.max_jump_flight_s - o.after_entry_s - 3
                                 : std::numeric_limits<double>::infinity();
  // A jump: standing on the floor, the feet above it for no longer than a
  // flight, and back on the floor where they left it; the look before and
  // the look after each within a gap of the flight.
  const double gap = 2.5 / o.scan_rate_hz;
  const auto air_runs = RunsOf(samples, &Sample::in_air, gap);
  const auto standing_runs = RunsOf(samples, &Sample::on_board, gap);
  std::vector<Run> jump_spans;
  for (const Run& a : air_runs) {
    if (a.end_s >= open_from_s) break;
    const auto before = std::find_if(samples.rbegin(), samples.rend(), [&](const Sample& s) {
      return s.on_board && s.time_s < a.start_s;
    });
    const auto after = std::find_if(samples.begin(), samples.end(), [&](const Sample& s) {
      return s.on_board && s.time_s > a.end_s;
    });
    // Where the one in the air was, half way through.
    const auto middle = std::find_if(samples.begin(), samples.end(), [&](const Sample& s) {
      return s.in_air && s.time_s >= 0.5 * (a.start_s + a.end_s);
    });
    const bool stood_before = before != samples.rend() && a.start_s - before->time_s <= gap;
    const bool stood_after = after != samples.end() && after->time_s - a.end_s <= gap;
    const double flight_s = a.end_s - a.start_s;
    std::string why;
    if (flight_s > o.max_jump_flight_s) {
      why = fmt::format(
          "something above the floor for {:.1f} s, longer than a jump's flight ({:.1f} s, "
          "practice.scan.max_jump_flight_s): someone behind the plane of the jump, or on a box",
          flight_s, o.max_jump_flight_s);
    } else if (!stood_before || !stood_after) {
      why =
          "something above the floor without someone standing on it just before and just "
          "after: not a jump from the floor";
    } else if (std::abs(after->on_board_x_m - before->on_board_x_m) > 1.5 ||
               std::abs(middle->in_air_x_m - before->on_board_x_m) > 1.5) {
      why = "off the floor in one place and back on it in another: not one jump";
    } else if (flight_s < 0.5 / o.scan_rate_hz) {
      why = fmt::format("the feet above the floor in one look only ({:.2f} s): a step, not a jump",
                        1.0 / o.scan_rate_hz);
    }
    if (!why.empty()) {
      scan.rejected.push_back({a.start_s, a.end_s, "air", why});
      continue;
    }
    if (still_recording && after->time_s + o.after_entry_s > duration_s_) break;
    FoundDive d;
    d.dry_land = true;
    const auto stood = std::find_if(standing_runs.begin(), standing_runs.end(), [&](const Run& r) {
      return before->time_s >= r.start_s && before->time_s <= r.end_s;
    });
    d.on_board_s = stood == standing_runs.end() ? before->time_s : stood->start_s;
    // Half way between the looks either side: the take-off and the landing
    // lie between them.
    d.takeoff_s = 0.5 * (before->time_s + a.start_s);
    d.entry_s = 0.5 * (a.end_s + after->time_s);
    d.clip_start_s = std::max(0.0, d.takeoff_s - o.before_takeoff_s);
    d.clip_end_s = std::min(scan.duration_s, d.entry_s + o.after_entry_s);
    scan.dives.push_back(d);
    jump_spans.push_back({d.clip_start_s, d.clip_end_s});
  }
  // Everything else that moved, outside the jumps' clips, as activities:
  // people walking or standing on the floor who never left it (the jumpers'
  // walks onto the mark and off among them), and people in front of the
  // plane.
  struct Activity {
    Run span;
    bool air = false;
  };
  std::vector<Activity> activities;
  const auto within = [](const std::vector<Run>& runs, double t) {
    return std::any_of(runs.begin(), runs.end(),
                       [&](const Run& r) { return t >= r.start_s && t <= r.end_s; });
  };
  for (const Sample& sm : samples) {
    if (!(sm.on_board || sm.on_deck || sm.in_air) || within(jump_spans, sm.time_s)) continue;
    if (activities.empty() || sm.time_s - activities.back().span.end_s > 1.5)
      activities.push_back({{sm.time_s, sm.time_s}});
    activities.back().span.end_s = sm.time_s;
    activities.back().air = activities.back().air || sm.in_air;
  }
  for (const Activity& a : activities) {
    if (a.span.end_s >= open_from_s) break;
    // What was in the air is listed already, with why it was not a jump.
    const bool listed =
        a.air && std::any_of(scan.rejected.begin(), scan.rejected.end(), [&](const auto& r) {
          return r.what == "air" && r.start_s <= a.span.end_s && r.end_s >= a.span.start_s;
        });
    if (listed && a.span.end_s - a.span.start_s < 1.0) continue;
    scan.rejected.push_back({a.span.start_s, a.span.end_s, "walk",
                             "someone walking or standing on the floor without leaving it: "
                             "not a jump"});
  }
  SortByStart(scan.rejected);
  return scan;
}

PracticeScan PracticeScanner::Result(bool still_recording) const {
  if (options_.floor) return FloorResult(still_recording);
  const PracticeOptions& o = options_;
  const std::vector<Sample>& samples = samples_;
  PracticeScan scan = Started();
  // While recording, what began in the last seconds may still become a dive
  // (or the end of one).
  const double open_from_s = still_recording ? duration_s_ - o.max_flight_s - o.after_entry_s - 3.5
                                             : std::numeric_limits<double>::infinity();
  // A dive: on the board, then in the air, then in the water, in that order
  // and soon after each other.
  const double gap = 2.5 / o.scan_rate_hz;
  const auto board_runs = RunsOf(samples, &Sample::on_board, gap);
  const auto air_runs = RunsOf(samples, &Sample::in_air, gap);
  const auto water_runs = RunsOf(samples, &Sample::in_water, gap);
  std::vector<Run> dive_spans, balks;
  for (const Run& b : board_runs) {
    // A diver going down past the board's end looks like someone on it.
    if (!scan.dives.empty() && b.start_s <= scan.dives.back().entry_s + 0.5) continue;
    if (b.end_s - b.start_s < o.min_on_board_s) continue;
    // The take-off: the last look on the board; then the air within half a
    // second, and the water within the longest flight.
    const auto air = std::find_if(air_runs.begin(), air_runs.end(), [&](const Run& a) {
      return a.end_s > b.end_s && a.start_s <= b.end_s + 0.6;
    });
    const auto water = std::find_if(water_runs.begin(), water_runs.end(), [&](const Run& w) {
      return w.start_s > b.end_s && w.start_s <= b.end_s + o.max_flight_s;
    });
    if (air == air_runs.end() || water == water_runs.end()) {
      if (b.end_s >= open_from_s) break;
      balks.push_back(b);
      continue;
    }
    if (still_recording && water->start_s + o.after_entry_s > duration_s_) break;
    FoundDive d;
    d.on_board_s = b.start_s;
    // Half a look after the last look on the board: the take-off lies
    // between them.
    d.takeoff_s = b.end_s + 0.5 / o.scan_rate_hz;
    d.entry_s = water->start_s;
    d.clip_start_s = std::max(0.0, d.takeoff_s - o.before_takeoff_s);
    d.clip_end_s = std::min(scan.duration_s, d.entry_s + o.after_entry_s);
    scan.dives.push_back(d);
    // What follows the entry (the splash, the diver surfacing and swimming
    // away) belongs to the dive.
    dive_spans.push_back({b.start_s, water->end_s + 3.0});
  }
  // Everything else that moved, outside the dives, as activities: looks
  // less than 1.5 s apart are one (a walker's legs at the water's edge,
  // then the whole walker on the deck).
  struct Activity {
    Run span;
    bool board = false, deck = false, water = false;
    double water_first_s = 1e300, deck_first_s = 1e300;
  };
  std::vector<Activity> activities;
  const auto within = [](const std::vector<Run>& runs, double t, double before, double after) {
    return std::any_of(runs.begin(), runs.end(), [&](const Run& r) {
      return t >= r.start_s - before && t <= r.end_s + after;
    });
  };
  for (const Sample& sm : samples) {
    const bool board = sm.on_board && within(balks, sm.time_s, 0, 0);
    if (!(board || sm.on_deck || sm.in_water) || within(dive_spans, sm.time_s, 0.5, 0)) continue;
    if (activities.empty() || sm.time_s - activities.back().span.end_s > 1.5)
      activities.push_back({{sm.time_s, sm.time_s}});
    Activity& a = activities.back();
    a.span.end_s = sm.time_s;
    a.board = a.board || board;
    a.deck = a.deck || sm.on_deck;
    a.water = a.water || sm.in_water;
    if (sm.in_water) a.water_first_s = std::min(a.water_first_s, sm.time_s);
    if (sm.on_deck) a.deck_first_s = std::min(a.deck_first_s, sm.time_s);
  }
  for (const Activity& a : activities) {
    if (a.span.end_s >= open_from_s) break;
    if (a.board) {
      scan.rejected.push_back(
          {a.span.start_s, a.span.end_s, "balk",
           fmt::format("someone on the board who did not take off into the water within {:.1f} s "
                       "of leaving it (a balk, or walking the board)",
                       o.max_flight_s)});
    } else if (a.water && a.deck && a.water_first_s + 0.3 < a.deck_first_s) {
      scan.rejected.push_back({a.span.start_s, a.span.end_s, "climb_out",
                               "someone coming out of the water onto the deck: not a dive"});
    } else if (a.deck) {
      scan.rejected.push_back({a.span.start_s, a.span.end_s, "deck",
                               "someone on the deck, not on the board: not a dive"});
    } else if (a.span.end_s - a.span.start_s >= 0.3) {
      scan.rejected.push_back({a.span.start_s, a.span.end_s, "water",
                               "movement in the water without a take-off from the board before "
                               "it (someone swimming)"});
    }
  }
  SortByStart(scan.rejected);
  return scan;
}

PracticeScan ScanPractice(const fs::path& video, const capture::VideoOptions& video_options,
                          const capture::CalibrationResult& calibration, const PracticeOptions& o) {
  PracticeScanner scanner(calibration, o);
  scanner.Scan(video, video_options);
  return scanner.Result();
}

Json PracticeScanner::SamplesJson() const {
  // Compact: one array per sample (an hour at 15 Hz is 54,000 of them).
  Json samples = Json::array();
  for (const Sample& s : samples_)
    samples.push_back(
        {s.time_s, s.on_board, s.on_board_x_m, s.in_air, s.in_water, s.on_deck, s.in_air_x_m});
  return {{"duration_s", duration_s_},
          {"frames_looked_at", frames_looked_at_},
          {"warnings", warnings_},
          {"samples", samples}};
}

void PracticeScanner::RestoreSamples(const Json& json) {
  try {
    samples_.clear();
    for (const Json& a : json.at("samples"))
      samples_.push_back({a.at(0).get<double>(), a.at(1).get<bool>(), a.at(2).get<double>(),
                          a.at(3).get<bool>(), a.at(4).get<bool>(), a.at(5).get<bool>(),
                          a.size() > 6 ? a.at(6).get<double>() : 0.0});
    duration_s_ = json.at("duration_s").get<double>();
    frames_looked_at_ = json.at("frames_looked_at").get<long>();
    warnings_ = json.at("warnings").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("the scan's saved samples are damaged ({})", e.what()), {},
                "delete the file to look at the recording again");
  }
  background_.reset();
  model_samples_ = 0;
}

Json FoundDiveJson(const FoundDive& d) {
  if (d.dry_land)
    return {
        {"surface", "floor"},     {"on_floor_s", d.on_board_s},     {"takeoff_s", d.takeoff_s},
        {"landing_s", d.entry_s}, {"clip_start_s", d.clip_start_s}, {"clip_end_s", d.clip_end_s}};
  return {{"on_board_s", d.on_board_s},
          {"takeoff_s", d.takeoff_s},
          {"entry_s", d.entry_s},
          {"clip_start_s", d.clip_start_s},
          {"clip_end_s", d.clip_end_s}};
}

FoundDive FoundDiveFromJson(const Json& j) {
  FoundDive d;
  d.dry_land = j.value("surface", "springboard") == "floor";
  d.on_board_s = j.at(d.dry_land ? "on_floor_s" : "on_board_s").get<double>();
  d.takeoff_s = j.at("takeoff_s").get<double>();
  d.entry_s = j.at(d.dry_land ? "landing_s" : "entry_s").get<double>();
  d.clip_start_s = j.at("clip_start_s").get<double>();
  d.clip_end_s = j.at("clip_end_s").get<double>();
  return d;
}

Json PracticeScanJson(const PracticeScan& scan) {
  Json dives = Json::array();
  for (const auto& d : scan.dives) dives.push_back(FoundDiveJson(d));
  Json rejected = Json::array();
  for (const auto& r : scan.rejected)
    rejected.push_back(
        {{"start_s", r.start_s}, {"end_s", r.end_s}, {"what", r.what}, {"why", r.why}});
  return {{"duration_s", scan.duration_s},
          {"frames_looked_at", scan.frames_looked_at},
          {"dives", dives},
          {"rejected", rejected}};
}

}  // namespace divelab::pipeline
