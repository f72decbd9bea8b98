// The divelab command line. `divelab analyze` runs the whole pipeline; every
// stage is also a subcommand that reads and writes the same artifact files
// through the same functions (pipeline/stages.h). main() is the table of
// subcommands (each in its own file of app/, registered by app/command.h)
// and the one error handler: errors are caught here, once, printed as one
// line, and mapped to an exit code by their kind: 0 success, 2 usage,
// 3 input, 4 config, 5 model, 6 resource, 70 internal.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "app/command.h"
#include "core/error.h"

namespace {

namespace fs = std::filesystem;
using divelab::app::Command;
using divelab::app::CommandRegistrar;

// The subcommands, in the order --help lists them.
constexpr CommandRegistrar kCommands[] = {
    divelab::app::RegisterAnalyze,    divelab::app::RegisterReport,
    divelab::app::RegisterBatch,      divelab::app::RegisterPractice,
    divelab::app::RegisterKinematics, divelab::app::RegisterSynth,
    divelab::app::RegisterSimulate,   divelab::app::RegisterOptimize,
    divelab::app::RegisterExperiment, divelab::app::RegisterBoard,
    divelab::app::RegisterCalibrate,  divelab::app::RegisterImport,
    divelab::app::RegisterDigitize,   divelab::app::RegisterAdvise,
    divelab::app::RegisterServe,
};

// This program's own file, for the batch's analyses (not argv[0]: a batch
// started through PATH or a symlink runs the same binary).
std::string SelfPath(const char* argv0) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::absolute(argv0).string() : self.string();
}

// The edit distance of two words, for "did you mean".
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t p = 1; p <= a.size(); ++p) {
    cur[0] = p;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[p - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// A mistyped subcommand is an error that names it (CLI11 alone would print
// the general help, or with --help exit 0, and a script would go on).
int CheckSubcommand(int argc, char** argv, const std::vector<std::string>& known) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.empty() || a[0] == '-') continue;
    if (std::find(known.begin(), known.end(), a) != known.end()) return 0;
    std::string best;
    size_t best_d = std::string::npos;
    for (const auto& k : known) {
      if (const size_t d = EditDistance(a, k); d < best_d) best_d = d, best = k;
    }
    std::cerr << "divelab: unknown subcommand '" << a << "'"
              << (best_d <= 3 ? " — did you mean '" + best + "'?" : "")
              << "\nRun 'divelab --help' for the list.\n";
    return 2;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "divelab: springboard dive analysis. `divelab analyze VIDEO` turns a side-view video into "
      "the dive's numbers (take-off, flight, entry, rotation), the diver simulated on the board, "
      "the timing that would give more height, and coaching advice. Every stage is also a "
      "subcommand.\nRun 'divelab SUBCOMMAND --help' for each."};
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "print progress and details on stderr");

  const divelab::app::CommandContext context{SelfPath(argv[0])};
  std::vector<Command> commands;
  for (const CommandRegistrar add : kCommands) commands.push_back(add(app, context));
  for (auto& c : divelab::app::RegisterKb(app, context)) commands.push_back(std::move(c));

  std::vector<std::string> known;
  for (const auto* sub : app.get_subcommands({})) {
    known.push_back(sub->get_name());
    for (const auto& alias : sub->get_aliases()) known.push_back(alias);
  }
  if (const int code = CheckSubcommand(argc, argv, known); code != 0) return code;

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    // One line, as every other error: what was wrong, and where to look.
    std::string where = "divelab";
    for (const auto* sub : app.get_subcommands()) where += " " + sub->get_name();
    std::cerr << "divelab: usage error: " << e.what() << " (see '" << where << " --help')\n";
    return 2;
  }

  auto logger = spdlog::stderr_color_mt("divelab");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("%^%l%$: %v");
  spdlog::set_level(verbose ? spdlog::level::info : spdlog::level::warn);

  try {
    for (const auto& c : commands)
      if (c.cli->parsed()) return c.run();
  } catch (const divelab::Error& e) {
    std::cerr << "divelab: " << divelab::ErrorKindName(e.kind()) << " error: " << e.what() << "\n";
    return divelab::ExitCode(e.kind());
  } catch (const std::exception& e) {
    std::cerr << "divelab: internal error: " << e.what()
              << " — please report this with the input that caused it\n";
    return divelab::ExitCode(divelab::ErrorKind::kInternal);
  }
  return 2;
}
