// `divelab calibrate`: AprilTag targets in the plane of the dive -> calibration.json.
#include <fmt/format.h>

#include <iostream>

#include "app/cli_support.h"
#include "app/command.h"
#include "pipeline/stages.h"

namespace divelab::app {
namespace {

struct CalibrateArgs {
  std::string video, config, out;
};

int RunCalibrate(const CalibrateArgs& args) {
  const LoadedConfig l = LoadConfig(args.config);
  const auto result = pipeline::RunCalibration(l.options, args.video, std::nullopt);
  pipeline::WriteCalibrationFolder(args.out, result, std::nullopt, RunYaml(l, args.video),
                                   Inputs(l, "video", args.video));
  long used = 0;
  for (const auto& t : result.tag_reports) used += t.used;
  std::cout << fmt::format(
      "{} frames looked at; {} tags used, {} corner points; reprojection RMS {:.3f} px (max "
      "{:.3f}); scale {:.5f} m/px at the image centre\n",
      result.frames.size(), used, result.points_used, result.rms_error_px, result.max_error_px,
      result.scale_m_per_px);
  PrintWarnings(result.warnings);
  PrintOutputs(args.out);
  return 0;
}

}  // namespace

Command RegisterCalibrate(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<CalibrateArgs>();
  auto* cal = app.add_subcommand(
      "calibrate",
      "AprilTag targets in the plane of the dive -> pixel-to-metre homography, reprojection "
      "errors, board tip -> calibration.json");
  cal->add_option("VIDEO", args->video, "the video")->required();
  cal->add_option("-c,--config", args->config, "YAML config (sections video, calibration)");
  AddOutFolder(cal, args->out, "output folder")->required();
  return {cal, [args] { return RunCalibrate(*args); }};
}

}  // namespace divelab::app
