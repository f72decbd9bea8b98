// `divelab board`: a board's stiffness, effective mass and period at contact points.
#include <iostream>

#include "app/cli_support.h"
#include "app/command.h"
#include "simulate/outputs.h"

namespace divelab::app {
namespace {

struct BoardArgs {
  std::string config;
  std::vector<double> points = {0.2, 0.4, 0.6, 0.8};
  bool json = false;
};

int RunBoard(const BoardArgs& args) {
  const LoadedConfig l = LoadConfig(args.config);
  std::cout << simulate::BoardReport(l.options.simulate.board_selection, args.points,
                                     l.options.config_dir, args.json);
  return 0;
}

}  // namespace

Command RegisterBoard(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<BoardArgs>();
  auto* brd = app.add_subcommand(
      "board", "stiffness, effective mass and period of a board at contact points");
  brd->add_option("-c,--config", args->config,
                  "YAML config: board.file, board.model (table | fe), board.fulcrum");
  brd->add_option("--at", args->points,
                  "contact points, m from the free end (default 0.2 0.4 0.6 0.8)");
  brd->add_flag("--json", args->json, "machine-readable output");
  return {brd, [args] { return RunBoard(*args); }};
}

}  // namespace divelab::app
