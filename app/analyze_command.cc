// `divelab analyze`: the whole analysis of one dive video, then its report.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>
#include <iostream>
#include <mutex>

#include "app/analysis_flags.h"
#include "app/batch.h"
#include "app/cli_support.h"
#include "app/command.h"
#include "app/progress.h"
#include "core/dive_code.h"
#include "core/dive_summary.h"
#include "core/error.h"
#include "pipeline/analyze.h"

namespace divelab::app {
namespace {

namespace fs = std::filesystem;

struct AnalyzeArgs {
  std::string video, config, calibration, answers, dive, from = "calibrate", until = "advise",
                                                         fault, out, athlete;
  bool pixels_only = false, interactive = false;
  AnalysisFlags flags;
  // Set by `divelab batch` for its analyses.
  std::string session, status_file;
  bool no_record_history = false;
};

// Which stage an analysis is in, for the batch's record of a failure.
class StageTracker final : public ProgressSink {
 public:
  explicit StageTracker(ProgressSink& inner) : inner_(inner) {}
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
  ProgressSink& inner_;
  std::mutex mutex_;
  std::string stage_ = "config";
};

// The dive's numbers at the end of the run, from the summary and the
// catalogue's terminal list.
void PrintSummary(const DiveSummary& s, const fs::path& out) {
  size_t width = 0;
  for (const MetricDef* m : TerminalMetrics(s.OnFloor())) width = std::max(width, m->label.size());
  auto line = [&](std::string_view label, const std::string& text) {
    std::cout << fmt::format("{:<{}}  {}\n", label, width, text);
  };
  std::cout << "\n";
  if (s.dive && s.dive->code)
    line("Dive", fmt::format("{} ({})", *s.dive->code, s.dive->name.value_or("")));
  if (s.dive && s.dive->measured)
    line("Take-off",
         fmt::format("{}; position in the air: {}", s.dive->approach, s.dive->aerial_position));
  if (s.dive && s.dive->recognised) {
    const auto& r = *s.dive->recognised;
    const bool agrees =
        r.direction_matches_code.value_or(true) && r.somersaults_matches_code.value_or(true);
    line("The video shows",
         fmt::format(
             "{} ({:.2f} somersaults, confidence {:.2f}; direction {:.2f}; position "
             "{:.2f}){}",
             r.description, r.somersaults_measured, r.somersaults_confidence,
             r.direction_confidence, r.position_confidence,
             s.dive->code ? (agrees ? ": as the code says" : ": NOT what the code says") : ""));
  }
  for (const MetricDef* m : TerminalMetrics(s.OnFloor())) {
    const bool predicted =
        m->number == &DiveSummary::entry_distance_m && s.entry_predicted.value_or(false);
    line(m->label, m->Format(s, true) + (predicted ? " (predicted)" : ""));
  }
  if (s.height_gain_m)
    line(MetricOf(&DiveSummary::height_gain_m).label,
         fmt::format("{:+.1f}{} cm of flight height", 100 * s.height_gain_m->value,
                     std::isfinite(s.height_gain_m->sd)
                         ? fmt::format(" +- {:.1f}", 100 * s.height_gain_m->sd)
                         : std::string()));
  if (!s.timing_advice.empty()) line("Timing", s.timing_advice);
  if (s.advice) {
    const auto& a = *s.advice;
    if (a.final_conclusion_text) {
      line("Advice", *a.final_conclusion_text);
    } else {
      // Which faults were looked into says what "no conclusion" means: a
      // dive whose entry shows none of the faults is left open only on what
      // a side view cannot see.
      std::vector<std::string> faults;
      for (const auto& m : a.modules)
        if (m != "position" && m != "aesthetics") faults.push_back(m);
      line("Advice",
           faults.empty()
               ? std::string("no conclusion: the video shows none of the faults (short, long, far, "
                             "close), and the aesthetics are left to the questions below")
               : fmt::format("no conclusion in {}: the questions below would decide it",
                             fmt::join(faults, ", ")));
    }
    line("Questions", fmt::format("{} answered from the video, {} open", a.answers_from_video,
                                  a.open_questions.size()));
    // The coach is shown at most three, in words; the rest are in summary.json.
    const auto& deciding = a.deciding_questions;
    auto outcome = [](const std::string& text) {
      return text.empty() ? std::string("no conclusion") : text;
    };
    for (size_t i = 0; i < std::min<size_t>(deciding.size(), 3); ++i) {
      const auto& q = deciding[i];
      line(i == 0 ? "Would decide it" : "", q.text);
      line("", fmt::format("  yes: {}", outcome(q.if_yes_text)));
      line("", fmt::format("  no: {}", outcome(q.if_no_text)));
      if (!q.video_leans.empty())
        line("", fmt::format("  the video leans {}, at a confidence of {:.2f} (too unsure to use)",
                             q.video_leans, q.video_confidence));
    }
    if (deciding.size() > 3)
      line("", fmt::format("and {} more in summary.json", deciding.size() - 3));
  }
  if (s.history) {
    const auto& h = *s.history;
    line("History",
         fmt::format("{} earlier dive(s) of {} on this dive and board{}", h.earlier_dives,
                     s.athlete.value_or(""),
                     h.earlier_dives < h.min_dives
                         ? fmt::format(" (fewer than {}: its questions stay open)", h.min_dives)
                         : ""));
  }
  std::cout << "summary in " << (fs::absolute(out) / "summary.json").string() << "\n";
}

int RunAnalyzeTracked(const AnalyzeArgs& args, StageTracker& progress) {
  if (args.pixels_only && !args.calibration.empty()) {
    throw ConfigError("--pixels-only and --calibration exclude each other",
                      {.key = "--pixels-only"});
  }
  std::vector<ConfigOverride> overrides = args.flags.Overrides();
  if (!args.athlete.empty())
    overrides.push_back({"athlete.name", nlohmann::json(args.athlete).dump(), "--athlete"});
  LoadedConfig l = LoadConfig(args.config, overrides);
  if (!args.dive.empty()) l.options.kinematics.dive = ParseDiveCode(args.dive, "--dive");
  ConfigureThreads(l.options);
  pipeline::AnalysisInputs in;
  in.session = args.session;
  in.record_history = !args.no_record_history;
  in.video = args.video;
  if (!args.calibration.empty()) in.calibration_json = args.calibration;
  in.pixels_only = args.pixels_only;
  if (!args.answers.empty()) in.answers = args.answers;
  in.out_dir = args.out;
  in.effective_config_yaml = l.config->EffectiveYaml();
  if (!args.dive.empty()) in.effective_config_yaml += "# --dive " + args.dive + "\n";
  pipeline::AnalysisControl control;
  control.from = pipeline::ParseStage(args.from, "--from");
  control.until = pipeline::ParseStage(args.until, "--until");
  control.optimise = !args.flags.no_optimise;
  // The report's overlay.mp4 draws the same landmarks (and the CG, the phases
  // and the flight): a second video of them in landmarks/ would cost as much
  // again (1.7 s and 150 MB on the demo) for nothing new. --no-overlay leaves
  // out both.
  const bool report_overlay = !args.flags.no_report && !args.flags.no_overlay &&
                              !args.pixels_only && control.until == pipeline::Stage::kAdvise;
  if (report_overlay || args.flags.no_overlay) l.options.digitize.overlay = false;
  control.first_fault = args.fault;
  advise::TerminalIo terminal{&std::cin, &std::cout};
  if (args.interactive) control.terminal = &terminal;
  progress.set_stage("input");
  const auto a = pipeline::Analyze(l.options, in, control, progress);
  PrintSummary(a.summary, args.out);
  if (!args.flags.no_report && control.until == pipeline::Stage::kAdvise && !args.pixels_only) {
    progress.set_stage("report");
    report::ReportOptions o;
    o.overlay_video = !args.flags.no_overlay;
    WriteAndAnnounceReport(args.out, o, false);
  }
  return 0;
}

int RunAnalyze(const AnalyzeArgs& args) {
  auto console = StderrProgress();
  StageTracker progress(*console);
  if (args.status_file.empty()) return RunAnalyzeTracked(args, progress);
  try {
    const int code = RunAnalyzeTracked(args, progress);
    WriteAnalysisStatus(args.status_file, code, "", "", "");
    return code;
  } catch (const Error& e) {
    WriteAnalysisStatus(args.status_file, ExitCode(e.kind()), ErrorKindName(e.kind()), e.what(),
                        progress.stage());
    throw;
  } catch (const std::exception& e) {
    WriteAnalysisStatus(args.status_file, ExitCode(ErrorKind::kInternal), "internal", e.what(),
                        progress.stage());
    throw;
  }
}

}  // namespace

Command RegisterAnalyze(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<AnalyzeArgs>();
  auto* ana = app.add_subcommand(
      "analyze",
      "the whole analysis of one dive video -> calibration/, landmarks/, kinematics/, "
      "simulation/, optimisation/, advice/, summary.json");
  ana->add_option("VIDEO", args->video, "the dive, filmed from the side")->required();
  ana->add_option("-c,--config", args->config, "YAML config (keys: configs/default.yaml)");
  ana->add_option("--calibration", args->calibration,
                  "calibration.json from `divelab calibrate` (default: calibrate this video from "
                  "the config's calibration targets)");
  ana->add_flag("--pixels-only", args->pixels_only,
                "no calibration: landmarks in pixels only; the stages after digitize are not run");
  ana->add_option("--dive", args->dive,
                  "FINA dive number, e.g. 105B, 201A, 5337D (config: dive.code)");
  ana->add_option("--answers", args->answers,
                  "answers file for the questions the video cannot answer (YAML)");
  ana->add_option("--from", args->from,
                  "reuse the stages before this one from DIR: calibrate, digitize, kinematics, "
                  "simulate, optimise, advise");
  ana->add_option("--until", args->until, "stop after this stage");
  ana->add_option("--fault", args->fault,
                  "first fault module (default: the faults the video shows)");
  ana->add_flag("--interactive", args->interactive,
                "ask the questions the video cannot answer at the terminal");
  AddOutFolder(ana, args->out, "the analysis folder")->required();
  ana->add_option("--athlete", args->athlete,
                  "who dives (athlete.name): the report names them, and their earlier dives in "
                  "the athlete store answer the questions relative to their usual performance");
  args->flags.Register(ana);
  // For `divelab batch`: hidden from --help.
  ana->add_option("--session", args->session, "")->group("");
  ana->add_option("--status-file", args->status_file, "")->group("");
  ana->add_flag("--no-record-history", args->no_record_history, "")->group("");
  return {ana, [args] { return RunAnalyze(*args); }};
}

}  // namespace divelab::app
