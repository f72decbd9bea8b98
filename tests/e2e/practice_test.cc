// `divelab practice` end to end on a rendered practice (configs/synth/
// practice.yaml: three minutes at 60 fps, five dives among a balk, people
// climbing out of the water and walking on the deck): every dive is found
// and none invented, each clip has the margins asked for, what was not a
// dive is listed with what it was, and each dive's numbers are those of the
// same dive rendered alone and analysed alone.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include <fmt/format.h>

#include <functional>

#include "tests/e2e/cli_support.h"
#include "tests/support/live_stream.h"

namespace divelab::testing_support {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

fs::path Scene(const std::string& name) { return fs::path(DIVELAB_TEST_SCENES) / name; }

Json Read(const fs::path& p) {
  std::ifstream in(p);
  return Json::parse(in);
}

// What the coach enters for the practice: the calibration, the board the
// scene was rendered with and the renderer's inertia (as a coach would give
// the diver's measured one). The same for every dive, in the practice and
// alone.
fs::path WriteConfig(const fs::path& dir) {
  const fs::path cfg = dir / "practice-config.yaml";
  std::ofstream(cfg) << Slurp(Scene("practice") / "calibration.yaml")
                     << "athlete:\n  body_mass_kg: 70\n"
                     << "board:\n  height_above_water_m: 1.0\n  model: lumped\n"
                     << "  stiffness_n_per_m: 7000\n  effective_mass_kg: 13.75\n"
                     << "  damping_n_s_per_m: 0\nrotation:\n  inertia: rods\n";
  return cfg;
}

// An empty folder of the system's temporary one, named for this process.
fs::path FreshWorkDir(const std::string& prefix) {
  const fs::path work = fs::temp_directory_path() / (prefix + std::to_string(getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  return work;
}

// `divelab practice` on a rendered scene's recording, two jobs, no reports.
auto RunPracticeOn(const std::string& scene, const fs::path& cfg, const fs::path& out) {
  return RunDivelab("practice " + (Scene(scene) / "recording.mp4").string() + " --config " +
                    cfg.string() + " --no-report -j 2 --out " + out.string() + " < /dev/null");
}

struct Window {
  double start_s, end_s;
};
bool Overlap(const Window& a, const Window& b) {
  return a.start_s < b.end_s && b.start_s < a.end_s;
}

TEST(Practice, EveryDiveIsFoundNoneInventedAndEachMeasuresAsWhenAlone) {
  const Json truth = Read(Scene("practice") / "truth.json");
  const fs::path work = FreshWorkDir("divelab_practice_");
  const fs::path cfg = WriteConfig(work), out = work / "session";
  const auto r = RunPracticeOn("practice", cfg, out);
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // Found: one clip per dive, and its margins as asked (2 s before the
  // take-off, 1 s after the entry: practice.clip.*) within 0.5 s.
  const Json session = Read(out / "session.json");
  const Json& found = session["practice"]["dives"];
  const Json& dives = truth["dives"];
  ASSERT_EQ(found.size(), dives.size()) << session["practice"].dump(2);
  ASSERT_EQ(session["entries"].size(), dives.size());
  for (size_t k = 0; k < dives.size(); ++k) {
    const Json& t = dives[k];
    const Json& w = session["entries"][k]["recording"];
    const double takeoff = t["takeoff_s"], entry = t["entry"]["time_s"];
    EXPECT_NEAR(takeoff - w["clip_start_s"].get<double>(), 2.0, 0.5) << t["name"];
    EXPECT_NEAR(w["clip_end_s"].get<double>() - entry, 1.0, 0.5) << t["name"];
    EXPECT_NEAR(w["takeoff_s"].get<double>(), takeoff, 0.25) << t["name"];
    EXPECT_NEAR(w["entry_s"].get<double>(), entry, 0.25) << t["name"];
  }

  // The session page says where in the recording each dive is.
  EXPECT_EQ(CountOccurrences(Slurp(out / "session.html"), "<span class=\"at\">at "), dives.size());

  // Rejected: the balk, each climb out and each walk, each as what it was,
  // and nothing else; none of it overlapping a dive.
  const Json& rejected = session["practice"]["rejected"];
  size_t expected = 0;
  for (const auto& [kind, what] : {std::pair<const char*, const char*>{"balks", "balk"},
                                   {"climb_outs", "climb_out"},
                                   {"walks", "deck"}}) {
    for (const Json& e : truth[kind]) {
      ++expected;
      const Window event{e["start_s"], e["end_s"]};
      bool seen = false;
      for (const Json& x : rejected)
        seen = seen || (x["what"] == what && Overlap(event, {x["start_s"], x["end_s"]}));
      EXPECT_TRUE(seen) << what << " at " << event.start_s << " s: " << rejected.dump(2);
    }
  }
  EXPECT_EQ(rejected.size(), expected) << rejected.dump(2);
  for (const Json& x : rejected)
    for (const Json& t : dives)
      EXPECT_FALSE(Overlap({x["start_s"], x["end_s"]}, {t["takeoff_s"], t["entry"]["time_s"]}))
          << x.dump();

  // Each dive as when rendered alone (the same motion, picture and rate) and
  // analysed alone with the same config: every key number within twice the
  // two analyses' sds combined.
  std::ofstream manifest(work / "alone.yaml");
  manifest << "videos:\n";
  for (size_t k = 0; k < dives.size(); ++k)
    manifest << "  - {video: " << (Scene("practice_alone_" + std::to_string(k + 1)) / "video.mp4")
             << "}\n";
  manifest.close();
  const auto alone =
      RunDivelab("batch " + (work / "alone.yaml").string() + " --config " + cfg.string() +
                 " --no-report -j 2 --out " + (work / "alone").string() + " < /dev/null");
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  const Json alone_session = Read(work / "alone" / "session.json");
  for (size_t k = 0; k < dives.size(); ++k) {
    const Json p = Read(out / session["entries"][k]["id"].get<std::string>() / "summary.json");
    const Json a = Read(work / "alone" / alone_session["entries"][k]["id"].get<std::string>() /
                        "summary.json");
    for (const char* key :
         {"takeoff_vy_m_per_s", "apex_height_m", "contact_time_s", "board_depression_m",
          "entry_distance_m", "angular_momentum_kg_m2_per_s"}) {
      const std::string sd_key = std::string(key) + "_sd";
      ASSERT_TRUE(p[key].is_number() && a[key].is_number())
          << dives[k]["name"] << " " << key << ": " << p[key] << " / " << a[key];
      const double tolerance = 2 * std::hypot(p.value(sd_key, 0.0), a.value(sd_key, 0.0));
      EXPECT_NEAR(p[key].get<double>(), a[key].get<double>(), tolerance)
          << dives[k]["name"] << " " << key;
    }
    EXPECT_NEAR(p["takeoff_vy_m_per_s"].get<double>(), dives[k]["takeoff_vy_m_per_s"].get<double>(),
                2 * p["takeoff_vy_m_per_s_sd"].get<double>())
        << dives[k]["name"];
  }
  fs::remove_all(work);
}

// A dry-land session (configs/synth/dry_land_practice.yaml: a minute at 60
// fps, dive.surface: floor): three jumps, each jumper stepping onto the mark
// and off it again, among a balk (onto the mark, a stand, off without
// jumping) and people walking along the floor. Every jump is found and
// analysed; no step or walk is taken for one; each jump's flight measures
// as its truth.
TEST(Practice, EveryJumpOfADryLandSessionIsFoundAndNoStepIsTakenForOne) {
  const Json truth = Read(Scene("dry_land_practice") / "truth.json");
  const fs::path work = FreshWorkDir("divelab_dry_land_practice_");
  const fs::path cfg = work / "config.yaml", out = work / "session";
  std::ofstream(cfg) << Slurp(Scene("dry_land_practice") / "calibration.yaml")
                     << "athlete:\n  body_mass_kg: 62\ndive:\n  surface: floor\n";
  const auto r = RunPracticeOn("dry_land_practice", cfg, out);
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const Json session = Read(out / "session.json");
  const Json& found = session["practice"]["dives"];
  const Json& jumps = truth["dives"];
  ASSERT_EQ(found.size(), jumps.size()) << session["practice"].dump(2);
  ASSERT_EQ(session["entries"].size(), jumps.size());
  // A look every 1/15 s (practice.scan.rate_hz): the take-off and the
  // landing within two looks; the clip's margins (2 s before the take-off,
  // 1 s after the landing: practice.clip.*) within 0.5 s.
  for (size_t k = 0; k < jumps.size(); ++k) {
    const Json& t = jumps[k];
    const double takeoff = t["takeoff_s"], landing = t["landing_s"];
    EXPECT_EQ(found[k]["surface"], "floor");
    EXPECT_NEAR(found[k]["takeoff_s"].get<double>(), takeoff, 2.0 / 15) << k;
    EXPECT_NEAR(found[k]["landing_s"].get<double>(), landing, 2.0 / 15) << k;
    EXPECT_NEAR(takeoff - found[k]["clip_start_s"].get<double>(), 2.0, 0.5) << k;
    EXPECT_NEAR(found[k]["clip_end_s"].get<double>() - landing, 1.0, 0.5) << k;
  }
  // Rejected: the walkers and the balk as people who walked or stood on the
  // floor, nothing as something in the air, nothing during a flight.
  const Json& rejected = session["practice"]["rejected"];
  for (const char* kind : {"walks", "balks"}) {
    for (const Json& e : truth[kind]) {
      bool seen = false;
      for (const Json& x : rejected)
        seen = seen || (x["what"] == "walk" &&
                        Overlap({e["start_s"], e["end_s"]}, {x["start_s"], x["end_s"]}));
      EXPECT_TRUE(seen) << kind << " at " << e["start_s"] << " s: " << rejected.dump(2);
    }
  }
  for (const Json& x : rejected) {
    EXPECT_EQ(x["what"], "walk") << x.dump();
    for (const Json& t : jumps)
      EXPECT_FALSE(Overlap({x["start_s"], x["end_s"]}, {t["takeoff_s"], t["landing_s"]}))
          << x.dump();
  }
  // Each jump analysed as a jump from the floor: its flight time and the
  // rise from it (g T^2 / 8), and the rise from the take-off velocity, as
  // its truth within three of their sds.
  for (size_t k = 0; k < jumps.size(); ++k) {
    const Json& t = jumps[k];
    const Json s = Read(out / session["entries"][k]["id"].get<std::string>() / "summary.json");
    ASSERT_EQ(s["dive"]["surface"], "floor") << k;
    EXPECT_NEAR(s["flight_time_s"].get<double>(), t["flight_time_s"].get<double>(),
                3 * s["flight_time_s_sd"].get<double>())
        << k;
    EXPECT_NEAR(s["flight_time_rise_m"].get<double>(), t["rise_m"].get<double>(),
                3 * s["flight_time_rise_m_sd"].get<double>())
        << k;
    EXPECT_NEAR(s["takeoff_vy_m_per_s"].get<double>(), t["takeoff_vy_m_per_s"].get<double>(),
                3 * s["takeoff_vy_m_per_s_sd"].get<double>())
        << k;
  }
  fs::remove_all(work);
}

// --- Live: the rendered practice streamed over UDP MPEG-TS on loopback ---

// The command in the background, its output in `log`.
pid_t StartShell(const std::string& command, const fs::path& log) {
  const pid_t pid = StartInBackground(command + " > " + log.string() + " 2>&1 < /dev/null");
  EXPECT_GT(pid, 0);
  return pid;
}

int WaitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

bool WaitFor(const std::function<bool()>& done, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return true;
}

// The recording from `from_s` (a key frame: a stream is copied from one)
// for `seconds`, sent as a camera's encoder would, at twice real time (the
// test's time; bench/practice_live_bench streams in real time).
void Stream(double from_s, double seconds, int port,
            const fs::path& video = Scene("practice") / "recording.mp4") {
  const auto r = RunShell(fmt::format(
      "ffmpeg -nostdin -v error -ss {} -readrate 2 -t {} -i {} -map 0:v:0 -c copy -f mpegts "
      "'udp://127.0.0.1:{}?pkt_size=1316'",
      from_s, seconds, video.string(), port));
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

class PracticeLive : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    port_ = FreeUdpPort();
    cfg_ = WriteConfig(dir_);
    std::ofstream(cfg_, std::ios::app) << "practice:\n  live:\n    stall_s: 3\n";
    out_ = dir_ / "session";
  }
  // divelab practice --live on the port, in the background, once it listens.
  pid_t StartLive(const std::string& log, const std::string& prefix = "",
                  const std::string& more = "") {
    const fs::path file = dir_ / log;
    const pid_t pid = StartShell(
        prefix + DIVELAB_BINARY + (" practice udp://127.0.0.1:" + std::to_string(port_)) +
            " --live --config " + cfg_.string() + " --no-report -j 2 --out " + out_.string() + more,
        file);
    EXPECT_TRUE(
        WaitFor([&] { return Slurp(file).find("practice: recording") != std::string::npos; }, 60))
        << Slurp(file);
    // FFmpeg listens once its socket is bound (a busy machine starts it late).
    EXPECT_TRUE(WaitFor([&] { return UdpPortBound(port_); }, 30));
    return pid;
  }
  std::string Status(const std::string& id) const {
    if (!fs::exists(out_ / id / "batch.json")) return "";
    return Read(out_ / id / "batch.json").value("status", "");
  }
  int port_ = 0;
  fs::path cfg_, out_;
};

// The stream begins at the recording's key frame at 8.333 s: the first
// take's clock is the recording's less that.
constexpr double kStreamStartS = 25.0 / 3.0;

TEST_F(PracticeLive, ADiveStoppedMidAnalysisIsFinishedAfterARestartAndNoFinishedDiveIsRedone) {
  const Json truth = Read(Scene("practice") / "truth.json");
  // Take 1: the first two dives (8.33..49.96 s of the recording); SIGTERM
  // as the second one's analysis starts, the recording still going.
  const pid_t first = StartLive("first.log");
  std::thread stream([&] { Stream(kStreamStartS + 0.01, 41.6, port_); });
  const bool second_started =
      WaitFor([&] { return fs::exists(out_ / "dive-02" / "analyze.log"); }, 180);
  kill(first, SIGTERM);
  const int first_rc = WaitExit(first);
  stream.join();
  ASSERT_TRUE(second_started) << Slurp(dir_ / "first.log");
  EXPECT_EQ(first_rc, 128 + SIGTERM) << Slurp(dir_ / "first.log");
  EXPECT_EQ(Status("dive-01"), "done") << Slurp(dir_ / "first.log");
  EXPECT_EQ(Status("dive-02"), "") << "the interrupted analysis is not taken as finished";
  const auto dive1_written = fs::last_write_time(out_ / "dive-01" / "summary.json");
  const Json state = Read(out_ / "live.json");
  ASSERT_EQ(state["takes"].size(), 1u);
  EXPECT_FALSE(state["takes"][0]["closed"].get<bool>());

  // Take 2: the restart finishes dive 2 while it records what follows (a
  // climb out, no dive), then the stream stops: a camera unplugged.
  const pid_t second = StartLive("second.log");
  Stream(50.01, 8.0, port_);
  EXPECT_EQ(WaitExit(second), 0) << Slurp(dir_ / "second.log");
  EXPECT_NE(Slurp(dir_ / "second.log").find("sent nothing for 3 s"), std::string::npos)
      << Slurp(dir_ / "second.log");

  const Json session = Read(out_ / "session.json");
  ASSERT_EQ(session["entries"].size(), 2u) << session["practice"].dump(2);
  EXPECT_EQ(Status("dive-01"), "done");
  EXPECT_EQ(Status("dive-02"), "done") << Slurp(dir_ / "second.log");
  EXPECT_EQ(fs::last_write_time(out_ / "dive-01" / "summary.json"), dive1_written)
      << "a finished dive is not analysed again";
  for (size_t k = 0; k < 2; ++k) {
    const Json& t = truth["dives"][k];
    const Json& w = session["entries"][k]["recording"];
    EXPECT_NEAR(w["takeoff_s"].get<double>() + kStreamStartS, t["takeoff_s"].get<double>(), 0.25)
        << t["name"];
    EXPECT_NEAR(w["entry_s"].get<double>() + kStreamStartS, t["entry"]["time_s"].get<double>(),
                0.25)
        << t["name"];
    const Json summary =
        Read(out_ / session["entries"][k]["id"].get<std::string>() / "summary.json");
    EXPECT_NEAR(summary["takeoff_vy_m_per_s"].get<double>(), t["takeoff_vy_m_per_s"].get<double>(),
                2 * summary["takeoff_vy_m_per_s_sd"].get<double>())
        << t["name"];
  }
  const Json& takes = session["practice"]["live"]["takes"];
  ASSERT_EQ(takes.size(), 2u);
  EXPECT_EQ(takes[0]["ended_because"], "stopped by a signal");
  EXPECT_NE(takes[1]["ended_because"].get<std::string>().find("sent nothing"), std::string::npos);
  // The source's last seconds are in the recording: it closed its last
  // segment itself when the stream stopped (8 s streamed).
  EXPECT_NEAR(takes[1]["duration_s"].get<double>(), 8.0, 0.2);
}

TEST_F(PracticeLive, AFullDiskStopsWithAClearErrorAndTheNextRunGoesOn) {
  // A file-size limit between a segment (about 120 kB) and a dive's clip
  // (about 330 kB): the recording goes on, the cut fails.
  const pid_t limited = StartLive("limited.log", "prlimit --fsize=200000 ");
  Stream(kStreamStartS + 0.01, 8.4, port_);  // the first dive
  const int rc = WaitExit(limited);
  const std::string log = Slurp(dir_ / "limited.log");
  EXPECT_EQ(rc, kExitResource) << log;
  EXPECT_NE(log.find("could not cut"), std::string::npos) << log;
  EXPECT_NE(log.find("file-size limit"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out_ / "clips" / "dive-01.mp4"));
  if (fs::exists(out_ / "clips"))
    for (const auto& f : fs::directory_iterator(out_ / "clips"))
      ADD_FAILURE() << "left behind: " << f.path();
  EXPECT_GE(Slurp(out_ / "recording" / "take-01" / "segments.csv").size(), 20u);

  // Room again: the dive recorded before is cut and analysed.
  const pid_t again = StartLive("again.log");
  Stream(kStreamStartS + 8.34, 6.0, port_);
  EXPECT_EQ(WaitExit(again), 0) << Slurp(dir_ / "again.log");
  EXPECT_EQ(Status("dive-01"), "done") << Slurp(dir_ / "again.log");
  EXPECT_EQ(Read(out_ / "session.json")["entries"].size(), 1u);
}

TEST_F(PracticeLive, ATakeCalibratesOnceTheTagsAreInView) {
  // The first dive's stretch of the practice with every tag covered for its
  // first 4.5 s (someone standing in front of them as recording starts), as
  // a camera would send it (a key frame a second).
  const fs::path covered = dir_ / "covered.ts";
  const auto made = RunShell(fmt::format(
      "ffmpeg -nostdin -v error -ss {} -t 10 -i {} -vf \"{}\" -c:v libx264 -preset veryfast "
      "-crf 14 -g 60 -f mpegts {}",
      kStreamStartS, (Scene("practice") / "recording.mp4").string(),
      "drawbox=enable='lt(t,4.5)':x=850:y=220:w=90:h=400:color=gray:t=fill,"
      "drawbox=enable='lt(t,4.5)':x=100:y=320:w=70:h=140:color=gray:t=fill,"
      "drawbox=enable='lt(t,4.5)':x=590:y=495:w=45:h=45:color=gray:t=fill",
      covered.string()));
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const pid_t live = StartLive("covered.log", "", " --scan-only");
  Stream(0, 10, port_, covered);
  EXPECT_EQ(WaitExit(live), 0) << Slurp(dir_ / "covered.log");
  const std::string log = Slurp(dir_ / "covered.log");
  EXPECT_NE(log.find("part-00000.ts does not calibrate"), std::string::npos) << log;
  const Json found = Read(out_ / "practice.json")["dives"];
  ASSERT_EQ(found.size(), 1u) << log;
  const Json truth = Read(Scene("practice") / "truth.json")["dives"][0];
  EXPECT_NEAR(found[0]["takeoff_s"].get<double>() + kStreamStartS, truth["takeoff_s"].get<double>(),
              0.25);
  EXPECT_FALSE(fs::exists(out_ / "dive-01")) << "--scan-only analyses nothing";
}

TEST_F(PracticeLive, ASourceThatGivesNothingIsAClearErrorAndAStreamNeedsLive) {
  const auto missing =
      RunDivelab("practice file://" + (dir_ / "no-such-camera.ts").string() + " --live --config " +
                 cfg_.string() + " --out " + out_.string() + " < /dev/null");
  EXPECT_EQ(missing.exit_code, kExitResource) << missing.output;
  EXPECT_NE(missing.output.find("no video came from"), std::string::npos) << missing.output;
  EXPECT_NE(missing.output.find("No such file or directory"), std::string::npos)
      << "FFmpeg's own words" << missing.output;
  EXPECT_FALSE(fs::exists(out_ / "recording" / "take-01")) << "a take that recorded nothing";
  EXPECT_EQ(Read(out_ / "live.json")["takes"].size(), 0u);

  const auto no_live = RunDivelab("practice udp://127.0.0.1:" + std::to_string(port_) +
                                  " --config " + cfg_.string() + " --out " + out_.string());
  EXPECT_NE(no_live.exit_code, 0);
  EXPECT_NE(no_live.output.find("add --live"), std::string::npos) << no_live.output;
}

}  // namespace
}  // namespace divelab::testing_support
