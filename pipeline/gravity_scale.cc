#include "pipeline/gravity_scale.h"

#include <fmt/format.h>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string_view>
#include <vector>

#include "core/body.h"
#include "core/error.h"
#include "core/numeric.h"
#include "kinematics/kinematics.h"
#include "kinematics/landmark_quality.h"
#include "kinematics/segment_model.h"
#include "kinematics/smoothing.h"

namespace divelab::pipeline {

namespace {

constexpr double kG = kinematics::kGravity_m_per_s2;
constexpr const char* kNoFlightHint =
    "list the AprilTags in the plane of the dive under calibration.tags, or give a clip that "
    "runs from the board to the water";

// Ankle to knee, knee to hip and hip to shoulder as fractions of stature
// (Drillis and Contini's proportions: 0.246, 0.245 and 0.288). Lengths of
// segments, not heights: a pike or a tuck does not change them, only a limb
// turned out of the plane does (the median over the clip discounts it).
constexpr double kLegAndTrunkFraction = 0.246 + 0.245 + 0.288;
// A clock off real time by more than this factor either way is an error:
// body sizes (the provisional scale) are known far better than that.
constexpr double kMaxClockError = 1.4;
// With the athlete's own height the fall names a clock off by more than this
// (its scale is known to 5 %, the slowing to half that).
constexpr double kStatureClockError = 1.15;
// A camera turn about its axis below this is left alone: the pose model's CG
// drift in flight turns the fall by about as much.
constexpr double kMinRoll_rad = 1.5 * std::numbers::pi / 180;
// Real bodies' proportions differ from the average by about this (1 sd).
constexpr double kProportionSdFraction = 0.05;

bool Usable(const LandmarkTrack& t, int l, size_t k) {
  return !t.x_px[l].empty() && std::isfinite(t.x_px[l][k]) && std::isfinite(t.y_px[l][k]) &&
         t.confidence[l][k] >= 0.5;
}

// The near side's ankle-knee-hip-shoulder chain in pixels, per frame where
// the pose model is sure of all four: their lengths.
std::vector<double> ChainLengthsPx(const LandmarkTrack& t) {
  std::vector<double> lengths;
  for (const auto side :
       {std::array{Landmark::kAnkleR, Landmark::kKneeR, Landmark::kHipR, Landmark::kShoulderR},
        std::array{Landmark::kAnkleL, Landmark::kKneeL, Landmark::kHipR, Landmark::kShoulderL}}) {
    for (size_t k = 0; k < t.size(); ++k) {
      double sum = 0;
      bool ok = true;
      for (size_t j = 0; j + 1 < side.size() && ok; ++j) {
        const int a = Index(side[j]), b = Index(side[j + 1]);
        ok = Usable(t, a, k) && Usable(t, b, k);
        if (ok) sum += std::hypot(t.x_px[a][k] - t.x_px[b][k], t.y_px[a][k] - t.y_px[b][k]);
      }
      if (ok) lengths.push_back(sum);
    }
    if (lengths.size() >= 10) break;  // the right side's (the near one's by default) suffice
  }
  return lengths;
}

double ChainLengthPx(const LandmarkTrack& t) { return Median(ChainLengthsPx(t)); }

// The chain's lengths when at least `min_frames` frames show it and their
// median is a body's (over 10 px); else an error naming calibration.scale
// that says what the body was wanted for.
std::vector<double> RequireChainLengthsPx(const LandmarkTrack& t, size_t min_frames,
                                          std::string_view purpose, std::string_view hint) {
  std::vector<double> lengths = ChainLengthsPx(t);
  if (lengths.size() < min_frames || !(Median(lengths) > 10)) {
    throw Error(fmt::format("{}: no frame shows the ankle, knee, hip and shoulder of one side "
                            "surely enough to {}",
                            t.source.empty() ? "the landmarks" : t.source, purpose),
                {.key = "calibration.scale"}, std::string(hint));
  }
  return lengths;
}

// A similarity of the picture onto the plane: s metres per pixel, x toward the
// water (the image's right or left), y up, `origin_px` at the origin; the
// picture turned by `roll_rad` first, so that the fall's direction in it
// (the image's down turned by the roll toward its right) becomes the plane's down.
capture::CalibrationResult Similarity(cv::Size image, double s, bool water_right,
                                      cv::Point2d origin_px, double roll_rad = 0) {
  capture::CalibrationResult c;
  c.image_size = image;
  const double sx = water_right ? s : -s;
  const double cr = std::cos(roll_rad), sr = std::sin(roll_rad);
  // x = sx (cr du - sr dv), y = -s (sr du + cr dv), with du, dv from the origin.
  const double a = sx * cr, b = -sx * sr, d = -s * sr, e = -s * cr;
  c.pixel_to_plane = cv::Matx33d(a, b, -(a * origin_px.x + b * origin_px.y), d, e,
                                 -(d * origin_px.x + e * origin_px.y), 0, 0, 1);
  c.plane_to_pixel = c.pixel_to_plane.inv();
  c.scale_m_per_px = s;
  c.board_tip_px = origin_px;
  return c;
}

// On the floor (a dry-land jump) the origin is the floor under the toes
// while the diver stands and pushes off (the CG's stretch on the ground
// before the flight): the median of the toes' pixels there.
bool FloorOriginFromTheToes(const PipelineOptions& options) {
  return options.kinematics.phases.surface == kinematics::Surface::kFloor &&
         !options.calibration.board_tip_px;
}

// The calibration a scale without targets makes: the similarity, where its
// scale came from and its sd, the tip given in pixels.
capture::CalibrationResult TargetlessCalibration(const PipelineOptions& o, cv::Size image, double s,
                                                 double sd, const std::string& source,
                                                 cv::Point2d origin_px, double roll_rad) {
  capture::CalibrationResult c =
      Similarity(image, s, o.calibration.water_right, origin_px, roll_rad);
  c.scale_source = source;
  c.scale_sd_m_per_px = sd;
  c.board_tip_source = FloorOriginFromTheToes(o) ? "the floor under the standing toes"
                                                 : "calibration.board_tip (pixels)";
  return c;
}

void FillMetres(const capture::CalibrationResult& c, LandmarkTrack& t) {
  for (int l = 0; l < kLandmarkCount; ++l) {
    if (t.x_px[l].empty()) continue;
    for (size_t k = 0; k < t.size(); ++k) {
      const double u = t.x_px[l][k], v = t.y_px[l][k];
      if (!std::isfinite(u) || !std::isfinite(v)) {
        t.x_m[l][k] = t.y_m[l][k] = std::nan("");
        continue;
      }
      const cv::Point2d m = c.PixelToPlane({u, v});
      t.x_m[l][k] = m.x;
      t.y_m[l][k] = m.y;
    }
  }
}

// The board contact from the CG alone (the phases find it from the toes'
// height above the board, so they cannot be asked before the board is
// placed): the CG's vertical acceleration in pixels, through the spline,
// leaves free fall when the board takes the diver (the force rises within a
// frame or two of the touchdown) and returns to it at take-off (where the
// force has died away: the crossing comes a few frames early, with the
// board near rest). The last such stretch before the CG's highest point.
struct CgContact {
  size_t first = 0, last = 0;
};

// The CG's image row per frame (weight 0 where a landmark is not sure).
struct CgRows {
  std::vector<double> v, w, u;  // rows, weights, columns
};

CgRows CgRowsPx(const PipelineOptions& o, const LandmarkTrack& t) {
  const auto& k = o.kinematics;
  const kinematics::SegmentModel model(
      kinematics::LoadSegmentParameters(k.anthropometrics.table, k.athlete.sex),
      k.anthropometrics.hand_knuckle_fraction, k.athlete.body_mass_kg);
  const size_t n = t.size();
  CgRows r{std::vector<double>(n, 0.0), std::vector<double>(n, 1.0), std::vector<double>(n, 0.0)};
  for (size_t j = 0; j < n; ++j) {
    for (int l = 0; l < kLandmarkCount; ++l) {
      // A far-side point not seen: its near-side twin, as the kinematics do.
      int use = l;
      if (!Usable(t, use, j)) use = Index(kinematics::Counterpart(static_cast<Landmark>(l)));
      if (!Usable(t, use, j)) {
        r.w[j] = 0;
        break;
      }
      r.v[j] += model.cg_weights()(l) * t.y_px[use][j];
      r.u[j] += model.cg_weights()(l) * t.x_px[use][j];
    }
    if (r.w[j] == 0) r.v[j] = r.u[j] = 0;
  }
  return r;
}

std::optional<CgContact> ContactFromCg(const PipelineOptions& o, const LandmarkTrack& t,
                                       double m_per_px) {
  const size_t n = t.size();
  const auto [v, w, u] = CgRowsPx(o, t);
  // A fixed 6 Hz: the criteria under-smooth a pose model's errors, which are
  // correlated in time, and the board's push is a tenth of a second long.
  kinematics::SmoothingOptions smoothing;
  smoothing.spline.criterion = kinematics::SplineCriterion::kFixed;
  smoothing.spline.fixed_cutoff_hz = 6.0;
  const auto cg = kinematics::Smooth(smoothing, t.time_s, v, w);
  size_t apex = 0;
  for (size_t j = 0; j < n; ++j)
    if (w[j] > 0 && (w[apex] == 0 || cg.position[j] < cg.position[apex])) apex = j;
  // Upward metres per s^2: the image's rows point down.
  auto up = [&](size_t j) { return -cg.acceleration[j] * m_per_px; };
  constexpr double kAboveFreeFall_m_per_s2 = 3.0;
  std::optional<CgContact> last;
  for (size_t j = 0; j < apex; ++j) {
    if (!(up(j) > -kG + kAboveFreeFall_m_per_s2)) continue;
    size_t end = j;
    while (end + 1 < apex && up(end + 1) > -kG + kAboveFreeFall_m_per_s2) ++end;
    // A stretch of a few frames is noise, not a board.
    if (t.time_s[end] - t.time_s[j] >= 0.1) last = CgContact{j, end};
    j = end;
  }
  return last;
}

// The median of the toes' seen positions over samples [first, last], when
// at least `fewest` of them are seen.
std::optional<cv::Point2d> ToesOver(const LandmarkTrack& t, size_t first, size_t last,
                                    size_t fewest) {
  std::vector<double> u, v;
  for (size_t j = first; j <= last; ++j) {
    for (const Landmark toe : {Landmark::kToeR, Landmark::kToeL}) {
      const int l = Index(toe);
      if (!Usable(t, l, j)) continue;
      u.push_back(t.x_px[l][j]);
      v.push_back(t.y_px[l][j]);
    }
  }
  if (u.size() < fewest || u.empty()) return std::nullopt;
  return cv::Point2d(Median(u), Median(v));
}

// The median of the toes' seen positions over samples [k - 1, k + 1]: a
// pose model's toes are its least sure points.
std::optional<cv::Point2d> ToesAround(const LandmarkTrack& t, size_t k) {
  return ToesOver(t, k > 0 ? k - 1 : 0, std::min(k + 1, t.size() - 1), 1);
}

// The board's rest level and tip must be given: the phases find the
// contact from the toes' height above the board to a few centimetres
// (phases.toe_contact_height_m), closer than the toes' own reading in the
// frames where the board takes them. Where the CG shows the board contact,
// the error suggests the toes' pixel there, for the coach to check. On the
// floor (FloorOriginFromTheToes) it is the floor under the standing toes.
cv::Point2d BoardTipAtRest(const PipelineOptions& options, const LandmarkTrack& track,
                           double m_per_px) {
  const std::string where = track.source.empty() ? "the landmarks" : track.source;
  const bool water_right = options.calibration.water_right;
  const auto& given_tip = options.calibration.board_tip_px;
  if (FloorOriginFromTheToes(options)) {
    std::optional<cv::Point2d> floor;
    if (const auto contact = ContactFromCg(options, track, m_per_px))
      floor = ToesOver(track, contact->first, contact->last, 6);
    if (!floor) {
      throw Error(fmt::format("{}: no calibration targets, and the toes are not seen standing on "
                              "the floor before the jump, which would place the floor",
                              where),
                  {.key = "calibration.board_tip"},
                  "give the floor under the toes in pixels as calibration.board_tip: {x_px, "
                  "y_px}, or list the AprilTags in the plane of the jump under calibration.tags");
    }
    return *floor;
  }
  if (!given_tip) {
    std::string suggestion;
    if (const auto contact = ContactFromCg(options, track, m_per_px)) {
      const auto landed = ToesAround(track, contact->first);
      const auto left = ToesAround(track, contact->last);
      if (landed && left) {
        const double contact_px = options.simulate.board_selection.contact_m / m_per_px;
        suggestion = fmt::format(
            " (the CG says the board took the diver in frame {} and let go in frame {}; the "
            "toes there suggest about x_px: {:.0f}, y_px: {:.0f} — check them in frame {})",
            track.frame[contact->first], track.frame[contact->last],
            left->x + (water_right ? contact_px : -contact_px), landed->y,
            track.frame[contact->first]);
      }
    }
    throw Error(fmt::format("{}: no calibration targets and no board tip: the scale comes from "
                            "the body (its fall or its stature), but the board's place is needed "
                            "for the phases and the heights{}",
                            where, suggestion),
                {.key = "calibration.board_tip"},
                "give the board's free end at rest in pixels as calibration.board_tip: {x_px, "
                "y_px} (a frame before the diver lands on it), or list the AprilTags in the "
                "plane of the dive under calibration.tags");
  }
  return *given_tip;
}

// values[frame] ~ c0 + c1 (frame - at) + c2 (frame - at)^2 over `frames`:
// the coefficients, the residuals' RMS and c2's sd (sigma^2 (A^T A)^-1).
struct Quadratic {
  Eigen::Vector3d c;
  double rms = 0, c2_sd = 0;
};

Quadratic FitQuadratic(const std::vector<int>& frames, int at, const std::vector<double>& values) {
  const auto n = static_cast<Eigen::Index>(frames.size());
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = frames[static_cast<size_t>(i)] - at;
    a.row(i) << 1, x, x * x;
    b(i) = values[static_cast<size_t>(frames[static_cast<size_t>(i)])];
  }
  Quadratic q;
  q.c = a.colPivHouseholderQr().solve(b);
  const double squares = (a * q.c - b).squaredNorm();
  q.rms = std::sqrt(squares / static_cast<double>(n));
  if (n > 3) {
    const Eigen::Matrix3d cov =
        squares / static_cast<double>(n - 3) * (a.transpose() * a).inverse();
    q.c2_sd = std::sqrt(std::max(0.0, cov(2, 2)));
  }
  return q;
}

// The flight's fall in frames: a parabola in the frame index fitted to the
// CG's rows around its highest point, grown a frame at a time on either side
// while the next frame lies on it (within 4 times the fit's RMS, at least
// 5 px): free fall is a parabola whatever the clock, the board's push and
// the water are not. Its acceleration in px per frame^2 down the rows and,
// over the same frames, along the columns (nothing, for a camera square to
// the vertical: the flight's horizontal speed is constant); nullopt without
// 10 such frames.
struct FallInFrames {
  double rows = 0, columns = 0, columns_sd = 0;
  int frames = 0;
  int span_frames = 0;  // from the first frame fitted to the last
};

std::optional<FallInFrames> FallPerFrameSquared(const CgRows& cg) {
  const int n = static_cast<int>(cg.v.size());
  int apex = -1;
  for (int j = 0; j < n; ++j)
    if (cg.w[j] > 0 && (apex < 0 || cg.v[j] < cg.v[apex])) apex = j;
  if (apex < 0) return std::nullopt;
  std::vector<int> in;
  // Seven frames about it, fewer on a side the clip ends on (a recording
  // may stop at the apex).
  const int first = std::max(0, std::min(apex - 3, n - 7)), last = std::min(n - 1, first + 6);
  for (int j = first; j <= last; ++j)
    if (cg.w[j] > 0) in.push_back(j);
  if (in.size() < 5) return std::nullopt;
  int lo = in.front(), hi = in.back();
  Quadratic q = FitQuadratic(in, apex, cg.v);
  auto on = [&](int j) {
    const double x = j - apex;
    return std::abs(q.c(0) + q.c(1) * x + q.c(2) * x * x - cg.v[j]) <= std::max(5.0, 4 * q.rms);
  };
  for (bool grew = true; grew;) {
    grew = false;
    for (int side : {-1, 1}) {
      int j = side < 0 ? lo - 1 : hi + 1;
      while (j >= 0 && j < n && cg.w[j] == 0 && std::abs(j - (side < 0 ? lo : hi)) < 4) j += side;
      if (j < 0 || j >= n || cg.w[j] == 0 || !on(j)) continue;
      in.insert(side < 0 ? in.begin() : in.end(), j);
      (side < 0 ? lo : hi) = j;
      q = FitQuadratic(in, apex, cg.v);
      grew = true;
    }
  }
  if (in.size() < 10 || !(q.c(2) > 0))
    return std::nullopt;  // rows point down: the fall bends them up
  FallInFrames f;
  f.rows = 2 * q.c(2);
  f.frames = static_cast<int>(in.size());
  f.span_frames = hi - lo;
  // The columns over the same frames, and the curvature's sd from their
  // residuals (least squares: sigma^2 (A^T A)^-1).
  const Quadratic x = FitQuadratic(in, apex, cg.u);
  f.columns = 2 * x.c(2);
  f.columns_sd = 2 * x.c2_sd;
  return f;
}

// Before any metres: a clip whose clock is not real time (a phone's slow
// motion written at the playback rate) falls at g / f^2, and every scale,
// speed and event after it is wrong. With an average body's size (or the
// athlete's), the fall says so to far better than that: bodies differ by
// tens of per cent, slow motion by factors of 2 to 8.
std::optional<FallInFrames> RequireRealTime(const PipelineOptions& options,
                                            const LandmarkTrack& track, double m_per_px,
                                            const char* by_what) {
  if (track.size() < 2) return std::nullopt;
  const auto fall_px = FallPerFrameSquared(CgRowsPx(options, track));
  if (!fall_px) return std::nullopt;  // no fall to judge: the scales' own errors follow
  const double frame_s = MedianFrameInterval(track.time_s);
  if (!(frame_s > 0)) return std::nullopt;
  // m/s^2 by the body's size
  const double fall = std::hypot(fall_px->rows, fall_px->columns) / (frame_s * frame_s) * m_per_px;
  const double slowing = std::sqrt(kG / fall);
  if (slowing < kMaxClockError && slowing > 1 / kMaxClockError) return fall_px;
  const double rate_hz = 1 / frame_s, filmed_hz = rate_hz * slowing;
  static constexpr double kRates[] = {24,  25,  30,  48,  50,  60,  90,  100, 120,
                                      180, 200, 240, 300, 400, 480, 960, 1000};
  double nearest = kRates[0];
  for (double r : kRates)
    if (std::abs(std::log(r / filmed_hz)) < std::abs(std::log(nearest / filmed_hz))) nearest = r;
  const std::string where = track.source.empty() ? "the landmarks" : track.source;
  throw Error(
      fmt::format("{}: the diver's flight falls at {:.2f} m/s^2 by {} (g is {:.2f}): the clip's "
                  "clock runs {} ({:.0f} frames a second as read; {:.0f} would make it real "
                  "time)",
                  where, fall, by_what, kG, kinematics::ClockInWords(slowing), rate_hz, filmed_hz),
      {.key = "video.frame_rate_hz"},
      fmt::format("set video.frame_rate_hz to the rate the clip was filmed at (about {:.0f}: a "
                  "phone's slow motion is 120, 240 or 960)",
                  nearest));
}

}  // namespace

