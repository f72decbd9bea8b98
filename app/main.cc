// The divelab command line. `divelab analyze` runs the whole pipeline; every
// stage is also a subcommand that reads and writes the same artifact files
// through the same functions (pipeline/stages.h). Errors are caught here,
// once, printed as one line, and mapped to an exit code by their kind:
// 0 success, 2 usage, 3 input, 4 config, 5 model, 6 resource, 70 internal.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <opencv2/core.hpp>

#include <unistd.h>

#include "advise/consultation.h"
#include "advise/lint.h"
#include "advise/render.h"
#include "app/batch.h"
#include "app/progress.h"
#include "capture/calibration.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/data_path.h"
#include "core/dive_code.h"
#include "core/error.h"
#include "core/hash.h"
#include "digitize/import.h"
#include "pipeline/analyze.h"
#include "pipeline/options.h"
#include "pipeline/stages.h"
#include "report/report.h"
#include "simulate/experiment.h"
#include "simulate/outputs.h"
#include "synth/landmark_dive.h"
#include "synth/scene.h"

namespace {

namespace fs = std::filesystem;
using divelab::Config;
using divelab::Error;
using divelab::pipeline::PipelineOptions;

// The options of every stage from one file, read by the one reader.
struct Loaded {
  std::unique_ptr<Config> config;
  PipelineOptions options;
  std::string config_sha256;
};

Loaded Load(const std::string& path, const std::vector<divelab::ConfigOverride>& overrides = {}) {
  Loaded l;
  l.options = divelab::pipeline::LoadPipelineOptions(path, overrides, &l.config);
  l.config_sha256 = divelab::Sha256OfText(l.config->EffectiveYaml());
  return l;
}

std::string RunYaml(const Loaded& l, const std::string& input) {
  return "# effective configuration of this run (defaults included)\n# input: " + input + "\n" +
         l.config->EffectiveYaml();
}

divelab::pipeline::ManifestInputs Inputs(const Loaded& l, const std::string& role,
                                         const fs::path& file) {
  divelab::pipeline::ManifestInputs m{{"config", l.config_sha256}};
  if (!file.empty()) m[role] = divelab::Sha256OfFile(file);
  return m;
}

void PrintWarnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) spdlog::warn("{}", w);
}

// OpenCV's worker threads are process-wide: set once, here, so the pose
// backend's frames in flight share the cores.
void ConfigureThreads(const PipelineOptions& o) {
  cv::setNumThreads(divelab::digitize::PoseThreadsPerFrame(o.digitize.pose));
}

divelab::simulate::Performance LoadPerformanceInput(const std::string& input,
                                                    const PipelineOptions& options) {
  if (fs::is_directory(input)) return divelab::simulate::LoadPerformance(input);
  {
    // A movement-pattern file (its header names the patterns) needs the
    // touchdown state from the config; anything else is a landmark CSV.
    std::ifstream in(input);
    std::string line;
    while (std::getline(in, line) && line.rfind("#", 0) == 0) {
    }
    if (line.find("arm_swing_m_per_s2") != std::string::npos) {
      return divelab::simulate::LoadPerformanceFromPatterns(input, options.pattern_file);
    }
  }
  const auto track = divelab::ReadLandmarkCsv(input);
  return divelab::simulate::PerformanceFromKinematics(
      divelab::kinematics::ComputeKinematics(options.kinematics, track));
}

void PrintOutputs(const fs::path& out) {
  std::cout << "outputs in " << fs::absolute(out).string() << "\n";
}

// ---- analyze ---------------------------------------------------------------

struct AnalyzeArgs {
  std::string video, config, calibration, answers, dive, from = "calibrate", until = "advise",
                                                         fault, out;
  bool pixels_only = false, no_optimise = false, interactive = false, no_report = false,
       no_overlay = false;
  std::string athlete, athletes;
  bool no_history = false;
  std::vector<std::string> set;
  // Set by `divelab batch` for its analyses.
  std::string session, status_file;
  bool no_record_history = false;
};

// KEY=VALUE (--set) and the shorthand options, as config keys set over the file's.
std::vector<divelab::ConfigOverride> AnalyzeOverrides(const AnalyzeArgs& args) {
  std::vector<divelab::ConfigOverride> o;
  for (const auto& kv : args.set) o.push_back(divelab::ParseSetOption(kv));
  auto quoted = [](const std::string& text) { return nlohmann::json(text).dump(); };
  if (!args.athlete.empty()) o.push_back({"athlete.name", quoted(args.athlete), "--athlete"});
  if (!args.athletes.empty())
    o.push_back({"history.store", quoted(fs::absolute(args.athletes).string()), "--athletes"});
  if (args.no_history) o.push_back({"history.use", "false", "--no-history"});
  return o;
}

