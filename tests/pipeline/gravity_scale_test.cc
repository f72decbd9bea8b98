#include "pipeline/gravity_scale.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "capture/calibration.h"
#include "core/error.h"
#include "synth/landmark_dive.h"

namespace divelab::pipeline {
namespace {

// The synthetic forward dive (metres, board tip at the origin) seen by a
// camera of kScale m/px with the tip at kTip: its pixels only.
constexpr double kScale = 0.0071;
const cv::Point2d kTip(640, 360);

LandmarkTrack InPixels(LandmarkTrack t) {
  for (int l = 0; l < kLandmarkCount; ++l) {
    t.x_px[l].resize(t.size());
    t.y_px[l].resize(t.size());
    for (size_t k = 0; k < t.size(); ++k) {
      t.x_px[l][k] = kTip.x + t.x_m[l][k] / kScale;
      t.y_px[l][k] = kTip.y - t.y_m[l][k] / kScale;
      t.x_m[l][k] = t.y_m[l][k] = std::nan("");
    }
  }
  t.board_tip_x_m.clear();  // no tag on the board
  t.board_tip_y_m.clear();
  return t;
}

TEST(GravityScale, TheFlightsFallGivesTheScaleAndTheGivenTipTheOrigin) {
  synth::LandmarkDiveOptions so;
  so.height_m = 1.60;  // not the first guess's stature
  const auto dive = synth::MakeLandmarkDive(so);
  LandmarkTrack t = InPixels(dive.track);
  PipelineOptions o;
  o.calibration.board_tip_px = kTip;
  const GravityScale g = ScaleFromFlight(o, {1280, 720}, t);
  // Noise-free landmarks: the spline's fall is g to a fraction of a per cent,
  // and the sd holds the pose model's 1.5 cm drift over the flight.
  EXPECT_NEAR(g.scale_m_per_px / kScale, 1.0, 0.005);
  EXPECT_GT(g.scale_sd_m_per_px, 0.0);
  // This flight is 0.5 s long: a 1.5 cm bow in it is 5 % of g.
  EXPECT_LT(g.scale_sd_m_per_px / g.scale_m_per_px, 0.10);
  EXPECT_LE(std::abs(g.scale_m_per_px - kScale), 2 * g.scale_sd_m_per_px);
  EXPECT_GT(std::abs(g.provisional_m_per_px / kScale - 1), 0.05);  // 1.60 m, guessed 1.75
  EXPECT_EQ(g.calibration.scale_source, "gravity");
  const int hip = Index(Landmark::kHipR);
  for (size_t k = 0; k < t.size(); k += 20) {
    EXPECT_NEAR(t.x_m[hip][k], dive.track.x_m[hip][k], 0.02) << k;
    EXPECT_NEAR(t.y_m[hip][k], dive.track.y_m[hip][k], 0.02) << k;
  }
}

// Without the tip's pixel the phases could not place the board: an error,
// which suggests the toes' pixel where the CG shows the board taking them.
TEST(GravityScale, WithoutTheTipItIsAnErrorThatSuggestsOne) {
  const auto dive = synth::MakeLandmarkDive(synth::LandmarkDiveOptions{});
  LandmarkTrack t = InPixels(dive.track);
  PipelineOptions o;
  o.simulate.board_selection.contact_m = 0;  // the generator lands the toes on the tip
  try {
    ScaleFromFlight(o, {1280, 720}, t);
    ADD_FAILURE() << "scaled without a board tip";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("calibration.board_tip"), std::string::npos) << what;
    const auto x = what.find("x_px: "), y = what.find("y_px: ");
    ASSERT_NE(x, std::string::npos) << what;
    ASSERT_NE(y, std::string::npos) << what;
    // Within 0.1 m of the tip (14 px): the toes at the touchdown and take-off
    // the CG finds, a frame or two off.
    EXPECT_NEAR(std::stod(what.substr(x + 6)), kTip.x, 14) << what;
    EXPECT_NEAR(std::stod(what.substr(y + 6)), kTip.y, 14) << what;
  }
}

TEST(GravityScale, AClipWithoutAFlightIsAnErrorNamingTheKey) {
  const auto dive = synth::MakeLandmarkDive(synth::LandmarkDiveOptions{});
  LandmarkTrack t = InPixels(dive.track);
  // Cut at touchdown: the hurdle's top and the board, no flight after it.
  const size_t keep = static_cast<size_t>(0.4 * static_cast<double>(t.size()));
  t.time_s.resize(keep);
  t.frame.resize(keep);
  for (int l = 0; l < kLandmarkCount; ++l) {
    for (auto* v : {&t.x_m[l], &t.y_m[l], &t.confidence[l], &t.x_px[l], &t.y_px[l]})
      v->resize(keep);
  }
  PipelineOptions o;
  o.calibration.board_tip_px = kTip;
  try {
    ScaleFromFlight(o, {1280, 720}, t);
    ADD_FAILURE() << "scaled a clip without a flight";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("calibration.scale"), std::string::npos) << e.what();
  }
}

