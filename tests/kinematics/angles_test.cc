#include "kinematics/angles.h"

#include <gtest/gtest.h>

#include <map>

namespace divelab::kinematics {
namespace {

using L = Landmark;
using Points = std::map<L, std::pair<double, double>>;

// One-frame landmark arrays from a map of points.
struct Frame {
  std::array<std::vector<double>, kLandmarkCount> x, y;
  explicit Frame(const Points& p) {
    for (int l = 0; l < kLandmarkCount; ++l) {
      const auto [px, py] = p.at(static_cast<L>(l));
      x[l] = {px};
      y[l] = {py};
    }
  }
  void Mirror() {
    for (auto& v : x) v[0] = -v[0];
  }
};

Points Standing() {
  // Facing +x, arms hanging, upright.
  return {{L::kEarR, {0.0, 1.62}},   {L::kShoulderR, {0.0, 1.45}},  {L::kShoulderL, {0.0, 1.45}},
          {L::kElbowR, {0.0, 1.13}}, {L::kElbowL, {0.0, 1.13}},     {L::kWristR, {0.0, 0.88}},
          {L::kWristL, {0.0, 0.88}}, {L::kFingertipR, {0.0, 0.70}}, {L::kFingertipL, {0.0, 0.70}},
          {L::kHipR, {0.0, 0.95}},   {L::kKneeR, {0.0, 0.52}},      {L::kKneeL, {0.0, 0.52}},
          {L::kAnkleR, {0.0, 0.08}}, {L::kAnkleL, {0.0, 0.08}},     {L::kToeR, {0.2, 0.0}},
          {L::kToeL, {0.2, 0.0}}};
}

double Angle(const JointAngles& a, const std::string& name) {
  for (size_t i = 0; i < a.names.size(); ++i) {
    if (a.names[i] == name) return a.values[i][0];
  }
  ADD_FAILURE() << "no angle " << name;
  return 0;
}

TEST(JointAngles, StandingPosture) {
  const Frame f(Standing());
  const int s = FacingSign(Facing::kAuto, f.x);
  EXPECT_EQ(s, 1);
  const JointAngles a = ComputeJointAngles(s, f.x, f.y);
  EXPECT_NEAR(Angle(a, "knee_r_deg"), 180, 1e-9);
  EXPECT_NEAR(Angle(a, "hip_r_deg"), 180, 1e-9);
  EXPECT_NEAR(Angle(a, "elbow_l_deg"), 180, 1e-9);
  EXPECT_NEAR(Angle(a, "shoulder_r_deg"), 0, 1e-9);
  EXPECT_NEAR(Angle(a, "trunk_lean_deg"), 0, 1e-9);
  EXPECT_NEAR(Angle(a, "head_deg"), 0, 1e-9);
  // Toe 0.2 forward and 0.08 below the ankle: 90 + atan(0.08/0.2).
  EXPECT_NEAR(Angle(a, "ankle_r_deg"), 90 + 21.801409, 1e-5);
}

TEST(JointAngles, ArmsForwardPikeAndBentKnee) {
  Points p = Standing();
  p[L::kShoulderR] = p[L::kShoulderL] = {0.5, 0.95};  // trunk horizontal forward: pike
  p[L::kEarR] = {0.67, 0.95};
  p[L::kElbowR] = {0.5, 0.63};  // arm hanging from the horizontal trunk
  p[L::kWristR] = {0.5, 0.38};
  p[L::kKneeL] = {0.3, 0.60};  // left knee forward
  const Frame f(p);
  const JointAngles a = ComputeJointAngles(1, f.x, f.y);
  EXPECT_NEAR(Angle(a, "hip_r_deg"), 90, 1e-9);
  EXPECT_NEAR(Angle(a, "trunk_lean_deg"), 90, 1e-9);
  // The trunk points forward, the arm hangs down: the arm is raised 90 deg in front
  // of the trunk line, as in a forward arm raise when standing.
  EXPECT_NEAR(Angle(a, "shoulder_r_deg"), 90, 1e-9);
  EXPECT_LT(Angle(a, "knee_l_deg"), 180);
}

TEST(JointAngles, MirroredDiverGivesTheSameAngles) {
  Points p = Standing();
  p[L::kKneeR] = p[L::kKneeL] = {0.2, 0.55};
  p[L::kElbowR] = {0.25, 1.30};
  const Frame f(p);
  Frame m(p);
  m.Mirror();
  const JointAngles a = ComputeJointAngles(FacingSign(Facing::kAuto, f.x), f.x, f.y);
  const JointAngles b = ComputeJointAngles(FacingSign(Facing::kAuto, m.x), m.x, m.y);
  EXPECT_EQ(FacingSign(Facing::kAuto, m.x), -1);
  for (size_t i = 0; i < a.names.size(); ++i) {
    EXPECT_NEAR(a.values[i][0], b.values[i][0], 1e-9) << a.names[i];
  }
}

}  // namespace
}  // namespace divelab::kinematics
