// The kinematics stage: landmark track -> smoothed segment and CG kinematics,
// joint angles, dive phases, flight fit, movement patterns and parameter estimates.
#pragma once

#include <array>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/body.h"
#include "core/config.h"
#include "core/dive_code.h"
#include "kinematics/angles.h"
#include "kinematics/body_model_fit.h"
#include "kinematics/estimation.h"
#include "kinematics/flight.h"
#include "kinematics/landmark_quality.h"
#include "kinematics/landmark_track.h"
#include "kinematics/options.h"
#include "kinematics/phases.h"
#include "kinematics/rotation.h"
#include "kinematics/segment_model.h"
#include "kinematics/smoothing.h"

namespace divelab::kinematics {

/// The four movement patterns: relative accelerations between adjacent model
/// segments in the inertial frame (thesis section 2.4, appendix F).
enum class MovementPattern { kArmSwing, kHip, kKnee, kAnkle };
inline constexpr int kMovementPatternCount = 4;
std::string_view MovementPatternName(MovementPattern p);

struct VerticalKinematics {
  std::vector<double> y_m, vy_m_per_s, ay_m_per_s2;
};

/// The body's shape in the air, from its joint angles.
struct AerialPosition {
  std::string name;  // "straight", "pike", "tuck" or "unclear"
  /// Medians over the fifth of the flight frames with the most bent hips
  /// (the position held), and the 10th percentile of the knee angle in flight.
  double min_hip_deg = 0, knee_at_min_hip_deg = 0, min_knee_deg = 0;
  int samples = 0;
};

/// Where the body first reached the water.
struct Entry {
  bool valid = false;
  bool predicted = false;  // extrapolated from the flight (the water line or the body not in view)
  /// Predicted too far past the last pose (flight.max_entry_prediction_s):
  /// the time only, no distance, point or body angle.
  bool body_unknown = false;
  double time_s = 0;
  double distance_m = 0;  // x of the first body point in the water (0 = the tip at rest)
  /// Its sd (m): measured, a landmark's uncertainty spread along the point's
  /// path (a hand going in at a slant meets the water further along it for a
  /// small error in height); predicted, the flight fit's x at the entry.
  double distance_sd_m = 0;
  std::string point;          // the landmark that reached the water first
  double water_y_m = 0;       // the water surface (m; -board.height_above_water_m)
  double body_angle_deg = 0;  // somersault angle at that moment
  double cg_vx_m_per_s = 0, cg_vy_m_per_s = 0;
};

/// A dry-land jump's height, two ways (dive.surface: floor). With a scale
/// from the stature or a known length they are independent, so their
/// agreement checks the scale; with the scale from the flight's fall they
/// agree by construction and the flight time checks only the time base.
struct FloorJump {
  bool valid = false;
  /// The take-off's sd (s) where the CG's fall placed it (see
  /// kinematics.cc, TakeoffFromTheFall); 0 when it did not.
  double takeoff_sd_s = 0;
  /// The same for the landing.
  double landing_sd_s = 0;
  /// Landing minus take-off (s) and its sd.
  double flight_time_s = 0, flight_time_sd_s = 0;
  /// The CG's rise from take-off to the apex, from the flight parabola.
  double rise_m = 0, rise_sd_m = 0;
  /// g T^2 / 8: the rise if the CG came down to its take-off height.
  double flight_time_rise_m = 0, flight_time_rise_sd_m = 0;
  /// The CG's height at the landing minus at the take-off (m; the toes on
  /// the floor at both): a body landing more bent has its CG lower, and
  /// g T^2 / 8 then overstates the rise.
  double landing_offset_m = 0, landing_offset_sd_m = 0;
  /// The flight time's rise allowing for it: the take-off velocity that
  /// comes down landing_offset_m above the take-off height after T,
  /// v = (offset + g T^2 / 2) / T, gives v^2 / 2g.
  double corrected_flight_time_rise_m = 0, corrected_flight_time_rise_sd_m = 0;
  /// The parabola's and the corrected flight time's rises within twice
  /// their combined sd.
  bool agree = true;
};

struct Kinematics {
  std::string source;
  std::vector<double> time_s;
  std::vector<long> frame;
  /// Smoothed landmark positions (m; NaN in lost frames), for the observations and reports.
  std::array<std::vector<double>, kLandmarkCount> landmark_x_m, landmark_y_m;
  /// Per sample: the CG's confidence (0..1) and whether the pose was lost.
  std::vector<double> cg_confidence;
  std::vector<uint8_t> pose_lost;
  /// Per landmark: samples taken from the other side, and outliers removed.
  std::array<long, kLandmarkCount> substituted_samples{}, outlier_samples{};
  long lost_frames = 0;
  /// Frames before take-off whose legs the pose model read pointing up (set aside).
  long misread_leg_frames = 0;
  /// Flight frames whose pose jumped from its neighbours' (set aside, counted as lost).
  long misread_flight_frames = 0;
  /// Under the body model: the fitted body's proportions against an average
  /// adult's, and what they do to the inertia (its ratio is also in rotation).
  ProportionCheck proportions;
  bool near_right = true;
  std::array<VerticalKinematics, kBodySegmentCount> segments;
  VerticalKinematics cg_y;
  std::vector<double> cg_x_m, cg_vx_m_per_s, cg_ax_m_per_s2;
  /// The contact point with the board: the mean of the two toes (smoothed).
  VerticalKinematics toe_y;
  /// CG from the unsmoothed landmarks (NaN where a landmark is missing;
  /// from the silhouette where the pose was lost and it was measured).
  std::vector<double> raw_cg_x_m, raw_cg_y_m;
  /// Frames whose raw CG came from the diver's silhouette; per sample, the
  /// sd of that CG (m, each axis; NaN elsewhere); the largest of them; and
  /// the pose CG's own scatter, against which the flight fit weighs them.
  std::vector<long> silhouette_frames;
  std::vector<uint8_t> cg_from_silhouette;
  std::vector<double> silhouette_sd_m;
  double silhouette_cg_sd_m = 0, silhouette_pose_sd_m = 0;
  JointAngles angles;
  /// [pattern][sample], m/s^2.
  std::array<std::vector<double>, kMovementPatternCount> movement_patterns;
  /// The same from each of the body model's jackknife refits (empty without
  /// the body model): what the patterns' uncertainty does to what rests on
  /// them (the timing's gain).
  std::vector<std::array<std::vector<double>, kMovementPatternCount>> movement_pattern_jackknife;
  /// Smoothed board tip (empty when not tracked).
  std::vector<double> board_tip_y_m;
  DivePhases phases;
  FlightFit flight;
  /// The hurdle flight's parabola, evaluated at touchdown (y0, vy0 are the
  /// CG's height and vertical velocity at touchdown); invalid without a hurdle in view.
  FlightFit hurdle;
  Entry entry;
  /// On the floor: the jump's height from the parabola and the flight time.
  FloorJump jump;
  RotationResult rotation;
  AerialPosition aerial;
  std::optional<DiveCode> dive;
  SegmentMassEstimate segment_masses;
  BoardEstimate board;
  std::array<double, kBodySegmentCount> masses_used_kg{};
  int facing_sign = 1;
  std::string anthropometric_table;
  /// The body-model fit, when the landmarks went through it (converged or
  /// not; last < first when they did not).
  BodyModelFit body_model;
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
/// rotation.json, parameters.json and run.yaml into `dir`, each atomically.
void WriteKinematicsOutputs(const std::filesystem::path& dir, const Kinematics& result,
                            const std::string& effective_config_yaml);

/// Reads what WriteKinematicsOutputs wrote (numbers to their 9 significant
/// digits); errors name the file and the field.
Kinematics ReadKinematicsOutputs(const std::filesystem::path& dir);

}  // namespace divelab::kinematics
