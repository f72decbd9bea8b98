#include "app/cli_support.h"

#include <spdlog/spdlog.h>

#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <opencv2/core.hpp>

#include "core/hash.h"
#include "core/landmark_track.h"
#include "core/run_yaml.h"
#include "digitize/pose.h"
#include "kinematics/kinematics.h"

namespace divelab::app {

sigset_t StopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

namespace fs = std::filesystem;

LoadedConfig LoadConfig(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  LoadedConfig l;
  l.options = pipeline::LoadPipelineOptions(path, overrides, &l.config);
  l.config_sha256 = Sha256OfText(l.config->EffectiveYaml());
  return l;
}

std::string RunYaml(const LoadedConfig& l, const std::string& input) {
  return RunYamlText(l.config->EffectiveYaml(), input);
}

pipeline::ManifestInputs Inputs(const LoadedConfig& l, const std::string& role,
                                const fs::path& file) {
  pipeline::ManifestInputs m{{"config", l.config_sha256}};
  if (!file.empty()) m[role] = Sha256OfFile(file);
  return m;
}

CLI::Option* AddOutFolder(CLI::App* command, std::string& out, const std::string& help) {
  const CLI::Validator folder(
      [](std::string& path) -> std::string {
        if (path.empty()) return "the output folder's name is empty: give --out a folder";
        std::error_code ec;
        if (fs::exists(path, ec) && !fs::is_directory(path, ec))
          return "'" + path + "' is a file, not a folder: give --out a folder's name";
        return {};
      },
      "FOLDER");
  return command->add_option("-o,--out", out, help)->check(folder);
}

void PrintWarnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) spdlog::warn("{}", w);
}

void PrintOutputs(const fs::path& out) {
  std::cout << "outputs in " << fs::absolute(out).string() << "\n";
}

void ConfigureThreads(const pipeline::PipelineOptions& o) {
  cv::setNumThreads(digitize::PoseThreadsPerFrame(o.digitize.pose));
}

simulate::Performance LoadPerformanceInput(const std::string& input,
                                           const pipeline::PipelineOptions& options) {
  if (fs::is_directory(input)) return simulate::LoadPerformance(input);
  {
    // A movement-pattern file (its header names the patterns) needs the
    // touchdown state from the config; anything else is a landmark CSV.
    std::ifstream in(input);
    std::string line;
    while (std::getline(in, line) && line.rfind("#", 0) == 0) {
    }
    if (line.find("arm_swing_m_per_s2") != std::string::npos) {
      return simulate::LoadPerformanceFromPatterns(input, options.pattern_file);
    }
  }
  const auto track = ReadLandmarkCsv(input);
  return simulate::PerformanceFromKinematics(
      kinematics::ComputeKinematics(options.kinematics, track));
}

void WriteAndAnnounceReport(const fs::path& dir, const report::ReportOptions& options, bool pdf) {
  const auto files = report::WriteReport(dir, options);
  for (const auto& w : files.warnings) spdlog::warn("report: {}", w);
  if (pdf) report::RenderPdf(files.html, dir / "report.pdf");
  std::cout << "report in " << fs::absolute(files.html).string();
  if (pdf) std::cout << " and " << fs::absolute(dir / "report.pdf").string();
  if (!files.overlay.empty())
    std::cout << "; overlay video " << fs::absolute(files.overlay).string();
  std::cout << fmt::format(" ({:.1f} s)\n", files.seconds);
}

}  // namespace divelab::app
