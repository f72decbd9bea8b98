// A live practice's latency: the rendered practice (configs/synth/
// practice.yaml: three minutes at 60 fps, 720p, five dives) streamed in
// real time over UDP MPEG-TS on loopback by `ffmpeg -re`, recorded and
// analysed by `divelab practice --live` with the default analysis (the
// optimisation, the report, the overlay). Per dive: the seconds from the
// moment the stream reached its entry to its report.html on disk. The
// target is 30 s on two cores.
//   build/bench/practice_live_bench            (about 4 minutes)
// The practice is the e2e tests' render (build/test-scenes/practice) when
// there is one; else it is rendered first (minutes).
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "tests/support/live_stream.h"

namespace {

using namespace divelab::testing_support;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

fs::path Practice() {
  const fs::path rendered = fs::path(DIVELAB_TEST_SCENES) / "practice";
  if (fs::exists(rendered / "recording.mp4") && fs::exists(rendered / "truth.json"))
    return rendered;
  const fs::path dir = fs::temp_directory_path() / "divelab_practice_live_bench";
  if (!fs::exists(dir / "truth.json")) {
    const std::string cmd =
        std::string(DIVELAB_BINARY) +
        " synth --config " DIVELAB_SOURCE_DIR "/configs/synth/practice.yaml --out " + dir.string();
    if (std::system(cmd.c_str()) != 0) return {};
  }
  return dir;
}

void BM_LivePracticeReportLatency(benchmark::State& state) {
  const fs::path practice = Practice();
  if (practice.empty()) {
    state.SkipWithError("the practice could not be rendered");
    return;
  }
  const auto truth = nlohmann::json::parse(Slurp(practice / "truth.json"));
  const fs::path work =
      fs::temp_directory_path() / ("divelab_live_bench_" + std::to_string(getpid()));
  for (auto _ : state) {
    fs::remove_all(work);
    fs::create_directories(work);
    std::ofstream(work / "config.yaml")
        << Slurp(practice / "calibration.yaml") << "athlete:\n  body_mass_kg: 70\n"
        << "board:\n  height_above_water_m: 1.0\n  model: lumped\n"
        << "  stiffness_n_per_m: 7000\n  effective_mass_kg: 13.75\n  damping_n_s_per_m: 0\n"
        << "rotation:\n  inertia: rods\npractice:\n  live:\n    stall_s: 5\n";
    const int port = FreeUdpPort();
    const fs::path out = work / "session";
    const pid_t live = StartInBackground(fmt::format(
        "{} practice udp://127.0.0.1:{} --live --config {} --no-history --out {} > {} 2>&1",
        DIVELAB_BINARY, port, (work / "config.yaml").string(), out.string(),
        (work / "live.log").string()));
    // Once FFmpeg's socket is bound.
    while (!UdpPortBound(port)) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto stream_start = Clock::now();
    const pid_t stream = StartInBackground(
        fmt::format("ffmpeg -nostdin -v error -re -i {} -map 0:v:0 -c copy -f mpegts "
                    "'udp://127.0.0.1:{}?pkt_size=1316'",
                    (practice / "recording.mp4").string(), port));
    // Each report as it appears.
    const size_t n = truth["dives"].size();
    std::vector<double> reported_s(n, -1);
    int live_status = 0;
    bool live_ended = false;
    while (!live_ended) {
      live_ended = waitpid(live, &live_status, WNOHANG) == live;
      const double now = std::chrono::duration<double>(Clock::now() - stream_start).count();
      for (size_t k = 0; k < n; ++k)
        if (reported_s[k] < 0 && fs::exists(out / fmt::format("dive-{:02}", k + 1) / "report.html"))
          reported_s[k] = now;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    waitpid(stream, nullptr, 0);
    double worst = 0, sum = 0;
    size_t reported = 0;
    for (size_t k = 0; k < n; ++k) {
      if (reported_s[k] < 0) continue;
      const double latency = reported_s[k] - truth["dives"][k]["entry"]["time_s"].get<double>();
      state.counters[fmt::format("dive{}_s", k + 1)] = latency;
      worst = std::max(worst, latency);
      sum += latency;
      ++reported;
    }
    state.counters["reported"] = static_cast<double>(reported);
    state.counters["latency_max_s"] = worst;
    state.counters["latency_mean_s"] = reported > 0 ? sum / reported : 0;
    if (!WIFEXITED(live_status) || WEXITSTATUS(live_status) != 0 || reported != n)
      state.SkipWithError(("the live practice failed: " + Slurp(work / "live.log")).c_str());
  }
  fs::remove_all(work);
}
BENCHMARK(BM_LivePracticeReportLatency)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
