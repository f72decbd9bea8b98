#include "app/analysis_flags.h"

#include <filesystem>
#include <nlohmann/json.hpp>

namespace divelab::app {

void AnalysisFlags::Register(CLI::App* command) {
  command->add_option("--set", set,
                      "KEY=VALUE: a config key over the file's (repeatable; in a batch, for "
                      "every video)");
  command->add_option("--athletes", athletes,
                      "the athlete store's folder (history.store; default "
                      "$XDG_DATA_HOME/divelab/athletes)");
  command->add_flag("--no-history", no_history,
                    "neither read nor add to the athlete store (history.use: false)");
  command->add_flag("--no-optimise", no_optimise, "leave out the timing optimisation");
  command->add_flag("--no-report", no_report,
                    "leave out each dive's report.html, overlay.mp4 and exports (a batch still "
                    "writes the session report)");
  command->add_flag("--no-overlay", no_overlay, "leave out overlay.mp4");
}

std::vector<ConfigOverride> AnalysisFlags::SetOverrides() const {
  std::vector<ConfigOverride> o;
  for (const auto& kv : set) o.push_back(ParseSetOption(kv));
  return o;
}

std::vector<ConfigOverride> AnalysisFlags::Overrides() const {
  std::vector<ConfigOverride> o = SetOverrides();
  if (!athletes.empty())
    o.push_back({"history.store",
                 nlohmann::json(std::filesystem::absolute(athletes).string()).dump(),
                 "--athletes"});
  if (no_history) o.push_back({"history.use", "false", "--no-history"});
  return o;
}

std::vector<std::string> AnalysisFlags::OmissionArgs() const {
  std::vector<std::string> a;
  if (no_report) a.push_back("--no-report");
  if (no_overlay) a.push_back("--no-overlay");
  if (no_optimise) a.push_back("--no-optimise");
  return a;
}

}  // namespace divelab::app
