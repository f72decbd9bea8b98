// Parameter estimation (thesis appendix C):
//  (a) the five segment masses from the flight phase: the CG they imply must
//      fall freely at g, they must add up to the body mass, and each stays in a
//      range around its table value (constrained linear least squares);
//  (b) the board's stiffness and effective mass from board contact: the
//      contact force written from the diver's side, sum m_i (a_i + g), and
//      from the board's side, -(m_b a_b + k y_b), must agree (least squares).
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "core/body.h"

namespace divelab::kinematics {

struct EstimationOptions {
  /// Estimate segment masses from the flight phase.
  bool segment_masses = true;
  /// Each mass may move this fraction away from its table value.
  double mass_bound_fraction = 0.25;
  /// Also require the horizontal CG to move at constant velocity in flight.
  bool use_horizontal = true;
  /// Use the estimated masses (not the table's) for the CG and everything after.
  bool apply_segment_masses = false;
  /// Estimate board stiffness and mass (needs board_tip_y_m in the input).
  bool board = true;
  /// Contact samples left out at touchdown and take-off, where the force jumps.
  int board_edge_frames = 2;
  /// The board the video shows is said to differ from the configured one
  /// when its stiffness at the toes is off by more than this fraction and
  /// by more than twice its sd.
  double board_mismatch_fraction = 0.05;
  void Check() const;  // key: estimation.*
};

struct SegmentMassEstimate {
  bool valid = false;
  std::string message;
  int samples = 0;
  std::array<double, kBodySegmentCount> table_kg{}, estimated_kg{}, lower_kg{}, upper_kg{};
  std::array<bool, kBodySegmentCount> at_bound{};
  /// RMS misfit of the free-fall condition (m) with the table and the estimated masses.
  double rms_table_m = 0, rms_estimated_m = 0;
};

/// `y[i][k]`, `x[i][k]`: model segment i's centre of mass at sample k (raw,
/// unsmoothed positions are fine: the fit itself averages). Uses samples
/// first..last; NaN samples are skipped.
SegmentMassEstimate EstimateSegmentMasses(
    const EstimationOptions& options, const std::array<double, kBodySegmentCount>& table_kg,
    const std::vector<double>& time_s, const std::array<std::vector<double>, kBodySegmentCount>& y,
    const std::array<std::vector<double>, kBodySegmentCount>& x, int first, int last);

struct BoardEstimate {
  bool valid = false;
  std::string message;
  int samples = 0;
  double stiffness_n_per_m = 0, effective_mass_kg = 0;
  double rms_force_residual_n = 0, mean_contact_force_n = 0;
  /// The stiffness's sd (N/m; NaN where the estimate has none).
  double stiffness_sd_n_per_m = std::numeric_limits<double>::quiet_NaN();
  /// The configured board's stiffness at the contact point (0: none given),
  /// and whether the estimate differs from it (estimation.board_mismatch_fraction).
  double configured_stiffness_n_per_m = 0;
  bool differs_from_configured = false;
  /// The coach's sentence when it differs (empty otherwise).
  std::string mismatch;
};

/// `segment_ay[i][k]`: smoothed vertical accelerations; `board_y`, `board_ay`:
/// board tip displacement from rest and acceleration over the samples; uses
/// samples first..last.
BoardEstimate EstimateBoard(const std::array<double, kBodySegmentCount>& masses_kg,
                            const std::array<std::vector<double>, kBodySegmentCount>& segment_ay,
                            const std::vector<double>& board_y, const std::vector<double>& board_ay,
                            int first, int last);

}  // namespace divelab::kinematics