// The generator's dive of a diver `height_m` tall, and the options that
// give the tip's pixel and that height.
synth::LandmarkDive DiveOfHeight(double height_m) {
  synth::LandmarkDiveOptions so;
  so.height_m = height_m;
  return synth::MakeLandmarkDive(so);
}

PipelineOptions TipAndHeight(double height_m) {
  PipelineOptions o;
  o.calibration.board_tip_px = kTip;
  o.kinematics.athlete.height_m = height_m;
  return o;
}

// The athlete's height and an average body's proportions (the generator's
// body has them): the scale within its 5 % sd; told a height 10 % too
// tall, a scale 10 % too large, still "within" the proportions' sd — which
// is why the fall, where there is one, is the better source.
TEST(StatureScale, TheAthletesHeightGivesTheScaleWithinItsSd) {
  const auto dive = DiveOfHeight(1.60);
  PipelineOptions o = TipAndHeight(1.60);
  o.calibration.scale = capture::ScaleSource::kStature;
  LandmarkTrack t = InPixels(dive.track);
  const GravityScale g = ScaleWithoutTargets(o, {1280, 720}, t);
  EXPECT_EQ(g.source, "stature");
  EXPECT_EQ(g.calibration.scale_source, "stature");
  EXPECT_NEAR(g.scale_sd_m_per_px / g.scale_m_per_px, 0.05, 0.002);
  EXPECT_LE(std::abs(g.scale_m_per_px - kScale), 2 * g.scale_sd_m_per_px);
  EXPECT_NEAR(g.scale_m_per_px / kScale, 1.0,
              0.02);  // the generator's proportions are the average's
  const int hip = Index(Landmark::kHipR);
  EXPECT_NEAR(t.y_m[hip][0], dive.track.y_m[hip][0], 0.05);
  o.kinematics.athlete.height_m = 1.76;
  LandmarkTrack tall = InPixels(dive.track);
  EXPECT_NEAR(ScaleWithoutTargets(o, {1280, 720}, tall).scale_m_per_px / g.scale_m_per_px, 1.1,
              1e-9);
  // Without a height: an error naming the key.
  o.kinematics.athlete.height_m = 0;
  LandmarkTrack none = InPixels(dive.track);
  try {
    ScaleWithoutTargets(o, {1280, 720}, none);
    ADD_FAILURE() << "a stature scale without the stature";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "athlete.height_m") << e.what();
  }
}

