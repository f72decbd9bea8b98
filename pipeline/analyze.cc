#include "pipeline/analyze.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <future>
#include <sstream>

#include "advise/lint.h"
#include "capture/board_line.h"
#include "capture/camera_registration.h"
#include "capture/video_source.h"
#include "core/atomic_file.h"
#include "core/data_path.h"
#include "core/error.h"
#include "core/hash.h"
#include "core/input_file.h"
#include "core/run_yaml.h"
#include "digitize/markers.h"
#include "kinematics/recognition.h"
#include "pipeline/gravity_scale.h"
#include "pipeline/stage_folder.h"
#include "pipeline/stages.h"
#include "simulate/outputs.h"
#include "simulate/performance.h"

namespace divelab::pipeline {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

std::string RunYaml(const AnalysisInputs& in) {
  return RunYamlText(in.effective_config_yaml, in.video.string());
}

class Controller {
 public:
  Controller(const PipelineOptions& o, const AnalysisInputs& in, const AnalysisControl& c,
             ProgressSink& progress)
      : o_(o), in_(in), c_(c), progress_(progress) {}

  Analysis Run() {
    if (c_.until < c_.from) {
      throw ConfigError(
          fmt::format("--until {} comes before --from {}", StageName(c_.until), StageName(c_.from)),
          {.key = "--until"});
    }
    if (c_.from != Stage::kCalibrate && in_.out_dir.empty()) {
      throw ConfigError("--from needs the analysis folder of an earlier run (--out)",
                        {.key = "--from"});
    }
    RequireInputFile(in_.video, "video file", "give the path of a recorded dive");
    a_.video_sha256 = Sha256OfFile(in_.video);
    config_sha256_ = Sha256OfText(in_.effective_config_yaml);
    for (Stage s : kStages) {
      if (c_.until < s) {
        Skipped(s, fmt::format("--until {}", StageName(c_.until)));
        continue;
      }
      if (s < c_.from) {
        Reuse(s);
      } else {
        Compute(s);
      }
      WithholdImplausible(s);
    }
    a_.summary = Summarise(o_, in_, a_);
    if (!in_.out_dir.empty()) {
      EnsureDirectory(in_.out_dir);
      WriteFileAtomically(in_.out_dir / "run.yaml", RunYaml(in_));
      WriteFileAtomically(in_.out_dir / "summary.json", a_.summary.ToJson().dump(2) + "\n");
    }
    if (UsesHistory() && in_.record_history && a_.kinematics && !in_.out_dir.empty()) {
      AthleteStore(StoreFolder(o_.history))
          .Record({DiveFromSummary(a_.summary, in_.out_dir, in_.session)});
    }
    return std::move(a_);
  }

 private:
  const PipelineOptions& o_;
  const AnalysisInputs& in_;
  const AnalysisControl& c_;
  ProgressSink& progress_;
  Analysis a_;
  std::string config_sha256_;

  // What a stage's computation gives: its one-line result, or why it did not run.
  struct StageResult {
    std::string detail;
    bool skipped = false;
    StageResult() = default;
    StageResult(std::string text) : detail(std::move(text)) {}  // NOLINT: a result is its text
    StageResult(const char* text) : detail(text) {}             // NOLINT
    static StageResult Skip(std::string why) {
      StageResult r(std::move(why));
      r.skipped = true;
      return r;
    }
  };

  void Status(Stage s, StageOutcome outcome, std::string detail, double seconds) {
    a_.stages.push_back({s, outcome, std::move(detail), seconds});
  }
  void Skipped(Stage s, const std::string& why) {
    progress_.StageSkipped(StageName(s), why);
    Status(s, StageOutcome::kSkipped, why, 0);
  }
  void Warn(Stage s, const std::string& w) {
    progress_.Warning(StageName(s), w);
    a_.warnings.push_back(fmt::format("{}: {}", StageName(s), w));
  }

  // One policy for numbers no diver makes (the metric catalogue's ranges):
  // each is withheld and named in the warnings as soon as the stage that
  // measures it has run, so that the stages after it (the advice) leave out
  // what rests on it.
  void WithholdImplausible(Stage s) {
    const auto found = ImplausibleNumbers(Summarise(o_, in_, a_), DiverOf(o_, a_));
    for (const auto& w : found) {
      if (IsWithheld(a_.withheld, w.key)) continue;
      a_.withheld.push_back(w);
      Warn(s, WithheldSentence(w));
    }
  }

  std::map<std::string, std::string> Inputs(
      std::initializer_list<std::pair<std::string, fs::path>> files) const {
    std::map<std::string, std::string> m{{"video", a_.video_sha256}, {"config", config_sha256_}};
    for (const auto& [role, path] : files) m[role] = Sha256OfFile(path);
    return m;
  }

  bool Writes() const { return !in_.out_dir.empty(); }
  // Metres from the flight's fall: the calibration is made after the landmarks.
  bool ScaleFromGravity() const {
    if (in_.calibration_json || in_.pixels_only) return false;
    const auto scale = o_.calibration.scale;
    return scale == capture::ScaleSource::kGravity || scale == capture::ScaleSource::kStature ||
           scale == capture::ScaleSource::kLength ||
           (scale == capture::ScaleSource::kAuto && o_.calibration.tags.empty());
  }
  bool UsesHistory() const { return o_.history.use && !o_.kinematics.athlete.name.empty(); }

  // ---- reuse -----------------------------------------------------------------

