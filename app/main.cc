// The divelab command line. Every stage is a subcommand that reads and writes
// artifact files. Errors are caught here, once, and printed as one line.
// Exit codes: 0 success, 1 bad input or failure, 2 usage error.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <unistd.h>

#include "advise/consultation.h"
#include "advise/lint.h"
#include "advise/options.h"
#include "capture/calibration.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/data_path.h"
#include "core/error.h"
#include "digitize/import.h"
#include "digitize/markers.h"
#include "digitize/pose.h"
#include "digitize/tracking.h"
#include "kinematics/kinematics.h"
#include "simulate/experiment.h"
#include "simulate/options.h"
#include "simulate/outputs.h"
#include "synth/landmark_dive.h"
#include "synth/scene.h"

namespace {

using divelab::Config;
using divelab::Error;

std::unique_ptr<Config> LoadConfig(const std::string& path) {
  return path.empty() ? Config::Empty() : Config::Load(path);
}

std::filesystem::path ConfigDir(const std::string& path) {
  return path.empty() ? std::filesystem::current_path()
                      : std::filesystem::absolute(path).parent_path();
}

// Every subcommand accepts the whole configuration (configs/default.yaml) and
// validates all of it; each uses the sections it needs.
struct AllOptions {
  divelab::kinematics::KinematicsOptions kinematics;
  divelab::simulate::SimulateConfig simulate;
  divelab::simulate::PatternFileState pattern_file;
  divelab::advise::AdviseOptions advise;
  divelab::capture::VideoOptions video;
  divelab::capture::CalibrationOptions calibration;
  divelab::digitize::ImportOptions import;
  divelab::digitize::TrackingOptions tracking;
  divelab::digitize::MarkerOptions markers;
  divelab::digitize::PoseOptions pose;
  std::string digitize_backend;
};

AllOptions ReadAllSections(const divelab::ConfigSection& root, const std::string& path) {
  AllOptions a;
  a.kinematics = divelab::kinematics::ReadKinematicsOptions(root);
  a.simulate = divelab::simulate::ReadSimulateConfig(root, ConfigDir(path));
  a.pattern_file = divelab::simulate::ReadPatternFileState(root);
  a.advise = divelab::advise::ReadAdviseOptions(root, ConfigDir(path));
  a.video = divelab::capture::ReadVideoOptions(root);
  a.calibration = divelab::capture::ReadCalibrationOptions(root);
  a.import = divelab::digitize::ReadImportOptions(root);
  a.tracking = divelab::digitize::ReadTrackingOptions(root);
  a.markers = divelab::digitize::ReadMarkerOptions(root);
  a.pose = divelab::digitize::ReadPoseOptions(root);
  a.digitize_backend = divelab::digitize::ReadDigitizeBackend(root);
  return a;
}

AllOptions ReadAll(Config& config, const std::string& path) {
  return divelab::ReadOptions(
      config, [&](const divelab::ConfigSection& root) { return ReadAllSections(root, path); });
}

divelab::simulate::Performance LoadPerformanceInput(const std::string& input,
                                                    const AllOptions& options) {
  if (std::filesystem::is_directory(input)) return divelab::simulate::LoadPerformance(input);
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
  // A landmark CSV: run the kinematics stage first.
  const auto track = divelab::kinematics::ReadLandmarkCsv(input);
  return divelab::simulate::PerformanceFromKinematics(
      divelab::kinematics::ComputeKinematics(options.kinematics, track));
}

int RunBoard(const std::string& config_path, const std::vector<double>& points, bool json) {
  auto config = LoadConfig(config_path);
  const AllOptions options = ReadAll(*config, config_path);
  std::cout << divelab::simulate::BoardReport(options.simulate.board_selection, points,
                                              ConfigDir(config_path), json);
  return 0;
}

int RunSimulate(const std::string& input, const std::string& config_path, const std::string& out,
                bool hurdle) {
  auto config = LoadConfig(config_path);
  const AllOptions options = ReadAll(*config, config_path);
  const auto perf = LoadPerformanceInput(input, options);
  divelab::simulate::DiverBoardSimulator sim(options.simulate.simulation, perf);
  divelab::simulate::Trajectory tr;
  const auto start = hurdle ? divelab::simulate::SimulationStart::kHurdle
                            : divelab::simulate::SimulationStart::kTouchdown;
  const auto state = sim.Run(start, std::vector<double>(perf.segments() - 1, 0.0), &tr);
  divelab::simulate::WriteSimulationOutputs(out, perf, options.simulate.simulation, state, tr,
                                            config->EffectiveYaml());
  std::cout << fmt::format(
      "board k = {:.0f} N/m, m = {:.2f} kg; touchdown {:.3f} s, max depression {:.3f} s "
      "({:.3f} m), take-off {:.3f} s\ntake-off CG y = {:.3f} m, vy = {:.3f} m/s, h = {:.3f} m "
      "(observed take-off {:.3f} s)\noutputs in {}\n",
      options.simulate.simulation.board.stiffness_n_per_m,
      options.simulate.simulation.board.effective_mass_kg, state.touchdown_s,
      state.max_depression_s, state.max_depression_m, state.takeoff_s, state.cg_y_m,
      state.cg_vy_m_per_s, state.height_m, perf.takeoff_s, std::filesystem::absolute(out).string());
  return 0;
}

int RunOptimise(const std::string& input, const std::string& config_path, const std::string& out) {
  auto config = LoadConfig(config_path);
  const AllOptions options = ReadAll(*config, config_path);
  const auto perf = LoadPerformanceInput(input, options);
  const auto result = divelab::simulate::OptimiseTiming(options.simulate.optimise,
                                                        options.simulate.simulation, perf);
  divelab::simulate::WriteOptimisationOutputs(out, result, perf, config->EffectiveYaml());
  std::cout << divelab::simulate::OptimisationTable(result, perf);
  std::cout << "outputs in " << std::filesystem::absolute(out).string() << "\n";
  return 0;
}

int RunExperiment(const std::string& config_path, const std::string& out) {
  auto config = LoadConfig(config_path);
  divelab::simulate::ExperimentSpec spec;
  const AllOptions options = divelab::ReadOptions(*config, [&](const divelab::ConfigSection& root) {
    spec = divelab::simulate::ReadExperimentSpec(root);
    return ReadAllSections(root, config_path);
  });
  const auto result = divelab::simulate::RunExperiment(spec, options.kinematics, options.simulate,
                                                       ConfigDir(config_path));
  divelab::simulate::WriteExperimentOutputs(out, result, config->EffectiveYaml());
  std::cout << result.Summary();
  std::cout << "outputs in " << std::filesystem::absolute(out).string() << "\n";
  return 0;
}

int RunKinematics(const std::string& input, const std::string& config_path,
                  const std::string& out_dir) {
  auto config = LoadConfig(config_path);
  const auto options = ReadAll(*config, config_path).kinematics;
  const auto track = divelab::kinematics::ReadLandmarkCsv(input);
  spdlog::info("read {} frames from {}", track.size(), input);
  const auto result = divelab::kinematics::ComputeKinematics(options, track);
  divelab::kinematics::WriteKinematicsOutputs(out_dir, result, config->EffectiveYaml());
  for (const auto& w : result.warnings) spdlog::warn("{}", w);
  const auto& p = result.phases;
  std::cout << fmt::format(
      "touchdown {:.3f} s (frame {}), max depression {:.3f} s, take-off {:.3f} s (frame {})\n",
      p.touchdown.time_s, p.touchdown.frame, p.max_depression.time_s, p.takeoff.time_s,
      p.takeoff.frame);
  if (result.flight.valid) {
    std::cout << fmt::format(
        "take-off CG velocity {:.3f} m/s; apex {:.3f} m (fit), h = v^2/2g + y = {:.3f} m\n",
        result.flight.vy0_m_per_s, result.flight.apex_height_m, result.flight.criterion_height_m);
  }
  std::cout << "outputs in " << std::filesystem::absolute(out_dir).string() << "\n";
  return 0;
}

int RunSynth(const std::string& config_path, const std::string& out_dir) {
  auto config = LoadConfig(config_path);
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
    const std::filesystem::path dir(out_dir);
    const auto video = dir / (options.scene->codec == "h264" ? "video.mp4" : "video.avi");
    const auto truth = divelab::synth::RenderScene(*options.scene, dive, options.motion, video);
    divelab::synth::WriteSceneTruth(dir, dive, options.motion, *options.scene, truth,
                                    config->EffectiveYaml());
  } else {
    divelab::synth::WriteLandmarkDive(out_dir, dive, config->EffectiveYaml());
  }
  std::cout << fmt::format("{} frames; touchdown {:.3f} s, take-off {:.3f} s, apex {:.3f} m\n",
                           dive.track.size(), dive.truth.touchdown_s, dive.truth.takeoff_s,
                           dive.truth.apex_height_m);
  std::cout << "outputs in " << std::filesystem::absolute(out_dir).string() << "\n";
  return 0;
}

