// Joint angles in the sagittal plane, in degrees.
//
// Conventions (the diver facing +x unless athlete.facing says otherwise):
//   elbow_*    included angle upper arm / forearm; 180 = straight
//   shoulder_* flexion of the upper arm from the trunk line; 0 = arm along the
//              side, 90 = forward horizontal, 180 = overhead, negative = behind
//   hip_*      trunk / thigh; 180 = straight, < 180 flexed (pike), > 180 extended
//   knee_*     thigh / shank; 180 = straight, < 180 flexed
//   ankle_*    shank / foot; about 90 standing, larger = plantarflexed (pointed)
//   trunk_lean hip -> mid-shoulder from vertical; positive = leaning forward
//   head       ear line relative to the trunk line; positive = head forward
// Angles that are differences of segment directions are wrapped to (-180, 180].
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/body.h"

namespace divelab::kinematics {

enum class Facing { kAuto, kPositiveX, kNegativeX };

/// +1 when the diver faces +x, -1 for -x. kAuto: from where the toes point in
/// samples [from, to) (on the board: in the air the body turns and the feet
/// point every way; to < 0: all samples).
int FacingSign(Facing facing, const std::array<std::vector<double>, kLandmarkCount>& x,
               int from = 0, int to = -1);

/// The toes' evidence of the facing in samples [from, to) (to < 0: all):
/// toe minus ankle along x, summed over both sides (what FacingSign goes
/// by), and the side-samples pointing +x and -x.
struct ToesEvidence {
  double sum = 0;
  int plus = 0, minus = 0;
};
ToesEvidence ToesFacing(const std::array<std::vector<double>, kLandmarkCount>& x, int from = 0,
                        int to = -1);

struct JointAngles {
  std::vector<std::string> names;           // e.g. "knee_r_deg"
  std::vector<std::vector<double>> values;  // [angle][sample], degrees
};

JointAngles ComputeJointAngles(int facing_sign,
                               const std::array<std::vector<double>, kLandmarkCount>& x,
                               const std::array<std::vector<double>, kLandmarkCount>& y);

}  // namespace divelab::kinematics
