// Anthropometric tables and the linear maps from the 16 landmarks to the 14
// segment centres of mass, the 5 model segments (Varignon) and the body CG.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "core/body.h"

namespace divelab::kinematics {

enum class AnthropometricTable { kDempster, kDeLeva };
enum class Sex { kMale, kFemale };

struct AnthropometricOptions {
  /// dempster: Dempster via Winter (the thesis's choice); de_leva: de Leva 1996 by sex.
  AnthropometricTable table = AnthropometricTable::kDempster;
  /// Where the knuckle lies on the wrist -> fingertip line (fingers extended):
  /// palm length / hand length, about 0.57 in adult anthropometric surveys.
  double hand_knuckle_fraction = 0.57;
  void Check() const;  // key: anthropometrics.*
};

/// Per-segment parameters read from a table file in kinematics/data/.
struct SegmentParameters {
  std::array<double, kSegmentCount> mass_fraction{};
  /// Centre of mass from the proximal divelab endpoint (hand: along wrist -> knuckle).
  std::array<double, kSegmentCount> com_fraction{};
  /// Radius of gyration about the segment's centre of mass / its length
  /// (rotation in the plane of the dive); NaN when the table has none.
  std::array<double, kSegmentCount> radius_of_gyration_fraction{};
  std::string source_file;
};

/// Loads a table (throws divelab::Error on a missing or malformed file).
SegmentParameters LoadSegmentParameters(AnthropometricTable table, Sex sex);
/// Loads a table from an explicit file (for tests and user tables).
SegmentParameters LoadSegmentParametersFile(const std::string& path);

/// Sum of the mass fractions of the 14 segments grouped into the 5 model segments.
std::array<double, kBodySegmentCount> BodySegmentFractions(const SegmentParameters& params);

using LandmarkRow = Eigen::Matrix<double, 1, kLandmarkCount>;

/// The linear body model: every centre of mass is a fixed linear combination of
/// landmark coordinates, so positions, velocities and accelerations all map the same way.
class SegmentModel {
 public:
  SegmentModel(const SegmentParameters& params, double hand_knuckle_fraction, double body_mass_kg);

  /// Row s: weights of the 16 landmarks in segment s's centre of mass.
  const Eigen::Matrix<double, kSegmentCount, kLandmarkCount>& segment_weights() const {
    return segment_weights_;
  }
  /// Row i: weights of the landmarks in model segment i's centre of mass.
  const Eigen::Matrix<double, kBodySegmentCount, kLandmarkCount>& body_segment_weights() const {
    return body_weights_;
  }
  /// Weights of the landmarks in the whole-body centre of mass.
  const LandmarkRow& cg_weights() const { return cg_weights_; }

  const std::array<double, kSegmentCount>& segment_mass_kg() const { return segment_mass_kg_; }
  const std::array<double, kBodySegmentCount>& body_segment_mass_kg() const {
    return body_mass_kg_;
  }
  double body_mass_kg() const { return total_mass_kg_; }

  /// Replaces the five model-segment masses (e.g. estimated from the flight
  /// phase); the within-segment distribution is kept, the CG weights follow.
  void SetBodySegmentMasses(const std::array<double, kBodySegmentCount>& masses_kg);

 private:
  Eigen::Matrix<double, kSegmentCount, kLandmarkCount> segment_weights_;
  Eigen::Matrix<double, kBodySegmentCount, kLandmarkCount> body_weights_;
  LandmarkRow cg_weights_;
  std::array<double, kSegmentCount> segment_mass_kg_{};
  std::array<double, kBodySegmentCount> body_mass_kg_{};
  double total_mass_kg_ = 0;
};

}  // namespace divelab::kinematics
