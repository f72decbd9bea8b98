// Simulation throughput: one core, and the timing optimisation's joint searches.
#include <benchmark/benchmark.h>

#include <thread>

#include "kinematics/kinematics.h"
#include "simulate/optimise.h"
#include "synth/landmark_dive.h"

namespace {

using namespace divelab;

const simulate::Performance& SyntheticPerformance() {
  static const simulate::Performance p = [] {
    const auto dive = synth::MakeLandmarkDive(synth::LandmarkDiveOptions{});
    return simulate::PerformanceFromKinematics(
        kinematics::ComputeKinematics(kinematics::KinematicsOptions{}, dive.track));
  }();
  return p;
}

simulate::DiverBoardOptions Board() {
  simulate::DiverBoardOptions o;
  o.board = {7000, 13.75, 0.0};
  return o;
}

// One simulation (board contact mode), shifts varied so no two runs are alike.
void BM_SimulationOneCore(benchmark::State& state) {
  simulate::DiverBoardSimulator sim(Board(), SyntheticPerformance());
  int i = 0;
  for (auto _ : state) {
    const double s = ((i++ % 21) - 10) * 0.01;
    benchmark::DoNotOptimize(sim.Run(simulate::SimulationStart::kTouchdown, {s, -s, 0.5 * s, 0.0}));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimulationOneCore)->Unit(benchmark::kMicrosecond);

void BM_SimulationHurdleMode(benchmark::State& state) {
  simulate::Performance p = SyntheticPerformance();
  p.hurdle_start_s = p.time_s.front() + 0.1;
  simulate::DiverBoardSimulator sim(Board(), p);
  int i = 0;
  for (auto _ : state) {
    const double s = ((i++ % 21) - 10) * 0.01;
    benchmark::DoNotOptimize(sim.Run(simulate::SimulationStart::kHurdle, {s, -s, 0.5 * s, 0.0}));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimulationHurdleMode)->Unit(benchmark::kMicrosecond);

// The full optimisation over +-10 frames without the body's check (every
// point feasible, the largest search): the exhaustive grid (21^4 simulations)
// on one and two threads, and the coarse-to-fine search on two; then both
// with the default body check. Arguments: search (0 grid, 1 coarse to
// fine), threads, body check (0 off, 1 on).
void BM_JointSearch(benchmark::State& state) {
  simulate::OptimiseOptions o;
  o.search =
      state.range(0) == 0 ? simulate::JointSearch::kGrid : simulate::JointSearch::kCoarseToFine;
  o.threads = static_cast<int>(state.range(1));
  if (state.range(2) == 0) o.body_margin_m = -1;
  long points = 0, sims = 0;
  double grid_s = 0, height = 0;
  for (auto _ : state) {
    const auto r = simulate::OptimiseTiming(o, Board(), SyntheticPerformance());
    points = r.grid_simulations;
    sims = r.simulations;
    grid_s = r.grid_seconds;
    height = r.refined.state.height_m;
  }
  state.counters["joint_points"] = static_cast<double>(points);
  state.counters["simulations"] = static_cast<double>(sims);
  state.counters["joint_seconds"] = grid_s;
  state.counters["refined_height_mm"] = 1e3 * height;
}
BENCHMARK(BM_JointSearch)
    ->ArgNames({"coarse_to_fine", "threads", "body_check"})
    ->Args({0, 1, 0})
    ->Args({0, 2, 0})
    ->Args({1, 2, 0})
    ->Args({0, 2, 1})
    ->Args({1, 2, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
