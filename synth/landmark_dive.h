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
#include <string>
#include <vector>

#include "core/body.h"
#include "core/config.h"
#include "kinematics/landmark_track.h"

namespace divelab::synth {

struct LandmarkDiveOptions {
  double body_mass_kg = 70.0;
  double height_m = 1.75;
  /// True masses of the five model segments as fractions of body mass
  /// (default: Dempster's, thesis Table 2-1).
  std::array<double, kBodySegmentCount> mass_fractions = {0.100, 0.578, 0.200, 0.093, 0.029};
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
  void Check() const;  // keys: athlete.*, motion.*, board.*, camera.*, noise.*
};

/// Reads the options (sections athlete, motion, board, camera, noise, output).
LandmarkDiveOptions ReadLandmarkDiveOptions(const ConfigSection& root);

struct LandmarkDiveTruth {
  double touchdown_s = 0, max_depression_s = 0, takeoff_s = 0;
  std::array<double, kBodySegmentCount> segment_mass_kg{};
  double apex_height_m = 0, takeoff_cg_y_m = 0, takeoff_cg_vy_m_per_s = 0;
  double peak_contact_force_n = 0, min_contact_force_n = 0;
  // Per sample:
  std::vector<double> cg_x_m, cg_y_m, cg_vy_m_per_s, cg_ay_m_per_s2, board_y_m, board_ay_m_per_s2;
  std::vector<std::string> phase;
};

struct LandmarkDive {
  kinematics::LandmarkTrack track;
  LandmarkDiveTruth truth;
};

/// Generates the dive. Deterministic for given options (seeded noise).
LandmarkDive MakeLandmarkDive(const LandmarkDiveOptions& options);

/// Writes landmarks.csv, truth.json and run.yaml into `dir` (atomically).
void WriteLandmarkDive(const std::filesystem::path& dir, const LandmarkDive& dive,
                       const std::string& effective_config_yaml);

}  // namespace divelab::synth
