#include "kinematics/estimation.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "kinematics/flight.h"

namespace divelab::kinematics {

void EstimationOptions::Check() const {
  if (!(mass_bound_fraction > 0 && mass_bound_fraction < 1)) {
    throw Error(fmt::format("must be in (0, 1), got {}", mass_bound_fraction),
                {.key = "estimation.mass_bound_fraction"});
  }
  if (board_edge_frames < 0 || board_edge_frames > 20) {
    throw Error(fmt::format("must be in [0, 20], got {}", board_edge_frames),
                {.key = "estimation.board_edge_frames"});
  }
  if (!(board_mismatch_fraction > 0 && board_mismatch_fraction <= 1)) {
    throw Error(fmt::format("must be in (0, 1], got {}", board_mismatch_fraction),
                {.key = "estimation.board_mismatch_fraction"});
  }
}

namespace {

// Minimises ||A z - b||^2 with sum(z[0..4]) = M and lo <= z[0..4] <= hi
// (z[5..] free). There are only five bounded unknowns, so instead of a general
// bounded least-squares solver (none in Eigen) every pattern of active bounds
// (free / at lower / at upper: 3^5 = 243) is solved as an equality-constrained
// problem and the best feasible one kept: exact, simple and deterministic.
struct BoundedResult {
  Eigen::VectorXd z;
  double residual = std::numeric_limits<double>::infinity();
  std::array<bool, kBodySegmentCount> at_bound{};
};

BoundedResult SolveBounded(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double total,
                           const std::array<double, kBodySegmentCount>& lo,
                           const std::array<double, kBodySegmentCount>& hi) {
  const int nz = static_cast<int>(a.cols());
  BoundedResult best;
  const Eigen::MatrixXd ata = a.transpose() * a;
  const Eigen::VectorXd atb = a.transpose() * b;
  int patterns = 1;
  for (int i = 0; i < kBodySegmentCount; ++i) patterns *= 3;
  for (int p = 0; p < patterns; ++p) {
    std::array<int, kBodySegmentCount> state{};
    int code = p;
    for (int i = 0; i < kBodySegmentCount; ++i) {
      state[i] = code % 3;
      code /= 3;
    }
    // KKT system: [AtA C'; C 0] with rows of C: the mass sum and each fixed bound.
    std::vector<std::pair<int, double>> fixed;
    for (int i = 0; i < kBodySegmentCount; ++i) {
      if (state[i] == 1) fixed.push_back({i, lo[i]});
      if (state[i] == 2) fixed.push_back({i, hi[i]});
    }
    const int nc = 1 + static_cast<int>(fixed.size());
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(nz + nc, nz + nc);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nz + nc);
    kkt.topLeftCorner(nz, nz) = ata;
    rhs.head(nz) = atb;
    for (int i = 0; i < kBodySegmentCount; ++i) {
      kkt(nz, i) = kkt(i, nz) = 1.0;
    }
    rhs(nz) = total;
    for (size_t c = 0; c < fixed.size(); ++c) {
      const int row = nz + 1 + static_cast<int>(c);
      kkt(row, fixed[c].first) = kkt(fixed[c].first, row) = 1.0;
      rhs(row) = fixed[c].second;
    }
    const auto lu = kkt.fullPivLu();
    if (!lu.isInvertible()) continue;
    const Eigen::VectorXd sol = lu.solve(rhs);
    const Eigen::VectorXd z = sol.head(nz);
    bool feasible = true;
    for (int i = 0; i < kBodySegmentCount; ++i) {
      const double tol = 1e-9 * (1 + std::abs(hi[i]));
      if (z(i) < lo[i] - tol || z(i) > hi[i] + tol) feasible = false;
    }
    if (!feasible) continue;
    const double r = (a * z - b).squaredNorm();
    if (r < best.residual - 1e-15 * (1 + r)) {
      best.residual = r;
      best.z = z;
      for (int i = 0; i < kBodySegmentCount; ++i) best.at_bound[i] = state[i] != 0;
    }
  }
  return best;
}

}  // namespace

