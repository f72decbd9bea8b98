#include "kinematics/smoothing.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unsupported/Eigen/Splines>

#include "core/error.h"

namespace divelab::kinematics {
namespace {

constexpr int kDegree = 5;           // quintic: half-order m = 3
constexpr int kBand = kDegree;       // half-bandwidth of the normal equations
constexpr int kOrder = kDegree + 1;  // nonzero basis functions per point
using Basis = Eigen::Spline<double, 1, kDegree>;
using KnotVector = Eigen::Array<double, 1, Eigen::Dynamic>;

// Eigen has no banded factorisation, and LAPACK's dpbtrf would bring in a
// Fortran dependency for a few lines; more to the point, the selected inverse
// below needs the factors in band form. So the band LDL' is written here.
// Storage: band(d, j) = M(j + d, j), d = 0..kBand.
// The factors live in storage the caller keeps (SplineSmoother's workspace):
// the criterion's search factors the same-sized band some 60 times per
// signal, and a fresh 6 x N matrix each time is, past glibc's mmap
// threshold, an mmap, page faults and an munmap - for long signals most of
// the smoothing's cost, and a cost that depended on what the process had
// freed before (a dynamic threshold).
struct BandLdlt {
  Eigen::MatrixXd& lower;  // unit lower factor, same storage (d >= 1 used)
  Eigen::VectorXd& diagonal;

  BandLdlt(const Eigen::MatrixXd& band, Eigen::MatrixXd& lower_storage,
           Eigen::VectorXd& diagonal_storage)
      : lower(lower_storage), diagonal(diagonal_storage) {
    const int n = static_cast<int>(band.cols());
    lower.resize(kBand + 1, n);  // no reallocation when the size is the same
    lower.setZero();
    diagonal.resize(n);
    auto L = [&](int i, int k) -> double& { return lower(i - k, k); };
    for (int j = 0; j < n; ++j) {
      double s = band(0, j);
      for (int k = std::max(0, j - kBand); k < j; ++k) s -= L(j, k) * L(j, k) * diagonal(k);
      if (!(s > 0.0) || !std::isfinite(s)) {
        throw Error(fmt::format("smoothing spline system is not positive definite at basis {} "
                                "(pivot {:g})",
                                j, s),
                    {.key = "smoothing.spline"},
                    "the smoothing weight is beyond what double precision can solve (far too "
                    "strong or far too weak): keep the cut-off between a tenth of a hertz and "
                    "half the frame rate (smoothing.spline.min_cutoff_fraction, fixed_cutoff_hz)");
      }
      diagonal(j) = s;
      for (int i = j + 1; i <= std::min(n - 1, j + kBand); ++i) {
        double t = band(i - j, j);
        for (int k = std::max(0, i - kBand); k < j; ++k) t -= L(i, k) * L(j, k) * diagonal(k);
        L(i, j) = t / diagonal(j);
      }
    }
  }

  void Solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
    const int n = static_cast<int>(b.size());
    x = b;
    for (int i = 0; i < n; ++i) {
      for (int k = std::max(0, i - kBand); k < i; ++k) x(i) -= lower(i - k, k) * x(k);
    }
    for (int i = 0; i < n; ++i) x(i) /= diagonal(i);
    for (int i = n - 1; i >= 0; --i) {
      for (int k = i + 1; k <= std::min(n - 1, i + kBand); ++k) x(i) -= lower(k - i, i) * x(k);
    }
  }

  // The band of the inverse, by the recursion of Hutchinson & de Hoog (1985):
  // Z = L^-T D^-1 L^-1 satisfies Z = D^-1 L^-1 + (I - L^T) Z, and within the band
  // every entry needs only entries further down and right. O(n * band^2).
  void InverseBand(Eigen::MatrixXd& z) const {
    const int n = static_cast<int>(diagonal.size());
    z.resize(kBand + 1, n);
    z.setZero();
    auto Z = [&](int i, int k) -> double& { return i >= k ? z(i - k, k) : z(k - i, i); };
    for (int j = n - 1; j >= 0; --j) {
      const int jmax = std::min(n - 1, j + kBand);
      for (int i = jmax; i > j; --i) {
        double s = 0;
        for (int k = j + 1; k <= jmax; ++k) s += lower(k - j, j) * Z(i, k);
        z(i - j, j) = -s;
      }
      double s = 0;
      for (int k = j + 1; k <= jmax; ++k) s += lower(k - j, j) * z(k - j, j);
      z(0, j) = 1.0 / diagonal(j) - s;
    }
  }
};

}  // namespace

