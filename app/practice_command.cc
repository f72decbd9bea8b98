// `divelab practice RECORDING --out DIR`: a whole practice from one
// recording. The scan finds each dive (pipeline/practice.h), each is cut into
// its own clip, frame-accurate, and the clips are analysed as `divelab batch`
// analyses a session: one process per dive, resumable, failures isolated,
// the session report at the end, the recording's times in session.json.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>

#include "app/batch.h"
#include "app/cli_support.h"
#include "app/command.h"
#include "app/practice_support.h"
#include "capture/calibration.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/hash.h"
#include "pipeline/options.h"
#include "pipeline/practice.h"

namespace divelab::app {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// The first seconds of the recording calibrate the whole (a camera on a
// tripod); where the targets are hidden then, the error says so.
constexpr double kCalibrationSpanS = 5.0;

int RunPractice(PracticeArgs& args, const std::string& self) {
  if (args.live) return RunLivePractice(args, self);
  if (capture::IsLiveSource(args.recording))
    throw Error(fmt::format("\"{}\" is a camera or a stream, not a file", args.recording),
                {.key = "RECORDING"}, "add --live to record it and analyse its dives as they come");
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
  const char* what = options.practice.floor ? "jump" : "dive";
  std::cerr << fmt::format(
      "practice: {} {}(s) found in {:.1f} s of recording, {} movement(s) that were not {}s "
      "(scanned in {:.1f} s, {:.1f}x real time)\n",
      scan.dives.size(), what, scan.duration_s, scan.rejected.size(), what, scan_s,
      scan.duration_s / std::max(scan_s, 1e-3));
  for (size_t k = 0; k < scan.dives.size(); ++k) {
    const auto& d = scan.dives[k];
    std::cerr << fmt::format("  {} {}: take-off {:.2f} s, {} {:.2f} s; clip {:.2f}..{:.2f} s\n",
                             d.dry_land ? "jump" : "dive", k + 1, d.takeoff_s,
                             d.dry_land ? "landing" : "entry", d.entry_s, d.clip_start_s,
                             d.clip_end_s);
  }
  for (const auto& r : scan.rejected)
    std::cerr << fmt::format("  not a {}, {:.1f}..{:.1f} s: {}\n", what, r.start_s, r.end_s, r.why);

  EnsureDirectory(out);
  Json practice = pipeline::PracticeScanJson(scan);
  practice["recording"] = recording.string();
  WriteFileAtomically(out / "practice.json", practice.dump(2) + "\n");
  if (args.scan_only) {
    std::cout << "scan in " << (out / "practice.json").string() << "\n";
    return 0;
  }
  if (scan.dives.empty()) {
    throw Error(options.practice.floor ? "the scan found no jump in the recording"
                                       : "the scan found no dive in the recording",
                {.file = recording.string()},
                options.practice.floor
                    ? "see practice.json for what moved and why it was not taken for a jump; "
                      "check the calibration (the floor is y = 0 in its plane)"
                    : "see practice.json for what moved and why it was not taken for a dive; "
                      "check board.height_above_water_m and the calibration");
  }
  const std::vector<std::string> divers =
      args.divers.empty() ? std::vector<std::string>{} : SplitDiverNames(args.divers);
  const std::string sha = Sha256OfFile(recording);
  pipeline::Session session;
  session.source = recording;
  session.practice = practice;
  for (size_t k = 0; k < scan.dives.size(); ++k) {
    const auto& d = scan.dives[k];
    pipeline::SessionEntry e;
    e.id = fmt::format("dive-{:02}", k + 1);
    e.video = CutClip({.input = recording.string(), .identity = {{"recording_sha256", sha}}},
                      d.clip_start_s, d.clip_end_s, out / "clips", e.id);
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
  cmd->add_option("RECORDING", args->recording,
                  "the recording (one video file); with --live a camera (/dev/video0) or a "
                  "stream (udp://..., http://..., rtsp://...)")
      ->required();
  cmd->add_flag("--live", args->live,
                "record RECORDING (a camera or a stream) into the session folder in segments "
                "and analyse each dive as soon as the diver is in the water; until the source "
                "stops or Ctrl-C; run again to go on");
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
