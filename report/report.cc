// WriteReport and what it needs: the options, the inlined assets, the TRC
// export and the PDF through headless Chromium.
#include "report/report.h"

#include <chrono>
#include <cstdlib>
#include <future>

#include <fmt/format.h>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/data_path.h"
#include "core/error.h"
#include "core/hash.h"
#include "core/input_file.h"
#include "core/subprocess.h"
#include "report/report_internal.h"

namespace divelab::report {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

// The pinned uPlot files (scripts/setup checks the same digests).
constexpr const char* kChartJsSha256 =
    "19c8d4c6ad88929a79f4ae49d6f7161566dfd0ba3d15cc495e974f787eb78f1f";
constexpr const char* kChartCssSha256 =
    "df630c6a8d6f8eeaff264b50f73ce5b114f646ffd9a0bb74f049b0a00135fa04";

std::string PinnedAsset(const char* relative, const char* sha256) {
  const fs::path path = DataPath(relative);
  const std::string text = ReadInputFile(path, "charting library file",
                                         "run scripts/setup (it fetches uPlot)", ErrorKind::kModel);
  if (Sha256OfText(text) != sha256)
    throw ModelError("the charting library file is not the pinned uPlot 1.6.32",
                     {.file = path.string()}, "run scripts/setup again to fetch it afresh");
  return text;
}

}  // namespace

void ReportOptions::Check() const {
  RequireRange(key_frame_width_px, 160, 3840, "--key-frame-width", "px");
  RequireRange(jpeg_quality, 30, 100, "--jpeg-quality");
  RequireRange(cg_trace_s, 0, 10, "--cg-trace", "s");
}

ReportAssets LoadReportAssets() {
  ReportAssets a;
  a.chart_js = PinnedAsset("models/web/uPlot.iife.min.js", kChartJsSha256);
  a.chart_css = PinnedAsset("models/web/uPlot.min.css", kChartCssSha256);
  const char* hint = "restore report/web/ from the repository";
  a.report_js =
      ReadInputFile(DataPath("report/web/report.js"), "report script", hint, ErrorKind::kModel);
  a.report_css =
      ReadInputFile(DataPath("report/web/report.css"), "report styles", hint, ErrorKind::kModel);
  // "</script" or "</style" inside an inlined file would end its element early.
  for (const auto* text : {&a.chart_js, &a.report_js, &a.chart_css, &a.report_css})
    if (text->find("</script") != std::string::npos || text->find("</style") != std::string::npos)
      throw ModelError("a report asset contains an end tag and cannot be inlined", {}, hint);
  return a;
}

std::string LandmarksTrc(const fs::path& landmarks_csv) {
  const CsvTable t = ReadCsv(landmarks_csv);
  const auto fc = t.Column("frame"), tc = t.Column("time_s");
  if (!tc) throw Error("no time_s column", {.file = landmarks_csv.string()});
  std::vector<double> times;
  for (size_t r = 0; r < t.rows.size(); ++r)
    if (const auto v = ParseCsvNumber(t, r, *tc)) times.push_back(*v);
  const double rate = times.size() > 1 ? (times.size() - 1) / (times.back() - times.front()) : 0.0;
  std::string out = "PathFileType\t4\t(X/Y/Z)\tlandmarks.trc\n";
  out +=
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
      "OrigNumFrames\n";
  out += fmt::format("{}\t{}\t{}\t{}\tm\t{}\t1\t{}\n", FormatNumber(rate), FormatNumber(rate),
                     t.rows.size(), kLandmarkCount, FormatNumber(rate), t.rows.size());
  out += "Frame#\tTime";
  std::string axes = "\t";
  for (int i = 0; i < kLandmarkCount; ++i) {
    out += "\t" + std::string(LandmarkName(static_cast<Landmark>(i))) + "\t\t";
    axes += fmt::format("\tX{0}\tY{0}\tZ{0}", i + 1);
  }
  out += "\n" + axes + "\n\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const auto time = ParseCsvNumber(t, r, *tc);
    if (!time) continue;
    const auto frame = fc ? ParseCsvNumber(t, r, *fc) : std::optional<double>(r);
    out += FormatNumber(frame.value_or(static_cast<double>(r))) + "\t" + FormatNumber(*time);
    for (int i = 0; i < kLandmarkCount; ++i) {
      const std::string name(LandmarkName(static_cast<Landmark>(i)));
      const auto xc = t.Column(name + "_x_m"), yc = t.Column(name + "_y_m");
      const auto x = xc ? ParseCsvNumber(t, r, *xc) : std::nullopt;
      const auto y = yc ? ParseCsvNumber(t, r, *yc) : std::nullopt;
      if (x && y)
        out += "\t" + FormatNumber(*x) + "\t" + FormatNumber(*y) + "\t0";
      else
        out += "\t\t\t";
    }
    out += "\n";
  }
  return out;
}

