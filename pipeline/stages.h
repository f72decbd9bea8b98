// Each stage as a function of the options and its inputs, and the writer of
// its folder. Analyze() runs them in order; the subcommands (divelab
// calibrate, digitize, kinematics, simulate, optimise, advise) call the same
// functions on files a user gives.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "advise/consultation.h"
#include "advise/knowledge_base.h"
#include "advise/observations.h"
#include "capture/calibration.h"
#include "core/landmark_track.h"
#include "core/progress.h"
#include "digitize/pose.h"
#include "digitize/tracking.h"
#include "kinematics/kinematics.h"
#include "pipeline/options.h"
#include "simulate/diver_board.h"
#include "simulate/optimise.h"
#include "simulate/performance.h"

namespace divelab::pipeline {

/// Inputs of a stage folder's manifest: role -> SHA-256.
using ManifestInputs = std::map<std::string, std::string>;

// ---- calibrate -------------------------------------------------------------

/// The calibration: read from `calibration_json` when given, else measured
/// from the video's AprilTags (the config's calibration section must list them).
capture::CalibrationResult RunCalibration(
    const PipelineOptions& options, const std::filesystem::path& video,
    const std::optional<std::filesystem::path>& calibration_json);
/// calibration.json (a copy of the given file, byte for byte, when there was
/// one), run.yaml, manifest.json.
void WriteCalibrationFolder(const std::filesystem::path& folder,
                            const capture::CalibrationResult& calibration,
                            const std::optional<std::filesystem::path>& calibration_json,
                            const std::string& run_yaml, ManifestInputs inputs);

// ---- digitize --------------------------------------------------------------

struct DigitizeResult {
  LandmarkTrack track;
  digitize::PoseReport pose;              // the BlazePose backend's report
  digitize::TrackingReport tracking;      // the clean-up's (swaps, filled gaps)
  digitize::SilhouetteReport silhouette;  // the frames the silhouette served
  std::vector<std::string> warnings;
};

/// The silhouette fallback (digitize.silhouette) on a track in metres:
/// the lost frames' silhouette centroids and the seen frames' beside them.
void MeasureSilhouettes(const PipelineOptions& options, const std::filesystem::path& video,
                        const capture::CalibrationResult& calibration, DigitizeResult& result);

/// Landmarks from the video with the configured backend, the board tip's
/// track attached from the calibration, cleaned up over time.
DigitizeResult RunDigitize(const PipelineOptions& options, const std::filesystem::path& video,
                           const capture::CalibrationResult* calibration, ProgressSink* progress);
/// landmarks.csv, digitize.json, overlay.mp4 (digitize.overlay), run.yaml, manifest.json.
void WriteLandmarksFolder(const std::filesystem::path& folder, const DigitizeResult& result,
                          const PipelineOptions& options, const std::filesystem::path& video,
                          const std::string& run_yaml, ManifestInputs inputs);

/// The landmark track with the calibration's board-tip track attached (the
/// phases come from the board when it is tracked).
void AttachBoardTip(const capture::CalibrationResult& calibration, LandmarkTrack& track);

// ---- kinematics --------------------------------------------------------------

/// kinematics.csv and the rest of WriteKinematicsOutputs, manifest.json.
void WriteKinematicsFolder(const std::filesystem::path& folder, const kinematics::Kinematics& k,
                           const std::string& effective_config_yaml, ManifestInputs inputs);

// ---- simulate / optimise ---------------------------------------------------------

struct SimulationResult {
  simulate::Performance performance;
  simulate::TakeoffState state;
  simulate::Trajectory trajectory;
};
/// The diver on the board from the observed contact (or, `hurdle`, from the
/// hurdle flight), the movement patterns as executed.
SimulationResult RunSimulation(const PipelineOptions& options, const simulate::Performance& perf,
                               bool hurdle = false);
void WriteSimulationFolder(const std::filesystem::path& folder, const SimulationResult& result,
                           const PipelineOptions& options, const std::string& effective_config_yaml,
                           ManifestInputs inputs);
void WriteOptimisationFolder(const std::filesystem::path& folder,
                             const simulate::OptimisationResult& result,
                             const simulate::Performance& perf,
                             const std::string& effective_config_yaml, ManifestInputs inputs);

// ---- advise ----------------------------------------------------------------------

struct AdviceInputs {
  /// The dive measured (null: answers come from the files and the terminal only).
  const kinematics::Kinematics* kinematics = nullptr;
  /// The diver's earlier dives (an athlete is named), for the questions
  /// relative to the diver's usual performance.
  const advise::DiverHistory* history = nullptr;
  std::optional<std::filesystem::path> answers;
  /// A hand-written observations file (divelab advise --observations).
  std::optional<std::filesystem::path> observations_file;
  std::optional<std::filesystem::path> knowledge_base;  // --kb
  const advise::TerminalIo* terminal = nullptr;
  std::string first_fault;
  bool unknown_ok = true;  // headless: missing answers are unknown (open questions)
  bool trace = false;
  /// The summary.json numbers withheld as implausible: the video's answers
  /// that rest on them are not given (their questions stay open).
  std::vector<std::string> withheld_metrics;
};
struct AdviceResult {
  advise::KnowledgeBase kb;
  std::optional<advise::VideoObservations> observations;
  advise::ConsultationResult consultation;
};
/// The knowledge base (checked by lint), the video's observations, the
/// faults the video shows, and the consultation.
AdviceResult RunAdvice(const PipelineOptions& options, const AdviceInputs& inputs);
/// The fault modules the video suggests, each with the fact of the entry
/// that shows it (close: the entry is near the board, short: the rotation
/// is incomplete, ...), in the order they are taken up: close first.
const std::vector<std::pair<std::string, std::string>>& EntryFaultSigns();
/// transcript.txt, advice.json, observations.json (when measured), run.yaml, manifest.json.
void WriteAdviceFolder(const std::filesystem::path& folder, const AdviceResult& result,
                       const std::string& run_yaml, ManifestInputs inputs);

/// The knowledge base in `dir`, which must pass `divelab kb lint` (a config error otherwise).
advise::KnowledgeBase LoadCheckedKnowledgeBase(const std::filesystem::path& dir);

}  // namespace divelab::pipeline