// Which stage an analysis is in, for the batch's record of a failure.
class StageTracker final : public divelab::ProgressSink {
 public:
  explicit StageTracker(divelab::ProgressSink& inner) : inner_(inner) {}
  void StageStarted(std::string_view stage, std::string_view what) override {
    {
      std::lock_guard lock(mutex_);
      stage_ = stage;
    }
    inner_.StageStarted(stage, what);
  }
  void StageProgress(std::string_view stage, long done, long total) override {
    inner_.StageProgress(stage, done, total);
  }
  void StageFinished(std::string_view stage, double seconds, std::string_view summary) override {
    inner_.StageFinished(stage, seconds, summary);
  }
  void StageSkipped(std::string_view stage, std::string_view why) override {
    inner_.StageSkipped(stage, why);
  }
  void Warning(std::string_view stage, std::string_view message) override {
    inner_.Warning(stage, message);
  }
  std::string stage() {
    std::lock_guard lock(mutex_);
    return stage_;
  }
  void set_stage(std::string stage) {
    std::lock_guard lock(mutex_);
    stage_ = std::move(stage);
  }

 private:
  divelab::ProgressSink& inner_;
  std::mutex mutex_;
  std::string stage_ = "config";
};

struct ReportArgs {
  std::string dir, video;
  bool pdf = false, no_key_frames = false, no_overlay = false;
  int key_frame_width_px = 720, jpeg_quality = 82;
};

// Writes the report of an analysis folder and says where it is.
void WriteAndAnnounceReport(const fs::path& dir, const divelab::report::ReportOptions& options,
                            bool pdf) {
  const auto files = divelab::report::WriteReport(dir, options);
  for (const auto& w : files.warnings) spdlog::warn("report: {}", w);
  if (pdf) divelab::report::RenderPdf(files.html, dir / "report.pdf");
  std::cout << "report in " << fs::absolute(files.html).string();
  if (pdf) std::cout << " and " << fs::absolute(dir / "report.pdf").string();
  if (!files.overlay.empty())
    std::cout << "; overlay video " << fs::absolute(files.overlay).string();
  std::cout << fmt::format(" ({:.1f} s)\n", files.seconds);
}

int RunReport(const ReportArgs& args) {
  divelab::report::ReportOptions o;
  o.key_frames = !args.no_key_frames;
  o.overlay_video = !args.no_overlay;
  o.key_frame_width_px = args.key_frame_width_px;
  o.jpeg_quality = args.jpeg_quality;
  if (!args.video.empty()) o.video = args.video;
  WriteAndAnnounceReport(args.dir, o, args.pdf);
  return 0;
}

std::string Value(const nlohmann::ordered_json& s, const char* key, const char* unit,
                  int digits = 3) {
  if (!s.contains(key) || s[key].is_null()) return "-";
  std::string text = fmt::format("{:.{}f}", s[key].get<double>(), digits);
  const std::string sd = std::string(key) + "_sd";
  if (s.contains(sd) && !s[sd].is_null())
    text += fmt::format(" +- {:.{}f}", s[sd].get<double>(), digits);
  return text + " " + unit;
}

int RunAnalyzeTracked(const AnalyzeArgs& args, StageTracker& progress);

int RunAnalyze(const AnalyzeArgs& args) {
  auto console = divelab::app::StderrProgress();
  StageTracker progress(*console);
  if (args.status_file.empty()) return RunAnalyzeTracked(args, progress);
  try {
    const int code = RunAnalyzeTracked(args, progress);
    divelab::app::WriteAnalysisStatus(args.status_file, code, "", "", "");
    return code;
  } catch (const Error& e) {
    divelab::app::WriteAnalysisStatus(args.status_file, divelab::ExitCode(e.kind()),
                                      divelab::ErrorKindName(e.kind()), e.what(), progress.stage());
    throw;
  } catch (const std::exception& e) {
    divelab::app::WriteAnalysisStatus(args.status_file,
                                      divelab::ExitCode(divelab::ErrorKind::kInternal), "internal",
                                      e.what(), progress.stage());
    throw;
  }
}

