#include "synth/landmark_dive.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "kinematics/landmark_track.h"
#include "kinematics/segment_model.h"

namespace divelab::synth {
namespace {

TEST(SyntheticLandmarkDive, SameOptionsGiveTheSameTrack) {
  LandmarkDiveOptions o;
  o.landmark_noise_sd_m = 0.002;
  o.seed = 9;
  const auto a = kinematics::LandmarkCsvText(MakeLandmarkDive(o).track);
  const auto b = kinematics::LandmarkCsvText(MakeLandmarkDive(o).track);
  EXPECT_EQ(a, b);
  o.seed = 10;
  EXPECT_NE(a, kinematics::LandmarkCsvText(MakeLandmarkDive(o).track));
}

TEST(SyntheticLandmarkDive, CgFromLandmarksFallsFreelyWhenAirborne) {
  const auto dive = MakeLandmarkDive(LandmarkDiveOptions{});
  const auto params = kinematics::LoadSegmentParameters(kinematics::AnthropometricTable::kDempster,
                                                        kinematics::Sex::kMale);
  const kinematics::SegmentModel model(params, 0.57, 70.0);
  const auto& tr = dive.track;
  std::vector<double> cg(tr.size());
  for (size_t k = 0; k < tr.size(); ++k) {
    double y = 0;
    for (int l = 0; l < kLandmarkCount; ++l) y += model.cg_weights()(l) * tr.y_m[l][k];
    cg[k] = y;
    EXPECT_NEAR(y, dive.truth.cg_y_m[k], 1e-9);  // the landmarks carry the true CG
  }
  const double h = 0.01;
  for (size_t k = 1; k + 1 < tr.size(); ++k) {
    if (dive.truth.phase[k - 1] == dive.truth.phase[k + 1] && dive.truth.phase[k] != "contact") {
      EXPECT_NEAR((cg[k + 1] - 2 * cg[k] + cg[k - 1]) / (h * h), -9.81, 1e-6) << k;
    }
  }
}

TEST(SyntheticLandmarkDive, BoardContactObeysTheLumpedBoard) {
  LandmarkDiveOptions o;
  o.sample_rate_hz = 1000;  // fine enough for second differences to check the integration
  const auto dive = MakeLandmarkDive(o);
  const double M = o.body_mass_kg, mb = o.board_mass_kg, k = o.board_stiffness_n_per_m;
  const auto& y = dive.truth.board_y_m;
  const auto& a = dive.truth.board_ay_m_per_s2;
  const double h = 1.0 / o.sample_rate_hz;
  double peak_a = 0;
  for (double v : a) peak_a = std::max(peak_a, std::abs(v));
  for (size_t i = 2; i + 2 < y.size(); ++i) {
    if (dive.truth.phase[i - 2] != "contact" || dive.truth.phase[i + 2] != "contact") continue;
    // Newton for the board: m_b a_b + k y_b = -F, with F = M (a_cg + g) on the diver.
    const double force = M * (dive.truth.cg_ay_m_per_s2[i] + 9.81);
    EXPECT_NEAR(mb * a[i] + k * y[i], -force, 1e-6 * M * 9.81) << i;
    EXPECT_GE(force, 0.0);  // the board can only push
    // The board trajectory is the integral of that acceleration: second
    // differences agree to their O(h^2) truncation error.
    EXPECT_NEAR((y[i + 1] - 2 * y[i] + y[i - 1]) / (h * h), a[i], 0.005 * peak_a) << i;
  }
  EXPECT_GT(dive.truth.peak_contact_force_n, 2.5 * M * 9.81);  // a real springboard jump
  EXPECT_GT(dive.truth.takeoff_s - dive.truth.touchdown_s, 0.3);
  EXPECT_LT(dive.truth.takeoff_s - dive.truth.touchdown_s, 0.6);
}

TEST(SyntheticLandmarkDive, RejectsNonPhysicalOptions) {
  LandmarkDiveOptions o;
  o.board_stiffness_n_per_m = -1;
  EXPECT_THROW(MakeLandmarkDive(o), Error);
  o = LandmarkDiveOptions{};
  o.touchdown_vy_m_per_s = 1.0;
  EXPECT_THROW(MakeLandmarkDive(o), Error);
}

}  // namespace
}  // namespace divelab::synth
