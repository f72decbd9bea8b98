// Dry-land jumps (dive.surface: floor) from the landmark generator: the
// countermovement and the squat jump at three frame rates and several noise
// seeds, each judged against its truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "kinematics/kinematics.h"
#include "synth/landmark_dive.h"

namespace divelab::kinematics {
namespace {

constexpr double kG = 9.81;

synth::LandmarkDiveOptions Jump(bool squat, double rate_hz, uint64_t seed) {
  synth::LandmarkDiveOptions o;
  o.floor = true;
  o.standing = true;
  o.squat_jump = squat;
  o.stand_s = squat ? 0.8 : 0.5;
  o.track_board_tip = false;
  o.body_mass_kg = 62;
  o.height_m = 1.68;
  o.sample_rate_hz = rate_hz;
  o.landmark_noise_sd_m = 0.002;  // a marker's digitising noise
  o.seed = seed;
  return o;
}

KinematicsOptions OnTheFloor(double body_mass_kg) {
  KinematicsOptions o;
  o.phases.surface = Surface::kFloor;
  o.athlete.body_mass_kg = body_mass_kg;
  return o;
}

// The track's samples before `until_s`.
LandmarkTrack Before(LandmarkTrack track, double until_s) {
  size_t keep = 0;
  while (keep < track.size() && track.time_s[keep] < until_s) ++keep;
  track.time_s.resize(keep);
  track.frame.resize(keep);
  for (int l = 0; l < kLandmarkCount; ++l) {
    track.x_m[l].resize(keep);
    track.y_m[l].resize(keep);
    track.confidence[l].resize(keep);
  }
  return track;
}

struct JumpCase {
  bool squat;
  double rate_hz;
};

class FloorJump : public ::testing::TestWithParam<JumpCase> {};

// The generator's jump lands in its take-off posture, so its rise is
// g T^2 / 8 exactly; the truth's own consistency first, then the measurement:
// the events within a frame (the take-off where the CG leaves the floor's
// push, the landing where the push returns; at 240 fps within two sds),
// the rise from the parabola
// within 2 cm of the truth and within 3 of its sds, the flight time's rise
// within 2 cm, and the two rises agreeing. Over the seeds, at least 90 % of
// the rises lie within 2 sds of the truth.
TEST_P(FloorJump, TheEventsAndTheRiseTwoWaysMatchTheTruth) {
  const JumpCase c = GetParam();
  const double frame = 1 / c.rate_hz;
  int within_two_sd = 0, runs = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(::testing::Message() << (c.squat ? "squat" : "countermovement") << " jump at "
                                      << c.rate_hz << " fps, seed " << seed);
    const synth::LandmarkDive dive = synth::MakeLandmarkDive(Jump(c.squat, c.rate_hz, seed));
    const synth::LandmarkDiveTruth& t = dive.truth;
    const double rise = t.apex_height_m - t.takeoff_cg_y_m;
    const double flight_time = t.landing_s - t.takeoff_s;
    ASSERT_TRUE(t.floor);
    EXPECT_NEAR(kG * flight_time * flight_time / 8, rise, 1e-3);
    // A jump a diver makes: a countermovement jump rises higher than a squat jump.
    EXPECT_GT(rise, c.squat ? 0.3 : 0.4);
    EXPECT_LT(rise, 0.6);

    const Kinematics k = ComputeKinematics(OnTheFloor(62), dive.track);
    ASSERT_TRUE(k.flight.valid);
    ASSERT_TRUE(k.jump.valid);
    EXPECT_EQ(k.phases.method, "floor+cg");
    EXPECT_EQ(k.phases.approach, Approach::kStanding);
    EXPECT_TRUE(k.board_tip_y_m.empty());
    EXPECT_FALSE(k.entry.valid);  // no water under a floor
    // Within a frame, or at a high frame rate within two of the event's sd
    // (the landing's push is placed to about 4 ms whatever the rate).
    EXPECT_NEAR(k.phases.takeoff.time_s, t.takeoff_s, std::max(frame, 2 * k.jump.takeoff_sd_s));
    ASSERT_TRUE(k.phases.landing.observed);
    EXPECT_NEAR(k.phases.landing.time_s, t.landing_s, std::max(frame, 2 * k.jump.landing_sd_s));
    EXPECT_NEAR(k.jump.flight_time_s, flight_time, 3 * k.jump.flight_time_sd_s);

    EXPECT_NEAR(k.jump.rise_m, rise, 0.02);
    EXPECT_NEAR(k.jump.rise_m, rise, 3 * k.jump.rise_sd_m);
    within_two_sd += std::abs(k.jump.rise_m - rise) <= 2 * k.jump.rise_sd_m ? 1 : 0;
    ++runs;
    EXPECT_NEAR(k.jump.flight_time_rise_m, rise, 0.02);
    EXPECT_NEAR(k.jump.corrected_flight_time_rise_m, rise, 0.02);
    // The posture at the landing is the take-off's: the CG heights agree
    // within the fit's sds.
    EXPECT_NEAR(k.jump.landing_offset_m, t.landing_cg_y_m - t.takeoff_cg_y_m,
                3 * k.jump.landing_offset_sd_m);
    EXPECT_TRUE(k.jump.agree);
    EXPECT_TRUE(std::none_of(k.warnings.begin(), k.warnings.end(), [](const std::string& w) {
      return w.find("rise from the flight parabola") != std::string::npos;
    }));
  }
  EXPECT_GE(within_two_sd, runs - 1) << within_two_sd << " of " << runs << " within 2 sd";
}

INSTANTIATE_TEST_SUITE_P(RatesAndJumps, FloorJump,
                         ::testing::Values(JumpCase{false, 60}, JumpCase{false, 100},
                                           JumpCase{false, 240}, JumpCase{true, 60},
                                           JumpCase{true, 100}, JumpCase{true, 240}),
                         [](const auto& info) {
                           return std::string(info.param.squat ? "Squat" : "Countermovement") +
                                  std::to_string(static_cast<int>(info.param.rate_hz)) + "fps";
                         });

// A clip of someone standing on the floor (or stepping: the lower toe stays
// down) holds no jump: an error that says so and names the key, not a
// take-off made up from noise.
TEST(FloorJumpErrors, AClipWithoutTimeInTheAirIsAnErrorNamingTheKey) {
  synth::LandmarkDive dive = synth::MakeLandmarkDive(Jump(false, 100, 1));
  // Keep the standing before the dip only.
  const LandmarkTrack track = Before(dive.track, dive.truth.touchdown_s);
  try {
    ComputeKinematics(OnTheFloor(62), track);
    ADD_FAILURE() << "a jump was found in a clip of standing";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no jump found"), std::string::npos) << what;
    EXPECT_EQ(e.context().key, "phases.toe_contact_height_m");
  }
}

// A track in which the recording stops in the air: the take-off and the
// rise, no landing, no flight time, and the coach is told.
TEST(FloorJumpErrors, ARecordingEndingInTheAirHasNoFlightTime) {
  synth::LandmarkDive dive = synth::MakeLandmarkDive(Jump(false, 100, 2));
  const LandmarkTrack track = Before(dive.track, dive.truth.landing_s - 0.15);
  const Kinematics k = ComputeKinematics(OnTheFloor(62), track);
  EXPECT_TRUE(k.flight.valid);
  EXPECT_FALSE(k.phases.landing.observed);
  EXPECT_FALSE(k.jump.valid);
  EXPECT_NE(
      std::find(k.warnings.begin(), k.warnings.end(), "the recording ends before the landing"),
      k.warnings.end());
  EXPECT_NEAR(k.flight.apex_height_m, dive.truth.apex_height_m, 0.02);
}

// A standing jump off a springboard analysed as a jump from the floor: the
// toes ride the board 0.1-0.3 m down, which a floor does not do, and the
// coach is told (the numbers still come out); a jump from the floor is not.
TEST(FloorJumpErrors, ToesGoingFarBelowTheFloorAreWarnedOf) {
  const auto gives = [](const Kinematics& k) {
    return std::any_of(k.warnings.begin(), k.warnings.end(), [](const std::string& w) {
      return w.find("below the floor while on it") != std::string::npos;
    });
  };
  synth::LandmarkDiveOptions board;
  board.standing = true;
  board.track_board_tip = false;
  board.body_mass_kg = 62;
  board.height_m = 1.68;
  board.landmark_noise_sd_m = 0.002;
  const synth::LandmarkDive on_board = synth::MakeLandmarkDive(board);
  const auto lowest =
      *std::min_element(on_board.truth.board_y_m.begin(), on_board.truth.board_y_m.end());
  ASSERT_LT(lowest, -0.2) << "the board goes down";
  EXPECT_TRUE(gives(ComputeKinematics(OnTheFloor(62), on_board.track)));
  EXPECT_FALSE(
      gives(ComputeKinematics(OnTheFloor(62), synth::MakeLandmarkDive(Jump(true, 100, 3)).track)));
}

}  // namespace
}  // namespace divelab::kinematics
