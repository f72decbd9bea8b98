#include "kinematics/smoothing.h"

#include "core/error.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

namespace divelab::kinematics {
namespace {

constexpr double kPi = std::numbers::pi;

// A smooth test signal with an analytic acceleration (a sum of sines, in m).
struct Signal {
  double Position(double t) const {
    return 0.5 * std::sin(2 * kPi * 1.1 * t) + 0.2 * std::sin(2 * kPi * 2.7 * t + 0.3) +
           0.05 * std::sin(2 * kPi * 5.3 * t + 1.0);
  }
  double Acceleration(double t) const {
    auto a = [](double amp, double f, double t, double ph) {
      return -amp * std::pow(2 * kPi * f, 2) * std::sin(2 * kPi * f * t + ph);
    };
    return a(0.5, 1.1, t, 0) + a(0.2, 2.7, t, 0.3) + a(0.05, 5.3, t, 1.0);
  }
};

struct Samples {
  std::vector<double> t, y, w;
};

Samples MakeSamples(int n, double fs, double noise_sd, bool jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sd);
  std::uniform_real_distribution<double> j(-0.3, 0.3);
  Samples s;
  const Signal sig;
  for (int k = 0; k < n; ++k) {
    const double t = (k + (jitter && k > 0 && k < n - 1 ? j(rng) : 0.0)) / fs;
    s.t.push_back(t);
    s.y.push_back(sig.Position(t) + noise(rng));
    s.w.push_back(1.0);
  }
  return s;
}

double RmsAccelerationError(const SplineFit& fit, const Samples& s, int skip) {
  const Signal sig;
  double ss = 0;
  int m = 0;
  for (size_t k = skip; k + skip < s.t.size(); ++k, ++m) {
    const double e = fit.spline.Evaluate(s.t[k], 2) - sig.Acceleration(s.t[k]);
    ss += e * e;
  }
  return std::sqrt(ss / m);
}

TEST(QuinticSmoothingSpline, FixedLambdaMatchesDenseSolve) {
  Samples s = MakeSamples(40, 100.0, 0.002, /*jitter=*/true, 7);
  s.w[5] = 0.0;  // a missing sample
  s.w[17] = 0.4;
  const SplineSmoother smoother(s.t, s.y, s.w);
  const double lambda = smoother.LambdaForCutoff(8.0);
  const auto banded = smoother.Solve(lambda);

  const Eigen::MatrixXd b = smoother.DenseDesign();
  const Eigen::MatrixXd p = smoother.DensePenalty();
  Eigen::VectorXd w(s.w.size()), y(s.y.size());
  for (size_t k = 0; k < s.w.size(); ++k) {
    w(k) = s.w[k];
    y(k) = s.w[k] > 0 ? s.y[k] : 0.0;
  }
  const Eigen::MatrixXd a = b.transpose() * w.asDiagonal() * b + lambda * p;
  const Eigen::VectorXd c = a.colPivHouseholderQr().solve(b.transpose() * w.asDiagonal() * y);
  const Eigen::VectorXd fitted_dense = b * c;
  const Eigen::VectorXd fitted_banded = b * banded.coefficients;
  EXPECT_LT((fitted_dense - fitted_banded).cwiseAbs().maxCoeff(), 1e-8);

  const Eigen::MatrixXd influence = b * a.inverse() * b.transpose() * w.asDiagonal();
  EXPECT_NEAR(banded.trace_influence, influence.trace(), 1e-8);
}

TEST(QuinticSmoothingSpline, PenaltyIsTheIntegralOfTheSquaredThirdDerivative) {
  const Samples s = MakeSamples(15, 50.0, 0.0, /*jitter=*/true, 3);
  const SplineSmoother smoother(s.t, s.y, s.w);
  std::mt19937 rng(11);
  std::normal_distribution<double> coef(0.0, 1.0);
  Eigen::VectorXd c(smoother.basis_size());
  for (int i = 0; i < c.size(); ++i) c(i) = coef(rng);
  const QuinticSpline spline(smoother.knots().transpose(), c);
  // Composite Simpson on each knot interval, independent of the Gauss rule used inside.
  double integral = 0;
  for (size_t k = 0; k + 1 < s.t.size(); ++k) {
    const int m = 512;  // Simpson is exact to cubics; the quartic error falls as m^-4
    const double h = (s.t[k + 1] - s.t[k]) / m;
    for (int i = 0; i <= m; ++i) {
      const double u = s.t[k] + i * h;
      // Stay inside the interval so the piecewise third derivative is the right piece.
      const double eps = (i == 0 ? 1e-12 : (i == m ? -1e-12 : 0.0));
      const double d3 = spline.Evaluate(u + eps, 3);
      const double wgt = (i == 0 || i == m) ? 1 : (i % 2 ? 4 : 2);
      integral += wgt * h / 3 * d3 * d3;
    }
  }
  const double quadratic_form = c.dot(smoother.DensePenalty() * c);
  EXPECT_NEAR(quadratic_form / integral, 1.0, 1e-9);
}

TEST(QuinticSmoothingSpline, SolutionIsANaturalSpline) {
  // The minimiser over all functions has s''' = s'''' = 0 at both ends.
  const Samples s = MakeSamples(60, 100.0, 0.003, false, 5);
  const SplineSmoother smoother(s.t, s.y, s.w);
  SplineOptions options;
  const SplineFit fit = smoother.Fit(options);
  double interior = 0;
  for (size_t k = 10; k + 10 < s.t.size(); ++k) {
    interior = std::max(interior, std::abs(fit.spline.Evaluate(s.t[k], 3)));
  }
  EXPECT_LT(std::abs(fit.spline.Evaluate(s.t.front(), 3)), 1e-6 * interior);
  EXPECT_LT(std::abs(fit.spline.Evaluate(s.t.back(), 3)), 1e-6 * interior);
}

TEST(QuinticSmoothingSpline, GcvBeatsInterpolationAndOversmoothing) {
  const Samples s = MakeSamples(300, 100.0, 0.002, false, 1);
  const SplineSmoother smoother(s.t, s.y, s.w);
  SplineOptions gcv;
  SplineOptions interpolating;
  interpolating.criterion = SplineCriterion::kFixed;
  interpolating.lambda_s5 = 1e-22;
  SplineOptions oversmoothed;
  oversmoothed.criterion = SplineCriterion::kFixed;
  oversmoothed.fixed_cutoff_hz = 1.0;
  const double e_gcv = RmsAccelerationError(smoother.Fit(gcv), s, 20);
  const double e_interp = RmsAccelerationError(smoother.Fit(interpolating), s, 20);
  const double e_over = RmsAccelerationError(smoother.Fit(oversmoothed), s, 20);
  EXPECT_LT(e_gcv, e_interp);
  EXPECT_LT(e_gcv, e_over);
  // And by a wide margin: the interpolant's acceleration is pure noise
  // (~ sigma * 6 / h^2 = 120 m/s^2), the right smoothing leaves a few m/s^2.
  EXPECT_LT(e_gcv, 0.2 * e_interp);
}

TEST(QuinticSmoothingSpline, KnownVarianceCriterionIsCloseToGcv) {
  const Samples s = MakeSamples(300, 100.0, 0.002, false, 2);
  const SplineSmoother smoother(s.t, s.y, s.w);
  SplineOptions gcv;
  SplineOptions known;
  known.criterion = SplineCriterion::kKnownVariance;
  known.noise_sd_m = 0.002;
  const SplineFit a = smoother.Fit(gcv);
  const SplineFit b = smoother.Fit(known);
  // Both estimate the same optimum: equivalent cut-offs within 25 %.
  EXPECT_NEAR(b.equivalent_cutoff_hz / a.equivalent_cutoff_hz, 1.0, 0.25);
}

TEST(QuinticSmoothingSpline, CostPerCriterionEvaluationIsBounded) {
  const Samples s = MakeSamples(200, 100.0, 0.002, false, 4);
  const SplineSmoother smoother(s.t, s.y, s.w);
  const SplineFit fit = smoother.Fit(SplineOptions{});
  // Grid plus golden section: a fixed number of O(n) solves, whatever n is.
  EXPECT_LE(fit.criterion_evaluations, 41 + 45);
}

// A board followed in only its first 61 of 217 frames (a press, decelerating
// uniformly, then lost): the whole-span system failed on it (a negative
// pivot past the data). Smoothed over the frames it was seen in, within 4
// noise sds of the truth there, and continued past them as the parabola a
// natural spline of this order is beyond its data (no third derivative); the
// same with an unweighted run before the data too.
TEST(QuinticSmoothingSpline, ASignalSeenInPartIsFittedThereAndContinuedAsAParabola) {
  constexpr double kNoiseM = 0.001, kDecelerationM_per_s2 = 3.3;
  for (const int from : {0, 50}) {
    const int n = 217, to = from + 61;
    std::vector<double> t(n), y(n, 0.0), w(n, 0.0), truth(n);
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0, kNoiseM);
    for (int k = 0; k < n; ++k) {
      t[k] = 0.01 * k;
      const double u = t[k] - t[static_cast<size_t>(from)];
      truth[k] = -0.5 * kDecelerationM_per_s2 * u * u;
      if (k >= from && k < to) {
        y[k] = truth[k] + noise(rng);
        w[k] = 1;
      }
    }
    SmoothingOptions o;
    o.method = SmoothingMethod::kSpline;
    const SmoothedSignal s = Smooth(o, t, y, w);
    for (int k = from; k < to; ++k) EXPECT_NEAR(s.position[k], truth[k], 4 * kNoiseM) << k;
    EXPECT_NEAR(s.acceleration[to - 1], -kDecelerationM_per_s2, 0.1 * kDecelerationM_per_s2);
    for (const int end : {from, to - 1}) {
      for (int k = 0; k < n; ++k) {
        if ((end == from && k >= from) || (end == to - 1 && k <= end)) continue;
        const double dt = t[k] - t[static_cast<size_t>(end)];
        EXPECT_NEAR(s.acceleration[k], s.acceleration[end], 1e-9) << k;
        EXPECT_NEAR(s.velocity[k], s.velocity[end] + dt * s.acceleration[end], 1e-9) << k;
        EXPECT_NEAR(s.position[k],
                    s.position[end] + dt * s.velocity[end] + 0.5 * dt * dt * s.acceleration[end],
                    1e-9)
            << k;
      }
    }
  }
}

