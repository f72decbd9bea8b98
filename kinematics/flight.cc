#include "kinematics/flight.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/numeric.h"

namespace divelab::kinematics {

void FlightOptions::Check() const {
  if (min_frames < 3 || min_frames > 10000) {
    throw Error(fmt::format("must be in [3, 10000], got {}", min_frames),
                {.key = "flight.min_frames"});
  }
  if (skip_frames < 0 || skip_frames > 20) {
    throw Error(fmt::format("must be in [0, 20], got {}", skip_frames),
                {.key = "flight.skip_frames"});
  }
  if (!(min_cg_confidence >= 0 && min_cg_confidence <= 1)) {
    throw Error(fmt::format("must be in [0, 1], got {}", min_cg_confidence),
                {.key = "flight.min_cg_confidence"});
  }
  if (!(max_entry_prediction_s >= 0 && max_entry_prediction_s <= 3)) {
    throw Error(fmt::format("must be in [0, 3] s, got {}", max_entry_prediction_s),
                {.key = "flight.max_entry_prediction_s"});
  }
  if (!(cg_systematic_sd_m >= 0 && cg_systematic_sd_m <= 0.2)) {
    throw Error(fmt::format("must be in [0, 0.2] m, got {}", cg_systematic_sd_m),
                {.key = "flight.cg_systematic_sd_m"});
  }
  if (!(robust_cutoff_sd == 0 || (robust_cutoff_sd >= 2 && robust_cutoff_sd <= 20))) {
    throw Error(
        fmt::format("must be 0 (plain least squares) or in [2, 20], got {}", robust_cutoff_sd),
        {.key = "flight.robust_cutoff_sd"});
  }
}

double FlightFit::CgY(double t) const {
  const double tau = t - takeoff_time_s;
  return y0_m + vy0_m_per_s * tau - 0.5 * kGravity_m_per_s2 * tau * tau;
}

double FlightFit::CgX(double t) const { return x0_m + vx0_m_per_s * (t - takeoff_time_s); }

double InterpolateAt(const std::vector<double>& t, const std::vector<double>& v, double x) {
  if (x <= t.front()) return v.front();
  if (x >= t.back()) return v.back();
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  const size_t k = static_cast<size_t>(it - t.begin());
  const double u = (x - t[k - 1]) / (t[k] - t[k - 1]);
  return v[k - 1] + u * (v[k] - v[k - 1]);
}

// How much the residuals' correlation in time widens the fitted velocity's
// variance, at least 1. A pose model's CG error is smooth over tens of
// frames (its keypoint offsets change with the pose), so n residuals carry
// far fewer than n independent errors. The residuals are taken as a
// first-order autoregression, the lag-one correlation from the residuals
// themselves with the small-sample bias of a fitted line added back
// ((1 + 4 rho) / n), and the slope's variance is the exact one under that
// error, over the independent-residual one. A kernel (Newey-West) estimate
// was tried first: on an error correlated at 0.9 from frame to frame it
// covered the truth in 2 sd 57 % of the time, this 83 %. Written here
// because no Debian library gives this for a weighted two-parameter fit.
double CorrelationInflation(const Eigen::MatrixXd& a, const Eigen::VectorXd& w,
                            const Eigen::VectorXd& r, Eigen::Index samples) {
  if (samples < 6) return 1.0;
  // The weighted problem as an unweighted one: rows sqrt(w) a, errors sqrt(w) r.
  Eigen::MatrixXd aw(samples, 2);
  Eigen::VectorXd e(samples);
  for (Eigen::Index i = 0; i < samples; ++i) {
    const double s = std::sqrt(std::max(0.0, w(i)));
    aw.row(i) = s * a.row(i);
    e(i) = s * r(i);
  }
  const double c0 = e.squaredNorm();
  if (!(c0 > 0)) return 1.0;
  const double n = static_cast<double>(samples);
  const double r1 = e.head(samples - 1).dot(e.tail(samples - 1)) / c0;
  const double rho = std::clamp(r1 + (1 + 4 * r1) / n, 0.0, 0.99);
  if (rho == 0) return 1.0;
  // sum_ij x_i y_j rho^|i-j| in O(n) (a 4 kHz camera's flight has 4000 rows).
  auto correlated = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
    double total = x.dot(y), gx = 0, gy = 0;
    for (Eigen::Index i = 1; i < samples; ++i) {
      gx = rho * (gx + x(i - 1));
      gy = rho * (gy + y(i - 1));
      total += x(i) * gy + y(i) * gx;
    }
    return total;
  };
  const Eigen::Matrix2d bread = (aw.transpose() * aw).inverse();
  Eigen::Matrix2d q;
  for (int u = 0; u < 2; ++u)
    for (int v = 0; v < 2; ++v) q(u, v) = correlated(aw.col(u), aw.col(v));
  // The residuals' expected square sum is sigma^2 tr((I - H) R), R the
  // correlation matrix: tr(R) = n, tr(H R) = tr(bread q).
  const double trace = n - (bread * q).trace();
  if (!(trace > 0)) return 1.0;
  const double sigma2 = c0 / trace;
  const double correlated_var = sigma2 * (bread * q * bread)(1, 1);
  const double iid_var = c0 / std::max(1.0, n - 2) * bread(1, 1);
  return iid_var > 0 ? std::max(1.0, correlated_var / iid_var) : 1.0;
}

