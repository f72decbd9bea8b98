// Smoothing of sampled trajectories before differentiation.
//
// Two methods, as used in biomechanics:
//  * A penalised quintic smoothing spline (half-order m = 3, the method of
//    Woltring's GCVSPL), minimising
//        sum_k w_k (y_k - s(t_k))^2 + lambda * integral s'''(t)^2 dt
//    over all functions; the minimiser is a natural quintic spline with knots at
//    the samples. lambda is chosen by generalised cross-validation, by the
//    predicted mean-squared error for a known noise variance, or fixed.
//    Velocity and acceleration come analytically from the spline.
//  * A 4th-order zero-lag Butterworth low-pass (2nd order run forwards and
//    backwards, cut-off corrected for the two passes), its cut-off from Winter's
//    residual analysis or given; derivatives by central differences.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace divelab::kinematics {

/// How the spline's smoothing parameter is chosen.
enum class SplineCriterion { kGcv, kKnownVariance, kFixed };

struct SplineOptions {
  SplineCriterion criterion = SplineCriterion::kGcv;
  /// Standard deviation of the measurement noise (m) for kKnownVariance.
  double noise_sd_m = 0.002;
  /// For kFixed: the smoothing is given as the equivalent cut-off frequency
  /// f_c of the spline read as a low-pass filter (for equally spaced data with
  /// step h: lambda = 1 / (h (2 pi f_c)^6)). Ignored when `lambda_s5` > 0.
  double fixed_cutoff_hz = 6.0;
  /// For kFixed: the smoothing parameter itself (s^5); 0 = use fixed_cutoff_hz.
  double lambda_s5 = 0.0;
  /// Search range of the GCV / known-variance criteria, as equivalent cut-off
  /// frequencies relative to the sampling rate. Below ~1/300 of the sampling
  /// rate the banded system becomes too ill-conditioned for double precision.
  double min_cutoff_fraction = 1.0 / 300.0;
  double max_cutoff_fraction = 0.5;

  /// Throws divelab::Error naming the config key (smoothing.spline.*).
  void Check() const;
};

/// A fitted quintic spline: value and derivatives anywhere in the data range.
class QuinticSpline {
 public:
  QuinticSpline() = default;
  QuinticSpline(Eigen::ArrayXd knots, Eigen::VectorXd coefficients);

  /// The `derivative`-th derivative (0..4) at time t (clamped to the data range).
  double Evaluate(double t, int derivative = 0) const;
  /// Position, velocity and acceleration at t.
  Eigen::Vector3d EvaluateAll(double t) const;

  const Eigen::VectorXd& coefficients() const { return coefficients_; }

 private:
  Eigen::Array<double, 1, Eigen::Dynamic> knots_;
  Eigen::VectorXd coefficients_;
};

/// The result of a spline fit with its diagnostics.
struct SplineFit {
  QuinticSpline spline;
  double lambda_s5 = 0;
  double equivalent_cutoff_hz = 0;
  double trace_influence = 0;  // effective degrees of freedom
  double weighted_rss = 0;     // sum w (y - s)^2
  double criterion_value = 0;  // GCV score or predicted MSE
  int criterion_evaluations = 0;
};

/// The banded normal equations of the penalised spline for fixed data; solving
/// for one lambda costs O(n). Exposed so that tests can check it against a
/// dense solve and benchmarks can time it.
class SplineSmoother {
 public:
  /// t strictly increasing, at least 6 samples; w >= 0 (0 = missing sample),
  /// at least 6 positive weights.
  SplineSmoother(std::vector<double> t, std::vector<double> y, std::vector<double> w);

  /// Result of one lambda: coefficients, trace of the influence matrix, residual.
  struct Solution {
    Eigen::VectorXd coefficients;
    double trace_influence = 0;
    double weighted_rss = 0;
  };
  Solution Solve(double lambda_s5, bool with_trace = true) const;

  /// Chooses lambda by the options' criterion and returns the fit.
  SplineFit Fit(const SplineOptions& options) const;

