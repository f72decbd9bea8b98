// The divelab command line. Every stage is a subcommand that reads and writes
// artifact files. Errors are caught here, once, and printed as one line.
// Exit codes: 0 success, 1 bad input or failure, 2 usage error.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "core/config.h"
#include "core/error.h"
#include "kinematics/kinematics.h"
#include "synth/landmark_dive.h"

namespace {

using divelab::Config;
using divelab::Error;

std::unique_ptr<Config> LoadConfig(const std::string& path) {
  return path.empty() ? Config::Empty() : Config::Load(path);
}

int RunKinematics(const std::string& input, const std::string& config_path,
                  const std::string& out_dir) {
  auto config = LoadConfig(config_path);
  const auto options = divelab::ReadOptions(*config, divelab::kinematics::ReadKinematicsOptions);
  const auto track = divelab::kinematics::ReadLandmarkCsv(input);
  spdlog::info("read {} frames from {}", track.size(), input);
  const auto result = divelab::kinematics::ComputeKinematics(options, track);
  divelab::kinematics::WriteKinematicsOutputs(out_dir, result, config->EffectiveYaml());
  for (const auto& w : result.warnings) spdlog::warn("{}", w);
  const auto& p = result.phases;
  std::cout << fmt::format(
      "touchdown {:.3f} s (frame {}), max depression {:.3f} s, take-off {:.3f} s (frame {})\n",
      p.touchdown.time_s, p.touchdown.frame, p.max_depression.time_s, p.takeoff.time_s,
      p.takeoff.frame);
  if (result.flight.valid) {
    std::cout << fmt::format(
        "take-off CG velocity {:.3f} m/s; apex {:.3f} m (fit), h = v^2/2g + y = {:.3f} m\n",
        result.flight.vy0_m_per_s, result.flight.apex_height_m, result.flight.criterion_height_m);
  }
  std::cout << "outputs in " << std::filesystem::absolute(out_dir).string() << "\n";
  return 0;
}

int RunSynth(const std::string& config_path, const std::string& out_dir) {
  auto config = LoadConfig(config_path);
  const auto options = divelab::ReadOptions(*config, divelab::synth::ReadLandmarkDiveOptions);
  const auto dive = divelab::synth::MakeLandmarkDive(options);
  divelab::synth::WriteLandmarkDive(out_dir, dive, config->EffectiveYaml());
  std::cout << fmt::format("{} frames; touchdown {:.3f} s, take-off {:.3f} s, apex {:.3f} m\n",
                           dive.track.size(), dive.truth.touchdown_s, dive.truth.takeoff_s,
                           dive.truth.apex_height_m);
  std::cout << "outputs in " << std::filesystem::absolute(out_dir).string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "divelab: springboard dive analysis — landmarks to centre of mass, phases, movement "
      "patterns and more.\nRun 'divelab SUBCOMMAND --help' for each stage."};
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "print progress and details on stderr");

  std::string input, config_path, out_dir;
  auto* kin = app.add_subcommand(
      "kinematics",
      "landmark CSV -> smoothed segment and CG kinematics, joint angles, dive phases, flight "
      "fit, movement patterns, segment-mass and board estimates");
  kin->add_option("LANDMARKS", input, "landmark CSV (format: README, 'Landmark CSV')")->required();
  kin->add_option("-c,--config", config_path, "YAML config (keys: configs/default.yaml)");
  kin->add_option("-o,--out", out_dir, "output folder")->required();

  auto* syn = app.add_subcommand(
      "synth", "synthetic springboard jump with known ground truth -> landmarks.csv, truth.json");
  syn->add_option("-c,--config", config_path, "YAML config (e.g. configs/synth/forward_jump.yaml)");
  syn->add_option("-o,--out", out_dir, "output folder")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  auto logger = spdlog::stderr_color_mt("divelab");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("%^%l%$: %v");
  spdlog::set_level(verbose ? spdlog::level::info : spdlog::level::warn);

  try {
    if (kin->parsed()) return RunKinematics(input, config_path, out_dir);
    if (syn->parsed()) return RunSynth(config_path, out_dir);
  } catch (const Error& e) {
    std::cerr << "divelab: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "divelab: internal error: " << e.what()
              << " — please report this with the input that caused it\n";
    return 1;
  }
  return 2;
}
