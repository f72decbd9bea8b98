// The body-model fit: the 16 landmarks of a whole clip explained by one
// planar articulated body, fitted to all frames at once.
//
// A pose model's landmarks jitter by centimetres from one frame to the next,
// each on its own; smoothing each coordinate separately passes that jitter on
// as accelerations of hundreds of m/s^2, and the movement patterns are made of
// accelerations. A body cannot do that: its points are tied together by
// segments of fixed length, and in the air its centre of mass falls at g. The
// fit uses both:
//  * unknowns: per frame the hip's position and the absolute angles of the 14
//    segments of the chain (head, trunk, and per side upper arm, forearm, hand,
//    thigh, shank, foot); per clip the 8 segment lengths, shared by both sides;
//  * the landmarks' residuals (m in the plane of the dive), weighted by their
//    confidence under a robust loss, so that misreads and left/right swaps
//    lose their pull;
//  * a smoothness prior on the third derivative (jerk) of every unknown, its
//    weight chosen by leave-a-block-out cross-validation (the pose model's
//    errors are correlated over neighbouring frames, so single left-out frames
//    would be predicted by their own error and under-smooth);
//  * segment lengths as a soft prior towards the clip's own robust medians
//    (a limb out of the plane looks shorter, so the fit may shorten it);
//  * joint ranges of divers as a smooth barrier outside the range;
//  * in flight, the centre of mass accelerating at (0, -g); in board contact,
//    the toes following the board's surface (when the tip is tracked).
// The physics priors are soft: their weights are standard deviations in config.
// Solved with Ceres (sparse normal Cholesky; the problem is banded in time).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/body.h"
#include "kinematics/segment_model.h"

