// `divelab optimize` (also `optimise`): the timing of the movement patterns
// that would give the most height.
#include <iostream>

#include "app/cli_support.h"
#include "app/command.h"
#include "pipeline/stages.h"
#include "simulate/optimise.h"
#include "simulate/outputs.h"

namespace divelab::app {
namespace {

namespace fs = std::filesystem;

struct OptimizeArgs {
  std::string input, config, out;
};

int RunOptimize(const OptimizeArgs& args) {
  const LoadedConfig l = LoadConfig(args.config);
  const auto perf = LoadPerformanceInput(args.input, l.options);
  const auto result =
      simulate::OptimiseTiming(l.options.simulate.optimise, l.options.simulate.simulation, perf);
  pipeline::WriteOptimisationFolder(
      args.out, result, perf, l.config->EffectiveYaml(),
      Inputs(l, "input", fs::is_directory(args.input) ? "" : args.input));
  std::cout << simulate::OptimisationTable(result, perf);
  PrintOutputs(args.out);
  return 0;
}

}  // namespace

Command RegisterOptimize(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<OptimizeArgs>();
  auto* opt = app.add_subcommand(
      "optimize",
      "timing optimisation of the movement patterns for maximum flight height (Jacobi, "
      "Gauss-Seidel, exhaustive grid, sub-frame refinement) -> optimisation.json, shifts.csv "
      "(also: optimise)");
  // The spelling of `analyze`; the British one, which the config keys,
  // flags and folders keep, is still taken.
  opt->alias("optimise");
  opt->add_option("INPUT", args->input,
                  "`divelab kinematics` output folder, a landmark CSV, or a movement_patterns.csv")
      ->required();
  opt->add_option("-c,--config", args->config, "YAML config (sections board, simulate, optimise)");
  AddOutFolder(opt, args->out, "output folder")->required();
  return {opt, [args] { return RunOptimize(*args); }};
}

}  // namespace divelab::app
