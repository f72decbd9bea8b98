// What the subcommands share: the config read by the one reader, the run.yaml
// text and manifest inputs of a stage folder, the warnings and outputs printed.
#pragma once

#include <signal.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "pipeline/options.h"
#include "pipeline/stages.h"
#include "report/report.h"
#include "simulate/performance.h"

namespace divelab::app {

/// SIGINT and SIGTERM: what stops a command that runs until told to (taken
/// with sigwait by the commands that serve).
sigset_t StopSignals();

/// The options of every stage from one file, read by the one reader.
struct LoadedConfig {
  std::unique_ptr<Config> config;
  pipeline::PipelineOptions options;
  std::string config_sha256;
};

/// Reads a config file (empty: the defaults) with `--set` overrides.
LoadedConfig LoadConfig(const std::string& path, const std::vector<ConfigOverride>& overrides = {});

/// run.yaml of a subcommand's output: the effective config and its input.
std::string RunYaml(const LoadedConfig& l, const std::string& input);

/// A manifest's inputs: the config's hash and, when `file` is given, its hash as `role`.
pipeline::ManifestInputs Inputs(const LoadedConfig& l, const std::string& role,
                                const std::filesystem::path& file);

/// Declares -o,--out: a folder to write into, checked before anything runs
/// (not empty, not an existing file), so that every subcommand refuses the
/// same mistakes with the same usage error.
CLI::Option* AddOutFolder(CLI::App* command, std::string& out, const std::string& help);

void PrintWarnings(const std::vector<std::string>& warnings);

/// "outputs in DIR" on stdout.
void PrintOutputs(const std::filesystem::path& out);

/// OpenCV's worker threads are process-wide: set once, here, so the pose
/// backend's frames in flight share the cores.
void ConfigureThreads(const pipeline::PipelineOptions& o);

/// A performance from a kinematics folder, a movement-pattern file or a
/// landmark CSV (simulate and optimize take any of them).
simulate::Performance LoadPerformanceInput(const std::string& input,
                                           const pipeline::PipelineOptions& options);

/// Writes the report of an analysis folder and says where it is.
void WriteAndAnnounceReport(const std::filesystem::path& dir, const report::ReportOptions& options,
                            bool pdf);

}  // namespace divelab::app