  void Reuse(Stage s) {
    if (s == Stage::kCalibrate && in_.pixels_only) {
      Skipped(s, "--pixels-only");
      return;
    }
    if (s == Stage::kCalibrate && ScaleFromGravity() && c_.from <= Stage::kDigitize) {
      return;  // made again after the landmarks, by the digitize stage
    }
    if ((s == Stage::kSimulate || s == Stage::kOptimise) &&
        !fs::exists(in_.out_dir / StageFolder(s))) {
      // Optional stages an earlier run may have left out (--no-optimise).
      Skipped(s, "not in the earlier run");
      return;
    }
    const Manifest m = ReadManifest(in_.out_dir / StageFolder(s), s);
    const fs::path dir = in_.out_dir / StageFolder(s);
    if (m.inputs.count("video") == 0 || m.inputs.at("video") != a_.video_sha256) {
      throw Error(fmt::format("{} was made from another video (its SHA-256 differs from {}'s)",
                              dir.string(), in_.video.string()),
                  {.file = (dir / "manifest.json").string()},
                  "analyse this video without --from, or give the video that folder was made from");
    }
    if (m.inputs.count("config") != 0 && m.inputs.at("config") != config_sha256_) {
      Warn(s, fmt::format("the configuration differs from the one {} was made with; its results "
                          "are reused as they are",
                          dir.string()));
    }
    switch (s) {
      case Stage::kCalibrate:
        a_.calibration = capture::LoadCalibrationJson(dir / "calibration.json");
        break;
      case Stage::kDigitize: {
        a_.landmarks = ReadLandmarkCsv(dir / "landmarks.csv");
        std::ifstream in(dir / "digitize.json");
        try {
          // Named: a range-for over a member of a temporary would dangle.
          const Json report = Json::parse(in);
          for (const auto& w : report.at("warnings"))
            a_.warnings.push_back(fmt::format("digitize: {}", w.get<std::string>()));
        } catch (const nlohmann::json::exception& e) {
          throw Error(std::string("digitize.json: ") + e.what(),
                      {.file = (dir / "digitize.json").string()},
                      "re-run the analysis from the digitize stage");
        }
        break;
      }
      case Stage::kKinematics:
        a_.kinematics = kinematics::ReadKinematicsOutputs(dir);
        for (const auto& w : a_.kinematics->warnings) a_.warnings.push_back("kinematics: " + w);
        break;
      case Stage::kSimulate:
        a_.simulation = simulate::ReadTakeoffJson(dir / "takeoff.json");
        break;
      case Stage::kOptimise: {
        std::vector<std::string> names;
        a_.optimisation = simulate::ReadOptimisationJson(dir / "optimisation.json", &names);
        break;
      }
      case Stage::kAdvise:
        break;  // --from is at most advise: nothing after it needs the advice
    }
    progress_.StageSkipped(StageName(s), "reused from " + dir.string());
    Status(s, StageOutcome::kReused, dir.string(), 0);
  }

  // ---- compute ---------------------------------------------------------------

  void Compute(Stage s) {
    if (s == Stage::kCalibrate && ScaleFromGravity()) {
      // Its status comes when the digitize stage has made it.
      progress_.StageSkipped(StageName(s),
                             "after the landmarks: the scale from the flight's fall "
                             "(calibration.scale gravity)");
      return;
    }
    const auto started = Clock::now();
    progress_.StageStarted(StageName(s), in_.video.filename().string());
    StageResult result;
    try {
      switch (s) {
        case Stage::kCalibrate:
          result = Calibrate();
          break;
        case Stage::kDigitize:
          result = Digitize();
          break;
        case Stage::kKinematics:
          result = Kinematics();
          break;
        case Stage::kSimulate:
          result = Simulate();
          break;
        case Stage::kOptimise:
          result = Optimise();
          break;
        case Stage::kAdvise:
          result = Advise();
          break;
      }
    } catch (const Error& e) {
      // The simulator and the optimiser answer "what if": their failure
      // leaves the measured dive and the advice intact.
      if ((s == Stage::kSimulate || s == Stage::kOptimise) && e.kind() == ErrorKind::kInput) {
        const double seconds = std::chrono::duration<double>(Clock::now() - started).count();
        Warn(s, std::string("failed: ") + e.what());
        Status(s, StageOutcome::kFailed, e.what(), seconds);
        progress_.StageFinished(StageName(s), seconds, "failed");
        return;
      }
      throw;
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - started).count();
    if (result.skipped) {
      Skipped(s, result.detail);
      return;
    }
    Status(s, StageOutcome::kComputed, result.detail, seconds);
    progress_.StageFinished(StageName(s), seconds, result.detail);
  }

  StageResult Calibrate() {
    if (in_.pixels_only) return StageResult::Skip("--pixels-only");
    a_.calibration = RunCalibration(o_, in_.video, in_.calibration_json);
    for (const auto& w : a_.calibration->warnings) Warn(Stage::kCalibrate, w);
    if (Writes()) {
      WriteCalibrationFolder(Folder(Stage::kCalibrate), *a_.calibration, in_.calibration_json,
                             RunYaml(in_), Inputs({}));
    }
    return fmt::format("{:.3f} px RMS, {:.5f} m/px{}", a_.calibration->rms_error_px,
                       a_.calibration->scale_m_per_px,
                       a_.calibration->board_tip_track.empty() ? "" : ", board tip tracked");
  }