std::optional<fs::path> FindChromium() {
  if (const char* env = std::getenv("DIVELAB_CHROMIUM"); env && *env) return fs::path(env);
  return FindProgram({"chromium", "chromium-browser", "google-chrome"});
}

void RenderPdf(const fs::path& html, const fs::path& pdf) {
  const auto chromium = FindChromium();
  if (!chromium)
    throw ResourceError("--pdf needs Chromium, which is not installed", {},
                        "install Debian's chromium package (scripts/setup does), or print "
                        "report.html from a browser");
  const fs::path tmp = pdf.string() + ".tmp.pdf";
  const fs::path profile = pdf.string() + ".chromium-profile";
  // Headless, offline, a fresh profile, no first-run or background traffic.
  const int rc = RunProgram(
      {"timeout", "120", chromium->string(), "--headless", "--no-sandbox", "--disable-gpu",
       "--no-first-run", "--disable-background-networking", "--disable-component-update",
       "--disable-sync", "--user-data-dir=" + profile.string(), "--no-pdf-header-footer",
       "--run-all-compositor-stages-before-draw", "--virtual-time-budget=10000",
       "--print-to-pdf=" + tmp.string(), "file://" + fs::absolute(html).string()},
      {.quiet = true});  // Chromium's chatter goes nowhere; its exit status says
  std::error_code ec;
  fs::remove_all(profile, ec);
  if (rc != 0 || !fs::exists(tmp) || fs::file_size(tmp) == 0) {
    fs::remove(tmp, ec);
    throw ResourceError(fmt::format("Chromium could not print the report (exit {})", rc),
                        {.file = html.string()}, "open report.html in a browser and print it");
  }
  fs::rename(tmp, pdf, ec);
  if (ec) throw ResourceError("cannot move the PDF into place: " + ec.message(), {.file = pdf});
}

namespace {

ReportFiles WriteReportFiles(const fs::path& dir, const ReportOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ReportFiles files;
  const Json data = LoadReportData(dir);
  const ReportAssets assets = LoadReportAssets();
  // The video: where the analysis found it, or --video; checked to be that video.
  std::optional<fs::path> video = options.video;
  if (!video && data["summary"].contains("video") && data["summary"]["video"].is_string())
    video = fs::path(data["summary"]["video"].get<std::string>());
  const bool want_video = options.key_frames || options.overlay_video;
  if (want_video && video && !fs::exists(*video)) {
    if (options.video)
      throw Error("the video " + video->string() + " does not exist", {.file = video->string()},
                  "check the --video path");
    files.warnings.push_back("the analysed video " + video->string() +
                             " is not there: no key frames or overlay (give it with --video)");
    video.reset();
  }
  if (want_video && video) {
    const std::string expected = data["summary"].value("video_sha256", "");
    if (!expected.empty() && Sha256OfFile(*video) != expected)
      throw Error("the video " + video->string() + " is not the one this analysis was made from",
                  {.file = video->string()},
                  "give the analysed video with --video, or re-run `divelab analyze` on this one");
  }
  std::optional<FrameTracks> tracks;
  if (want_video && video) tracks = LoadFrameTracks(dir, data);
  // The overlay (a decode, a draw and an H.264 encode of every frame) is
  // written while the key frames and the page are made: it needs nothing of
  // theirs, and the two together take what the overlay alone did.
  std::future<void> overlay;
  if (options.overlay_video && tracks && fs::exists(dir / "landmarks" / "landmarks.csv")) {
    files.overlay = dir / "overlay.mp4";
    overlay = std::async(std::launch::async,
                         [&] { WriteOverlayVideo(*tracks, *video, options, files.overlay); });
  }
  std::vector<KeyFrame> key_frames;
  if (options.key_frames && tracks) key_frames = DrawKeyFrames(*tracks, data, *video, options);
  files.html = dir / "report.html";
  files.data_json = dir / "report_data.json";
  files.trc = dir / "landmarks.trc";
  WriteFileAtomically(files.data_json, data.dump() + "\n");  // compact: mostly number arrays
  if (fs::exists(dir / "landmarks" / "landmarks.csv"))
    WriteFileAtomically(files.trc, LandmarksTrc(dir / "landmarks" / "landmarks.csv"));
  else
    files.trc.clear();
  WriteFileAtomically(files.html, RenderReportHtml(data, key_frames, assets));
  if (overlay.valid()) overlay.get();
  files.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return files;
}

}  // namespace

ReportFiles WriteReport(const fs::path& dir, const ReportOptions& options) {
  options.Check();
  try {
    return WriteReportFiles(dir, options);
  } catch (const nlohmann::json::exception& e) {
    // A stage file edited by hand, or from another version: a value of the
    // wrong type where the report reads it.
    throw Error(std::string("a file of the analysis folder holds a value of the wrong type (") +
                    e.what() + ")",
                {.file = dir.string()}, "re-run `divelab analyze` into this folder");
  }
}

}  // namespace divelab::report