SegmentMassEstimate EstimateSegmentMasses(
    const EstimationOptions& options, const std::array<double, kBodySegmentCount>& table_kg,
    const std::vector<double>& t, const std::array<std::vector<double>, kBodySegmentCount>& y,
    const std::array<std::vector<double>, kBodySegmentCount>& x, int first, int last) {
  options.Check();
  SegmentMassEstimate est;
  est.table_kg = table_kg;
  double total = 0;
  for (double m : table_kg) total += m;
  for (int i = 0; i < kBodySegmentCount; ++i) {
    est.lower_kg[i] = table_kg[i] * (1 - options.mass_bound_fraction);
    est.upper_kg[i] = table_kg[i] * (1 + options.mass_bound_fraction);
  }
  std::vector<int> use;
  for (int k = std::max(first, 0); k <= last && k < static_cast<int>(t.size()); ++k) {
    bool ok = true;
    for (int i = 0; i < kBodySegmentCount; ++i) {
      ok = ok && std::isfinite(y[i][k]) && (!options.use_horizontal || std::isfinite(x[i][k]));
    }
    if (ok) use.push_back(k);
  }
  est.samples = static_cast<int>(use.size());
  if (est.samples < 8) {
    est.message = fmt::format("only {} flight samples; at least 8 are needed", est.samples);
    return est;
  }
  // Unknowns: m_1..m_5, then M*y0, M*vy0 (and M*x0, M*vx0 with the horizontal).
  const double g = kGravity_m_per_s2;
  const double t0 = t[use.front()];
  const int rows_per = options.use_horizontal ? 2 : 1;
  const int nz = kBodySegmentCount + 2 * rows_per;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(est.samples * rows_per, nz);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(est.samples * rows_per);
  for (int r = 0; r < est.samples; ++r) {
    const int k = use[r];
    const double tau = t[k] - t0;
    for (int i = 0; i < kBodySegmentCount; ++i) a(r, i) = y[i][k];
    a(r, 5) = -1.0;
    a(r, 6) = -tau;
    b(r) = -0.5 * total * g * tau * tau;
    if (options.use_horizontal) {
      const int rx = est.samples + r;
      for (int i = 0; i < kBodySegmentCount; ++i) a(rx, i) = x[i][k];
      a(rx, 7) = -1.0;
      a(rx, 8) = -tau;
    }
  }
  // The misfit in metres of CG: residual / (M sqrt(rows)).
  const double scale = 1.0 / (total * std::sqrt(static_cast<double>(a.rows())));
  {
    std::array<double, kBodySegmentCount> same = table_kg;
    const BoundedResult r = SolveBounded(a, b, total, same, same);
    est.rms_table_m = std::sqrt(r.residual) * scale;
  }
  const BoundedResult r = SolveBounded(a, b, total, est.lower_kg, est.upper_kg);
  if (!std::isfinite(r.residual)) {
    est.message = "no feasible solution (the flight data cannot determine the masses)";
    return est;
  }
  for (int i = 0; i < kBodySegmentCount; ++i) est.estimated_kg[i] = r.z(i);
  est.at_bound = r.at_bound;
  est.rms_estimated_m = std::sqrt(r.residual) * scale;
  est.valid = true;
  return est;
}

BoardEstimate EstimateBoard(const std::array<double, kBodySegmentCount>& masses_kg,
                            const std::array<std::vector<double>, kBodySegmentCount>& segment_ay,
                            const std::vector<double>& board_y, const std::vector<double>& board_ay,
                            int first, int last) {
  BoardEstimate est;
  std::vector<int> use;
  for (int k = first; k <= last; ++k) {
    bool ok = std::isfinite(board_y[k]) && std::isfinite(board_ay[k]);
    for (int i = 0; i < kBodySegmentCount; ++i) ok = ok && std::isfinite(segment_ay[i][k]);
    if (ok) use.push_back(k);
  }
  est.samples = static_cast<int>(use.size());
  if (est.samples < 6) {
    est.message = fmt::format("only {} usable contact samples; at least 6 are needed", est.samples);
    return est;
  }
  // Contact force on the diver (up): F = sum m_i (a_i + g). On the board it is
  // -F, so m_b a_b = -k y_b - F, i.e. m_b a_b + k y_b = -F: linear in (m_b, k).
  Eigen::MatrixXd a(est.samples, 2);
  Eigen::VectorXd b(est.samples);
  double mean_force = 0;
  for (int r = 0; r < est.samples; ++r) {
    const int k = use[r];
    double force = 0;
    for (int i = 0; i < kBodySegmentCount; ++i) {
      force += masses_kg[i] * (segment_ay[i][k] + kGravity_m_per_s2);
    }
    a(r, 0) = board_ay[k];
    a(r, 1) = board_y[k];
    b(r) = -force;
    mean_force += force / est.samples;
  }
  const Eigen::Vector2d p = a.colPivHouseholderQr().solve(b);
  est.effective_mass_kg = p(0);
  est.stiffness_n_per_m = p(1);
  est.rms_force_residual_n = std::sqrt((a * p - b).squaredNorm() / est.samples);
  est.mean_contact_force_n = mean_force;
  est.valid = est.stiffness_n_per_m > 0 && est.effective_mass_kg > 0;
  if (!est.valid) {
    est.message = fmt::format(
        "the fit gave non-physical values (k = {:.0f} N/m, m = {:.2f} kg); "
        "the board tip track may be too noisy or too short",
        est.stiffness_n_per_m, est.effective_mass_kg);
  }
  return est;
}

}  // namespace divelab::kinematics