int RunAnalyzeTracked(const AnalyzeArgs& args, StageTracker& progress) {
  if (args.pixels_only && !args.calibration.empty()) {
    throw divelab::ConfigError("--pixels-only and --calibration exclude each other",
                               {.key = "--pixels-only"});
  }
  Loaded l = Load(args.config, AnalyzeOverrides(args));
  if (!args.dive.empty()) l.options.kinematics.dive = divelab::ParseDiveCode(args.dive, "--dive");
  ConfigureThreads(l.options);
  divelab::pipeline::AnalysisInputs in;
  in.session = args.session;
  in.record_history = !args.no_record_history;
  in.video = args.video;
  if (!args.calibration.empty()) in.calibration_json = args.calibration;
  in.pixels_only = args.pixels_only;
  if (!args.answers.empty()) in.answers = args.answers;
  in.out_dir = args.out;
  in.effective_config_yaml = l.config->EffectiveYaml();
  if (!args.dive.empty()) in.effective_config_yaml += "# --dive " + args.dive + "\n";
  divelab::pipeline::AnalysisControl control;
  control.from = divelab::pipeline::ParseStage(args.from, "--from");
  control.until = divelab::pipeline::ParseStage(args.until, "--until");
  control.optimise = !args.no_optimise;
  control.first_fault = args.fault;
  divelab::advise::TerminalIo terminal{&std::cin, &std::cout};
  if (args.interactive) control.terminal = &terminal;
  progress.set_stage("input");
  const auto a = divelab::pipeline::Analyze(l.options, in, control, progress);
  const auto& s = a.summary;
  std::cout << "\n";
  if (s.contains("dive") && s["dive"].contains("code") && !s["dive"]["code"].is_null())
    std::cout << fmt::format("dive              {} ({})\n", s["dive"]["code"].get<std::string>(),
                             s["dive"]["name"].get<std::string>());
  if (s.contains("dive") && s["dive"].contains("approach"))
    std::cout << fmt::format("take-off          {}; position in the air: {}\n",
                             s["dive"]["approach"].get<std::string>(),
                             s["dive"]["aerial_position"].get<std::string>());
  std::cout << fmt::format("take-off velocity {}\n", Value(s, "takeoff_vy_m_per_s", "m/s"));
  std::cout << fmt::format("flight apex       {} (CG above the board)\n",
                           Value(s, "apex_height_m", "m"));
  std::cout << fmt::format("touchdown speed   {}\n", Value(s, "touchdown_vy_m_per_s", "m/s"));
  std::cout << fmt::format("board depression  {}\n", Value(s, "board_depression_m", "m"));
  std::cout << fmt::format("contact time      {}\n", Value(s, "contact_time_s", "s"));
  std::cout << fmt::format("entry distance    {}{}\n", Value(s, "entry_distance_m", "m"),
                           s.value("entry_predicted", false) ? " (predicted)" : "");
  std::cout << fmt::format("angular momentum  {}\n",
                           Value(s, "angular_momentum_kg_m2_per_s", "kg m^2/s", 1));
  if (s.contains("optimisation"))
    std::cout << fmt::format("better timing     {:+.1f} cm of height\n",
                             100 * s["optimisation"]["height_gain_m"].get<double>());
  if (s.contains("advice")) {
    const auto& adv = s["advice"];
    if (!adv["final_conclusion_text"].is_null())
      std::cout << "advice            " << adv["final_conclusion_text"].get<std::string>() << "\n";
    std::cout << fmt::format("questions         {} answered from the video, {} open\n",
                             adv["answers_from_video"].get<int>(), adv["open_questions"].size());
  }
  std::cout << "summary in " << (fs::absolute(args.out) / "summary.json").string() << "\n";
  if (s.contains("history")) {
    const auto& h = s["history"];
    std::cout << fmt::format(
        "history           {} earlier dive(s) of {} on this dive and board{}\n",
        h["earlier_dives"].get<long>(), s["athlete"].get<std::string>(),
        h["earlier_dives"].get<long>() < h["min_dives"].get<long>()
            ? fmt::format(" (fewer than {}: its questions stay open)", h["min_dives"].get<long>())
            : "");
  }
  if (!args.no_report && control.until == divelab::pipeline::Stage::kAdvise && !args.pixels_only) {
    progress.set_stage("report");
    divelab::report::ReportOptions o;
    o.overlay_video = !args.no_overlay;
    WriteAndAnnounceReport(args.out, o, false);
  }
  return 0;
}

// ---- the stage subcommands ----------------------------------------------------

int RunBoard(const std::string& config_path, const std::vector<double>& points, bool json) {
  const Loaded l = Load(config_path);
  std::cout << divelab::simulate::BoardReport(l.options.simulate.board_selection, points,
                                              l.options.config_dir, json);
  return 0;
}

int RunSimulate(const std::string& input, const std::string& config_path, const std::string& out,
                bool hurdle) {
  const Loaded l = Load(config_path);
  const auto perf = LoadPerformanceInput(input, l.options);
  const auto r = divelab::pipeline::RunSimulation(l.options, perf, hurdle);
  divelab::pipeline::WriteSimulationFolder(
      out, r, l.options, l.config->EffectiveYaml(),
      Inputs(l, "input", fs::is_directory(input) ? "" : input));
  const auto& state = r.state;
  std::cout << fmt::format(
      "board k = {:.0f} N/m, m = {:.2f} kg; touchdown {:.3f} s, max depression {:.3f} s "
      "({:.3f} m), take-off {:.3f} s\ntake-off CG y = {:.3f} m, vy = {:.3f} m/s, h = {:.3f} m "
      "(observed take-off {:.3f} s)\n",
      l.options.simulate.simulation.board.stiffness_n_per_m,
      l.options.simulate.simulation.board.effective_mass_kg, state.touchdown_s,
      state.max_depression_s, state.max_depression_m, state.takeoff_s, state.cg_y_m,
      state.cg_vy_m_per_s, state.height_m, perf.takeoff_s);
  PrintOutputs(out);
  return 0;
}

int RunOptimise(const std::string& input, const std::string& config_path, const std::string& out) {
  const Loaded l = Load(config_path);
  const auto perf = LoadPerformanceInput(input, l.options);
  const auto result = divelab::simulate::OptimiseTiming(l.options.simulate.optimise,
                                                        l.options.simulate.simulation, perf);
  divelab::pipeline::WriteOptimisationFolder(
      out, result, perf, l.config->EffectiveYaml(),
      Inputs(l, "input", fs::is_directory(input) ? "" : input));
  std::cout << divelab::simulate::OptimisationTable(result, perf);
  PrintOutputs(out);
  return 0;
}

