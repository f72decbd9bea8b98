// Frames per second of the BlazePose backend at 1280x720, per model and for
// one and two OpenCV threads, end to end (decode, background model, crop,
// inference, post-processing: DigitizePose over a whole video), and the
// parts alone (decode; crop; inference; a detector run) to show where the time
// goes. The third argument of the model benchmarks says how the convolutions
// other than the depthwise ones run: 0 OpenCV's convolution layer (before
// issue 15's speed work), 1 divelab's product on OpenBLAS (the default),
// 2 the same on Eigen.
//   build/bench/pose_bench --benchmark_repetitions=3
// The video is real footage (the Pose2Sim balancing trial, cam04, played
// forward, backward and forward: 300 frames) scaled to 720 px high and
// centred in a 1280x720 picture, H.264.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/core/utility.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "capture/video_source.h"
#include "digitize/person_detector.h"
#include "digitize/pose.h"

namespace {

using namespace divelab;

const std::filesystem::path& Video() {
  static const std::filesystem::path path = [] {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("divelab_pose_bench_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto out = dir / "person_720p.mp4";
    cv::VideoCapture in(std::string(DIVELAB_SOURCE_DIR) +
                        "/tests/data/pose2sim_balancing/videos/cam04.mp4");
    cv::VideoWriter writer(out.string(), cv::VideoWriter::fourcc('a', 'v', 'c', '1'), 60,
                           {1280, 720});
    std::vector<cv::Mat> frames;  // the 100 source frames, 405x720
    cv::Mat frame, small;
    while (in.read(frame)) {
      cv::resize(frame, small, {}, 720.0 / frame.rows, 720.0 / frame.rows, cv::INTER_AREA);
      frames.push_back(small.clone());
    }
    // forward, backward, forward: 300 frames of continuous motion
    for (int pass = 0; pass < 3; ++pass)
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const cv::Mat& f = frames[pass % 2 == 0 ? i : frames.size() - 1 - i];
        cv::Mat canvas(720, 1280, CV_8UC3, cv::Scalar(40, 60, 70));
        f.copyTo(canvas(cv::Rect((1280 - f.cols) / 2, 0, f.cols, f.rows)));
        writer.write(canvas);
      }
    return out;
  }();
  return path;
}

const char* kModels[] = {"lite", "full", "heavy"};
// The third argument: how the other convolutions run (digitize::PointwiseKernel).
const char* kKernels[] = {"OpenCV conv", "OpenBLAS", "Eigen"};

digitize::PoseOptions Options(const benchmark::State& state) {
  digitize::PoseOptions o;
  o.model = kModels[state.range(0)];
  o.threads = static_cast<int>(state.range(1));
  o.pointwise_kernel = static_cast<digitize::PointwiseKernel>(state.range(2));
  return o;
}

void SetLabel(benchmark::State& state, long frames) {
  state.SetLabel(std::string(kModels[state.range(0)]) + ", " + std::to_string(state.range(1)) +
                 " thread(s), 1x1: " + kKernels[state.range(2)]);
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

void BM_EndToEnd(benchmark::State& state) {
  const auto options = Options(state);
  long frames = 0;
  digitize::PoseReport report;
  // The program's setting (app/main.cc): the frames in flight share the cores.
  cv::setNumThreads(digitize::PoseThreadsPerFrame(options));
  for (auto _ : state) {
    const LandmarkTrack track = digitize::DigitizePose(Video(), {}, options, nullptr, &report);
    frames += static_cast<long>(track.size());
  }
  state.counters["redetections"] = static_cast<double>(report.redetections);
  const double n = static_cast<double>(report.frames);
  state.counters["background_ms_per_frame"] = 1e3 * report.background_s / n;
  state.counters["decode_ms_per_frame"] = 1e3 * report.decode_s / n;
  state.counters["estimate_ms_per_frame"] = 1e3 * report.estimate_s / n;
  SetLabel(state, frames);
}

void BM_Inference(benchmark::State& state) {
  const auto options = Options(state);
  cv::setNumThreads(options.threads);
  digitize::PoseEstimator estimator(options);
  const cv::Mat blob(std::vector<int>{1, 3, 256, 256}, CV_32F, cv::Scalar(0.5));
  long frames = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(estimator.model().RunBlob(blob));
    ++frames;
  }
  // where the inference time goes, by OpenCV layer type (last run); what
  // the layers leave of the time per run is OpenCV's own work between them
  double layers_ms = 0;
  for (const auto& [type, ms] : estimator.model().LastRunMsByLayerType()) {
    if (ms >= 0.05) state.counters[type + "_ms"] = ms;
    layers_ms += ms;
  }
  state.counters["layers_ms"] = layers_ms;
  SetLabel(state, frames);
}

void BM_DecodeAndCrop(benchmark::State& state) {
  digitize::PoseOptions options;
  options.model = "lite";
  cv::setNumThreads(static_cast<int>(state.range(1)));
  digitize::PoseEstimator estimator(options);
  const digitize::RegionOfInterest roi{{640, 360}, 800, 0.3};
  long frames = 0;
  for (auto _ : state) {
    capture::VideoSource video(Video(), {});
    while (auto f = video.Next()) {
      benchmark::DoNotOptimize(estimator.Crop(f->image, roi).data);
      ++frames;
    }
  }
  SetLabel(state, frames);
}

// One run of the person detector (224x224 input) on a window around the
// person: what a fresh search costs per window, and what each frame of a fast
// somersault costs on top of the landmark model (the crop's turn is measured
// by the detector there). The convolutions by divelab's OpenBLAS product.
void BM_DetectorWindow(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  digitize::PersonDetector detector({});
  capture::VideoSource video(Video(), {});
  const cv::Mat image = video.Next()->image;
  const cv::Rect2d window(340, 0, 600, 600);
  long runs = 0, found = 0;
  for (auto _ : state) {
    found += static_cast<long>(detector.Detect(image, window, 0.5).size());
    ++runs;
  }
  state.counters["found_per_run"] = static_cast<double>(found) / static_cast<double>(runs);
  state.counters["runs_per_s"] =
      benchmark::Counter(static_cast<double>(runs), benchmark::Counter::kIsRate);
  state.SetLabel(std::to_string(state.range(0)) + " thread(s)");
}
BENCHMARK(BM_DetectorWindow)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void Arguments(benchmark::internal::Benchmark* b) {
  for (int kernel : {0, 1, 2})
    for (int model : {0, 1, 2})
      for (int threads : {1, 2}) b->Args({model, threads, kernel});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_EndToEnd)->Apply(Arguments)->Iterations(1);
BENCHMARK(BM_Inference)->Apply(Arguments);
// Loading a model and its first run (OpenCV allocates and fuses layers then).
void BM_LoadAndFirstRun(benchmark::State& state) {
  const auto options = Options(state);
  cv::setNumThreads(options.threads);
  const cv::Mat blob(std::vector<int>{1, 3, 256, 256}, CV_32F, cv::Scalar(0.5));
  for (auto _ : state) {
    digitize::PoseEstimator estimator(options);
    benchmark::DoNotOptimize(estimator.model().RunBlob(blob));
  }
  state.SetLabel(kModels[state.range(0)]);
}

BENCHMARK(BM_LoadAndFirstRun)
    ->Args({0, 1, 1})
    ->Args({1, 1, 1})
    ->Args({2, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_DecodeAndCrop)
    ->Args({0, 1, 1})
    ->Args({0, 2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Video();  // made before any timing
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
