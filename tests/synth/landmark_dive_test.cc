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

// A dry-land jump: the floor only pushes (M (a_CG + g) >= 0 on it), the
// toes stay put on it until the take-off and from the landing, the CG falls
// freely between, and it comes down without a jump in its velocity (the
// catch starts at the fall's speed) with a landing force a jumper takes.
TEST(SyntheticLandmarkDive, AJumpFromTheFloorPushesOnlyAndLandsWithoutAJump) {
  for (const bool squat : {false, true}) {
    SCOPED_TRACE(squat ? "squat jump" : "countermovement jump");
    LandmarkDiveOptions o;
    o.floor = o.standing = true;
    o.squat_jump = squat;
    o.track_board_tip = false;
    o.sample_rate_hz = 1000;
    const auto dive = MakeLandmarkDive(o);
    const auto& t = dive.truth;
    ASSERT_TRUE(t.floor);
    ASSERT_GT(t.landing_s, t.takeoff_s);
    const double h = 1.0 / o.sample_rate_hz, M = o.body_mass_kg;
    const int toe = Index(Landmark::kToeR);
    double peak_landing_force = 0, largest_step = 0;
    for (size_t i = 1; i + 1 < dive.track.size(); ++i) {
      const double time = dive.track.time_s[i];
      const double force = M * (t.cg_ay_m_per_s2[i] + 9.81);
      // (The truth's accelerations are second differences over 1 ms: not
      // across an event.)
      const bool near_event =
          std::abs(time - t.takeoff_s) < 3e-3 || std::abs(time - t.landing_s) < 3e-3;
      if ((t.phase[i] == "contact" || t.phase[i] == "landing") && !near_event) {
        EXPECT_GE(force, -1e-6 * M * 9.81) << time;  // the floor can only push
        EXPECT_NEAR(dive.track.y_m[toe][i], 0.0, 1e-9) << time;
      }
      if (t.phase[i] == "landing" && time < t.landing_s + 0.3)
        peak_landing_force = std::max(peak_landing_force, force);
      if (t.phase[i] == "flight" && t.phase[i - 1] == "flight" && t.phase[i + 1] == "flight") {
        EXPECT_NEAR((t.cg_y_m[i + 1] - 2 * t.cg_y_m[i] + t.cg_y_m[i - 1]) / (h * h), -9.81, 1e-3);
      }
      largest_step = std::max(largest_step, std::abs(t.cg_vy_m_per_s[i] - t.cg_vy_m_per_s[i - 1]));
    }
    // The CG's velocity changes by at most what 5 g does in a sample.
    EXPECT_LT(largest_step, 5 * 9.81 * h);
    EXPECT_GT(peak_landing_force, 2 * M * 9.81);
    EXPECT_LT(peak_landing_force, 8 * M * 9.81);
    EXPECT_GT(t.peak_contact_force_n, 1.5 * M * 9.81);
    // Landing in the take-off's posture: the rise is g T^2 / 8.
    const double flight = t.landing_s - t.takeoff_s;
    EXPECT_NEAR(9.81 * flight * flight / 8, t.apex_height_m - t.takeoff_cg_y_m, 1e-3);
    EXPECT_NEAR(t.landing_cg_y_m, t.takeoff_cg_y_m, 0.01);
  }
}

TEST(SyntheticLandmarkDive, AJumpFromTheFloorStartsStandingAndKeepsItsShape) {
  LandmarkDiveOptions o;
  o.floor = true;
  try {
    MakeLandmarkDive(o);
    ADD_FAILURE() << "a floor jump from a hurdle";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "motion.takeoff");
  }
  o.standing = true;
  o.flight_position = FlightPosition::kPike;
  EXPECT_THROW(MakeLandmarkDive(o), Error);
  o = LandmarkDiveOptions{};
  o.squat_jump = true;  // on a board
  try {
    MakeLandmarkDive(o);
    ADD_FAILURE() << "a squat jump on a springboard";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "motion.jump");
  }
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