int RunExperiment(const std::string& config_path, const std::string& out) {
  std::unique_ptr<Config> config = Config::Load(config_path);
  divelab::simulate::ExperimentSpec spec;
  const fs::path dir = fs::absolute(config_path).parent_path();
  const PipelineOptions options =
      divelab::ReadOptions(*config, [&](const divelab::ConfigSection& root) {
        spec = divelab::simulate::ReadExperimentSpec(root);
        return divelab::pipeline::ReadPipelineOptions(root, dir);
      });
  const auto result =
      divelab::simulate::RunExperiment(spec, options.kinematics, options.simulate, dir);
  divelab::simulate::WriteExperimentOutputs(out, result, config->EffectiveYaml());
  std::cout << result.Summary();
  PrintOutputs(out);
  return 0;
}

int RunKinematics(const std::string& input, const std::string& config_path,
                  const std::string& out_dir) {
  const Loaded l = Load(config_path);
  const auto track = divelab::ReadLandmarkCsv(input);
  spdlog::info("read {} frames from {}", track.size(), input);
  const auto result = divelab::kinematics::ComputeKinematics(l.options.kinematics, track);
  divelab::pipeline::WriteKinematicsFolder(out_dir, result, l.config->EffectiveYaml(),
                                           Inputs(l, "landmarks.csv", input));
  PrintWarnings(result.warnings);
  const auto& p = result.phases;
  const auto& start = p.contact_start();
  std::cout << fmt::format(
      "{} {:.3f} s (frame {}), max depression {:.3f} s, take-off {:.3f} s (frame {})\n",
      p.approach == divelab::kinematics::Approach::kStanding ? "press start" : "touchdown",
      start.time_s, start.frame, p.max_depression.time_s, p.takeoff.time_s, p.takeoff.frame);
  if (result.flight.valid) {
    std::cout << fmt::format(
        "take-off CG velocity {:.3f} m/s; apex {:.3f} m (fit), h = v^2/2g + y = {:.3f} m\n",
        result.flight.vy0_m_per_s, result.flight.apex_height_m, result.flight.criterion_height_m);
  }
  PrintOutputs(out_dir);
  return 0;
}

int RunSynth(const std::string& config_path, const std::string& out_dir) {
  std::unique_ptr<Config> config =
      config_path.empty() ? Config::Empty() : Config::Load(config_path);
  struct SynthOptions {
    divelab::synth::LandmarkDiveOptions motion;
    std::optional<divelab::synth::SceneOptions> scene;
  };
  const auto options = divelab::ReadOptions(*config, [](const divelab::ConfigSection& root) {
    SynthOptions o{divelab::synth::ReadLandmarkDiveOptions(root), std::nullopt};
    if (root.Has("scene")) o.scene = divelab::synth::ReadSceneOptions(root);
    return o;
  });
  auto dive = divelab::synth::MakeLandmarkDive(options.motion);
  if (options.scene) {
    const fs::path dir(out_dir);
    const auto video = dir / (options.scene->codec == "h264" ? "video.mp4" : "video.avi");
    const auto truth = divelab::synth::RenderScene(*options.scene, dive, options.motion, video);
    divelab::synth::WriteSceneTruth(dir, dive, options.motion, *options.scene, truth,
                                    config->EffectiveYaml());
  } else {
    divelab::synth::WriteLandmarkDive(out_dir, dive, config->EffectiveYaml());
  }
  std::cout << fmt::format("{} frames; {} {:.3f} s, take-off {:.3f} s, apex {:.3f} m\n",
                           dive.track.size(), options.motion.standing ? "press start" : "touchdown",
                           dive.truth.touchdown_s, dive.truth.takeoff_s, dive.truth.apex_height_m);
  PrintOutputs(out_dir);
  return 0;
}

int RunCalibrate(const std::string& video, const std::string& config_path,
                 const std::string& out_dir) {
  const Loaded l = Load(config_path);
  const auto result = divelab::pipeline::RunCalibration(l.options, video, std::nullopt);
  divelab::pipeline::WriteCalibrationFolder(out_dir, result, std::nullopt, RunYaml(l, video),
                                            Inputs(l, "video", video));
  long used = 0;
  for (const auto& t : result.tag_reports) used += t.used;
  std::cout << fmt::format(
      "{} frames looked at; {} tags used, {} corner points; reprojection RMS {:.3f} px (max "
      "{:.3f}); scale {:.5f} m/px at the image centre\n",
      result.frames.size(), used, result.points_used, result.rms_error_px, result.max_error_px,
      result.scale_m_per_px);
  PrintWarnings(result.warnings);
  PrintOutputs(out_dir);
  return 0;
}

void PrintTrack(const divelab::pipeline::DigitizeResult& r) {
  PrintWarnings(r.warnings);
  std::cout << fmt::format("{} frames; {} samples filled, {} frames with left/right exchanged\n",
                           r.track.size(), r.tracking.filled_samples,
                           r.tracking.swapped_frames.size());
}