int RunCalibrate(const std::string& video, const std::string& config_path,
                 const std::string& out_dir) {
  auto config = LoadConfig(config_path);
  const auto options = ReadAll(*config, config_path);
  const auto result = divelab::capture::CalibrateVideo(video, options.video, options.calibration);
  divelab::EnsureDirectory(out_dir);
  const std::filesystem::path out(out_dir);
  divelab::WriteFileAtomically(out / "calibration.json",
                               divelab::capture::CalibrationJson(result).dump(2) + "\n");
  divelab::WriteFileAtomically(out / "run.yaml", config->EffectiveYaml());
  long used = 0;
  for (const auto& t : result.tag_reports) used += t.used;
  std::cout << fmt::format(
      "{} frames looked at; {} tags used, {} corner points; reprojection RMS {:.3f} px (max "
      "{:.3f}); scale {:.5f} m/px at the image centre\n",
      result.frames.size(), used, result.points_used, result.rms_error_px, result.max_error_px,
      result.scale_m_per_px);
  for (const auto& w : result.warnings) spdlog::warn("{}", w);
  std::cout << "outputs in " << std::filesystem::absolute(out).string() << "\n";
  return 0;
}

void WriteTrack(const std::filesystem::path& out, const divelab::LandmarkTrack& track,
                const divelab::digitize::TrackingReport& report, const std::string& effective) {
  divelab::EnsureDirectory(out);
  divelab::WriteFileAtomically(
      out / "landmarks.csv",
      "# landmarks made by divelab (see README, Landmark CSV)\n" + divelab::LandmarkCsvText(track));
  divelab::WriteFileAtomically(out / "run.yaml", effective);
  for (const auto& w : report.warnings) spdlog::warn("{}", w);
  std::cout << fmt::format("{} frames; {} samples filled, {} frames with left/right exchanged\n",
                           track.size(), report.filled_samples, report.swapped_frames.size());
  std::cout << "outputs in " << std::filesystem::absolute(out).string() << "\n";
}

