// The practice scan (pipeline/practice.h): how many times real time it runs
// on a 60 fps recording at 720p and 1080p (a rendered practice of 30 s: one
// dive, a walker on the deck, a diver climbing out), and its memory over a
// one-hour recording made by looping that one (`ffmpeg -stream_loop`, a
// stream copy), which must not grow with the recording's length.
//   build/bench/practice_bench                      (the 30 s scans)
//   build/bench/practice_bench --benchmark_filter=Hour   (the hour: minutes)
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>

#include "capture/calibration.h"
#include "core/config.h"
#include "pipeline/practice.h"
#include "synth/scene.h"

namespace {

using namespace divelab;
namespace fs = std::filesystem;

struct Recording {
  fs::path video;
  capture::CalibrationResult calibration;
  pipeline::PracticeOptions options;
};

// The scene of configs/synth/practice.yaml at `height` lines (the same field
// of view), 30 s, made on first use and kept for the run.
const Recording& PracticeAt(int height) {
  static std::map<int, Recording> made;
  if (auto it = made.find(height); it != made.end()) return it->second;
  const int width = height * 16 / 9;
  const fs::path dir =
      fs::temp_directory_path() /
      ("divelab_practice_bench_" + std::to_string(::getpid()) + "_" + std::to_string(height));
  fs::create_directories(dir);
  const std::string scene_yaml =
      "scene:\n  width: " + std::to_string(width) + "\n  height: " + std::to_string(height) +
      "\n  focal_px: " + std::to_string(1400 * height / 720) +
      "\n  distance_m: 10\n  aim_x_m: 0.0\n  aim_y_m: 1.0\n  figure: human\n"
      "  exposure_s: 0.002\n  blur_samples: 2\n"
      "  tags: {pole_x_m: 1.8, ids: [0, 1, 2, 3, 4], heights_m: [-0.6, 0.0, 0.6, 1.2, 1.8],\n"
      "         size_m: 0.2, extra: [[5, 0.2, -3.6, 0.5], [6, 0.2, -3.6, 1.1]],\n"
      "         board_tag: true, board_tag_id: 20, board_tag_size_m: 0.16}\n";
  const std::string practice_yaml =
      "practice:\n  duration_s: 30\n  rate_hz: 60\n"
      "  dives:\n    - {config: " DIVELAB_SOURCE_DIR
      "/configs/synth/forward_dive_pike.yaml, "
      "start_s: 12}\n"
      "  climb_outs:\n    - {start_s: 19}\n  walks:\n    - {start_s: 3}\n";
  auto config = Config::FromString(scene_yaml + practice_yaml, "bench.yaml");
  synth::SceneOptions scene;
  synth::PracticeScript script;
  ReadOptions(*config, [&](const ConfigSection& root) {
    scene = synth::ReadSceneOptions(root);
    script = synth::ReadPracticeScript(root, DIVELAB_SOURCE_DIR "/configs/synth");
    return 0;
  });
  Recording r;
  r.video = dir / "recording.mp4";
  synth::RenderPractice(scene, script, r.video);
  synth::WritePracticeTruth(dir, scene, {}, "");
  auto calibration_config = Config::Load(dir / "calibration.yaml");
  const auto calibration_options = ReadOptions(*calibration_config, [](const ConfigSection& root) {
    return capture::ReadCalibrationOptions(root);
  });
  capture::VideoOptions first;
  first.end_s = 5;
  r.calibration = capture::CalibrateVideo(r.video, first, calibration_options);
  r.options.board_height_above_water_m = 1.0;
  return made.emplace(height, std::move(r)).first->second;
}

long PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024;
}

void Scan(benchmark::State& state, const Recording& r, const fs::path& video) {
  double recorded_s = 0;
  for (auto _ : state) {
    const auto scan = pipeline::ScanPractice(video, {}, r.calibration, r.options);
    recorded_s += scan.duration_s;
    benchmark::DoNotOptimize(scan.dives.size());
  }
  state.counters["real_time_x"] =
      benchmark::Counter(recorded_s, benchmark::Counter::kIsRate);  // recorded s per s
  state.counters["peak_rss_MB"] = static_cast<double>(PeakRssMb());
}

void BM_ScanPractice(benchmark::State& state) {
  const Recording& r = PracticeAt(static_cast<int>(state.range(0)));
  Scan(state, r, r.video);
}
BENCHMARK(BM_ScanPractice)->Arg(720)->Arg(1080)->Unit(benchmark::kSecond)->UseRealTime();

// An hour at 1080p: the 30 s practice looped 120 times (stream copy). The
// peak memory must be that of the 30 s scan.
void BM_ScanHour(benchmark::State& state) {
  const Recording& r = PracticeAt(1080);
  const fs::path hour = r.video.parent_path() / "hour.mp4";
  if (!fs::exists(hour)) {
    const std::string cmd = "ffmpeg -nostdin -v error -y -stream_loop 119 -i '" + r.video.string() +
                            "' -c copy '" + hour.string() + "'";
    if (std::system(cmd.c_str()) != 0) {
      state.SkipWithError("ffmpeg could not loop the recording");
      return;
    }
  }
  Scan(state, r, hour);
}
BENCHMARK(BM_ScanHour)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
