// `divelab experiment`: a sweep of a setting (fulcrum, stiffness, contact point, mass, shifts).
#include <iostream>

#include "app/cli_support.h"
#include "app/command.h"
#include "simulate/experiment.h"
#include "simulate/outputs.h"

namespace divelab::app {
namespace {

namespace fs = std::filesystem;

struct ExperimentArgs {
  std::string file, out;
};

int RunExperiment(const ExperimentArgs& args) {
  std::unique_ptr<Config> config = Config::Load(args.file);
  simulate::ExperimentSpec spec;
  const fs::path dir = fs::absolute(args.file).parent_path();
  const pipeline::PipelineOptions options = ReadOptions(*config, [&](const ConfigSection& root) {
    spec = simulate::ReadExperimentSpec(root);
    return pipeline::ReadPipelineOptions(root, dir);
  });
  const auto result = simulate::RunExperiment(spec, options.kinematics, options.simulate, dir);
  simulate::WriteExperimentOutputs(args.out, result, config->EffectiveYaml());
  std::cout << result.Summary();
  PrintOutputs(args.out);
  return 0;
}

}  // namespace

Command RegisterExperiment(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<ExperimentArgs>();
  auto* exp = app.add_subcommand("experiment",
                                 "sweep a setting (fulcrum, stiffness, contact point, body mass, "
                                 "shift range) -> experiment.csv and a printed summary");
  exp->add_option("EXPERIMENT", args->file, "experiment YAML (configs/experiments/)")->required();
  AddOutFolder(exp, args->out, "output folder")->required();
  return {exp, [args] { return RunExperiment(*args); }};
}

}  // namespace divelab::app
