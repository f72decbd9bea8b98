// Rotation in the plane of the dive: the somersault angle and rate, every
// segment's angular velocity, and the whole body's angular momentum about its
// CG. In the air the angular momentum cannot change (gravity acts through the
// CG), so its constancy through the flight is both a result (how much
// rotation the take-off produced) and a check of the digitising.
//
// Signs: angles from vertical-up and rotations are clockwise-positive in the
// plane with x toward the water, i.e. positive when the top of the body turns
// toward the water (forward and back somersaults); reverse and inward
// somersaults are negative.
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "core/body.h"
#include "kinematics/segment_model.h"

namespace divelab::kinematics {

/// How each segment's moment of inertia about its own centre of mass is taken.
enum class InertiaModel {
  kTable,  // m (rho L)^2 with the anthropometric table's radius of gyration rho
  kRods,   // thin rods, m L^2 / 12 (what divelab's synthetic divers are made of)
};

struct RotationOptions {
  InertiaModel inertia = InertiaModel::kTable;
  /// The inertia model's own uncertainty as a fraction of the moment of
  /// inertia (Dempster's and de Leva's radii of gyration differ by about
  /// this for one body), added in quadrature to the angular momentum's sd,
  /// with an absolute floor of kAngularMomentumFloor.
  double inertia_sd_fraction = 0.05;
  void Check() const;  // key: rotation.*
};

/// The angular momentum of a flight is known no better than this (kg m^2/s)
/// however little it rotates: a jump's landmarks turn a little.
inline constexpr double kAngularMomentumFloor_kg_m2_per_s = 0.1;

struct RotationResult {
  /// The body's somersault angle (s): the trunk line hip -> mid-shoulder
  /// from vertical-up, unwrapped over time (0 upright, 180 head down), and
  /// its rate; NaN where the pose is unknown.
  std::vector<double> somersault_deg, somersault_rate_deg_per_s;
  /// [segment][sample], degrees per second.
  std::array<std::vector<double>, kSegmentCount> segment_rate_deg_per_s;
  /// About the CG, kg m^2/s.
  std::vector<double> angular_momentum_kg_m2_per_s;
  /// The whole body's moment of inertia about its CG, kg m^2.
  std::vector<double> inertia_kg_m2;
  std::string inertia_model;
  /// Over the flight (take-off to entry or flight end, frames with a pose):
  /// the angular momentum's mean and standard deviation, the spread
  /// sd / |mean|, and the angular momentum at take-off (the first flight frames).
  int flight_samples = 0;
  double flight_mean_kg_m2_per_s = 0, flight_sd_kg_m2_per_s = 0, flight_spread = 0;
  /// The robust versions: median, 1.4826 x the median absolute deviation, and
  /// their ratio; the angular momentum of the dive is the median, its
  /// uncertainty the robust sd over the square root of the samples.
  double flight_median_kg_m2_per_s = 0, flight_robust_sd_kg_m2_per_s = 0;
  double flight_robust_spread = 0, median_sd_kg_m2_per_s = 0;
  /// The largest deviation from the mean in flight, relative to |mean|.
  double flight_max_deviation = 0;
  double takeoff_kg_m2_per_s = 0;
  /// Somersault angle turned between take-off and the end of the flight, and
  /// the mean rate over the flight.
  double flight_rotation_deg = 0, mean_flight_rate_deg_per_s = 0;
  /// The flight's moment of inertia about the CG over what the same body
  /// would have with an average adult's proportions (ProportionCheck; NaN
  /// when not judged).
  double proportion_inertia_ratio = std::numeric_limits<double>::quiet_NaN();
};

/// The body's proportions against an average adult's: a pose model's
/// keypoints are not the anatomical joint centres an inertia table assumes
/// (one model's hips sit low, its shoulders high), so its trunk, say, may
/// come out a fifth longer than the body's, and the moment of inertia and
/// the angular momentum with it. The data cannot tell that from a diver who
/// is built so; what can be said is how far the two lie apart.
struct ProportionCheck {
  /// The stature that fits the judged segments best (m), and each judged
  /// segment's length over that stature's average one, minus 1 (NaN for the
  /// head, hands and feet, whose keypoints differ from model to model).
  double stature_m = std::numeric_limits<double>::quiet_NaN();
  std::array<double, kSegmentCount> departure{};
  /// Median over the flight of the inertia about the CG over the inertia
  /// of the body rebuilt with the average proportions (the same segment
  /// directions, each judged segment at its average length).
  double inertia_ratio = std::numeric_limits<double>::quiet_NaN();
};

/// The proportion check over the flight samples `flight_from`..`flight_to`.
ProportionCheck CheckProportions(const SegmentModel& model,
                                 const std::array<double, kSegmentCount>& radius_of_gyration,
                                 const std::array<std::vector<double>, kLandmarkCount>& x,
                                 const std::array<std::vector<double>, kLandmarkCount>& y,
                                 int flight_from, int flight_to);

/// Somersault angle and rates from smoothed landmark positions and
/// velocities (NaN where unknown), angular momentum with the model's
/// segment masses. `flight_from`/`flight_to` delimit the flight samples.
RotationResult ComputeRotation(const RotationOptions& options, const SegmentModel& model,
                               const SegmentParameters& params, const std::vector<double>& time_s,
                               const std::array<std::vector<double>, kLandmarkCount>& x,
                               const std::array<std::vector<double>, kLandmarkCount>& y,
                               const std::array<std::vector<double>, kLandmarkCount>& vx,
                               const std::array<std::vector<double>, kLandmarkCount>& vy,
                               int flight_from, int flight_to);

/// Angular momentum of a planar body about its CG (kg m^2/s, clockwise
/// positive) from its landmarks' positions and velocities: each segment's
/// mass at its centre of mass plus its own spin I_s * omega_s, with
/// I_s = m_s (rho_s L_s)^2 and L_s its length in this frame.
double AngularMomentum(const SegmentModel& model,
                       const std::array<double, kSegmentCount>& radius_of_gyration_fraction,
                       const std::array<Eigen::Vector2d, kLandmarkCount>& position,
                       const std::array<Eigen::Vector2d, kLandmarkCount>& velocity);

/// The radius of gyration fractions of a model: the table's, or 1/sqrt(12) for rods.
std::array<double, kSegmentCount> RadiiOfGyration(InertiaModel model,
                                                  const SegmentParameters& params);

}  // namespace divelab::kinematics