int RunImport(const std::string& file, const std::string& format, const std::string& mapping,
              const std::string& calibration_path, const std::string& config_path,
              const std::string& out_dir) {
  auto config = LoadConfig(config_path);
  const auto options = ReadAll(*config, config_path);
  std::optional<divelab::capture::CalibrationResult> calibration;
  if (!calibration_path.empty())
    calibration = divelab::capture::LoadCalibrationJson(calibration_path);
  const auto fmt_kind = divelab::digitize::ParseImportFormat(format);
  if (fmt_kind != divelab::digitize::ImportFormat::kCsv && mapping.empty()) {
    throw Error("--mapping is needed for this format", {.key = "--mapping"},
                "the shipped mappings are in configs/mappings/");
  }
  auto track = divelab::digitize::ImportLandmarks(file, fmt_kind, mapping, options.import,
                                                  calibration ? &*calibration : nullptr);
  const auto report = divelab::digitize::CleanTrack(track, options.tracking);
  WriteTrack(out_dir, track, report, config->EffectiveYaml());
  return 0;
}

int RunDigitize(const std::string& video, const std::string& calibration_path, bool pixels_only,
                const std::string& config_path, const std::string& out_dir) {
  auto config = LoadConfig(config_path);
  const auto options = ReadAll(*config, config_path);
  if (pixels_only && !calibration_path.empty()) {
    throw Error("--pixels-only and --calibration exclude each other", {.key = "--pixels-only"});
  }
  std::optional<divelab::capture::CalibrationResult> calibration;
  if (!calibration_path.empty()) {
    calibration = divelab::capture::LoadCalibrationJson(calibration_path);
  } else if (!pixels_only) {
    calibration = divelab::capture::CalibrateVideo(video, options.video, options.calibration);
  }
  divelab::LandmarkTrack track;
  if (options.digitize_backend == "blazepose") {
    track = divelab::digitize::DigitizePose(video, options.video, options.pose,
                                            calibration ? &*calibration : nullptr);
  } else {
    if (!calibration) {
      throw Error("the marker backend needs a calibration", {.key = "--pixels-only"},
                  "drop --pixels-only, or pass --calibration calibration.json");
    }
    track = divelab::digitize::DigitizeMarkers(video, options.video, options.markers, *calibration);
  }
  const auto report = divelab::digitize::CleanTrack(track, options.tracking);
  const std::filesystem::path out(out_dir);
  divelab::EnsureDirectory(out);
  divelab::digitize::WriteOverlay(video, options.video, track, out / "overlay.mp4");
  WriteTrack(out, track, report, config->EffectiveYaml());
  return 0;
}

divelab::advise::KnowledgeBase LoadCheckedKnowledgeBase(const std::filesystem::path& dir) {
  auto kb = divelab::advise::KnowledgeBase::Load(dir);
  const auto findings = divelab::advise::Lint(kb);
  if (!findings.empty()) {
    throw Error(fmt::format("the knowledge base has {} problem(s); the first: {}", findings.size(),
                            findings.front().ToString()),
                {.file = (dir / "kb.yaml").string()}, "run `divelab kb lint` for the full list");
  }
  return kb;
}

