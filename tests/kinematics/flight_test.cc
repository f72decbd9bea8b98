#include "kinematics/flight.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "kinematics/smoothing.h"

namespace divelab::kinematics {
namespace {

// A CG in free fall sampled at 100 Hz with Gaussian noise.
struct FreeFall {
  std::vector<double> t, y, x, w, smoothed_y, smoothed_vy;
  double y0 = 1.2, v0 = 4.1;
  FreeFall(double noise_sd, unsigned seed, int samples = 81) {
    const double g = kGravity_m_per_s2;
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, noise_sd);
    for (int k = 0; k < samples; ++k) {
      const double tau = k / 100.0;
      t.push_back(tau);
      y.push_back(y0 + v0 * tau - 0.5 * g * tau * tau + noise(rng));
      x.push_back(0.1 + 0.8 * tau + noise(rng));
      w.push_back(1.0);
    }
    const SmoothedSignal s = Smooth(SmoothingOptions{}, t, y, w);
    smoothed_y = s.position;
    smoothed_vy = s.velocity;
  }
  FlightData Data() const { return {&t, &x, &y, &w, &smoothed_y, &smoothed_vy}; }
  double Apex() const { return y0 + v0 * v0 / (2 * kGravity_m_per_s2); }
};

TEST(FlightFit, FreeFallWithTwoMillimetreNoise) {
  const FreeFall f(0.002, 42);
  const SmoothedSignal s = Smooth(SmoothingOptions{}, f.t, f.y, f.w);
  double mean = 0;
  for (double a : s.acceleration) mean += a / static_cast<double>(s.acceleration.size());
  EXPECT_NEAR(mean, -9.81, 0.3);

  const FlightFit fit = FitFlight(FlightOptions{.min_frames = 5, .skip_frames = 0}, f.Data(),
                                  /*takeoff_index=*/-1, 0.0, 80);
  ASSERT_TRUE(fit.valid);
  EXPECT_NEAR(fit.apex_height_m, f.Apex(), 0.01);
  EXPECT_NEAR(fit.vy0_m_per_s, f.v0, 0.05);
  EXPECT_NEAR(fit.vx0_m_per_s, 0.8, 0.05);
  EXPECT_NEAR(fit.apex_time_s, f.v0 / kGravity_m_per_s2, 0.01);
  EXPECT_NEAR(fit.rms_residual_m, 0.002, 0.0006);  // the noise level
  EXPECT_NEAR(fit.criterion_height_m, f.Apex(), 0.02);
  EXPECT_NEAR(fit.difference_m, fit.criterion_height_m - fit.apex_height_m, 1e-12);
  EXPECT_EQ(fit.samples, 81);
  EXPECT_EQ(fit.rejected_samples, 0);
}

// The reported standard deviations describe the actual scatter of the
// estimates over repeated noisy flights (within the sampling error of 200
// runs), without the CG's systematic error, which no scatter shows.
TEST(FlightFit, ReportedUncertaintyMatchesTheScatter) {
  const FlightOptions o{
      .min_frames = 5, .skip_frames = 0, .robust_cutoff_sd = 0, .cg_systematic_sd_m = 0};
  double sum_apex = 0, sum_sq_apex = 0, reported_apex = 0, reported_y0 = 0, sum_sq_y0 = 0;
  const int runs = 200;
  for (int r = 0; r < runs; ++r) {
    const FreeFall f(0.01, 1000 + r, 41);
    const FlightFit fit = FitFlight(o, f.Data(), -1, 0.0, 40);
    ASSERT_TRUE(fit.valid);
    sum_apex += fit.apex_height_m - f.Apex();
    sum_sq_apex += (fit.apex_height_m - f.Apex()) * (fit.apex_height_m - f.Apex());
    sum_sq_y0 += (fit.y0_m - f.y0) * (fit.y0_m - f.y0);
    reported_apex += fit.apex_height_sd_m / runs;
    reported_y0 += fit.y0_sd_m / runs;
  }
  const double sd_apex = std::sqrt(sum_sq_apex / runs), sd_y0 = std::sqrt(sum_sq_y0 / runs);
  EXPECT_NEAR(sum_apex / runs, 0.0, 3 * sd_apex / std::sqrt(runs));  // unbiased
  EXPECT_NEAR(reported_apex / sd_apex, 1.0, 0.15);
  EXPECT_NEAR(reported_y0 / sd_y0, 1.0, 0.15);
}

// The CG's systematic error (flight.cg_systematic_sd_m) adds to the
// heights' sd in quadrature, and over the fitted span to the velocity's:
// a flight fitted to a millimetre is not known to a millimetre.
// A pose model's CG error is smooth in time, not independent frame to frame:
// an AR(1) error with a lag-one correlation of 0.9 (a decorrelation time of
// ten frames at 100 Hz). The reported velocity sd must widen for it: over
// 400 flights of 61 frames the velocity is within 2 sd of the truth at least
// 80 % of the time (measured 85 %; a normal error would be 95 %, and the
// lag-one correlation estimated from 61 residuals falls short of 0.9),
// where the independent-residual sd covers it at most 60 % (measured 33 %).
TEST(FlightFit, AnErrorCorrelatedInTimeWidensTheVelocitysSd) {
  const FlightOptions o{
      .min_frames = 5, .skip_frames = 0, .robust_cutoff_sd = 0, .cg_systematic_sd_m = 0};
  const double g = kGravity_m_per_s2, rho = 0.9, sd = 0.01;
  const int runs = 400, samples = 61;
  int covered = 0, covered_iid = 0;
  double inflation = 0;
  for (int r = 0; r < runs; ++r) {
    std::mt19937 rng(5000 + r);
    std::normal_distribution<double> innovation(0.0, sd * std::sqrt(1 - rho * rho));
    FreeFall f(0.0, 1, samples);
    double e = std::normal_distribution<double>(0.0, sd)(rng);
    for (int k = 0; k < samples; ++k) {
      f.y[static_cast<size_t>(k)] += e;
      e = rho * e + innovation(rng);
    }
    const FlightFit fit = FitFlight(o, f.Data(), -1, 0.0, samples - 1);
    ASSERT_TRUE(fit.valid);
    // The take-off time's own term (a uniform frame) is in the sd; here t0 is exact.
    const double frame_var = std::pow(g * 0.01, 2) / 12;
    const double fit_sd = std::sqrt(std::max(0.0, std::pow(fit.vy0_sd_m_per_s, 2) - frame_var));
    covered += std::abs(fit.vy0_m_per_s - f.v0) <= 2 * fit_sd ? 1 : 0;
    covered_iid +=
        std::abs(fit.vy0_m_per_s - f.v0) <= 2 * fit_sd / std::sqrt(fit.correlation_inflation) ? 1
                                                                                              : 0;
    inflation += fit.correlation_inflation / runs;
  }
  EXPECT_GE(static_cast<double>(covered) / runs, 0.8);
  EXPECT_LE(static_cast<double>(covered_iid) / runs, 0.6);
  std::cout << "within 2 sd: " << covered << " of " << runs
            << " (independent-residual sd: " << covered_iid << "), mean widening " << inflation
            << "\n";
  EXPECT_GT(inflation, 3.0);
  EXPECT_LT(inflation, 19.0);  // (1 + rho) / (1 - rho), the long-run factor
}

// Independent noise is not taken for correlated: the widening stays near 1.
TEST(FlightFit, IndependentNoiseKeepsTheVelocitysSd) {
  const FlightOptions o{
      .min_frames = 5, .skip_frames = 0, .robust_cutoff_sd = 0, .cg_systematic_sd_m = 0};
  double inflation = 0;
  for (int r = 0; r < 100; ++r) {
    const FreeFall f(0.01, 3000 + r, 61);
    inflation += FitFlight(o, f.Data(), -1, 0.0, 60).correlation_inflation / 100;
  }
  EXPECT_LT(inflation, 1.25);
}

TEST(FlightFit, TheCgsSystematicErrorIsInTheSds) {
  const FreeFall f(0.001, 3, 41);
  FlightOptions without{.min_frames = 5, .skip_frames = 0, .cg_systematic_sd_m = 0};
  FlightOptions with = without;
  with.cg_systematic_sd_m = 0.01;
  const FlightFit a = FitFlight(without, f.Data(), -1, 0.0, 40);
  const FlightFit b = FitFlight(with, f.Data(), -1, 0.0, 40);
  ASSERT_TRUE(a.valid && b.valid);
  EXPECT_NEAR(b.apex_height_sd_m, std::hypot(a.apex_height_sd_m, 0.01), 1e-9);
  EXPECT_NEAR(b.y0_sd_m, std::hypot(a.y0_sd_m, 0.01), 1e-9);
  // 41 samples at 100 per second: a 0.40 s span.
  EXPECT_NEAR(b.vy0_sd_m_per_s, std::hypot(a.vy0_sd_m_per_s, std::sqrt(2.0) * 0.01 / 0.40), 1e-6);
  EXPECT_EQ(b.apex_height_m, a.apex_height_m);
}

// A pose model's misread frames (the CG thrown 0.3 m off in one frame in ten)
// get no weight in the robust fit; plain least squares is pulled by them.
TEST(FlightFit, RobustFitIgnoresMisreadFrames) {
  FreeFall f(0.003, 7);
  for (size_t k = 3; k < f.y.size(); k += 10) f.y[k] += 0.3;
  const FlightFit robust = FitFlight(FlightOptions{.skip_frames = 0}, f.Data(), -1, 0.0, 80);
  const FlightFit plain =
      FitFlight(FlightOptions{.skip_frames = 0, .robust_cutoff_sd = 0}, f.Data(), -1, 0.0, 80);
  ASSERT_TRUE(robust.valid && plain.valid);
  EXPECT_NEAR(robust.apex_height_m, f.Apex(), 0.005);
  EXPECT_NEAR(robust.vy0_m_per_s, f.v0, 0.03);
  EXPECT_EQ(robust.rejected_samples, 8);
  EXPECT_GT(std::abs(plain.apex_height_m - f.Apex()), 0.02);
}

// Frames whose CG is uncertain (the pose lost) are skipped and counted.
TEST(FlightFit, LowConfidenceFramesAreSkipped) {
  FreeFall f(0.002, 9);
  for (size_t k = 20; k < 50; ++k) {
    f.w[k] = 0.1;
    f.y[k] = std::nan("");
  }
  const FlightFit fit = FitFlight(FlightOptions{.skip_frames = 0}, f.Data(), -1, 0.0, 80);
  ASSERT_TRUE(fit.valid);
  EXPECT_EQ(fit.skipped_samples, 30);
  EXPECT_EQ(fit.samples, 51);
  EXPECT_NEAR(fit.apex_height_m, f.Apex(), 0.01);
}

TEST(FlightFit, TooFewSamplesIsNotValid) {
  std::vector<double> t = {0, 0.01, 0.02}, v = {1, 1.01, 1.02};
  const FlightFit fit = FitFlight(FlightOptions{}, {&t, &v, &v, nullptr, &v, &v}, -1, 0.0, 2);
  EXPECT_FALSE(fit.valid);
}

}  // namespace
}  // namespace divelab::kinematics
