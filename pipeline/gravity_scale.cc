#include "pipeline/gravity_scale.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "core/body.h"
#include "core/error.h"
#include "kinematics/kinematics.h"

namespace divelab::pipeline {

namespace {

constexpr double kG = 9.81;
constexpr const char* kNoFlightHint =
    "list the AprilTags in the plane of the dive under calibration.tags, or give a clip that "
    "runs from the board to the water";

// Ankle to knee, knee to hip and hip to shoulder as fractions of stature
// (Drillis and Contini's proportions: 0.246, 0.245 and 0.288). Lengths of
// segments, not heights: a pike or a tuck does not change them, only a limb
// turned out of the plane does (the median over the clip discounts it).
constexpr double kLegAndTrunkFraction = 0.246 + 0.245 + 0.288;

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

bool Usable(const LandmarkTrack& t, int l, size_t k) {
  return !t.x_px[l].empty() && std::isfinite(t.x_px[l][k]) && std::isfinite(t.y_px[l][k]) &&
         t.confidence[l][k] >= 0.5;
}

// The near side's ankle-knee-hip-shoulder chain in pixels, per frame where
// the pose model is sure of all four; its median.
double ChainLengthPx(const LandmarkTrack& t) {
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
  return Median(lengths);
}

// A similarity of the picture onto the plane: s metres per pixel, x toward the
// water (the image's right or left), y up, `origin_px` at the origin.
capture::CalibrationResult Similarity(cv::Size image, double s, bool water_right,
                                      cv::Point2d origin_px) {
  capture::CalibrationResult c;
  c.image_size = image;
  const double sx = water_right ? s : -s;
  c.pixel_to_plane = cv::Matx33d(sx, 0, -sx * origin_px.x, 0, -s, s * origin_px.y, 0, 0, 1);
  c.plane_to_pixel = c.pixel_to_plane.inv();
  c.scale_m_per_px = s;
  c.board_tip_px = origin_px;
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

// The toes' pixel position in frame k (the mean of the sides seen).
std::optional<cv::Point2d> ToesPx(const LandmarkTrack& t, size_t k) {
  cv::Point2d sum(0, 0);
  int n = 0;
  for (const Landmark toe : {Landmark::kToeR, Landmark::kToeL}) {
    const int l = Index(toe);
    if (!Usable(t, l, k)) continue;
    sum += cv::Point2d(t.x_px[l][k], t.y_px[l][k]);
    ++n;
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

}  // namespace

GravityScale ScaleFromFlight(const PipelineOptions& options, cv::Size image_size,
                             LandmarkTrack& track) {
  const std::string where = track.source.empty() ? "the landmarks" : track.source;
  const double chain_px = ChainLengthPx(track);
  if (!(chain_px > 10)) {
    throw Error(fmt::format("{}: no frame shows the ankle, knee, hip and shoulder of one side "
                            "surely enough to guess a first scale from the body",
                            where),
                {.key = "calibration.scale"},
                "list the AprilTags in the plane of the dive under calibration.tags, or film the "
                "whole diver from the side");
  }
  GravityScale out;
  const bool water_right = options.calibration.water_right;
  out.provisional_m_per_px = kProvisionalStature_m * kLegAndTrunkFraction / chain_px;
  const cv::Point2d centre(image_size.width / 2.0, image_size.height / 2.0);

  // The phases find the board contact from the toes' height above the board
  // (y = 0): a first origin from the picture alone. Before the flight's apex
  // (the hip's highest point) the toes are lowest at the board's deepest; the
  // board's rest level is taken a typical depression above it, near enough
  // for the phases, which then give the contact's own toes.
  cv::Point2d origin = centre;
  const auto& given_tip = options.calibration.board_tip_px;
  if (given_tip) {
    origin = *given_tip;
  } else {
    const int hip = Index(Landmark::kHipR);
    size_t apex = 0;
    double highest = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < track.size(); ++k) {
      if (Usable(track, hip, k) && track.y_px[hip][k] < highest) {
        highest = track.y_px[hip][k];
        apex = k;
      }
    }
    std::optional<cv::Point2d> lowest;
    for (size_t k = 0; k < apex; ++k) {
      const auto toes = ToesPx(track, k);
      if (toes && (!lowest || toes->y > lowest->y)) lowest = toes;
    }
    if (lowest) {
      constexpr double kTypicalDepression_m = 0.25;
      const double contact_px =
          options.simulate.board_selection.contact_m / out.provisional_m_per_px;
      origin = {lowest->x + (water_right ? contact_px : -contact_px),
                lowest->y - kTypicalDepression_m / out.provisional_m_per_px};
    }
  }

  // The fall in the provisional units: the per-landmark spline (the body
  // model's free-fall prior would return the g it was given), no board.
  kinematics::KinematicsOptions ko = options.kinematics;
  ko.landmark_smoothing = kinematics::LandmarkSmoothing::kSpline;
  ko.contact_board_stiffness_n_per_m = ko.contact_board_effective_mass_kg = 0;
  // The water's height is in true metres, unknown here: the flight ends with
  // the recording or where the pose is lost.
  ko.entry.board_height_above_water_m = std::nan("");
  // Twice: the second pass with the scale and the board the first one found.
  double scale = out.provisional_m_per_px;
  for (int pass = 0; pass < 2; ++pass) {
    FillMetres(Similarity(image_size, scale, water_right, origin), track);
    kinematics::Kinematics k;
    try {
      k = kinematics::ComputeKinematics(ko, track);
    } catch (const Error& e) {
      throw Error(fmt::format("{}: no flight to scale from: {}", where, e.what()),
                  {.key = "calibration.scale"}, kNoFlightHint);
    }
    const kinematics::FlightFit& f = k.flight;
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

    // The board tip at rest: the toes where the diver leaves the board,
    // moved board.contact_m toward the water, at the level where they landed
    // (the board at rest at a hurdle's touchdown; a standing diver has
    // pressed it down by M g / k).
    const auto& to = k.phases.takeoff;
    const auto& from = k.phases.contact_start();
    const auto takeoff_toes =
        to.observed ? ToesPx(track, static_cast<size_t>(to.index)) : std::nullopt;
    const auto contact_toes =
        from.observed ? ToesPx(track, static_cast<size_t>(from.index)) : std::nullopt;
    out.board_from_toes = !given_tip && takeoff_toes && contact_toes;
    if (out.board_from_toes) {
      const double contact_px = options.simulate.board_selection.contact_m / scale;
      origin.x = takeoff_toes->x + (water_right ? contact_px : -contact_px);
      origin.y = contact_toes->y;
      const double stiffness = options.simulate.simulation.board.stiffness_n_per_m;
      if (k.phases.approach == kinematics::Approach::kStanding && stiffness > 0)
        origin.y -= options.kinematics.athlete.body_mass_kg * kG / stiffness / scale;
    }
  }
  out.calibration = Similarity(image_size, out.scale_m_per_px, water_right, origin);
  capture::CalibrationResult& c = out.calibration;
  c.scale_source = "gravity";
  c.scale_sd_m_per_px = out.scale_sd_m_per_px;
  c.board_tip_source =
      given_tip ? "calibration.board_tip (pixels)"
      : out.board_from_toes
          ? "estimated: the toes at take-off, board.contact_m toward the water, at their level "
            "at the board contact's start (no board tag)"
          : "the picture's centre (no board contact seen)";
  c.warnings.push_back(fmt::format(
      "no calibration targets: the scale is from the flight's fall at g, {:.5f} ± {:.5f} m/px "
      "({:.1f} %; calibration.scale gravity), along the vertical; the horizontal assumes square "
      "pixels and a camera square to the plane of the dive, and the timestamps must be real "
      "time (a slow-motion file scales as the square of its slowing)",
      out.scale_m_per_px, out.scale_sd_m_per_px, 100 * out.scale_sd_m_per_px / out.scale_m_per_px));
  if (out.board_from_toes) {
    c.warnings.push_back(
        "the board tip's place is estimated from the toes (its height from where the phases "
        "found the contact's start, which needs the board's level: tenths of a metre either "
        "way), so heights above the board, the board's depression and the entry's distance "
        "are as uncertain: give the tip's pixel at rest as calibration.board_tip.x_px and "
        "y_px");
  } else if (!given_tip) {
    c.warnings.push_back(
        "no board contact was seen: heights are from the picture's centre, not the board, and "
        "the entry's distance is not from the board tip");
  }
  FillMetres(c, track);
  return out;
}

}  // namespace divelab::pipeline
