// `divelab import`: landmarks digitised elsewhere -> landmarks.csv. Also the
// printer of a landmark track that `digitize` shares.
#include <fmt/format.h>

#include <iostream>

#include "app/cli_support.h"
#include "app/command.h"
#include "app/track_summary.h"
#include "capture/calibration.h"
#include "digitize/import.h"
#include "pipeline/stages.h"

namespace divelab::app {

void PrintTrack(const pipeline::DigitizeResult& r) {
  PrintWarnings(r.warnings);
  std::cout << fmt::format("{} frames; {} samples filled, {} frames with left/right exchanged\n",
                           r.track.size(), r.tracking.filled_samples,
                           r.tracking.swapped_frames.size());
}

namespace {

struct ImportArgs {
  std::string file, format, mapping, calibration, config, out;
};

int RunImport(const ImportArgs& args) {
  LoadedConfig l = LoadConfig(args.config);
  std::optional<capture::CalibrationResult> calibration;
  if (!args.calibration.empty()) calibration = capture::LoadCalibrationJson(args.calibration);
  const auto kind = digitize::ParseImportFormat(args.format);
  if (kind != digitize::ImportFormat::kCsv && args.mapping.empty()) {
    throw ConfigError("--mapping is needed for this format", {.key = "--mapping"},
                      "the shipped mappings are in configs/mappings/");
  }
  pipeline::DigitizeResult r;
  r.track = digitize::ImportLandmarks(args.file, kind, args.mapping, l.options.import,
                                      calibration ? &*calibration : nullptr);
  r.tracking = digitize::CleanTrack(r.track, l.options.digitize.tracking);
  r.warnings = r.tracking.warnings;
  pipeline::PipelineOptions written = l.options;
  written.digitize.backend = "import " + args.format;
  written.digitize.overlay = false;
  pipeline::WriteLandmarksFolder(args.out, r, written, args.file, RunYaml(l, args.file),
                                 Inputs(l, "input", args.file));
  PrintTrack(r);
  PrintOutputs(args.out);
  return 0;
}

}  // namespace

Command RegisterImport(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<ImportArgs>();
  auto* imp = app.add_subcommand(
      "import",
      "landmarks digitised elsewhere (TRC, DeepLabCut, Kinovea, our CSV) -> landmarks.csv");
  imp->add_option("FILE", args->file, "the file to import")->required();
  imp->add_option("--format", args->format, "trc | dlc | kinovea | csv")->required();
  imp->add_option("--mapping", args->mapping,
                  "point names -> our 16 landmarks (configs/mappings/)");
  imp->add_option("--calibration", args->calibration, "calibration.json, for files in pixels");
  imp->add_option("-c,--config", args->config, "YAML config (sections import, digitize)");
  AddOutFolder(imp, args->out, "output folder")->required();
  return {imp, [args] { return RunImport(*args); }};
}

}  // namespace divelab::app
