#include "kinematics/phases.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <ostream>

#include "core/error.h"
#include "kinematics/kinematics.h"
#include "synth/landmark_dive.h"

namespace divelab::kinematics {
namespace {

// Index of the first sample at or after t.
int FirstAtOrAfter(const std::vector<double>& time, double t) {
  for (size_t k = 0; k < time.size(); ++k) {
    if (time[k] >= t) return static_cast<int>(k);
  }
  return static_cast<int>(time.size()) - 1;
}
int LastAtOrBefore(const std::vector<double>& time, double t) {
  return FirstAtOrAfter(time, t + 1e-12) - 1;
}

struct PhaseCase {
  const char* name;
  bool board;
  double noise_m;
  uint64_t seed;
  bool butterworth;
};

void PrintTo(const PhaseCase& c, std::ostream* os) { *os << c.name; }

class PhaseDetection : public ::testing::TestWithParam<PhaseCase> {};

TEST_P(PhaseDetection, EventsWithinOneFrameOfTheTruth) {
  const PhaseCase c = GetParam();
  synth::LandmarkDiveOptions so;
  so.track_board_tip = c.board;
  so.landmark_noise_sd_m = c.noise_m;
  so.board_noise_sd_m = c.noise_m;
  so.seed = c.seed;
  const auto dive = synth::MakeLandmarkDive(so);
  KinematicsOptions ko;
  if (c.butterworth) ko.smoothing.method = SmoothingMethod::kButterworth;
  const Kinematics k = ComputeKinematics(ko, dive.track);
  const auto& t = dive.track.time_s;
  EXPECT_EQ(k.phases.method, c.board ? "board+cg" : "toes+cg");
  EXPECT_EQ(k.phases.approach, Approach::kHurdle);
  EXPECT_NEAR(k.phases.touchdown.index, FirstAtOrAfter(t, dive.truth.touchdown_s), 1);
  EXPECT_NEAR(k.phases.takeoff.index, LastAtOrBefore(t, dive.truth.takeoff_s), 1);
  EXPECT_NEAR(k.phases.max_depression.time_s, dive.truth.max_depression_s, 0.0101);
  EXPECT_NEAR(k.phases.touchdown.time_s, dive.truth.touchdown_s, 0.0101);
  EXPECT_NEAR(k.phases.takeoff.time_s, dive.truth.takeoff_s, 0.0101);
  EXPECT_TRUE(k.phases.touchdown.observed);
  EXPECT_TRUE(k.phases.takeoff.observed);
  // The recording starts in the hurdle flight.
  EXPECT_EQ(k.phases.hurdle_start.index, 0);
  EXPECT_FALSE(k.phases.hurdle_start.observed);
}

INSTANTIATE_TEST_SUITE_P(Synthetic, PhaseDetection,
                         ::testing::Values(PhaseCase{"ToesNoiseFree", false, 0.0, 1, false},
                                           PhaseCase{"ToesNoisy", false, 0.002, 2, false},
                                           PhaseCase{"BoardNoisy", true, 0.002, 3, false},
                                           PhaseCase{"ToesNoisyOtherSeed", false, 0.002, 4, false},
                                           PhaseCase{"ToesNoisyButterworth", false, 0.002, 5,
                                                     true}),
                         [](const auto& info) { return std::string(info.param.name); });

// A pose model's misread of a leg in one frame just after take-off throws
// the CG's acceleration there (+60 m/s^2 where it falls at g). The free
// fall's level and spread over the first frames in the air are robust ones,
// so the misread does not pass for the free fall beginning earlier: the
// take-off is where the board's push ends (at sample 50), not back in the
// press where the push was as large as the misread's widened spread.
TEST(PhaseDetection, AOneFrameMisreadAfterTakeoffLeavesTheTakeoff) {
  const int n = 90;
  PhaseInputs in;
  for (int k = 0; k < n; ++k) {
    in.time_s.push_back(0.01 * k);
    in.frame.push_back(k);
    // Hurdle flight to sample 10, on the board (0.4 m deep at 30) to 50, then up.
    const double toe = k < 10    ? 0.3 * (10 - k) / 10.0
                       : k <= 50 ? -0.4 * std::sin(std::numbers::pi * (k - 10) / 40.0)
                                 : 0.05 + 0.04 * (k - 50);
    in.toe_y_m.push_back(toe);
    // The CG's acceleration: free fall in the air; in contact the board's
    // push, 8 g at its deepest and falling to none at the take-off.
    double a = -9.81;
    if (k >= 10 && k <= 30) a = 70;
    if (k > 30 && k <= 50) a = 70 - (70 + 9.81) * (k - 30) / 20.0;
    if (k == 53) a = 60;  // the misread
    in.cg_ay_m_per_s2.push_back(a);
    in.cg_vy_m_per_s.push_back(0);
    in.cg_y_m.push_back(1 + toe);
  }
  const DivePhases p = DetectPhases(PhaseOptions{}, in);
  EXPECT_NEAR(p.takeoff.time_s, 0.50, 0.0101);
}

// A 25 fps press 0.55 m deep whose bottom a pose model reads 0.15 m low
// for four frames (beyond phases.max_board_depression_m 0.6): a moment
// below the board's reach, the contact goes on to the take-off; toes that
// go that deep and stay there (the water) end it.
TEST(PhaseDetection, APressReadTooDeepForAMomentStaysOnTheBoard) {
  PhaseInputs in;
  const int n = 30;
  for (int k = 0; k < n; ++k) {
    in.time_s.push_back(0.04 * k);
    in.frame.push_back(k);
    // Hurdle to sample 5, the press to sample 17, then up.
    double toe = k < 5     ? 0.1 * (5 - k)
                 : k <= 17 ? -0.55 * std::sin(std::numbers::pi * (k - 5) / 12.0)
                           : 0.2 * (k - 17);
    if (k >= 9 && k <= 12) toe -= 0.15;
    in.toe_y_m.push_back(toe);
  }
  const DivePhases p = DetectPhases(PhaseOptions{}, in);
  EXPECT_EQ(p.touchdown.index, 5);
  EXPECT_EQ(p.takeoff.index, 17);

  // The same toes never coming back up: the contact is the press down to
  // the first sample deeper than the board can go.
  for (int k = 9; k < n; ++k) in.toe_y_m[static_cast<size_t>(k)] = -0.7 - 0.1 * (k - 9);
  const DivePhases sunk = DetectPhases(PhaseOptions{}, in);
  EXPECT_EQ(sunk.takeoff.index, 8);
}

TEST(PhaseDetection, NoContactIsAClearError) {
  const std::vector<double> t = {0, 0.01, 0.02, 0.03, 0.04, 0.05};
  const std::vector<long> f = {0, 1, 2, 3, 4, 5};
  const std::vector<double> toe = {1.0, 0.9, 0.8, 0.7, 0.6, 0.5};
  try {
    DetectPhases(PhaseOptions{}, {.time_s = t, .frame = f, .toe_y_m = toe});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no board contact"), std::string::npos);
  }
}

TEST(PhaseDetection, PhaseNamesFollowTheEvents) {
  const std::vector<double> t = {0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08};
  const std::vector<long> f = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  const std::vector<double> toe = {0.2, 0.1, 0.0, -0.1, -0.15, -0.1, 0.0, 0.1, 0.2};
  const DivePhases p = DetectPhases(PhaseOptions{}, {.time_s = t, .frame = f, .toe_y_m = toe});
  EXPECT_EQ(p.touchdown.index, 2);
  EXPECT_EQ(p.takeoff.index, 6);
  EXPECT_EQ(p.max_depression.index, 4);
  EXPECT_EQ(PhaseAt(p, 0), "hurdle");
  EXPECT_EQ(PhaseAt(p, 4), "contact");
  EXPECT_EQ(PhaseAt(p, 8), "flight");
  // The toe reaches the board surface at sample 2 exactly.
  EXPECT_NEAR(p.touchdown.time_s, 0.02, 1e-12);
}

}  // namespace
}  // namespace divelab::kinematics
