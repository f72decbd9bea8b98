// `divelab synth`: a synthetic dive with known truth (landmarks, or a rendered video).
#include <fmt/format.h>

#include <iostream>

#include "app/cli_support.h"
#include "app/command.h"
#include "pipeline/options.h"
#include "synth/landmark_dive.h"
#include "synth/scene.h"

namespace divelab::app {
namespace {

namespace fs = std::filesystem;

struct SynthArgs {
  std::string config, out;
};

int RunSynth(const SynthArgs& args) {
  std::unique_ptr<Config> config =
      args.config.empty() ? Config::Empty() : Config::Load(args.config);
  struct SynthOptions {
    synth::LandmarkDiveOptions motion;
    std::optional<synth::SceneOptions> scene;
    std::optional<synth::PracticeScript> practice;
  };
  const fs::path config_dir =
      args.config.empty() ? fs::current_path() : fs::absolute(args.config).parent_path();
  const auto options = ReadOptions(*config, [&](const ConfigSection& root) {
    SynthOptions o;
    if (root.Has("scene")) o.scene = synth::ReadSceneOptions(root);
    // A practice to render (`practice.dives`), not the analysis's `practice`
    // keys; its motions are its dives' own.
    if (root.Section("practice").Has("dives"))
      o.practice = synth::ReadPracticeScript(root, config_dir);
    else
      o.motion = synth::ReadLandmarkDiveOptions(root);
    // The analysis's keys are known here too (read and checked, not used):
    // one config file, configs/default.yaml included, serves every subcommand.
    (void)pipeline::ReadPipelineOptions(root, config_dir);
    return o;
  });
  if (options.practice) {
    if (!options.scene)
      throw ConfigError("a practice is filmed: it needs a scene section", {.key = "scene"});
    const fs::path dir(args.out);
    const auto truth =
        synth::RenderPractice(*options.scene, *options.practice, dir / "recording.mp4");
    synth::WritePracticeTruth(dir, *options.scene, truth, config->EffectiveYaml());
    std::cout << fmt::format(
        "{} frames ({:.1f} s at {:g} fps): {} {}, {} balks, {} climbs out, "
        "{} walks\n",
        truth["frames"].get<long>(), truth["duration_s"].get<double>(),
        truth["frame_rate_hz"].get<double>(), truth["dives"].size(),
        options.practice->floor ? "jumps" : "dives", truth["balks"].size(),
        truth["climb_outs"].size(), truth["walks"].size());
    PrintOutputs(args.out);
    return 0;
  }
  auto dive = synth::MakeLandmarkDive(options.motion);
  if (options.scene) {
    const fs::path dir(args.out);
    const auto video = dir / (options.scene->codec == "h264" ? "video.mp4" : "video.avi");
    const auto truth = synth::RenderScene(*options.scene, dive, options.motion, video);
    synth::WriteSceneTruth(dir, dive, options.motion, *options.scene, truth,
                           config->EffectiveYaml());
  } else {
    synth::WriteLandmarkDive(args.out, dive, config->EffectiveYaml());
  }
  std::cout << fmt::format("{} frames; {} {:.3f} s, take-off {:.3f} s, apex {:.3f} m\n",
                           dive.track.size(), options.motion.standing ? "press start" : "touchdown",
                           dive.truth.touchdown_s, dive.truth.takeoff_s, dive.truth.apex_height_m);
  PrintOutputs(args.out);
  return 0;
}

}  // namespace

Command RegisterSynth(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<SynthArgs>();
  auto* syn = app.add_subcommand(
      "synth",
      "synthetic springboard dive with known ground truth -> landmarks.csv, truth.json "
      "(and video.mp4 with a scene section)");
  syn->add_option("-c,--config", args->config,
                  "YAML config (e.g. configs/synth/forward_jump.yaml)");
  AddOutFolder(syn, args->out, "output folder")->required();
  return {syn, [args] { return RunSynth(*args); }};
}

}  // namespace divelab::app