TEST(QuinticSmoothingSpline, RejectsTooFewSamples) {
  EXPECT_THROW(SplineSmoother({0, 1, 2, 3, 4}, {0, 1, 2, 3, 4}, {1, 1, 1, 1, 1}), Error);
}

class ButterworthGain : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(ButterworthGain, MinusThreeDecibelsAtNominalCutoff) {
  const auto [fs, fc] = GetParam();
  const int n = static_cast<int>(40 * fs);
  std::vector<double> x(n);
  for (int k = 0; k < n; ++k) x[k] = std::sin(2 * kPi * fc * k / fs);
  const auto y = ButterworthZeroLag(x, fs, fc);
  // Amplitude over the middle half (away from the ends).
  double sx = 0, sy = 0;
  for (int k = n / 4; k < 3 * n / 4; ++k) {
    sx += x[k] * x[k];
    sy += y[k] * y[k];
  }
  const double gain_db = 10 * std::log10(sy / sx);
  EXPECT_NEAR(gain_db, -3.0, 0.5);
}

INSTANTIATE_TEST_SUITE_P(SamplingAndCutoff, ButterworthGain,
                         ::testing::Values(std::make_pair(100.0, 6.0), std::make_pair(100.0, 15.0),
                                           std::make_pair(200.0, 10.0), std::make_pair(60.0, 4.0)));

