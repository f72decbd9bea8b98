// `divelab practice RECORDING --out DIR`: a whole practice from one
// recording. The scan finds each dive (pipeline/practice.h), each is cut into
// its own clip, frame-accurate, and the clips are analysed as `divelab batch`
// analyses a session: one process per dive, resumable, failures isolated,
// the session report at the end, the recording's times in session.json.
#include <fmt/format.h>
#include <pthread.h>
#include <spawn.h>
#include <sys/wait.h>

#include <csignal>
#include <functional>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>

#include "app/batch.h"
#include "app/cli_support.h"
#include "app/command.h"
#include "app/session_server.h"
#include "capture/calibration.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/hash.h"
#include "pipeline/options.h"
#include "pipeline/practice.h"

extern char** environ;

namespace divelab::app {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

struct PracticeArgs {
  BatchArgs batch;
  std::string recording;
  bool scan_only = false;
  /// The divers in the order they take turns (--divers "Ann,Ben"): dive k
  /// is the (k mod n)-th's.
  std::string divers;
  /// Serve the session folder while the dives are analysed (--serve).
  bool serve = false;
  SessionServerOptions server;
};

std::vector<std::string> SplitNames(const std::string& list) {
  std::vector<std::string> names;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t end = std::min(list.find(',', start), list.size());
    std::string name = list.substr(start, end - start);
    const size_t a = name.find_first_not_of(' '), b = name.find_last_not_of(' ');
    name = a == std::string::npos ? "" : name.substr(a, b - a + 1);
    if (name.empty())
      throw ConfigError("--divers has an empty name", {.key = "--divers"},
                        "give the names separated by commas: --divers \"Ann,Ben\"");
    names.push_back(name);
    start = end + 1;
  }
  return names;
}

// The first seconds of the recording calibrate the whole (a camera on a
// tripod); where the targets are hidden then, the error says so.
constexpr double kCalibrationSpanS = 5.0;

// Runs `argv` (no shell: the paths are the user's), waits; its exit status.
int Run(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The clip of one dive, re-encoded so that it starts on the frame asked for
// (a stream copy could start only at a key frame), nearly losslessly (CRF
// 12: the analysis must read what the recording shows). Kept when the same
// window of the same recording was cut before.
fs::path CutClip(const fs::path& recording, const std::string& recording_sha256,
                 const pipeline::FoundDive& d, const fs::path& dir, const std::string& id) {
  const fs::path clip = dir / (id + ".mp4"), record = dir / (id + ".json");
  const Json want{
      {"recording_sha256", recording_sha256}, {"start_s", d.clip_start_s}, {"end_s", d.clip_end_s}};
  if (fs::exists(clip)) {
    std::ifstream in(record);
    try {
      if (in && Json::parse(in) == want) return clip;
    } catch (const nlohmann::json::exception&) {
      // Damaged: cut again.
    }
  }
  EnsureDirectory(dir);
  const fs::path tmp = TemporarySibling(clip);
  const int rc = Run({"ffmpeg",
                      "-nostdin",
                      "-v",
                      "error",
                      "-y",
                      "-ss",
                      fmt::format("{:.6f}", d.clip_start_s),
                      "-i",
                      recording.string(),
                      "-t",
                      fmt::format("{:.6f}", d.clip_end_s - d.clip_start_s),
                      "-map",
                      "0:v:0",
                      "-c:v",
                      "libx264",
                      "-preset",
                      "veryfast",
                      "-crf",
                      "12",
                      "-pix_fmt",
                      "yuv420p",
                      "-an",
                      "-f",
                      "mp4",
                      tmp.string()});
  if (rc != 0) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw ResourceError(
        fmt::format("ffmpeg could not cut {:.2f}..{:.2f} s of the recording (exit {})",
                    d.clip_start_s, d.clip_end_s, rc),
        {.file = recording.string()},
        "check that ffmpeg is installed (scripts/setup) and the disk");
  }
  MoveIntoPlace(tmp, clip);
  WriteFileAtomically(record, want.dump(2) + "\n");
  return clip;
}

// Serves `dir` while `work` runs, then until SIGINT or SIGTERM. The
// server's threads never take those signals (they are blocked when the
// threads start); the batch's own handler has them while it runs, so that a
// Ctrl-C then stops the analyses as in `divelab batch`.
int ServeWhile(const fs::path& dir, const SessionServerOptions& options,
               const std::function<int()>& work) {
  const sigset_t stop_signals = StopSignals();
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  SessionServer server(dir, options);
  server.Start();
  std::cout << "serving " << dir.string() << " at " << server.Url() << std::endl;
  pthread_sigmask(SIG_UNBLOCK, &stop_signals, nullptr);
  const int rc = work();  // a throw stops the server on its way out
  // The batch leaves its handler in place: back to waiting for the signal.
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::cout << "every dive analysed; still serving at " << server.Url() << " (Ctrl-C stops)"
            << std::endl;
  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  server.Stop();
  return rc;
}