void SplineOptions::Check() const {
  if (criterion == SplineCriterion::kKnownVariance && !(noise_sd_m > 0)) {
    throw Error(fmt::format("must be > 0 for the known-variance criterion, got {}", noise_sd_m),
                {.key = "smoothing.spline.noise_sd_m"});
  }
  if (criterion == SplineCriterion::kFixed && lambda_s5 <= 0 && !(fixed_cutoff_hz > 0)) {
    throw Error(fmt::format("must be > 0, got {}", fixed_cutoff_hz),
                {.key = "smoothing.spline.fixed_cutoff_hz"});
  }
  if (lambda_s5 < 0) {
    throw Error(fmt::format("must be >= 0, got {}", lambda_s5),
                {.key = "smoothing.spline.lambda_s5"});
  }
  if (!(min_cutoff_fraction > 0) || !(max_cutoff_fraction > min_cutoff_fraction) ||
      max_cutoff_fraction > 1.0) {
    throw Error(
        fmt::format("need 0 < min ({}) < max ({}) <= 1", min_cutoff_fraction, max_cutoff_fraction),
        {.key = "smoothing.spline.min_cutoff_fraction"});
  }
}

void ButterworthOptions::Check() const {
  if (!residual_analysis && !(cutoff_hz > 0)) {
    throw Error(fmt::format("must be > 0, got {}", cutoff_hz),
                {.key = "smoothing.butterworth.cutoff_hz"});
  }
  if (!(residual_min_hz > 0)) {
    throw Error(fmt::format("must be > 0, got {}", residual_min_hz),
                {.key = "smoothing.butterworth.residual_min_hz"});
  }
  if (residual_max_hz != 0 && residual_max_hz <= residual_min_hz) {
    throw Error(
        fmt::format("must be 0 (automatic) or above residual_min_hz, got {}", residual_max_hz),
        {.key = "smoothing.butterworth.residual_max_hz"});
  }
  if (!(residual_fit_from_fraction > 0 && residual_fit_from_fraction < 1)) {
    throw Error(fmt::format("must be in (0, 1), got {}", residual_fit_from_fraction),
                {.key = "smoothing.butterworth.residual_fit_from_fraction"});
  }
}

void SmoothingOptions::Check() const {
  spline.Check();
  butterworth.Check();
}

// --- QuinticSpline ------------------------------------------------------------

QuinticSpline::QuinticSpline(Eigen::ArrayXd knots, Eigen::VectorXd coefficients)
    : knots_(knots.transpose()), coefficients_(std::move(coefficients)) {}

double QuinticSpline::Evaluate(double t, int derivative) const {
  t = std::clamp(t, knots_(0), knots_(knots_.size() - 1));
  if (derivative > kDegree) return 0.0;
  const Eigen::DenseIndex span = Basis::Span(t, kDegree, knots_);
  const auto ders = Basis::BasisFunctionDerivatives(t, derivative, kDegree, knots_);
  double value = 0;
  for (int k = 0; k < kOrder; ++k) value += ders(derivative, k) * coefficients_(span - kDegree + k);
  return value;
}

Eigen::Vector3d QuinticSpline::EvaluateAll(double t) const {
  t = std::clamp(t, knots_(0), knots_(knots_.size() - 1));
  const Eigen::DenseIndex span = Basis::Span(t, kDegree, knots_);
  const auto ders = Basis::BasisFunctionDerivatives(t, 2, kDegree, knots_);
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int k = 0; k < kOrder; ++k) {
    const double c = coefficients_(span - kDegree + k);
    for (int d = 0; d < 3; ++d) out(d) += ders(d, k) * c;
  }
  return out;
}

// --- SplineSmoother -----------------------------------------------------------