  StageResult Digitize() {
    const bool gravity = ScaleFromGravity();
    if (gravity && o_.digitize.backend == "markers") {
      throw ConfigError(
          "the marker backend needs calibration.tags (its colours are found in "
          "metres); the scales from the flight's fall and the stature work with the pose "
          "backends",
          {.key = "calibration.scale"},
          "list the AprilTags under calibration.tags, or use digitize.backend: "
          "blazepose");
    }
    if (gravity) a_.calibration.reset();
    // A camera that turns, without tags: its registration needs nothing of
    // the landmarks', so it runs on a thread beside the pose model, which
    // leaves part of the second core idle (the ORB features take it).
    std::future<capture::CameraRegistration> registering;
    if (gravity && o_.calibration.registered_camera) {
      registering = std::async(std::launch::async, [this] {
        return capture::RegisterCamera(in_.video, o_.video, o_.calibration.registration,
                                       o_.calibration.intrinsics);
      });
    }
    DigitizeResult r =
        RunDigitize(o_, in_.video, a_.calibration ? &*a_.calibration : nullptr, &progress_);
    for (const auto& w : r.warnings) Warn(Stage::kDigitize, w);
    if (gravity) {
      ScaleTheLandmarks(r.track, registering);
      MeasureSilhouettes(o_, in_.video, *a_.calibration, r);
      for (const auto& w : r.silhouette.warnings) Warn(Stage::kDigitize, w);
    }
    const std::string board = FollowTheBoard(r.track);
    if (Writes()) {
      ManifestInputs inputs = Inputs({});
      const fs::path calibration = Folder(Stage::kCalibrate) / "calibration.json";
      if (a_.calibration && fs::exists(calibration))
        inputs["calibration.json"] = Sha256OfFile(calibration);
      WriteLandmarksFolder(Folder(Stage::kDigitize), r, o_, in_.video, RunYaml(in_), inputs);
    }
    a_.pose_report = r.pose;
    a_.tracking_report = r.tracking;
    // What later stages see is what landmarks.csv holds (9 significant
    // digits), so a run resumed from the file gives the same numbers.
    a_.landmarks = ParseLandmarkCsv(LandmarkCsvText(r.track), r.track.source);
    long seen = 0;
    for (size_t k = 0; k < a_.landmarks->size(); ++k) seen += a_.landmarks->lost(k) ? 0 : 1;
    const std::string silhouette =
        r.silhouette.lost_frames.empty()
            ? ""
            : fmt::format(", the silhouette in {} lost", r.silhouette.lost_frames.size());
    return fmt::format("{} frames, person seen in {}{}{}", a_.landmarks->size(), seen, board,
                       silhouette);
  }

  // A springboard without a board tag: its end followed in the picture
  // (capture/board_line.h), so the phases and the contact physics have the
  // board's depression. Returns what to add to the stage's line.
  std::string FollowTheBoard(LandmarkTrack& track) {
    if (!a_.calibration || track.has_board() || !o_.calibration.board_line.enabled ||
        o_.kinematics.phases.surface == kinematics::Surface::kFloor) {
      return "";
    }
    capture::BoardLineOptions line = o_.calibration.board_line;
    line.free_length_m = o_.simulate.free_length_m;
    const auto board = capture::TrackBoardLine(in_.video, o_.video, *a_.calibration, line);
    const size_t n = track.size();
    track.board_tip_x_m.assign(n, std::nan(""));
    track.board_tip_y_m.assign(n, std::nan(""));
    size_t j = 0, found = 0;
    for (size_t k = 0; k < n; ++k) {
      while (j < board.size() && board[j].frame < track.frame[k]) ++j;
      if (j >= board.size() || board[j].frame != track.frame[k] || !board[j].found) continue;
      track.board_tip_x_m[k] = board[j].tip_m.x;
      track.board_tip_y_m[k] = board[j].tip_m.y;
      ++found;
    }
    if (2 * found < n) {
      Warn(Stage::kDigitize,
           fmt::format("the board's end was followed in the picture in only {} of {} frames (no "
                       "board tag; a body in front of the board, or a first frame that does not "
                       "show it unloaded): the phases come from the toes where it is missing",
                       found, n));
    }
    return fmt::format(", the board's end followed in the picture in {}", found);
  }

  // calibration.scale gravity: the calibration stage's work, done on the
  // digitize stage's pixels; its folder is written before the landmarks'.
  void ScaleTheLandmarks(LandmarkTrack& track,
                         std::future<capture::CameraRegistration>& registering) {
    const auto started = Clock::now();
    progress_.StageStarted(StageName(Stage::kCalibrate), in_.video.filename().string());
    const capture::VideoSource source(in_.video, o_.video);
    const cv::Size image(source.info().width, source.info().height);
    // A camera that turns: every frame registered to the first (begun
    // beside digitize), the scale found in the first frame's pixels.
    const GravityScale g = registering.valid()
                               ? ScaleWithoutTargets(o_, image, track, registering.get())
                               : ScaleWithoutTargets(o_, image, track);
    a_.calibration = g.calibration;
    for (const auto& w : a_.calibration->warnings) Warn(Stage::kCalibrate, w);
    if (Writes()) {
      WriteCalibrationFolder(Folder(Stage::kCalibrate), *a_.calibration, std::nullopt, RunYaml(in_),
                             Inputs({}));
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - started).count();
    const std::string vertical =
        g.roll_sd_deg > 0
            ? fmt::format(", the fall {:+.1f} ± {:.1f} deg from the image's vertical{}",
                          g.roll_measured_deg, g.roll_sd_deg,
                          g.roll_deg != 0 ? " (turned to it)" : "")
            : std::string();
    const std::string second = g.source.ends_with("stature")  ? "the athlete's height"
                               : g.source.ends_with("length") ? "the known length"
                                                              : "";
    const std::string detail =
        (!g.source.starts_with("gravity")
             ? fmt::format("{:.5f} ± {:.5f} m/px from {}, no tags", g.scale_m_per_px,
                           g.scale_sd_m_per_px, second)
             : fmt::format("{:.5f} ± {:.5f} m/px from the flight's fall ({} samples){}, no tags",
                           g.scale_m_per_px, g.scale_sd_m_per_px, g.flight_samples,
                           second.empty() ? "" : " and " + second)) +
        vertical;
    Status(Stage::kCalibrate, StageOutcome::kComputed, detail, seconds);
    progress_.StageFinished(StageName(Stage::kCalibrate), seconds, detail);
  }