int RunPractice(PracticeArgs& args, const std::string& self) {
  const fs::path recording = fs::absolute(args.recording), out = fs::absolute(args.batch.out);
  if (!fs::is_regular_file(recording))
    throw Error("the recording does not exist", {.file = recording.string()});
  std::unique_ptr<Config> config;
  const auto options =
      pipeline::LoadPipelineOptions(args.batch.config, args.batch.analysis.Overrides(), &config);
  options.practice.CheckBoardHeight();

  const auto t0 = std::chrono::steady_clock::now();
  capture::VideoOptions first = options.video;
  first.end_s = std::min(first.end_s, first.start_s + kCalibrationSpanS);
  const auto calibration = capture::CalibrateVideo(recording, first, options.calibration);
  const auto scan = pipeline::ScanPractice(recording, options.video, calibration, options.practice);
  const double scan_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << fmt::format(
      "practice: {} dive(s) found in {:.1f} s of recording, {} movement(s) that were not dives "
      "(scanned in {:.1f} s, {:.1f}x real time)\n",
      scan.dives.size(), scan.duration_s, scan.rejected.size(), scan_s,
      scan.duration_s / std::max(scan_s, 1e-3));
  for (size_t k = 0; k < scan.dives.size(); ++k) {
    const auto& d = scan.dives[k];
    std::cerr << fmt::format(
        "  dive {}: take-off {:.2f} s, entry {:.2f} s; clip {:.2f}..{:.2f} s\n", k + 1, d.takeoff_s,
        d.entry_s, d.clip_start_s, d.clip_end_s);
  }
  for (const auto& r : scan.rejected)
    std::cerr << fmt::format("  not a dive, {:.1f}..{:.1f} s: {}\n", r.start_s, r.end_s, r.why);

  EnsureDirectory(out);
  Json practice = pipeline::PracticeScanJson(scan);
  practice["recording"] = recording.string();
  WriteFileAtomically(out / "practice.json", practice.dump(2) + "\n");
  if (args.scan_only) {
    std::cout << "scan in " << (out / "practice.json").string() << "\n";
    return 0;
  }
  if (scan.dives.empty()) {
    throw Error("the scan found no dive in the recording", {.file = recording.string()},
                "see practice.json for what moved and why it was not taken for a dive; check "
                "board.height_above_water_m and the calibration");
  }
  const std::vector<std::string> divers =
      args.divers.empty() ? std::vector<std::string>{} : SplitNames(args.divers);
  const std::string sha = Sha256OfFile(recording);
  pipeline::Session session;
  session.source = recording;
  session.practice = practice;
  for (size_t k = 0; k < scan.dives.size(); ++k) {
    const auto& d = scan.dives[k];
    pipeline::SessionEntry e;
    e.id = fmt::format("dive-{:02}", k + 1);
    e.video = CutClip(recording, sha, d, out / "clips", e.id);
    e.where = fmt::format("{} at {:.2f} s", recording.filename().string(), d.takeoff_s);
    e.window = pipeline::SessionEntry::RecordingWindow{recording.string(), d.clip_start_s,
                                                       d.clip_end_s, d.takeoff_s, d.entry_s};
    if (!divers.empty()) e.athlete = divers[k % divers.size()];
    session.entries.push_back(std::move(e));
  }
  if (!args.serve) {
    args.batch.given = std::move(session);
    return RunBatch(args.batch, self);
  }
  // The page is there before the first dive is analysed.
  pipeline::WriteSessionJson(out, session);
  args.batch.given = std::move(session);
  return ServeWhile(out, args.server, [&] { return RunBatch(args.batch, self); });
}

}  // namespace

Command RegisterPractice(CLI::App& app, const CommandContext& context) {
  auto args = std::make_shared<PracticeArgs>();
  auto* cmd = app.add_subcommand(
      "practice",
      "a whole practice from one recording (static camera): finds every dive, cuts each into "
      "its own clip and analyses them as `batch` does; session.json keeps each dive's time in "
      "the recording and what the scan rejected, and why");
  cmd->add_option("RECORDING", args->recording, "the recording (one video file)")->required();
  AddOutFolder(cmd, args->batch.out,
               "the session folder: practice.json, clips/, one analysis "
               "folder per dive");
  cmd->add_option("-c,--config", args->batch.config,
                  "YAML config (keys: configs/default.yaml; the scan: practice.*; "
                  "board.height_above_water_m is needed)");
  cmd->add_option("-j,--jobs", args->batch.jobs, "dives analysed at once (default: the cores)")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--scan-only", args->scan_only, "find the dives and write practice.json only");
  cmd->add_flag("--retry-failed", args->batch.retry_failed,
                "analyse the dives that failed before again");
  cmd->add_flag("--force", args->batch.force, "analyse every dive again");
  cmd->add_option("--divers", args->divers,
                  "the divers in the order they take turns, comma-separated (\"Ann,Ben\": dives "
                  "1, 3, 5... are Ann's): names the dives for the session and the athlete store");
  cmd->add_flag("--serve", args->serve,
                "serve the session folder as `divelab serve` does while the dives are analysed, "
                "and after until Ctrl-C");
  cmd->add_option("--port", args->server.port, "with --serve: TCP port")->capture_default_str();
  cmd->add_option("--bind", args->server.bind_address,
                  "with --serve: address to listen on (not loopback: behind an access token)")
      ->capture_default_str();
  args->batch.analysis.Register(cmd);
  const std::string self = context.self;
  return {cmd, [args, self] { return RunPractice(*args, self); }};
}

}  // namespace divelab::app
