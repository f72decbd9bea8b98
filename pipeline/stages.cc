#include "pipeline/stages.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "advise/lint.h"
#include "advise/render.h"
#include "capture/camera_registration.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/hash.h"
#include "core/input_file.h"
#include "digitize/markers.h"
#include "pipeline/stage_folder.h"
#include "simulate/outputs.h"

namespace divelab::pipeline {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

capture::CalibrationResult RunCalibration(const PipelineOptions& o, const fs::path& video,
                                          const std::optional<fs::path>& calibration_json) {
  if (calibration_json) return capture::LoadCalibrationJson(*calibration_json);
  // A wrong path is named before a missing calibration section: it is the
  // first thing to fix and the cheaper one.
  RequireInputFile(video, "video file", "give the path of a recorded dive");
  if (o.calibration.tags.empty()) {
    throw ConfigError(
        "no calibration targets are configured, so the video cannot be put into metres",
        {.key = "calibration.tags"},
        "list the AprilTags in the plane of the dive under calibration.tags (see "
        "configs/default.yaml), set calibration.scale: auto or gravity (analyze: metres from the "
        "flight's fall), "
        "pass --calibration calibration.json, or --pixels-only");
  }
  return capture::CalibrateVideo(video, o.video, o.calibration);
}

void WriteCalibrationFolder(const fs::path& folder, const capture::CalibrationResult& calibration,
                            const std::optional<fs::path>& calibration_json,
                            const std::string& run_yaml, ManifestInputs inputs) {
  StageWriter writer(folder, Stage::kCalibrate);
  WriteFileAtomically(writer.path() / "calibration.json",
                      calibration_json ? Slurp(*calibration_json)
                                       : capture::CalibrationJson(calibration).dump(2) + "\n");
  WriteFileAtomically(writer.path() / "run.yaml", run_yaml);
  if (calibration_json) inputs["calibration_file"] = Sha256OfFile(*calibration_json);
  writer.Commit(inputs);
}

void AttachBoardTip(const capture::CalibrationResult& calibration, LandmarkTrack& track) {
  if (calibration.board_tip_track.empty()) return;
  const size_t n = track.size();
  track.board_tip_x_m.assign(n, std::nan(""));
  track.board_tip_y_m.assign(n, std::nan(""));
  size_t j = 0;
  for (size_t k = 0; k < n; ++k) {
    while (j < calibration.board_tip_track.size() &&
           calibration.board_tip_track[j].frame < track.frame[k]) {
      ++j;
    }
    if (j < calibration.board_tip_track.size() &&
        calibration.board_tip_track[j].frame == track.frame[k]) {
      track.board_tip_x_m[k] = calibration.board_tip_track[j].tip_m.x;
      track.board_tip_y_m[k] = calibration.board_tip_track[j].tip_m.y;
    }
  }
}

DigitizeResult RunDigitize(const PipelineOptions& o, const fs::path& video,
                           const capture::CalibrationResult* calibration, ProgressSink* progress) {
  DigitizeResult r;
  if (o.digitize.backend == "blazepose") {
    r.track =
        digitize::DigitizePose(video, o.video, o.digitize.pose, calibration, &r.pose, progress);
    r.warnings = r.pose.warnings;
    // A camera taken as still (by the calibration given, or else by the
    // config: without tags the calibration comes after the landmarks).
    const bool still = calibration != nullptr
                           ? !calibration->registered_camera && !calibration->moving_camera
                           : !o.calibration.registered_camera && !o.calibration.moving_camera;
    const bool said = calibration != nullptr &&
                      std::any_of(calibration->warnings.begin(), calibration->warnings.end(),
                                  [](const std::string& w) {
                                    return w.starts_with(capture::CameraMotionCheck::kWarningStart);
                                  });
    if (still && !said && !r.pose.camera_moved_warning.empty())
      r.warnings.push_back(r.pose.camera_moved_warning);
  } else {
    if (calibration == nullptr) {
      throw ConfigError("the marker backend needs a calibration", {.key = "--pixels-only"},
                        "drop --pixels-only, or use digitize.backend: blazepose");
    }
    r.track = digitize::DigitizeMarkers(video, o.video, o.digitize.markers, *calibration, progress);
  }
  if (calibration != nullptr) AttachBoardTip(*calibration, r.track);
  r.tracking = digitize::CleanTrack(r.track, o.digitize.tracking);
  for (const auto& w : r.tracking.warnings) r.warnings.push_back(w);
  if (calibration != nullptr) MeasureSilhouettes(o, video, *calibration, r);
  return r;
}

void MeasureSilhouettes(const PipelineOptions& o, const fs::path& video,
                        const capture::CalibrationResult& calibration, DigitizeResult& r) {
  if (!o.digitize.silhouette.enabled) return;
  r.silhouette =
      digitize::MeasureSilhouettes(video, o.video, o.digitize.silhouette, calibration, r.track);
  for (const auto& w : r.silhouette.warnings) r.warnings.push_back(w);
}

void WriteLandmarksFolder(const fs::path& folder, const DigitizeResult& r, const PipelineOptions& o,
                          const fs::path& video, const std::string& run_yaml,
                          ManifestInputs inputs) {
  StageWriter writer(folder, Stage::kDigitize);
  WriteFileAtomically(
      writer.path() / "landmarks.csv",
      "# landmarks made by divelab (see README, Landmark CSV)\n" + LandmarkCsvText(r.track));
  long seen = 0;
  for (size_t k = 0; k < r.track.size(); ++k) seen += r.track.lost(k) ? 0 : 1;
  const Json report{{"backend", o.digitize.backend},
                    {"frames", static_cast<long>(r.track.size())},
                    {"frames_with_person", seen},
                    {"frames_predicted", r.pose.frames_predicted},
                    {"redetections", r.pose.redetections},
                    {"detector_runs", r.pose.detector_runs},
                    {"rejected_candidates", r.pose.rejected_candidates},
                    {"track_end_frame", r.pose.track_end_frame},
                    {"camera_moved_px", r.pose.camera_moved_px},
                    {"seconds",
                     {{"background", r.pose.background_s},
                      {"decode", r.pose.decode_s},
                      {"pose", r.pose.estimate_s}}},
                    {"filled_samples", r.tracking.filled_samples},
                    {"swapped_frames", r.tracking.swapped_frames.size()},
                    {"board_tip_tracked", r.track.has_board()},
                    {"silhouette",
                     {{"lost_frames", r.silhouette.lost_frames},
                      {"reference_frames", r.silhouette.reference_frames},
                      {"missed_frames", r.silhouette.missed_frames}}},
                    {"warnings", r.warnings}};
  WriteFileAtomically(writer.path() / "digitize.json", report.dump(2) + "\n");
  if (o.digitize.overlay) {
    digitize::WriteOverlay(video, o.video, r.track, writer.path() / "overlay.mp4");
  }
  WriteFileAtomically(writer.path() / "run.yaml", run_yaml);
  writer.Commit(inputs);
}

void WriteKinematicsFolder(const fs::path& folder, const kinematics::Kinematics& k,
                           const std::string& effective_config_yaml, ManifestInputs inputs) {
  StageWriter writer(folder, Stage::kKinematics);
  kinematics::WriteKinematicsOutputs(writer.path(), k, effective_config_yaml);
  writer.Commit(inputs);
}

SimulationResult RunSimulation(const PipelineOptions& o, const simulate::Performance& perf,
                               bool hurdle) {
  SimulationResult r{perf, {}, {}};
  simulate::DiverBoardSimulator sim(o.simulate.simulation, r.performance);
  r.state =
      sim.Run(hurdle ? simulate::SimulationStart::kHurdle : simulate::SimulationStart::kTouchdown,
              std::vector<double>(perf.segments() - 1, 0.0), &r.trajectory);
  // A board throws a diver up (the catalogue's range): a "take-off" going
  // down, or faster than any board gives, is the patterns' doing, not a
  // result, and nothing is to rest on it.
  const PlausibleRange range = MetricOf(&DiveSummary::simulated_takeoff_vy_m_per_s).plausible;
  const double vy = r.state.cg_vy_m_per_s;
  if (!(vy > range.min && vy <= range.max)) {
    throw Error(fmt::format("the simulated diver leaves the board at {:.2f} m/s upward (t = {:.3f} "
                            "s), which is no take-off from a springboard ({:.0f}..{:.0f} m/s up)",
                            vy, r.state.takeoff_s, range.min, range.max),
                {.file = perf.source},
                vy <= 0 ? "the movement patterns do not push the body up the board's recoil: "
                          "check their sign and units (m/s^2) and the board"
                        : "check the movement patterns' units (m/s^2) and the board's stiffness");
  }
  return r;
}

void WriteSimulationFolder(const fs::path& folder, const SimulationResult& r,
                           const PipelineOptions& o, const std::string& effective_config_yaml,
                           ManifestInputs inputs) {
  StageWriter writer(folder, Stage::kSimulate);
  simulate::WriteSimulationOutputs(writer.path(), r.performance, o.simulate.simulation, r.state,
                                   r.trajectory, effective_config_yaml);
  writer.Commit(inputs);
}

void WriteOptimisationFolder(const fs::path& folder, const simulate::OptimisationResult& result,
                             const simulate::Performance& perf,
                             const std::string& effective_config_yaml, ManifestInputs inputs) {
  StageWriter writer(folder, Stage::kOptimise);
  simulate::WriteOptimisationOutputs(writer.path(), result, perf, effective_config_yaml);
  writer.Commit(inputs);
}

advise::KnowledgeBase LoadCheckedKnowledgeBase(const fs::path& dir) {
  auto kb = advise::KnowledgeBase::Load(dir);
  const auto findings = advise::Lint(kb);
  if (!findings.empty()) {
    throw ConfigError(fmt::format("the knowledge base has {} problem(s); the first: {}",
                                  findings.size(), findings.front().ToString()),
                      {.file = (dir / "kb.yaml").string()},
                      "run `divelab kb lint` for the full list");
  }
  return kb;
}

namespace {

// The faults the video shows, in menu order: an entry short of or past its
// rotation, far from or close to the board.
std::vector<std::pair<std::string, std::string>> SuggestedFaults(
    const advise::KnowledgeBase& kb, const advise::VideoObservations& observations,
    double min_confidence) {
  std::vector<std::pair<std::string, std::string>> out;
  // In the order of EntryFaultSigns (a close entry first), the modules the
  // knowledge base has on its menu.
  for (const auto& [key, fact] : EntryFaultSigns()) {
    const auto& menu = kb.menu_options();
    if (std::find(menu.begin(), menu.end(), key) == menu.end()) continue;
    const auto obs = observations.Find(fact);
    if (obs && obs->value == advise::Truth::kTrue && obs->confidence >= min_confidence) {
      out.emplace_back(key, obs->evidence.ToString());
    }
  }
  // No fault of the entry seen: the dive's form is what is left to look at.
  if (out.empty()) out.emplace_back("aesthetics", "no fault of the entry seen; the dive's form");
  return out;
}

}  // namespace

const std::vector<std::pair<std::string, std::string>>& EntryFaultSigns() {
  // A close entry is looked at first: it is the one that risks the board,
  // and leaning back at take-off, its commonest cause, also leaves the
  // entry short of vertical, which the short module would otherwise take
  // up first. Then the menu's order.
  static const std::vector<std::pair<std::string, std::string>> signs = {
      {"close", "entry_too_close"},
      {"short", "rotations_incomplete"},
      {"long", "over_rotates"},
      {"far", "entry_far_forward"}};
  return signs;
}

AdviceResult RunAdvice(const PipelineOptions& o, const AdviceInputs& in) {
  const fs::path kb_dir =
      advise::KnowledgeBaseDir(o.advise, in.knowledge_base ? *in.knowledge_base : fs::path());
  AdviceResult r{LoadCheckedKnowledgeBase(kb_dir), std::nullopt, {}};
  std::optional<advise::AnswersFile> answers;
  if (in.answers) answers = advise::AnswersFile::Load(*in.answers, r.kb);
  std::optional<advise::JsonObservations> file_observations;
  if (in.observations_file) {
    file_observations = advise::JsonObservations::Load(*in.observations_file, r.kb);
  }
  advise::ConsultOptions consult;
  consult.first_fault = in.first_fault;
  consult.unknown_ok = in.unknown_ok;
  consult.trace = in.trace;
  consult.min_observation_confidence = o.advise.min_observation_confidence;
  const advise::ObservationSource* source = nullptr;
  if (in.kinematics != nullptr) {
    r.observations = advise::VideoObservations::Measure(o.observations, *in.kinematics, in.history);
    r.observations->WithholdResting(in.withheld_metrics);
    consult.automatic_faults =
        SuggestedFaults(r.kb, *r.observations, o.advise.min_observation_confidence);
    source = &*r.observations;
  }
  if (file_observations) source = &*file_observations;
  r.consultation =
      advise::Consult(r.kb, consult, answers ? &*answers : nullptr, source, in.terminal);
  if (in.terminal == nullptr) {
    r.consultation.deciding = advise::DecidingQuestions(
        r.kb, consult, answers ? &*answers : nullptr, source, r.consultation);
  }
  return r;
}

void WriteAdviceFolder(const fs::path& folder, const AdviceResult& r, const std::string& run_yaml,
                       ManifestInputs inputs) {
  StageWriter writer(folder, Stage::kAdvise);
  WriteFileAtomically(writer.path() / "transcript.txt",
                      advise::RenderTranscript(r.kb, r.consultation));
  WriteFileAtomically(writer.path() / "advice.json",
                      advise::AdviceJson(r.kb, r.consultation).dump(2) + "\n");
  if (r.observations) {
    WriteFileAtomically(writer.path() / "observations.json",
                        r.observations->ToJson().dump(2) + "\n");
  }
  WriteFileAtomically(writer.path() / "run.yaml", run_yaml);
  writer.Commit(inputs);
}

}  // namespace divelab::pipeline
