// Synthetic landmark trajectories of a springboard jump with known ground truth.
//
// The body's shape follows smooth joint-angle profiles (hurdle, arm swing,
// board contact, take-off, flight). Its position is set by physics:
//  * airborne (hurdle flight, flight) the CG falls freely at g;
//  * on the board the toes ride the board tip, a lumped mass-spring board:
//    (M + m_b) y_b'' = -k y_b - M (o'' + g), o = CG height above the toes;
//  * touchdown: the (light) board takes up the toes' velocity, as the thesis's
//    reduced contact mass does; take-off: the contact force falls to zero.
// Used by the tests (known events, masses, board) and to make the demo example.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/body.h"
#include "core/config.h"
#include "kinematics/landmark_track.h"
#include "kinematics/segment_model.h"

namespace divelab::synth {

/// The body's shape after take-off.
enum class FlightPosition {
  kHold,    // the jump's own joint profiles (the bundled example)
  kLayout,  // straight
  kPike,    // bent at the hips, legs straight, arms reaching along the legs
  kTuck,    // knees to the chest, hands on the shins
};

struct LandmarkDiveOptions {
  double body_mass_kg = 70.0;
  double height_m = 1.75;
  /// True masses of the five model segments as fractions of body mass
  /// (default: Dempster's, thesis Table 2-1).
  std::array<double, kBodySegmentCount> mass_fractions = {0.100, 0.578, 0.200, 0.093, 0.029};
  /// A body built unlike the average (config athlete.proportions): the legs'
  /// (thigh and shank), the trunk's and the arms' lengths times these, at the
  /// same height_m (what a coach would be told). Real bodies depart from the
  /// average by about 5 %.
  double leg_length_factor = 1.0, trunk_length_factor = 1.0, arm_length_factor = 1.0;
  /// Hurdle flight before touchdown (s) and the CG's vertical velocity at touchdown.
  double hurdle_s = 0.40;
  double touchdown_vy_m_per_s = -3.6;
  double hurdle_vx_m_per_s = 0.3;
  /// Flight recorded after take-off (s).
  double flight_s = 0.45;
  double board_stiffness_n_per_m = 7000.0;
  double board_mass_kg = 13.75;
  double sample_rate_hz = 100.0;
  double start_time_s = 0.0;
  /// Uniform random jitter of the sample times (s), for unequal time steps.
  double time_jitter_s = 0.0;
  double landmark_noise_sd_m = 0.0;
  double board_noise_sd_m = 0.0;
  uint64_t seed = 1;
  bool track_board_tip = true;
  /// Flight: the position taken after take-off, when it is reached (s after
  /// take-off), when the opening for the entry starts (s, 0: never), whether
  /// the entry is head first (arms overhead) or feet first (arms down), and
  /// the angular momentum about the CG at take-off (kg m^2/s, positive = a
  /// forward somersault). In flight the body turns so that the angular
  /// momentum stays constant while its shape changes.
  FlightPosition flight_position = FlightPosition::kHold;
  double position_reached_s = 0.18;
  double kickout_s = 0.0;
  bool head_first = false;
  double takeoff_angular_momentum_kg_m2_per_s = 0.0;
  /// A standing take-off (motion.takeoff: standing): the diver stands still
  /// on the loaded board for stand_s, then presses (arms up, a knee dip,
  /// arms through and up) into the take-off; no hurdle.
  bool standing = false;
  double stand_s = 0.4;
  /// Facing the board (motion.facing: board; back and inward dives): the
  /// mirror image of the motion, the toes contact_x_m from the tip (negative:
  /// on the board, so the heels can hang over its end).
  bool faces_board = false;
  double contact_x_m = 0.0;
  /// The whole body leans this far about the toes over the recoil (deg,
  /// toward the way the diver faces): what carries a dive out from the board.
  double takeoff_lean_deg = 0.0;
  /// The feet's motion relative to the rest of the body runs this much
  /// later (s; negative: earlier): a dive whose ankle extension is mistimed,
  /// whose best re-timing is known.
  double ankle_delay_s = 0.0;
  /// A dry-land jump (dive.surface: floor): no board, a standing start on a
  /// rigid floor at y = 0 (the contact force is M (a_CG + g); take-off where
  /// it reaches zero), and the recording ends landing_s after the toes come
  /// back down to the floor, the knees and hips absorbing the landing.
  bool floor = false;
  /// A squat jump (motion.jump: squat): the diver holds the bottom of the
  /// dip for stand_s and pushes from there, with no countermovement; else
  /// (countermovement) the standing press's dip. Floor only.
  bool squat_jump = false;
  double landing_s = 0.6;
  void Check() const;  // keys: athlete.*, motion.*, board.*, camera.*, noise.*
};

/// Reads the options (sections athlete, motion, board, camera, noise, output).
LandmarkDiveOptions ReadLandmarkDiveOptions(const ConfigSection& root);

struct LandmarkDiveTruth {
  /// touchdown_s is the start of the press for a standing take-off.
  double touchdown_s = 0, max_depression_s = 0, takeoff_s = 0;
  bool standing = false;
  /// A dry-land jump: the toes' return to the floor (s) and the CG's height
  /// then (m; below the take-off's when the diver lands with the feet
  /// flexed, above it when the legs are tucked); NaN on a board.
  bool floor = false;
  double landing_s = std::numeric_limits<double>::quiet_NaN();
  double landing_cg_y_m = std::numeric_limits<double>::quiet_NaN();
  std::array<double, kBodySegmentCount> segment_mass_kg{};
  double apex_height_m = 0, takeoff_cg_y_m = 0, takeoff_cg_vy_m_per_s = 0;
  double peak_contact_force_n = 0, min_contact_force_n = 0;
  // Per sample:
  std::vector<double> cg_x_m, cg_y_m, cg_vy_m_per_s, cg_ay_m_per_s2, board_y_m, board_ay_m_per_s2;
  std::vector<std::string> phase;
  std::vector<double> trunk_angle_deg;  // from vertical, positive leaning toward +x
};

struct LandmarkDive {
  kinematics::LandmarkTrack track;
  LandmarkDiveTruth truth;
};

/// Angular momentum about the CG of a planar body given by its landmarks and
/// their velocities (kg m^2/s, positive = clockwise in the x-right, y-up view,
/// i.e. a forward somersault toward +x): segment masses at their centres of
/// mass plus each segment as a thin rod about its own centre (m L^2 / 12).
double AngularMomentum(const kinematics::SegmentModel& model,
                       const std::array<Eigen::Vector2d, kLandmarkCount>& position,
                       const std::array<Eigen::Vector2d, kLandmarkCount>& velocity);

/// The body model with the options' true segment masses (Dempster's
/// within-segment distribution).
kinematics::SegmentModel TrueSegmentModel(const LandmarkDiveOptions& options);

/// Generates the dive. Deterministic for given options (seeded noise).
LandmarkDive MakeLandmarkDive(const LandmarkDiveOptions& options);

/// truth.json's numbers of the motion (events, segment masses, take-off,
/// apex): the one writer of the generator's truth, which a rendered scene
/// extends with what the camera saw.
nlohmann::ordered_json TruthJson(const LandmarkDiveTruth& truth);

/// Writes landmarks.csv, truth.json and run.yaml into `dir` (atomically).
void WriteLandmarkDive(const std::filesystem::path& dir, const LandmarkDive& dive,
                       const std::string& effective_config_yaml);

}  // namespace divelab::synth