GravityScale ScaleFromFlight(const PipelineOptions& options, cv::Size image_size,
                             LandmarkTrack& track, double roll_rad) {
  const std::string where = track.source.empty() ? "the landmarks" : track.source;
  const double chain_px = Median(RequireChainLengthsPx(
      track, 1, "guess a first scale from the body",
      "list the AprilTags in the plane of the dive under calibration.tags, or film the whole "
      "diver from the side"));
  GravityScale out;
  const bool water_right = options.calibration.water_right;
  out.provisional_m_per_px = kProvisionalStature_m * kLegAndTrunkFraction / chain_px;

  const cv::Point2d origin = BoardTipAtRest(options, track, out.provisional_m_per_px);

  // The fall in the provisional units: the per-landmark spline (the body
  // model's free-fall prior would return the g it was given), no board.
  kinematics::KinematicsOptions ko = options.kinematics;
  ko.landmark_smoothing = kinematics::LandmarkSmoothing::kSpline;
  ko.contact_board_stiffness_n_per_m = ko.contact_board_effective_mass_kg = 0;
  // The water's height is in true metres, unknown here: the flight ends with
  // the recording or where the pose is lost.
  ko.entry.board_height_above_water_m = std::nan("");
  // Twice: the second pass in the corrected units (the phases' thresholds
  // are in metres).
  double scale = out.provisional_m_per_px;
  for (int pass = 0; pass < 2; ++pass) {
    FillMetres(Similarity(image_size, scale, water_right, origin, roll_rad), track);
    kinematics::Kinematics k;
    try {
      k = kinematics::ComputeKinematics(ko, track);
    } catch (const Error& e) {
      // The second pass only refines the first; its failure (a scale far
      // off real metres, as a slow-motion file's is, trips the kinematics'
      // plausibility checks) leaves the first's answer, for the stature to
      // judge.
      if (pass > 0) break;
      throw Error(fmt::format("{}: no flight to scale from: {}", where, e.what()),
                  {.key = "calibration.scale"}, kNoFlightHint);
    }
    const kinematics::FlightFit& f = k.flight;
    if (pass > 0 && (!f.valid || !(f.fitted_gravity_m_per_s2 > 0) || f.samples < 10)) break;
    if (!f.valid || !(f.fitted_gravity_m_per_s2 > 0) || f.samples < 10) {
      throw Error(fmt::format("{}: the clip shows no flight to scale from (calibration.scale: "
                              "gravity needs the diver in the air for a few tenths of a second; "
                              "{})",
                              where, f.valid ? "too few flight samples" : "no flight was found"),
                  {.key = "calibration.scale"}, kNoFlightHint);
    }
    out.fitted_gravity = f.fitted_gravity_m_per_s2;
    out.flight_samples = f.samples;
    // The fall's sd: the fit's, widened for residuals correlated in time,
    // and a CG that drifts by the pose model's systematic offset over the
    // flight (a bow of d in the middle of a span T is a curvature of 8 d / T^2).
    const double span_s =
        k.time_s[static_cast<size_t>(f.last_index)] - k.time_s[static_cast<size_t>(f.first_index)];
    const double drift_m = std::max(ko.flight.cg_systematic_sd_m, ko.body_model.cg_systematic_sd_m);
    const double g_bias_sd = span_s > 0 ? 8 * drift_m / (span_s * span_s) : 0;
    out.fitted_gravity_sd = std::sqrt(f.fitted_gravity_sd_m_per_s2 * f.fitted_gravity_sd_m_per_s2 *
                                          f.correlation_inflation +
                                      g_bias_sd * g_bias_sd);
    // g in these units is g_true s / s_true.
    scale *= kG / out.fitted_gravity;
    out.scale_m_per_px = scale;
    out.scale_sd_m_per_px = scale * out.fitted_gravity_sd / out.fitted_gravity;
  }
  out.source = "gravity";
  out.calibration = TargetlessCalibration(options, image_size, out.scale_m_per_px,
                                          out.scale_sd_m_per_px, out.source, origin, roll_rad);
  capture::CalibrationResult& c = out.calibration;
  c.warnings.push_back(fmt::format(
      "no calibration targets: the scale is from the flight's fall at g, {:.5f} ± {:.5f} m/px "
      "({:.1f} %; calibration.scale gravity), along the vertical; the horizontal assumes square "
      "pixels and a camera square to the plane of the dive, and the timestamps must be real "
      "time (a slow-motion file scales as the square of its slowing)",
      out.scale_m_per_px, out.scale_sd_m_per_px, 100 * out.scale_sd_m_per_px / out.scale_m_per_px));
  FillMetres(c, track);
  return out;
}

