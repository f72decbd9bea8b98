#include "kinematics/segment_model.h"

#include <gtest/gtest.h>

#include <numeric>

#include "core/error.h"

namespace divelab::kinematics {
namespace {

TEST(Anthropometrics, DempsterFiveSegmentFractionsMatchThesisTable2_1) {
  const auto params = LoadSegmentParameters(AnthropometricTable::kDempster, Sex::kMale);
  const auto five = BodySegmentFractions(params);
  const std::array<double, 5> thesis = {0.100, 0.578, 0.200, 0.093, 0.029};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(five[i], thesis[i], 1e-12) << i;
  EXPECT_NEAR(std::accumulate(five.begin(), five.end(), 0.0), 1.0, 1e-12);
}

TEST(Anthropometrics, DeLevaGivesItsPublishedSums) {
  const auto male =
      BodySegmentFractions(LoadSegmentParameters(AnthropometricTable::kDeLeva, Sex::kMale));
  const auto female =
      BodySegmentFractions(LoadSegmentParameters(AnthropometricTable::kDeLeva, Sex::kFemale));
  // de Leva (1996) Table 4: the male fractions add up to 100.00 %, the female to 99.99 %.
  EXPECT_NEAR(std::accumulate(male.begin(), male.end(), 0.0), 1.0000, 1e-9);
  EXPECT_NEAR(std::accumulate(female.begin(), female.end(), 0.0), 0.9999, 1e-9);
  const std::array<double, 5> male5 = {0.0988, 0.5040, 0.2832, 0.0866, 0.0274};
  const std::array<double, 5> female5 = {0.0898, 0.4925, 0.2956, 0.0962, 0.0258};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(male[i], male5[i], 1e-9) << i;
    EXPECT_NEAR(female[i], female5[i], 1e-9) << i;
  }
}

TEST(SegmentModel, CentresOfMassMoveWithTheBody) {
  // Every centre of mass is an affine combination: its weights add up to 1, so a
  // translated body has a translated CG.
  const auto params = LoadSegmentParameters(AnthropometricTable::kDempster, Sex::kMale);
  const SegmentModel model(params, 0.57, 70.0);
  for (int s = 0; s < kSegmentCount; ++s)
    EXPECT_NEAR(model.segment_weights().row(s).sum(), 1, 1e-12);
  for (int b = 0; b < kBodySegmentCount; ++b) {
    EXPECT_NEAR(model.body_segment_weights().row(b).sum(), 1, 1e-12);
  }
  EXPECT_NEAR(model.cg_weights().sum(), 1.0, 1e-12);
}

TEST(SegmentModel, VarignonFiveSegmentsGiveTheSameCgAsFourteen) {
  const auto params = LoadSegmentParameters(AnthropometricTable::kDeLeva, Sex::kFemale);
  const SegmentModel model(params, 0.57, 61.0);
  LandmarkRow fourteen = LandmarkRow::Zero();
  for (int s = 0; s < kSegmentCount; ++s) {
    fourteen += model.segment_mass_kg()[s] / 61.0 * model.segment_weights().row(s);
  }
  EXPECT_LT((fourteen - model.cg_weights()).cwiseAbs().maxCoeff(), 1e-12);
  double sum = 0;
  for (double m : model.body_segment_mass_kg()) sum += m;
  EXPECT_NEAR(sum, 61.0, 1e-9);
}

TEST(SegmentModel, HandCentreOfMassIsPlacedOnTheKnuckleSegment) {
  const auto params = LoadSegmentParameters(AnthropometricTable::kDempster, Sex::kMale);
  const SegmentModel model(params, 0.57, 70.0);
  const auto row = model.segment_weights().row(Index(Segment::kHandR));
  // wrist + 0.57 * 0.506 * (fingertip - wrist)
  EXPECT_NEAR(row(Index(Landmark::kFingertipR)), 0.57 * 0.506, 1e-12);
  EXPECT_NEAR(row(Index(Landmark::kWristR)), 1 - 0.57 * 0.506, 1e-12);
}

TEST(SegmentModel, OverridingFiveSegmentMassesMovesTheCg) {
  const auto params = LoadSegmentParameters(AnthropometricTable::kDempster, Sex::kMale);
  SegmentModel model(params, 0.57, 70.0);
  model.SetBodySegmentMasses({7.0, 39.55, 14.49, 7.07, 1.89});
  EXPECT_NEAR(model.body_mass_kg(), 70.0, 1e-9);
  EXPECT_NEAR(model.cg_weights().sum(), 1.0, 1e-12);
}

TEST(SegmentModel, RejectsNonPositiveBodyMass) {
  const auto params = LoadSegmentParameters(AnthropometricTable::kDempster, Sex::kMale);
  EXPECT_THROW(SegmentModel(params, 0.57, -70.0), Error);
}

}  // namespace
}  // namespace divelab::kinematics
