// Every option of a divelab run, nested by stage, read from one config file by
// one reader: the structs' own defaults are the only defaults (the COLMAP
// controller's option tree is the model).
#pragma once

#include <filesystem>
#include <string>

#include "advise/observations.h"
#include "advise/options.h"
#include "capture/calibration.h"
#include "capture/video_source.h"
#include "core/config.h"
#include "digitize/import.h"
#include "digitize/markers.h"
#include "digitize/pose.h"
#include "digitize/silhouette.h"
#include "digitize/tracking.h"
#include "kinematics/kinematics.h"
#include "pipeline/athlete_store.h"
#include "pipeline/practice.h"
#include "simulate/options.h"
#include "simulate/performance.h"

namespace divelab::pipeline {

/// How landmarks are made from the video (config section `digitize`).
struct DigitizeOptions {
  /// markers (coloured markers on the body) | blazepose (markerless).
  std::string backend = "blazepose";
  digitize::PoseOptions pose;
  digitize::MarkerOptions markers;
  digitize::TrackingOptions tracking;
  digitize::SilhouetteOptions silhouette;
  /// Write overlay.mp4 (the video with the landmarks drawn) beside landmarks.csv.
  bool overlay = true;
};

/// The whole configuration.
struct PipelineOptions {
  capture::VideoOptions video;
  capture::CalibrationOptions calibration;
  DigitizeOptions digitize;
  digitize::ImportOptions import;
  kinematics::KinematicsOptions kinematics;
  simulate::SimulateConfig simulate;
  simulate::PatternFileState pattern_file;
  advise::AdviseOptions advise;
  advise::ObservationOptions observations;
  HistoryOptions history;
  /// `divelab practice`: the scan of a long recording and its clips.
  PracticeOptions practice;
  /// The config file's folder: relative paths in it are taken from there.
  std::filesystem::path config_dir;
};

/// Reads every section of `root` (see configs/default.yaml) and validates it.
/// Derived defaults: without phases.board_takeoff_lift_m the take-off lift is
/// m_b g / k of the configured board at its contact point.
PipelineOptions ReadPipelineOptions(const ConfigSection& root,
                                    const std::filesystem::path& config_dir);

/// Loads `path` ("" = every default) and reads it with ReadPipelineOptions;
/// errors carry the file and line of the key; unknown keys are errors.
/// `config` keeps the file for its effective YAML (run.yaml).
PipelineOptions LoadPipelineOptions(const std::string& path, std::unique_ptr<Config>* config);
/// The same, with keys set over the file's (`analyze --set`, a batch manifest's columns).
PipelineOptions LoadPipelineOptions(const std::string& path,
                                    const std::vector<ConfigOverride>& overrides,
                                    std::unique_ptr<Config>* config);

}  // namespace divelab::pipeline
