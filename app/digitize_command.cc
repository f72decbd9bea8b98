// `divelab digitize`: 16 landmarks per frame from a video -> landmarks.csv.
#include "app/cli_support.h"
#include "app/command.h"
#include "app/progress.h"
#include "app/track_summary.h"
#include "core/hash.h"
#include "pipeline/stages.h"

namespace divelab::app {
namespace {

namespace fs = std::filesystem;

struct DigitizeArgs {
  std::string video, calibration, config, out;
  bool pixels_only = false;
};

int RunDigitize(const DigitizeArgs& args) {
  const LoadedConfig l = LoadConfig(args.config);
  ConfigureThreads(l.options);
  if (args.pixels_only && !args.calibration.empty()) {
    throw ConfigError("--pixels-only and --calibration exclude each other",
                      {.key = "--pixels-only"});
  }
  std::optional<capture::CalibrationResult> calibration;
  if (!args.pixels_only) {
    calibration = pipeline::RunCalibration(
        l.options, args.video,
        args.calibration.empty() ? std::nullopt : std::optional<fs::path>(args.calibration));
  }
  auto progress = StderrProgress(true);
  const auto r = pipeline::RunDigitize(l.options, args.video, calibration ? &*calibration : nullptr,
                                       &*progress);
  auto inputs = Inputs(l, "video", args.video);
  if (!args.calibration.empty()) inputs["calibration.json"] = Sha256OfFile(args.calibration);
  pipeline::WriteLandmarksFolder(args.out, r, l.options, args.video, RunYaml(l, args.video),
                                 inputs);
  PrintTrack(r);
  PrintOutputs(args.out);
  return 0;
}

}  // namespace

Command RegisterDigitize(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<DigitizeArgs>();
  auto* dig = app.add_subcommand(
      "digitize",
      "16 landmarks per frame from a video (BlazePose or marker backend) -> landmarks.csv, "
      "overlay.mp4");
  dig->add_option("VIDEO", args->video, "the video")->required();
  dig->add_option(
      "--calibration", args->calibration,
      "calibration.json (default: calibrate this video with the config's calibration section)");
  dig->add_flag(
      "--pixels-only", args->pixels_only,
      "no calibration: landmarks in pixels only (metre columns empty; BlazePose backend)");
  dig->add_option("-c,--config", args->config,
                  "YAML config (sections video, calibration, digitize)");
  AddOutFolder(dig, args->out, "output folder")->required();
  return {dig, [args] { return RunDigitize(*args); }};
}

}  // namespace divelab::app