// Bodies built unlike the average (issue 26, section 6): legs, trunk and
// arms up to 5 % longer or shorter at the same height. The stature's scale
// is off by the ankle-to-shoulder chain's departure (legs 5 % long: the
// chain 3.2 % long in pixels, the scale 3.1 % small),
// and within its stated sd (the proportions' 5 %) for every one of them.
TEST(StatureScale, BodiesOfOtherProportionsAreWithinTheStatedSd) {
  struct Body {
    double legs, trunk, arms;
  };
  for (const Body b :
       {Body{1.05, 1.0, 1.0}, Body{0.95, 1.0, 1.0}, Body{1.0, 1.05, 0.95}, Body{1.0, 0.95, 1.05},
        Body{1.05, 1.05, 1.05}, Body{0.95, 0.95, 0.95}, Body{1.05, 0.95, 1.0}}) {
    synth::LandmarkDiveOptions so;
    so.height_m = 1.60;
    so.leg_length_factor = b.legs;
    so.trunk_length_factor = b.trunk;
    so.arm_length_factor = b.arms;
    const auto dive = synth::MakeLandmarkDive(so);
    PipelineOptions o = TipAndHeight(1.60);
    o.calibration.scale = capture::ScaleSource::kStature;
    LandmarkTrack t = InPixels(dive.track);
    const GravityScale g = ScaleWithoutTargets(o, {1280, 720}, t);
    // The chain's departure from the average's 0.779 of the height.
    const double chain = (0.491 * b.legs + 0.288 * b.trunk) / 0.779;
    EXPECT_NEAR(g.scale_m_per_px / kScale, 1 / chain, 0.01) << b.legs << " " << b.trunk;
    // (Legs and trunk both 5 % off is the sd exactly: noise-free landmarks
    // add no scatter of their own; hence the rounding's allowance.)
    EXPECT_LE(std::abs(g.scale_m_per_px - kScale), g.scale_sd_m_per_px * (1 + 1e-9))
        << "legs " << b.legs << ", trunk " << b.trunk << ", arms " << b.arms << ": "
        << g.scale_m_per_px << " +- " << g.scale_sd_m_per_px;
  }
}

// Both sources: combined when they agree; when the timestamps are not real
// time the fall's scale moves as the square of the error and the two
// disagree, with the time base named.
TEST(StatureScale, TheFallAndTheStatureAreCombinedOrTheirDisagreementNamesTheTimeBase) {
  const auto dive = DiveOfHeight(1.60);
  const PipelineOptions o = TipAndHeight(1.60);
  LandmarkTrack t = InPixels(dive.track);
  const GravityScale both = ScaleWithoutTargets(o, {1280, 720}, t);
  EXPECT_EQ(both.source, "gravity+stature");
  ASSERT_TRUE(both.stature);
  LandmarkTrack alone = InPixels(dive.track);
  const GravityScale fall = ScaleFromFlight(o, {1280, 720}, alone);
  EXPECT_LT(both.scale_sd_m_per_px, fall.scale_sd_m_per_px);
  EXPECT_NEAR(both.scale_m_per_px / kScale, 1.0, 0.005);
  EXPECT_TRUE(both.disagreement.empty());
  // The clip's clock at 0.8 of real time (a file that says 125 fps for a
  // 100 fps recording; within what an average body's size can tell, see
  // below): the fall is 1 / 0.64 as fast, its scale 0.64 times.
  LandmarkTrack fast = InPixels(dive.track);
  for (double& time : fast.time_s) time *= 0.8;
  const GravityScale off = ScaleWithoutTargets(o, {1280, 720}, fast);
  EXPECT_EQ(off.source, "gravity");
  EXPECT_NE(off.disagreement.find("faster than real time"), std::string::npos) << off.disagreement;
  EXPECT_NE(off.disagreement.find("video.frame_rate_hz"), std::string::npos) << off.disagreement;
}

