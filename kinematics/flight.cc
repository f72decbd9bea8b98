#include "kinematics/flight.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace divelab::kinematics {

void FlightOptions::Check() const {
  if (min_frames < 3) {
    throw Error(fmt::format("must be >= 3, got {}", min_frames), {.key = "flight.min_frames"});
  }
  if (skip_frames < 0 || skip_frames > 20) {
    throw Error(fmt::format("must be in [0, 20], got {}", skip_frames),
                {.key = "flight.skip_frames"});
  }
}

double InterpolateAt(const std::vector<double>& t, const std::vector<double>& v, double x) {
  if (x <= t.front()) return v.front();
  if (x >= t.back()) return v.back();
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  const size_t k = static_cast<size_t>(it - t.begin());
  const double u = (x - t[k - 1]) / (t[k] - t[k - 1]);
  return v[k - 1] + u * (v[k] - v[k - 1]);
}

FlightFit FitFlight(const FlightOptions& options, const std::vector<double>& t,
                    const std::vector<double>& cg_x, const std::vector<double>& cg_y,
                    int takeoff_index, double t0, int last_index,
                    const std::vector<double>& smoothed_y, const std::vector<double>& smoothed_vy) {
  options.Check();
  FlightFit fit;
  fit.takeoff_time_s = t0;
  fit.first_index = takeoff_index + 1 + options.skip_frames;
  fit.last_index = last_index;
  std::vector<int> use;
  for (int k = fit.first_index; k <= last_index && k < static_cast<int>(t.size()); ++k) {
    if (std::isfinite(cg_y[k]) && std::isfinite(cg_x[k])) use.push_back(k);
  }
  fit.samples = static_cast<int>(use.size());
  fit.criterion_y_m = InterpolateAt(t, smoothed_y, t0);
  fit.criterion_vy_m_per_s = InterpolateAt(t, smoothed_vy, t0);
  fit.criterion_height_m = fit.criterion_y_m + fit.criterion_vy_m_per_s * fit.criterion_vy_m_per_s /
                                                   (2 * kGravity_m_per_s2);
  if (fit.samples < options.min_frames) return fit;

  const double g = kGravity_m_per_s2;
  Eigen::MatrixXd a(fit.samples, 2);
  Eigen::VectorXd by(fit.samples), bx(fit.samples);
  for (int i = 0; i < fit.samples; ++i) {
    const double tau = t[use[i]] - t0;
    a(i, 0) = 1.0;
    a(i, 1) = tau;
    by(i) = cg_y[use[i]] + 0.5 * g * tau * tau;
    bx(i) = cg_x[use[i]];
  }
  const auto qr = a.colPivHouseholderQr();
  const Eigen::Vector2d py = qr.solve(by);
  const Eigen::Vector2d px = qr.solve(bx);
  fit.y0_m = py(0);
  fit.vy0_m_per_s = py(1);
  fit.x0_m = px(0);
  fit.vx0_m_per_s = px(1);
  fit.rms_residual_m = std::sqrt((a * py - by).squaredNorm() / fit.samples);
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

}  // namespace divelab::kinematics
