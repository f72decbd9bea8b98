// divelab analyze end to end, per stage, on a rendered dive:
//   BM_Analyze/0   the demo dive (configs/synth/forward_dive_pike.yaml: 2.2 s at
//                  100 fps, 1280x720), BlazePose full model, no optimisation
//   BM_Analyze/1   the same with the timing optimisation
//   BM_AnalyzeLong a 1920x1080, 100 fps clip of a standing back press (5 s on the
//                  board, the longest stand the renderer makes, then the dive: about
//                  700 frames, 4.3 GB of decoded frames): the process's peak
//                  resident memory (the stages stream the video)
//   BM_AnalyzeMinute  a minute at 1920x1080: the demo dive scaled up with its first
//                  frame held 57.8 s before it (ffmpeg's tpad; 6,001 frames at 100
//                  fps), run as `divelab analyze` (the optimisation, the report and
//                  the overlay): its wall time and the peak resident memory of the
//                  divelab process and the encoder it starts (issue 30: under 500 MB)
// Counters: seconds per stage, the clip's duration, the ratio of wall time to
// the clip's duration, and the peak resident set (MB) after the run.
//   BM_AnalyzeWithoutTags/C  the demo dive as a coach's clip without tags (the
//                  scale from the flight's fall, the board's tip clicked, the
//                  board's end followed in the picture), with the report and
//                  the overlay: C = 0 filmed still, C = 1 by a camera panning
//                  4 deg/s and zooming 8 % a second (calibration.camera:
//                  registered): the two's wall times give what the registration
//                  adds to analyze (issue 26)
//   BM_Report      the report of a 3 s standing dive (1280x720, 100 fps; analysed
//                  once, without optimisation): report.html with its five key
//                  frames, report_data.json and landmarks.trc; counters: the
//                  page's size (MB)
//   BM_ReportOverlay  the same with overlay.mp4 (H.264 through ffmpeg)
//   BM_Batch/J     `divelab batch --jobs J` on a session of four copies of the demo
//                  dive (BlazePose, report and overlay, no optimisation): counter
//                  videos_per_minute; J = 1 and 2 on a 2-core machine give the
//                  parallel speed-up
//   build/bench/analyze_bench --benchmark_filter=BM_Analyze/0
//   build/bench/analyze_bench --benchmark_filter=BM_AnalyzeLong   (minutes: renders 1800 frames)
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/config.h"
#include "core/progress.h"
#include "pipeline/analyze.h"
#include "pipeline/options.h"
#include "report/report.h"
#include "synth/landmark_dive.h"
#include "synth/scene.h"

