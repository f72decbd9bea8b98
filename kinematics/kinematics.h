// The kinematics stage: landmark track -> smoothed segment and CG kinematics,
// joint angles, dive phases, flight fit, movement patterns and parameter estimates.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "core/body.h"
#include "core/config.h"
#include "kinematics/angles.h"
#include "kinematics/estimation.h"
#include "kinematics/flight.h"
#include "kinematics/landmark_track.h"
#include "kinematics/phases.h"
#include "kinematics/segment_model.h"
#include "kinematics/smoothing.h"

namespace divelab::kinematics {

struct AthleteOptions {
  double body_mass_kg = 70.0;
  Sex sex = Sex::kMale;
  Facing facing = Facing::kAuto;
  void Check() const;  // key: athlete.*
};

struct InputOptions {
  /// Samples below this confidence are treated as missing.
  double min_confidence = 0.2;
  /// Longest run of missing samples of one landmark that may be bridged (s).
  double max_gap_s = 0.10;
  void Check() const;  // key: input.*
};

struct KinematicsOptions {
  AthleteOptions athlete;
  AnthropometricOptions anthropometrics;
  InputOptions input;
  SmoothingOptions smoothing;
  PhaseOptions phases;
  FlightOptions flight;
  EstimationOptions estimation;
  void Check() const;
};

/// Reads the options from the config sections athlete, anthropometrics, input,
/// smoothing, phases, flight and estimation, and validates them.
KinematicsOptions ReadKinematicsOptions(const ConfigSection& root);

/// The four movement patterns: relative accelerations between adjacent model
/// segments in the inertial frame (thesis section 2.4, appendix F).
enum class MovementPattern { kArmSwing, kHip, kKnee, kAnkle };
inline constexpr int kMovementPatternCount = 4;
std::string_view MovementPatternName(MovementPattern p);

struct VerticalKinematics {
  std::vector<double> y_m, vy_m_per_s, ay_m_per_s2;
};

struct Kinematics {
  std::string source;
  std::vector<double> time_s;
  std::vector<long> frame;
  std::array<VerticalKinematics, kBodySegmentCount> segments;
  VerticalKinematics cg_y;
  std::vector<double> cg_x_m, cg_vx_m_per_s, cg_ax_m_per_s2;
  /// The contact point with the board: the mean of the two toes (smoothed).
  VerticalKinematics toe_y;
  /// CG from the unsmoothed landmarks (NaN where a landmark is missing).
  std::vector<double> raw_cg_x_m, raw_cg_y_m;
  JointAngles angles;
  /// [pattern][sample], m/s^2.
  std::array<std::vector<double>, kMovementPatternCount> movement_patterns;
  /// Smoothed board tip (empty when not tracked).
  std::vector<double> board_tip_y_m;
  DivePhases phases;
  FlightFit flight;
  SegmentMassEstimate segment_masses;
  BoardEstimate board;
  std::array<double, kBodySegmentCount> masses_used_kg{};
  int facing_sign = 1;
  std::string anthropometric_table;
  /// Equivalent cut-off frequencies chosen for the landmark coordinates (Hz).
  double cutoff_min_hz = 0, cutoff_median_hz = 0, cutoff_max_hz = 0;
  std::vector<std::string> warnings;
};

/// Movement patterns from segment trajectories directly: each segment's vertical
/// position is smoothed (the stage's smoother) and differentiated; pattern j is
/// the acceleration of segment j minus that of segment j + 1.
std::vector<std::vector<double>> MovementPatternsFromSegments(
    const SmoothingOptions& smoothing, const std::vector<double>& time_s,
    const std::vector<std::vector<double>>& segment_y_m);

/// Runs the stage. Throws divelab::Error for input it cannot use (long gaps,
/// no board contact, ...), naming the landmark and the frames.
Kinematics ComputeKinematics(const KinematicsOptions& options, const LandmarkTrack& track);

/// Writes kinematics.csv, movement_patterns.csv, events.json, flight.json,
/// parameters.json and run.yaml into `dir`, each atomically.
void WriteKinematicsOutputs(const std::filesystem::path& dir, const Kinematics& result,
                            const std::string& effective_config_yaml);

}  // namespace divelab::kinematics