FlightFit FitFlight(const FlightOptions& options, const FlightData& d, int takeoff_index, double t0,
                    int last_index) {
  options.Check();
  const auto& t = *d.time_s;
  const auto& cx = *d.cg_x_m;
  const auto& cy = *d.cg_y_m;
  FlightFit fit;
  fit.takeoff_time_s = t0;
  fit.first_index = takeoff_index + 1 + options.skip_frames;
  fit.last_index = last_index;
  std::vector<int> use;
  std::vector<double> confidence;
  for (int k = fit.first_index; k <= last_index && k < static_cast<int>(t.size()); ++k) {
    ++fit.candidate_samples;
    const double c = d.cg_confidence != nullptr ? (*d.cg_confidence)[static_cast<size_t>(k)] : 1.0;
    if (std::isfinite(cy[static_cast<size_t>(k)]) && std::isfinite(cx[static_cast<size_t>(k)]) &&
        c >= options.min_cg_confidence && c > 0) {
      use.push_back(k);
      confidence.push_back(
          c * (d.sample_weight != nullptr ? (*d.sample_weight)[static_cast<size_t>(k)] : 1.0));
    } else {
      ++fit.skipped_samples;
    }
  }
  fit.samples = static_cast<int>(use.size());
  fit.criterion_y_m = InterpolateAt(t, *d.smoothed_y_m, t0);
  fit.criterion_vy_m_per_s = InterpolateAt(t, *d.smoothed_vy_m_per_s, t0);
  fit.criterion_height_m = fit.criterion_y_m + fit.criterion_vy_m_per_s * fit.criterion_vy_m_per_s /
                                                   (2 * kGravity_m_per_s2);
  if (fit.samples < options.min_frames) return fit;

  const double g = kGravity_m_per_s2;
  // The CG where the diver leaves the board: measured on the last contact
  // frame and the first flight frame (a pose model reads the extended body of
  // the take-off well, a tight somersault badly), it pins the parabola at t0.
  double pin_y = std::nan(""), pin_x = std::nan(""), pin_w = 0;
  if (options.pin_takeoff && takeoff_index >= 0 && takeoff_index + 1 < static_cast<int>(t.size())) {
    const auto k0 = static_cast<size_t>(takeoff_index), k1 = k0 + 1;
    const double c0 = d.cg_confidence != nullptr ? (*d.cg_confidence)[k0] : 1.0;
    const double c1 = d.cg_confidence != nullptr ? (*d.cg_confidence)[k1] : 1.0;
    if (std::isfinite(cy[k0] + cy[k1] + cx[k0] + cx[k1]) && c0 >= options.min_cg_confidence &&
        c1 >= options.min_cg_confidence && t[k1] > t[k0]) {
      const double u = std::clamp((t0 - t[k0]) / (t[k1] - t[k0]), 0.0, 1.0);
      pin_y = cy[k0] + u * (cy[k1] - cy[k0]);
      pin_x = cx[k0] + u * (cx[k1] - cx[k0]);
      pin_w = 2.0 * std::min(c0, c1);
    }
  }
  const bool pinned = std::isfinite(pin_y);
  const Eigen::Index m = fit.samples + (pinned ? 1 : 0);
  Eigen::MatrixXd a(m, 2);
  Eigen::VectorXd by(m), bx(m), w0(m);
  for (Eigen::Index i = 0; i < fit.samples; ++i) {
    const size_t k = static_cast<size_t>(use[static_cast<size_t>(i)]);
    const double tau = t[k] - t0;
    a(i, 0) = 1.0;
    a(i, 1) = tau;
    by(i) = cy[k] + 0.5 * g * tau * tau;
    bx(i) = cx[k];
    w0(i) = confidence[static_cast<size_t>(i)];
  }
  if (pinned) {
    a(m - 1, 0) = 1.0;
    a(m - 1, 1) = 0.0;
    by(m - 1) = pin_y;
    bx(m - 1) = pin_x;
    w0(m - 1) = pin_w;
  }
  Eigen::VectorXd w = w0;
  Eigen::Vector2d py, px;
  auto solve = [&] {
    const Eigen::VectorXd sw = w.cwiseSqrt();
    const Eigen::MatrixXd aw = sw.asDiagonal() * a;
    const auto qr = aw.colPivHouseholderQr();
    py = qr.solve(sw.asDiagonal() * by);
    px = qr.solve(sw.asDiagonal() * bx);
  };
  if (options.robust_cutoff_sd > 0 && m >= 8) {
    // A pose model can misread a third of a tight somersault's frames by
    // decimetres, enough to pull a least-squares start off the parabola the
    // reweighting then settles on. The start is the parabola through the
    // pair of frames that most others agree with (every pair at least 0.1 s
    // apart), as RANSAC would choose it; the reweighting goes on from its
    // inliers. Deterministic, and bounded: at most kEnds frames as the
    // pair's ends and kVoters frames voting, evenly spread, so a 4 kHz
    // camera's flight costs what a 100 fps one does (all pairs and all
    // voters grew as the cube of the frame rate).
    constexpr Eigen::Index kEnds = 128, kVoters = 400;
    const Eigen::Index end_step = std::max<Eigen::Index>(1, (m + kEnds - 1) / kEnds);
    const Eigen::Index voter_step = std::max<Eigen::Index>(1, (m + kVoters - 1) / kVoters);
    const double inlier_m = 0.06;
    double best_support = -1;
    Eigen::Vector2d best_y = Eigen::Vector2d::Zero(), best_x = Eigen::Vector2d::Zero();
    for (Eigen::Index i = 0; i < m; i += end_step) {
      for (Eigen::Index j = i + 1; j < m; j += end_step) {
        const double ti = a(i, 1), tj = a(j, 1);
        if (tj - ti < 0.1) continue;
        const double vy = (by(j) - by(i)) / (tj - ti), y0 = by(i) - vy * ti;
        const double vx = (bx(j) - bx(i)) / (tj - ti), x0 = bx(i) - vx * ti;
        double support = 0;
        for (Eigen::Index k = 0; k < m; k += voter_step) {
          const double r = std::hypot(y0 + vy * a(k, 1) - by(k), x0 + vx * a(k, 1) - bx(k));
          if (r < inlier_m) support += w0(k);
        }
        if (support > best_support) {
          best_support = support;
          best_y = {y0, vy};
          best_x = {x0, vx};
        }
      }
    }
    if (best_support > 0) {
      for (Eigen::Index k = 0; k < m; ++k) {
        const double r = std::hypot(a.row(k).dot(best_y) - by(k), a.row(k).dot(best_x) - bx(k));
        w(k) = r < inlier_m ? w0(k) : 0.0;
      }
      if ((w.array() > 0).count() < options.min_frames) w = w0;
    }
  }
  solve();
  if (options.robust_cutoff_sd > 0) {
    // Tukey's biweight by iteratively reweighted least squares: a pose model's
    // misread frames (a limb thrown across the body) move the CG by decimetres
    // and would otherwise pull the parabola.
    for (int iteration = 0; iteration < 10; ++iteration) {
      std::vector<double> r(static_cast<size_t>(m));
      for (Eigen::Index i = 0; i < m; ++i) {
        r[static_cast<size_t>(i)] = std::hypot(a.row(i).dot(py) - by(i), a.row(i).dot(px) - bx(i));
      }
      // The scale has a floor of 3 mm: a noise-free track must not reject
      // samples for residuals of a micrometre.
      const double scale = std::max(1.4826 * Median(r), 0.003);
      const double c = options.robust_cutoff_sd * scale;
      Eigen::VectorXd next(m);
      for (Eigen::Index i = 0; i < m; ++i) {
        const double u = r[static_cast<size_t>(i)] / c;
        next(i) = u >= 1 ? 0.0 : w0(i) * (1 - u * u) * (1 - u * u);
      }
      if ((next.array() > 0).count() < options.min_frames) break;
      const bool same = (next - w).cwiseAbs().maxCoeff() < 1e-6;
      w = next;
      solve();
      if (same) break;
    }
    fit.rejected_samples = static_cast<int>((w.array() == 0).count());
  }
  fit.samples -= fit.rejected_samples;
  fit.y0_m = py(0);
  fit.vy0_m_per_s = py(1);
  fit.x0_m = px(0);
  fit.vx0_m_per_s = px(1);

  // Uncertainty: the weighted least-squares covariance sigma^2 (A' W A)^-1,
  // sigma^2 from the weighted residuals with two parameters spent.
  const Eigen::MatrixXd ata = a.transpose() * w.asDiagonal() * a;
  const Eigen::Matrix2d cov = ata.inverse();
  const Eigen::VectorXd ry = a * py - by, rx = a * px - bx;
  double wy = 0, wx = 0, wsum = 0, wrss = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    wy += w(i) * ry(i) * ry(i);
    wx += w(i) * rx(i) * rx(i);
    wsum += w(i);
    if (w(i) > 0) wrss += ry(i) * ry(i);
  }
  const double dof = std::max(1.0, static_cast<double>(fit.samples) - 2.0);
  // Residual variances per unit weight (the weights are relative), widened
  // for the residuals' correlation in time (the samples' rows come first, in
  // time order; the pinned take-off point is the last row).
  const Eigen::Index sample_rows = m - (pinned ? 1 : 0);
  fit.correlation_inflation = CorrelationInflation(a, w, ry, sample_rows);
  const double s2y = wy / wsum * static_cast<double>(fit.samples) / dof * fit.correlation_inflation;
  const double s2x = wx / wsum * static_cast<double>(fit.samples) / dof *
                     CorrelationInflation(a, w, rx, sample_rows);
  const double scale = wsum / std::max(1, fit.samples);  // mean weight
  fit.rms_residual_m = std::sqrt(wrss / std::max(1, fit.samples));
  const double bias2 = options.cg_systematic_sd_m * options.cg_systematic_sd_m;
  fit.y0_sd_m = std::sqrt(s2y * scale * cov(0, 0) + bias2);
  const double vy_fit_var = s2y * scale * cov(1, 1);
  // The take-off time is known to a frame: velocity at t0 moves by g dt.
  const double dt = t.size() > 1 ? (t.back() - t.front()) / static_cast<double>(t.size() - 1) : 0;
  const double t0_sd = dt / std::sqrt(12.0);
  // The CG's systematic error need not be the same at both ends of the
  // fitted span (a pose model's keypoint offsets change with the pose): up
  // to sqrt(2) sd over the span tilts the fitted velocity by that much.
  double first_s = INFINITY, last_s = -INFINITY;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (w(i) <= 0) continue;
    first_s = std::min(first_s, a(i, 1));
    last_s = std::max(last_s, a(i, 1));
  }
  const double span_s = last_s > first_s ? last_s - first_s : 0;
  const double tilt_var = span_s > 0 ? 2 * bias2 / (span_s * span_s) : 0;
  fit.vy0_sd_m_per_s = std::sqrt(vy_fit_var + g * g * t0_sd * t0_sd + tilt_var);
  fit.x0_sd_m = std::sqrt(s2x * scale * cov(0, 0));
  fit.vx0_sd_m_per_s = std::sqrt(s2x * scale * cov(1, 1));
  const double q = fit.vy0_m_per_s / g;
  fit.apex_height_sd_m = std::sqrt(
      std::max(0.0, s2y * scale * (cov(0, 0) + q * q * cov(1, 1) + 2 * q * cov(0, 1))) + bias2);

  if (fit.samples >= 4) {
    Eigen::MatrixXd a3(m, 3);
    Eigen::VectorXd y3(m);
    for (Eigen::Index i = 0; i < m; ++i) {
      a3(i, 0) = 1.0;
      a3(i, 1) = a(i, 1);
      a3(i, 2) = a(i, 1) * a(i, 1);
      y3(i) = by(i) - 0.5 * g * a(i, 1) * a(i, 1);  // the CG as measured
    }
    const Eigen::VectorXd sw = w.cwiseSqrt();
    const Eigen::MatrixXd aw = sw.asDiagonal() * a3;
    const Eigen::Vector3d c = aw.colPivHouseholderQr().solve(sw.asDiagonal() * y3);
    double rss = 0;
    for (Eigen::Index i = 0; i < m; ++i) rss += w(i) * std::pow(a3.row(i).dot(c) - y3(i), 2);
    const Eigen::Matrix3d cov3 = (a3.transpose() * w.asDiagonal() * a3).inverse();
    const double s2 = rss / std::max(1.0, static_cast<double>(fit.samples) - 3.0);
    fit.fitted_gravity_m_per_s2 = -2.0 * c(2);
    fit.fitted_gravity_sd_m_per_s2 = 2.0 * std::sqrt(std::max(0.0, s2 * cov3(2, 2)));
  }
  fit.apex_time_s = t0 + fit.vy0_m_per_s / g;
  fit.apex_height_m = fit.y0_m + fit.vy0_m_per_s * fit.vy0_m_per_s / (2 * g);
  if (fit.vy0_m_per_s < 0) {  // already falling at take-off: the apex is the take-off point
    fit.apex_time_s = t0;
    fit.apex_height_m = fit.y0_m;
  }
  fit.difference_m = fit.criterion_height_m - fit.apex_height_m;
  fit.valid = true;
  return fit;
}

std::string ClockInWords(double slowing) {
  return slowing > 1 ? fmt::format("as slow motion at about 1/{:.1f}", slowing)
                     : fmt::format("{:.1f} times faster than real time", 1 / slowing);
}

}  // namespace divelab::kinematics