struct AdviseArgs {
  std::string fault, answers, observations, kb_dir, config, out;
  bool unknown_ok = false, interactive = false, trace = false;
};

int RunAdvise(const AdviseArgs& args) {
  auto config = LoadConfig(args.config);
  const auto options = ReadAll(*config, args.config).advise;
  const auto kb = LoadCheckedKnowledgeBase(divelab::advise::KnowledgeBaseDir(options, args.kb_dir));
  std::optional<divelab::advise::AnswersFile> answers;
  if (!args.answers.empty()) answers = divelab::advise::AnswersFile::Load(args.answers, kb);
  std::optional<divelab::advise::JsonObservations> observations;
  if (!args.observations.empty()) {
    observations = divelab::advise::JsonObservations::Load(args.observations, kb);
  }
  divelab::advise::ConsultOptions consult;
  consult.first_fault = args.fault;
  consult.unknown_ok = args.unknown_ok;
  consult.trace = args.trace;
  consult.min_observation_confidence = options.min_observation_confidence;
  const bool interactive = args.interactive || isatty(fileno(stdin)) != 0;
  divelab::advise::TerminalIo terminal{&std::cin, &std::cout};
  const auto result = divelab::advise::Consult(kb, consult, answers ? &*answers : nullptr,
                                               observations ? &*observations : nullptr,
                                               interactive ? &terminal : nullptr);
  if (result.status == divelab::advise::ConsultationStatus::kNeedsAnswers) {
    std::string list;
    for (const auto& m : result.missing) {
      const std::string text = kb.FactText(m);
      list += fmt::format("\n  {}{}", m, text.empty() ? "" : ": " + text);
    }
    throw Error(
        fmt::format("{} answer(s) needed and no terminal to ask:{}", result.missing.size(), list),
        {.file = args.answers},
        "add them to the answers file (`fact: yes|no|unknown`), run on a terminal, or "
        "pass --unknown-ok to take them as unknown");
  }
  divelab::EnsureDirectory(args.out);
  const std::filesystem::path out(args.out);
  divelab::WriteFileAtomically(out / "transcript.txt",
                               divelab::advise::RenderTranscript(kb, result));
  divelab::WriteFileAtomically(out / "advice.json",
                               divelab::advise::AdviceJson(kb, result).dump(2) + "\n");
  divelab::WriteFileAtomically(out / "run.yaml", config->EffectiveYaml());
  if (!interactive) {
    if (!result.final_conclusion.empty()) {
      std::cout << "conclusion: " << kb.FactText(result.final_conclusion) << "\n";
    } else {
      std::cout << "no final conclusion (" << divelab::advise::StatusName(result.status) << ")\n";
    }
  }
  for (const auto& e : result.events) {
    if (e.kind == divelab::advise::Event::Kind::kConflict) spdlog::warn("{}: {}", e.fact, e.detail);
  }
  std::cout << "outputs in " << std::filesystem::absolute(out).string() << "\n";
  return 0;
}

int RunKbLint(const std::string& kb_dir) {
  const std::filesystem::path dir =
      kb_dir.empty() ? divelab::DataPath("advise/kb") : std::filesystem::path(kb_dir);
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
  const std::filesystem::path dir =
      kb_dir.empty() ? divelab::DataPath("advise/kb") : std::filesystem::path(kb_dir);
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "divelab: springboard dive analysis — video calibration from AprilTags; landmarks to "
      "centre of mass, phases and movement patterns; the diver on the springboard; timing "
      "optimisation; rule-based coaching advice; synthetic test dives.\nRun 'divelab SUBCOMMAND "
      "--help' for each stage."};
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "print progress and details on stderr");

  std::string input, config_path, out_dir;
  auto* kin = app.add_subcommand(
      "kinematics",
      "landmark CSV -> smoothed segment and CG kinematics, joint angles, dive phases, flight "
      "fit, movement patterns, segment-mass and board estimates");
  kin->add_option("LANDMARKS", input, "landmark CSV (format: README, 'Landmark CSV')")->required();
  kin->add_option("-c,--config", config_path, "YAML config (keys: configs/default.yaml)");
  kin->add_option("-o,--out", out_dir, "output folder")->required();

  auto* syn = app.add_subcommand(
      "synth", "synthetic springboard jump with known ground truth -> landmarks.csv, truth.json");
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
    std::cerr << "divelab: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "divelab: internal error: " << e.what()
              << " — please report this with the input that caused it\n";
    return 1;
  }
  return 2;
}