SplineSmoother::SplineSmoother(std::vector<double> t, std::vector<double> y, std::vector<double> w)
    : t_(std::move(t)), y_(std::move(y)), w_(std::move(w)) {
  const int n = static_cast<int>(t_.size());
  if (n < 2 * 3 || y_.size() != t_.size() || w_.size() != t_.size()) {
    throw Error(fmt::format("the quintic smoothing spline needs at least 6 samples, got {}", n));
  }
  for (int k = 0; k < n; ++k) {
    if (k > 0 && !(t_[k] > t_[k - 1])) {
      throw Error("sample times must increase strictly", {.frame = k});
    }
    if (!(w_[k] >= 0) || !std::isfinite(w_[k])) throw Error("weights must be >= 0", {.frame = k});
    if (w_[k] > 0) {
      if (!std::isfinite(y_[k])) throw Error("sample value is not finite", {.frame = k});
      ++positive_weights_;
    } else {
      y_[k] = 0.0;
    }
  }
  if (positive_weights_ < 6) {
    throw Error(
        fmt::format("only {} samples are present; the spline needs at least 6", positive_weights_));
  }
  mean_step_s_ = (t_.back() - t_.front()) / (n - 1);

  // Knots at the samples, the end knots repeated degree+1 times.
  knots_.resize(n + 2 * kDegree);
  for (int i = 0; i < kDegree; ++i) {
    knots_(i) = t_.front();
    knots_(n + kDegree + i) = t_.back();
  }
  for (int k = 0; k < n; ++k) knots_(kDegree + k) = t_[k];
  basis_size_ = n + kDegree - 1;

  gram_band_ = Eigen::MatrixXd::Zero(kBand + 1, basis_size_);
  penalty_band_ = Eigen::MatrixXd::Zero(kBand + 1, basis_size_);
  rhs_ = Eigen::VectorXd::Zero(basis_size_);
  first_basis_.resize(n);
  sample_basis_.resize(kOrder, n);

  for (int k = 0; k < n; ++k) {
    const Eigen::DenseIndex span = Basis::Span(t_[k], kDegree, knots_);
    const auto values = Basis::BasisFunctions(t_[k], kDegree, knots_);
    const int first = static_cast<int>(span) - kDegree;
    first_basis_[k] = first;
    for (int a = 0; a < kOrder; ++a) {
      sample_basis_(a, k) = values(a);
      rhs_(first + a) += w_[k] * values(a) * y_[k];
      for (int b = 0; b <= a; ++b) gram_band_(a - b, first + b) += w_[k] * values(a) * values(b);
    }
  }

  // Penalty: integral of B_a''' B_b''' over each knot interval. The integrand is
  // a polynomial of degree 4, so 3-point Gauss-Legendre is exact.
  const double gauss_x[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
  const double gauss_w[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  for (int k = 0; k + 1 < n; ++k) {
    const double half = 0.5 * (t_[k + 1] - t_[k]);
    const double mid = 0.5 * (t_[k + 1] + t_[k]);
    for (int g = 0; g < 3; ++g) {
      const double u = mid + half * gauss_x[g];
      const Eigen::DenseIndex span = Basis::Span(u, kDegree, knots_);
      const auto ders = Basis::BasisFunctionDerivatives(u, 3, kDegree, knots_);
      const int first = static_cast<int>(span) - kDegree;
      for (int a = 0; a < kOrder; ++a) {
        for (int b = 0; b <= a; ++b) {
          penalty_band_(a - b, first + b) += gauss_w[g] * half * ders(3, a) * ders(3, b);
        }
      }
    }
  }
}

SplineSmoother::Solution SplineSmoother::Solve(double lambda_s5, bool with_trace) const {
  work_.band = gram_band_ + lambda_s5 * penalty_band_;
  const BandLdlt ldlt(work_.band, work_.lower, work_.diagonal);
  Solution solution;
  ldlt.Solve(rhs_, solution.coefficients);
  const int n = static_cast<int>(t_.size());
  double rss = 0;
  for (int k = 0; k < n; ++k) {
    if (w_[k] == 0) continue;
    double s = 0;
    for (int a = 0; a < kOrder; ++a)
      s += sample_basis_(a, k) * solution.coefficients(first_basis_[k] + a);
    rss += w_[k] * (y_[k] - s) * (y_[k] - s);
  }
  solution.weighted_rss = rss;
  if (with_trace) {
    // trace(H) = trace(A^-1 B'WB) needs only the band of A^-1.
    Eigen::MatrixXd& z = work_.inverse;
    ldlt.InverseBand(z);
    double trace = 0;
    for (int j = 0; j < basis_size_; ++j) {
      trace += z(0, j) * gram_band_(0, j);
      for (int d = 1; d <= kBand && j + d < basis_size_; ++d)
        trace += 2.0 * z(d, j) * gram_band_(d, j);
    }
    solution.trace_influence = trace;
  }
  return solution;
}

double SplineSmoother::LambdaForCutoff(double cutoff_hz) const {
  return 1.0 / (mean_step_s_ * std::pow(2.0 * std::numbers::pi * cutoff_hz, 6));
}

double SplineSmoother::CutoffForLambda(double lambda_s5) const {
  return std::pow(1.0 / (mean_step_s_ * lambda_s5), 1.0 / 6.0) / (2.0 * std::numbers::pi);
}

SplineFit SplineSmoother::Fit(const SplineOptions& options) const {
  options.Check();
  SplineFit fit;
  const double n = positive_weights_;
  auto criterion = [&](double lambda, Solution* out) {
    Solution s = Solve(lambda, true);
    double value = 0;
    if (options.criterion == SplineCriterion::kGcv) {
      const double denom = 1.0 - s.trace_influence / n;
      value = (s.weighted_rss / n) / std::max(denom * denom, 1e-300);
    } else {
      const double var = options.noise_sd_m * options.noise_sd_m;
      value = s.weighted_rss / n - var + 2.0 * var * s.trace_influence / n;
    }
    ++fit.criterion_evaluations;
    if (out != nullptr) *out = std::move(s);
    return value;
  };

  double lambda = 0;
  if (options.criterion == SplineCriterion::kFixed) {
    if (options.lambda_s5 <= 0 && options.fixed_cutoff_hz >= 0.5 / mean_step_s_) {
      // Above the Nyquist frequency a cut-off smooths nothing, and its
      // weight (1 / f^6) is below what the band solver can represent.
      throw ConfigError(fmt::format("a cut-off of {:g} Hz is at or above half the sampling rate "
                                    "({:g} Hz here): it would not smooth at all",
                                    options.fixed_cutoff_hz, 0.5 / mean_step_s_),
                        {.key = "smoothing.spline.fixed_cutoff_hz"},
                        "choose a cut-off below half the frame rate (divers' movements: 4..15 Hz)");
    }
    lambda = options.lambda_s5 > 0 ? options.lambda_s5 : LambdaForCutoff(options.fixed_cutoff_hz);
  } else {
    // Coarse grid over log(cut-off), then golden-section search in the best cell:
    // the criterion can have shallow local minima, the grid keeps us off them.
    const double fs = 1.0 / mean_step_s_;
    const double lo = std::log(options.min_cutoff_fraction * fs);
    const double hi = std::log(options.max_cutoff_fraction * fs);
    constexpr int kGrid = 41;
    std::vector<double> values(kGrid);
    int best = 0;
    for (int i = 0; i < kGrid; ++i) {
      const double logf = lo + (hi - lo) * i / (kGrid - 1);
      values[i] = criterion(LambdaForCutoff(std::exp(logf)), nullptr);
      if (values[i] < values[best]) best = i;
    }
    double a = lo + (hi - lo) * std::max(0, best - 1) / (kGrid - 1);
    double b = lo + (hi - lo) * std::min(kGrid - 1, best + 1) / (kGrid - 1);
    const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - golden * (b - a), d = a + golden * (b - a);
    double fc = criterion(LambdaForCutoff(std::exp(c)), nullptr);
    double fd = criterion(LambdaForCutoff(std::exp(d)), nullptr);
    for (int it = 0; it < 40 && (b - a) > 1e-4; ++it) {
      if (fc < fd) {
        b = d;
        d = c;
        fd = fc;
        c = b - golden * (b - a);
        fc = criterion(LambdaForCutoff(std::exp(c)), nullptr);
      } else {
        a = c;
        c = d;
        fc = fd;
        d = a + golden * (b - a);
        fd = criterion(LambdaForCutoff(std::exp(d)), nullptr);
      }
    }
    double logf = 0.5 * (a + b);
    if (values[best] < std::min(fc, fd)) logf = lo + (hi - lo) * best / (kGrid - 1);
    lambda = LambdaForCutoff(std::exp(logf));
  }
  Solution s;
  fit.criterion_value = criterion(lambda, &s);
  fit.lambda_s5 = lambda;
  fit.equivalent_cutoff_hz = CutoffForLambda(lambda);
  fit.trace_influence = s.trace_influence;
  fit.weighted_rss = s.weighted_rss;
  fit.spline = QuinticSpline(knots_.transpose(), s.coefficients);
  return fit;
}

Eigen::MatrixXd SplineSmoother::DenseDesign() const {
  const int n = static_cast<int>(t_.size());
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, basis_size_);
  for (int k = 0; k < n; ++k) {
    for (int a = 0; a < kOrder; ++a) b(k, first_basis_[k] + a) = sample_basis_(a, k);
  }
  return b;
}

Eigen::MatrixXd SplineSmoother::DensePenalty() const {
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(basis_size_, basis_size_);
  for (int j = 0; j < basis_size_; ++j) {
    for (int d = 0; d <= kBand && j + d < basis_size_; ++d) {
      p(j + d, j) = penalty_band_(d, j);
      p(j, j + d) = penalty_band_(d, j);
    }
  }
  return p;
}

// --- Butterworth --------------------------------------------------------------

std::vector<double> ButterworthZeroLag(const std::vector<double>& x, double sample_rate_hz,
                                       double cutoff_hz) {
  const int n = static_cast<int>(x.size());
  if (n < 4) throw Error("the Butterworth filter needs at least 4 samples");
  if (!(cutoff_hz > 0) || cutoff_hz >= 0.5 * sample_rate_hz) {
    throw Error(fmt::format("cut-off {} Hz must be in (0, {}) Hz (half the sampling rate)",
                            cutoff_hz, 0.5 * sample_rate_hz),
                {.key = "smoothing.butterworth.cutoff_hz"});
  }
  // Two passes of a 2nd-order filter: each pass must be -1.5 dB at the nominal
  // cut-off, so the single pass is designed at the corrected (warped) frequency
  // tan(pi fc/fs) / C with C = (2^(1/2) - 1)^(1/4).
  const double correction = std::pow(std::sqrt(2.0) - 1.0, 0.25);
  const double k = std::tan(std::numbers::pi * cutoff_hz / sample_rate_hz) / correction;
  const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
  const double b0 = k * k * norm, b1 = 2.0 * b0, b2 = b0;
  const double a1 = 2.0 * (k * k - 1.0) * norm;
  const double a2 = (1.0 - std::sqrt(2.0) * k + k * k) * norm;

  // Odd reflection at both ends keeps the ends from ringing (the filter starts
  // in its steady state for the reflected data).
  const int pad = std::min(n - 1, std::max(12, static_cast<int>(3.0 * sample_rate_hz / cutoff_hz)));
  std::vector<double> ext;
  ext.reserve(n + 2 * pad);
  for (int i = pad; i >= 1; --i) ext.push_back(2.0 * x[0] - x[i]);
  ext.insert(ext.end(), x.begin(), x.end());
  for (int i = 1; i <= pad; ++i) ext.push_back(2.0 * x[n - 1] - x[n - 1 - i]);

  auto pass = [&](std::vector<double>& v) {
    double x1 = v[0], x2 = v[0], y1 = v[0], y2 = v[0];
    for (double& s : v) {
      const double y = b0 * s + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1;
      x1 = s;
      y2 = y1;
      y1 = y;
      s = y;
    }
  };
  pass(ext);
  std::reverse(ext.begin(), ext.end());
  pass(ext);
  std::reverse(ext.begin(), ext.end());
  return std::vector<double>(ext.begin() + pad, ext.begin() + pad + n);
}

ResidualAnalysis WinterResidualAnalysis(const std::vector<double>& x, double sample_rate_hz,
                                        const ButterworthOptions& options) {
  ResidualAnalysis ra;
  const double fmax = options.residual_max_hz > 0
                          ? std::min(options.residual_max_hz, 0.45 * sample_rate_hz)
                          : 0.25 * sample_rate_hz;
  const double fmin = options.residual_min_hz;
  if (!(fmax > fmin)) {
    throw Error(fmt::format("residual analysis range {}..{} Hz is empty at {} Hz sampling", fmin,
                            fmax, sample_rate_hz),
                {.key = "smoothing.butterworth.residual_min_hz"});
  }
  constexpr int kSteps = 60;
  for (int i = 0; i < kSteps; ++i) {
    const double f = fmin + (fmax - fmin) * i / (kSteps - 1);
    const auto y = ButterworthZeroLag(x, sample_rate_hz, f);
    double ss = 0;
    for (size_t k = 0; k < x.size(); ++k) ss += (x[k] - y[k]) * (x[k] - y[k]);
    ra.cutoffs_hz.push_back(f);
    ra.residuals.push_back(std::sqrt(ss / x.size()));
  }
  // Straight line through the noise-dominated part; its intercept at 0 Hz
  // estimates the noise RMS, and the cut-off is where the residual falls to it.
  const double from = fmin + options.residual_fit_from_fraction * (fmax - fmin);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int m = 0;
  for (int i = 0; i < kSteps; ++i) {
    if (ra.cutoffs_hz[i] < from) continue;
    sx += ra.cutoffs_hz[i];
    sy += ra.residuals[i];
    sxx += ra.cutoffs_hz[i] * ra.cutoffs_hz[i];
    sxy += ra.cutoffs_hz[i] * ra.residuals[i];
    ++m;
  }
  const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
  ra.noise_intercept = (sy - slope * sx) / m;
  ra.chosen_cutoff_hz = fmax;
  for (int i = 0; i < kSteps; ++i) {
    if (ra.residuals[i] <= ra.noise_intercept) {
      if (i == 0) {
        ra.chosen_cutoff_hz = ra.cutoffs_hz[0];
      } else {  // interpolate the crossing
        const double r0 = ra.residuals[i - 1], r1 = ra.residuals[i];
        const double u = (r0 - ra.noise_intercept) / (r0 - r1);
        ra.chosen_cutoff_hz = ra.cutoffs_hz[i - 1] + u * (ra.cutoffs_hz[i] - ra.cutoffs_hz[i - 1]);
      }
      break;
    }
  }
  return ra;
}

void CentralDifferences(const std::vector<double>& x, double h, std::vector<double>* v,
                        std::vector<double>* a) {
  const int n = static_cast<int>(x.size());
  v->assign(n, 0.0);
  a->assign(n, 0.0);
  if (n < 4) throw Error("differentiation needs at least 4 samples");
  for (int i = 1; i + 1 < n; ++i) {
    (*v)[i] = (x[i + 1] - x[i - 1]) / (2 * h);
    (*a)[i] = (x[i + 1] - 2 * x[i] + x[i - 1]) / (h * h);
  }
  (*v)[0] = (-3 * x[0] + 4 * x[1] - x[2]) / (2 * h);
  (*v)[n - 1] = (3 * x[n - 1] - 4 * x[n - 2] + x[n - 3]) / (2 * h);
  (*a)[0] = (2 * x[0] - 5 * x[1] + 4 * x[2] - x[3]) / (h * h);
  (*a)[n - 1] = (2 * x[n - 1] - 5 * x[n - 2] + 4 * x[n - 3] - x[n - 4]) / (h * h);
}

SmoothedSignal Smooth(const SmoothingOptions& options, const std::vector<double>& t,
                      const std::vector<double>& y, const std::vector<double>& w) {
  SmoothedSignal out;
  const int n = static_cast<int>(t.size());
  if (options.method == SmoothingMethod::kSpline) {
    // Fitted over the samples from the first weighted one to the last, and
    // continued beyond them as the quadratic it is there (a natural spline
    // of this order has no third or fourth derivative past its data): the
    // same answer as fitting over every sample, but the pivots of a long
    // unweighted run at an end (a board followed in only its first 61 of 217
    // frames) are the penalty's alone and were lost to rounding beside the
    // data's, a negative pivot and no kinematics at all.
    if (t.size() != y.size() || t.size() != w.size())
      throw InternalError("a signal's times, values and weights differ in length");
    int first = 0, last = n - 1;
    while (first < last && w[static_cast<size_t>(first)] == 0) ++first;
    while (last > first && w[static_cast<size_t>(last)] == 0) --last;
    if (last - first < 2 * kDegree) first = 0, last = n - 1;  // too few: the spline's own error
    for (int k = 1; k < n; ++k) {
      if (!(t[static_cast<size_t>(k)] > t[static_cast<size_t>(k - 1)]))
        throw Error("sample times must increase strictly", {.frame = k});
    }
    const auto part = [&](const std::vector<double>& v) {
      return std::vector<double>(v.begin() + first, v.begin() + last + 1);
    };
    const SplineFit fit = [&] {
      try {
        return SplineSmoother(part(t), part(y), part(w)).Fit(options.spline);
      } catch (Error& e) {
        if (e.context().frame >= 0) e.WithFrame(e.context().frame + first);
        throw;
      }
    }();
    out.position.resize(n);
    out.velocity.resize(n);
    out.acceleration.resize(n);
    for (int k = 0; k < n; ++k) {
      const int inside = std::clamp(k, first, last);
      const Eigen::Vector3d pva = fit.spline.EvaluateAll(t[static_cast<size_t>(inside)]);
      const double dt = t[static_cast<size_t>(k)] - t[static_cast<size_t>(inside)];
      out.position[k] = pva(0) + dt * pva(1) + 0.5 * dt * dt * pva(2);
      out.velocity[k] = pva(1) + dt * pva(2);
      out.acceleration[k] = pva(2);
    }
    out.lambda_s5 = fit.lambda_s5;
    out.cutoff_hz = fit.equivalent_cutoff_hz;
    return out;
  }
  // Butterworth: equal steps required; missing samples filled linearly first.
  if (n < 4) throw Error("the Butterworth filter needs at least 4 samples");
  const double h = (t.back() - t.front()) / (n - 1);
  for (int k = 1; k < n; ++k) {
    const double step = t[k] - t[k - 1];
    if (std::abs(step - h) > 0.01 * h) {
      throw Error(fmt::format("the Butterworth filter needs equal time steps; step {:.6f} s "
                              "differs from the mean {:.6f} s",
                              step, h),
                  {.frame = k}, "use smoothing.method: spline for unequal time steps");
    }
  }
  std::vector<double> filled(y);
  std::vector<int> present;
  for (int k = 0; k < n; ++k) {
    if (w[k] > 0 && std::isfinite(y[k])) present.push_back(k);
  }
  if (present.size() < 4) throw Error("fewer than 4 samples present");
  for (int k = 0; k < n; ++k) {
    if (w[k] > 0 && std::isfinite(y[k])) continue;
    auto it = std::lower_bound(present.begin(), present.end(), k);
    if (it == present.begin()) {
      filled[k] = y[present.front()];
    } else if (it == present.end()) {
      filled[k] = y[present.back()];
    } else {
      const int k1 = *it, k0 = *(it - 1);
      filled[k] = y[k0] + (y[k1] - y[k0]) * (t[k] - t[k0]) / (t[k1] - t[k0]);
    }
  }
  const double fs = 1.0 / h;
  double cutoff = options.butterworth.cutoff_hz;
  if (options.butterworth.residual_analysis) {
    cutoff = WinterResidualAnalysis(filled, fs, options.butterworth).chosen_cutoff_hz;
  }
  out.position = ButterworthZeroLag(filled, fs, cutoff);
  CentralDifferences(out.position, h, &out.velocity, &out.acceleration);
  out.cutoff_hz = cutoff;
  return out;
}

}  // namespace divelab::kinematics
