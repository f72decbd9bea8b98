// One dive video in, every stage's result out: the controller that runs
// calibrate -> digitize -> kinematics -> simulate -> optimise -> advise in
// order, writes each stage's folder (with its manifest) into the analysis
// folder, and can resume from a stage or stop after one. It owns no stage's
// logic, only the order, the artifacts and the resumption.
#pragma once

#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "advise/consultation.h"
#include "advise/knowledge_base.h"
#include "advise/observations.h"
#include "capture/calibration.h"
#include "core/dive_summary.h"
#include "core/landmark_track.h"
#include "core/progress.h"
#include "digitize/pose.h"
#include "digitize/tracking.h"
#include "kinematics/kinematics.h"
#include "pipeline/options.h"
#include "pipeline/stage.h"
#include "simulate/diver_board.h"
#include "simulate/optimise.h"

namespace divelab::pipeline {

/// What an analysis works on.
struct AnalysisInputs {
  std::filesystem::path video;
  /// A calibration.json made earlier (`divelab calibrate`); otherwise the
  /// video is calibrated from the config's calibration targets.
  std::optional<std::filesystem::path> calibration_json;
  /// No calibration at all: landmarks in pixels; the stages after digitize
  /// need metres and are not run.
  bool pixels_only = false;
  /// An answers file for the questions the video cannot answer.
  std::optional<std::filesystem::path> answers;
  /// The analysis folder; empty: nothing is written (and nothing can be reused).
  std::filesystem::path out_dir;
  /// The effective configuration, written as run.yaml beside every result.
  std::string effective_config_yaml;
  /// The batch session this analysis belongs to ("" alone): the history
  /// leaves out the session's other dives, so that the answers do not depend
  /// on which of them finished first.
  std::string session;
  /// Add this dive to the athlete store at the end (a batch records its
  /// dives itself, once the session is over).
  bool record_history = true;
};

/// How much of the analysis to run.
struct AnalysisControl {
  /// Stages before `from` are read from out_dir (checked against their
  /// manifests and the video); `from` and after are computed.
  Stage from = Stage::kCalibrate;
  /// The last stage run.
  Stage until = Stage::kAdvise;
  /// Run the timing optimisation (the slowest stage: seconds to a minute).
  bool optimise = true;
  /// Ask the questions the video cannot answer at a terminal (null: headless;
  /// they are then listed as open questions).
  const advise::TerminalIo* terminal = nullptr;
  /// --fault: the first fault module (empty: the video's suggestion).
  std::string first_fault;
};

/// What happened to one stage.
struct StageStatus {
  Stage stage;
  StageOutcome outcome = StageOutcome::kComputed;
  std::string detail;  // the stage's result, why it was skipped, the error of a failed stage
  double seconds = 0;
};

/// The simulated board contact, driven by the video's movement patterns,
/// against what the video shows and the patterns do not set (the thesis's
/// Fig. 2-22 check): the take-off velocity from the flight parabola, the
/// take-off time, the tracked board tip's maximum depression.
struct SimulationComparison {
  double takeoff_vy_error = std::numeric_limits<double>::quiet_NaN();  // relative
  double takeoff_time_error_s = std::numeric_limits<double>::quiet_NaN();
  double depression_error = std::numeric_limits<double>::quiet_NaN();  // NaN: tip not tracked
  bool reproduces = false;
  /// In plain words: how close it came, or what it missed and what is withheld.
  std::string sentence;
};
/// Every stage's result, by value.
struct Analysis {
  std::string video_sha256;
  std::optional<capture::CalibrationResult> calibration;
  std::optional<LandmarkTrack> landmarks;
  digitize::PoseReport pose_report;
  digitize::TrackingReport tracking_report;
  std::optional<kinematics::Kinematics> kinematics;
  std::optional<simulate::TakeoffState> simulation;
  std::optional<SimulationComparison> simulation_check;
  simulate::Trajectory trajectory;
  std::optional<simulate::OptimisationResult> optimisation;
  std::optional<advise::KnowledgeBase> knowledge_base;
  std::optional<advise::VideoObservations> observations;
  std::optional<advise::ConsultationResult> consultation;
  /// The earlier dives the history questions were answered against (an athlete named).
  std::optional<advise::DiverHistory> history;
  std::vector<StageStatus> stages;
  std::vector<std::string> warnings;
  /// The numbers outside what a diver can make (the metric catalogue's
  /// ranges), withheld from the summary, the report and the advice.
  std::vector<WithheldNumber> withheld;
  /// summary.json (see README, "Outputs").
  DiveSummary summary;
};

/// Runs the analysis. Throws divelab::Error for what stops it (bad input,
/// config, a missing model, an unwritable folder); a simulation or
/// optimisation that fails is reported in the analysis and the rest goes on.
/// Every folder it writes is complete or absent.
Analysis Analyze(const PipelineOptions& options, const AnalysisInputs& inputs,
                 const AnalysisControl& control, ProgressSink& progress);

/// The summary of an analysis (written as summary.json by Analyze).
DiveSummary Summarise(const PipelineOptions& options, const AnalysisInputs& inputs,
                      const Analysis& analysis);

SimulationComparison CompareSimulation(const simulate::ReproductionCheck& check,
                                       const simulate::TakeoffState& simulated,
                                       const kinematics::Kinematics& video);

/// What the catalogue's plausible ranges depend on, for this analysis.
DiverContext DiverOf(const PipelineOptions& options, const Analysis& analysis);

/// The board key of the configured board (the athlete store compares like with like).
std::string ConfiguredBoard(const PipelineOptions& options);

}  // namespace divelab::pipeline
