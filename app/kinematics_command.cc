// `divelab kinematics`: a landmark CSV -> the kinematics folder.
#include <spdlog/spdlog.h>

#include <fmt/format.h>

#include <iostream>

#include "app/cli_support.h"
#include "app/command.h"
#include "core/landmark_track.h"
#include "kinematics/kinematics.h"
#include "pipeline/stages.h"

namespace divelab::app {
namespace {

struct KinematicsArgs {
  std::string input, config, out;
};

int RunKinematics(const KinematicsArgs& args) {
  const LoadedConfig l = LoadConfig(args.config);
  const auto track = ReadLandmarkCsv(args.input);
  spdlog::info("read {} frames from {}", track.size(), args.input);
  const auto result = kinematics::ComputeKinematics(l.options.kinematics, track);
  pipeline::WriteKinematicsFolder(args.out, result, l.config->EffectiveYaml(),
                                  Inputs(l, "landmarks.csv", args.input));
  PrintWarnings(result.warnings);
  const auto& p = result.phases;
  const auto& start = p.contact_start();
  std::cout << fmt::format(
      "{} {:.3f} s (frame {}), max depression {:.3f} s, take-off {:.3f} s (frame {})\n",
      p.approach == kinematics::Approach::kStanding ? "press start" : "touchdown", start.time_s,
      start.frame, p.max_depression.time_s, p.takeoff.time_s, p.takeoff.frame);
  if (result.flight.valid) {
    std::cout << fmt::format(
        "take-off CG velocity {:.3f} m/s; apex {:.3f} m (fit), h = v^2/2g + y = {:.3f} m\n",
        result.flight.vy0_m_per_s, result.flight.apex_height_m, result.flight.criterion_height_m);
  }
  PrintOutputs(args.out);
  return 0;
}

}  // namespace

Command RegisterKinematics(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<KinematicsArgs>();
  auto* kin = app.add_subcommand(
      "kinematics",
      "landmark CSV -> smoothed segment and CG kinematics, joint angles, dive phases, flight "
      "fit, rotation, movement patterns, segment-mass and board estimates");
  kin->add_option("LANDMARKS", args->input, "landmark CSV (format: README, 'Landmark CSV')")
      ->required();
  kin->add_option("-c,--config", args->config, "YAML config (keys: configs/default.yaml)");
  AddOutFolder(kin, args->out, "output folder")->required();
  return {kin, [args] { return RunKinematics(*args); }};
}

}  // namespace divelab::app