  StageResult Kinematics() {
    if (!a_.landmarks) throw InternalError("kinematics without landmarks");
    if (!a_.calibration)
      return StageResult::Skip("the landmarks are in pixels only (--pixels-only)");
    a_.kinematics = kinematics::ComputeKinematics(o_.kinematics, *a_.landmarks);
    for (const auto& w : a_.kinematics->warnings) Warn(Stage::kKinematics, w);
    if (Writes()) {
      WriteKinematicsFolder(
          Folder(Stage::kKinematics), *a_.kinematics, in_.effective_config_yaml,
          Inputs({{"landmarks.csv", Folder(Stage::kDigitize) / "landmarks.csv"}}));
      // Later stages work from the files, as a resumed run does.
      a_.kinematics = kinematics::ReadKinematicsOutputs(Folder(Stage::kKinematics));
    }
    const auto& k = *a_.kinematics;
    if (!k.flight.valid) return "no flight fit";
    return fmt::format("take-off {:.3f} s, vy {:.2f} m/s, apex {:.2f} m", k.phases.takeoff.time_s,
                       k.flight.vy0_m_per_s, k.flight.apex_height_m);
  }

  StageResult Simulate() {
    if (!a_.kinematics) return StageResult::Skip("no kinematics");
    if (!a_.kinematics->phases.takeoff.observed || !a_.kinematics->phases.contact_start().observed)
      return StageResult::Skip("the board contact is not wholly in the recording");
    SimulationResult r = RunSimulation(o_, simulate::PerformanceFromKinematics(*a_.kinematics));
    if (Writes()) {
      WriteSimulationFolder(
          Folder(Stage::kSimulate), r, o_, in_.effective_config_yaml,
          Inputs({{"kinematics.csv", Folder(Stage::kKinematics) / "kinematics.csv"}}));
    }
    a_.simulation = r.state;
    a_.trajectory = std::move(r.trajectory);
    WarnIfTheSimulationMissesTheDive();
    return fmt::format("simulated take-off vy {:.2f} m/s, h {:.2f} m", a_.simulation->cg_vy_m_per_s,
                       a_.simulation->height_m);
  }

  // The simulation is driven by the video's movement patterns; when it does
  // not leave the board as the video's diver does, the coach is told, and
  // the timing advice that rests on it is withheld.
  void WarnIfTheSimulationMissesTheDive() {
    a_.simulation_check = CompareSimulation(o_.simulate.check, *a_.simulation, *a_.kinematics);
    if (!a_.simulation_check->reproduces) Warn(Stage::kSimulate, a_.simulation_check->sentence);
  }

  StageResult Optimise() {
    if (!c_.optimise) return StageResult::Skip("--no-optimise");
    if (!a_.simulation) return StageResult::Skip("no simulation");
    if (a_.simulation_check && !a_.simulation_check->reproduces)
      return StageResult::Skip(
          "the simulation does not reproduce the dive, so its re-timing would not either");
    const simulate::Performance perf = simulate::PerformanceFromKinematics(*a_.kinematics);
    a_.optimisation = simulate::OptimiseTiming(o_.simulate.optimise, o_.simulate.simulation, perf);
    // The gain's sd: the best timing's gain on each of the body model's
    // jackknife refits of the patterns.
    if (!a_.kinematics->movement_pattern_jackknife.empty()) {
      std::vector<simulate::Performance> replicates;
      kinematics::Kinematics k = *a_.kinematics;
      for (const auto& patterns : a_.kinematics->movement_pattern_jackknife) {
        k.movement_patterns = patterns;
        try {
          replicates.push_back(simulate::PerformanceFromKinematics(k));
        } catch (const Error&) {
          // A refit whose patterns are no performance adds nothing.
        }
      }
      a_.optimisation->gain_sd_m = simulate::JackknifeGainSd(
          o_.simulate.optimise, o_.simulate.simulation, replicates,
          a_.optimisation->refined.shifts_s, &a_.optimisation->gain_sd_groups);
    }
    if (Writes()) {
      WriteOptimisationFolder(
          Folder(Stage::kOptimise), *a_.optimisation, perf, in_.effective_config_yaml,
          Inputs({{"kinematics.csv", Folder(Stage::kKinematics) / "kinematics.csv"}}));
    }
    const auto& r = *a_.optimisation;
    if (!r.narrowed.empty()) Warn(Stage::kOptimise, r.narrowed);
    if (!r.refinement_rejected.empty()) Warn(Stage::kOptimise, r.refinement_rejected);
    // A re-timing that promises more than a diver could gain (the catalogue's
    // range) is the model's artefact: withheld, as a number and as advice.
    const double gain_m = r.refined.state.height_m - r.executed.state.height_m;
    const MetricDef& gain = MetricOf(&DiveSummary::height_gain_m);
    if (const PlausibleRange range = gain.PlausibleFor(DiverOf(o_, a_)); !range.Holds(gain_m)) {
      const WithheldNumber w{MetricPath(gain), gain_m, range.min, range.max};
      a_.withheld.push_back(w);
      Warn(Stage::kOptimise, WithheldSentence(w));
      a_.optimisation.reset();
      if (Writes()) fs::remove_all(Folder(Stage::kOptimise));
      return StageResult::Skip(
          fmt::format("withheld: a gain of {:+.1f} cm is beyond what a "
                      "re-timing gives",
                      100 * gain_m));
    }
    return fmt::format("best timing: h {:.3f} m ({:+.1f} cm)", r.refined.state.height_m,
                       100 * (r.refined.state.height_m - r.executed.state.height_m));
  }

