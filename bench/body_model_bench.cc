// The body-model fit on a 3 s clip at 100 fps (a dive from the landmark
// generator with a pose model's 3 cm noise): the whole kinematics stage with
// the smoothness weight fixed (what a re-analysis with a chosen weight pays),
// and with the cross-validation's search over the default candidates.
#include <benchmark/benchmark.h>

#include "core/dive_code.h"
#include "kinematics/kinematics.h"
#include "synth/landmark_dive.h"

namespace {

using namespace divelab;

LandmarkTrack Clip() {
  synth::LandmarkDiveOptions so;
  so.hurdle_s = 0.4;
  so.flight_s = 2.1;  // with the ~0.45 s contact: 3 s
  so.landmark_noise_sd_m = 0.03;
  so.takeoff_angular_momentum_kg_m2_per_s = 19.0;
  so.flight_position = synth::FlightPosition::kPike;
  so.head_first = true;
  LandmarkTrack t = synth::MakeLandmarkDive(so).track;
  for (auto& c : t.confidence)
    for (double& v : c) v = 0.9;  // a pose model's confidence: the model fit is used
  return t;
}

kinematics::KinematicsOptions Options() {
  kinematics::KinematicsOptions o;
  o.entry.board_height_above_water_m = 1.0;
  o.dive = ParseDiveCode("101B");
  o.landmark_smoothing = kinematics::LandmarkSmoothing::kModel;
  return o;
}

void BM_KinematicsWithTheBodyModelChosenWeight(benchmark::State& state) {
  const LandmarkTrack t = Clip();
  kinematics::KinematicsOptions o = Options();
  o.body_model.cutoff_candidates_hz = {7.0};
  for (auto _ : state) benchmark::DoNotOptimize(kinematics::ComputeKinematics(o, t));
  state.counters["frames"] = static_cast<double>(t.size());
}
BENCHMARK(BM_KinematicsWithTheBodyModelChosenWeight)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_KinematicsWithTheBodyModelCrossValidated(benchmark::State& state) {
  const LandmarkTrack t = Clip();
  const kinematics::KinematicsOptions o = Options();
  double chosen = 0;
  for (auto _ : state) {
    const auto k = kinematics::ComputeKinematics(o, t);
    chosen = k.body_model.cutoff_hz;
  }
  state.counters["frames"] = static_cast<double>(t.size());
  state.counters["chosen_cutoff_hz"] = chosen;
}
BENCHMARK(BM_KinematicsWithTheBodyModelCrossValidated)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_KinematicsWithTheSpline(benchmark::State& state) {
  const LandmarkTrack t = Clip();
  kinematics::KinematicsOptions o = Options();
  o.landmark_smoothing = kinematics::LandmarkSmoothing::kSpline;
  for (auto _ : state) benchmark::DoNotOptimize(kinematics::ComputeKinematics(o, t));
}
BENCHMARK(BM_KinematicsWithTheSpline)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
