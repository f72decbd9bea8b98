// Frames per second of video decoding alone, of decoding plus AprilTag
// detection, at 1280x720 and 1920x1080, and of a panning and zooming camera's
// registration (calibration.camera: registered) at 1280x720, and of the
// board's end followed in the picture (no board tag) at 1280x720, and of the
// silhouette fallback for a tenth of the flight's frames lost by the pose
// model at 1280x720 (rendered synthetic dives, H.264).
//   build/bench/capture_bench --benchmark_repetitions=3
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>

#include "capture/apriltag.h"
#include "capture/board_line.h"
#include "capture/camera_registration.h"
#include "capture/video_source.h"
#include "core/config.h"
#include "digitize/silhouette.h"
#include "synth/landmark_dive.h"
#include "synth/scene.h"

namespace {

using namespace divelab;

// One rendered video per resolution (negative: the camera panning at 4 deg/s
// and zooming in by 8 % a second), made on first use and kept for the run.
struct Rendered {
  std::filesystem::path path;
  synth::SceneTruth truth;
  LandmarkTrack track;  // the motion's landmarks (m), one row per frame
};
const Rendered& Render(int height_or_panning) {
  static std::map<int, Rendered> videos;
  auto it = videos.find(height_or_panning);
  if (it != videos.end()) return it->second;
  const int height = std::abs(height_or_panning), width = height * 16 / 9;
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("divelab_bench_" + std::to_string(::getpid()) + "_" + std::to_string(height_or_panning));
  std::filesystem::create_directories(dir);
  const std::string yaml =
      "motion: {flight_s: 0.9, flight_position: pike, entry: head, kickout_s: 0.55,\n"
      "         takeoff_angular_momentum_kg_m2_per_s: 30}\n"
      "scene:\n  width: " +
      std::to_string(width) + "\n  height: " + std::to_string(height) +
      "\n  focal_px: " + std::to_string(1400 * height / 720) +
      "\n  distance_m: 10\n  aim_x_m: 0.0\n  aim_y_m: 1.0\n" +
      (height_or_panning < 0 ? "  camera_path: {pan_deg_per_s: 4, zoom_per_s: 0.08}\n" : "") +
      "  tags: {pole_x_m: 1.8, ids: [0, 1, 2, 3, 4], heights_m: [-0.6, 0.0, 0.6, 1.2, 1.8],\n"
      "         size_m: 0.2, extra: [[5, 0.2, -3.6, 0.5], [6, 0.2, -3.6, 1.1]]}\n";
  auto config = Config::FromString(yaml, "bench.yaml");
  synth::LandmarkDiveOptions motion;
  synth::SceneOptions scene;
  ReadOptions(*config, [&](const ConfigSection& root) {
    motion = synth::ReadLandmarkDiveOptions(root);
    scene = synth::ReadSceneOptions(root);
    return 0;
  });
  auto dive = synth::MakeLandmarkDive(motion);
  const auto path = dir / "video.mp4";
  const synth::SceneTruth truth = synth::RenderScene(scene, dive, motion, path);
  return videos.emplace(height_or_panning, Rendered{path, truth, dive.track}).first->second;
}
const std::filesystem::path& Video(int height_or_panning) { return Render(height_or_panning).path; }

void BM_Decode(benchmark::State& state) {
  const auto& path = Video(static_cast<int>(state.range(0)));
  long frames = 0;
  for (auto _ : state) {
    capture::VideoSource video(path, {});
    while (auto f = video.Next()) {
      benchmark::DoNotOptimize(f->image.data);
      ++frames;
    }
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

void BM_DecodeAndDetect(benchmark::State& state) {
  const auto& path = Video(static_cast<int>(state.range(0)));
  const capture::TagFamily family("tag36h11");
  capture::DetectorOptions o;
  o.quad_decimate = static_cast<double>(state.range(1));
  o.threads = static_cast<int>(state.range(2));
  const capture::TagDetector detector(family, o);
  long frames = 0, tags = 0;
  for (auto _ : state) {
    capture::VideoSource video(path, {});
    while (auto f = video.Next()) {
      tags += static_cast<long>(detector.Detect(f->image).size());
      ++frames;
    }
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["tags_per_frame"] =
      static_cast<double>(tags) / static_cast<double>(std::max(frames, 1L));
}

// Decoding and registering each frame to the first (ORB, matching, the turn
// model), the video of a panning camera.
void BM_Register(benchmark::State& state) {
  const auto& path = Video(-static_cast<int>(state.range(0)));
  long frames = 0;
  for (auto _ : state) {
    const auto r = capture::RegisterCamera(path, {}, {}, {});
    frames += static_cast<long>(r.frames.size());
    benchmark::DoNotOptimize(r.frames.back().to_first);
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

// A still camera's calibration, the renderer's (the tip at rest at the origin).
capture::CalibrationResult StillCalibration(const Rendered& r) {
  capture::CalibrationResult c;
  c.plane_to_pixel = r.truth.plane_to_pixel;
  c.pixel_to_plane = r.truth.plane_to_pixel.inv();
  c.scale_m_per_px = r.truth.scale_m_per_px;
  return c;
}

// Decoding and following the board's end in the picture (no board tag:
// capture/board_line.h), a still camera's video, its calibration the
// renderer's (the tip at rest at the origin).
void BM_BoardLine(benchmark::State& state) {
  const Rendered& r = Render(static_cast<int>(state.range(0)));
  const capture::CalibrationResult c = StillCalibration(r);
  long frames = 0;
  for (auto _ : state) {
    const auto track = capture::TrackBoardLine(r.path, {}, c, {});
    frames += static_cast<long>(track.size());
    benchmark::DoNotOptimize(track.back().tip_m);
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

// The silhouette fallback (digitize/silhouette.h): one pass over the video
// for the background's pictures and the windows of the lost frames and
// their seen neighbours; a tenth of the flight's frames taken from the
// pose, a still camera's video, its calibration the renderer's.
void BM_Silhouette(benchmark::State& state) {
  const Rendered& r = Render(static_cast<int>(state.range(0)));
  const capture::CalibrationResult c = StillCalibration(r);
  LandmarkTrack base = r.track;
  base.pose.assign(base.size(), PoseStatus::kSeen);
  // The flight: the frames whose lowest landmark is above the board.
  std::vector<size_t> flight;
  for (size_t k = 0; k < base.size(); ++k) {
    double lowest = INFINITY;
    for (int l = 0; l < kLandmarkCount; ++l) lowest = std::min(lowest, base.y_m[l][k]);
    if (lowest > 0.1) flight.push_back(k);
  }
  const size_t lose = std::max<size_t>(1, flight.size() / 10);
  for (size_t i = 0; i < lose; ++i) {
    const size_t k = flight[flight.size() / 2 - lose / 2 + i];
    base.pose[k] = PoseStatus::kLost;
    for (int l = 0; l < kLandmarkCount; ++l) base.x_m[l][k] = base.y_m[l][k] = NAN;
  }
  long frames = 0, measured = 0;
  for (auto _ : state) {
    LandmarkTrack track = base;
    const auto report = digitize::MeasureSilhouettes(r.path, {}, {}, c, track);
    frames += static_cast<long>(track.size());
    measured = static_cast<long>(report.lost_frames.size());
    benchmark::DoNotOptimize(track.silhouette_x_m.data());
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["lost"] = static_cast<double>(lose);
  state.counters["measured"] = static_cast<double>(measured);
}

BENCHMARK(BM_Register)->Arg(720)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BoardLine)->Arg(720)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Silhouette)->Arg(720)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Decode)->Arg(720)->Arg(1080)->Unit(benchmark::kMillisecond)->UseRealTime();
// Args: height, quad_decimate, threads.
BENCHMARK(BM_DecodeAndDetect)
    ->Args({720, 1, 1})
    ->Args({720, 1, 2})
    ->Args({720, 2, 2})
    ->Args({1080, 1, 1})
    ->Args({1080, 1, 2})
    ->Args({1080, 2, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
