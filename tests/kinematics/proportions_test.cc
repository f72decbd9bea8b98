// The body's proportions against an average adult's, and what they do to the
// moment of inertia.
#include <gtest/gtest.h>

#include <cmath>

#include "kinematics/rotation.h"
#include "kinematics/segment_model.h"

namespace divelab::kinematics {
namespace {

using Series = std::array<std::vector<double>, kLandmarkCount>;

// A straight body standing on the y axis, 1.75 m tall by Winter's
// proportions between the joint centres (ankle 0.039, knee 0.285, hip 0.530,
// shoulder 0.818 of the stature), arms by the sides, three frames alike;
// the trunk drawn `trunk_factor` times as long as an average body's.
Series Standing(double trunk_factor, Series* y_out) {
  const double h = 1.75;
  const double ankle = 0.039 * h, knee = 0.285 * h, hip = 0.530 * h;
  const double shoulder = hip + trunk_factor * 0.288 * h;
  const double elbow = shoulder - 0.186 * h, wrist = elbow - 0.146 * h;
  Series x, &y = *y_out;
  auto put = [&](Landmark l, double xv, double yv) {
    x[Index(l)].assign(3, xv);
    y[Index(l)].assign(3, yv);
  };
  using L = Landmark;
  put(L::kEarR, 0, shoulder + 0.12 * h);
  for (L l : {L::kShoulderR, L::kShoulderL}) put(l, 0, shoulder);
  for (L l : {L::kElbowR, L::kElbowL}) put(l, 0, elbow);
  for (L l : {L::kWristR, L::kWristL}) put(l, 0, wrist);
  for (L l : {L::kFingertipR, L::kFingertipL}) put(l, 0, wrist - 0.1 * h);
  put(L::kHipR, 0, hip);
  for (L l : {L::kKneeR, L::kKneeL}) put(l, 0, knee);
  for (L l : {L::kAnkleR, L::kAnkleL}) put(l, 0, ankle);
  for (L l : {L::kToeR, L::kToeL}) put(l, 0.13 * h, 0);
  return x;
}

struct BodyTables {
  SegmentParameters params = LoadSegmentParameters(AnthropometricTable::kDempster, Sex::kMale);
  SegmentModel model{params, 0.57, 70.0};
  std::array<double, kSegmentCount> rho = RadiiOfGyration(InertiaModel::kTable, params);
};

TEST(Proportions, AnAverageBodyIsItsOwnAverage) {
  const BodyTables s;
  Series y;
  const Series x = Standing(1.0, &y);
  const ProportionCheck c = CheckProportions(s.model, s.rho, x, y, 0, 2);
  EXPECT_NEAR(c.stature_m, 1.75, 1e-9);
  for (Segment seg : {Segment::kTrunk, Segment::kUpperArmR, Segment::kForearmL, Segment::kThighR,
                      Segment::kShankL})
    EXPECT_NEAR(c.departure[static_cast<size_t>(seg)], 0, 1e-9) << SegmentName(seg);
  EXPECT_TRUE(std::isnan(c.departure[static_cast<size_t>(Segment::kHeadNeck)]));
  EXPECT_NEAR(c.inertia_ratio, 1, 1e-9);
}

TEST(Proportions, ATrunkReadAFifthTooLongIsFoundAndSoIsTheInertiaItAdds) {
  const BodyTables s;
  Series y;
  const Series x = Standing(1.2, &y);
  const ProportionCheck c = CheckProportions(s.model, s.rho, x, y, 0, 2);
  // The stature is the geometric mean over the nine judged segments, the
  // trunk one of them: it grows by 1.2^(1/9), and the trunk stands out by
  // 1.2^(8/9), the others fall short by 1.2^(-1/9).
  EXPECT_NEAR(c.stature_m, 1.75 * std::pow(1.2, 1.0 / 9), 1e-9);
  EXPECT_NEAR(c.departure[static_cast<size_t>(Segment::kTrunk)], std::pow(1.2, 8.0 / 9) - 1, 1e-9);
  EXPECT_NEAR(c.departure[static_cast<size_t>(Segment::kThighR)], std::pow(1.2, -1.0 / 9) - 1,
              1e-9);
  // Rebuilt with average proportions the body is shorter in the trunk and a
  // little longer elsewhere. The head and trunk are more than half the mass:
  // the inertia about the CG falls by more than a tenth, and by less than the
  // trunk's own (1.2^(8/9))^2 = 1.38.
  EXPECT_GT(c.inertia_ratio, 1.1);
  EXPECT_LT(c.inertia_ratio, std::pow(1.2, 16.0 / 9));
}

}  // namespace
}  // namespace divelab::kinematics