namespace {

using namespace divelab;
namespace fs = std::filesystem;

struct Clip {
  fs::path dir;
  double duration_s = 0;
};

// Renders the scene `config` describes into a fresh folder, with the config a
// coach would write for it (the tags' calibration and the board's height;
// BlazePose is the default backend).
Clip RenderClip(Config& config, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("divelab_analyze_bench_" + std::to_string(::getpid()) + "_" + name);
  fs::create_directories(dir);
  synth::LandmarkDiveOptions m;
  synth::SceneOptions scene;
  ReadOptions(config, [&](const ConfigSection& root) {
    m = synth::ReadLandmarkDiveOptions(root);
    scene = synth::ReadSceneOptions(root);
    return 0;
  });
  auto dive = synth::MakeLandmarkDive(m);
  const auto truth = synth::RenderScene(scene, dive, m, dir / "video.mp4");
  synth::WriteSceneTruth(dir, dive, m, scene, truth, config.EffectiveYaml());
  std::ofstream(dir / "analyze.yaml")
      << std::ifstream(dir / "calibration.yaml").rdbuf() << "board:\n  height_above_water_m: 1.0\n";
  return Clip{dir, dive.track.time_s.back() - dive.track.time_s.front()};
}

// The demo dive, filmed still or panning and zooming (scene.camera_path), with
// a config without tags: notags.yaml.
Clip RenderWithoutTags(bool panning) {
  const fs::path demo = fs::path(DIVELAB_SOURCE_DIR) / "configs/synth/forward_dive_pike.yaml";
  std::string yaml = (std::ostringstream() << std::ifstream(demo).rdbuf()).str();
  const std::string tilt = "\n  tilt_deg: 0";
  const size_t at = yaml.find(tilt);
  if (at == std::string::npos) throw std::runtime_error("no tilt_deg: 0 in " + demo.string());
  if (panning)
    yaml.insert(at + tilt.size(), "\n  camera_path: {pan_deg_per_s: 4, zoom_per_s: 0.08}");
  const std::string name = panning ? "panning" : "still";
  Clip clip = RenderClip(*Config::FromString(yaml, name + ".yaml"), name);
  // The board's tip where the first frame shows it (the plane's origin).
  const auto truth = nlohmann::json::parse(std::ifstream(clip.dir / "truth.json"));
  const auto& h = truth["camera"]["plane_to_undistorted_pixel"];
  const double w = h[2][2].get<double>();
  std::ofstream(clip.dir / "notags.yaml")
      << "board:\n  height_above_water_m: 1.0\ncalibration:\n  camera: "
      << (panning ? "registered" : "static")
      << "\n  board_tip: {x_px: " << h[0][2].get<double>() / w
      << ", y_px: " << h[1][2].get<double>() / w << "}\n";
  return clip;
}

// A standing pike dive with the demo scene's tags and board tag, `stand_s`
// on the board before the press, at `height` lines and `fps`.
Clip RenderStanding(const std::string& name, int height, double fps, double stand_s) {
  const int width = height * 16 / 9;
  const std::string yaml =
      "motion: {takeoff: standing, stand_s: " + std::to_string(stand_s) +
      ", flight_s: 1.3, flight_position: pike, position_reached_s: 0.25,\n"
      "         kickout_s: 0.6, entry: head, takeoff_angular_momentum_kg_m2_per_s: 19}\n"
      "camera: {sample_rate_hz: " +
      std::to_string(fps) +
      "}\n"
      "scene:\n  width: " +
      std::to_string(width) + "\n  height: " + std::to_string(height) +
      "\n  focal_px: " + std::to_string(1400 * height / 720) +
      "\n  distance_m: 10\n  aim_x_m: 0.0\n  aim_y_m: 1.0\n  sensor_noise_sd: 2\n"
      "  tags: {pole_x_m: 1.8, ids: [0, 1, 2, 3, 4], heights_m: [-0.6, 0.0, 0.6, 1.2, 1.8],\n"
      "         size_m: 0.2, extra: [[5, 0.2, -3.6, 0.5], [6, 0.2, -3.6, 1.1]],\n"
      "         board_tag: true, board_tag_id: 20, board_tag_size_m: 0.16}\n";
  return RenderClip(*Config::FromString(yaml, name + ".yaml"), name);
}

// The demo dive itself (configs/synth/forward_dive_pike.yaml: 1280x720, 100 fps).
const Clip& Short() {
  static const Clip c = RenderClip(
      *Config::Load(fs::path(DIVELAB_SOURCE_DIR) / "configs/synth/forward_dive_pike.yaml"), "demo");
  return c;
}

double PeakRssMb() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // kB on Linux
}

// One analysis of a rendered clip into clip.dir/analysis (replaced).
// With `config_file` and `report_after` as `divelab analyze` with its report:
// then the report draws the overlay, and digitize does not draw one too.
pipeline::Analysis AnalyseClip(const Clip& clip, bool optimise,
                               const std::string& config_file = "analyze.yaml",
                               bool report_after = false) {
  std::unique_ptr<Config> config;
  auto options = pipeline::LoadPipelineOptions((clip.dir / config_file).string(), &config);
  if (report_after) options.digitize.overlay = false;
  pipeline::AnalysisInputs in;
  in.video = clip.dir / "video.mp4";
  in.out_dir = clip.dir / "analysis";
  in.effective_config_yaml = config->EffectiveYaml();
  pipeline::AnalysisControl control;
  control.optimise = optimise;
  ProgressSink quiet;
  fs::remove_all(in.out_dir);
  return pipeline::Analyze(options, in, control, quiet);
}

void RunAnalysis(benchmark::State& state, const Clip& clip, bool optimise) {
  std::map<std::string, double> seconds;
  double total = 0;
  int runs = 0;
  for (auto _ : state) {
    const auto a = AnalyseClip(clip, optimise);
    for (const auto& s : a.stages) {
      seconds[std::string(pipeline::StageName(s.stage))] += s.seconds;
      total += s.seconds;
    }
    ++runs;
  }
  for (const auto& [stage, s] : seconds) state.counters[stage + "_s"] = s / runs;
  state.counters["clip_s"] = clip.duration_s;
  state.counters["wall_per_clip_s"] = total / runs / clip.duration_s;
  state.counters["peak_rss_mb"] = PeakRssMb();
}

// A session folder of four copies of the demo dive (copies, not links: each
// video is hashed and read as a coach's would be).
const fs::path& Session() {
  static const fs::path dir = [] {
    const fs::path d = Short().dir / "session";
    fs::create_directories(d);
    for (int i = 1; i <= 4; ++i)
      fs::copy_file(Short().dir / "video.mp4", d / ("dive" + std::to_string(i) + ".mp4"),
                    fs::copy_options::overwrite_existing);
    return d;
  }();
  return dir;
}

