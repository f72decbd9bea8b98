#include "kinematics/kinematics.h"
#include "kinematics/recognition.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <numeric>
#include <optional>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/numeric.h"

namespace divelab::kinematics {

std::string_view MovementPatternName(MovementPattern p) {
  switch (p) {
    case MovementPattern::kArmSwing:
      return "arm_swing";
    case MovementPattern::kHip:
      return "hip";
    case MovementPattern::kKnee:
      return "knee";
    case MovementPattern::kAnkle:
      return "ankle";
  }
  return "";
}

namespace {

// A movement pattern: the acceleration of one segment minus the one below it.
std::vector<double> RelativeAcceleration(const std::vector<double>& upper,
                                         const std::vector<double>& lower) {
  std::vector<double> r(upper.size());
  for (size_t k = 0; k < r.size(); ++k) r[k] = upper[k] - lower[k];
  return r;
}

}  // namespace

std::vector<std::vector<double>> MovementPatternsFromSegments(
    const SmoothingOptions& smoothing, const std::vector<double>& time_s,
    const std::vector<std::vector<double>>& segment_y_m) {
  const std::vector<double> w(time_s.size(), 1.0);
  std::vector<std::vector<double>> acc;
  for (const auto& y : segment_y_m) acc.push_back(Smooth(smoothing, time_s, y, w).acceleration);
  std::vector<std::vector<double>> patterns;
  for (size_t j = 0; j + 1 < acc.size(); ++j)
    patterns.push_back(RelativeAcceleration(acc[j], acc[j + 1]));
  return patterns;
}

namespace {

// Smooths one coordinate piecewise: lost runs longer than max_gap_s split the
// recording into pieces smoothed on their own (a spline bridging half a second
// of somersault would invent the motion); samples outside every piece, or in
// a piece too short to smooth, are NaN.
SmoothedSignal SmoothPieces(const SmoothingOptions& smoothing, const std::vector<double>& t,
                            const std::vector<double>& y, const std::vector<double>& w,
                            const std::vector<uint8_t>& lost, double max_gap_s) {
  const size_t n = t.size();
  SmoothedSignal out;
  out.position.assign(n, kNaN);
  out.velocity.assign(n, kNaN);
  out.acceleration.assign(n, kNaN);
  // Pieces: maximal runs between lost runs that are too long to bridge.
  std::vector<std::pair<size_t, size_t>> pieces;
  size_t start = 0;
  size_t k = 0;
  while (k < n) {
    if (!lost[k]) {
      ++k;
      continue;
    }
    size_t j = k;
    while (j < n && lost[j]) ++j;
    const double from = k == 0 ? t[0] : t[k - 1];
    const double to = j == n ? t[n - 1] : t[j];
    if (to - from > max_gap_s + 1e-9 || k == 0 || j == n) {
      if (k > start) pieces.emplace_back(start, k);
      start = j;
    }
    k = j;
  }
  if (start < n) pieces.emplace_back(start, n);
  bool first = true;
  for (const auto& [a, b] : pieces) {
    std::vector<double> pt(t.begin() + static_cast<long>(a), t.begin() + static_cast<long>(b));
    std::vector<double> py(b - a), pw(b - a);
    int positive = 0;
    for (size_t i = a; i < b; ++i) {
      const bool use = w[i] > 0 && std::isfinite(y[i]);
      py[i - a] = use ? y[i] : 0.0;
      pw[i - a] = use ? w[i] : 0.0;
      positive += use;
    }
    if (positive < 6 || pt.size() < 6) continue;
    const SmoothedSignal s = Smooth(smoothing, pt, py, pw);
    for (size_t i = a; i < b; ++i) {
      out.position[i] = s.position[i - a];
      out.velocity[i] = s.velocity[i - a];
      out.acceleration[i] = s.acceleration[i - a];
    }
    // The cut-off of the longest piece (the first one holds the approach and contact).
    if (first) {
      out.cutoff_hz = s.cutoff_hz;
      out.lambda_s5 = s.lambda_s5;
      first = false;
    }
  }
  if (first) {
    throw Error("too few samples to smooth", {}, "the landmark is present in fewer than 6 frames");
  }
  return out;
}

// FINA's positions in joint angles: tuck, knees and hips bent; pike, hips
// bent with the legs straight; straight, neither bent. The cut-offs are
// coaching estimates with room for the landmarks' +-5-8 degrees.
std::string ClassifyAerial(const AerialPosition& a) {
  if (a.samples == 0) return "unclear";
  if (a.knee_at_min_hip_deg < 115 && a.min_hip_deg < 110) return "tuck";
  if (a.min_hip_deg < 130 && a.knee_at_min_hip_deg >= 140) return "pike";
  if (a.min_hip_deg >= 150 && a.knee_at_min_hip_deg >= 150) return "straight";
  return "unclear";
}

double TrunkAngleDeg(const Kinematics& k, size_t i) {
  const double sx = 0.5 * (k.landmark_x_m[Index(Landmark::kShoulderR)][i] +
                           k.landmark_x_m[Index(Landmark::kShoulderL)][i]);
  const double sy = 0.5 * (k.landmark_y_m[Index(Landmark::kShoulderR)][i] +
                           k.landmark_y_m[Index(Landmark::kShoulderL)][i]);
  return std::atan2(sx - k.landmark_x_m[Index(Landmark::kHipR)][i],
                    sy - k.landmark_y_m[Index(Landmark::kHipR)][i]) *
         180.0 / std::numbers::pi;
}

// How far the lead point of an entry (the fingertips, or the toes) reaches
// from the CG when the body is stretched: the 90th percentile over the board
// contact and the first frames of the flight, where a diver reaches up for
// the take-off and leaves the board straight. NaN without them.
double EntryReach(const Kinematics& k, bool head_first) {
  const auto& ph = k.phases;
  if (!ph.takeoff.observed || ph.contact_start().index < 0) return kNaN;
  using L = Landmark;
  const std::array<L, 2> lead = head_first ? std::array<L, 2>{L::kFingertipR, L::kFingertipL}
                                           : std::array<L, 2>{L::kToeR, L::kToeL};
  std::vector<double> reach;
  const int last = std::min(static_cast<int>(k.time_s.size()) - 1, ph.takeoff.index + 5);
  for (int i = ph.contact_start().index; i <= last; ++i) {
    const auto iu = static_cast<size_t>(i);
    if (!k.pose_lost.empty() && k.pose_lost[iu]) continue;
    for (L l : lead) {
      const double d = std::hypot(k.landmark_x_m[Index(l)][iu] - k.cg_x_m[iu],
                                  k.landmark_y_m[Index(l)][iu] - k.cg_y.y_m[iu]);
      if (std::isfinite(d)) reach.push_back(d);
    }
  }
  return reach.size() < 5 ? kNaN : Percentile(std::move(reach), 0.9);
}

// The longest run of frames without a pose, ending in the water, across
// which the entry is still measured from the fitted body (s).
constexpr double kMaxEntryBridge_s = 0.03;
// A measured entry point's position uncertainty (m): a pose model's hand or
// foot keypoint, a hand's breadth at worst.
constexpr double kEntryPointSd_m = 0.03;

// The fingertip beyond a wrist, the toe beyond an ankle (their indices);
// -1 for any other landmark.
int ExtremityBeyond(int l) {
  using L = Landmark;
  switch (static_cast<L>(l)) {
    case L::kWristR:
      return Index(L::kFingertipR);
    case L::kWristL:
      return Index(L::kFingertipL);
    case L::kAnkleR:
      return Index(L::kToeR);
    case L::kAnkleL:
      return Index(L::kToeL);
    default:
      return -1;
  }
}

// An entry sd with half a segment's length (dx, dy) added in quadrature
// (unchanged when the segment is not known).
double WithHalfTheSegment(double sd, double dx, double dy) {
  const double segment = std::hypot(dx, dy);
  return std::isfinite(segment) ? std::hypot(sd, 0.5 * segment) : sd;
}

// Water contact: the first landmark to cross the water level, measured where
// the body is seen going in; otherwise the last seen pose carried along the
// fitted parabola, turning at its last somersault rate.
void FindEntry(const KinematicsOptions& o, Kinematics& out) {
  const double water = -o.entry.board_height_above_water_m;
  const int n = static_cast<int>(out.time_s.size());
  const auto& t = out.time_s;
  const FlightFit& f = out.flight;
  // The near side's points only: seen from the side the two sides go in at
  // one place, and the far side's are the ones the pose model sees worst
  // (the fit bridges them from less), so a far toe fitted a hand's breadth
  // off the near one would otherwise decide where the body went in.
  auto judged = [&](int l) { return !IsFarSide(static_cast<Landmark>(l), out.near_right); };
  auto lowest = [&](int k, int* which) {
    double low = kNaN;
    for (int l = 0; l < kLandmarkCount; ++l) {
      if (!judged(l)) continue;
      const double y = out.landmark_y_m[l][static_cast<size_t>(k)];
      if (std::isfinite(y) && !(y >= low)) {
        low = y;
        *which = l;
      }
    }
    return low;
  };
  const int from = out.phases.takeoff.index + 1;
  int last_seen = -1;
  for (int k = from; k <= out.phases.flight_end.index && k < n; ++k) {
    if (out.pose_lost[static_cast<size_t>(k)]) continue;
    int which = -1;
    const double low = lowest(k, &which);
    if (!std::isfinite(low)) continue;
    if (low <= water && t[static_cast<size_t>(k)] > f.apex_time_s) {
      // Across a short run of frames without a pose (the pose model often
      // loses a diver going in upside down for a frame or two) the crossing
      // is still measured, from the fitted body there: the body model
      // bridges such a run with the flight's physics, and a prediction from
      // the body last seen would carry an opening body's shape as fixed.
      const bool bridged = last_seen >= 0 && last_seen < k - 1 &&
                           t[static_cast<size_t>(k)] - t[static_cast<size_t>(last_seen)] <=
                               kMaxEntryBridge_s + 1e-9 &&
                           std::isfinite(out.landmark_y_m[which][static_cast<size_t>(k - 1)]) &&
                           out.landmark_y_m[which][static_cast<size_t>(k - 1)] > water;
      if (last_seen == k - 1 || bridged) {
        const double y0 = out.landmark_y_m[which][static_cast<size_t>(k - 1)];
        const double y1 = out.landmark_y_m[which][static_cast<size_t>(k)];
        const double u = y0 != y1 ? std::clamp((y0 - water) / (y0 - y1), 0.0, 1.0) : 1.0;
        const auto ku = static_cast<size_t>(k);
        out.entry.valid = true;
        out.entry.predicted = false;
        out.entry.time_s = t[ku - 1] + u * (t[ku] - t[ku - 1]);
        out.entry.distance_m = out.landmark_x_m[which][ku - 1] +
                               u * (out.landmark_x_m[which][ku] - out.landmark_x_m[which][ku - 1]);
        // A landmark's height known to kEntryPointSd_m moves the crossing
        // along the point's path by that much times its slant (capped: a
        // path skimming the surface is not read along its whole length).
        const double dx = out.landmark_x_m[which][ku] - out.landmark_x_m[which][ku - 1];
        const double dy = out.landmark_y_m[which][ku] - out.landmark_y_m[which][ku - 1];
        const double slant = std::min(5.0, std::abs(dx) / std::max(std::abs(dy), 1e-9));
        out.entry.distance_sd_m = kEntryPointSd_m * std::hypot(1.0, slant);
        // A wrist or an ankle in first, its fingertip or toe still above the
        // water: the hand or foot points up at the entry, which a diver's
        // does not. It is the pose model's hand or foot misread (measured on
        // the person-drawn pike at x264 CRF 28: the wrist in first, 7 cm
        // behind where the fingertips went in at CRF 18), so the first point
        // in is known to no better than half that segment's length.
        if (const int beyond = ExtremityBeyond(which); beyond >= 0) {
          out.entry.distance_sd_m = WithHalfTheSegment(
              out.entry.distance_sd_m, out.landmark_x_m[beyond][ku] - out.landmark_x_m[which][ku],
              out.landmark_y_m[beyond][ku] - out.landmark_y_m[which][ku]);
        }
        out.entry.point = std::string(LandmarkName(static_cast<Landmark>(which)));
      }
      break;
    }
    last_seen = k;
  }
  if (!out.entry.valid && last_seen > from + 2) {
    // The body as last seen, in its own frame (turned with the trunk): the
    // median over the last seen flight frames of each landmark's offset from
    // the CG, so that one misread frame does not decide; carried along the
    // fitted parabola, turning at the median somersault rate of those frames.
    std::vector<size_t> seen;
    for (int k = last_seen; k >= from && seen.size() < 10; --k) {
      const auto ku = static_cast<size_t>(k);
      if (!out.pose_lost[ku] && std::isfinite(TrunkAngleDeg(out, ku)) &&
          std::isfinite(out.cg_x_m[ku]))
        seen.push_back(ku);
    }
    std::vector<double> rates;
    for (size_t i = 0; i + 1 < seen.size(); ++i) {
      const size_t k1 = seen[i], k0 = seen[i + 1];
      rates.push_back(std::remainder(TrunkAngleDeg(out, k1) - TrunkAngleDeg(out, k0), 360.0) /
                      (t[k1] - t[k0]));
    }
    const double omega = Median(rates) * std::numbers::pi / 180.0;
    const auto kl = static_cast<size_t>(last_seen);
    std::array<Eigen::Vector2d, kLandmarkCount> offset;
    for (int l = 0; l < kLandmarkCount; ++l) {
      std::vector<double> bx, by;
      for (size_t k : seen) {
        const double th = TrunkAngleDeg(out, k) * std::numbers::pi / 180.0;
        const double dx = out.landmark_x_m[l][k] - out.cg_x_m[k];
        const double dy = out.landmark_y_m[l][k] - out.cg_y.y_m[k];
        if (!std::isfinite(dx) || !std::isfinite(dy)) continue;
        // Into the body frame: turn back (anticlockwise) by the trunk angle.
        bx.push_back(dx * std::cos(th) - dy * std::sin(th));
        by.push_back(dx * std::sin(th) + dy * std::cos(th));
      }
      offset[l] = {Median(bx), Median(by)};
    }
    // A known dive enters hands first (odd half somersaults) or feet first.
    if (o.dive) {
      using L = Landmark;
      const std::vector<L> hands = {L::kFingertipR, L::kFingertipL, L::kWristR, L::kWristL,
                                    L::kEarR};
      const std::vector<L> feet = {L::kToeR, L::kToeL, L::kAnkleR, L::kAnkleL};
      const auto& keep = o.dive->head_first() ? hands : feet;
      for (int l = 0; l < kLandmarkCount; ++l) {
        if (std::find(keep.begin(), keep.end(), static_cast<L>(l)) == keep.end())
          offset[l] = {kNaN, kNaN};
      }
    }
    const double theta_last = TrunkAngleDeg(out, kl) * std::numbers::pi / 180.0;
    for (double time = t[kl]; std::isfinite(omega) && time < t[kl] + 3.0; time += 0.001) {
      const double a = theta_last + omega * (time - t[kl]);
      const double c = std::cos(a), s = std::sin(a);
      double low = 1e9, low_x = 0;
      int which = 0;
      for (int l = 0; l < kLandmarkCount; ++l) {
        if (!judged(l) || !offset[l].allFinite()) continue;
        // Back to the plane, clockwise by a: (x, y) -> (x c + y s, -x s + y c).
        const double ox = offset[l].x() * c + offset[l].y() * s;
        const double oy = -offset[l].x() * s + offset[l].y() * c;
        if (f.CgY(time) + oy < low) {
          low = f.CgY(time) + oy;
          low_x = f.CgX(time) + ox;
          which = l;
        }
      }
      if (low <= water && time > f.apex_time_s) {
        out.entry.valid = true;
        out.entry.predicted = true;
        out.entry.time_s = time;
        out.entry.distance_m = low_x;
        // The flight fit's x at the entry, and the body's shape carried on.
        const double tau = time - f.takeoff_time_s;
        out.entry.distance_sd_m = std::hypot(f.x0_sd_m, f.vx0_sd_m_per_s * tau) + 0.05;
        // As measured: a wrist or ankle first, its hand or foot up.
        if (const int beyond = ExtremityBeyond(which); beyond >= 0) {
          const Eigen::Vector2d d = offset[beyond] - offset[which];
          out.entry.distance_sd_m = WithHalfTheSegment(out.entry.distance_sd_m, d.x(), d.y());
        }
        out.entry.point = std::string(LandmarkName(static_cast<Landmark>(which)));
        break;
      }
    }
  }
  if (!out.entry.valid) {
    out.warnings.push_back("no entry found: the flight was not seen long enough to predict it");
    return;
  }
  const double last_seen_s = last_seen >= 0 ? t[static_cast<size_t>(last_seen)] : kNaN;
  double reach_m = kNaN;
  if (out.entry.predicted && out.entry.time_s - last_seen_s > o.flight.max_entry_prediction_s) {
    // Where and how the body goes in rests on a shape it no longer has: no
    // distance, point or angle. Its time: a dive goes in straight, hands or
    // feet first, so the lead point is the diver's reach from the CG below
    // it, as long as the body was stretched on the board.
    out.entry.body_unknown = true;
    out.entry.distance_m = kNaN;
    out.entry.distance_sd_m = kNaN;
    out.entry.point.clear();
    if (o.dive) {
      reach_m = EntryReach(out, o.dive->head_first());
      const double drop = f.y0_m - water - reach_m;  // CG at take-off above its height at entry
      if (std::isfinite(drop)) {
        const double v = f.vy0_m_per_s;
        const double disc = v * v + 2 * kGravity_m_per_s2 * drop;
        if (disc >= 0)
          out.entry.time_s = f.takeoff_time_s + (v + std::sqrt(disc)) / kGravity_m_per_s2;
      }
    }
  }
  out.entry.water_y_m = water;
  out.entry.cg_vx_m_per_s = f.vx0_m_per_s;
  out.entry.cg_vy_m_per_s =
      f.vy0_m_per_s - kGravity_m_per_s2 * (out.entry.time_s - f.takeoff_time_s);
  Event e;
  e.time_s = out.entry.time_s;
  e.observed = !out.entry.predicted;
  e.index = -1;
  for (int k = 0; k < n; ++k) {
    if (t[static_cast<size_t>(k)] >= e.time_s - 1e-12) {
      e.index = k;
      e.frame = out.frame[static_cast<size_t>(k)];
      break;
    }
  }
  out.phases.entry = e;
  out.phases.entry_predicted = out.entry.predicted;
  if (out.entry.predicted) {
    if (out.entry.body_unknown) {
      const std::string how =
          std::isfinite(reach_m)
              ? fmt::format(
                    "from a straight body going in {} first, reaching {:.2f} m from the CG "
                    "as on the board",
                    o.dive->head_first() ? "hands" : "feet", reach_m)
              : std::string("from the body last seen");
      out.warnings.push_back(fmt::format(
          "the entry is predicted, not seen, {:.2f} s after the body was last seen ({:.3f} s; "
          "flight.max_entry_prediction_s {:.2f} s): its time ({:.3f} s, {}) is given, but not "
          "where the body went in nor its angle — the diver opens for the entry in between",
          out.entry.time_s - last_seen_s, last_seen_s, o.flight.max_entry_prediction_s,
          out.entry.time_s, how));
    } else {
      out.warnings.push_back(fmt::format(
          "the entry is predicted, not seen: {} reaches the water at {:.3f} s, {:.2f} m from the "
          "tip (the body was last seen at {:.3f} s)",
          out.entry.point, out.entry.time_s, out.entry.distance_m, last_seen_s));
    }
  }
}

}  // namespace

namespace {

using LandmarkSeries = std::array<std::vector<double>, kLandmarkCount>;

// Every landmark coordinate smoothed, with its derivatives.
struct SmoothedLandmarks {
  LandmarkSeries px, py, vx, vy, ax, ay;
};

// A weighted sum of the landmarks' series: every centre of mass is linear in them.
std::vector<double> Combine(const LandmarkRow& weights, const LandmarkSeries& s) {
  std::vector<double> v(s[0].size(), 0.0);
  for (int l = 0; l < kLandmarkCount; ++l) {
    if (weights(l) == 0) continue;
    for (size_t k = 0; k < v.size(); ++k) v[k] += weights(l) * s[l][k];
  }
  return v;
}

// Smooth every landmark coordinate; the cut-offs chosen go into `out`.
SmoothedLandmarks SmoothLandmarks(const KinematicsOptions& o, const LandmarkTrack& track,
                                  const PreparedLandmarks& prepared, Kinematics& out) {
  SmoothedLandmarks sm;
  std::vector<double> cutoffs;
  for (int l = 0; l < kLandmarkCount; ++l) {
    try {
      const SmoothedSignal sx = SmoothPieces(o.smoothing, track.time_s, prepared.x_m[l],
                                             prepared.weight[l], prepared.lost, o.input.max_gap_s);
      const SmoothedSignal sy = SmoothPieces(o.smoothing, track.time_s, prepared.y_m[l],
                                             prepared.weight[l], prepared.lost, o.input.max_gap_s);
      sm.px[l] = sx.position;
      sm.vx[l] = sx.velocity;
      sm.ax[l] = sx.acceleration;
      sm.py[l] = sy.position;
      sm.vy[l] = sy.velocity;
      sm.ay[l] = sy.acceleration;
      cutoffs.push_back(sx.cutoff_hz);
      cutoffs.push_back(sy.cutoff_hz);
    } catch (Error& e) {
      // A config error names its key (the smoothing's setting), not the data.
      if (e.kind() != ErrorKind::kConfig) {
        e.WithFile(track.source);
        e.WithKey(std::string(LandmarkName(static_cast<Landmark>(l))));
      }
      throw;
    }
  }
  std::sort(cutoffs.begin(), cutoffs.end());
  out.cutoff_min_hz = cutoffs.front();
  out.cutoff_max_hz = cutoffs.back();
  out.cutoff_median_hz = cutoffs[cutoffs.size() / 2];
  out.landmark_x_m = sm.px;
  out.landmark_y_m = sm.py;
  return sm;
}

// Whether the landmarks go through the body model: asked for, or (auto) a
// track whose confidences say most of its samples are uncertain (a pose
// model's, or an import's likelihoods). Markers are sure of nearly every
// sample (a marker half hidden is the exception), and the spline serves them.
bool UsesBodyModel(LandmarkSmoothing method, const LandmarkTrack& track) {
  if (method == LandmarkSmoothing::kModel) return true;
  if (method != LandmarkSmoothing::kAuto) return false;
  long present = 0, uncertain = 0;
  for (const auto& c : track.confidence) {
    for (double v : c) {
      if (!std::isfinite(v) || v <= 0) continue;
      ++present;
      uncertain += v < 0.999 ? 1 : 0;
    }
  }
  return 2 * uncertain > present;
}

// What the pose model misread, where the first pass's phases say a body
// cannot look or move that way (legs up before take-off; a flight pose that
// jumps), is left to the body model's fit.
void SetAsideMisreads(const KinematicsOptions& o, const LandmarkTrack& track,
                      const SmoothedLandmarks& sm, PreparedLandmarks& prepared, Kinematics& out) {
  if (!out.phases.takeoff.observed) return;
  const LegMisreads misread =
      SetAsideLegsAboveTheHips(o.input.min_leg_drop_fraction, out.phases.takeoff.index,
                               sm.py[Index(Landmark::kHipR)], prepared);
  out.misread_leg_frames = misread.frames;
  auto frames_of = [&](const std::vector<uint8_t>& flags) {
    std::vector<long> frames;
    for (size_t k = 0; k < flags.size(); ++k)
      if (flags[k]) frames.push_back(track.frame[k]);
    return FrameRanges(frames);
  };
  if (misread.frames > 0) {
    out.warnings.push_back(fmt::format(
        "the pose model read a leg pointing upward before take-off in {} frames ({}): a diver's "
        "ankles hang below the hips there, so those legs were left out and the body model "
        "bridges them (input.min_leg_drop_fraction)",
        misread.frames, frames_of(misread.frame)));
  }
  const FlightMisreads flight = SetAsideInconsistentFlightFrames(
      o.input.max_flight_pose_jump_deg, out.phases.takeoff.index + 1, prepared);
  out.misread_flight_frames = flight.frames;
  out.pose_lost = prepared.lost;  // the set-aside flight frames among them
  if (flight.frames > 0) {
    out.warnings.push_back(fmt::format(
        "in flight the pose model's body turned or bent faster than a body can in {} frames ({}; "
        "an upside-down diver read as standing): they count as frames without a pose, bridged "
        "by the body model's physics, and no number is measured in them "
        "(input.max_flight_pose_jump_deg)",
        flight.frames, frames_of(flight.frame)));
  }
}

// The board tip over the contact [td, to], smoothed over the contact only
// (its velocity jumps at touchdown): position and acceleration per sample,
// NaN outside; empty when it is too short or not tracked.
struct ContactBoard {
  std::vector<double> y_m, ay_m_per_s2;
};
ContactBoard ContactBoardOf(const KinematicsOptions& o, const LandmarkTrack& track,
                            const std::vector<double>& time_s, int td, int to) {
  ContactBoard b;
  if (!track.has_board() || td < 0 || to - td + 1 < 8) return b;
  std::vector<double> t(time_s.begin() + td, time_s.begin() + to + 1);
  std::vector<double> yb(t.size()), wb(t.size());
  for (int k = td; k <= to; ++k) {
    const double v = track.board_tip_y_m[static_cast<size_t>(k)];
    yb[static_cast<size_t>(k - td)] = std::isfinite(v) ? v : 0.0;
    wb[static_cast<size_t>(k - td)] = std::isfinite(v) ? 1.0 : 0.0;
  }
  const SmoothedSignal sb = Smooth(o.smoothing, t, yb, wb);
  b.y_m.assign(time_s.size(), kNaN);
  b.ay_m_per_s2.assign(time_s.size(), kNaN);
  for (size_t i = 0; i < t.size(); ++i) {
    b.y_m[static_cast<size_t>(td) + i] = sb.position[i];
    b.ay_m_per_s2[static_cast<size_t>(td) + i] = sb.acceleration[i];
  }
  return b;
}

// The landmarks from the body-model fit, with the phases of a first pass as
// its physics priors (flight: free fall; contact: the toes on the board).
// Replaces the per-coordinate smoothing in `sm`.
void FitBody(const KinematicsOptions& o, const LandmarkTrack& track,
             const PreparedLandmarks& prepared, const SegmentModel& model,
             const SegmentParameters& params, int facing_sign, SmoothedLandmarks& sm,
             Kinematics& out) {
  // A second fit (the phases moved) keeps the first's smoothness weight:
  // the cross-validation does not depend on the physics priors' windows.
  BodyModelOptions bo = o.body_model;
  std::vector<std::pair<double, double>> cv_scores;
  const bool refit = out.body_model.fitted();
  if (refit) {
    bo.cutoff_candidates_hz = {out.body_model.cutoff_hz};
    cv_scores = out.body_model.cv_scores;
  }
  BodyModelPriors priors;
  priors.facing_sign = facing_sign;
  // The somersault's angular momentum is constant in the air, unless the
  // diver twists (group 5): a twist moves it between the axes.
  priors.angular_momentum = !(o.dive && o.dive->group == 5);
  priors.segment_weights = model.segment_weights();
  priors.segment_mass_kg = model.segment_mass_kg();
  priors.radius_of_gyration = RadiiOfGyration(o.rotation.inertia, params);
  priors.near_right = prepared.near_right;
  priors.cg_weights = model.cg_weights();
  const DivePhases& ph = out.phases;
  if (ph.takeoff.observed) {
    priors.flight_first = ph.takeoff.index + 1;
    priors.flight_last = ph.flight_end.index;
    if (ph.contact_start().index >= 0) {
      priors.contact_first = ph.contact_start().index;
      priors.contact_last = ph.takeoff.index;
    }
  }
  if (o.phases.surface == Surface::kFloor && ph.takeoff.observed) {
    // The floor is at y = 0 under the toes while they stand on it, before
    // the take-off and from two samples after the landing (the first
    // pass's landing may be a sample early); the free fall stops a sample
    // before the first pass's flight end, where it may already be landing.
    priors.board_y_m.assign(track.size(), 0.0);
    priors.flight_first = ph.takeoff.index + 2;
    priors.contact_last = ph.takeoff.index - 1;
    priors.flight_last = std::max(priors.flight_first, ph.flight_end.index - 1);
    if (ph.landing.observed) {
      priors.landed_first = ph.landing.index + 2;
      priors.landed_last = static_cast<int>(track.size()) - 1;
    }
  } else if (!out.board_tip_y_m.empty()) {
    priors.board_y_m = out.board_tip_y_m;
    // The smoothed tip bridges short losses; a tip lost for most of the
    // contact gives the toes nothing to follow, and the coach is told.
    if (priors.contact_last >= priors.contact_first && !track.board_tip_y_m.empty()) {
      int seen = 0;
      for (int k = priors.contact_first; k <= priors.contact_last; ++k)
        seen += std::isfinite(track.board_tip_y_m[static_cast<size_t>(k)]) ? 1 : 0;
      const int frames = priors.contact_last - priors.contact_first + 1;
      if (2 * seen < frames) {
        if (!refit)
          out.warnings.push_back(fmt::format(
              "the board tip is tracked in only {} of the {} contact frames: the body model's toes "
              "follow it only where it was seen, and the contact's accelerations rest on the "
              "landmarks alone elsewhere",
              seen, frames));
        for (int k = priors.contact_first; k <= priors.contact_last; ++k)
          if (!std::isfinite(track.board_tip_y_m[static_cast<size_t>(k)]))
            priors.board_y_m[static_cast<size_t>(k)] = kNaN;
      }
    }
  }
  // The board's force on the diver in contact, when the board is known.
  if (o.contact_board_stiffness_n_per_m > 0 && !priors.board_y_m.empty() &&
      priors.contact_last > priors.contact_first) {
    const ContactBoard b =
        ContactBoardOf(o, track, track.time_s, priors.contact_first, priors.contact_last);
    if (!b.y_m.empty()) {
      priors.contact_board_y_m = b.y_m;
      priors.contact_board_ay_m_per_s2 = b.ay_m_per_s2;
      for (int k = priors.contact_first; k <= priors.contact_last; ++k) {
        const auto i = static_cast<size_t>(k);
        // Where the tip was lost the smoothed board is a bridge, not a measurement.
        if (!std::isfinite(priors.board_y_m[i])) priors.contact_board_y_m[i] = kNaN;
      }
      priors.board_stiffness_n_per_m = o.contact_board_stiffness_n_per_m;
      priors.board_effective_mass_kg = o.contact_board_effective_mass_kg;
      const auto& m = model.segment_mass_kg();
      priors.body_mass_kg = std::accumulate(m.begin(), m.end(), 0.0);
    }
  }
  BodyModelFit fit;
  try {
    fit = FitBodyModel(bo, priors, track.time_s, prepared.x_m, prepared.y_m, prepared.weight,
                       prepared.lost, sm.px, sm.py);
  } catch (Error& e) {
    e.WithFile(track.source);
    throw;
  }
  sm.px = fit.px;
  sm.py = fit.py;
  sm.vx = fit.vx;
  sm.vy = fit.vy;
  sm.ax = fit.ax;
  sm.ay = fit.ay;
  out.landmark_x_m = sm.px;
  out.landmark_y_m = sm.py;
  out.cutoff_min_hz = out.cutoff_median_hz = out.cutoff_max_hz = fit.cutoff_hz;
  if (!cv_scores.empty()) fit.cv_scores = cv_scores;
  out.body_model = std::move(fit);
}

// The measured landmarks, with the smoothed value inside short gaps (the
// spline bridges them) and a confidence per sample for the CG's.
struct MeasuredLandmarks {
  LandmarkSeries x, y, confidence;
};

MeasuredLandmarks Measured(const PreparedLandmarks& prepared, const SmoothedLandmarks& sm,
                           size_t n) {
  MeasuredLandmarks m;
  for (int l = 0; l < kLandmarkCount; ++l) {
    m.x[l].assign(n, kNaN);
    m.y[l].assign(n, kNaN);
    m.confidence[l].assign(n, 0.0);
    for (size_t k = 0; k < n; ++k) {
      if (prepared.weight[l][k] > 0) {
        m.x[l][k] = prepared.x_m[l][k];
        m.y[l][k] = prepared.y_m[l][k];
        // A sample from the other side is a stand-in, not a measurement.
        m.confidence[l][k] =
            std::min(1.0, prepared.weight[l][k]) * (prepared.substituted[l][k] ? 0.8 : 1.0);
      } else if (!prepared.lost[k] && std::isfinite(sm.px[l][k])) {
        m.x[l][k] = sm.px[l][k];
        m.y[l][k] = sm.py[l][k];
        m.confidence[l][k] = 0.5;
      }
    }
  }
  return m;
}

// The board tip smoothed over the whole recording, for the phases; returns
// the weights of its samples (empty without a tracked board).
std::vector<double> SmoothBoardTip(const KinematicsOptions& o, const LandmarkTrack& track,
                                   Kinematics& out) {
  const size_t n = track.size();
  std::vector<double> board_w;
  if (!track.has_board()) return board_w;
  board_w.assign(n, 0.0);
  std::vector<double> board_y(n, 0.0);
  int present = 0;
  for (size_t k = 0; k < n; ++k) {
    if (std::isfinite(track.board_tip_y_m[k])) {
      board_w[k] = 1.0;
      board_y[k] = track.board_tip_y_m[k];
      ++present;
    }
  }
  if (present >= 6) {
    out.board_tip_y_m = Smooth(o.smoothing, track.time_s, board_y, board_w).position;
    // Before the board is first found and after it is last, the smoothing's
    // continuation is a parabola, not the board (one lost in its press would
    // be drawn on down by metres, and read as the deepest depression): none.
    const auto seen = [&](size_t k) { return board_w[k] > 0; };
    for (size_t k = 0; k < n && !seen(k); ++k) out.board_tip_y_m[k] = std::nan("");
    for (size_t k = n; k-- > 0 && !seen(k);) out.board_tip_y_m[k] = std::nan("");
  } else {
    out.warnings.push_back("the board tip is tracked in fewer than 6 frames: not used");
  }
  return board_w;
}

// The phases, from the toes, the board and the CG with the table's masses
// (the phases come before any estimate).
void FindPhases(const KinematicsOptions& o, const LandmarkTrack& track, const SegmentModel& model,
                const SmoothedLandmarks& sm, Kinematics& out) {
  const size_t n = track.size();
  PhaseInputs pin;
  pin.time_s = out.time_s;
  pin.frame = out.frame;
  pin.toe_y_m.resize(n);
  pin.toe_x_m.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const double r = sm.py[Index(Landmark::kToeR)][k], l = sm.py[Index(Landmark::kToeL)][k];
    const bool right_lower = !(l < r);
    pin.toe_y_m[k] = right_lower ? r : l;
    pin.toe_x_m[k] =
        right_lower ? sm.px[Index(Landmark::kToeR)][k] : sm.px[Index(Landmark::kToeL)][k];
  }
  if (!out.board_tip_y_m.empty() && o.phases.surface != Surface::kFloor) {
    pin.board_y_m = out.board_tip_y_m;
    pin.board_raw_y_m = track.board_tip_y_m;
  }
  pin.cg_y_m = Combine(model.cg_weights(), sm.py);
  pin.cg_vy_m_per_s = Combine(model.cg_weights(), sm.vy);
  pin.cg_ay_m_per_s2 = Combine(model.cg_weights(), sm.ay);
  try {
    out.phases = DetectPhases(o.phases, pin);
  } catch (Error& e) {
    e.WithFile(track.source);
    throw;
  }
}

// Segment masses from the flight phase (when estimated and applied, the
// model's masses change), then the segments', the CG's and the toes'
// kinematics, the CG's confidence and the movement patterns.
void CentresOfMass(const KinematicsOptions& o, SegmentModel& model, const SmoothedLandmarks& sm,
                   const MeasuredLandmarks& measured, Kinematics& out) {
  const size_t n = out.time_s.size();
  std::array<std::vector<double>, kBodySegmentCount> seg_raw_y, seg_raw_x;
  for (int b = 0; b < kBodySegmentCount; ++b) {
    seg_raw_y[b] = Combine(model.body_segment_weights().row(b), measured.y);
    seg_raw_x[b] = Combine(model.body_segment_weights().row(b), measured.x);
  }
  const int flight_last_guess = out.phases.flight_end.index;
  if (o.estimation.segment_masses && out.phases.takeoff.observed) {
    out.segment_masses = EstimateSegmentMasses(
        o.estimation, model.body_segment_mass_kg(), out.time_s, seg_raw_y, seg_raw_x,
        out.phases.takeoff.index + 1 + o.flight.skip_frames, flight_last_guess);
    if (!out.segment_masses.valid) {
      out.warnings.push_back("segment masses not estimated: " + out.segment_masses.message);
    } else if (o.estimation.apply_segment_masses) {
      model.SetBodySegmentMasses(out.segment_masses.estimated_kg);
    }
  }
  out.masses_used_kg = model.body_segment_mass_kg();

  for (int b = 0; b < kBodySegmentCount; ++b) {
    const LandmarkRow w = model.body_segment_weights().row(b);
    out.segments[b].y_m = Combine(w, sm.py);
    out.segments[b].vy_m_per_s = Combine(w, sm.vy);
    out.segments[b].ay_m_per_s2 = Combine(w, sm.ay);
  }
  const LandmarkRow& cgw = model.cg_weights();
  out.cg_y.y_m = Combine(cgw, sm.py);
  out.cg_y.vy_m_per_s = Combine(cgw, sm.vy);
  out.cg_y.ay_m_per_s2 = Combine(cgw, sm.ay);
  out.cg_x_m = Combine(cgw, sm.px);
  out.cg_vx_m_per_s = Combine(cgw, sm.vx);
  out.cg_ax_m_per_s2 = Combine(cgw, sm.ax);
  {
    LandmarkRow toes = LandmarkRow::Zero();
    toes(Index(Landmark::kToeR)) = toes(Index(Landmark::kToeL)) = 0.5;
    out.toe_y.y_m = Combine(toes, sm.py);
    out.toe_y.vy_m_per_s = Combine(toes, sm.vy);
    out.toe_y.ay_m_per_s2 = Combine(toes, sm.ay);
  }
  out.raw_cg_x_m = Combine(cgw, measured.x);
  out.raw_cg_y_m = Combine(cgw, measured.y);
  out.cg_confidence.assign(n, 0.0);
  double total = 0;
  for (int l = 0; l < kLandmarkCount; ++l) total += std::abs(cgw(l));
  for (size_t k = 0; k < n; ++k) {
    double c = 0;
    for (int l = 0; l < kLandmarkCount; ++l) c += std::abs(cgw(l)) * measured.confidence[l][k];
    out.cg_confidence[k] = std::isfinite(out.raw_cg_y_m[k]) ? c / total : 0.0;
  }

  for (int p = 0; p < kMovementPatternCount; ++p) {
    out.movement_patterns[p] =
        RelativeAcceleration(out.segments[p].ay_m_per_s2, out.segments[p + 1].ay_m_per_s2);
  }
  // The body model's jackknife refits, as patterns.
  out.movement_pattern_jackknife.clear();
  for (const auto& ay : out.body_model.jackknife_ay) {
    std::array<std::vector<double>, kBodySegmentCount> seg;
    for (int b = 0; b < kBodySegmentCount; ++b)
      seg[b] = Combine(model.body_segment_weights().row(b), ay);
    auto& patterns = out.movement_pattern_jackknife.emplace_back();
    for (int p = 0; p < kMovementPatternCount; ++p)
      patterns[p] = RelativeAcceleration(seg[p], seg[p + 1]);
  }
}

namespace silhouette {

// The silhouette centroid's offset from the pose's CG in seen frames.
struct Offset {
  double t, x, y;
};

// The offset at the ends of a gap: the median of the three seen frames
// nearest it on that side, at their median time.
Offset End(const std::vector<Offset>& side, bool last_three) {
  const size_t m = std::min<size_t>(3, side.size());
  std::vector<double> t, x, y;
  for (size_t i = 0; i < m; ++i) {
    const Offset& o = side[last_three ? side.size() - 1 - i : i];
    t.push_back(o.t);
    x.push_back(o.x);
    y.push_back(o.y);
  }
  return {Median(t), Median(x), Median(y)};
}

// The offset across a gap: a straight line between its ends, or the one
// end's offset held.
Offset Across(const std::optional<Offset>& before, const std::optional<Offset>& after, double t) {
  if (before && after) {
    const double u = (t - before->t) / (after->t - before->t);
    return {t, before->x + u * (after->x - before->x), before->y + u * (after->y - before->y)};
  }
  return before ? Offset{t, before->x, before->y} : Offset{t, after->x, after->y};
}

// How well that predicts a gap of `length` samples inside the seen frames
// themselves: the RMS error (each axis) over every such gap that has three
// seen frames either side (or on the one side a one-sided gap has); NaN
// where none fits.
double CrossValidated(const std::vector<Offset>& side, size_t length, bool two_sided,
                      bool gap_after) {
  double square = 0;
  long count = 0;
  for (size_t p = 0; p + length <= side.size(); ++p) {
    const bool room_before = p >= 3, room_after = p + length + 3 <= side.size();
    std::optional<Offset> before, after;
    if (two_sided) {
      if (!room_before || !room_after) continue;
      before =
          End({side.begin() + static_cast<long>(p) - 3, side.begin() + static_cast<long>(p)}, true);
      after = End({side.begin() + static_cast<long>(p + length),
                   side.begin() + static_cast<long>(p + length + 3)},
                  false);
    } else if (gap_after) {
      if (!room_before) continue;
      before =
          End({side.begin() + static_cast<long>(p) - 3, side.begin() + static_cast<long>(p)}, true);
    } else {
      if (!room_after) continue;
      after = End({side.begin() + static_cast<long>(p + length),
                   side.begin() + static_cast<long>(p + length + 3)},
                  false);
    }
    for (size_t i = p; i < p + length; ++i) {
      const Offset o = Across(before, after, side[i].t);
      square += std::pow(o.x - side[i].x, 2) + std::pow(o.y - side[i].y, 2);
      count += 2;
    }
  }
  return count > 0 ? std::sqrt(square / static_cast<double>(count)) : std::nan("");
}

}  // namespace silhouette

// Where the pose was lost, the CG from the diver's silhouette
// (digitize/silhouette.h): its centroid plus its offset from the pose's CG,
// which turns and changes with the body (a pike's centroid and CG part by
// 10 cm), taken from the seen frames either side of each lost run and
// drawn straight across it (held from the one side at a run's end). Its sd
// has three parts: the pose CG's own scatter; how well drawing straight
// across a gap that long predicts the seen frames' own offsets (a
// cross-validation); and, at a run with both sides, how far the offset's
// far end departs from where its near side was heading, spread over the
// gap as a bridge (largest at its middle). The flight fit weighs each
// sample by the pose CG's scatter over that sd, squared, as a
// least-squares fit of samples with two sds would.
void CgFromSilhouettes(const KinematicsOptions& o, const LandmarkTrack& track, Kinematics& out) {
  using silhouette::Offset;
  const size_t n = out.time_s.size();
  out.cg_from_silhouette.assign(n, 0);
  out.silhouette_sd_m.assign(n, std::nan(""));
  if (!track.has_silhouette()) return;
  auto has_silhouette = [&](size_t k) {
    return std::isfinite(track.silhouette_x_m[k]) && std::isfinite(track.silhouette_y_m[k]);
  };
  auto reference = [&](size_t k) {
    return has_silhouette(k) && !out.pose_lost[k] && std::isfinite(out.raw_cg_x_m[k]) &&
           std::isfinite(out.raw_cg_y_m[k]);
  };
  auto offset = [&](size_t k) {
    return Offset{out.time_s[k], out.raw_cg_x_m[k] - track.silhouette_x_m[k],
                  out.raw_cg_y_m[k] - track.silhouette_y_m[k]};
  };
  std::vector<double> scatter;
  for (size_t k = 0; k < n; ++k) {
    if (reference(k) && std::isfinite(out.cg_x_m[k]) && std::isfinite(out.cg_y.y_m[k])) {
      scatter.push_back(out.raw_cg_x_m[k] - out.cg_x_m[k]);
      scatter.push_back(out.raw_cg_y_m[k] - out.cg_y.y_m[k]);
    }
  }
  auto spread = [](std::vector<double> v) {
    const double centre = Median(v);
    for (double& x : v) x = std::abs(x - centre);
    return 1.4826 * Median(v);
  };
  const double pose_sd = scatter.size() >= 6 ? std::max(spread(scatter), 1e-3) : std::nan("");
  std::vector<long> unrelated;
  for (size_t k = 0; k < n;) {
    if (!(out.pose_lost[k] && has_silhouette(k))) {
      ++k;
      continue;
    }
    size_t end = k;
    while (end < n && out.pose_lost[end] && has_silhouette(end)) ++end;
    const double window = o.input.silhouette_window_s;
    std::vector<Offset> before, after;
    std::vector<double> confidences;
    for (size_t j = 0; j < n; ++j) {
      if (!reference(j)) continue;
      const bool is_before = j < k && out.time_s[j] >= out.time_s[k] - window;
      const bool is_after = j >= end && out.time_s[j] <= out.time_s[end - 1] + window;
      if (is_before) before.push_back(offset(j));
      if (is_after) after.push_back(offset(j));
      if (is_before || is_after) confidences.push_back(out.cg_confidence[j]);
    }
    const bool two_sided = before.size() >= 3 && after.size() >= 3;
    const size_t length = end - k;
    std::optional<Offset> near_before, near_after;
    if (before.size() >= 3) near_before = silhouette::End(before, true);
    if (after.size() >= 3) near_after = silhouette::End(after, false);
    double cv = std::nan("");
    if (near_before || near_after) {
      std::vector<double> errors;
      for (const auto* side : {&before, &after}) {
        const double e = silhouette::CrossValidated(*side, length, two_sided, !near_after);
        if (std::isfinite(e)) errors.push_back(e);
      }
      if (!errors.empty()) cv = *std::max_element(errors.begin(), errors.end());
    }
    if (!std::isfinite(cv) || !std::isfinite(pose_sd)) {
      for (size_t j = k; j < end; ++j) unrelated.push_back(out.frame[j]);
      k = end;
      continue;
    }
    // Where the near side's own trend (a line through its seen frames)
    // would have put the far end, against where it is.
    double departure = 0;
    if (two_sided) {
      Eigen::MatrixXd a(static_cast<Eigen::Index>(before.size()), 2);
      Eigen::MatrixXd b(static_cast<Eigen::Index>(before.size()), 2);
      for (size_t i = 0; i < before.size(); ++i) {
        const auto r = static_cast<Eigen::Index>(i);
        a(r, 0) = 1;
        a(r, 1) = before[i].t - near_before->t;
        b(r, 0) = before[i].x;
        b(r, 1) = before[i].y;
      }
      const Eigen::MatrixXd line = a.colPivHouseholderQr().solve(b);
      const double dt = near_after->t - near_before->t;
      departure = std::hypot(near_after->x - (line(0, 0) + line(1, 0) * dt),
                             near_after->y - (line(0, 1) + line(1, 1) * dt)) /
                  std::sqrt(2.0);
    }
    const double confidence = Median(confidences);
    for (size_t j = k; j < end; ++j) {
      const Offset at = silhouette::Across(near_before, near_after, out.time_s[j]);
      const double u =
          two_sided
              ? std::clamp((out.time_s[j] - near_before->t) / (near_after->t - near_before->t), 0.0,
                           1.0)
              : 0.0;
      const double sd =
          std::sqrt(pose_sd * pose_sd + cv * cv + departure * departure * u * (1 - u));
      out.raw_cg_x_m[j] = track.silhouette_x_m[j] + at.x;
      out.raw_cg_y_m[j] = track.silhouette_y_m[j] + at.y;
      out.silhouette_sd_m[j] = sd;
      out.cg_from_silhouette[j] = 1;
      out.cg_confidence[j] = confidence;
      out.silhouette_frames.push_back(out.frame[j]);
      out.silhouette_cg_sd_m = std::max(out.silhouette_cg_sd_m, sd);
    }
    k = end;
  }
  out.silhouette_pose_sd_m = std::isfinite(pose_sd) ? pose_sd : 0;
  if (!unrelated.empty()) {
    out.warnings.push_back(fmt::format(
        "the diver's silhouette is known in frames {}, where the pose was lost or set aside, but "
        "too few seen frames beside them (input.silhouette_window_s) relate it to the CG: those "
        "frames have no CG",
        FrameRanges(unrelated)));
  }
  if (!out.silhouette_frames.empty()) {
    out.warnings.push_back(fmt::format(
        "the pose was lost in frames {}: their CG comes from the diver's silhouette, within "
        "{:.0f} mm (sd; the pose's CG scatters {:.0f} mm), weighed accordingly in the flight's fit",
        FrameRanges(out.silhouette_frames), 1000 * out.silhouette_cg_sd_m, 1000 * pose_sd));
  }
}

// A diver stands on the board head up. Landmarks whose y points down, or
// whose x and y are exchanged, still give phases and a flight, and numbers
// that look like results (a negative apex, a body falling upward): the
// input is wrong, so it is an error. Only the frames on the board are
// judged; a clip cut into a somersault may start upside down.
void RequireUprightOnTheBoard(const LandmarkTrack& track, const Kinematics& out) {
  const Event& from = out.phases.contact_start();
  const Event& to = out.phases.takeoff;
  if (!from.observed || !to.observed || to.index <= from.index) return;
  const int ear = Index(Landmark::kEarR);
  std::vector<double> up, across;
  for (int i = from.index; i <= to.index; ++i) {
    const auto k = static_cast<size_t>(i);
    for (const Landmark foot : {Landmark::kAnkleR, Landmark::kAnkleL}) {
      const int f = Index(foot);
      const double dy = track.y_m[ear][k] - track.y_m[f][k];
      const double dx = track.x_m[ear][k] - track.x_m[f][k];
      if (!std::isfinite(dx) || !std::isfinite(dy)) continue;
      up.push_back(dy);
      across.push_back(std::abs(dx));
    }
  }
  if (up.size() < 6) return;
  const double median_up = Median(up), median_across = Median(across);
  // Even in the deepest crouch of a press the ear is well above the ankles,
  // and higher than it is in front of them.
  if (median_up > 0 && median_up >= 0.5 * median_across) return;
  const bool upside_down = median_up < 0 && -median_up >= 0.5 * median_across;
  throw Error(
      fmt::format("on the board ({:.3f}..{:.3f} s) the ear is {:.2f} m {} the ankles and {:.2f} m "
                  "beside them: {}",
                  from.time_s, to.time_s, std::abs(median_up), median_up < 0 ? "below" : "above",
                  median_across,
                  upside_down ? "the diver stands on the board upside down"
                              : "the diver lies on the board"),
      {.file = track.source, .frame = track.frame[static_cast<size_t>(from.index)]},
      upside_down ? "y must point up (the landmarks' y is probably image rows, pointing down)"
                  : "x must be along the board and y up (are the two columns exchanged?)");
}

// On a rigid floor the take-off is where the floor's push ends and the CG
// starts to fall freely, the landing where the floor starts to push again.
// The smoothed acceleration places the take-off a frame or so off (the
// smoother spreads the push's end over its kernel, and the joints' stopping
// after it rings through every landmark), and a pose model's toe keypoint
// (the ball of the foot) comes down to the floor only when the foot is
// flat, after the landing. The CG does better: on the floor it runs above
// the flight's parabola carried on, and on it in the air.
//  * At the take-off the acceleration reaches -g with the push still dying
//    away and stays there (the jerk steps to zero): before t0 the CG is
//    above the parabola by c3 d^3 + c4 d^4, d = t0 - t (the push's decline
//    and its curvature).
//  * At the landing the push starts at once (the heels strike): after t1
//    the CG is above it by c2 d^2 + c3 d^3, d = t - t1.
// The push may not pull: the excess acceleration the departure gives stays
// >= 0 over the window. The raw CG from the flight and a window on the
// floor beside the event (kTakeoffWindow_s, or kLandingWindow_s: the
// landing's push rises to its peak within a few hundredths of a second,
// which the two powers follow no further) (one set of samples for every candidate time,
// so their residuals compare) is fitted with a parabola plus the departure
// by weighted least squares (the parabola's curvature free: a scale from
// the stature is known to a few per cent, and so then is g in its metres), the event on a 0.1 ms
// grid within kFallSearch_s of the first guess (moved on when the best is at the edge); the best
// has the smallest residual, its sd the half-width of the times whose residual stays within one
// residual variance of it.
constexpr double kTakeoffWindow_s = 0.1, kLandingWindow_s = 0.05, kFallSearch_s = 0.04;
constexpr double kLandingSd_s = 0.004;

enum class FloorEvent { kTakeoff, kLanding };

struct FallSamples {
  std::vector<double> time, lifted, weight;  // lifted: y + g t^2 / 2 = a + b t + departure
  double reach_s = 0;                        // how far the window reaches onto the floor
};

// The smallest weighted residual of the fall with the event at `at`.
double FallResidual(const FallSamples& f, FloorEvent event, double at) {
  const bool takeoff = event == FloorEvent::kTakeoff;
  const int p = takeoff ? 3 : 2;  // the departure's lower power
  const auto n = static_cast<Eigen::Index>(f.time.size());
  Eigen::MatrixXd a(n, 5);
  Eigen::VectorXd yw(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double tk = f.time[static_cast<size_t>(i)], u = tk - at;
    const double d = std::max(0.0, takeoff ? -u : u);
    const double w = std::sqrt(f.weight[static_cast<size_t>(i)]);
    a.row(i) << w, w * u, w * std::pow(d, p), w * std::pow(d, p + 1), w * u * u;
    yw(i) = w * f.lifted[static_cast<size_t>(i)];
  }
  // The excess acceleration: p (p - 1) c_p d^(p-2) + (p + 1) p c_(p+1) d^(p-1),
  // linear in d for these powers' second derivatives (a constant and d, or
  // d and d^2 over the window's [0, reach]): checked at both ends.
  auto pushes = [&](double cp, double cq) {
    auto excess = [&](double d) {
      return p * (p - 1) * cp * std::pow(d, p - 2) + (p + 1) * p * cq * std::pow(d, p - 1);
    };
    return excess(takeoff ? 1e-3 : 0.0) >= 0 && excess(f.reach_s) >= 0;
  };
  double best = std::numeric_limits<double>::infinity();
  // The full departure, its lower or higher power alone, none: the feasible
  // fit with the smallest residual.
  for (const std::vector<int>& cols :
       std::vector<std::vector<int>>{{0, 1, 4, 2, 3}, {0, 1, 4, 2}, {0, 1, 4, 3}, {0, 1, 4}}) {
    Eigen::MatrixXd sub(n, static_cast<Eigen::Index>(cols.size()));
    for (size_t c = 0; c < cols.size(); ++c) sub.col(static_cast<Eigen::Index>(c)) = a.col(cols[c]);
    const Eigen::VectorXd q = sub.colPivHouseholderQr().solve(yw);
    double cp = 0, cq = 0;
    for (size_t c = 3; c < cols.size(); ++c)
      (cols[c] == 2 ? cp : cq) = q(static_cast<Eigen::Index>(c));
    if (!pushes(cp, cq)) continue;
    best = std::min(best, (yw - sub * q).squaredNorm());
  }
  return best;
}

struct FallEvent {
  double time_s = kNaN;
  double sd_s = kNaN;  // at least the grid's step
};

// The event from the CG over the flight (take-off to landing as the
// phases have them) and the floor beside it.
FallEvent EventFromTheFall(const Kinematics& out, FloorEvent event, double guess) {
  const auto& t = out.time_s;
  const int n = static_cast<int>(t.size());
  const double g = kGravity_m_per_s2;
  const bool takeoff = event == FloorEvent::kTakeoff;
  const double window = takeoff ? kTakeoffWindow_s : kLandingWindow_s;
  // Which CG: the smoothed one, but for the take-off under the body model
  // the raw one. The fitted body is held to free fall after the first
  // pass's take-off and its toes to the floor before it, so its CG would
  // put the take-off back where the first pass had it; a spline knows no
  // events. At the landing the raw keypoints carry the pose model's misreads
  // where the feet and knees move fastest, and the fit's free fall ends a
  // sample before the first pass's landing, its toes' hold two after.
  const std::vector<double>& cg =
      takeoff && out.body_model.fitted() ? out.raw_cg_y_m : out.cg_y.y_m;
  double centre = guess;
  for (int round = 0; round < 3; ++round) {
    // The flight between the other event and this one's window.
    const double from = takeoff ? centre - window : out.phases.takeoff.time_s;
    const double to = takeoff ? out.phases.landing.time_s : centre + window;
    FallSamples f;
    f.reach_s = window + kFallSearch_s;
    for (int k = 0; k < n; ++k) {
      const double tk = t[static_cast<size_t>(k)];
      const double y = cg[static_cast<size_t>(k)];
      const double w = out.cg_confidence[static_cast<size_t>(k)];
      if (tk < from || tk > to || !std::isfinite(y) || !(w > 0)) continue;
      f.time.push_back(tk);
      f.lifted.push_back(y + g * tk * tk / 2);
      f.weight.push_back(w);
    }
    if (f.time.size() < 10) return {};
    const double step = 1e-4;
    const int steps = static_cast<int>(std::lround(2 * kFallSearch_s / step));
    std::vector<double> sse(static_cast<size_t>(steps + 1));
    size_t best = 0;
    for (int i = 0; i <= steps; ++i) {
      sse[static_cast<size_t>(i)] = FallResidual(f, event, centre - kFallSearch_s + i * step);
      if (sse[static_cast<size_t>(i)] < sse[best]) best = static_cast<size_t>(i);
    }
    if (!std::isfinite(sse[best])) return {};
    const double at = centre - kFallSearch_s + static_cast<double>(best) * step;
    if (std::abs(at - centre) >= kFallSearch_s - 1e-3 && round < 2) {
      centre = at;  // at the edge: the event lies further on
      continue;
    }
    double total_weight = 0;
    for (double w : f.weight) total_weight += w;
    const double m = static_cast<double>(f.time.size());
    const double variance = sse[best] / (m - 5) * m / total_weight;
    size_t lo = best, hi = best;
    while (lo > 0 && sse[lo - 1] <= sse[best] + variance) --lo;
    while (hi + 1 < sse.size() && sse[hi + 1] <= sse[best] + variance) ++hi;
    return {at, std::max(step, 0.5 * static_cast<double>(hi - lo) * step)};
  }
  return {};
}

// The last sample at or before `time`.
int SampleAtOrBefore(const std::vector<double>& time_s, double time) {
  int k = 0;
  while (k + 1 < static_cast<int>(time_s.size()) && time_s[static_cast<size_t>(k + 1)] <= time) ++k;
  return k;
}

// A dry-land jump's take-off and landing from the fall, each found with the
// other's latest estimate (twice, so that the first guess's landing no
// longer lets landed samples into the take-off's flight), and the flight
// fitted again between them: its take-off height and velocity carry the
// take-off's own uncertainty (a take-off dt late finds the CG v dt higher
// and g dt slower).
void RefineFloorEvents(const FlightOptions& flight, const FlightData& data, Kinematics& out) {
  DivePhases& ph = out.phases;
  FallEvent takeoff, landing;
  for (int round = 0; round < 2; ++round) {
    const FallEvent up = EventFromTheFall(out, FloorEvent::kTakeoff, ph.takeoff.time_s);
    if (std::isfinite(up.time_s)) {
      takeoff = up;
      const int k = SampleAtOrBefore(out.time_s, up.time_s);
      ph.takeoff.index = k;
      ph.takeoff.frame = out.frame[static_cast<size_t>(k)];
      ph.takeoff.time_s = up.time_s;
    }
    if (!ph.landing.observed) break;
    const FallEvent down = EventFromTheFall(out, FloorEvent::kLanding, ph.landing.time_s);
    if (std::isfinite(down.time_s)) {
      landing = down;
      const int k = SampleAtOrBefore(out.time_s, down.time_s);
      ph.flight_end =
          Event{out.time_s[static_cast<size_t>(k)], out.frame[static_cast<size_t>(k)], k, true};
      ph.landing = Event{
          down.time_s,
          out.frame[static_cast<size_t>(std::min(k + 1, static_cast<int>(out.time_s.size()) - 1))],
          std::min(k + 1, static_cast<int>(out.time_s.size()) - 1), true};
    }
  }
  FlightFit refit =
      FitFlight(flight, data, ph.takeoff.index, ph.takeoff.time_s, ph.flight_end.index);
  if (!refit.valid) return;
  // The residual's profile understates an event's sd on a smoothed CG (its
  // residuals are correlated): at least a uniform frame, and for the
  // landing kLandingSd_s, the scatter of the landings found on the
  // generator's jumps at 60 to 240 fps (whose push rises over a few
  // hundredths of a second, as a landing's does).
  const double uniform = MedianFrameInterval(out.time_s) / std::sqrt(12.0);
  takeoff.sd_s = std::max(takeoff.sd_s, uniform);
  landing.sd_s = std::max({landing.sd_s, uniform, kLandingSd_s});
  if (std::isfinite(takeoff.sd_s)) {
    refit.vy0_sd_m_per_s = std::hypot(refit.vy0_sd_m_per_s, kGravity_m_per_s2 * takeoff.sd_s);
    refit.y0_sd_m = std::hypot(refit.y0_sd_m, refit.vy0_m_per_s * takeoff.sd_s);
    out.jump.takeoff_sd_s = takeoff.sd_s;
  }
  if (std::isfinite(landing.sd_s)) out.jump.landing_sd_s = landing.sd_s;
  out.flight = refit;
}

// The flight: the fit, then the entry, then the fit again without the frames
// after the entry (the body goes under the water); the hurdle's free fall
// into the touchdown; the check that the CG falls at g. Returns the last
// frame of the flight in the air.
int FitFlights(const KinematicsOptions& o, const LandmarkTrack& track, Kinematics& out) {
  std::vector<double> weight;
  if (!out.silhouette_frames.empty()) {
    weight.assign(out.time_s.size(), 1.0);
    for (size_t k = 0; k < weight.size(); ++k) {
      if (out.cg_from_silhouette[k])
        weight[k] = std::pow(out.silhouette_pose_sd_m / out.silhouette_sd_m[k], 2);
    }
  }
  const FlightData flight_data{&out.time_s,
                               &out.raw_cg_x_m,
                               &out.raw_cg_y_m,
                               &out.cg_confidence,
                               &out.cg_y.y_m,
                               &out.cg_y.vy_m_per_s,
                               weight.empty() ? nullptr : &weight};
  // A CG from the body model carries the pose model's keypoint offsets.
  FlightOptions flight = o.flight;
  if (out.body_model.fitted())
    flight.cg_systematic_sd_m =
        std::max(flight.cg_systematic_sd_m, o.body_model.cg_systematic_sd_m);
  if (out.phases.takeoff.observed) {
    out.flight = FitFlight(flight, flight_data, out.phases.takeoff.index, out.phases.takeoff.time_s,
                           out.phases.flight_end.index);
    if (o.phases.surface == Surface::kFloor) RefineFloorEvents(flight, flight_data, out);
    if (out.flight.valid && !std::isnan(o.entry.board_height_above_water_m)) {
      FindEntry(o, out);
      if (out.entry.valid && !out.entry.predicted && out.phases.entry.index > 0) {
        out.flight = FitFlight(flight, flight_data, out.phases.takeoff.index,
                               out.phases.takeoff.time_s, out.phases.entry.index - 1);
      }
    }
    if (out.flight.valid) {
      // A springboard gives a diver 2..9 m/s upward at take-off (up to a 10 m
      // platform's reach): a result outside these is a misread track or units.
      const double vy = out.flight.vy0_m_per_s;
      if (!(vy >= -2 && vy <= 12)) {
        throw Error(fmt::format("the flight fit gives a take-off velocity of {:.2f} m/s upward; a "
                                "dive leaves the board at -2..12 m/s",
                                vy),
                    {.file = track.source, .frame = out.phases.takeoff.index},
                    "check the landmark units (metres) and times (seconds), and that take-off "
                    "is in the recording");
      }
    }
    if (!out.flight.valid) {
      out.warnings.push_back(fmt::format(
          "flight too short to fit: {} usable samples of {} (the pose was lost or uncertain in "
          "{})",
          out.flight.samples, out.flight.candidate_samples, out.flight.skipped_samples));
    } else if (out.flight.skipped_samples + out.flight.rejected_samples > 0) {
      out.warnings.push_back(fmt::format(
          "the flight fit uses {} of {} flight frames ({} without a confident pose, {} rejected "
          "as outliers)",
          out.flight.samples, out.flight.candidate_samples, out.flight.skipped_samples,
          out.flight.rejected_samples));
    }
  } else {
    out.warnings.push_back("no take-off in the recording: no flight fit");
  }
  // The hurdle flight: the CG's free fall into the touchdown (its velocity
  // there is what the board has to take).
  if (out.phases.approach == Approach::kHurdle && out.phases.touchdown.observed &&
      out.phases.touchdown.index - out.phases.hurdle_start.index >= 6) {
    FlightOptions hurdle = flight;
    hurdle.skip_frames = 0;
    out.hurdle = FitFlight(hurdle, flight_data, out.phases.hurdle_start.index,
                           out.phases.touchdown.time_s, out.phases.touchdown.index - 1);
    // The top of the hurdle lies before the touchdown the fit is referred to.
    out.hurdle.apex_time_s = out.hurdle.takeoff_time_s + out.hurdle.vy0_m_per_s / kGravity_m_per_s2;
    out.hurdle.apex_height_m =
        out.hurdle.y0_m + out.hurdle.vy0_m_per_s * out.hurdle.vy0_m_per_s / (2 * kGravity_m_per_s2);
  }
  const int flight_to = out.entry.valid && !out.entry.predicted && out.phases.entry.index > 0
                            ? out.phases.entry.index - 1
                            : out.phases.flight_end.index;

  // A check that the CG falls freely where the diver is airborne: g from a
  // free parabola far from 9.81 means a wrong scale, clock or body model.
  if (out.flight.valid && out.flight.samples >= 8) {
    const double gf = out.flight.fitted_gravity_m_per_s2;
    const double tol = std::max(1.5, 3 * out.flight.fitted_gravity_sd_m_per_s2);
    if (gf < -tol) {
      // A parabola opening upward: the body falls up, which no recording of
      // a dive shows; the landmarks' y points down.
      throw Error(
          fmt::format("in flight the CG accelerates upward at {:.2f} m/s^2: y points down", -gf),
          {.file = track.source, .frame = out.phases.takeoff.index},
          "give y pointing up (metres above the board), not image rows");
    }
    if (std::abs(gf - kGravity_m_per_s2) > tol) {
      // With the scale right, a fall of g / f^2 is a clock f times real
      // time: a slow-motion file written at its playback rate.
      std::string clock;
      if (gf > 0 && out.time_s.size() > 1) {
        const double slowing = std::sqrt(kGravity_m_per_s2 / gf);
        const double rate_hz = 1 / MedianFrameInterval(out.time_s);
        if (slowing > 1.2 || slowing < 1 / 1.2)
          clock = fmt::format(
              "; if the scale is right, the clip's clock runs {} (video.frame_rate_hz {:.0f} "
              "would make it real time)",
              ClockInWords(slowing), rate_hz * slowing);
      }
      out.warnings.push_back(fmt::format(
          "the CG falls at {:.2f} +- {:.2f} m/s^2 in flight, far from 9.81: check the scale "
          "(metres), the sampling times (video.frame_rate_hz) and athlete.body_mass_kg / the "
          "anthropometric table{}",
          gf, out.flight.fitted_gravity_sd_m_per_s2, clock));
    }
  }
  return flight_to;
}

// A dry-land jump: the rise from the parabola and from the flight time, the
// landing posture's difference, and whether the two rises agree.
void MeasureFloorJump(Kinematics& out) {
  const DivePhases& ph = out.phases;
  const FlightFit& f = out.flight;
  FloorJump& j = out.jump;
  if (!f.valid || !ph.takeoff.observed || !ph.landing.observed) return;
  const double frame = MedianFrameInterval(out.time_s);
  j.flight_time_s = ph.landing.time_s - ph.takeoff.time_s;
  // Each event to its fall's sd, or a uniform frame where the fall did not
  // place it.
  const double uniform = frame / std::sqrt(12.0);
  j.flight_time_sd_s = std::hypot(j.takeoff_sd_s > 0 ? j.takeoff_sd_s : uniform,
                                  j.landing_sd_s > 0 ? j.landing_sd_s : uniform);
  const double g = kGravity_m_per_s2, T = j.flight_time_s;
  if (!(T > 0)) return;
  j.rise_m = f.apex_height_m - f.y0_m;
  // The apex and the take-off height share the take-off's position, so the
  // rise's sd is the velocity's share: v dv / g.
  j.rise_sd_m = std::abs(f.vy0_m_per_s) * f.vy0_sd_m_per_s / g;
  j.flight_time_rise_m = g * T * T / 8;
  j.flight_time_rise_sd_m = g * T / 4 * j.flight_time_sd_s;
  // The toes are on the floor at both events, so the posture's difference is
  // that of the CG's heights (a pose model's toe keypoint, the ball of the
  // foot, sits higher on a pointed foot than on a flat one: no help here).
  j.landing_offset_m = InterpolateAt(out.time_s, out.cg_y.y_m, ph.landing.time_s) -
                       InterpolateAt(out.time_s, out.cg_y.y_m, ph.takeoff.time_s);
  // Two CG heights, each as uncertain as the fit's take-off height.
  j.landing_offset_sd_m = std::sqrt(2.0) * f.y0_sd_m;
  if (!std::isfinite(j.landing_offset_m)) return;
  const double v = (j.landing_offset_m + g * T * T / 2) / T;
  j.corrected_flight_time_rise_m = v * v / (2 * g);
  const double dv = std::hypot(j.landing_offset_sd_m / T,
                               (g / 2 - j.landing_offset_m / (T * T)) * j.flight_time_sd_s);
  j.corrected_flight_time_rise_sd_m = std::abs(v) * dv / g;
  const double allowed = 2 * std::hypot(j.rise_sd_m, j.corrected_flight_time_rise_sd_m);
  j.agree = std::abs(j.rise_m - j.corrected_flight_time_rise_m) <= allowed;
  j.valid = true;
  if (!j.agree) {
    out.warnings.push_back(fmt::format(
        "the jump's rise from the flight parabola ({:.3f} m) and from the flight time ({:.3f} s: "
        "{:.3f} m, the landing posture {:+.3f} m allowed for) differ by {:.3f} m, more than "
        "twice their combined sd ({:.3f} m): check the scale (athlete.height_m, a known length) "
        "and the frame rate (video.frame_rate_hz)",
        j.rise_m, T, j.corrected_flight_time_rise_m, j.landing_offset_m,
        j.rise_m - j.corrected_flight_time_rise_m, allowed));
  }
}

// A pose model's body may be built unlike the diver (its keypoints are not
// the joint centres the inertia table assumes): how far its inertia lies from
// the same body's with an average adult's proportions (the ratio, kept in
// rotation; AngularMomentumSd turns it into part of the sd), and past 5 % of
// it a warning.
void JudgeProportions(const KinematicsOptions& o, const SegmentModel& model,
                      const SegmentParameters& params, const SmoothedLandmarks& sm, int flight_to,
                      Kinematics& out) {
  constexpr double kWarnAbove = 0.05;
  out.proportions =
      CheckProportions(model, RadiiOfGyration(o.rotation.inertia, params), sm.px, sm.py,
                       out.phases.takeoff.index + 1 + o.flight.skip_frames, flight_to);
  RotationResult& ro = out.rotation;
  const double ratio = out.proportions.inertia_ratio;
  ro.proportion_inertia_ratio = ratio;
  if (!std::isfinite(ratio) || ratio <= 0) return;
  const double h = ro.flight_median_kg_m2_per_s;
  const double share = std::abs(1 - 1 / ratio);
  if (share <= kWarnAbove) return;
  std::vector<std::string> off;
  static constexpr std::array<std::pair<Segment, const char*>, 5> kJudged = {
      {{Segment::kTrunk, "trunk"},
       {Segment::kUpperArmR, "upper arm"},
       {Segment::kForearmR, "forearm"},
       {Segment::kThighR, "thigh"},
       {Segment::kShankR, "shank"}}};
  for (const auto& [s, name] : kJudged) {
    const double d = out.proportions.departure[static_cast<size_t>(s)];
    if (std::isfinite(d) && std::abs(d) >= 0.1)
      off.push_back(fmt::format("{} {:+.0f} %", name, 100 * d));
  }
  out.warnings.push_back(fmt::format(
      "the pose model's body is built unlike an average adult of its size ({:.2f} m{}{}): with "
      "these proportions its moment of inertia in flight is {:.0f} % {} the same body's with "
      "average ones, so the angular momentum ({:.1f} kg m^2/s) may be {:.0f} % too {} ({}). A "
      "pose model's keypoints are not always the joint centres the inertia table assumes",
      out.proportions.stature_m, off.empty() ? "" : ": ", fmt::format("{}", fmt::join(off, ", ")),
      100 * std::abs(ratio - 1), ratio > 1 ? "above" : "below", h, 100 * share,
      ratio > 1 ? "high" : "low",
      out.body_model.held_angular_momentum
          ? "its sd is this and the inertia model's own uncertainty: the fit held it constant "
            "in flight, and the fit's own uncertainty is not propagated yet"
          : "its sd includes it"));
}

// The angular momentum's sd: its spread over the flight (none when the fit
// held it constant: then the spread says nothing of how well it is known),
// and the systematic errors of the inertia no spread shows, since every
// frame uses the same model: the proportion check's share and the inertia
// model's own (rotation.inertia_sd_fraction, at least
// kAngularMomentumFloor_kg_m2_per_s).
double AngularMomentumSd(const KinematicsOptions& o, const RotationResult& ro, bool held) {
  const double h = std::abs(ro.flight_median_kg_m2_per_s);
  const double spread_sd =
      !held && std::isfinite(ro.median_sd_kg_m2_per_s) ? ro.median_sd_kg_m2_per_s : 0.0;
  const double ratio = ro.proportion_inertia_ratio;
  const double proportion_sd = std::isfinite(ratio) && ratio > 0 ? h * std::abs(1 - 1 / ratio) : 0;
  const double model_sd =
      std::max(kAngularMomentumFloor_kg_m2_per_s, h * o.rotation.inertia_sd_fraction);
  return std::sqrt(spread_sd * spread_sd + proportion_sd * proportion_sd + model_sd * model_sd);
}

// The rotation and the position held in the air, and the body's attitude
// at the entry.
void RotationAndPosition(const KinematicsOptions& o, const SegmentModel& model,
                         const SegmentParameters& params, const SmoothedLandmarks& sm,
                         int flight_to, Kinematics& out) {
  const size_t n = out.time_s.size();
  const auto& px = sm.px;
  const auto& py = sm.py;
  const auto& vx = sm.vx;
  const auto& vy = sm.vy;
  if (out.phases.takeoff.observed) {
    out.rotation = ComputeRotation(o.rotation, model, params, out.time_s, px, py, vx, vy,
                                   out.phases.takeoff.index + 1 + o.flight.skip_frames, flight_to);
    AerialPosition& a = out.aerial;
    const auto& names = out.angles.names;
    auto column = [&](const std::string& name) -> const std::vector<double>& {
      return out.angles
          .values[static_cast<size_t>(std::find(names.begin(), names.end(), name) - names.begin())];
    };
    const auto &hip_r = column("hip_r_deg"), &hip_l = column("hip_l_deg");
    const auto &knee_r = column("knee_r_deg"), &knee_l = column("knee_l_deg");
    // The position held: the fifth of the flight frames (from 0.1 s after
    // take-off, when the body has left the reach) with the most bent hips;
    // medians over them, so that a few misread frames do not decide.
    std::vector<std::pair<double, double>> hip_knee;
    for (int k = out.phases.takeoff.index + 1; k <= flight_to; ++k) {
      const auto ku = static_cast<size_t>(k);
      if (out.time_s[ku] < out.phases.takeoff.time_s + 0.1 || out.pose_lost[ku]) continue;
      const double hip = 0.5 * (hip_r[ku] + hip_l[ku]), knee = 0.5 * (knee_r[ku] + knee_l[ku]);
      if (std::isfinite(hip) && std::isfinite(knee)) hip_knee.emplace_back(hip, knee);
    }
    a.samples = static_cast<int>(hip_knee.size());
    if (a.samples == 0) {
      a.min_hip_deg = a.min_knee_deg = a.knee_at_min_hip_deg = kNaN;
    } else {
      std::sort(hip_knee.begin(), hip_knee.end());
      const size_t hold = std::max<size_t>(1, hip_knee.size() / 5);
      std::vector<double> hips, knees, all_knees;
      for (size_t i = 0; i < hold; ++i) {
        hips.push_back(hip_knee[i].first);
        knees.push_back(hip_knee[i].second);
      }
      for (const auto& hk : hip_knee) all_knees.push_back(hk.second);
      std::sort(all_knees.begin(), all_knees.end());
      a.min_hip_deg = Median(hips);
      a.knee_at_min_hip_deg = Median(knees);
      a.min_knee_deg = all_knees[std::min(all_knees.size() - 1, all_knees.size() / 10)];
    }
    a.name = ClassifyAerial(a);
    if (out.entry.valid) {
      // The somersault angle at the entry: measured, or carried on at the last rate.
      int last = -1;
      for (int k = 0;
           k < static_cast<int>(n) && out.time_s[static_cast<size_t>(k)] <= out.entry.time_s; ++k) {
        if (std::isfinite(out.rotation.somersault_deg[static_cast<size_t>(k)])) last = k;
      }
      if (last >= 0) {
        const auto lu = static_cast<size_t>(last);
        const double rate = out.rotation.somersault_rate_deg_per_s[lu];
        // The somersault angle is unwrapped (it counts whole turns); the
        // body's attitude at the entry is that angle within one turn.
        out.entry.body_angle_deg = std::remainder(
            out.rotation.somersault_deg[lu] +
                (std::isfinite(rate) ? rate : 0.0) * (out.entry.time_s - out.time_s[lu]),
            360.0);
      }
      if (out.entry.body_unknown) out.entry.body_angle_deg = kNaN;
    }
  }
}

// The board's stiffness and effective mass from the contact phase. Not when
// the body model's contact-force prior drew the CG's acceleration toward the
// configured board's force: the estimate would echo it.
void BoardFromContact(const KinematicsOptions& o, const LandmarkTrack& track, Kinematics& out) {
  if (o.estimation.board && track.has_board() && !out.board_tip_y_m.empty() &&
      out.phases.contact_start().observed && out.phases.takeoff.observed) {
    const int td = out.phases.contact_start().index, to = out.phases.takeoff.index;
    const ContactBoard b = ContactBoardOf(o, track, out.time_s, td, to);
    if (out.body_model.fitted() && out.body_model.held_contact_force && !b.y_m.empty()) {
      // The body model fitted the board with the body: its CG's acceleration
      // was drawn toward that board's force, so a regression on it would
      // only echo the fit. Its residual: the force the CG's acceleration
      // asks for against the fitted board's.
      const double k = out.body_model.board_stiffness_n_per_m;
      const double m = out.body_model.board_effective_mass_kg;
      const double mass =
          std::accumulate(out.masses_used_kg.begin(), out.masses_used_kg.end(), 0.0);
      double sum = 0, force = 0;
      int samples = 0;
      for (int i = td + o.estimation.board_edge_frames; i <= to - o.estimation.board_edge_frames;
           ++i) {
        const auto u = static_cast<size_t>(i);
        const double f = -k * b.y_m[u] - m * b.ay_m_per_s2[u];
        const double asked = mass * (out.cg_y.ay_m_per_s2[u] + kGravity_m_per_s2);
        if (!std::isfinite(f) || !std::isfinite(asked)) continue;
        sum += (asked - f) * (asked - f);
        force += f;
        ++samples;
      }
      out.board.valid = samples > 0;
      out.board.samples = samples;
      out.board.stiffness_n_per_m = k;
      // The stiffness's sd from the jackknife refits (NaN when one has none).
      out.board.stiffness_sd_n_per_m =
          JackknifeSd(out.body_model.jackknife_board_stiffness_n_per_m);
      out.board.effective_mass_kg = m;
      out.board.rms_force_residual_n = samples > 0 ? std::sqrt(sum / samples) : 0.0;
      out.board.mean_contact_force_n = samples > 0 ? force / samples : 0.0;
      out.board.message =
          "fitted with the body model (smoothing.model.contact_force_sd_m_per_s2): the stiffness "
          "to a few per cent; the effective mass is barely told apart from it and stays near the "
          "configured board's";
      return;
    }
    if (!b.y_m.empty()) {
      std::array<std::vector<double>, kBodySegmentCount> seg_ay;
      for (int s = 0; s < kBodySegmentCount; ++s) seg_ay[s] = out.segments[s].ay_m_per_s2;
      out.board =
          EstimateBoard(out.masses_used_kg, seg_ay, b.y_m, b.ay_m_per_s2,
                        td + o.estimation.board_edge_frames, to - o.estimation.board_edge_frames);
    } else {
      out.board.message = "board contact too short";
    }
    if (!out.board.valid) out.warnings.push_back("board not estimated: " + out.board.message);
  }
}

// Whether the board the video shows is the configured one: its stiffness at
// the toes against the configured board's at the contact point. A coach who
// names the wrong fulcrum or contact point gets a simulation of another
// board, and should hear that before reading its take-off.
void JudgeBoard(const KinematicsOptions& o, Kinematics& out) {
  BoardEstimate& b = out.board;
  const double configured = o.contact_board_stiffness_n_per_m;
  b.configured_stiffness_n_per_m = configured;
  if (!b.valid || !(configured > 0) || !(b.stiffness_n_per_m > 0)) return;
  const double difference = b.stiffness_n_per_m - configured;
  const double fraction = difference / configured;
  const bool beyond_sd =
      !std::isfinite(b.stiffness_sd_n_per_m) || std::abs(difference) > 2 * b.stiffness_sd_n_per_m;
  if (std::abs(fraction) <= o.estimation.board_mismatch_fraction || !beyond_sd) return;
  b.differs_from_configured = true;
  const std::string sd = std::isfinite(b.stiffness_sd_n_per_m)
                             ? fmt::format(" ± {:.0f}", b.stiffness_sd_n_per_m)
                             : std::string();
  b.mismatch = fmt::format(
      "the board in the video is {:.0f} % {} than the configured one (at the toes {:.0f}{} N/m "
      "against {:.0f} N/m; estimation.board_mismatch_fraction {:.0f} %): check board.file, "
      "board.fulcrum and board.contact_m, since the simulation is of the configured board",
      100 * std::abs(fraction), fraction < 0 ? "softer" : "stiffer", b.stiffness_n_per_m, sd,
      configured, 100 * o.estimation.board_mismatch_fraction);
  out.warnings.push_back(b.mismatch);
}

}  // namespace

