// The tracks the drawings need, by frame, and the pose drawing shared by the
// key frames and the overlay video.
#include <openssl/evp.h>
#include <unistd.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>

#include "core/csv.h"
#include "core/error.h"
#include "core/input_file.h"
#include "report/report_internal.h"

namespace divelab::report {
namespace fs = std::filesystem;

namespace {

// The skeleton's bones, by landmark.
constexpr std::pair<Landmark, Landmark> kBones[] = {
    {Landmark::kEarR, Landmark::kShoulderR},    {Landmark::kShoulderR, Landmark::kElbowR},
    {Landmark::kElbowR, Landmark::kWristR},     {Landmark::kWristR, Landmark::kFingertipR},
    {Landmark::kShoulderL, Landmark::kElbowL},  {Landmark::kElbowL, Landmark::kWristL},
    {Landmark::kWristL, Landmark::kFingertipL}, {Landmark::kShoulderR, Landmark::kHipR},
    {Landmark::kShoulderL, Landmark::kHipR},    {Landmark::kHipR, Landmark::kKneeR},
    {Landmark::kKneeR, Landmark::kAnkleR},      {Landmark::kAnkleR, Landmark::kToeR},
    {Landmark::kHipR, Landmark::kKneeL},        {Landmark::kKneeL, Landmark::kAnkleL},
    {Landmark::kAnkleL, Landmark::kToeL},
};

// Confidence 0 -> red, 1 -> green (BGR).
cv::Scalar ConfidenceColour(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return {40, 60 + 195 * c, 255 * (1 - c)};
}

bool IsLeft(Landmark l) {
  switch (l) {
    case Landmark::kShoulderL:
    case Landmark::kElbowL:
    case Landmark::kWristL:
    case Landmark::kFingertipL:
    case Landmark::kKneeL:
    case Landmark::kAnkleL:
    case Landmark::kToeL:
      return true;
    default:
      return false;
  }
}

std::optional<double> Cell(const CsvTable& t, size_t row, const std::optional<size_t>& col) {
  if (!col) return std::nullopt;
  return ParseCsvNumber(t, row, *col);
}

}  // namespace

std::optional<cv::Point2d> FrameTracks::ToPixel(double x_m, double y_m, long frame) const {
  if (!calibration || !std::isfinite(x_m) || !std::isfinite(y_m)) return std::nullopt;
  const auto p = calibration->PlaneToPixel({x_m, y_m}, frame);
  if (!p || !std::isfinite(p->x) || !std::isfinite(p->y)) return std::nullopt;
  return p;
}

FrameTracks LoadFrameTracks(const fs::path& dir, const nlohmann::ordered_json& data) {
  FrameTracks t;
  const fs::path cal = dir / "calibration" / "calibration.json";
  if (fs::exists(cal)) t.calibration = capture::LoadCalibrationJson(cal);
  const DiveSummary summary =
      DiveSummary::FromJson(data["summary"], (dir / "summary.json").string());
  t.near_side = NearSide(summary);

  const fs::path lm_path = dir / "landmarks" / "landmarks.csv";
  if (!fs::exists(lm_path)) return t;
  const CsvTable lm = ReadCsv(lm_path);
  const auto frame_col = lm.Column("frame"), time_col = lm.Column("time_s");
  const auto pose_col = lm.Column("pose");
  const auto tip_x = lm.Column("board_tip_x_m"), tip_y = lm.Column("board_tip_y_m");
  for (size_t r = 0; r < lm.rows.size(); ++r) {
    const auto f = Cell(lm, r, frame_col);
    if (!f) continue;
    FrameTracks::Frame fr;
    fr.time_s = Cell(lm, r, time_col).value_or(0);
    const bool lost = pose_col && lm.rows[r][*pose_col] == "lost";
    for (int i = 0; i < kLandmarkCount && !lost; ++i) {
      const std::string name(LandmarkName(static_cast<Landmark>(i)));
      const auto x = Cell(lm, r, lm.Column(name + "_x_px"));
      const auto y = Cell(lm, r, lm.Column(name + "_y_px"));
      if (!x || !y) continue;
      FrameTracks::Point p{*x, *y, Cell(lm, r, lm.Column(name + "_conf")).value_or(1), false,
                           false};
      p.filled = Cell(lm, r, lm.Column(name + "_filled")).value_or(0) > 0.5;
      fr.points[static_cast<size_t>(i)] = p;
    }
    if (tip_x && tip_y) {
      const auto x = Cell(lm, r, tip_x), y = Cell(lm, r, tip_y);
      if (x && y) fr.board_tip_px = t.ToPixel(*x, *y, static_cast<long>(*f));
    }
    t.frames[static_cast<long>(*f)] = std::move(fr);
  }

  const fs::path kin_path = dir / "kinematics" / "kinematics.csv";
  if (fs::exists(kin_path)) {
    const CsvTable k = ReadCsv(kin_path);
    const auto fc = k.Column("frame"), pc = k.Column("phase");
    const auto cx = k.Column("cg_x_m"), cy = k.Column("cg_y_m");
    for (size_t r = 0; r < k.rows.size(); ++r) {
      const auto f = Cell(k, r, fc);
      if (!f) continue;
      auto it = t.frames.find(static_cast<long>(*f));
      if (it == t.frames.end()) continue;
      if (pc) it->second.phase = k.rows[r][*pc];
      const auto x = Cell(k, r, cx), y = Cell(k, r, cy);
      if (x && y) it->second.cg_px = t.ToPixel(*x, *y, static_cast<long>(*f));
      for (const char* joint : {"shoulder", "elbow", "hip", "knee", "ankle"}) {
        const auto a = Cell(k, r, k.Column(std::string(joint) + "_" + t.near_side + "_deg"));
        if (a) it->second.angles_deg[joint] = *a;
      }
    }
  }
  // A far-side landmark the digitiser could not see, drawn where the
  // kinematics put it (the near side's stand-in), so the coach sees which
  // points are not measured.
  const fs::path smooth_path = dir / "kinematics" / "landmarks_smoothed.csv";
  if (fs::exists(smooth_path) && t.calibration) {
    const CsvTable s = ReadCsv(smooth_path);
    const auto fc = s.Column("frame");
    for (size_t r = 0; r < s.rows.size(); ++r) {
      const auto f = Cell(s, r, fc);
      if (!f) continue;
      auto it = t.frames.find(static_cast<long>(*f));
      if (it == t.frames.end() || !it->second.cg_px) continue;  // no pose in this frame
      for (int i = 0; i < kLandmarkCount; ++i) {
        const auto l = static_cast<Landmark>(i);
        if (IsLeft(l) != (t.near_side == "r") || it->second.points[static_cast<size_t>(i)])
          continue;
        const std::string name(LandmarkName(l));
        const auto x = Cell(s, r, s.Column(name + "_x_m")), y = Cell(s, r, s.Column(name + "_y_m"));
        if (!x || !y) continue;
        if (const auto p = t.ToPixel(*x, *y, static_cast<long>(*f)))
          it->second.points[static_cast<size_t>(i)] =
              FrameTracks::Point{p->x, p->y, 0, false, true};
      }
    }
  }
  const fs::path flight_path = dir / "kinematics" / "flight.json";
  if (fs::exists(flight_path)) {
    const auto f = LoadJson(flight_path, "analysis file", "re-run `divelab analyze`");
    if (f.value("valid", false) && f.contains("fit")) {
      const auto& fit = f["fit"];
      t.flight.valid = true;
      t.flight.takeoff_time_s = f.value("takeoff_time_s", 0.0);
      t.flight.x_m = fit.value("takeoff_x_m", 0.0);
      t.flight.y_m = fit.value("takeoff_y_m", 0.0);
      t.flight.vx = fit.value("takeoff_vx_m_per_s", 0.0);
      t.flight.vy = fit.value("takeoff_vy_m_per_s", 0.0);
      t.flight.g = f.value("gravity_m_per_s2", 9.81);
      t.flight.end_time_s = summary.entry_time_s && std::isfinite(summary.entry_time_s->value)
                                ? summary.entry_time_s->value
                                : t.flight.takeoff_time_s + 3;
    }
  }
  return t;
}

void DrawPose(cv::Mat& image, const FrameTracks::Frame& frame, cv::Point2d origin, double scale,
              bool angles, bool near_left) {
  const double w = std::max(1.0, image.cols / 480.0);
  auto at = [&](const FrameTracks::Point& p) {
    return (cv::Point2d(p.x_px, p.y_px) - origin) * scale;
  };
  for (const auto& [a, b] : kBones) {
    const auto& pa = frame.points[static_cast<size_t>(a)];
    const auto& pb = frame.points[static_cast<size_t>(b)];
    if (!pa || !pb) continue;
    const bool stand_in = pa->substituted || pb->substituted;
    const cv::Scalar colour = stand_in ? cv::Scalar(200, 200, 200)
                                       : ConfidenceColour(std::min(pa->confidence, pb->confidence));
    cv::line(image, at(*pa), at(*pb), colour, static_cast<int>(std::lround(stand_in ? w : 2 * w)),
             cv::LINE_AA);
  }
  for (const auto& p : frame.points) {
    if (!p) continue;
    const cv::Point2d c = at(*p);
    const int r = static_cast<int>(std::lround(3 * w));
    if (p->substituted) {
      // A stand-in: a grey cross, not a measured point.
      cv::drawMarker(image, c, {200, 200, 200}, cv::MARKER_TILTED_CROSS, 3 * r, 1, cv::LINE_AA);
    } else if (p->filled) {
      cv::rectangle(image, c - cv::Point2d(r, r), c + cv::Point2d(r, r), {0, 165, 255}, 1,
                    cv::LINE_AA);
    } else {
      cv::circle(image, c, r, ConfidenceColour(p->confidence), cv::FILLED, cv::LINE_AA);
    }
  }
  if (frame.cg_px) {
    const cv::Point2d c = (*frame.cg_px - origin) * scale;
    const int r = static_cast<int>(std::lround(6 * w));
    cv::circle(image, c, r, {255, 255, 255}, cv::FILLED, cv::LINE_AA);
    cv::circle(image, c, r, {0, 0, 0}, 1, cv::LINE_AA);
    cv::line(image, c - cv::Point2d(r, 0), c + cv::Point2d(r, 0), {0, 0, 0}, 1, cv::LINE_AA);
    cv::line(image, c - cv::Point2d(0, r), c + cv::Point2d(0, r), {0, 0, 0}, 1, cv::LINE_AA);
  }
  if (!angles) return;
  const std::map<std::string, Landmark> joint_at = {
      {"shoulder", near_left ? Landmark::kShoulderL : Landmark::kShoulderR},
      {"elbow", near_left ? Landmark::kElbowL : Landmark::kElbowR},
      {"hip", Landmark::kHipR},  // one hip landmark
      {"knee", near_left ? Landmark::kKneeL : Landmark::kKneeR},
      {"ankle", near_left ? Landmark::kAnkleL : Landmark::kAnkleR}};
  for (const auto& [joint, deg] : frame.angles_deg) {
    const auto& p = frame.points[static_cast<size_t>(joint_at.at(joint))];
    if (!p) continue;
    const std::string text = std::to_string(static_cast<int>(std::lround(deg)));
    const cv::Point org(static_cast<int>(at(*p).x + 6 * w), static_cast<int>(at(*p).y - 4 * w));
    const double fs = 0.4 * w;
    cv::putText(image, text, org, cv::FONT_HERSHEY_SIMPLEX, fs, {0, 0, 0}, static_cast<int>(3 * w),
                cv::LINE_AA);
    cv::putText(image, text, org, cv::FONT_HERSHEY_SIMPLEX, fs, {255, 255, 255},
                static_cast<int>(w), cv::LINE_AA);
  }
}

std::string Base64(std::string_view bytes) {
  // OpenSSL's encoder (already linked for SHA-256) rather than our own.
  std::string out(4 * ((bytes.size() + 2) / 3) + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(bytes.data()),
                                static_cast<int>(bytes.size()));
  out.resize(static_cast<size_t>(n));
  return out;
}

std::optional<fs::path> FindProgram(const std::vector<std::string>& names) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  for (const auto& name : names) {
    std::string p = path;
    size_t start = 0;
    while (start <= p.size()) {
      const size_t end = p.find(':', start);
      const fs::path dir =
          p.substr(start, end == std::string::npos ? std::string::npos : end - start);
      const fs::path candidate = dir / name;
      if (!dir.empty() && access(candidate.c_str(), X_OK) == 0) return candidate;
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  return std::nullopt;
}

}  // namespace divelab::report
