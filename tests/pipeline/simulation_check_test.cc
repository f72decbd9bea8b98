// The simulation against the video: what counts as reproducing the dive.
#include <gtest/gtest.h>

#include "pipeline/analyze.h"

namespace divelab::pipeline {
namespace {

// The video's side: a take-off at 0.86 s at +4.85 m/s, the tip 0.53 m down.
kinematics::Kinematics Video() {
  kinematics::Kinematics k;
  k.flight.valid = true;
  k.flight.vy0_m_per_s = 4.85;
  k.phases.touchdown = {.time_s = 0.40, .frame = 40, .index = 40, .observed = true};
  k.phases.max_depression = {.time_s = 0.71, .frame = 71, .index = 71, .observed = true};
  k.phases.takeoff = {.time_s = 0.86, .frame = 86, .index = 86, .observed = true};
  k.board_tip_y_m.assign(100, 0.0);
  for (int i = 40; i <= 86; ++i) k.board_tip_y_m[static_cast<size_t>(i)] = i == 71 ? -0.53 : -0.2;
  return k;
}

simulate::TakeoffState Simulated(double vy, double takeoff_s, double depression_m) {
  simulate::TakeoffState s;
  s.cg_vy_m_per_s = vy;
  s.takeoff_s = takeoff_s;
  s.max_depression_m = depression_m;
  return s;
}

TEST(SimulationCheck, AClosePerformanceReproducesTheDiveAndSaysHowClose) {
  const auto c = CompareSimulation({}, Simulated(4.70, 0.83, -0.45), Video());
  EXPECT_TRUE(c.reproduces) << c.sentence;
  EXPECT_NEAR(c.takeoff_vy_error, (4.70 - 4.85) / 4.85, 1e-12);
  EXPECT_NEAR(c.takeoff_time_error_s, -0.03, 1e-12);
  EXPECT_NEAR(c.depression_error, (-0.45 + 0.53) / -0.53, 1e-12);
  EXPECT_NE(c.sentence.find("reproduces the take-off velocity to 3 %"), std::string::npos)
      << c.sentence;
}

TEST(SimulationCheck, EachMissNamesItsThresholdKey) {
  const simulate::ReproductionCheck check;
  // Going down: the demo dive's simulation from the per-landmark spline.
  const auto down = CompareSimulation(check, Simulated(-3.69, 0.435, -0.02), Video());
  EXPECT_FALSE(down.reproduces);
  EXPECT_NE(down.sentence.find("going down"), std::string::npos) << down.sentence;
  EXPECT_NE(down.sentence.find("withheld"), std::string::npos) << down.sentence;
  // 12 % slow, 0.06 s early, the board bending 40 % less.
  const auto slow = CompareSimulation(check, Simulated(4.27, 0.80, -0.32), Video());
  EXPECT_FALSE(slow.reproduces);
  for (const char* key :
       {"max_takeoff_vy_error", "max_takeoff_time_error_s", "max_depression_error"})
    EXPECT_NE(slow.sentence.find(key), std::string::npos) << key << ": " << slow.sentence;
  // The thresholds are the config's.
  simulate::ReproductionCheck loose;
  loose.max_takeoff_vy_error = 0.2;
  loose.max_takeoff_time_error_s = 0.1;
  loose.max_depression_error = 0.5;
  EXPECT_TRUE(CompareSimulation(loose, Simulated(4.27, 0.80, -0.32), Video()).reproduces);
}

TEST(SimulationCheck, WithoutAFlightThereIsNothingToReproduce) {
  kinematics::Kinematics k = Video();
  k.flight.valid = false;
  const auto c = CompareSimulation({}, Simulated(4.8, 0.86, -0.53), k);
  EXPECT_FALSE(c.reproduces);
  EXPECT_NE(c.sentence.find("no take-off velocity"), std::string::npos) << c.sentence;
}

}  // namespace
}  // namespace divelab::pipeline