int RunImport(const std::string& file, const std::string& format, const std::string& mapping,
              const std::string& calibration_path, const std::string& config_path,
              const std::string& out_dir) {
  Loaded l = Load(config_path);
  std::optional<divelab::capture::CalibrationResult> calibration;
  if (!calibration_path.empty())
    calibration = divelab::capture::LoadCalibrationJson(calibration_path);
  const auto fmt_kind = divelab::digitize::ParseImportFormat(format);
  if (fmt_kind != divelab::digitize::ImportFormat::kCsv && mapping.empty()) {
    throw divelab::ConfigError("--mapping is needed for this format", {.key = "--mapping"},
                               "the shipped mappings are in configs/mappings/");
  }
  divelab::pipeline::DigitizeResult r;
  r.track = divelab::digitize::ImportLandmarks(file, fmt_kind, mapping, l.options.import,
                                               calibration ? &*calibration : nullptr);
  r.tracking = divelab::digitize::CleanTrack(r.track, l.options.digitize.tracking);
  r.warnings = r.tracking.warnings;
  PipelineOptions written = l.options;
  written.digitize.backend = "import " + format;
  written.digitize.overlay = false;
  divelab::pipeline::WriteLandmarksFolder(out_dir, r, written, file, RunYaml(l, file),
                                          Inputs(l, "input", file));
  PrintTrack(r);
  PrintOutputs(out_dir);
  return 0;
}

int RunDigitize(const std::string& video, const std::string& calibration_path, bool pixels_only,
                const std::string& config_path, const std::string& out_dir) {
  const Loaded l = Load(config_path);
  ConfigureThreads(l.options);
  if (pixels_only && !calibration_path.empty()) {
    throw divelab::ConfigError("--pixels-only and --calibration exclude each other",
                               {.key = "--pixels-only"});
  }
  std::optional<divelab::capture::CalibrationResult> calibration;
  if (!pixels_only) {
    calibration = divelab::pipeline::RunCalibration(
        l.options, video,
        calibration_path.empty() ? std::nullopt : std::optional<fs::path>(calibration_path));
  }
  auto progress = divelab::app::StderrProgress(true);
  const auto r = divelab::pipeline::RunDigitize(l.options, video,
                                                calibration ? &*calibration : nullptr, &*progress);
  auto inputs = Inputs(l, "video", video);
  if (!calibration_path.empty())
    inputs["calibration.json"] = divelab::Sha256OfFile(calibration_path);
  divelab::pipeline::WriteLandmarksFolder(out_dir, r, l.options, video, RunYaml(l, video), inputs);
  PrintTrack(r);
  PrintOutputs(out_dir);
  return 0;
}

struct AdviseArgs {
  std::string fault, answers, observations, kb_dir, config, out;
  bool unknown_ok = false, interactive = false, trace = false;
};

int RunAdvise(const AdviseArgs& args) {
  const Loaded l = Load(args.config);
  const bool interactive = args.interactive || isatty(fileno(stdin)) != 0;
  divelab::advise::TerminalIo terminal{&std::cin, &std::cout};
  divelab::pipeline::AdviceInputs in;
  if (!args.answers.empty()) in.answers = args.answers;
  if (!args.observations.empty()) in.observations_file = args.observations;
  if (!args.kb_dir.empty()) in.knowledge_base = args.kb_dir;
  in.terminal = interactive ? &terminal : nullptr;
  in.first_fault = args.fault;
  in.unknown_ok = args.unknown_ok;
  in.trace = args.trace;
  const auto r = divelab::pipeline::RunAdvice(l.options, in);
  const auto& result = r.consultation;
  if (result.status == divelab::advise::ConsultationStatus::kNeedsAnswers) {
    std::string list;
    for (const auto& m : result.missing) {
      const std::string text = r.kb.FactText(m);
      list += fmt::format("\n  {}{}", m, text.empty() ? "" : ": " + text);
    }
    throw Error(
        fmt::format("{} answer(s) needed and no terminal to ask:{}", result.missing.size(), list),
        {.file = args.answers},
        "add them to the answers file (`fact: yes|no|unknown`), run on a terminal, or "
        "pass --unknown-ok to take them as unknown");
  }
  auto inputs = Inputs(l, "answers", args.answers);
  if (!args.observations.empty()) inputs["observations"] = divelab::Sha256OfFile(args.observations);
  divelab::pipeline::WriteAdviceFolder(args.out, r, RunYaml(l, args.answers), inputs);
  if (!interactive) {
    if (!result.final_conclusion.empty()) {
      std::cout << "conclusion: " << r.kb.FactText(result.final_conclusion) << "\n";
    } else {
      std::cout << "no final conclusion (" << divelab::advise::StatusName(result.status) << ")\n";
    }
  }
  for (const auto& e : result.events) {
    if (e.kind == divelab::advise::Event::Kind::kConflict) spdlog::warn("{}: {}", e.fact, e.detail);
  }
  PrintOutputs(args.out);
  return 0;
}

int RunKbLint(const std::string& kb_dir) {
  const fs::path dir = kb_dir.empty() ? divelab::DataPath("advise/kb") : fs::path(kb_dir);
  const auto kb = divelab::advise::KnowledgeBase::Load(dir);
  const auto findings = divelab::advise::Lint(kb);
  for (const auto& f : findings) std::cout << f.ToString() << "\n";
  std::cout << fmt::format(
      "{}: {} modules, {} rules, {} questions, {} conclusions, {} advice, {} "
      "glossary terms; {} problem(s)\n",
      dir.string(), kb.modules().size(), kb.rules().size(), kb.questions().size(),
      kb.conclusions().size(), kb.advice().size(), kb.glossary().size(), findings.size());
  return findings.empty() ? 0 : 1;
}