  /// lambda for an equivalent cut-off frequency, given the mean sampling step.
  double LambdaForCutoff(double cutoff_hz) const;
  double CutoffForLambda(double lambda_s5) const;

  // The pieces of the system, for tests: the B-spline design matrix (dense,
  // n x (n+4)), the knots and the penalty matrix (dense).
  Eigen::MatrixXd DenseDesign() const;
  Eigen::MatrixXd DensePenalty() const;
  const Eigen::Array<double, 1, Eigen::Dynamic>& knots() const { return knots_; }
  int basis_size() const { return basis_size_; }
  int positive_weights() const { return positive_weights_; }

 private:
  std::vector<double> t_, y_, w_;
  Eigen::Array<double, 1, Eigen::Dynamic> knots_;
  int basis_size_ = 0;
  int positive_weights_ = 0;
  double mean_step_s_ = 0;
  // Lower bands (6 x N, entry (d, j) = M(j + d, j)) of B'WB and of the penalty.
  Eigen::MatrixXd gram_band_;
  Eigen::MatrixXd penalty_band_;
  Eigen::VectorXd rhs_;           // B'Wy
  std::vector<int> first_basis_;  // first nonzero basis index per sample
  Eigen::MatrixXd sample_basis_;  // 6 x n basis values per sample
  // Solve's work space, reused between the criterion's evaluations (see
  // BandLdlt): a smoother is used by one thread at a time.
  struct Workspace {
    Eigen::MatrixXd band, lower, inverse;
    Eigen::VectorXd diagonal;
  };
  mutable Workspace work_;
};

/// Convenience: fits the spline and returns position, velocity and acceleration
/// at the sample times.
struct SmoothedSignal {
  std::vector<double> position, velocity, acceleration;
  /// The smoothing actually used: the spline's lambda and equivalent cut-off,
  /// or the Butterworth cut-off.
  double lambda_s5 = 0;
  double cutoff_hz = 0;
};

struct ButterworthOptions {
  /// true: cut-off by Winter's residual analysis; false: `cutoff_hz`.
  bool residual_analysis = true;
  double cutoff_hz = 6.0;
  /// Range of cut-offs examined by the residual analysis (Hz); max 0 = 0.25 fs.
  double residual_min_hz = 0.5;
  double residual_max_hz = 0.0;
  /// The straight "noise" line is fitted to residuals above this fraction of the range.
  double residual_fit_from_fraction = 0.6;
  void Check() const;
};

enum class SmoothingMethod { kSpline, kButterworth };

struct SmoothingOptions {
  SmoothingMethod method = SmoothingMethod::kSpline;
  SplineOptions spline;
  ButterworthOptions butterworth;
  void Check() const;
};

/// Smooths one signal y(t) with weights w (0 = missing) and returns the
/// smoothed position and its first two derivatives at every sample.
SmoothedSignal Smooth(const SmoothingOptions& options, const std::vector<double>& t,
                      const std::vector<double>& y, const std::vector<double>& w);

// --- Butterworth pieces -----------------------------------------------------

/// 4th-order zero-lag low-pass: a 2nd-order Butterworth run forwards then
/// backwards; `cutoff_hz` is the cut-off of the combined filter (-3 dB), the
/// single-pass cut-off is corrected for the two passes. Equal sampling assumed.
std::vector<double> ButterworthZeroLag(const std::vector<double>& x, double sample_rate_hz,
                                       double cutoff_hz);

/// Winter's residual analysis: the cut-off where the residual curve meets the
/// extrapolated noise line. Returns the chosen cut-off (Hz).
struct ResidualAnalysis {
  std::vector<double> cutoffs_hz, residuals;
  double noise_intercept = 0;
  double chosen_cutoff_hz = 0;
};
ResidualAnalysis WinterResidualAnalysis(const std::vector<double>& x, double sample_rate_hz,
                                        const ButterworthOptions& options);

/// Central-difference derivatives of equally spaced samples (second-order
/// one-sided differences at the ends).
void CentralDifferences(const std::vector<double>& x, double step_s, std::vector<double>* velocity,
                        std::vector<double>* acceleration);

}  // namespace divelab::kinematics
