#include "core/landmark_track.h"
#include "core/numeric.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "core/csv.h"
#include "core/error.h"

namespace divelab {
namespace {

const std::array<std::string, 6> kSuffixes = {"_x_m", "_y_m", "_conf", "_x_px", "_y_px", "_filled"};

}  // namespace

bool LandmarkTrack::lost(size_t k) const {
  if (pose.empty() || pose[k] == PoseStatus::kSeen) return false;
  if (pose[k] == PoseStatus::kLost) return true;
  for (int l = 0; l < kLandmarkCount; ++l) {
    const auto& xs = !x_m[l].empty() ? x_m[l] : x_px[l];
    if (k < xs.size() && std::isfinite(xs[k])) return false;
  }
  return true;
}

const char* PoseStatusName(PoseStatus status) {
  switch (status) {
    case PoseStatus::kSeen:
      return "seen";
    case PoseStatus::kPredicted:
      return "predicted";
    case PoseStatus::kLost:
      return "lost";
  }
  return "seen";
}

namespace {

LandmarkTrack FromTable(const CsvTable& table) {
  LandmarkTrack track;
  track.source = table.source;
  const auto time_col = table.Column("time_s");
  if (!time_col) {
    throw Error("missing column 'time_s'", {.file = table.source, .line = table.header_line},
                "the first columns are frame (optional) and time_s (seconds)");
  }
  const auto frame_col = table.Column("frame");
  const auto board_col = table.Column("board_tip_y_m");
  const auto board_x_col = table.Column("board_tip_x_m");
  const auto pose_col = table.Column("pose");
  const auto sil_x_col = table.Column("silhouette_x_m");
  const auto sil_y_col = table.Column("silhouette_y_m");
  if (sil_x_col.has_value() != sil_y_col.has_value()) {
    throw Error(fmt::format("'{}' needs its partner column '{}'",
                            sil_x_col ? "silhouette_x_m" : "silhouette_y_m",
                            sil_x_col ? "silhouette_y_m" : "silhouette_x_m"),
                {.file = table.source, .line = table.header_line});
  }

  // Every other column must be <landmark><suffix>.
  for (size_t c = 0; c < table.header.size(); ++c) {
    const std::string& name = table.header[c];
    if (name == "time_s" || name == "frame" || name == "board_tip_y_m" || name == "board_tip_x_m" ||
        name == "pose" || name == "silhouette_x_m" || name == "silhouette_y_m") {
      continue;
    }
    bool ok = false;
    for (const auto& suffix : kSuffixes) {
      if (name.size() > suffix.size() && name.ends_with(suffix)) {
        const std::string lm = name.substr(0, name.size() - suffix.size());
        if (!LandmarkFromName(lm)) {
          throw Error(fmt::format("unknown landmark '{}' in column '{}'", lm, name),
                      {.file = table.source, .line = table.header_line},
                      "landmarks are ear_r, shoulder_r, elbow_r, wrist_r, fingertip_r, "
                      "shoulder_l, elbow_l, wrist_l, fingertip_l, hip_r, knee_r, ankle_r, toe_r, "
                      "knee_l, ankle_l, toe_l");
        }
        ok = true;
        break;
      }
    }
    if (!ok) {
      throw Error(fmt::format("unknown column '{}'", name),
                  {.file = table.source, .line = table.header_line},
                  "columns are time_s, frame, pose, <landmark>_x_m, <landmark>_y_m, "
                  "<landmark>_conf, <landmark>_x_px, <landmark>_y_px, <landmark>_filled, "
                  "board_tip_x_m, board_tip_y_m, silhouette_x_m and silhouette_y_m");
    }
  }

  std::array<size_t, kLandmarkCount> xc{}, yc{};
  std::array<std::optional<size_t>, kLandmarkCount> cc{}, pxc{}, pyc{}, fc{};
  for (int l = 0; l < kLandmarkCount; ++l) {
    const std::string base(LandmarkName(static_cast<Landmark>(l)));
    const auto x = table.Column(base + "_x_m");
    const auto y = table.Column(base + "_y_m");
    if (!x || !y) {
      throw Error(fmt::format("missing column '{}'", base + (x ? "_y_m" : "_x_m")),
                  {.file = table.source, .line = table.header_line},
                  "every landmark needs both _x_m and _y_m columns (cells may be empty)");
    }
    xc[l] = *x;
    yc[l] = *y;
    cc[l] = table.Column(base + "_conf");
    pxc[l] = table.Column(base + "_x_px");
    pyc[l] = table.Column(base + "_y_px");
    fc[l] = table.Column(base + "_filled");
    if (pxc[l].has_value() != pyc[l].has_value()) {
      throw Error(fmt::format("'{}' needs its partner column '{}'",
                              table.header[pxc[l] ? *pxc[l] : *pyc[l]],
                              base + (pxc[l] ? "_y_px" : "_x_px")),
                  {.file = table.source, .line = table.header_line});
    }
  }

  const size_t n = table.rows.size();
  if (n < kMinimumFrames) {
    throw Error(
        fmt::format("only {} frames; the kinematics stage needs at least {}", n, kMinimumFrames),
        {.file = table.source}, "give a longer recording");
  }
  track.time_s.resize(n);
  track.frame.resize(n);
  for (int l = 0; l < kLandmarkCount; ++l) {
    track.x_m[l].assign(n, kNaN);
    track.y_m[l].assign(n, kNaN);
    track.confidence[l].assign(n, 0.0);
    if (pxc[l]) {
      track.x_px[l].assign(n, kNaN);
      track.y_px[l].assign(n, kNaN);
    }
    if (fc[l]) track.filled[l].assign(n, 0);
  }
  if (board_col) track.board_tip_y_m.assign(n, kNaN);
  if (board_x_col) track.board_tip_x_m.assign(n, kNaN);
  if (pose_col) track.pose.assign(n, PoseStatus::kSeen);
  if (sil_x_col) {
    track.silhouette_x_m.assign(n, kNaN);
    track.silhouette_y_m.assign(n, kNaN);
  }

  for (size_t r = 0; r < n; ++r) {
    const int line = table.line_numbers[r];
    const auto t = ParseCsvNumber(table, r, *time_col);
    if (!t) {
      throw Error("time_s is empty", {.file = table.source, .line = line, .key = "time_s"},
                  "every row needs a time");
    }
    track.time_s[r] = *t;
    if (r > 0 && !(*t > track.time_s[r - 1])) {
      throw Error(
          fmt::format("time goes backwards or repeats ({} s after {} s)", *t, track.time_s[r - 1]),
          {.file = table.source, .line = line, .key = "time_s", .frame = (long)r},
          "rows must be in time order with distinct times");
    }
    long frame = static_cast<long>(r);
    if (frame_col) {
      const auto f = ParseCsvNumber(table, r, *frame_col);
      const auto whole = f ? AsFrameNumber(*f) : std::nullopt;
      if (!whole) {
        throw Error(fmt::format("frame must be a whole number in 0..{}", kMaxFrame),
                    {.file = table.source, .line = line, .key = "frame"});
      }
      frame = *whole;
      if (r > 0 && frame <= track.frame[r - 1]) {
        throw Error("frame numbers must increase",
                    {.file = table.source, .line = line, .key = "frame", .frame = frame});
      }
    }
    track.frame[r] = frame;
    for (int l = 0; l < kLandmarkCount; ++l) {
      const auto x = ParseCsvNumber(table, r, xc[l]);
      const auto y = ParseCsvNumber(table, r, yc[l]);
      double conf = 1.0;
      if (cc[l]) {
        const auto cv = ParseCsvNumber(table, r, *cc[l]);
        if (cv) {
          if (*cv < 0 || *cv > 1) {
            throw Error(fmt::format("confidence {} is outside [0, 1]", *cv),
                        {.file = table.source, .line = line, .key = table.header[*cc[l]]});
          }
          conf = *cv;
        }
      }
      if (x.has_value() != y.has_value()) {
        throw Error("x and y of a landmark must both be given or both be empty",
                    {.file = table.source, .line = line, .key = table.header[xc[l]]});
      }
      if (x) {
        track.x_m[l][r] = *x;
        track.y_m[l][r] = *y;
        track.confidence[l][r] = conf;
      }
      if (pxc[l]) {
        const auto u = ParseCsvNumber(table, r, *pxc[l]);
        const auto v = ParseCsvNumber(table, r, *pyc[l]);
        if (u && v) {
          track.x_px[l][r] = *u;
          track.y_px[l][r] = *v;
        }
      }
      if (fc[l]) {
        const auto f = ParseCsvNumber(table, r, *fc[l]);
        if (f && *f != 0 && *f != 1) {
          throw Error("a _filled flag must be 0 or 1",
                      {.file = table.source, .line = line, .key = table.header[*fc[l]]});
        }
        track.filled[l][r] = f && *f == 1 ? 1 : 0;
      }
    }
    if (pose_col) {
      const std::string& cell = table.rows[r][*pose_col];
      if (cell == "seen" || cell.empty()) {
        track.pose[r] = PoseStatus::kSeen;
      } else if (cell == "predicted") {
        track.pose[r] = PoseStatus::kPredicted;
      } else if (cell == "lost") {
        track.pose[r] = PoseStatus::kLost;
      } else {
        throw Error(fmt::format("pose '{}' is not seen, predicted or lost", cell),
                    {.file = table.source, .line = line, .key = "pose"});
      }
    }
    if (board_x_col) {
      const auto b = ParseCsvNumber(table, r, *board_x_col);
      if (b) track.board_tip_x_m[r] = *b;
    }
    if (board_col) {
      const auto b = ParseCsvNumber(table, r, *board_col);
      if (b) track.board_tip_y_m[r] = *b;
    }
    if (sil_x_col) {
      const auto x = ParseCsvNumber(table, r, *sil_x_col);
      const auto y = ParseCsvNumber(table, r, *sil_y_col);
      if (x.has_value() != y.has_value()) {
        throw Error(
            "a silhouette centroid needs both silhouette_x_m and silhouette_y_m",
            {.file = table.source, .line = line, .key = x ? "silhouette_y_m" : "silhouette_x_m"},
            "give both cells or neither");
      }
      if (x) {
        track.silhouette_x_m[r] = *x;
        track.silhouette_y_m[r] = *y;
      }
    }
  }
  if (const auto fault = FindTrackFault(track)) {
    throw Error(fault->message,
                {.file = table.source,
                 .line = table.line_numbers[fault->row],
                 .key = fault->column,
                 .frame = track.frame[fault->row]},
                fault->hint);
  }
  return track;
}

}  // namespace

std::optional<long> AsFrameNumber(double value) {
  if (!(value >= 0 && value <= kMaxFrame && std::floor(value) == value)) return std::nullopt;
  return static_cast<long>(value);
}

double MedianFrameInterval(const std::vector<double>& time_s) {
  std::vector<double> steps;
  for (size_t i = 1; i < time_s.size(); ++i) {
    const double dt = time_s[i] - time_s[i - 1];
    if (dt > 0) steps.push_back(dt);
  }
  return Median(std::move(steps));
}

std::optional<TrackFault> FindTrackFault(const LandmarkTrack& t) {
  const std::string units_hint =
      "give positions in metres from the board tip (divelab import converts cm, mm and pixels)";
  for (size_t r = 0; r < t.size(); ++r) {
    const double time = t.time_s[r];
    if (!std::isfinite(time))
      return TrackFault{r, "time_s", "the time is missing", "every row needs a time"};
    if (std::abs(time) > kMaxTimeS) {
      return TrackFault{
          r, "time_s", fmt::format("time {} s is more than a day from the recording's start", time),
          "give times in seconds from the start of the recording"};
    }
    if (r > 0 && !(time > t.time_s[r - 1])) {
      return TrackFault{
          r, "time_s",
          fmt::format("time goes backwards or repeats ({} s after {} s)", time, t.time_s[r - 1]),
          "rows must be in time order with distinct times"};
    }
    if (r < t.frame.size()) {
      if (t.frame[r] < 0 || t.frame[r] > kMaxFrame) {
        return TrackFault{r, "frame",
                          fmt::format("frame {} is outside 0..{}", t.frame[r], kMaxFrame),
                          "number the frames from 0"};
      }
      if (r > 0 && t.frame[r] <= t.frame[r - 1]) {
        return TrackFault{r, "frame", "frame numbers must increase", "number the frames in order"};
      }
    }
    for (int l = 0; l < kLandmarkCount; ++l) {
      const std::string base(LandmarkName(static_cast<Landmark>(l)));
      for (const auto& [v, axis] : {std::pair{t.x_m[l][r], "_x_m"}, {t.y_m[l][r], "_y_m"}}) {
        if (std::isfinite(v) && std::abs(v) > kMaxPlaneDistanceM) {
          return TrackFault{r, base + axis,
                            fmt::format("{} m is farther than {} m from the board tip: not metres?",
                                        v, kMaxPlaneDistanceM),
                            units_hint};
        }
      }
      if (!t.x_px[l].empty()) {
        for (const auto& [v, axis] : {std::pair{t.x_px[l][r], "_x_px"}, {t.y_px[l][r], "_y_px"}}) {
          if (std::isfinite(v) && std::abs(v) > kMaxImageCoordinatePx) {
            return TrackFault{r, base + axis, fmt::format("{} px is outside any image", v),
                              "give image positions in pixels"};
          }
        }
      }
    }
    for (const auto* c : {&t.silhouette_x_m, &t.silhouette_y_m}) {
      if (r < c->size() && std::isfinite((*c)[r]) && std::abs((*c)[r]) > kMaxPlaneDistanceM) {
        return TrackFault{r, c == &t.silhouette_x_m ? "silhouette_x_m" : "silhouette_y_m",
                          fmt::format("{} m from the board tip", (*c)[r]),
                          "give positions in metres in the plane of the dive"};
      }
    }
    for (const auto* tip : {&t.board_tip_x_m, &t.board_tip_y_m}) {
      if (r < tip->size() && std::isfinite((*tip)[r]) && std::abs((*tip)[r]) > 10) {
        return TrackFault{r, tip == &t.board_tip_x_m ? "board_tip_x_m" : "board_tip_y_m",
                          fmt::format("the board tip {} m from its rest position", (*tip)[r]),
                          "a springboard tip moves less than a metre; give metres"};
      }
    }
  }
  if (const double step = MedianFrameInterval(t.time_s);
      std::isfinite(step) && (step < kShortestFrameIntervalS || step > kLongestFrameIntervalS)) {
    return TrackFault{
        0, "time_s",
        fmt::format("the times step by {:g} s per frame, which is no camera's frame interval "
                    "({:g}..{:g} s): are they in {}?",
                    step, kShortestFrameIntervalS, kLongestFrameIntervalS,
                    step > kLongestFrameIntervalS ? "milliseconds" : "another unit"),
        "give times in seconds"};
  }
  return std::nullopt;
}

void CheckTrack(const LandmarkTrack& track) {
  if (const auto fault = FindTrackFault(track)) {
    const long frame =
        fault->row < track.frame.size() ? track.frame[fault->row] : static_cast<long>(fault->row);
    throw Error(fault->message, {.file = track.source, .key = fault->column, .frame = frame},
                fault->hint);
  }
}

LandmarkTrack ReadLandmarkCsv(const std::filesystem::path& path) {
  return FromTable(ReadCsv(path));
}

LandmarkTrack ParseLandmarkCsv(const std::string& text, const std::string& source) {
  return FromTable(ParseCsv(text, source));
}

std::string LandmarkCsvText(const LandmarkTrack& track) {
  std::vector<std::string> header = {"frame", "time_s"};
  if (!track.pose.empty()) header.push_back("pose");
  for (int l = 0; l < kLandmarkCount; ++l) {
    const std::string base(LandmarkName(static_cast<Landmark>(l)));
    header.push_back(base + "_x_m");
    header.push_back(base + "_y_m");
    header.push_back(base + "_conf");
    if (!track.x_px[l].empty()) {
      header.push_back(base + "_x_px");
      header.push_back(base + "_y_px");
    }
    if (!track.filled[l].empty()) header.push_back(base + "_filled");
  }
  if (!track.board_tip_x_m.empty()) header.push_back("board_tip_x_m");
  if (track.has_board()) header.push_back("board_tip_y_m");
  if (track.has_silhouette()) {
    header.push_back("silhouette_x_m");
    header.push_back("silhouette_y_m");
  }
  // A track that breaks its invariants is never written: every reader of
  // landmarks.csv would reject it.
  CheckTrack(track);
  CsvWriter w(header);
  for (size_t k = 0; k < track.size(); ++k) {
    std::vector<std::string> row = {std::to_string(track.frame[k]), FormatNumber(track.time_s[k])};
    if (!track.pose.empty()) row.push_back(PoseStatusName(track.pose[k]));
    auto add = [&](double v) { row.push_back(FormatNumber(v)); };
    for (int l = 0; l < kLandmarkCount; ++l) {
      const bool present = std::isfinite(track.x_m[l][k]) ||
                           (!track.x_px[l].empty() && std::isfinite(track.x_px[l][k]));
      add(track.x_m[l][k]);
      add(track.y_m[l][k]);
      add(present ? track.confidence[l][k] : kNaN);
      if (!track.x_px[l].empty()) {
        add(track.x_px[l][k]);
        add(track.y_px[l][k]);
      }
      if (!track.filled[l].empty()) add(track.filled[l][k]);
    }
    if (!track.board_tip_x_m.empty()) add(track.board_tip_x_m[k]);
    if (track.has_board()) add(track.board_tip_y_m[k]);
    if (track.has_silhouette()) {
      add(track.silhouette_x_m[k]);
      add(track.silhouette_y_m[k]);
    }
    w.AddCells(row);
  }
  return w.text();
}

std::string FrameRanges(const std::vector<long>& frames) {
  std::string out;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    if (!out.empty()) out += ", ";
    out += j == i ? fmt::format("{}", frames[i]) : fmt::format("{}-{}", frames[i], frames[j]);
    i = j + 1;
  }
  return out;
}

}  // namespace divelab