TEST(Butterworth, PassesConstantsAndRampsUnchanged) {
  std::vector<double> x(200);
  for (int k = 0; k < 200; ++k) x[k] = 0.3 + 0.01 * k;
  const auto y = ButterworthZeroLag(x, 100.0, 6.0);
  for (int k = 0; k < 200; ++k) EXPECT_NEAR(y[k], x[k], 1e-9);
}

TEST(Butterworth, ResidualAnalysisPicksCutoffNearTheTrueOptimum) {
  const Signal sig;
  const double fs = 100.0;
  const int n = 500;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.004);
  std::vector<double> truth(n), x(n);
  for (int k = 0; k < n; ++k) {
    truth[k] = sig.Position(k / fs);
    x[k] = truth[k] + noise(rng);
  }
  // The cut-off that minimises the true position error.
  double best_fc = 0, best_err = 1e300;
  for (double fc = 1.0; fc <= 25.0; fc += 0.1) {
    const auto y = ButterworthZeroLag(x, fs, fc);
    double ss = 0;
    for (int k = 0; k < n; ++k) ss += (y[k] - truth[k]) * (y[k] - truth[k]);
    if (ss < best_err) {
      best_err = ss;
      best_fc = fc;
    }
  }
  const ResidualAnalysis ra = WinterResidualAnalysis(x, fs, ButterworthOptions{});
  EXPECT_NEAR(ra.chosen_cutoff_hz / best_fc, 1.0, 0.3)
      << "chosen " << ra.chosen_cutoff_hz << " Hz, optimum " << best_fc << " Hz";
  // The intercept estimates the noise RMS.
  EXPECT_NEAR(ra.noise_intercept / 0.004, 1.0, 0.35);
}

TEST(Butterworth, SmoothRejectsUnequalSteps) {
  std::vector<double> t, y, w;
  for (int k = 0; k < 50; ++k) {
    t.push_back(k * 0.01 + (k == 20 ? 0.004 : 0.0));
    y.push_back(std::sin(t.back()));
    w.push_back(1.0);
  }
  SmoothingOptions o;
  o.method = SmoothingMethod::kButterworth;
  EXPECT_THROW(Smooth(o, t, y, w), Error);
}

TEST(CentralDifferences, ExactForQuadratics) {
  std::vector<double> x(20), v, a;
  const double h = 0.01;
  for (int k = 0; k < 20; ++k) x[k] = 1 + 2 * (k * h) - 4.905 * (k * h) * (k * h);
  CentralDifferences(x, h, &v, &a);
  for (int k = 0; k < 20; ++k) {
    EXPECT_NEAR(v[k], 2 - 9.81 * k * h, 1e-9);
    EXPECT_NEAR(a[k], -9.81, 1e-7);
  }
}

}  // namespace
}  // namespace divelab::kinematics
