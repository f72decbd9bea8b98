// Landmarks over time: swaps fixed, short gaps filled and flagged, long gaps named.
#include <gtest/gtest.h>

#include <cmath>

#include "digitize/tracking.h"
#include "synth/landmark_dive.h"

namespace divelab::digitize {
namespace {

LandmarkTrack Dive() {
  synth::LandmarkDiveOptions o;
  o.sample_rate_hz = 100;
  auto d = synth::MakeLandmarkDive(o);
  // Offset the left limbs a little so left and right differ (in the
  // synthetic side view they coincide).
  for (int l : {Index(Landmark::kElbowL), Index(Landmark::kWristL), Index(Landmark::kFingertipL),
                Index(Landmark::kKneeL), Index(Landmark::kAnkleL), Index(Landmark::kToeL)}) {
    for (auto& x : d.track.x_m[l]) x += 0.12;
  }
  return d.track;
}

TEST(CleanTrack, ExchangesSwappedLimbsBack) {
  const LandmarkTrack truth = Dive();
  LandmarkTrack t = truth;
  for (std::size_t i = 40; i < 60; ++i) {
    for (auto [r, l] : {std::pair{Landmark::kKneeR, Landmark::kKneeL},
                        {Landmark::kAnkleR, Landmark::kAnkleL},
                        {Landmark::kToeR, Landmark::kToeL}}) {
      std::swap(t.x_m[Index(r)][i], t.x_m[Index(l)][i]);
      std::swap(t.y_m[Index(r)][i], t.y_m[Index(l)][i]);
    }
  }
  const auto report = CleanTrack(t, {});
  // Each frame of the swapped stretch is exchanged back (compared with the
  // corrected frame before it).
  ASSERT_EQ(report.swapped_frames.size(), 20u);
  EXPECT_EQ(report.swapped_frames.front(), 40);
  EXPECT_EQ(report.swapped_frames.back(), 59);
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(t.x_m[Index(Landmark::kKneeR)][i], truth.x_m[Index(Landmark::kKneeR)][i]) << i;
  }
}

TEST(CleanTrack, FillsShortGapsAndFlagsThem) {
  const LandmarkTrack truth = Dive();
  LandmarkTrack t = truth;
  const int w = Index(Landmark::kHipR);
  for (std::size_t i = 20; i < 26; ++i) t.x_m[w][i] = t.y_m[w][i] = NAN;  // 0.06 s
  const auto report = CleanTrack(t, {});
  EXPECT_EQ(report.filled_samples, 6);
  for (std::size_t i = 20; i < 26; ++i) {
    EXPECT_EQ(t.filled[w][i], 1);
    // The hip in the hurdle flight moves smoothly: the cubic fill is within
    // a few millimetres over 0.06 s.
    EXPECT_NEAR(t.x_m[w][i], truth.x_m[w][i], 0.005);
    EXPECT_NEAR(t.y_m[w][i], truth.y_m[w][i], 0.005);
  }
  EXPECT_EQ(t.filled[w][19], 0);
  EXPECT_TRUE(report.warnings.empty());
}

TEST(CleanTrack, LeavesLongGapsAndNamesTheFrames) {
  LandmarkTrack t = Dive();
  const int k = Index(Landmark::kToeL);
  for (std::size_t i = 50; i < 80; ++i) t.x_m[k][i] = t.y_m[k][i] = NAN;  // 0.3 s
  const auto report = CleanTrack(t, {});
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("toe_l is missing in frames 50-79"), std::string::npos)
      << report.warnings[0];
  EXPECT_TRUE(std::isnan(t.x_m[k][60]));
}

}  // namespace
}  // namespace divelab::digitize