namespace divelab::kinematics {

/// Options of the fit (config section smoothing.model).
struct BodyModelOptions {
  /// Robust loss scale (m): residuals beyond it count linearly (Huber).
  double loss_scale_m = 0.03;
  /// Candidate smoothness weights as equivalent cut-off frequencies (Hz);
  /// the cross-validation picks one. One value: no cross-validation.
  std::vector<double> cutoff_candidates_hz = {2.5, 3.5, 5.0, 7.0, 10.0};
  /// Leave-a-block-out cross-validation: blocks of this many frames, and the
  /// number of folds (every fold-th block is left out together).
  int cv_block_frames = 8;
  int cv_folds = 3;
  /// The movement patterns' uncertainty: a grouped jackknife, the clip's
  /// blocks dealt into this many groups and the fit (with its physics) made
  /// again with each group left out; 0 = none.
  int jackknife_groups = 4;
  /// Segment lengths: sd of the prior towards the clip's robust length, as a
  /// fraction of that length.
  double length_prior_sd_fraction = 0.05;
  /// Joint ranges (deg, flexion positive; the signs follow the facing): the
  /// hip from a closed pike to a little hyperextension, the knee from a full
  /// tuck to a few degrees past straight, the ankle from dorsiflexion to
  /// pointed toes, the elbow from bent to a little past straight.
  double hip_min_deg = -30, hip_max_deg = 170;
  double knee_min_deg = -10, knee_max_deg = 160;
  /// The ankle: 0 with the ankle-to-toe line at right angles to the shank,
  /// plantar flexion positive. A pose model's toe is the least sure point
  /// of the body; without a range the fit turns the foot up through the
  /// shank to meet a misread toe, and in contact, where the toes are held
  /// to the board, the ankle and knee follow the foot.
  double ankle_min_deg = -40, ankle_max_deg = 105;
  double elbow_min_deg = -10, elbow_max_deg = 160;
  /// Sd (deg) of the barrier beyond a joint's range.
  double joint_range_sd_deg = 3.0;
  /// Sd (deg) of the difference between a left and a right segment's angle:
  /// a diver's legs are together from the board to the water and the arms
  /// move nearly together, while the far side is the one the camera sees
  /// worst. Under a robust loss, so that a real difference (the hurdle's
  /// lifted knee) pays only linearly; 0 = no prior.
  double side_difference_sd_deg = 10.0;
  /// In flight, the sd (m/s^2) of the CG's acceleration about (0, -g); 0 = no prior.
  double flight_acceleration_sd_m_per_s2 = 0.5;
  /// In flight, the sd (kg m^2/s^2) of the rate of change of the angular
  /// momentum about the CG (a non-twisting dive keeps it constant); 0 = no prior.
  double flight_angular_momentum_rate_sd = 5.0;
  /// In board contact, the sd (m) of the toes about the board's surface; 0 = no prior.
  double contact_toe_sd_m = 0.02;
  /// In board contact, the sd (m/s^2) of the CG's vertical acceleration about
  /// what the board's force gives it, (-k y_b - m_b y_b'') / M - g, with the
  /// tracked tip y_b and the board's stiffness k and effective mass m_b at
  /// the contact point; 0 = no prior. The tip, measured to millimetres, gives
  /// the force's shape over the contact, which the landmarks cannot at the
  /// frame scale; k and m_b are fitted with the body (one pair per clip),
  /// since the board is only as right as its table.
  double contact_force_sd_m_per_s2 = 5.0;
  /// Sd of the fitted k and m_b about the configured board's, as a fraction.
  double contact_board_sd_fraction = 0.3;
  /// The fitted CG's height is known no better than this (m): a pose model's
  /// keypoints sit off the joint centres by amounts that change with the pose.
  /// On the person-drawn hurdles the CG reads 2.7 cm high with the arms
  /// overhead and the knee lifted and 0.5 cm low at the touchdown, about
  /// 1.5 cm either way. Replaces flight.cg_systematic_sd_m when larger.
  double cg_systematic_sd_m = 0.015;
  int max_iterations = 100;
  int threads = 2;
  /// Tests only (no config key): the solver checks every residual's
  /// derivatives against numeric differentiation and fails on a mismatch.
  bool check_gradients = false;
  void Check() const;  // keys: smoothing.model.*
};

/// What the fit is given besides the landmarks.
struct BodyModelPriors {
  double gravity_m_per_s2 = 9.81;
  /// +1 when the diver faces +x (the joint ranges' signs), -1 for -x.
  int facing_sign = 1;
  /// Which side faces the camera: the far side's angles start from the near side's.
  bool near_right = true;
  /// Samples [first, last] in flight (first > last: none).
  int flight_first = 0, flight_last = -1;
  /// Samples [first, last] in board contact, and the board surface's height
  /// under the toes per sample (NaN where unknown); first > last: none.
  int contact_first = 0, contact_last = -1;
  /// Samples [first, last] back on the floor after a dry-land jump's
  /// landing, where the toes are held to board_y_m too (first > last: none).
  int landed_first = 0, landed_last = -1;
  std::vector<double> board_y_m;
  /// The contact-force prior (none when empty): the tracked tip per sample
  /// in contact, position and acceleration (NaN where unknown), the
  /// configured board at the contact point and the body's mass.
  std::vector<double> contact_board_y_m, contact_board_ay_m_per_s2;
  double board_stiffness_n_per_m = 0, board_effective_mass_kg = 0, body_mass_kg = 0;
  /// The CG's weights over the 16 landmarks.
  LandmarkRow cg_weights = LandmarkRow::Zero();
  /// The analysis's inertia model, for the angular momentum in flight:
  /// each segment's CG weights, mass and radius of gyration (fraction of its
  /// length). No prior when `angular_momentum` is false (a twisting dive).
  bool angular_momentum = false;
  Eigen::Matrix<double, kSegmentCount, kLandmarkCount> segment_weights =
      Eigen::Matrix<double, kSegmentCount, kLandmarkCount>::Zero();
  std::array<double, kSegmentCount> segment_mass_kg{};
  std::array<double, kSegmentCount> radius_of_gyration{};
};

/// The fitted body.
struct BodyModelFit {
  bool converged = false;
  std::string message;
  /// Per landmark and sample: position, velocity, acceleration (m, m/s, m/s^2);
  /// NaN outside the frames fitted (before the first and after the last pose).
  std::array<std::vector<double>, kLandmarkCount> px, py, vx, vy, ax, ay;
  /// The segment lengths (m): head, trunk, upper arm, forearm, hand, thigh, shank, foot.
  std::array<double, 8> segment_length_m{};
  /// With the arms straight up, how far along the trunk the pose model reads
  /// the shoulder above the joint the arms hang from (m).
  double shoulder_reading_rise_m = 0;
  double cutoff_hz = 0;
  /// The cross-validation's scores (mean robust loss of the left-out
  /// landmarks, m^2) per candidate cut-off.
  std::vector<std::pair<double, double>> cv_scores;
  /// Root-mean-square landmark residual of the fit (m), over confident samples.
  double rms_residual_m = 0;
  int iterations = 0;
  int first = 0, last = -1;  // the samples fitted
  /// The flight's angular momentum was held constant (its prior acted):
  /// its spread over the flight then says nothing of its uncertainty.
  bool held_angular_momentum = false;
  /// The contact's CG acceleration was drawn toward the board's force, and
  /// the board fitted with it (stiffness N/m and effective mass kg at the
  /// contact point).
  bool held_contact_force = false;
  double board_stiffness_n_per_m = 0, board_effective_mass_kg = 0;
  /// Per jackknife group: the landmarks' vertical accelerations of the fit
  /// made without the group's blocks (m/s^2; as ay).
  std::vector<std::array<std::vector<double>, kLandmarkCount>> jackknife_ay;
  /// Per jackknife group, the board's stiffness fitted without it (N/m;
  /// empty unless held_contact_force).
  std::vector<double> jackknife_board_stiffness_n_per_m;
  /// Whether a fit was made (a default-constructed one has none).
  bool fitted() const { return last >= first; }
};

/// Fits the model. x, y: the prepared landmarks (NaN = missing); weight: their
/// confidence (0 = missing); lost: frames without a pose; start_x, start_y: a
/// first guess of every landmark (a per-landmark smoothing; NaN runs are
/// interpolated). Throws divelab::Error when fewer than 10 frames have a pose.
BodyModelFit FitBodyModel(const BodyModelOptions& options, const BodyModelPriors& priors,
                          const std::vector<double>& time_s,
                          const std::array<std::vector<double>, kLandmarkCount>& x,
                          const std::array<std::vector<double>, kLandmarkCount>& y,
                          const std::array<std::vector<double>, kLandmarkCount>& weight,
                          const std::vector<uint8_t>& lost,
                          const std::array<std::vector<double>, kLandmarkCount>& start_x,
                          const std::array<std::vector<double>, kLandmarkCount>& start_y);

}  // namespace divelab::kinematics
