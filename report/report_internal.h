// Shared by the report's files: the per-frame tracks the key frames and the
// overlay draw, and small helpers. Not part of the report's public interface.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "capture/calibration.h"
#include "core/body.h"
#include "core/dive_summary.h"
#include "report/report.h"

namespace divelab::report {

/// What the drawings need of an analysis, by video frame.
struct FrameTracks {
  struct Point {
    double x_px = 0, y_px = 0, confidence = 0;
    bool filled = false;       // interpolated over a short gap by the digitiser
    bool substituted = false;  // a hidden far-side point: the kinematics' stand-in
  };
  struct Frame {
    double time_s = 0;
    std::string phase;
    std::array<std::optional<Point>, kLandmarkCount> points;
    std::optional<cv::Point2d> cg_px, board_tip_px;
    std::map<std::string, double> angles_deg;  // near-side joint -> angle
  };
  std::map<long, Frame> frames;
  std::optional<capture::CalibrationResult> calibration;
  std::string near_side = "r";
  /// The fitted flight (plane metres; valid when fitted).
  struct Flight {
    bool valid = false;
    double takeoff_time_s = 0, x_m = 0, y_m = 0, vx = 0, vy = 0, g = 9.81, end_time_s = 0;
  } flight;

  const Frame* At(long frame) const {
    const auto it = frames.find(frame);
    return it == frames.end() ? nullptr : &it->second;
  }
  /// Plane metres -> pixels of `frame`'s picture (a camera that moves has
  /// its own per frame; -1: the first frame's), when the analysis was
  /// calibrated.
  std::optional<cv::Point2d> ToPixel(double x_m, double y_m, long frame = -1) const;
};

/// The body side facing the camera ("r" or "l"): the one with fewer
/// substituted samples in summary.json.
std::string NearSide(const DiveSummary& summary);

/// Reads landmarks/landmarks.csv, kinematics/ (table, smoothed landmarks,
/// flight) and calibration/ of an analysis.
FrameTracks LoadFrameTracks(const std::filesystem::path& analysis_dir,
                            const nlohmann::ordered_json& data);

/// DrawKeyFrames and WriteOverlayVideo on tracks already loaded (WriteReport
/// loads them once for both).
std::vector<KeyFrame> DrawKeyFrames(const FrameTracks& tracks, const nlohmann::ordered_json& data,
                                    const std::filesystem::path& video,
                                    const ReportOptions& options);
void WriteOverlayVideo(const FrameTracks& tracks, const std::filesystem::path& video,
                       const ReportOptions& options, const std::filesystem::path& out);

/// Draws the skeleton (by confidence; filled and substituted points marked)
/// and the CG of `frame` onto `image`: a video pixel p is drawn at
/// (p - origin) * scale (a crop scaled).
void DrawPose(cv::Mat& image, const FrameTracks::Frame& frame, cv::Point2d origin, double scale,
              bool angles, bool near_left);

/// "'sha256-…'" of a script, for a page's Content-Security-Policy.
std::string CspHash(std::string_view script);

/// Base64 of bytes (for data: URIs).
std::string Base64(std::string_view bytes);

/// The first of `names` found on PATH.
std::optional<std::filesystem::path> FindProgram(const std::vector<std::string>& names);

}  // namespace divelab::report
