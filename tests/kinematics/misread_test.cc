// What a pose model misreads in ways a body cannot look or move: legs read
// pointing up before take-off, a flight pose that jumps from one frame to the
// next. Dives made by the synthetic generator, then misread as BlazePose
// misreads the rendered diver (kinematics/landmark_quality.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>
#include <tuple>
#include <utility>

#include "core/dive_code.h"
#include "core/error.h"
#include "kinematics/kinematics.h"
#include "kinematics/landmark_quality.h"
#include "synth/landmark_dive.h"

namespace divelab::kinematics {
namespace {

using L = Landmark;

constexpr std::array<L, 6> kLegs = {L::kKneeR, L::kAnkleR, L::kToeR,
                                    L::kKneeL, L::kAnkleL, L::kToeL};

// Every landmark a pose model's confidence: below 1, so the body model fits it.
void AsAPoseModelsTrack(LandmarkTrack& track) {
  for (auto& c : track.confidence)
    for (double& v : c) v = 0.9;
}

// Both legs mirrored about the hip's height in frames [from, to]: pointing
// up as far as they truly hang down, each limb its own length.
void LegsReadUpward(LandmarkTrack& track, size_t from, size_t to) {
  for (size_t k = from; k <= to; ++k) {
    const double hip = track.y_m[Index(L::kHipR)][k];
    for (L l : kLegs) track.y_m[Index(l)][k] = 2 * hip - track.y_m[Index(l)][k];
  }
}

int FirstTimeAtOrAfter(const std::vector<double>& t, double s) {
  for (size_t k = 0; k < t.size(); ++k)
    if (t[k] >= s - 1e-9) return static_cast<int>(k);
  return -1;
}

TEST(MisreadLegs, ALegReadPointingUpBeforeTakeOffIsSetAsideAndNoOther) {
  const synth::LandmarkDive dive = synth::MakeLandmarkDive({});
  LandmarkTrack track = dive.track;
  AsAPoseModelsTrack(track);
  const int takeoff = FirstTimeAtOrAfter(track.time_s, dive.truth.takeoff_s) - 1;
  ASSERT_GT(takeoff, 40);
  LegsReadUpward(track, 5, 25);
  PreparedLandmarks prepared = PrepareLandmarks({}, track);
  const LegMisreads misread =
      SetAsideLegsAboveTheHips(0.35, takeoff, track.y_m[Index(L::kHipR)], prepared);
  // The hurdle's lifted knee and the press's bent legs keep the ankles down:
  // only the misread frames, each with its six leg samples. The run's first
  // and last frames, where the legs flip, may have gone before this check as
  // continuity outliers; either way no leg of the run is left to the fit.
  EXPECT_GE(misread.frames, 19);
  EXPECT_LE(misread.frames, 21);
  EXPECT_EQ(misread.samples, misread.frames * 6);
  for (size_t k = 0; k < track.size(); ++k) {
    if (k < 5 || k > 25) {
      EXPECT_EQ(misread.frame[k], 0) << "frame " << k;
    }
    if (k > 5 && k < 25) {
      EXPECT_EQ(misread.frame[k], 1) << "frame " << k;
    }
    if (k >= 5 && k <= 25) {
      for (L l : kLegs) EXPECT_EQ(prepared.weight[Index(l)][k], 0) << "frame " << k;
      EXPECT_GT(prepared.weight[Index(L::kHipR)][k], 0) << "frame " << k;
    }
  }
  // Off: nothing set aside.
  PreparedLandmarks untouched = PrepareLandmarks({}, track);
  EXPECT_EQ(SetAsideLegsAboveTheHips(0, takeoff, track.y_m[Index(L::kHipR)], untouched).frames, 0);
}

TEST(MisreadLegs, WithTheLegsSetAsideTheHurdleFallsIntoTheBoardAsItDid) {
  // The legs read up over most of the hurdle's fall lift the CG by a third of
  // the body's mass times their length: the fall into the board, measured from
  // the CG's parabola, comes out wrong. Set aside, the fit bridges the legs
  // from the frames around and the touchdown velocity is the truth's within
  // the fit's own uncertainty (4 sd) and 3 % of it.
  synth::LandmarkDiveOptions so;
  so.landmark_noise_sd_m = 0.005;
  const synth::LandmarkDive dive = synth::MakeLandmarkDive(so);
  LandmarkTrack track = dive.track;
  AsAPoseModelsTrack(track);
  // As the demo's BlazePose reads them: both legs up, then one, then both.
  LegsReadUpward(track, 8, 14);
  LegsReadUpward(track, 24, 30);
  for (size_t k = 15; k <= 23; ++k) {
    const double hip = track.y_m[Index(L::kHipR)][k];
    for (L l : {L::kKneeR, L::kAnkleR, L::kToeR})
      track.y_m[Index(l)][k] = 2 * hip - track.y_m[Index(l)][k];
  }
  KinematicsOptions ko;
  ko.landmark_smoothing = LandmarkSmoothing::kModel;
  const Kinematics fixed = ComputeKinematics(ko, track);
  ASSERT_TRUE(fixed.hurdle.valid);
  // 23 frames read up; the runs' edges may go first as continuity outliers.
  EXPECT_NEAR(fixed.misread_leg_frames, 23, 2);
  const double truth = so.touchdown_vy_m_per_s;
  // The hurdle's fit is referred to the touchdown: its vy0 is the fall into the board.
  const double vy = fixed.hurdle.vy0_m_per_s;
  EXPECT_NEAR(vy, truth, std::max(4 * fixed.hurdle.vy0_sd_m_per_s, 0.03 * std::abs(truth)));

  ko.input.min_leg_drop_fraction = 0;
  const Kinematics misled = ComputeKinematics(ko, track);
  ASSERT_TRUE(misled.hurdle.valid);
  EXPECT_EQ(misled.misread_leg_frames, 0);
  EXPECT_GT(std::abs(misled.hurdle.vy0_m_per_s - truth), 2 * std::abs(vy - truth));
}

// A dive with a real somersault: the pike, turning at a constant angular
// momentum, recorded into the water.
synth::LandmarkDive SomersaultingDive(double sample_rate_hz, double angular_momentum) {
  synth::LandmarkDiveOptions so;
  so.flight_position = synth::FlightPosition::kPike;
  so.takeoff_angular_momentum_kg_m2_per_s = angular_momentum;
  so.head_first = true;
  so.kickout_s = 0.75;
  so.flight_s = 1.4;
  so.sample_rate_hz = sample_rate_hz;
  so.landmark_noise_sd_m = 0.005;
  return synth::MakeLandmarkDive(so);
}

TEST(MisreadFlight, ARealSomersaultIsNotMistakenForAMisread) {
  // The tightest, fastest turns a springboard dive makes, at a broadcast
  // frame rate and at a high-speed camera's: the midpoint of two neighbours
  // predicts every frame's trunk and hip within 30 degrees.
  for (const auto& [rate, momentum] : {std::pair{25.0, 40.0}, std::pair{50.0, 40.0},
                                       std::pair{100.0, 19.0}, std::pair{240.0, 40.0}}) {
    const synth::LandmarkDive dive = SomersaultingDive(rate, momentum);
    LandmarkTrack track = dive.track;
    AsAPoseModelsTrack(track);
    // The continuity outliers on, as analyze runs them: their allowance for
    // the motion keeps a fast arm at 25 frames/s.
    PreparedLandmarks prepared = PrepareLandmarks({}, track);
    for (int l = 0; l < kLandmarkCount; ++l)
      EXPECT_EQ(prepared.outlier_samples[l], 0)
          << LandmarkName(static_cast<Landmark>(l)) << ", " << rate << " frames/s";
    const int takeoff = FirstTimeAtOrAfter(track.time_s, dive.truth.takeoff_s);
    const FlightMisreads misread = SetAsideInconsistentFlightFrames(30, takeoff, prepared);
    EXPECT_EQ(misread.frames, 0) << rate << " frames/s, " << momentum << " kg m^2/s";
  }
}

TEST(ContinuityOutliers, AJumpIsJudgedAgainstWhatTheFrameRateLetsTheMotionGive) {
  // The whole body read 0.5 m off for one frame, mid-flight (its segments
  // intact, so that only the continuity check can see it): at 100 frames/s
  // no landmark moves that far off its neighbours (0.255 m allowed); at 25
  // frames/s the motion's allowance (0.84 m in all) keeps it, and a 1.5 m
  // jump goes.
  for (const auto& [rate, jump_m, removed] :
       {std::tuple{100.0, 0.5, true}, std::tuple{25.0, 0.5, false}, std::tuple{25.0, 1.5, true}}) {
    const synth::LandmarkDive dive = SomersaultingDive(rate, 19);
    LandmarkTrack track = dive.track;
    AsAPoseModelsTrack(track);
    const auto k =
        static_cast<size_t>(FirstTimeAtOrAfter(track.time_s, dive.truth.takeoff_s + 0.3));
    for (int l = 0; l < kLandmarkCount; ++l) track.x_m[l][k] += jump_m;
    const PreparedLandmarks prepared = PrepareLandmarks({}, track);
    for (int l = 0; l < kLandmarkCount; ++l)
      EXPECT_EQ(prepared.outlier_samples[l], removed ? 1 : 0)
          << LandmarkName(static_cast<Landmark>(l)) << ": " << jump_m << " m at " << rate
          << " frames/s";
  }
}

TEST(MisreadFlight, AStretchReadUpsideDownIsSetAsideAndTheRestOfTheFlightKept) {
  const synth::LandmarkDive dive = SomersaultingDive(100, 19);
  LandmarkTrack track = dive.track;
  AsAPoseModelsTrack(track);
  const int takeoff = FirstTimeAtOrAfter(track.time_s, dive.truth.takeoff_s);
  // From 0.5 s into the flight, every other frame misread as BlazePose
  // misreads the upside-down rendered diver: the body turned about the CG by
  // 60 to 150 degrees (more, then less, each time) and the legs folded
  // onto the trunk; the frames between them as they are.
  const int from = takeoff + 50, to = takeoff + 70;
  for (int k = from; k <= to; k += 2) {
    const auto ku = static_cast<size_t>(k);
    const double cx = dive.truth.cg_x_m[ku], cy = dive.truth.cg_y_m[ku];
    const double hx = track.x_m[Index(L::kHipR)][ku], hy = track.y_m[Index(L::kHipR)][ku];
    for (L l : kLegs) {
      // Folded: the leg mirrored through the hip, onto the trunk's side.
      track.x_m[Index(l)][ku] = 2 * hx - track.x_m[Index(l)][ku];
      track.y_m[Index(l)][ku] = 2 * hy - track.y_m[Index(l)][ku];
    }
    static constexpr std::array<double, 11> kTurnDeg = {60, 150, 70, 140, 80, 130,
                                                        65, 145, 75, 135, 90};
    const double a = kTurnDeg[static_cast<size_t>((k - from) / 2)] * std::numbers::pi / 180;
    for (int l = 0; l < kLandmarkCount; ++l) {
      const double dx = track.x_m[l][ku] - cx, dy = track.y_m[l][ku] - cy;
      track.x_m[l][ku] = cx + dx * std::cos(a) - dy * std::sin(a);
      track.y_m[l][ku] = cy + dx * std::sin(a) + dy * std::cos(a);
    }
  }
  // The continuity outliers would catch most of these misreads first; off,
  // so that this check is seen on its own.
  InputOptions io;
  io.reject_outliers = false;
  PreparedLandmarks prepared = PrepareLandmarks(io, track);
  const FlightMisreads misread = SetAsideInconsistentFlightFrames(30, takeoff, prepared);
  // Every misread frame goes, and inside the stretch the frames between them
  // too (most of the frames around are misread: the pose model has lost the
  // body's shape there); the frames more than the window's half (5 frames)
  // away stay.
  for (int k = from; k <= to; ++k) {
    if ((k - from) % 2 == 0 || (k >= from + 4 && k <= to - 4)) {
      EXPECT_EQ(misread.frame[static_cast<size_t>(k)], 1) << "frame " << k;
      EXPECT_EQ(prepared.lost[static_cast<size_t>(k)], 1) << "frame " << k;
    }
  }
  for (int k = takeoff; k < static_cast<int>(track.size()); ++k) {
    if (k < from - 5 || k > to + 5) {
      EXPECT_EQ(misread.frame[static_cast<size_t>(k)], 0) << "frame " << k;
    }
  }
}

TEST(Entry, IsWhereTheNearSideGoesInNotAFarPointFittedOffIt) {
  // A jump into the water feet first. Seen from the side both feet go in at
  // one place; the far toe read a hand's breadth further out and lower
  // through the flight (the side the pose model sees worst) must not move it.
  synth::LandmarkDiveOptions so;
  so.flight_s = 1.4;  // recorded into the water
  const synth::LandmarkDive dive = synth::MakeLandmarkDive(so);
  KinematicsOptions ko;
  ko.entry.board_height_above_water_m = 1.0;
  const Kinematics as_seen = ComputeKinematics(ko, dive.track);
  ASSERT_TRUE(as_seen.entry.valid);
  LandmarkTrack track = dive.track;
  for (size_t k = 0; k < track.size(); ++k) {
    if (track.time_s[k] <= dive.truth.takeoff_s) continue;
    track.x_m[Index(L::kToeL)][k] += 0.1;
    track.y_m[Index(L::kToeL)][k] -= 0.05;
  }
  const Kinematics misread = ComputeKinematics(ko, track);
  ASSERT_TRUE(misread.entry.valid);
  EXPECT_EQ(misread.entry.point, as_seen.entry.point);
  EXPECT_NE(misread.entry.point, "toe_l");
  EXPECT_NEAR(misread.entry.distance_m, as_seen.entry.distance_m, 0.005);
  EXPECT_NEAR(misread.entry.time_s, as_seen.entry.time_s, 0.002);
}

// The near foot read pointing up for the last frames of the flight (a toe
// the pose model put above the ankle): the ankle goes in first, and the
// entry's sd holds half the foot's length, since where the toes went in is
// not known; the distance is within it of the one measured from the toes.
TEST(Entry, AWristOrAnkleInFirstIsKnownToHalfTheHandOrFoot) {
  synth::LandmarkDiveOptions so;
  so.flight_s = 1.4;  // recorded into the water
  const synth::LandmarkDive dive = synth::MakeLandmarkDive(so);
  const int toe = Index(L::kToeR), ankle = Index(L::kAnkleR);
  const double foot = 0.130 * so.height_m;
  // In the generator's dive the flight phase ends before the feet reach the
  // water, so the entry is the last poses carried on to it (predicted); a
  // crossing seen in the frames adds the same half segment.
  for (const double below : {0.5, 1.0}) {
    KinematicsOptions ko;
    ko.entry.board_height_above_water_m = below;
    const Kinematics as_seen = ComputeKinematics(ko, dive.track);
    ASSERT_TRUE(as_seen.entry.valid);
    EXPECT_EQ(as_seen.entry.point.rfind("toe", 0), 0u) << as_seen.entry.point;
    EXPECT_LT(as_seen.entry.distance_sd_m, 0.1);
    LandmarkTrack track = dive.track;
    for (size_t k = 0; k < track.size(); ++k) {
      if (track.time_s[k] < as_seen.entry.time_s - 0.3) continue;
      track.x_m[toe][k] = track.x_m[ankle][k];
      track.y_m[toe][k] = track.y_m[ankle][k] + foot;
    }
    const Kinematics misread = ComputeKinematics(ko, track);
    ASSERT_TRUE(misread.entry.valid);
    EXPECT_TRUE(misread.entry.predicted) << below;
    EXPECT_EQ(misread.entry.point, "ankle_r") << below;
    EXPECT_GE(misread.entry.distance_sd_m, 0.5 * foot * 0.9) << below;
    EXPECT_LE(std::abs(misread.entry.distance_m - as_seen.entry.distance_m),
              2 * misread.entry.distance_sd_m)
        << below << ": " << misread.entry.distance_m << " +- " << misread.entry.distance_sd_m
        << " against " << as_seen.entry.distance_m;
  }
}

TEST(MisreadFlight, AnEntryPredictedFarBeyondTheLastPoseHasATimeButNoPlace) {
  // The pose lost for the last 0.4 s before the water, after the pike and
  // before the kick-out: the body last seen is not the one that goes in.
  const synth::LandmarkDive dive = SomersaultingDive(100, 19);
  LandmarkTrack track = dive.track;
  AsAPoseModelsTrack(track);
  const double last_seen_s = dive.truth.takeoff_s + 0.62;
  track.pose.assign(track.size(), PoseStatus::kSeen);
  for (size_t k = 0; k < track.size(); ++k) {
    if (track.time_s[k] <= last_seen_s) continue;
    track.pose[k] = PoseStatus::kLost;
    for (int l = 0; l < kLandmarkCount; ++l) {
      track.x_m[l][k] = track.y_m[l][k] = std::numeric_limits<double>::quiet_NaN();
      track.confidence[l][k] = 0;
    }
  }
  KinematicsOptions ko;
  ko.landmark_smoothing = LandmarkSmoothing::kModel;
  ko.entry.board_height_above_water_m = 1.0;
  const Kinematics k = ComputeKinematics(ko, track);
  ASSERT_TRUE(k.entry.valid);
  EXPECT_TRUE(k.entry.predicted);
  EXPECT_TRUE(k.entry.body_unknown);
  EXPECT_TRUE(std::isnan(k.entry.distance_m));
  EXPECT_TRUE(std::isnan(k.entry.body_angle_deg));
  EXPECT_GT(k.entry.time_s, last_seen_s + ko.flight.max_entry_prediction_s);

  // Allowed to predict that far, it gives a place again.
  KinematicsOptions allowed = ko;
  allowed.flight.max_entry_prediction_s = 3;
  const Kinematics far = ComputeKinematics(allowed, track);
  ASSERT_TRUE(far.entry.valid);
  EXPECT_FALSE(far.entry.body_unknown);
  EXPECT_TRUE(std::isfinite(far.entry.distance_m));
  EXPECT_NEAR(far.entry.time_s, k.entry.time_s, 1e-9);

  // With the dive known (head first), the time is a straight body's going
  // in hands first, reaching as far from the CG as on the board: within
  // 0.03 s of where the generated body's fingertips reach the water (the
  // reach is measured, the body at the entry a little out of the vertical:
  // a few centimetres at 6 m/s), where the piked body last seen is carried
  // in late.
  double truth_s = std::numeric_limits<double>::quiet_NaN();
  for (size_t i = 0; i < dive.track.size() && std::isnan(truth_s); ++i) {
    if (dive.track.time_s[i] < dive.truth.takeoff_s + 0.3) continue;
    for (L l : {L::kFingertipR, L::kFingertipL})
      if (dive.track.y_m[Index(l)][i] <= -1.0) truth_s = dive.track.time_s[i];
  }
  ASSERT_TRUE(std::isfinite(truth_s));
  KinematicsOptions known = ko;
  known.dive = ParseDiveCode("101B");
  const Kinematics straight = ComputeKinematics(known, track);
  ASSERT_TRUE(straight.entry.valid);
  EXPECT_TRUE(straight.entry.body_unknown);
  std::cout << "entry: fingertips in the water at " << truth_s << " s; straight body "
            << straight.entry.time_s << " s, the body last seen carried in " << k.entry.time_s
            << " s\n";
  EXPECT_NEAR(straight.entry.time_s, truth_s, 0.03);
  EXPECT_GT(std::abs(k.entry.time_s - truth_s), std::abs(straight.entry.time_s - truth_s));
}

// The config key an options check names ("" when it passes).
std::string KeyOf(const std::function<void()>& check) {
  try {
    check();
  } catch (const Error& e) {
    return e.context().key;
  }
  return "";
}

TEST(MisreadOptions, OutOfRangeNameTheirKeys) {
  InputOptions legs;
  legs.min_leg_drop_fraction = 1.5;
  EXPECT_EQ(KeyOf([&] { legs.Check(); }), "input.min_leg_drop_fraction");
  InputOptions flight;
  flight.max_flight_pose_jump_deg = -1;
  EXPECT_EQ(KeyOf([&] { flight.Check(); }), "input.max_flight_pose_jump_deg");
  InputOptions motion;
  motion.max_landmark_acceleration_m_per_s2 = -1;
  EXPECT_EQ(KeyOf([&] { motion.Check(); }), "input.max_landmark_acceleration_m_per_s2");
  FlightOptions entry;
  entry.max_entry_prediction_s = -0.1;
  EXPECT_EQ(KeyOf([&] { entry.Check(); }), "flight.max_entry_prediction_s");
  EXPECT_EQ(KeyOf([] { InputOptions{}.Check(); }), "");
}

}  // namespace
}  // namespace divelab::kinematics
