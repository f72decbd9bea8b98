#include "kinematics/recognition.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/body.h"

namespace divelab::kinematics {
namespace {

// A flight from a take-off at 0.5 s to an entry at 1.5 s (100 samples a
// second) whose trunk turns at a constant rate from `takeoff_deg` to
// `takeoff_deg + turn_deg`; the toes point to `toes` (+1: +x, the water)
// on the board; the held position `position` with its angles.
Kinematics Flight(double takeoff_deg, double turn_deg, int toes, const std::string& position,
                  double min_hip_deg, double knee_deg) {
  Kinematics k;
  const int n = 200, takeoff = 50, entry = 150;
  for (int i = 0; i < n; ++i) k.time_s.push_back(0.01 * i);
  k.rotation.somersault_deg.assign(n, takeoff_deg);
  k.rotation.somersault_rate_deg_per_s.assign(n, 0.0);
  for (int i = takeoff; i < n; ++i) {
    k.rotation.somersault_deg[i] = takeoff_deg + turn_deg * (i - takeoff) / (entry - takeoff);
    k.rotation.somersault_rate_deg_per_s[i] = turn_deg;
  }
  k.phases.takeoff = {0.5, takeoff, takeoff, true};
  k.phases.flight_end = {1.5, entry, entry, true};
  k.phases.approach = Approach::kHurdle;
  k.entry.valid = true;
  k.entry.time_s = 1.5;
  for (auto& x : k.landmark_x_m) x.assign(n, 0.0);
  for (int i = 0; i < takeoff; ++i) {
    k.landmark_x_m[Index(Landmark::kToeR)][i] = 0.15 * toes;
    k.landmark_x_m[Index(Landmark::kToeL)][i] = 0.15 * toes;
  }
  k.aerial.name = position;
  k.aerial.min_hip_deg = min_hip_deg;
  k.aerial.knee_at_min_hip_deg = knee_deg;
  k.aerial.samples = 20;
  return k;
}

TEST(DiveRecognition, TheFourDirectionsFromTheFacingAndTheTurn) {
  struct Case {
    int toes;
    double turn_deg;
    int direction;
    const char* description;
  };
  for (const Case& c :
       {Case{+1, 160, 1, "forward dive, pike"}, Case{-1, 170, 2, "back dive, pike"},
        Case{+1, -170, 3, "reverse dive, pike"}, Case{-1, -160, 4, "inward dive, pike"}}) {
    const Kinematics k = Flight(c.turn_deg > 0 ? 15 : -15, c.turn_deg, c.toes, "pike", 60, 175);
    const DiveRecognition r = RecogniseDive(k, Facing::kAuto);
    ASSERT_TRUE(r.valid);
    EXPECT_EQ(r.direction, c.direction) << c.description;
    EXPECT_EQ(r.half_somersaults, 1) << c.description;
    EXPECT_NEAR(r.somersaults_measured, (15 + std::abs(c.turn_deg)) / 360.0, 1e-9);
    EXPECT_EQ(r.description, c.description);
    EXPECT_DOUBLE_EQ(r.direction_confidence, 1.0);
    EXPECT_TRUE(r.at_entry);
    EXPECT_EQ(r.approach, "hurdle");
  }
}

TEST(DiveRecognition, SomersaultsAreCountedFromUprightWithAConfidenceThatFallsBetweenHalves) {
  // 2½ somersaults: from 20 deg at take-off, 880 deg more.
  DiveRecognition r = RecogniseDive(Flight(20, 880, 1, "pike", 60, 175), Facing::kAuto);
  EXPECT_EQ(r.half_somersaults, 5);
  EXPECT_NEAR(r.somersaults_measured, 2.5, 1e-9);
  EXPECT_NEAR(r.somersaults_confidence, 1.0, 1e-9);
  EXPECT_EQ(r.description, "forward 2½ somersaults, pike");
  // The take-off attitude is counted within one turn, whatever the
  // unwrapped angle's whole turns before it.
  EXPECT_EQ(
      RecogniseDive(Flight(20 + 720, 880, 1, "pike", 60, 175), Facing::kAuto).half_somersaults, 5);
  // A quarter off a half: a coin toss between 2 and 2½.
  r = RecogniseDive(Flight(0, 810, 1, "pike", 60, 175), Facing::kAuto);
  EXPECT_NEAR(r.somersaults_confidence, 0.0, 1e-9);
  // 45 deg off: half way.
  r = RecogniseDive(Flight(0, 855, 1, "pike", 60, 175), Facing::kAuto);
  EXPECT_NEAR(r.somersaults_confidence, 0.5, 1e-9);
}

TEST(DiveRecognition, ALittleTurnIsAJumpAndAPositionFarInsideItsLimitsIsSure) {
  const DiveRecognition r = RecogniseDive(Flight(5, 10, 1, "straight", 175, 178), Facing::kAuto);
  EXPECT_EQ(r.rotation_sign, 0);
  EXPECT_EQ(r.half_somersaults, 0);
  EXPECT_EQ(r.direction, 1);
  EXPECT_EQ(r.description, "forward jump, straight");
  EXPECT_DOUBLE_EQ(r.position_confidence, 1.0);
  // A pike just inside its limit (hip 128 < 130): barely more than a guess.
  EXPECT_NEAR(
      RecogniseDive(Flight(15, 160, 1, "pike", 128, 170), Facing::kAuto).position_confidence, 0.55,
      1e-9);
  EXPECT_DOUBLE_EQ(
      RecogniseDive(Flight(15, 160, 1, "unclear", 140, 140), Facing::kAuto).position_confidence,
      0.0);
}

TEST(DiveRecognition, TheCodeIsComparedPartByPart) {
  Kinematics k = Flight(15, 160, 1, "pike", 60, 175);
  k.dive = ParseDiveCode("101B", "dive.code");
  DiveRecognition r = RecogniseDive(k, Facing::kAuto);
  EXPECT_EQ(r.direction_matches_code, true);
  EXPECT_EQ(r.somersaults_matches_code, true);
  EXPECT_EQ(RecognitionDisagreement(r, *k.dive), "");
  k.dive = ParseDiveCode("205B", "dive.code");
  r = RecogniseDive(k, Facing::kAuto);
  EXPECT_EQ(r.direction_matches_code, false);
  EXPECT_EQ(r.somersaults_matches_code, false);
  const std::string said = RecognitionDisagreement(r, *k.dive);
  EXPECT_NE(said.find("the video shows a forward dive, pike"), std::string::npos) << said;
  EXPECT_NE(said.find("the code 205B says back 2½ somersaults, pike"), std::string::npos) << said;
  // Told the facing, the toes are not asked: the same turn is then a back dive.
  k.dive = ParseDiveCode("201B", "dive.code");
  r = RecogniseDive(k, Facing::kNegativeX);
  EXPECT_EQ(r.direction, 2);
  EXPECT_EQ(r.direction_matches_code, true);
  // Twists cannot be seen from the side: a twisting code is compared by its
  // direction and somersaults, and the sentence says so.
  k.dive = ParseDiveCode("5132D", "dive.code");
  r = RecogniseDive(k, Facing::kAuto);
  EXPECT_EQ(r.direction_matches_code, true);
  EXPECT_EQ(r.somersaults_matches_code, false);
  EXPECT_NE(RecognitionDisagreement(r, *k.dive).find("twists cannot be seen"), std::string::npos);
}

TEST(DiveRecognition, NoTakeOffNoRecognition) {
  Kinematics k = Flight(15, 160, 1, "pike", 60, 175);
  k.phases.takeoff.observed = false;
  EXPECT_FALSE(RecogniseDive(k, Facing::kAuto).valid);
}

}  // namespace
}  // namespace divelab::kinematics