  StageResult Advise() {
    if (!a_.kinematics) return StageResult::Skip("no kinematics");
    if (o_.kinematics.phases.surface == kinematics::Surface::kFloor)
      return StageResult::Skip(
          "a dry-land jump (dive.surface: floor): the knowledge base's questions and advice are "
          "about springboard dives");
    AdviceInputs in;
    in.kinematics = &*a_.kinematics;
    in.answers = in_.answers;
    in.terminal = c_.terminal;
    in.first_fault = c_.first_fault;
    in.unknown_ok = c_.terminal == nullptr;
    in.withheld_metrics = WithheldPaths(a_.withheld);
    if (UsesHistory()) {
      AthleteDive self;
      self.video_sha256 = a_.video_sha256;
      self.session = in_.session;
      self.athlete = o_.kinematics.athlete.name;
      self.dive_code = o_.kinematics.dive ? o_.kinematics.dive->code : "";
      self.board = ConfiguredBoard(o_);
      self.date = o_.kinematics.dive_date;
      a_.history = AthleteStore(StoreFolder(o_.history)).HistoryFor(self, o_.history);
      in.history = &*a_.history;
    }
    AdviceResult r = RunAdvice(o_, in);
    if (Writes()) {
      ManifestInputs inputs =
          Inputs({{"kinematics.csv", Folder(Stage::kKinematics) / "kinematics.csv"}});
      if (in_.answers) inputs["answers"] = Sha256OfFile(*in_.answers);
      WriteAdviceFolder(Folder(Stage::kAdvise), r, RunYaml(in_), inputs);
    }
    a_.knowledge_base = std::move(r.kb);
    a_.observations = std::move(r.observations);
    a_.consultation = std::move(r.consultation);
    const auto& c = *a_.consultation;
    return c.final_conclusion.empty() ? std::string(advise::StatusName(c.status))
                                      : "concluded: " + c.final_conclusion;
  }

  fs::path Folder(Stage s) const { return in_.out_dir / StageFolder(s); }
};

}  // namespace

Analysis Analyze(const PipelineOptions& options, const AnalysisInputs& inputs,
                 const AnalysisControl& control, ProgressSink& progress) {
  return Controller(options, inputs, control, progress).Run();
}

namespace {

// The summary numbers a conclusion rests on: those behind the facts of its
// rule's condition that the video answered, through the rules that
// concluded those facts in turn.
std::vector<std::string> NumbersBehind(const advise::KnowledgeBase& kb,
                                       const advise::ConsultationResult& r,
                                       const std::string& rule_id) {
  std::vector<std::string> out, seen_rules;
  auto from_video = [&](const std::string& fact) {
    return std::any_of(r.events.begin(), r.events.end(), [&](const advise::Event& e) {
      return e.kind == advise::Event::Kind::kAnswer && e.fact == fact &&
             e.origin == advise::AnswerOrigin::kObservation;
    });
  };
  auto add = [&](const std::string& fact) {
    for (const auto& m : advise::VideoObservations::MetricsBehind(fact))
      if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  };
  std::function<void(const std::string&)> rule;
  std::function<void(const advise::Condition&)> walk = [&](const advise::Condition& c) {
    if (c.kind != advise::Condition::Kind::kFact) {
      for (const auto& child : c.children) walk(child);
      return;
    }
    if (from_video(c.fact)) add(c.fact);
    for (const auto& e : r.events)
      if (e.kind == advise::Event::Kind::kConclusion && e.fact == c.fact) rule(e.detail);
  };
  rule = [&](const std::string& id) {
    if (std::find(seen_rules.begin(), seen_rules.end(), id) != seen_rules.end()) return;
    seen_rules.push_back(id);
    for (const auto& ru : kb.rules()) {
      if (ru.id != id) continue;
      walk(ru.condition);
      // The module itself, when the video chose it: it rests on the entry.
      for (const auto& e : r.events) {
        if (e.kind != advise::Event::Kind::kFault || !e.detail.starts_with("the video:")) continue;
        const advise::Module* chosen = kb.FindModuleByFault(e.fact);
        if (chosen == nullptr || chosen->id != ru.module) continue;
        for (const auto& [fault, sign] : EntryFaultSigns())
          if (fault == e.fact) add(sign);
      }
    }
  };
  rule(rule_id);
  return out;
}

// The optimised shifts as a coach says them: which action to start how
// much earlier or later (a negative shift starts it earlier), and what the
// simulation says it gains. Shifts under half a millisecond are no change.
std::string TimingAdvice(const std::vector<double>& shifts_s, const Measured& gain_m) {
  // In the optimisation's pattern order, kinematics::MovementPattern's.
  static const char* const kActions[] = {"the arm swing", "the hip extension", "the knee extension",
                                         "the ankle extension"};
  static_assert(std::size(kActions) == kinematics::kMovementPatternCount);
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < shifts_s.size() && i < std::size(kActions); ++i) {
    const double d = shifts_s[i];
    // Said to the hundredth of a second: a shift that rounds to none is none.
    if (!(std::abs(d) >= 0.005)) continue;
    parts.push_back(
        fmt::format("{} {:.2f} s {}", kActions[i], std::abs(d), d < 0 ? "earlier" : "later"));
  }
  if (parts.empty())
    return "Keep the timing as it is: no shift of the arm swing, hip, knee or ankle extension "
           "gains height in the simulation.";
  std::string list;
  for (std::size_t i = 0; i < parts.size(); ++i)
    list += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
  std::string out = fmt::format("Start {}: {:+.1f} cm of flight height", list, 100 * gain_m.value);
  if (std::isfinite(gain_m.sd)) out += fmt::format(" (± {:.1f} cm)", 100 * gain_m.sd);
  out += " in the simulation.";
  // A gain within two of its sds of none is no reason to change: the coach
  // is told the timing is already near the best the video lets us find.
  if (std::isfinite(gain_m.sd) && gain_m.value < 2 * gain_m.sd)
    out +=
        " That is within the uncertainty of no gain: the timing as executed is about as good "
        "as this recording can tell.";
  return out;
}

}  // namespace

