#include "kinematics/rotation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.h"
#include "core/numeric.h"

namespace divelab::kinematics {

void RotationOptions::Check() const {
  if (!(inertia_sd_fraction >= 0 && inertia_sd_fraction <= 0.5)) {
    throw Error(fmt::format("must be in [0, 0.5], got {}", inertia_sd_fraction),
                {.key = "rotation.inertia_sd_fraction"});
  }
}

namespace {

// The trunk line of the segment model (hip -> mid-shoulder).
Eigen::Vector2d MidShoulder(const std::array<Eigen::Vector2d, kLandmarkCount>& p) {
  return 0.5 * (p[Index(Landmark::kShoulderR)] + p[Index(Landmark::kShoulderL)]);
}

}  // namespace

std::array<double, kSegmentCount> RadiiOfGyration(InertiaModel model,
                                                  const SegmentParameters& params) {
  std::array<double, kSegmentCount> rho{};
  for (int s = 0; s < kSegmentCount; ++s) {
    const double table = params.radius_of_gyration_fraction[s];
    rho[s] = model == InertiaModel::kTable && std::isfinite(table) ? table : 1.0 / std::sqrt(12.0);
  }
  return rho;
}

double AngularMomentum(const SegmentModel& model, const std::array<double, kSegmentCount>& rho,
                       const std::array<Eigen::Vector2d, kLandmarkCount>& position,
                       const std::array<Eigen::Vector2d, kLandmarkCount>& velocity) {
  Eigen::Vector2d cg(0, 0), cg_v(0, 0);
  for (int l = 0; l < kLandmarkCount; ++l) {
    cg += model.cg_weights()(l) * position[l];
    cg_v += model.cg_weights()(l) * velocity[l];
  }
  double h = 0;
  for (int s = 0; s < kSegmentCount; ++s) {
    Eigen::Vector2d c(0, 0), v(0, 0);
    for (int l = 0; l < kLandmarkCount; ++l) {
      c += model.segment_weights()(s, l) * position[l];
      v += model.segment_weights()(s, l) * velocity[l];
    }
    const double m = model.segment_mass_kg()[s];
    const Eigen::Vector2d r = c - cg, u = v - cg_v;
    h += m * (r.y() * u.x() - r.x() * u.y());  // clockwise positive
    const SegmentEnds ends = SegmentEndpoints(static_cast<Segment>(s));
    const Eigen::Vector2d d = position[Index(ends.distal)] - position[Index(ends.proximal)];
    const Eigen::Vector2d dv = velocity[Index(ends.distal)] - velocity[Index(ends.proximal)];
    // I omega = m (rho L)^2 (d x d') / L^2 = m rho^2 (d x d').
    h += m * rho[s] * rho[s] * (d.y() * dv.x() - d.x() * dv.y());
  }
  return h;
}

namespace {

// An average adult's segment lengths between joint centres as fractions of
// stature: Winter, Biomechanics and Motor Control of Human Movement (4th ed.,
// 2009), Fig. 4.1, after Drillis and Contini (1966). The trunk is hip to
// shoulder (0.818 - 0.530), the thigh hip to knee (0.530 - 0.285), the shank
// knee to ankle (0.285 - 0.039). Zero: not judged (the head, the hands and
// the feet, whose keypoints a pose model places its own way).
constexpr std::array<double, kSegmentCount> kStatureFraction = {
    0, 0.288, 0.186, 0.186, 0.146, 0.146, 0, 0, 0.245, 0.245, 0.246, 0.246, 0, 0};

// Parents first, so that each segment's proximal end is rebuilt before it.
constexpr std::array<Segment, kSegmentCount> kChainOrder = {
    Segment::kTrunk,    Segment::kHeadNeck, Segment::kUpperArmR, Segment::kUpperArmL,
    Segment::kForearmR, Segment::kForearmL, Segment::kHandR,     Segment::kHandL,
    Segment::kThighR,   Segment::kThighL,   Segment::kShankR,    Segment::kShankL,
    Segment::kFootR,    Segment::kFootL};

// The moment of inertia about the CG: the angular momentum of a unit rigid
// spin (clockwise) about it.
double InertiaAboutCg(const SegmentModel& model, const std::array<double, kSegmentCount>& rho,
                      const std::array<Eigen::Vector2d, kLandmarkCount>& p) {
  Eigen::Vector2d cg(0, 0);
  for (int l = 0; l < kLandmarkCount; ++l) cg += model.cg_weights()(l) * p[l];
  std::array<Eigen::Vector2d, kLandmarkCount> spin;
  for (int l = 0; l < kLandmarkCount; ++l) spin[l] = {p[l].y() - cg.y(), cg.x() - p[l].x()};
  return AngularMomentum(model, rho, p, spin);
}

}  // namespace

ProportionCheck CheckProportions(const SegmentModel& model,
                                 const std::array<double, kSegmentCount>& rho,
                                 const std::array<std::vector<double>, kLandmarkCount>& x,
                                 const std::array<std::vector<double>, kLandmarkCount>& y,
                                 int flight_from, int flight_to) {
  ProportionCheck c;
  c.departure.fill(kNaN);
  const int n = static_cast<int>(x[0].size());
  auto point = [&](Landmark l, int k) {
    return Eigen::Vector2d(x[Index(l)][static_cast<size_t>(k)],
                           y[Index(l)][static_cast<size_t>(k)]);
  };
  // Each segment's length: its median over the clip.
  std::array<double, kSegmentCount> length{};
  double log_stature = 0;
  int judged = 0;
  for (int s = 0; s < kSegmentCount; ++s) {
    const SegmentEnds ends = SegmentEndpoints(static_cast<Segment>(s));
    std::vector<double> lengths;
    for (int k = 0; k < n; ++k) {
      const double len = (point(ends.distal, k) - point(ends.proximal, k)).norm();
      if (std::isfinite(len) && len > 0) lengths.push_back(len);
    }
    length[s] = Median(lengths);
    if (kStatureFraction[s] > 0 && std::isfinite(length[s])) {
      log_stature += std::log(length[s] / kStatureFraction[s]);
      ++judged;
    }
  }
  if (judged < 6) return c;
  c.stature_m = std::exp(log_stature / judged);
  std::array<double, kSegmentCount> scale{};
  for (int s = 0; s < kSegmentCount; ++s) {
    scale[s] = 1;
    if (kStatureFraction[s] > 0 && std::isfinite(length[s])) {
      c.departure[s] = length[s] / (c.stature_m * kStatureFraction[s]) - 1;
      scale[s] = 1 / (1 + c.departure[s]);
    }
  }
  std::vector<double> ratios;
  for (int k = std::max(0, flight_from); k <= std::min(flight_to, n - 1); ++k) {
    std::array<Eigen::Vector2d, kLandmarkCount> p, average;
    bool known = true;
    for (int l = 0; l < kLandmarkCount; ++l) {
      p[l] = point(static_cast<Landmark>(l), k);
      known = known && p[l].allFinite();
    }
    if (!known) continue;
    // The same segment directions from the hip out, the judged segments at
    // the average length; the far shoulder moves with the near one.
    average = p;
    for (Segment s : kChainOrder) {
      const SegmentEnds ends = SegmentEndpoints(s);
      const auto i = static_cast<size_t>(s);
      average[Index(ends.distal)] = average[Index(ends.proximal)] +
                                    scale[i] * (p[Index(ends.distal)] - p[Index(ends.proximal)]);
      if (s == Segment::kTrunk) {
        average[Index(Landmark::kShoulderL)] =
            p[Index(Landmark::kShoulderL)] +
            (average[Index(Landmark::kShoulderR)] - p[Index(Landmark::kShoulderR)]);
      }
    }
    const double as_seen = InertiaAboutCg(model, rho, p),
                 as_average = InertiaAboutCg(model, rho, average);
    if (as_average > 0) ratios.push_back(as_seen / as_average);
  }
  c.inertia_ratio = Median(ratios);
  return c;
}

RotationResult ComputeRotation(const RotationOptions& options, const SegmentModel& model,
                               const SegmentParameters& params, const std::vector<double>& time_s,
                               const std::array<std::vector<double>, kLandmarkCount>& x,
                               const std::array<std::vector<double>, kLandmarkCount>& y,
                               const std::array<std::vector<double>, kLandmarkCount>& vx,
                               const std::array<std::vector<double>, kLandmarkCount>& vy,
                               int flight_from, int flight_to) {
  const size_t n = time_s.size();
  const auto rho = RadiiOfGyration(options.inertia, params);
  RotationResult r;
  r.inertia_model = options.inertia == InertiaModel::kTable ? "table" : "rods";
  r.somersault_deg.assign(n, kNaN);
  r.somersault_rate_deg_per_s.assign(n, kNaN);
  r.angular_momentum_kg_m2_per_s.assign(n, kNaN);
  r.inertia_kg_m2.assign(n, kNaN);
  for (auto& s : r.segment_rate_deg_per_s) s.assign(n, kNaN);

  double previous = kNaN, previous_rate = kNaN, previous_t = kNaN;
  for (size_t k = 0; k < n; ++k) {
    std::array<Eigen::Vector2d, kLandmarkCount> p, v;
    bool known = true;
    for (int l = 0; l < kLandmarkCount; ++l) {
      p[l] = {x[l][k], y[l][k]};
      v[l] = {vx[l][k], vy[l][k]};
      known &= p[l].allFinite() && v[l].allFinite();
    }
    if (!known) continue;
    for (int s = 0; s < kSegmentCount; ++s) {
      const SegmentEnds ends = SegmentEndpoints(static_cast<Segment>(s));
      const Eigen::Vector2d d = p[Index(ends.distal)] - p[Index(ends.proximal)];
      const Eigen::Vector2d dv = v[Index(ends.distal)] - v[Index(ends.proximal)];
      const double len2 = d.squaredNorm();
      if (len2 > 1e-8)
        r.segment_rate_deg_per_s[s][k] =
            (d.y() * dv.x() - d.x() * dv.y()) / len2 * kDegreesPerRadian;
    }
    const Eigen::Vector2d hip = p[Index(Landmark::kHipR)], shoulder = MidShoulder(p);
    const Eigen::Vector2d d = shoulder - hip;
    const Eigen::Vector2d dv =
        0.5 * (v[Index(Landmark::kShoulderR)] + v[Index(Landmark::kShoulderL)]) -
        v[Index(Landmark::kHipR)];
    double angle = std::atan2(d.x(), d.y()) * kDegreesPerRadian;
    if (std::isfinite(previous)) {
      // Unwrap; across lost frames the body may have turned far: expect the
      // last rate to have continued, and take the branch nearest to that.
      const double expected =
          previous + (std::isfinite(previous_rate) ? previous_rate * (time_s[k] - previous_t) : 0);
      angle += 360.0 * std::round((expected - angle) / 360.0);
    }
    r.somersault_deg[k] = angle;
    const double len2 = d.squaredNorm();
    if (len2 > 1e-8)
      r.somersault_rate_deg_per_s[k] = (d.y() * dv.x() - d.x() * dv.y()) / len2 * kDegreesPerRadian;
    previous = angle;
    previous_rate = r.somersault_rate_deg_per_s[k];
    previous_t = time_s[k];

    r.angular_momentum_kg_m2_per_s[k] = AngularMomentum(model, rho, p, v);
    r.inertia_kg_m2[k] = InertiaAboutCg(model, rho, p);
  }

  // Flight statistics.
  std::vector<double> h;
  double first_angle = kNaN, last_angle = kNaN, first_t = kNaN, last_t = kNaN;
  for (int k = std::max(0, flight_from); k <= flight_to && k < static_cast<int>(n); ++k) {
    const double hk = r.angular_momentum_kg_m2_per_s[static_cast<size_t>(k)];
    if (!std::isfinite(hk)) continue;
    h.push_back(hk);
    if (!std::isfinite(first_angle)) {
      first_angle = r.somersault_deg[static_cast<size_t>(k)];
      first_t = time_s[static_cast<size_t>(k)];
    }
    last_angle = r.somersault_deg[static_cast<size_t>(k)];
    last_t = time_s[static_cast<size_t>(k)];
  }
  r.flight_samples = static_cast<int>(h.size());
  if (!h.empty()) {
    double mean = 0;
    for (double v : h) mean += v;
    mean /= static_cast<double>(h.size());
    double sq = 0;
    for (double v : h) sq += (v - mean) * (v - mean);
    r.flight_mean_kg_m2_per_s = mean;
    r.flight_sd_kg_m2_per_s = h.size() > 1 ? std::sqrt(sq / static_cast<double>(h.size() - 1)) : 0;
    r.flight_spread = std::abs(mean) > 1e-9 ? r.flight_sd_kg_m2_per_s / std::abs(mean) : 0;
    std::vector<double> sorted = h;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    std::vector<double> deviation;
    for (double v : h) deviation.push_back(std::abs(v - median));
    std::sort(deviation.begin(), deviation.end());
    r.flight_median_kg_m2_per_s = median;
    r.flight_robust_sd_kg_m2_per_s = 1.4826 * deviation[deviation.size() / 2];
    r.flight_robust_spread =
        std::abs(median) > 1e-9 ? r.flight_robust_sd_kg_m2_per_s / std::abs(median) : 0;
    r.median_sd_kg_m2_per_s =
        1.2533 * r.flight_robust_sd_kg_m2_per_s / std::sqrt(static_cast<double>(h.size()));
    for (double v : h) {
      if (std::abs(mean) > 1e-9)
        r.flight_max_deviation =
            std::max(r.flight_max_deviation, std::abs(v - mean) / std::abs(mean));
    }
    const size_t m = std::min<size_t>(3, h.size());
    double first = 0;
    for (size_t i = 0; i < m; ++i) first += h[i] / static_cast<double>(m);
    r.takeoff_kg_m2_per_s = first;
    r.flight_rotation_deg = last_angle - first_angle;
    if (last_t > first_t) r.mean_flight_rate_deg_per_s = r.flight_rotation_deg / (last_t - first_t);
  }
  return r;
}

}  // namespace divelab::kinematics
