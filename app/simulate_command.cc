// `divelab simulate`: the diver on the board from a performance.
#include <fmt/format.h>

#include <iostream>

#include "app/cli_support.h"
#include "app/command.h"
#include "pipeline/stages.h"
#include "simulate/outputs.h"

namespace divelab::app {
namespace {

namespace fs = std::filesystem;

struct SimulateArgs {
  std::string input, config, out;
  bool hurdle = false;
};

int RunSimulate(const SimulateArgs& args) {
  const LoadedConfig l = LoadConfig(args.config);
  const auto perf = LoadPerformanceInput(args.input, l.options);
  const auto r = pipeline::RunSimulation(l.options, perf, args.hurdle);
  pipeline::WriteSimulationFolder(
      args.out, r, l.options, l.config->EffectiveYaml(),
      Inputs(l, "input", fs::is_directory(args.input) ? "" : args.input));
  const auto& state = r.state;
  std::cout << fmt::format(
      "board k = {:.0f} N/m, m = {:.2f} kg; touchdown {:.3f} s, max depression {:.3f} s "
      "({:.3f} m), take-off {:.3f} s\ntake-off CG y = {:.3f} m, vy = {:.3f} m/s, h = {:.3f} m "
      "(observed take-off {:.3f} s)\n",
      l.options.simulate.simulation.board.stiffness_n_per_m,
      l.options.simulate.simulation.board.effective_mass_kg, state.touchdown_s,
      state.max_depression_s, state.max_depression_m, state.takeoff_s, state.cg_y_m,
      state.cg_vy_m_per_s, state.height_m, perf.takeoff_s);
  PrintOutputs(args.out);
  return 0;
}

}  // namespace

Command RegisterSimulate(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<SimulateArgs>();
  auto* sim = app.add_subcommand(
      "simulate",
      "simulate the diver on the springboard from a performance (a kinematics output folder or a "
      "landmark CSV) -> simulation.csv, takeoff.json");
  sim->add_option("INPUT", args->input,
                  "`divelab kinematics` output folder, a landmark CSV, or a movement_patterns.csv "
                  "(with the touchdown state in the config's performance section)")
      ->required();
  sim->add_option("-c,--config", args->config, "YAML config (sections board, simulate)");
  AddOutFolder(sim, args->out, "output folder")->required();
  sim->add_flag("--hurdle", args->hurdle, "start in the hurdle flight (default: at touchdown)");
  return {sim, [args] { return RunSimulate(*args); }};
}

}  // namespace divelab::app