DiveSummary Summarise(const PipelineOptions& options, const AnalysisInputs& inputs,
                      const Analysis& a) {
  DiveSummary s;
  s.divelab_version = DivelabVersion();
  // Absolute, so that `divelab report` finds the video from any folder.
  s.video = inputs.video.empty()
                ? std::string()
                : std::filesystem::absolute(inputs.video).lexically_normal().string();
  if (!options.kinematics.athlete.name.empty()) s.athlete = options.kinematics.athlete.name;
  if (!options.kinematics.dive_date.empty()) s.date = options.kinematics.dive_date;
  s.video_sha256 = a.video_sha256;
  s.board_key = ConfiguredBoard(options);
  if (a.calibration) {
    s.scale = DiveSummary::Scale{a.calibration->scale_source, a.calibration->scale_m_per_px,
                                 a.calibration->scale_sd_m_per_px, a.calibration->board_tip_source};
  }
  for (const auto& st : a.stages)
    s.stages.push_back({std::string(StageName(st.stage)), st.outcome, st.detail, st.seconds});
  const auto& dive = options.kinematics.dive;
  if (a.kinematics) {
    const auto& k = *a.kinematics;
    const auto& ph = k.phases;
    const double frame = k.time_s.size() > 1 ? (k.time_s.back() - k.time_s.front()) /
                                                   static_cast<double>(k.time_s.size() - 1)
                                             : 0.0;
    const double event_sd = frame / std::sqrt(12.0);
    auto event = [](const kinematics::Event& e) {
      return SummaryEvent{e.time_s, e.frame, e.observed};
    };
    DiveSummary::Dive d;
    if (k.dive) {
      d.code = k.dive->code;
      d.name = k.dive->Name();
      d.aerial_position_matches_code = k.aerial.name == DivePositionName(k.dive->position);
    }
    d.measured = true;
    d.surface = kinematics::SurfaceName(options.kinematics.phases.surface);
    d.approach = kinematics::ApproachName(ph.approach);
    d.aerial_position = k.aerial.name;
    if (auto r = kinematics::RecogniseDive(k, options.kinematics.athlete.facing); r.valid)
      d.recognised = std::move(r);
    s.dive = d;
    s.events = DiveSummary::Events{
        ph.method,         event(ph.touchdown), event(ph.press_start), event(ph.max_depression),
        event(ph.takeoff), event(ph.entry),     event(ph.landing),     event_sd};
    const auto& f = k.flight;
    if (f.valid) {
      s.takeoff_y_m = Measured{f.y0_m, f.y0_sd_m};
      s.takeoff_vy_m_per_s = Measured{f.vy0_m_per_s, f.vy0_sd_m_per_s};
      s.takeoff_vx_m_per_s = Measured{f.vx0_m_per_s, f.vx0_sd_m_per_s};
      s.apex_height_m = Measured{f.apex_height_m, f.apex_height_sd_m};
      s.apex_time_s = Measured{f.apex_time_s};
      s.flight_frames_used = Measured{static_cast<double>(f.samples)};
      s.flight_frames = Measured{static_cast<double>(f.candidate_samples)};
      s.fitted_gravity_m_per_s2 = Measured{f.fitted_gravity_m_per_s2, f.fitted_gravity_sd_m_per_s2};
    }
    if (k.hurdle.valid) {
      s.touchdown_vy_m_per_s = Measured{k.hurdle.vy0_m_per_s, k.hurdle.vy0_sd_m_per_s};
      s.hurdle_apex_height_m = Measured{k.hurdle.apex_height_m, k.hurdle.apex_height_sd_m};
    }
    if (ph.contact_start().observed && ph.takeoff.observed)
      s.contact_time_s =
          Measured{ph.takeoff.time_s - ph.contact_start().time_s, std::sqrt(2.0) * event_sd};
    if (!k.board_tip_y_m.empty() && ph.max_depression.index >= 0) {
      // The smoothed tip at its lowest; the tag tracks it to a few millimetres.
      s.board_depression_m =
          Measured{-k.board_tip_y_m[static_cast<size_t>(ph.max_depression.index)], 0.004};
    }
    if (k.jump.valid) {
      s.flight_time_s = Measured{k.jump.flight_time_s, k.jump.flight_time_sd_s};
      s.flight_time_rise_m = Measured{k.jump.flight_time_rise_m, k.jump.flight_time_rise_sd_m};
      s.landing_cg_offset_m = Measured{k.jump.landing_offset_m, k.jump.landing_offset_sd_m};
    }
    if (k.entry.valid) {
      s.entry_time_s = Measured{k.entry.time_s};
      // Withheld where the body went in is not known (predicted long after
      // the last pose): no value, and no sd for it.
      if (std::isfinite(k.entry.distance_m))
        s.entry_distance_m = Measured{k.entry.distance_m, k.entry.distance_sd_m};
      s.entry_predicted = k.entry.predicted;
      s.entry_point = k.entry.point;
      s.entry_body_angle_deg = Measured{k.entry.body_angle_deg};
    }
    const auto& ro = k.rotation;
    if (ro.flight_samples > 0) {
      s.angular_momentum_kg_m2_per_s =
          Measured{ro.flight_median_kg_m2_per_s, ro.median_sd_kg_m2_per_s};
      s.angular_momentum_flight_spread = Measured{ro.flight_robust_spread};
      s.somersault_rate_deg_per_s = Measured{ro.mean_flight_rate_deg_per_s};
    }
    DiveSummary::Landmarks lm;
    lm.lost_frames = k.lost_frames;
    for (int l = 0; l < kLandmarkCount; ++l) {
      lm.substituted_samples += k.substituted_samples[l];
      if (k.substituted_samples[l] > 0)
        lm.substituted_by_landmark.emplace_back(LandmarkName(static_cast<Landmark>(l)),
                                                k.substituted_samples[l]);
    }
    s.landmarks = lm;
  } else if (dive) {
    DiveSummary::Dive d;
    d.code = dive->code;
    d.name = dive->Name();
    s.dive = d;
  }
  if (a.simulation) {
    s.simulated_takeoff_vy_m_per_s = Measured{a.simulation->cg_vy_m_per_s};
    s.simulated_takeoff_y_m = Measured{a.simulation->cg_y_m};
    s.simulated_height_m = Measured{a.simulation->height_m};
    s.simulated_max_depression_m = Measured{a.simulation->max_depression_m};
    s.simulated_takeoff_s = Measured{a.simulation->takeoff_s};
  }
  if (a.simulation_check) {
    const auto& c = *a.simulation_check;
    auto finite = [](double v) {
      return std::isfinite(v) ? std::optional<Measured>(Measured{v}) : std::nullopt;
    };
    s.simulation_vy_error = finite(c.takeoff_vy_error);
    s.simulation_time_error_s = finite(c.takeoff_time_error_s);
    s.simulation_depression_error = finite(c.depression_error);
    s.simulation_check = DiveSummary::SimulationCheck{c.reproduces, c.sentence};
  }
  if (a.optimisation) {
    const auto& r = *a.optimisation;
    s.executed_height_m = Measured{r.executed.state.height_m};
    s.optimised_height_m = Measured{r.refined.state.height_m};
    s.height_gain_m = Measured{r.refined.state.height_m - r.executed.state.height_m, r.gain_sd_m};
    s.optimised_shifts_s = r.refined.shifts_s;
    s.timing_advice = TimingAdvice(r.refined.shifts_s, *s.height_gain_m);
    // On the floor the re-timing is of prescribed motion on a rigid ground:
    // what the muscles could do at another timing is not in it.
    if (options.kinematics.phases.surface == kinematics::Surface::kFloor)
      s.timing_advice =
          "Exploratory (the recorded movements re-timed on a rigid floor; whether the muscles "
          "could make them at that timing is not modelled): " +
          s.timing_advice;
  }
  if (a.consultation && a.knowledge_base) {
    const auto& r = *a.consultation;
    const auto& kb = *a.knowledge_base;
    DiveSummary::Advice adv;
    for (const auto& e : r.events) {
      if (e.kind == advise::Event::Kind::kConclusion) {
        adv.conclusions.push_back({e.fact, kb.FactText(e.fact), e.detail, e.final_conclusion,
                                   NumbersBehind(kb, r, e.detail)});
      } else if (e.kind == advise::Event::Kind::kAnswer) {
        if (advise::IsOpenQuestion(e)) adv.open_questions.push_back({e.fact, kb.FactText(e.fact)});
        if (e.origin == advise::AnswerOrigin::kObservation) ++adv.answers_from_video;
      }
    }
    for (const auto& q : r.deciding) {
      auto text = [&](const std::string& id) { return id.empty() ? id : kb.FactText(id); };
      const bool leans = q.video_leans != advise::Truth::kUnknown;
      adv.deciding_questions.push_back(
          {q.fact, kb.FactText(q.fact), q.if_yes, text(q.if_yes), q.if_no, text(q.if_no),
           leans ? advise::TruthName(q.video_leans) : "", leans ? q.video_confidence : 0.0});
    }
    adv.status = advise::StatusName(r.status);
    if (!r.final_conclusion.empty()) {
      adv.final_conclusion = r.final_conclusion;
      adv.final_conclusion_text = kb.FactText(r.final_conclusion);
    }
    adv.modules = r.modules;
    s.advice = adv;
  }
  if (a.history) {
    long flights = 0, hurdles = 0;
    for (double v : a.history->flight_rise_m) flights += std::isfinite(v) ? 1 : 0;
    for (double v : a.history->hurdle_drop_m) hurdles += std::isfinite(v) ? 1 : 0;
    s.history = DiveSummary::History{StoreFolder(options.history).string(),
                                     a.history->board,
                                     static_cast<long>(a.history->flight_rise_m.size()),
                                     flights,
                                     hurdles,
                                     a.history->min_dives};
  }
  if (a.calibration && a.calibration->scale_m_per_px > 0)
    WidenForScale(s, a.calibration->scale_sd_m_per_px / a.calibration->scale_m_per_px);
  s.warnings = a.warnings;
  Withhold(s, a.withheld);
  return s;
}