// A clock that is not real time — a phone's slow motion written at its
// playback rate — is named before any metres are made from it: the fall in
// frames, at an average body's size, is g over the slowing squared.
TEST(StatureScale, AClipThatIsNotRealTimeIsAnErrorNamingTheFrameRate) {
  const auto dive = synth::MakeLandmarkDive(synth::LandmarkDiveOptions{});  // 100 fps
  PipelineOptions o;
  o.calibration.board_tip_px = kTip;
  for (const auto& [stretch, says] : std::vector<std::pair<double, std::string>>{
           {4.0, "slow motion at about 1/4"}, {0.5, "2.0 times faster than real time"}}) {
    LandmarkTrack t = InPixels(dive.track);
    for (double& time : t.time_s) time *= stretch;
    try {
      ScaleWithoutTargets(o, {1280, 720}, t);
      ADD_FAILURE() << "scaled a clip whose clock is " << stretch << " times real time";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.context().key, "video.frame_rate_hz") << what;
      EXPECT_NE(what.find(says), std::string::npos) << what;
      EXPECT_NE(what.find("about 100"), std::string::npos) << what;  // the rate it was filmed at
    }
  }
  // Real time passes.
  LandmarkTrack t = InPixels(dive.track);
  EXPECT_NO_THROW(ScaleWithoutTargets(o, {1280, 720}, t));
}

// A camera turned about its axis (a phone held askew): the fall's direction
// in the picture gives the vertical, and the plane's axes are turned to it;
// a camera square to the vertical is left as it is.
TEST(GravityScale, TheFallGivesTheVerticalOfATurnedCamera) {
  synth::LandmarkDiveOptions so;
  so.flight_s = 0.9;  // the whole flight, as a dive's clip has it
  const auto dive = synth::MakeLandmarkDive(so);
  PipelineOptions o;
  o.calibration.board_tip_px = kTip;
  const double roll = 4.0 * std::numbers::pi / 180, cr = std::cos(roll), sr = std::sin(roll);
  LandmarkTrack t = InPixels(dive.track);
  for (int l = 0; l < kLandmarkCount; ++l) {
    for (size_t k = 0; k < t.size(); ++k) {
      // The image's down turned toward its right by the roll.
      const double x = dive.track.x_m[l][k], y = dive.track.y_m[l][k];
      t.x_px[l][k] = kTip.x + (cr * x - sr * y) / kScale;
      t.y_px[l][k] = kTip.y + (-sr * x - cr * y) / kScale;
    }
  }
  const GravityScale g = ScaleWithoutTargets(o, {1280, 720}, t);
  // The CG the analysis's segment table makes of the landmarks is not the
  // generator's exactly: as the body folds into the pike it bows sideways a
  // little, and turns the fall by 0.4 deg here (hence the 1 deg floor).
  EXPECT_NEAR(g.roll_deg, 4.0, 0.5) << g.roll_measured_deg << " +- " << g.roll_sd_deg;
  EXPECT_NEAR(g.scale_m_per_px / kScale, 1.0, 0.005);
  const int hip = Index(Landmark::kHipR);
  for (size_t k = 0; k < t.size(); k += 20) {
    EXPECT_NEAR(t.x_m[hip][k], dive.track.x_m[hip][k], 0.02) << k;
    EXPECT_NEAR(t.y_m[hip][k], dive.track.y_m[hip][k], 0.02) << k;
  }
  bool said = false;
  for (const auto& w : g.calibration.warnings)
    said = said || w.find("the camera is turned +") != std::string::npos;
  EXPECT_TRUE(said);
  LandmarkTrack square = InPixels(dive.track);
  const GravityScale s = ScaleWithoutTargets(o, {1280, 720}, square);
  EXPECT_EQ(s.roll_deg, 0.0) << s.roll_measured_deg;
  EXPECT_LT(std::abs(s.roll_measured_deg), 1.0);
}

