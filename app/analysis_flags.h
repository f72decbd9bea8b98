// The options of an analysis that `divelab analyze` and `divelab batch`
// share, declared once: batch passes them on to each analysis.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "core/config.h"

namespace divelab::app {

struct AnalysisFlags {
  std::vector<std::string> set;  // KEY=VALUE over the config file's
  std::string athletes;          // the athlete store's folder (history.store)
  bool no_history = false, no_optimise = false, no_report = false, no_overlay = false;

  /// Declares --set, --athletes, --no-history, --no-optimise, --no-report and
  /// --no-overlay on `command`.
  void Register(CLI::App* command);
  /// --set's keys, as config keys over the file's.
  std::vector<ConfigOverride> SetOverrides() const;
  /// SetOverrides, then --athletes and --no-history as config keys.
  std::vector<ConfigOverride> Overrides() const;
  /// The flags that leave a stage or an output out, as `analyze` takes them.
  std::vector<std::string> OmissionArgs() const;
};

}  // namespace divelab::app
