// The report a coach opens after the dive: one self-contained report.html
// (plots, key frames, timing, advice, the run), the data behind it as one
// JSON file, a TRC export of the landmarks, and an overlay video. It reads an
// analysis folder written by `divelab analyze` (the stage folders' files are
// the contract) and never changes what is already there.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace divelab::report {

/// Options of the report (command line of `divelab report` / `analyze`).
struct ReportOptions {
  /// Draw the key frames from the video (needs the analysed video).
  bool key_frames = true;
  /// Width the key frames are scaled down to (px); 160..3840.
  int key_frame_width_px = 720;
  /// JPEG quality of the key frames, 30..100.
  int jpeg_quality = 82;
  /// Write overlay.mp4 (needs the analysed video).
  bool overlay_video = true;
  /// The CG trace drawn behind the diver in the overlay (s); 0..10.
  double cg_trace_s = 1.0;
  /// The video, when it is no longer where the analysis found it.
  std::optional<std::filesystem::path> video;
  void Check() const;
};

/// The report's data, loaded from an analysis folder: the summary, every
/// plotted series, the optimisation table, the advice with its evidence, the
/// glossary illustrations and the run. Throws divelab::Error naming the file
/// when the folder is not an analysis or one of its files is malformed.
nlohmann::ordered_json LoadReportData(const std::filesystem::path& analysis_dir);

/// A key frame: which event, which video frame, and the JPEG drawn from it.
struct KeyFrame {
  std::string event;  // touchdown, max_depression, takeoff, apex, entry
  std::string label;  // "take-off", ...
  long frame = -1;
  double time_s = 0;
  std::string jpeg;  // the encoded picture (bytes)
};

/// Draws the key frames (skeleton, CG, joint angles) from `video`, streaming
/// it once. Events the analysis did not find are left out.
std::vector<KeyFrame> DrawKeyFrames(const std::filesystem::path& analysis_dir,
                                    const nlohmann::ordered_json& data,
                                    const std::filesystem::path& video,
                                    const ReportOptions& options);

/// What the page inlines: the charting library and the report's own script
/// and styles. Read from the data folder (models/web/ from scripts/setup).
struct ReportAssets {
  std::string chart_js, chart_css, report_js, report_css;
};
/// Loads the assets; a model error naming scripts/setup when uPlot is missing
/// or not the pinned file.
ReportAssets LoadReportAssets();

/// The page: everything inside, every text from a file escaped.
std::string RenderReportHtml(const nlohmann::ordered_json& data,
                             const std::vector<KeyFrame>& key_frames, const ReportAssets& assets);

/// Text escaped for HTML element content and attribute values.
std::string EscapeHtml(std::string_view text);
/// JSON text safe inside a <script> element (no "</script>", no "<!--").
std::string JsonForScript(const nlohmann::ordered_json& value);

/// The stick figure of an illustration id, as an SVG element; nullopt when
/// the id has no drawing in report/data/illustrations.yaml.
std::optional<std::string> IllustrationSvg(const std::string& id);
/// Every illustration id with a drawing.
std::vector<std::string> IllustrationIds();

/// The landmarks of an analysis in OpenSim's TRC format, in the plane of the
/// dive (X forward toward the water, Y up, Z 0), metres.
std::string LandmarksTrc(const std::filesystem::path& landmarks_csv);

/// What WriteReport wrote.
struct ReportFiles {
  std::filesystem::path html, data_json, trc, overlay;
  std::vector<std::string> warnings;
  double seconds = 0;
};

/// Writes report.html, report_data.json, landmarks.trc and (when asked and
/// the video is there) overlay.mp4 into the analysis folder, each atomically.
ReportFiles WriteReport(const std::filesystem::path& analysis_dir, const ReportOptions& options);

/// Writes the overlay video (see README): the original frames with the
/// skeleton coloured by confidence, the CG trace, the phase and time, the
/// board tip and the fitted flight parabola. Streams the video; H.264 through
/// the ffmpeg program when present, OpenCV's writer otherwise.
void WriteOverlayVideo(const std::filesystem::path& analysis_dir,
                       const nlohmann::ordered_json& data, const std::filesystem::path& video,
                       const ReportOptions& options, const std::filesystem::path& out);

/// Headless Chromium, when installed (nullopt otherwise).
std::optional<std::filesystem::path> FindChromium();
/// Prints report.html to PDF (A4) through headless Chromium; a resource error
/// when Chromium is missing or fails.
void RenderPdf(const std::filesystem::path& html, const std::filesystem::path& pdf);

}  // namespace divelab::report
