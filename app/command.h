// The `divelab` subcommands as a table (COLMAP's CLI is the model): each
// subcommand's file declares its options on the command line and returns
// what runs it; main() is the table and the one error handler.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace divelab::app {

/// A registered subcommand: its parser and what runs it once parsed.
struct Command {
  CLI::App* cli = nullptr;
  /// Runs the subcommand; returns the exit code. Throws divelab::Error for
  /// what stops it (main prints it and maps it to an exit code).
  std::function<int()> run;
};

/// What every subcommand may need from the process.
struct CommandContext {
  /// This program's own file (the batch starts it for each analysis).
  std::string self;
};

/// Adds one subcommand to `app`.
using CommandRegistrar = Command (*)(CLI::App& app, const CommandContext& context);

Command RegisterAnalyze(CLI::App& app, const CommandContext& context);
Command RegisterReport(CLI::App& app, const CommandContext& context);
Command RegisterBatch(CLI::App& app, const CommandContext& context);
Command RegisterKinematics(CLI::App& app, const CommandContext& context);
Command RegisterSynth(CLI::App& app, const CommandContext& context);
Command RegisterSimulate(CLI::App& app, const CommandContext& context);
Command RegisterOptimize(CLI::App& app, const CommandContext& context);
Command RegisterExperiment(CLI::App& app, const CommandContext& context);
Command RegisterBoard(CLI::App& app, const CommandContext& context);
Command RegisterCalibrate(CLI::App& app, const CommandContext& context);
Command RegisterImport(CLI::App& app, const CommandContext& context);
Command RegisterDigitize(CLI::App& app, const CommandContext& context);
Command RegisterAdvise(CLI::App& app, const CommandContext& context);
Command RegisterServe(CLI::App& app, const CommandContext& context);
Command RegisterPractice(CLI::App& app, const CommandContext& context);
/// `kb lint` and `kb show`: one entry each, under the `kb` subcommand.
std::vector<Command> RegisterKb(CLI::App& app, const CommandContext& context);

}  // namespace divelab::app
