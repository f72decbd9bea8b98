// Smoothing cost against signal length: the GCV spline must grow linearly
// (O(n) per criterion evaluation, a fixed number of evaluations).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "kinematics/smoothing.h"

namespace {

using namespace divelab::kinematics;

struct Data {
  std::vector<double> t, y, w;
};

Data MakeData(int n) {
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 0.002);
  Data d;
  for (int k = 0; k < n; ++k) {
    const double t = k / 100.0;
    d.t.push_back(t);
    d.y.push_back(std::sin(2 * M_PI * 1.3 * t) + 0.3 * std::sin(2 * M_PI * 3.1 * t) + noise(rng));
    d.w.push_back(1.0);
  }
  return d;
}

void BM_SplineGcv(benchmark::State& state) {
  const Data d = MakeData(static_cast<int>(state.range(0)));
  SmoothingOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(Smooth(o, d.t, d.y, d.w));
  state.SetComplexityN(state.range(0));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_SplineGcv)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

void BM_SplineFixed(benchmark::State& state) {
  const Data d = MakeData(static_cast<int>(state.range(0)));
  SmoothingOptions o;
  o.spline.criterion = SplineCriterion::kFixed;
  for (auto _ : state) benchmark::DoNotOptimize(Smooth(o, d.t, d.y, d.w));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_SplineFixed)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

void BM_ButterworthResidual(benchmark::State& state) {
  const Data d = MakeData(static_cast<int>(state.range(0)));
  SmoothingOptions o;
  o.method = SmoothingMethod::kButterworth;
  for (auto _ : state) benchmark::DoNotOptimize(Smooth(o, d.t, d.y, d.w));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_ButterworthResidual)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

}  // namespace

BENCHMARK_MAIN();
