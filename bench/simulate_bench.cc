// Simulation throughput: one core, and the exhaustive timing grid on all cores.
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

// The full optimisation with the +-10-frame exhaustive grid (21^4 simulations).
void BM_ExhaustiveGrid(benchmark::State& state) {
  simulate::OptimiseOptions o;
  o.threads = static_cast<int>(state.range(0));
  o.refine = false;
  long sims = 0;
  double grid_s = 0;
  for (auto _ : state) {
    const auto r = simulate::OptimiseTiming(o, Board(), SyntheticPerformance());
    sims = r.grid_simulations;
    grid_s = r.grid_seconds;
  }
  state.counters["grid_simulations"] = static_cast<double>(sims);
  state.counters["grid_seconds"] = grid_s;
  state.counters["simulations_per_second"] = sims / grid_s;
}
BENCHMARK(BM_ExhaustiveGrid)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
