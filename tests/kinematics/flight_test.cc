#include "kinematics/flight.h"

#include <gtest/gtest.h>

#include <random>

#include "kinematics/smoothing.h"

namespace divelab::kinematics {
namespace {

TEST(FlightFit, FreeFallWithTwoMillimetreNoise) {
  // A CG in free fall sampled at 100 Hz with 2 mm Gaussian noise.
  const double g = kGravity_m_per_s2, y0 = 1.2, v0 = 4.1, t0 = 0.0;
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<double> t, y, x, w;
  for (int k = 0; k <= 80; ++k) {
    const double tau = k / 100.0;
    t.push_back(t0 + tau);
    y.push_back(y0 + v0 * tau - 0.5 * g * tau * tau + noise(rng));
    x.push_back(0.1 + 0.8 * tau + noise(rng));
    w.push_back(1.0);
  }
  // Mean acceleration from the GCV spline over the flight.
  const SmoothedSignal s = Smooth(SmoothingOptions{}, t, y, w);
  double mean = 0;
  for (double a : s.acceleration) mean += a / s.acceleration.size();
  EXPECT_NEAR(mean, -9.81, 0.3);

  const FlightFit fit = FitFlight(FlightOptions{.min_frames = 5, .skip_frames = 0}, t, x, y,
                                  /*takeoff_index=*/-1, t0, 80, s.position, s.velocity);
  ASSERT_TRUE(fit.valid);
  const double apex = y0 + v0 * v0 / (2 * g);
  EXPECT_NEAR(fit.apex_height_m, apex, 0.01);
  EXPECT_NEAR(fit.vy0_m_per_s, v0, 0.05);
  EXPECT_NEAR(fit.vx0_m_per_s, 0.8, 0.05);
  EXPECT_NEAR(fit.apex_time_s, t0 + v0 / g, 0.01);
  // Residual RMS is the noise level.
  EXPECT_NEAR(fit.rms_residual_m, 0.002, 0.0006);
  // The thesis criterion from the smoothed CG agrees with the fitted apex.
  EXPECT_NEAR(fit.criterion_height_m, apex, 0.02);
  EXPECT_NEAR(fit.difference_m, fit.criterion_height_m - fit.apex_height_m, 1e-12);
}

TEST(FlightFit, TooFewSamplesIsNotValid) {
  std::vector<double> t = {0, 0.01, 0.02}, v = {1, 1.01, 1.02};
  const FlightFit fit = FitFlight(FlightOptions{}, t, v, v, -1, 0.0, 2, v, v);
  EXPECT_FALSE(fit.valid);
}

}  // namespace
}  // namespace divelab::kinematics
