// Reading hostile YAML (issue "Hardening II": bounded work for any input):
// a "billion laughs" config, nine anchors each repeating the one before
// nine times (10^9 values once expanded), must be refused in well under a
// second; the shipped default config is read for comparison.
#include <benchmark/benchmark.h>

#include <string>

#include "core/config.h"
#include "core/error.h"
#include "core/input_file.h"

namespace {

using namespace divelab;

std::string BillionLaughs() {
  std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 9; ++i) {
    const std::string previous = "*a" + std::to_string(i - 1);
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) text += (k ? ", " : "") + previous;
    text += "]\n";
  }
  return text;
}

void BM_BillionLaughsIsRefused(benchmark::State& state) {
  const std::string text = BillionLaughs();
  for (auto _ : state) {
    try {
      benchmark::DoNotOptimize(Config::FromString(text, "laughs.yaml"));
      state.SkipWithError("a billion laughs was accepted");
    } catch (const Error&) {
    }
  }
}
BENCHMARK(BM_BillionLaughsIsRefused)->Unit(benchmark::kMillisecond);

void BM_DefaultConfig(benchmark::State& state) {
  const std::string text = ReadInputFile(DIVELAB_SOURCE_DIR "/configs/default.yaml", "config",
                                         "the shipped default config");
  for (auto _ : state) benchmark::DoNotOptimize(Config::FromString(text, "default.yaml"));
}
BENCHMARK(BM_DefaultConfig)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
