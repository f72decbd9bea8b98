// A clock that is not real time, seen through a right scale: the flight's
// fall is g over the slowing squared, and the kinematics' warning says which
// frame rate would make the clip real time.
#include <gtest/gtest.h>

#include <string>

#include "kinematics/kinematics.h"
#include "synth/landmark_dive.h"

namespace divelab::kinematics {
namespace {

TEST(FlightClock, ASlowClockIsNamedWithTheRateThatMakesItRealTime) {
  auto dive = synth::MakeLandmarkDive(synth::LandmarkDiveOptions{});  // 100 fps
  for (double& t : dive.track.time_s) t *= 1.5;  // read as 66.7 fps: slow motion at 1/1.5
  const Kinematics k = ComputeKinematics(KinematicsOptions{}, dive.track);
  std::string warning;
  for (const auto& w : k.warnings)
    if (w.find("far from 9.81") != std::string::npos) warning = w;
  ASSERT_FALSE(warning.empty()) << "no warning about the fall";
  EXPECT_NE(warning.find("slow motion at about 1/1.5"), std::string::npos) << warning;
  EXPECT_NE(warning.find("video.frame_rate_hz 100 would make it real time"), std::string::npos)
      << warning;
  // In real time: no such warning.
  const auto real = synth::MakeLandmarkDive(synth::LandmarkDiveOptions{});
  for (const auto& w : ComputeKinematics(KinematicsOptions{}, real.track).warnings)
    EXPECT_EQ(w.find("far from 9.81"), std::string::npos) << w;
}

}  // namespace
}  // namespace divelab::kinematics
