// The kinematics stage against the number of samples (issue: cost must grow
// linearly with them; phones film at 240 fps, research cameras at 1-4 kHz):
// the same springboard jump from the landmark generator, sampled at rates
// that give 10^4, 10^5 and 10^6 samples, with a marker system's noise and
// confidence 1 (so the per-landmark spline smooths it, as for mocap or
// marker data; the body-model fit is for pose models' landmarks, see
// body_model_bench). The
// complexity line prints the slope (time per sample) and its RMS misfit to
// a straight line.
#include <benchmark/benchmark.h>

#include <random>

#include "core/config.h"
#include "kinematics/flight.h"
#include "kinematics/kinematics.h"
#include "synth/landmark_dive.h"

namespace {

using namespace divelab;

// The generator samples at up to 2 kHz; beyond, its 2 kHz track is
// interpolated linearly (the motion is smooth at that rate).
LandmarkTrack Jump(long samples) {
  synth::LandmarkDiveOptions so;
  so.sample_rate_hz = 2000;
  const LandmarkTrack fine = synth::MakeLandmarkDive(so).track;
  const double t0 = fine.time_s.front(), duration_s = fine.time_s.back() - t0;
  LandmarkTrack t;
  t.source = "jump";
  for (int l = 0; l < kLandmarkCount; ++l) {
    t.x_m[l].reserve(static_cast<size_t>(samples));
    t.y_m[l].reserve(static_cast<size_t>(samples));
  }
  for (long k = 0; k < samples; ++k) {
    const double time = t0 + duration_s * static_cast<double>(k) / static_cast<double>(samples - 1);
    t.time_s.push_back(time);
    t.frame.push_back(k);
    for (int l = 0; l < kLandmarkCount; ++l) {
      t.x_m[l].push_back(kinematics::InterpolateAt(fine.time_s, fine.x_m[l], time));
      t.y_m[l].push_back(kinematics::InterpolateAt(fine.time_s, fine.y_m[l], time));
    }
  }
  // A marker system's 1 mm of noise (seeded: the same track every run).
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.001);
  for (int l = 0; l < kLandmarkCount; ++l) {
    for (size_t k = 0; k < t.size(); ++k) {
      t.x_m[l][k] += noise(rng);
      t.y_m[l][k] += noise(rng);
    }
    t.confidence[l].assign(t.size(), 1.0);
  }
  if (!fine.board_tip_y_m.empty()) {
    for (double time : t.time_s)
      t.board_tip_y_m.push_back(kinematics::InterpolateAt(fine.time_s, fine.board_tip_y_m, time));
  }
  return t;
}

void BM_KinematicsOfAJump(benchmark::State& state) {
  const LandmarkTrack track = Jump(state.range(0));
  // The command line's defaults (an empty config file), as `divelab
  // kinematics` runs.
  const auto config = Config::Empty();
  const kinematics::KinematicsOptions o = kinematics::ReadKinematicsOptions(config->Root());
  for (auto _ : state) benchmark::DoNotOptimize(kinematics::ComputeKinematics(o, track));
  state.SetComplexityN(static_cast<benchmark::IterationCount>(track.size()));
  state.counters["samples"] = static_cast<double>(track.size());
}
BENCHMARK(BM_KinematicsOfAJump)
    ->Arg(10'000)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Complexity(benchmark::oN);

}  // namespace

BENCHMARK_MAIN();