void BM_Batch(benchmark::State& state) {
  const fs::path out = Short().dir / "batch";
  const std::string cmd = std::string(DIVELAB_BINARY) + " batch " + Session().string() + " --out " +
                          out.string() + " --config " + (Short().dir / "analyze.yaml").string() +
                          " --jobs " + std::to_string(state.range(0)) +
                          " --force --no-history --no-optimise > /dev/null 2>&1";
  double seconds = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    if (std::system(cmd.c_str()) != 0) state.SkipWithError("the batch failed");
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  state.counters["videos_per_minute"] =
      4.0 * 60.0 * static_cast<double>(state.iterations()) / seconds;
}
BENCHMARK(BM_Batch)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void BM_Analyze(benchmark::State& state) { RunAnalysis(state, Short(), state.range(0) != 0); }
BENCHMARK(BM_Analyze)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1);

// Wall time of the whole command's work: the analysis, then the report and
// the overlay (as `divelab analyze` writes them).
void BM_AnalyzeWithoutTags(benchmark::State& state) {
  static const Clip still = RenderWithoutTags(false), panning = RenderWithoutTags(true);
  const Clip& clip = state.range(0) != 0 ? panning : still;
  double wall = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    AnalyseClip(clip, false, "notags.yaml", true);
    report::WriteReport(clip.dir / "analysis", report::ReportOptions{});
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  state.counters["wall_s"] = wall / static_cast<double>(state.iterations());
  state.counters["wall_per_clip_s"] =
      wall / static_cast<double>(state.iterations()) / clip.duration_s;
}
BENCHMARK(BM_AnalyzeWithoutTags)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

// Runs `command` through /bin/sh, and returns the peak resident memory (MB)
// of it and of the processes it waited for (wait4's; the largest one's, not
// their sum).
double RunForPeakRssMb(const std::string& command) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  if (pid < 0 || ::wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) ||
      WEXITSTATUS(status) != 0)
    throw std::runtime_error("failed: " + command);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

void BM_AnalyzeMinute(benchmark::State& state) {
  static const fs::path dir = [] {
    const fs::path d = Short().dir / "minute";
    fs::create_directories(d);
    const std::string pad = "ffmpeg -v error -y -i " + (Short().dir / "video.mp4").string() +
                            " -vf scale=1920:1080,tpad=start_duration=57.84:start_mode=clone "
                            "-c:v libx264 -crf 18 -preset veryfast -pix_fmt yuv420p " +
                            (d / "video.mp4").string();
    if (std::system(pad.c_str()) != 0) throw std::runtime_error("failed: " + pad);
    return d;
  }();
  const std::string analyze =
      std::string(DIVELAB_BINARY) + " analyze " + (dir / "video.mp4").string() + " --config " +
      (Short().dir / "analyze.yaml").string() + " --dive 101B --no-history --out " +
      (dir / "analysis").string() + " < /dev/null > /dev/null 2>&1";
  double wall = 0, peak = 0;
  for (auto _ : state) {
    fs::remove_all(dir / "analysis");
    const auto start = std::chrono::steady_clock::now();
    peak = std::max(peak, RunForPeakRssMb(analyze));
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const double runs = static_cast<double>(state.iterations());
  state.counters["wall_s"] = wall / runs;
  state.counters["wall_per_clip_s"] = wall / runs / 60.0;
  state.counters["peak_rss_mb"] = peak;
}
BENCHMARK(BM_AnalyzeMinute)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// Run alone (--benchmark_filter) for a peak RSS of this analysis only.
void BM_AnalyzeLong(benchmark::State& state) {
  static const Clip c = RenderStanding("long", 1080, 100, 5);
  RunAnalysis(state, c, false);
}
BENCHMARK(BM_AnalyzeLong)->Unit(benchmark::kSecond)->Iterations(1);

// A 3 s dive (1.2 s standing on the board, the press, 1.3 s of flight), analysed once.
const Clip& ThreeSecondDive() {
  static const Clip c = [] {
    Clip clip = RenderStanding("report3s", 720, 100, 1.2);
    AnalyseClip(clip, false);
    return clip;
  }();
  return c;
}

void RunReport(benchmark::State& state, bool overlay) {
  const Clip& clip = ThreeSecondDive();
  report::ReportOptions options;
  options.overlay_video = overlay;
  for (auto _ : state) report::WriteReport(clip.dir / "analysis", options);
  state.counters["clip_s"] = clip.duration_s;
  state.counters["report_mb"] =
      static_cast<double>(fs::file_size(clip.dir / "analysis" / "report.html")) / (1 << 20);
  state.counters["peak_rss_mb"] = PeakRssMb();
}

void BM_Report(benchmark::State& state) { RunReport(state, false); }
BENCHMARK(BM_Report)->Unit(benchmark::kMillisecond)->MinTime(3);

void BM_ReportOverlay(benchmark::State& state) { RunReport(state, true); }
BENCHMARK(BM_ReportOverlay)->Unit(benchmark::kSecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