StatureScale ScaleFromStature(double height_m, const LandmarkTrack& track) {
  const std::vector<double> lengths = RequireChainLengthsPx(
      track, 10, "measure the body (calibration.scale: stature)",
      "film the whole diver from the side, or list the AprilTags in the plane of the dive under "
      "calibration.tags");
  const double chain_px = Median(lengths);
  std::vector<double> deviation;
  for (double l : lengths) deviation.push_back(std::abs(l - chain_px));
  // The median's sd from the frames' spread (limbs turned out of the plane
  // foreshorten the chain in some), and the proportions' 5 % across people.
  const double chain_sd_px =
      1.4826 * Median(deviation) * 1.2533 / std::sqrt(static_cast<double>(lengths.size()));
  StatureScale out;
  out.chain_px = chain_px;
  out.frames = static_cast<int>(lengths.size());
  out.m_per_px = height_m * kLegAndTrunkFraction / chain_px;
  out.sd_m_per_px = out.m_per_px * std::hypot(kProportionSdFraction, chain_sd_px / chain_px);
  return out;
}

LengthScale ScaleFromLength(const capture::KnownLength& length, cv::Size image) {
  const cv::Rect2d picture(0, 0, image.width, image.height);
  for (const auto& [key, p] : {std::pair{"from_px", length.from_px}, {"to_px", length.to_px}}) {
    if (!picture.contains(p)) {
      throw ConfigError(fmt::format("the known length's end ({:.0f}, {:.0f}) px is outside the "
                                    "{}x{} picture",
                                    p.x, p.y, image.width, image.height),
                        {.key = std::string("calibration.length.") + key},
                        "give the pixels of its two ends on a frame of this video");
    }
  }
  LengthScale out;
  out.length_px = cv::norm(length.to_px - length.from_px);
  out.m_per_px = length.metres / out.length_px;
  // Both ends picked with sd point_sd_px: the span's sd along it is sqrt(2) of that.
  out.sd_m_per_px = out.m_per_px * std::hypot(length.sd_m / length.metres,
                                              std::sqrt(2.0) * length.point_sd_px / out.length_px);
  return out;
}