// A known length in the plane of the dive — here 3.5 m of the board from the
// tip back toward the fulcrum, picked to a pixel at each end — gives the
// scale to its stated sd (the ends' 1 px over 493 px and the tape's 5 mm:
// 0.32 %), alone with calibration.scale: length, and beside the fall under
// auto, where the two agree and are combined, or disagree and name the
// clock. Ends outside the picture, or too close together, are errors naming
// the key.
TEST(LengthScale, AKnownLengthInThePlaneGivesTheScaleWithinItsSd) {
  const auto dive = synth::MakeLandmarkDive(synth::LandmarkDiveOptions{});
  PipelineOptions o;
  o.calibration.board_tip_px = kTip;
  o.calibration.scale = capture::ScaleSource::kLength;
  capture::KnownLength& length = o.calibration.length;
  length.metres = 3.5;
  // Each end a picking error within its 1 px sd.
  length.from_px = kTip + cv::Point2d(0.6, -0.4);
  length.to_px = kTip + cv::Point2d(-3.5 / kScale - 0.7, 0.3);
  LandmarkTrack t = InPixels(dive.track);
  const GravityScale g = ScaleWithoutTargets(o, {1280, 720}, t);
  EXPECT_EQ(g.source, "length") << g.scale_m_per_px / kScale << " roll " << g.roll_deg;
  EXPECT_EQ(g.calibration.scale_source, "length");
  // The camera is square, and this flight is half a second long: the CG's
  // sideways bow as the body folds must not read as a turned camera.
  EXPECT_EQ(g.roll_deg, 0.0) << g.roll_measured_deg << " +- " << g.roll_sd_deg;
  ASSERT_TRUE(g.length);
  const double sd = std::hypot(0.005 / 3.5, std::sqrt(2.0) * 1.0 / (3.5 / kScale));
  EXPECT_NEAR(g.scale_sd_m_per_px / g.scale_m_per_px, sd, 2e-5);
  EXPECT_LE(std::abs(g.scale_m_per_px - kScale), 2 * g.scale_sd_m_per_px);
  const int hip = Index(Landmark::kHipR);
  for (size_t k = 0; k < t.size(); k += 20) {
    EXPECT_NEAR(t.x_m[hip][k], dive.track.x_m[hip][k], 0.01) << k;
    EXPECT_NEAR(t.y_m[hip][k], dive.track.y_m[hip][k], 0.01) << k;
  }

  // Under auto, the fall beside it: they agree, and the mean is nearer the
  // length's (the more precise).
  o.calibration.scale = capture::ScaleSource::kAuto;
  LandmarkTrack both = InPixels(dive.track);
  const GravityScale combined = ScaleWithoutTargets(o, {1280, 720}, both);
  EXPECT_EQ(combined.source, "gravity+length");
  EXPECT_TRUE(combined.disagreement.empty());
  EXPECT_LT(combined.scale_sd_m_per_px, g.scale_sd_m_per_px);
  EXPECT_NEAR(combined.scale_m_per_px / kScale, 1.0, 0.005);

  // The clock at 0.8 of real time: the fall's scale is 0.64 of the length's,
  // and the disagreement names the clock and the length's key.
  LandmarkTrack fast = InPixels(dive.track);
  for (double& time : fast.time_s) time *= 0.8;
  const GravityScale off = ScaleWithoutTargets(o, {1280, 720}, fast);
  EXPECT_NE(off.disagreement.find("faster than real time"), std::string::npos) << off.disagreement;
  EXPECT_NE(off.disagreement.find("calibration.length"), std::string::npos) << off.disagreement;

  // An end outside the 1280x720 picture.
  length.to_px = {-20, 360};
  LandmarkTrack outside = InPixels(dive.track);
  try {
    ScaleWithoutTargets(o, {1280, 720}, outside);
    ADD_FAILURE() << "a length with an end outside the picture";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "calibration.length.to_px") << e.what();
  }
  // Ends 10 px apart: too short to scale by.
  length.to_px = length.from_px + cv::Point2d(10, 0);
  try {
    o.calibration.Check();
    ADD_FAILURE() << "a 10 px length";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "calibration.length.to_px") << e.what();
  }
  // calibration.scale: length without one.
  capture::CalibrationOptions none;
  none.scale = capture::ScaleSource::kLength;
  try {
    none.Check();
    ADD_FAILURE() << "calibration.scale: length without a length";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "calibration.length.metres") << e.what();
  }
}

}  // namespace
}  // namespace divelab::pipeline