DiverContext DiverOf(const PipelineOptions& options, const Analysis& analysis) {
  DiverContext d;
  d.body_mass_kg = options.kinematics.athlete.body_mass_kg;
  d.standing = analysis.kinematics
                   ? analysis.kinematics->phases.approach == kinematics::Approach::kStanding
                   : options.kinematics.dive && options.kinematics.dive->standing_takeoff();
  return d;
}

SimulationComparison CompareSimulation(const simulate::ReproductionCheck& check,
                                       const simulate::TakeoffState& simulated,
                                       const kinematics::Kinematics& video) {
  SimulationComparison c;
  const auto& f = video.flight;
  const auto& takeoff = video.phases.takeoff;
  if (f.valid && std::abs(f.vy0_m_per_s) > 0)
    c.takeoff_vy_error = (simulated.cg_vy_m_per_s - f.vy0_m_per_s) / f.vy0_m_per_s;
  if (takeoff.observed) c.takeoff_time_error_s = simulated.takeoff_s - takeoff.time_s;
  // The video's depression as summary.json's board_depression_m has it: the
  // smoothed tip at the maximum depression.
  if (const int lowest = video.phases.max_depression.index;
      !video.board_tip_y_m.empty() && lowest >= 0) {
    const double deepest = video.board_tip_y_m[static_cast<size_t>(lowest)];
    if (deepest < -0.02) c.depression_error = (simulated.max_depression_m - deepest) / deepest;
  }
  std::vector<std::string> missed;
  if (!(simulated.cg_vy_m_per_s > 0)) {
    missed.push_back(
        fmt::format("it leaves the board going down ({:+.2f} m/s)", simulated.cg_vy_m_per_s));
  } else if (!std::isfinite(c.takeoff_vy_error)) {
    missed.push_back("the video's flight gives no take-off velocity to compare");
  } else if (!(std::abs(c.takeoff_vy_error) <= check.max_takeoff_vy_error)) {
    missed.push_back(
        fmt::format("its take-off velocity is {:+.2f} m/s, the video's flight {:+.2f} "
                    "m/s ({:+.0f} %, simulate.check.max_takeoff_vy_error {:.0f} %)",
                    simulated.cg_vy_m_per_s, f.vy0_m_per_s, 100 * c.takeoff_vy_error,
                    100 * check.max_takeoff_vy_error));
  }
  if (std::isfinite(c.takeoff_time_error_s) &&
      std::abs(c.takeoff_time_error_s) > check.max_takeoff_time_error_s)
    missed.push_back(fmt::format(
        "it leaves the board {:.3f} s {} than the video's diver "
        "(simulate.check.max_takeoff_time_error_s {:.3f} s)",
        std::abs(c.takeoff_time_error_s), c.takeoff_time_error_s < 0 ? "earlier" : "later",
        check.max_takeoff_time_error_s));
  if (std::isfinite(c.depression_error) &&
      std::abs(c.depression_error) > check.max_depression_error)
    missed.push_back(
        fmt::format("its board bends {:.0f} % {} than the tracked tip "
                    "(simulate.check.max_depression_error {:.0f} %)",
                    100 * std::abs(c.depression_error), c.depression_error < 0 ? "less" : "more",
                    100 * check.max_depression_error));
  c.reproduces = missed.empty();
  if (c.reproduces) {
    c.sentence = fmt::format(
        "The simulation reproduces the take-off velocity to {:.0f} % and its "
        "time to {:.3f} s",
        100 * std::abs(c.takeoff_vy_error), std::abs(c.takeoff_time_error_s));
    if (std::isfinite(c.depression_error))
      c.sentence +=
          fmt::format(", the board's depression to {:.0f} %", 100 * std::abs(c.depression_error));
    c.sentence += ".";
  } else {
    // What it rests on that is most likely wrong: a board that is not the
    // one the video shows, or else the movement patterns.
    const std::string cause =
        video.board.differs_from_configured
            ? "they rest on the configured board, and " + video.board.mismatch
            : "they rest on movement patterns that are not to be trusted (see the movement "
              "patterns and the landmarks' confidence)";
    c.sentence = fmt::format(
        "The simulation does not reproduce the dive: {}. The timing advice is "
        "withheld and the simulated take-off is not to be acted on: {}.",
        fmt::join(missed, "; "), cause);
  }
  return c;
}

std::string ConfiguredBoard(const PipelineOptions& options) {
  // A dry-land jump's history is the floor's: no board file, no height.
  if (options.kinematics.phases.surface == kinematics::Surface::kFloor) return "floor";
  return BoardKey(options.simulate.board_selection.file,
                  options.kinematics.entry.board_height_above_water_m);
}

}  // namespace divelab::pipeline