namespace {

// A scale that rests on the picture's lengths, not on its clock: the known
// length's, or the athlete's height's; the fall's is checked against it.
struct ReferenceScale {
  double m_per_px = 0, sd_m_per_px = 0;
  std::string source;  // "length" or "stature"
  std::string words;   // what it is, for the messages
  std::string key;     // the config key to check when it disagrees
};

}  // namespace

GravityScale ScaleWithoutTargets(const PipelineOptions& options, cv::Size image_size,
                                 LandmarkTrack& track) {
  const double height_m = options.kinematics.athlete.height_m;
  const auto scale = options.calibration.scale;
  const capture::KnownLength& length = options.calibration.length;
  const bool reference_only =
      scale == capture::ScaleSource::kStature || scale == capture::ScaleSource::kLength;
  if (scale == capture::ScaleSource::kStature && !(height_m > 0)) {
    throw ConfigError("calibration.scale: stature needs the athlete's standing height",
                      {.key = "athlete.height_m"},
                      "set athlete.height_m (m), or calibration.scale: gravity to scale from the "
                      "flight's fall");
  }
  // The known length, where given, is the picture's scale to far better than
  // a body's average proportions (5 %): the stature is then left out.
  std::optional<StatureScale> stature;
  std::optional<LengthScale> known;
  std::optional<ReferenceScale> reference;
  if (length.given() && scale != capture::ScaleSource::kStature) {
    known = ScaleFromLength(length, image_size);
    reference = ReferenceScale{
        known->m_per_px, known->sd_m_per_px, "length",
        fmt::format("the known length ({:.3f} m over {:.0f} px)", length.metres, known->length_px),
        "calibration.length"};
  } else if (height_m > 0 && scale != capture::ScaleSource::kLength) {
    stature = ScaleFromStature(height_m, track);
    reference = ReferenceScale{stature->m_per_px, stature->sd_m_per_px, "stature",
                               fmt::format("the athlete's height ({:.2f} m)", height_m),
                               "athlete.height_m"};
  }
  std::optional<FallInFrames> fall_px;
  const double chain_px = ChainLengthPx(track);
  const double m_per_px_guess =
      reference ? reference->m_per_px : kProvisionalStature_m * kLegAndTrunkFraction / chain_px;
  if (reference || chain_px > 10)
    fall_px = RequireRealTime(options, track, m_per_px_guess,
                              reference ? reference->words.c_str() : "an average body's size");
  // The vertical from the fall: a camera turned about its axis (a phone held
  // a little askew) turns the fall away from the image's columns. Turned
  // back when the turn is clear of its sd, which holds the pose model's
  // drift: the CG a segment table makes of its landmarks moves sideways by
  // about cg_systematic_sd_m as the body folds, and a bow of d in the middle
  // of T frames is a curvature of 8 d / T^2 (on a half-second flight, 3 deg
  // of turn; on a whole one, 1).
  double roll_rad = 0, roll_sd_rad = 0, roll_measured_rad = 0;
  if (fall_px) {
    const auto& ko = options.kinematics;
    const double drift_px =
        std::max(ko.flight.cg_systematic_sd_m, ko.body_model.cg_systematic_sd_m) / m_per_px_guess;
    const double span = std::max(1, fall_px->span_frames);
    const double bow = 8 * drift_px / (span * span);
    roll_measured_rad = std::atan2(fall_px->columns, fall_px->rows);
    roll_sd_rad = std::hypot(fall_px->columns_sd, bow) / fall_px->rows;
    if (std::abs(roll_measured_rad) > std::max(kMinRoll_rad, 2 * roll_sd_rad))
      roll_rad = roll_measured_rad;
  }
  auto note_roll = [&](GravityScale& g) {
    g.roll_deg = roll_rad * 180 / std::numbers::pi;
    g.roll_measured_deg = roll_measured_rad * 180 / std::numbers::pi;
    g.roll_sd_deg = roll_sd_rad * 180 / std::numbers::pi;
    if (roll_rad != 0)
      g.calibration.warnings.push_back(fmt::format(
          "the camera is turned {:+.1f} ± {:.1f} deg about its axis from the vertical the "
          "flight's fall shows (the image's down turned toward its right): the plane's axes are "
          "turned with it",
          g.roll_deg, g.roll_sd_deg));
  };
  // With a reference to fall back on, a fall that cannot be measured (no
  // flight found at g: a slow-motion file's phases fall at a fraction of it)
  // leaves the reference's scale, with the reason.
  std::optional<GravityScale> fall;
  std::string no_fall;
  if (!reference_only) {
    if (!reference) {
      GravityScale g = ScaleFromFlight(options, image_size, track, roll_rad);
      note_roll(g);
      return g;
    }
    try {
      fall = ScaleFromFlight(options, image_size, track, roll_rad);
    } catch (const Error& e) {
      no_fall = e.what();
    }
  }
  if (reference_only || !fall) {
    GravityScale out;
    out.stature = stature;
    out.length = known;
    out.scale_m_per_px = reference->m_per_px;
    out.scale_sd_m_per_px = reference->sd_m_per_px;
    out.source = reference->source;
    const cv::Point2d origin = BoardTipAtRest(options, track, out.scale_m_per_px);
    out.calibration = TargetlessCalibration(options, image_size, out.scale_m_per_px,
                                            out.scale_sd_m_per_px, out.source, origin, roll_rad);
    capture::CalibrationResult& c = out.calibration;
    const std::string percent =
        fmt::format("{:.5f} ± {:.5f} m/px ({:.1f} %)", out.scale_m_per_px, out.scale_sd_m_per_px,
                    100 * out.scale_sd_m_per_px / out.scale_m_per_px);
    if (known)
      c.warnings.push_back(fmt::format(
          "no calibration targets: the scale is from the known length in the picture ({:.3f} m "
          "over {:.0f} px, calibration.length), {}; it holds in the plane of the dive only (a "
          "length nearer or farther from the camera gives another scale), and the other "
          "direction assumes square pixels and a camera square to that plane",
          length.metres, known->length_px, percent));
    else
      c.warnings.push_back(fmt::format(
          "no calibration targets: the scale is from the athlete's height ({:.2f} m, "
          "athlete.height_m) and an average body's proportions (ankle to shoulder {:.3f} of it; "
          "bodies differ by about {:.0f} %), {}; the horizontal assumes square pixels and a "
          "camera square to the plane of the dive",
          height_m, kLegAndTrunkFraction, 100 * kProportionSdFraction, percent));
    if (!no_fall.empty())
      c.warnings.push_back(fmt::format(
          "the flight's fall could not be measured, so {} alone gives the scale ({}); if the "
          "clip is slow motion, set video.frame_rate_hz to the rate it was filmed at (the flight "
          "fit's gravity shows it: g divided by the square of the slowing)",
          reference->words, no_fall));
    FillMetres(c, track);
    note_roll(out);
    return out;
  }
  GravityScale out = *fall;
  out.stature = stature;
  out.length = known;
  // Two independent scales: the fall's (which rests on the timestamps) and
  // the reference's (which rests on lengths in the picture).
  const double g = out.scale_m_per_px, gs = out.scale_sd_m_per_px;
  const double b = reference->m_per_px, bs = reference->sd_m_per_px;
  const double apart_sd = std::hypot(gs, bs);
  capture::CalibrationResult& c = out.calibration;
  const std::string both = fmt::format(
      "the flight's fall gives {:.5f} ± {:.5f} m/px, {} {:.5f} ± "
      "{:.5f}",
      g, gs, reference->words, b, bs);
  if (std::abs(g - b) <= 2 * apart_sd) {
    // They agree: weighted by their variances.
    const double wg = 1 / (gs * gs), wb = 1 / (bs * bs);
    out.scale_m_per_px = (wg * g + wb * b) / (wg + wb);
    out.scale_sd_m_per_px = 1 / std::sqrt(wg + wb);
    out.source = "gravity+" + reference->source;
    c.warnings.push_back(fmt::format(
        "{}: they agree ({:+.1f} %, within twice their sd), and the scale is their weighted "
        "mean, {:.5f} ± {:.5f} m/px",
        both, 100 * (g / b - 1), out.scale_m_per_px, out.scale_sd_m_per_px));
    std::vector<std::string> warnings = std::move(c.warnings);
    c = TargetlessCalibration(options, image_size, out.scale_m_per_px, out.scale_sd_m_per_px,
                              out.source, c.board_tip_px, roll_rad);
    c.warnings = std::move(warnings);
  } else {
    // The fall scales as the square of the time base: a file slowed by f
    // (its timestamps f times real time) falls f^2 too slowly in pixels, and
    // its gravity scale comes out f^2 too large.
    const double slowing = std::sqrt(g / b);
    std::string why;
    if (slowing > kStatureClockError || slowing < 1 / kStatureClockError)
      why = fmt::format(
          "the flight falls as if the clip's clock ran {} (a 240 fps recording played at 30 fps "
          "is slow motion at 1/8): set video.frame_rate_hz to the rate it was filmed at, or "
          "check {}",
          kinematics::ClockInWords(slowing), reference->key);
    else
      why = fmt::format("check {}, and that the timestamps are real time (video.frame_rate_hz)",
                        reference->key);
    c.warnings.push_back(fmt::format(
        "{}: they disagree by {:+.1f} % ({:.1f} times their sd); {}. The fall's scale is used",
        both, 100 * (g / b - 1), std::abs(g - b) / apart_sd, why));
    out.disagreement = c.warnings.back();
  }
  FillMetres(c, track);
  note_roll(out);
  return out;
}

