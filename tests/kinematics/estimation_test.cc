#include "kinematics/estimation.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "kinematics/kinematics.h"
#include "synth/landmark_dive.h"

namespace divelab::kinematics {
namespace {

TEST(SegmentMassEstimation, RecoversTrueMassesFromTheFlightPhase) {
  // The synthetic diver's true masses are the thesis's optimised ones
  // (Table 2-1), not Dempster's; the estimate starts from Dempster's table.
  synth::LandmarkDiveOptions so;
  so.mass_fractions = {0.100, 0.565, 0.207, 0.101, 0.027};
  const auto dive = synth::MakeLandmarkDive(so);
  KinematicsOptions ko;
  ko.athlete.body_mass_kg = so.body_mass_kg;
  const Kinematics k = ComputeKinematics(ko, dive.track);
  ASSERT_TRUE(k.segment_masses.valid) << k.segment_masses.message;
  for (int i = 0; i < kBodySegmentCount; ++i) {
    EXPECT_NEAR(k.segment_masses.estimated_kg[i] / dive.truth.segment_mass_kg[i], 1.0, 0.02)
        << BodySegmentName(static_cast<BodySegment>(i));
    const std::array<double, 5> dempster = {0.1, 0.578, 0.2, 0.093, 0.029};
    EXPECT_NEAR(k.segment_masses.table_kg[i], 70.0 * dempster[i], 1e-9);
  }
  double sum = 0;
  for (double m : k.segment_masses.estimated_kg) sum += m;
  EXPECT_NEAR(sum, 70.0, 1e-6);
  EXPECT_LT(k.segment_masses.rms_estimated_m, 0.1 * k.segment_masses.rms_table_m);
}

TEST(SegmentMassEstimation, StaysWithinItsBounds) {
  synth::LandmarkDiveOptions so;
  so.mass_fractions = {0.100, 0.565, 0.207, 0.101, 0.027};
  const auto dive = synth::MakeLandmarkDive(so);
  KinematicsOptions ko;
  ko.estimation.mass_bound_fraction = 0.02;  // too tight for the feet (-7 %)
  const Kinematics k = ComputeKinematics(ko, dive.track);
  ASSERT_TRUE(k.segment_masses.valid);
  for (int i = 0; i < kBodySegmentCount; ++i) {
    EXPECT_GE(k.segment_masses.estimated_kg[i], k.segment_masses.lower_kg[i] - 1e-9);
    EXPECT_LE(k.segment_masses.estimated_kg[i], k.segment_masses.upper_kg[i] + 1e-9);
  }
  EXPECT_TRUE(k.segment_masses.at_bound[Index(BodySegment::kFeet)]);
}

TEST(BoardEstimation, RecoversStiffnessAndEffectiveMass) {
  synth::LandmarkDiveOptions so;  // Dempster masses, board k = 7000 N/m, m = 13.75 kg
  const auto dive = synth::MakeLandmarkDive(so);
  const Kinematics k = ComputeKinematics(KinematicsOptions{}, dive.track);
  ASSERT_TRUE(k.board.valid) << k.board.message;
  EXPECT_NEAR(k.board.stiffness_n_per_m / so.board_stiffness_n_per_m, 1.0, 0.05);
  EXPECT_NEAR(k.board.effective_mass_kg / so.board_mass_kg, 1.0, 0.05);
}

TEST(BoardEstimation, OtherBoardParameters) {
  synth::LandmarkDiveOptions so;
  so.board_stiffness_n_per_m = 9850;  // the thesis's 1.5 pike estimate (appendix C.2)
  so.board_mass_kg = 8.5;
  const auto dive = synth::MakeLandmarkDive(so);
  const Kinematics k = ComputeKinematics(KinematicsOptions{}, dive.track);
  ASSERT_TRUE(k.board.valid) << k.board.message;
  EXPECT_NEAR(k.board.stiffness_n_per_m / 9850, 1.0, 0.05);
  EXPECT_NEAR(k.board.effective_mass_kg / 8.5, 1.0, 0.05);
}

// A board other than the configured one is said to be (here the regression's
// estimate, which has no sd: the fraction alone decides).
TEST(BoardEstimation, ABoardStifferThanTheConfiguredIsNamed) {
  synth::LandmarkDiveOptions so;
  so.board_stiffness_n_per_m = 9850;
  so.board_mass_kg = 8.5;
  const auto dive = synth::MakeLandmarkDive(so);
  KinematicsOptions told;
  told.contact_board_stiffness_n_per_m = 7000;
  told.contact_board_effective_mass_kg = 13.75;
  const Kinematics wrong = ComputeKinematics(told, dive.track);
  ASSERT_TRUE(wrong.board.valid) << wrong.board.message;
  EXPECT_TRUE(wrong.board.differs_from_configured);
  EXPECT_NE(wrong.board.mismatch.find("stiffer than the configured one"), std::string::npos)
      << wrong.board.mismatch;
  EXPECT_NE(std::find(wrong.warnings.begin(), wrong.warnings.end(), wrong.board.mismatch),
            wrong.warnings.end());
  told.contact_board_stiffness_n_per_m = 9850;
  told.contact_board_effective_mass_kg = 8.5;
  const Kinematics right = ComputeKinematics(told, dive.track);
  EXPECT_FALSE(right.board.differs_from_configured) << right.board.stiffness_n_per_m;
  EXPECT_TRUE(right.board.mismatch.empty());
  told.estimation.board_mismatch_fraction = 0;
  try {
    told.Check();
    ADD_FAILURE() << "a fraction of 0 passed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("estimation.board_mismatch_fraction"), std::string::npos)
        << e.what();
  }
}

TEST(BoardEstimation, NeedsTheBoardTip) {
  synth::LandmarkDiveOptions so;
  so.track_board_tip = false;
  const Kinematics k = ComputeKinematics(KinematicsOptions{}, synth::MakeLandmarkDive(so).track);
  EXPECT_FALSE(k.board.valid);
}

}  // namespace
}  // namespace divelab::kinematics