int RunKbShow(const std::string& kb_dir, const std::vector<std::string>& words) {
  const fs::path dir = kb_dir.empty() ? divelab::DataPath("advise/kb") : fs::path(kb_dir);
  const auto kb = divelab::advise::KnowledgeBase::Load(dir);
  std::string term;
  for (const auto& w : words) term += (term.empty() ? "" : " ") + w;
  const auto* entry = kb.LookupTerm(term);
  if (entry == nullptr) {
    std::string all;
    for (const auto& g : kb.glossary()) all += (all.empty() ? "" : ", ") + g.term;
    throw Error(fmt::format("no glossary entry for `{}`", term), {}, "defined terms: " + all);
  }
  std::cout << divelab::advise::FormatDefinition(*entry) << "\n";
  if (!entry->see.empty())
    std::cout << "see also: " << fmt::format("{}", fmt::join(entry->see, ", ")) << "\n";
  return 0;
}

// This program's own file, for the batch's analyses (not argv[0]: a batch
// started through PATH or a symlink runs the same binary).
std::string SelfPath(const char* argv0) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::absolute(argv0).string() : self.string();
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
      std::vector<size_t> prev(k.size() + 1), cur(k.size() + 1);
      for (size_t j = 0; j <= k.size(); ++j) prev[j] = j;
      for (size_t p = 1; p <= a.size(); ++p) {
        cur[0] = p;
        for (size_t j = 1; j <= k.size(); ++j)
          cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[p - 1] != k[j - 1])});
        std::swap(prev, cur);
      }
      if (prev[k.size()] < best_d) best_d = prev[k.size()], best = k;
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

  AnalyzeArgs an;
  auto* ana = app.add_subcommand(
      "analyze",
      "the whole analysis of one dive video -> calibration/, landmarks/, kinematics/, "
      "simulation/, optimisation/, advice/, summary.json");
  ana->add_option("VIDEO", an.video, "the dive, filmed from the side")->required();
  ana->add_option("-c,--config", an.config, "YAML config (keys: configs/default.yaml)");
  ana->add_option("--calibration", an.calibration,
                  "calibration.json from `divelab calibrate` (default: calibrate this video from "
                  "the config's calibration targets)");
  ana->add_flag("--pixels-only", an.pixels_only,
                "no calibration: landmarks in pixels only; the stages after digitize are not run");
  ana->add_option("--dive", an.dive,
                  "FINA dive number, e.g. 105B, 201A, 5337D (config: dive.code)");
  ana->add_option("--answers", an.answers,
                  "answers file for the questions the video cannot answer (YAML)");
  ana->add_flag("--no-optimise", an.no_optimise, "leave out the timing optimisation");
  ana->add_option("--from", an.from,
                  "reuse the stages before this one from DIR: calibrate, digitize, kinematics, "
                  "simulate, optimise, advise");
  ana->add_option("--until", an.until, "stop after this stage");
  ana->add_option("--fault", an.fault, "first fault module (default: the faults the video shows)");
  ana->add_flag("--interactive", an.interactive,
                "ask the questions the video cannot answer at the terminal");
  ana->add_flag("--no-report", an.no_report, "leave out report.html, overlay.mp4 and the exports");
  ana->add_flag("--no-overlay", an.no_overlay, "leave out overlay.mp4");
  ana->add_option("-o,--out", an.out, "the analysis folder")->required();
  ana->add_option("--athlete", an.athlete,
                  "who dives (athlete.name): the report names them, and their earlier dives in "
                  "the athlete store answer the questions relative to their usual performance");
  ana->add_option("--athletes", an.athletes,
                  "the athlete store's folder (history.store; default "
                  "$XDG_DATA_HOME/divelab/athletes)");
  ana->add_flag("--no-history", an.no_history,
                "neither read nor add to the athlete store (history.use: false)");
  ana->add_option("--set", an.set, "KEY=VALUE: a config key over the file's (repeatable)");
  // For `divelab batch`: hidden from --help.
  ana->add_option("--session", an.session, "")->group("");
  ana->add_option("--status-file", an.status_file, "")->group("");
  ana->add_flag("--no-record-history", an.no_record_history, "")->group("");

  ReportArgs rep;
  auto* rpt = app.add_subcommand(
      "report",
      "an analysis folder -> report.html (self-contained: plots, key frames, timing, advice), "
      "report_data.json, landmarks.trc, overlay.mp4; --pdf also report.pdf (headless Chromium)");
  rpt->add_option("DIR", rep.dir, "the --out folder of `divelab analyze`")->required();
  rpt->add_flag("--pdf", rep.pdf, "also print the report to report.pdf (A4) with Chromium");
  rpt->add_option("--video", rep.video,
                  "the analysed video, when it has moved since the analysis (checked by SHA-256)");
  rpt->add_flag("--no-key-frames", rep.no_key_frames, "leave out the key frames");
  rpt->add_flag("--no-overlay", rep.no_overlay, "leave out overlay.mp4");
  rpt->add_option("--key-frame-width", rep.key_frame_width_px, "key frame width (px), 160..3840");
  rpt->add_option("--jpeg-quality", rep.jpeg_quality, "key frame JPEG quality, 30..100");

  std::string input, config_path, out_dir;
  divelab::app::BatchArgs ba;
  auto* bat = app.add_subcommand(
      "batch",
      "analyse a practice session: a folder of videos or a manifest (YAML/CSV), in parallel, "
      "resumable; writes session.html and session.csv");
  bat->add_option("SESSION", ba.session, "a folder of videos, or a manifest (.yaml/.csv)");
  bat->add_option("-o,--out", ba.out, "the batch folder: one analysis folder per video");
  bat->add_option("-c,--config", ba.config,
                  "YAML config for every video (keys: configs/default.yaml)");
  bat->add_option("-j,--jobs", ba.jobs, "videos analysed at once (default: the cores)")
      ->check(CLI::Range(1, 256));
  bat->add_flag("--retry-failed", ba.retry_failed, "analyse the videos that failed before again");
  bat->add_flag("--force", ba.force, "analyse every video again");
  bat->add_option("--shard", ba.shard,
                  "I/N: only the I-th of N shards (0-based; default from SLURM_ARRAY_TASK_ID and "
                  "SLURM_ARRAY_TASK_COUNT)");
  bat->add_option("--collect", ba.collect,
                  "DIR: build the session report and the athlete store from the shards' folder");
  bat->add_option("--athletes", ba.athletes, "the athlete store's folder (history.store)");
  bat->add_flag("--no-history", ba.no_history, "neither read nor add to the athlete store");
  bat->add_option("--set", ba.set, "KEY=VALUE: a config key for every video (repeatable)");
  bat->add_flag("--no-report", ba.no_report, "no dive reports (the session report is written)");
  bat->add_flag("--no-overlay", ba.no_overlay, "no overlay videos");
  bat->add_flag("--no-optimise", ba.no_optimise, "leave out the timing optimisation");

  auto* kin = app.add_subcommand(
      "kinematics",
      "landmark CSV -> smoothed segment and CG kinematics, joint angles, dive phases, flight "
      "fit, rotation, movement patterns, segment-mass and board estimates");
  kin->add_option("LANDMARKS", input, "landmark CSV (format: README, 'Landmark CSV')")->required();
  kin->add_option("-c,--config", config_path, "YAML config (keys: configs/default.yaml)");
  kin->add_option("-o,--out", out_dir, "output folder")->required();

  auto* syn = app.add_subcommand(
      "synth",
      "synthetic springboard dive with known ground truth -> landmarks.csv, truth.json "
      "(and video.mp4 with a scene section)");
  syn->add_option("-c,--config", config_path, "YAML config (e.g. configs/synth/forward_jump.yaml)");
  syn->add_option("-o,--out", out_dir, "output folder")->required();

  std::string sim_input;
  bool hurdle = false;
  auto* sim = app.add_subcommand(
      "simulate",
      "simulate the diver on the springboard from a performance (a kinematics output folder or a "
      "landmark CSV) -> simulation.csv, takeoff.json");
  sim->add_option("INPUT", sim_input,
                  "`divelab kinematics` output folder, a landmark CSV, or a movement_patterns.csv "
                  "(with the touchdown state in the config's performance section)")
      ->required();
  sim->add_option("-c,--config", config_path, "YAML config (sections board, simulate)");
  sim->add_option("-o,--out", out_dir, "output folder")->required();
  sim->add_flag("--hurdle", hurdle, "start in the hurdle flight (default: at touchdown)");

  auto* opt = app.add_subcommand(
      "optimise",
      "timing optimisation of the movement patterns for maximum flight height (Jacobi, "
      "Gauss-Seidel, exhaustive grid, sub-frame refinement) -> optimisation.json, shifts.csv");
  opt->add_option("INPUT", sim_input,
                  "`divelab kinematics` output folder, a landmark CSV, or a movement_patterns.csv")
      ->required();
  opt->add_option("-c,--config", config_path, "YAML config (sections board, simulate, optimise)");
  opt->add_option("-o,--out", out_dir, "output folder")->required();

  auto* exp = app.add_subcommand("experiment",
                                 "sweep a setting (fulcrum, stiffness, contact point, body mass, "
                                 "shift range) -> experiment.csv and a printed summary");
  std::string experiment_file;
  exp->add_option("EXPERIMENT", experiment_file, "experiment YAML (configs/experiments/)")
      ->required();
  exp->add_option("-o,--out", out_dir, "output folder")->required();

  std::vector<double> points = {0.2, 0.4, 0.6, 0.8};
  bool json = false;
  auto* brd = app.add_subcommand(
      "board", "stiffness, effective mass and period of a board at contact points");
  brd->add_option("-c,--config", config_path,
                  "YAML config: board.file, board.model (table | fe), board.fulcrum");
  brd->add_option("--at", points, "contact points, m from the free end (default 0.2 0.4 0.6 0.8)");
  brd->add_flag("--json", json, "machine-readable output");

  std::string video_input;
  auto* cal = app.add_subcommand(
      "calibrate",
      "AprilTag targets in the plane of the dive -> pixel-to-metre homography, reprojection "
      "errors, board tip -> calibration.json");
  cal->add_option("VIDEO", video_input, "the video")->required();
  cal->add_option("-c,--config", config_path, "YAML config (sections video, calibration)");
  cal->add_option("-o,--out", out_dir, "output folder")->required();

  std::string import_format, mapping_path, calibration_json;
  bool pixels_only = false;
  auto* imp = app.add_subcommand(
      "import",
      "landmarks digitised elsewhere (TRC, DeepLabCut, Kinovea, our CSV) -> landmarks.csv");
  imp->add_option("FILE", input, "the file to import")->required();
  imp->add_option("--format", import_format, "trc | dlc | kinovea | csv")->required();
  imp->add_option("--mapping", mapping_path, "point names -> our 16 landmarks (configs/mappings/)");
  imp->add_option("--calibration", calibration_json, "calibration.json, for files in pixels");
  imp->add_option("-c,--config", config_path, "YAML config (sections import, digitize)");
  imp->add_option("-o,--out", out_dir, "output folder")->required();

  auto* dig = app.add_subcommand(
      "digitize",
      "16 landmarks per frame from a video (BlazePose or marker backend) -> landmarks.csv, "
      "overlay.mp4");
  dig->add_option("VIDEO", video_input, "the video")->required();
  dig->add_option(
      "--calibration", calibration_json,
      "calibration.json (default: calibrate this video with the config's calibration section)");
  dig->add_flag(
      "--pixels-only", pixels_only,
      "no calibration: landmarks in pixels only (metre columns empty; BlazePose backend)");
  dig->add_option("-c,--config", config_path,
                  "YAML config (sections video, calibration, digitize)");
  dig->add_option("-o,--out", out_dir, "output folder")->required();

  AdviseArgs advise_args;
  auto* adv = app.add_subcommand(
      "advise",
      "coaching consultation: goal-driven rules find the cause of a fault and give advice -> "
      "transcript.txt, advice.json (interactive on a terminal, headless otherwise)");
  adv->add_option("--fault", advise_args.fault,
                  "first fault: short|long|far|close|aesthetics|twist");
  adv->add_option("--answers", advise_args.answers, "answers file (YAML: faults, answers)");
  adv->add_option("--observations", advise_args.observations,
                  "observations from the video (JSON: fact, value, confidence, evidence)");
  adv->add_flag("--unknown-ok", advise_args.unknown_ok,
                "headless: take missing answers as unknown instead of stopping");
  adv->add_flag("--interactive", advise_args.interactive,
                "ask at the terminal even when stdin is not a terminal (scripted input)");
  adv->add_flag("--trace", advise_args.trace, "show each rule as it is tried");
  adv->add_option("--kb", advise_args.kb_dir, "knowledge base folder (default advise/kb)");
  adv->add_option("-c,--config", advise_args.config, "YAML config (section advise)");
  adv->add_option("-o,--out", advise_args.out, "output folder")->required();

  auto* kbc = app.add_subcommand("kb", "the coaching knowledge base: lint, show TERM");
  kbc->require_subcommand(1);
  std::string kb_dir;
  auto* lint = kbc->add_subcommand("lint", "check the knowledge base; exit 1 on any problem");
  lint->add_option("--kb", kb_dir, "knowledge base folder (default advise/kb)");
  std::vector<std::string> term_words;
  auto* show = kbc->add_subcommand("show", "print a glossary entry");
  show->add_option("TERM", term_words, "the term, e.g. hurdle or \"press leg\"")->required();
  show->add_option("--kb", kb_dir, "knowledge base folder (default advise/kb)");

  std::vector<std::string> known;
  for (const auto* sub : app.get_subcommands({})) known.push_back(sub->get_name());
  if (const int code = CheckSubcommand(argc, argv, known); code != 0) return code;

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  auto logger = spdlog::stderr_color_mt("divelab");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("%^%l%$: %v");
  spdlog::set_level(verbose ? spdlog::level::info : spdlog::level::warn);

  try {
    if (ana->parsed()) return RunAnalyze(an);
    if (rpt->parsed()) return RunReport(rep);
    if (bat->parsed()) return divelab::app::RunBatch(ba, SelfPath(argv[0]));
    if (kin->parsed()) return RunKinematics(input, config_path, out_dir);
    if (syn->parsed()) return RunSynth(config_path, out_dir);
    if (sim->parsed()) return RunSimulate(sim_input, config_path, out_dir, hurdle);
    if (opt->parsed()) return RunOptimise(sim_input, config_path, out_dir);
    if (exp->parsed()) return RunExperiment(experiment_file, out_dir);
    if (brd->parsed()) return RunBoard(config_path, points, json);
    if (adv->parsed()) return RunAdvise(advise_args);
    if (cal->parsed()) return RunCalibrate(video_input, config_path, out_dir);
    if (imp->parsed()) {
      return RunImport(input, import_format, mapping_path, calibration_json, config_path, out_dir);
    }
    if (dig->parsed())
      return RunDigitize(video_input, calibration_json, pixels_only, config_path, out_dir);
    if (lint->parsed()) return RunKbLint(kb_dir);
    if (show->parsed()) return RunKbShow(kb_dir, term_words);
  } catch (const Error& e) {
    std::cerr << "divelab: " << divelab::ErrorKindName(e.kind()) << " error: " << e.what() << "\n";
    return divelab::ExitCode(e.kind());
  } catch (const std::exception& e) {
    std::cerr << "divelab: internal error: " << e.what()
              << " — please report this with the input that caused it\n";
    return divelab::ExitCode(divelab::ErrorKind::kInternal);
  }
  return 2;
}
