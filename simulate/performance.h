// A performance as the simulator needs it: the segments' masses, their
// observed vertical motion (for initial conditions) and the movement patterns
// (relative accelerations between adjacent segments), from the kinematics stage.
#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "core/config.h"
#include "kinematics/kinematics.h"

namespace divelab::simulate {

struct Performance {
  std::string source;
  std::vector<std::string> segment_names;  // top to bottom; the last one stands on the board
  std::vector<std::string> pattern_names;  // one fewer than segments
  std::vector<double> masses_kg;
  std::vector<double> time_s;
  /// [segment][sample]: observed vertical position (m) and velocity (m/s).
  std::vector<std::vector<double>> y_m, vy_m_per_s;
  /// [pattern][sample]: relative acceleration segment j minus segment j+1 (m/s^2).
  std::vector<std::vector<double>> patterns;
  double hurdle_start_s = 0, touchdown_s = 0, takeoff_s = 0;
  /// A standing take-off (back and inward dives): no hurdle and no touchdown;
  /// `touchdown_s` is then the start of the final press, where the simulation
  /// starts on the loaded board at `board_y_at_start_m` (NaN: the static
  /// deflection under the diver) moving with the feet.
  bool standing = false;
  double board_y_at_start_m = std::numeric_limits<double>::quiet_NaN();
  /// Height of the lowest segment's centre of mass above the contact point
  /// (the toes) while on the board. The thesis keeps it constant (the observed
  /// value at touchdown, `feet_height_m`); when the toes are tracked it is the
  /// measured series below, so the body rising over the toes (heel drop, then
  /// plantarflexion) drives the board too. Empty series: constant.
  double feet_height_m = 0;
  std::vector<double> feet_over_toes_m, feet_over_toes_vy_m_per_s, feet_over_toes_ay_m_per_s2;

  size_t segments() const { return masses_kg.size(); }
  double total_mass_kg() const;
  /// Observed position and velocity of every segment at time t (linear
  /// interpolation), written into the two arrays of segments() values.
  void StateAt(double t, double* positions, double* velocities) const;
  /// Checks sizes and values; throws divelab::Error naming what is wrong.
  void Check() const;
};

/// From the kinematics stage's result in memory. Only the stretch around the
/// board contact where every series is known is kept (a pose lost in the
/// somersault leaves gaps the simulator does not need); a gap inside the
/// contact is an error.
Performance PerformanceFromKinematics(const kinematics::Kinematics& k);
/// From a `divelab kinematics` output folder (kinematics.csv, events.json, parameters.json).
Performance LoadPerformance(const std::filesystem::path& kinematics_dir);

/// What a bare movement-pattern file lacks: the state at touchdown (config
/// section `performance`). Masses default to the file's comment line.
struct PatternFileState {
  std::vector<double> masses_kg;             // empty: from the file
  std::vector<double> touchdown_y_m;         // segment centres of mass at touchdown
  std::vector<double> touchdown_vy_m_per_s;  // and their velocities
  double feet_height_m = 0.05;               // feet centre of mass above the toes
  void Check(size_t segments) const;         // key: performance.*
  void CheckRanges() const;                  // each value's plausible range
};
PatternFileState ReadPatternFileState(const ConfigSection& root);

/// From a movement_patterns.csv (as `divelab kinematics` writes it, or made
/// elsewhere: time_s, phase, one column per pattern). Touchdown and take-off
/// are the first and last rows of phase "contact"; the segments' relative
/// motion before and after touchdown is the patterns integrated from the
/// touchdown state (trapezoidal rule).
Performance LoadPerformanceFromPatterns(const std::filesystem::path& csv,
                                        const PatternFileState& state);

}  // namespace divelab::simulate