GravityScale ScaleWithoutTargets(const PipelineOptions& options, cv::Size image_size,
                                 LandmarkTrack& track,
                                 const capture::CameraRegistration& registration) {
  // The fall is a parabola in the first frame's pixels only: a pan adds its
  // drift to the flight's columns and a zoom stretches its rows. The scale
  // is found there; `track` keeps the pixels each frame showed.
  LandmarkTrack first = track;
  std::size_t at = 0;
  const auto& frames = registration.frames;
  for (size_t k = 0; k < first.size(); ++k) {
    while (at + 1 < frames.size() && frames[at].frame < first.frame[k]) ++at;
    if (frames.empty() || frames[at].frame != first.frame[k]) {
      throw InternalError(
          fmt::format("frame {} of the landmarks was not registered", first.frame[k]));
    }
    for (int l = 0; l < kLandmarkCount; ++l) {
      if (first.x_px[l].empty() || !std::isfinite(first.x_px[l][k])) continue;
      const cv::Point2d p =
          capture::Apply(frames[at].to_first, {first.x_px[l][k], first.y_px[l][k]});
      first.x_px[l][k] = p.x;
      first.y_px[l][k] = p.y;
    }
  }
  GravityScale g = ScaleWithoutTargets(options, image_size, first);
  track.x_m = first.x_m;
  track.y_m = first.y_m;
  capture::ExtendToEveryFrame(registration, g.calibration);
  return g;
}

}  // namespace divelab::pipeline