Kinematics ComputeKinematics(const KinematicsOptions& options, const LandmarkTrack& track) {
  options.Check();
  const size_t n = track.size();
  if (n < kMinimumFrames) {
    throw Error(fmt::format("only {} frames; at least {} are needed", n, kMinimumFrames),
                {.file = track.source});
  }
  KinematicsOptions o = options;
  if (o.dive && o.phases.approach == Approach::kAuto) {
    // Back and inward dives start from a standing press; forward and reverse
    // dives may be either, so the recording decides.
    if (o.dive->standing_takeoff()) o.phases.approach = Approach::kStanding;
  }
  Kinematics out;
  out.source = track.source;
  out.time_s = track.time_s;
  out.frame = track.frame;
  out.dive = o.dive;

  const SegmentParameters params = LoadSegmentParameters(o.anthropometrics.table, o.athlete.sex);
  out.anthropometric_table = params.source_file;
  SegmentModel model(params, o.anthropometrics.hand_knuckle_fraction, o.athlete.body_mass_kg);

  PreparedLandmarks prepared;
  try {
    prepared = PrepareLandmarks(o.input, track);
  } catch (Error& e) {
    if (e.context().file.empty()) e.WithFile(track.source);
    throw;
  }
  for (const auto& w : prepared.warnings) out.warnings.push_back(w);
  out.substituted_samples = prepared.substituted_samples;
  out.outlier_samples = prepared.outlier_samples;
  out.lost_frames = prepared.lost_frames;
  out.pose_lost = prepared.lost;
  out.near_right = prepared.near_right;

  SmoothedLandmarks sm = SmoothLandmarks(o, track, prepared, out);
  const std::vector<double> board_w = SmoothBoardTip(o, track, out);
  FindPhases(o, track, model, sm, out);
  RequireUprightOnTheBoard(track, out);

  // Which way the diver faces: the dive code says it (forward and reverse
  // dives face the water); else where the toes point on the board.
  Facing facing = o.athlete.facing;
  if (facing == Facing::kAuto && o.dive) {
    facing = o.dive->faces_water() ? Facing::kPositiveX : Facing::kNegativeX;
  }
  out.facing_sign =
      FacingSign(facing, sm.px, 0, out.phases.takeoff.observed ? out.phases.takeoff.index + 1 : -1);
  if (UsesBodyModel(o.landmark_smoothing, track)) {
    SetAsideMisreads(o, track, sm, prepared, out);
    FitBody(o, track, prepared, model, params, out.facing_sign, sm, out);
    // The phases again, from the fitted body; once more if an event moved
    // by more than a frame (the priors' windows came from the first pass).
    const DivePhases first_pass = out.phases;
    out.phases = DivePhases{};
    FindPhases(o, track, model, sm, out);
    auto moved = [](const Event& a, const Event& b) { return std::abs(a.index - b.index) > 1; };
    if (moved(first_pass.takeoff, out.phases.takeoff) ||
        moved(first_pass.contact_start(), out.phases.contact_start()) ||
        moved(first_pass.flight_end, out.phases.flight_end)) {
      FitBody(o, track, prepared, model, params, out.facing_sign, sm, out);
      out.phases = DivePhases{};
      FindPhases(o, track, model, sm, out);
    }
  }
  if (out.body_model.fitted() && !out.body_model.converged) {
    out.warnings.push_back("the body model did not converge (" + out.body_model.message +
                           "): its landmarks are the last iterate's; the numbers that rest on "
                           "accelerations (the movement patterns, the simulation) may not be "
                           "trusted — raise smoothing.model.max_iterations");
  }
  for (const auto& w : out.phases.warnings) out.warnings.push_back(w);
  const MeasuredLandmarks measured = Measured(prepared, sm, n);
  CentresOfMass(o, model, sm, measured, out);
  CgFromSilhouettes(o, track, out);
  out.angles = ComputeJointAngles(out.facing_sign, sm.px, sm.py);

  const int flight_to = FitFlights(o, track, out);
  RotationAndPosition(o, model, params, sm, flight_to, out);
  if (out.body_model.fitted() && out.phases.takeoff.observed && out.rotation.flight_samples > 0)
    JudgeProportions(o, model, params, sm, flight_to, out);
  if (out.rotation.flight_samples > 0) {
    out.rotation.median_sd_kg_m2_per_s =
        AngularMomentumSd(o, out.rotation, out.body_model.held_angular_momentum);
  }
  if (o.phases.surface == Surface::kFloor) {
    MeasureFloorJump(out);
  } else {
    BoardFromContact(o, track, out);
    JudgeBoard(o, out);
  }
  if (out.dive) {
    const std::string disagreement =
        RecognitionDisagreement(RecogniseDive(out, o.athlete.facing), *out.dive);
    if (!disagreement.empty()) out.warnings.push_back(disagreement);
  }
  return out;
}

}  // namespace divelab::kinematics
