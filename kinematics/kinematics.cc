#include "kinematics/kinematics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"

namespace divelab::kinematics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Json = nlohmann::ordered_json;

}  // namespace

void AthleteOptions::Check() const {
  if (!(body_mass_kg >= 15 && body_mass_kg <= 200)) {
    throw Error(fmt::format("must be between 15 and 200 kg, got {}", body_mass_kg),
                {.key = "athlete.body_mass_kg"});
  }
}

void InputOptions::Check() const {
  if (!(min_confidence >= 0 && min_confidence < 1)) {
    throw Error(fmt::format("must be in [0, 1), got {}", min_confidence),
                {.key = "input.min_confidence"});
  }
  if (!(max_gap_s >= 0 && max_gap_s <= 1)) {
    throw Error(fmt::format("must be in [0, 1] s, got {}", max_gap_s), {.key = "input.max_gap_s"});
  }
}

void KinematicsOptions::Check() const {
  athlete.Check();
  anthropometrics.Check();
  input.Check();
  smoothing.Check();
  phases.Check();
  flight.Check();
  estimation.Check();
}

KinematicsOptions ReadKinematicsOptions(const ConfigSection& root) {
  KinematicsOptions o;
  const ConfigSection athlete = root.Section("athlete");
  o.athlete.body_mass_kg = athlete.GetDouble("body_mass_kg", o.athlete.body_mass_kg);
  o.athlete.sex =
      athlete.GetEnum("sex", "male", {"male", "female"}) == "male" ? Sex::kMale : Sex::kFemale;
  const std::string facing =
      athlete.GetEnum("facing", "auto", {"auto", "positive_x", "negative_x"});
  o.athlete.facing = facing == "auto"         ? Facing::kAuto
                     : facing == "positive_x" ? Facing::kPositiveX
                                              : Facing::kNegativeX;

  const ConfigSection anthro = root.Section("anthropometrics");
  o.anthropometrics.table =
      anthro.GetEnum("table", "dempster", {"dempster", "de_leva"}) == "dempster"
          ? AnthropometricTable::kDempster
          : AnthropometricTable::kDeLeva;
  o.anthropometrics.hand_knuckle_fraction =
      anthro.GetDouble("hand_knuckle_fraction", o.anthropometrics.hand_knuckle_fraction);

  const ConfigSection input = root.Section("input");
  o.input.min_confidence = input.GetDouble("min_confidence", o.input.min_confidence);
  o.input.max_gap_s = input.GetDouble("max_gap_s", o.input.max_gap_s);

  const ConfigSection smoothing = root.Section("smoothing");
  o.smoothing.method = smoothing.GetEnum("method", "spline", {"spline", "butterworth"}) == "spline"
                           ? SmoothingMethod::kSpline
                           : SmoothingMethod::kButterworth;
  const ConfigSection spline = smoothing.Section("spline");
  const std::string criterion =
      spline.GetEnum("criterion", "gcv", {"gcv", "known_variance", "fixed"});
  o.smoothing.spline.criterion = criterion == "gcv"              ? SplineCriterion::kGcv
                                 : criterion == "known_variance" ? SplineCriterion::kKnownVariance
                                                                 : SplineCriterion::kFixed;
  o.smoothing.spline.noise_sd_m = spline.GetDouble("noise_sd_m", o.smoothing.spline.noise_sd_m);
  o.smoothing.spline.fixed_cutoff_hz =
      spline.GetDouble("fixed_cutoff_hz", o.smoothing.spline.fixed_cutoff_hz);
  o.smoothing.spline.lambda_s5 = spline.GetDouble("lambda_s5", o.smoothing.spline.lambda_s5);
  o.smoothing.spline.min_cutoff_fraction =
      spline.GetDouble("min_cutoff_fraction", o.smoothing.spline.min_cutoff_fraction);
  o.smoothing.spline.max_cutoff_fraction =
      spline.GetDouble("max_cutoff_fraction", o.smoothing.spline.max_cutoff_fraction);
  const ConfigSection bw = smoothing.Section("butterworth");
  o.smoothing.butterworth.residual_analysis =
      bw.GetEnum("cutoff", "residual", {"residual", "fixed"}) == "residual";
  o.smoothing.butterworth.cutoff_hz = bw.GetDouble("cutoff_hz", o.smoothing.butterworth.cutoff_hz);
  o.smoothing.butterworth.residual_min_hz =
      bw.GetDouble("residual_min_hz", o.smoothing.butterworth.residual_min_hz);
  o.smoothing.butterworth.residual_max_hz =
      bw.GetDouble("residual_max_hz", o.smoothing.butterworth.residual_max_hz);
  o.smoothing.butterworth.residual_fit_from_fraction = bw.GetDouble(
      "residual_fit_from_fraction", o.smoothing.butterworth.residual_fit_from_fraction);

  const ConfigSection phases = root.Section("phases");
  o.phases.toe_height_on_board_m =
      phases.GetDouble("toe_height_on_board_m", o.phases.toe_height_on_board_m);
  o.phases.toe_contact_height_m =
      phases.GetDouble("toe_contact_height_m", o.phases.toe_contact_height_m);
  o.phases.takeoff_acceleration_tolerance_m_per_s2 = phases.GetDouble(
      "takeoff_acceleration_tolerance_m_per_s2", o.phases.takeoff_acceleration_tolerance_m_per_s2);
  o.phases.min_contact_frames = phases.GetInt("min_contact_frames", o.phases.min_contact_frames);

  const ConfigSection flight = root.Section("flight");
  o.flight.min_frames = flight.GetInt("min_frames", o.flight.min_frames);
  o.flight.skip_frames = flight.GetInt("skip_frames", o.flight.skip_frames);

  const ConfigSection est = root.Section("estimation");
  o.estimation.segment_masses = est.GetBool("segment_masses", o.estimation.segment_masses);
  o.estimation.mass_bound_fraction =
      est.GetDouble("mass_bound_fraction", o.estimation.mass_bound_fraction);
  o.estimation.use_horizontal = est.GetBool("use_horizontal", o.estimation.use_horizontal);
  o.estimation.apply_segment_masses =
      est.GetBool("apply_segment_masses", o.estimation.apply_segment_masses);
  o.estimation.board = est.GetBool("board", o.estimation.board);
  o.estimation.board_edge_frames = est.GetInt("board_edge_frames", o.estimation.board_edge_frames);
  o.Check();
  return o;
}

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

// Samples below the confidence threshold are missing; runs of missing samples
// longer than max_gap_s cannot be bridged honestly and are an error.
std::vector<double> Weights(const KinematicsOptions& o, const LandmarkTrack& track, int l) {
  const size_t n = track.size();
  std::vector<double> w(n, 0.0);
  for (size_t k = 0; k < n; ++k) {
    const double c = track.confidence[l][k];
    if (std::isfinite(track.x_m[l][k]) && c >= o.input.min_confidence) w[k] = std::max(c, 1e-3);
  }
  const std::string name(LandmarkName(static_cast<Landmark>(l)));
  size_t k = 0;
  while (k < n) {
    if (w[k] > 0) {
      ++k;
      continue;
    }
    size_t j = k;
    while (j < n && w[j] == 0) ++j;
    const double from = k == 0 ? track.time_s[0] : track.time_s[k - 1];
    const double to = j == n ? track.time_s[n - 1] : track.time_s[j];
    const double span = to - from;
    if (k == 0 && j == n) {
      throw Error(fmt::format("landmark {} is never present", name), {.file = track.source},
                  "every landmark must be digitised in most frames");
    }
    if (span > o.input.max_gap_s + 1e-9) {
      throw Error(fmt::format("landmark {} is missing for {:.3f} s (frames {} to {}), more than "
                              "input.max_gap_s = {} s",
                              name, span, track.frame[k], track.frame[j - 1], o.input.max_gap_s),
                  {.file = track.source, .frame = track.frame[k]},
                  "digitise the missing frames, trim the recording, or raise input.max_gap_s");
    }
    k = j;
  }
  return w;
}

}  // namespace

Kinematics ComputeKinematics(const KinematicsOptions& o, const LandmarkTrack& track) {
  o.Check();
  const size_t n = track.size();
  if (n < kMinimumFrames) {
    throw Error(fmt::format("only {} frames; at least {} are needed", n, kMinimumFrames),
                {.file = track.source});
  }
  Kinematics out;
  out.source = track.source;
  out.time_s = track.time_s;
  out.frame = track.frame;

  const SegmentParameters params = LoadSegmentParameters(o.anthropometrics.table, o.athlete.sex);
  out.anthropometric_table = params.source_file;
  SegmentModel model(params, o.anthropometrics.hand_knuckle_fraction, o.athlete.body_mass_kg);

  // Smooth every landmark coordinate; all centres of mass are linear in them.
  std::array<std::vector<double>, kLandmarkCount> px, py, vx, vy, ax, ay, rx, ry;
  std::vector<double> cutoffs;
  for (int l = 0; l < kLandmarkCount; ++l) {
    const std::vector<double> w = Weights(o, track, l);
    try {
      const SmoothedSignal sx = Smooth(o.smoothing, track.time_s, track.x_m[l], w);
      const SmoothedSignal sy = Smooth(o.smoothing, track.time_s, track.y_m[l], w);
      px[l] = sx.position;
      vx[l] = sx.velocity;
      ax[l] = sx.acceleration;
      py[l] = sy.position;
      vy[l] = sy.velocity;
      ay[l] = sy.acceleration;
      cutoffs.push_back(sx.cutoff_hz);
      cutoffs.push_back(sy.cutoff_hz);
    } catch (Error& e) {
      e.WithFile(track.source);
      e.WithKey(std::string(LandmarkName(static_cast<Landmark>(l))));
      throw;
    }
    rx[l].resize(n);
    ry[l].resize(n);
    for (size_t k = 0; k < n; ++k) {
      rx[l][k] = w[k] > 0 ? track.x_m[l][k] : kNaN;
      ry[l][k] = w[k] > 0 ? track.y_m[l][k] : kNaN;
    }
  }
  std::sort(cutoffs.begin(), cutoffs.end());
  out.cutoff_min_hz = cutoffs.front();
  out.cutoff_max_hz = cutoffs.back();
  out.cutoff_median_hz = cutoffs[cutoffs.size() / 2];

  auto combine = [&](const LandmarkRow& weights,
                     const std::array<std::vector<double>, kLandmarkCount>& s) {
    std::vector<double> v(n, 0.0);
    for (int l = 0; l < kLandmarkCount; ++l) {
      if (weights(l) == 0) continue;
      for (size_t k = 0; k < n; ++k) v[k] += weights(l) * s[l][k];
    }
    return v;
  };

  // Board tip (smoothed over the whole recording, for the phases).
  std::vector<double> board_w;
  if (track.has_board()) {
    board_w.assign(n, 0.0);
    for (size_t k = 0; k < n; ++k) board_w[k] = std::isfinite(track.board_tip_y_m[k]) ? 1.0 : 0.0;
    out.board_tip_y_m = Smooth(o.smoothing, track.time_s, track.board_tip_y_m, board_w).position;
  }

  // Phases from the lower toe.
  std::vector<double> toe(n);
  for (size_t k = 0; k < n; ++k) {
    toe[k] = std::min(py[Index(Landmark::kToeR)][k], py[Index(Landmark::kToeL)][k]);
  }
  try {
    // The CG with the table's masses: the phases come before any estimate.
    const std::vector<double> table_cg_ay = combine(model.cg_weights(), ay);
    out.phases = DetectPhases(o.phases, out.time_s, out.frame, toe, out.board_tip_y_m, table_cg_ay);
  } catch (Error& e) {
    e.WithFile(track.source);
    throw;
  }
  for (const auto& w : out.phases.warnings) out.warnings.push_back(w);

  // Segment masses from the flight phase.
  std::array<std::vector<double>, kBodySegmentCount> seg_raw_y, seg_raw_x;
  for (int b = 0; b < kBodySegmentCount; ++b) {
    seg_raw_y[b] = combine(model.body_segment_weights().row(b), ry);
    seg_raw_x[b] = combine(model.body_segment_weights().row(b), rx);
  }
  if (o.estimation.segment_masses && out.phases.takeoff.observed) {
    out.segment_masses = EstimateSegmentMasses(
        o.estimation, model.body_segment_mass_kg(), out.time_s, seg_raw_y, seg_raw_x,
        out.phases.takeoff.index + 1 + o.flight.skip_frames, out.phases.flight_end.index);
    if (!out.segment_masses.valid) {
      out.warnings.push_back("segment masses not estimated: " + out.segment_masses.message);
    } else if (o.estimation.apply_segment_masses) {
      model.SetBodySegmentMasses(out.segment_masses.estimated_kg);
    }
  }
  out.masses_used_kg = model.body_segment_mass_kg();

  for (int b = 0; b < kBodySegmentCount; ++b) {
    const LandmarkRow w = model.body_segment_weights().row(b);
    out.segments[b].y_m = combine(w, py);
    out.segments[b].vy_m_per_s = combine(w, vy);
    out.segments[b].ay_m_per_s2 = combine(w, ay);
  }
  const LandmarkRow& cgw = model.cg_weights();
  out.cg_y.y_m = combine(cgw, py);
  out.cg_y.vy_m_per_s = combine(cgw, vy);
  out.cg_y.ay_m_per_s2 = combine(cgw, ay);
  out.cg_x_m = combine(cgw, px);
  out.cg_vx_m_per_s = combine(cgw, vx);
  out.cg_ax_m_per_s2 = combine(cgw, ax);
  {
    LandmarkRow toes = LandmarkRow::Zero();
    toes(Index(Landmark::kToeR)) = toes(Index(Landmark::kToeL)) = 0.5;
    out.toe_y.y_m = combine(toes, py);
    out.toe_y.vy_m_per_s = combine(toes, vy);
    out.toe_y.ay_m_per_s2 = combine(toes, ay);
  }
  out.raw_cg_x_m = combine(cgw, rx);
  out.raw_cg_y_m = combine(cgw, ry);

  for (int p = 0; p < kMovementPatternCount; ++p) {
    out.movement_patterns[p] =
        RelativeAcceleration(out.segments[p].ay_m_per_s2, out.segments[p + 1].ay_m_per_s2);
  }

  out.facing_sign = FacingSign(o.athlete.facing, px);
  out.angles = ComputeJointAngles(out.facing_sign, px, py);

  if (out.phases.takeoff.observed) {
    out.flight = FitFlight(o.flight, out.time_s, out.raw_cg_x_m, out.raw_cg_y_m,
                           out.phases.takeoff.index, out.phases.takeoff.time_s,
                           out.phases.flight_end.index, out.cg_y.y_m, out.cg_y.vy_m_per_s);
    if (!out.flight.valid) {
      out.warnings.push_back(
          fmt::format("flight too short to fit: {} samples", out.flight.samples));
    }
  } else {
    out.warnings.push_back("no take-off in the recording: no flight fit");
  }

  // A sanity check that the CG falls freely where the diver is airborne.
  if (out.flight.valid) {
    double mean = 0;
    int m = 0;
    for (int k = out.flight.first_index; k <= out.flight.last_index; ++k, ++m) {
      mean += out.cg_y.ay_m_per_s2[k];
    }
    mean /= std::max(m, 1);
    if (std::abs(mean + kGravity_m_per_s2) > 2.0) {
      out.warnings.push_back(fmt::format(
          "mean CG acceleration in flight is {:.2f} m/s^2, far from -9.81: check the scale "
          "(metres), the sampling times and athlete.body_mass_kg / the anthropometric table",
          mean));
    }
  }

  // Board stiffness and effective mass from the contact phase.
  if (o.estimation.board && track.has_board() && out.phases.touchdown.observed &&
      out.phases.takeoff.observed) {
    const int td = out.phases.touchdown.index, to = out.phases.takeoff.index;
    std::vector<double> t(out.time_s.begin() + td, out.time_s.begin() + to + 1);
    std::vector<double> yb(track.board_tip_y_m.begin() + td, track.board_tip_y_m.begin() + to + 1);
    std::vector<double> wb(board_w.begin() + td, board_w.begin() + to + 1);
    if (t.size() >= 8) {
      // Smoothed over the contact only: the board's velocity jumps at touchdown.
      const SmoothedSignal sb = Smooth(o.smoothing, t, yb, wb);
      std::vector<double> board_y(n, kNaN), board_ay(n, kNaN);
      for (size_t i = 0; i < t.size(); ++i) {
        board_y[td + i] = sb.position[i];
        board_ay[td + i] = sb.acceleration[i];
      }
      std::array<std::vector<double>, kBodySegmentCount> seg_ay;
      for (int b = 0; b < kBodySegmentCount; ++b) seg_ay[b] = out.segments[b].ay_m_per_s2;
      out.board =
          EstimateBoard(out.masses_used_kg, seg_ay, board_y, board_ay,
                        td + o.estimation.board_edge_frames, to - o.estimation.board_edge_frames);
    } else {
      out.board.message = "board contact too short";
    }
    if (!out.board.valid) out.warnings.push_back("board not estimated: " + out.board.message);
  }
  return out;
}

namespace {

Json EventJson(const Event& e) {
  return Json{{"time_s", e.time_s}, {"frame", e.frame}, {"observed", e.observed}};
}

std::string Dump(const Json& j) { return j.dump(2) + "\n"; }

}  // namespace

void WriteKinematicsOutputs(const std::filesystem::path& dir, const Kinematics& r,
                            const std::string& effective_config_yaml) {
  const size_t n = r.time_s.size();
  // kinematics.csv
  std::vector<std::string> header = {"frame", "time_s", "phase"};
  for (int b = 0; b < kBodySegmentCount; ++b) {
    const std::string s(BodySegmentName(static_cast<BodySegment>(b)));
    header.push_back(s + "_y_m");
    header.push_back(s + "_vy_m_per_s");
    header.push_back(s + "_ay_m_per_s2");
  }
  for (const char* c : {"cg_x_m", "cg_y_m", "cg_vx_m_per_s", "cg_vy_m_per_s", "cg_ax_m_per_s2",
                        "cg_ay_m_per_s2", "toe_y_m", "toe_vy_m_per_s", "toe_ay_m_per_s2"}) {
    header.push_back(c);
  }
  for (const auto& a : r.angles.names) header.push_back(a);
  for (int p = 0; p < kMovementPatternCount; ++p) {
    header.push_back(std::string(MovementPatternName(static_cast<MovementPattern>(p))) +
                     "_rel_ay_m_per_s2");
  }
  const bool board = !r.board_tip_y_m.empty();
  if (board) header.push_back("board_tip_y_m");
  CsvWriter kin(header);
  for (size_t k = 0; k < n; ++k) {
    std::vector<std::string> c = {std::to_string(r.frame[k]), FormatNumber(r.time_s[k]),
                                  PhaseAt(r.phases, static_cast<int>(k))};
    for (int b = 0; b < kBodySegmentCount; ++b) {
      c.push_back(FormatNumber(r.segments[b].y_m[k]));
      c.push_back(FormatNumber(r.segments[b].vy_m_per_s[k]));
      c.push_back(FormatNumber(r.segments[b].ay_m_per_s2[k]));
    }
    for (double v :
         {r.cg_x_m[k], r.cg_y.y_m[k], r.cg_vx_m_per_s[k], r.cg_y.vy_m_per_s[k], r.cg_ax_m_per_s2[k],
          r.cg_y.ay_m_per_s2[k], r.toe_y.y_m[k], r.toe_y.vy_m_per_s[k], r.toe_y.ay_m_per_s2[k]}) {
      c.push_back(FormatNumber(v));
    }
    for (const auto& a : r.angles.values) c.push_back(FormatNumber(a[k]));
    for (const auto& p : r.movement_patterns) c.push_back(FormatNumber(p[k]));
    if (board) c.push_back(FormatNumber(r.board_tip_y_m[k]));
    kin.AddCells(c);
  }

  // movement_patterns.csv: what the simulator reads.
  std::vector<std::string> mp_header = {"frame", "time_s", "phase"};
  for (int p = 0; p < kMovementPatternCount; ++p) {
    mp_header.push_back(std::string(MovementPatternName(static_cast<MovementPattern>(p))) +
                        "_m_per_s2");
  }
  CsvWriter mp(mp_header);
  for (size_t k = 0; k < n; ++k) {
    std::vector<std::string> c = {std::to_string(r.frame[k]), FormatNumber(r.time_s[k]),
                                  PhaseAt(r.phases, static_cast<int>(k))};
    for (const auto& p : r.movement_patterns) c.push_back(FormatNumber(p[k]));
    mp.AddCells(c);
  }
  std::string mp_text = "# relative accelerations between adjacent segments (thesis appendix F)\n";
  mp_text += "# segment masses used (kg):";
  for (int b = 0; b < kBodySegmentCount; ++b) {
    mp_text += fmt::format(" {}={:.4f}", BodySegmentName(static_cast<BodySegment>(b)),
                           r.masses_used_kg[b]);
  }
  mp_text += "\n" + mp.text();

  Json events{{"method", r.phases.method},
              {"hurdle_start", EventJson(r.phases.hurdle_start)},
              {"touchdown", EventJson(r.phases.touchdown)},
              {"max_depression", EventJson(r.phases.max_depression)},
              {"takeoff", EventJson(r.phases.takeoff)},
              {"flight_end", EventJson(r.phases.flight_end)},
              {"hurdle_flight_s", r.phases.touchdown.time_s - r.phases.hurdle_start.time_s},
              {"board_contact_s", r.phases.takeoff.time_s - r.phases.touchdown.time_s},
              {"depression_s", r.phases.max_depression.time_s - r.phases.touchdown.time_s},
              {"recoil_s", r.phases.takeoff.time_s - r.phases.max_depression.time_s},
              {"warnings", r.warnings}};

  const FlightFit& f = r.flight;
  Json flight{
      {"valid", f.valid},
      {"takeoff_time_s", f.takeoff_time_s},
      {"samples", f.samples},
      {"first_frame", f.first_index >= 0 && f.first_index < (int)n ? r.frame[f.first_index] : -1},
      {"last_frame", f.last_index >= 0 && f.last_index < (int)n ? r.frame[f.last_index] : -1},
      {"gravity_m_per_s2", kGravity_m_per_s2},
      {"fit",
       {{"takeoff_y_m", f.y0_m},
        {"takeoff_vy_m_per_s", f.vy0_m_per_s},
        {"takeoff_x_m", f.x0_m},
        {"takeoff_vx_m_per_s", f.vx0_m_per_s},
        {"apex_height_m", f.apex_height_m},
        {"apex_time_s", f.apex_time_s},
        {"rms_residual_m", f.rms_residual_m}}},
      {"criterion",
       {{"description", "h = v^2 / 2g + y of the smoothed CG at take-off (thesis eq. 2.5.1)"},
        {"takeoff_y_m", f.criterion_y_m},
        {"takeoff_vy_m_per_s", f.criterion_vy_m_per_s},
        {"height_m", f.criterion_height_m}}},
      {"criterion_minus_apex_m", f.difference_m}};

  Json masses = Json::object();
  for (int b = 0; b < kBodySegmentCount; ++b) {
    const std::string s(BodySegmentName(static_cast<BodySegment>(b)));
    Json m{{"used_kg", r.masses_used_kg[b]}};
    if (r.segment_masses.valid) {
      m["table_kg"] = r.segment_masses.table_kg[b];
      m["estimated_kg"] = r.segment_masses.estimated_kg[b];
      m["bounds_kg"] = {r.segment_masses.lower_kg[b], r.segment_masses.upper_kg[b]};
      m["at_bound"] = r.segment_masses.at_bound[b];
    }
    masses[s] = m;
  }
  Json params{
      {"anthropometric_table", r.anthropometric_table},
      {"facing", r.facing_sign > 0 ? "positive_x" : "negative_x"},
      {"smoothing_cutoff_hz",
       {{"min", r.cutoff_min_hz}, {"median", r.cutoff_median_hz}, {"max", r.cutoff_max_hz}}},
      {"segment_masses", masses},
      {"segment_mass_estimate",
       {{"valid", r.segment_masses.valid},
        {"message", r.segment_masses.message},
        {"samples", r.segment_masses.samples},
        {"rms_free_fall_misfit_table_m", r.segment_masses.rms_table_m},
        {"rms_free_fall_misfit_estimated_m", r.segment_masses.rms_estimated_m}}},
      {"board_estimate",
       {{"valid", r.board.valid},
        {"message", r.board.message},
        {"samples", r.board.samples},
        {"stiffness_n_per_m", r.board.stiffness_n_per_m},
        {"effective_mass_kg", r.board.effective_mass_kg},
        {"rms_force_residual_n", r.board.rms_force_residual_n}}}};

  // Everything is computed before anything is written.
  EnsureDirectory(dir);
  WriteFileAtomically(dir / "kinematics.csv", kin.text());
  WriteFileAtomically(dir / "movement_patterns.csv", mp_text);
  WriteFileAtomically(dir / "events.json", Dump(events));
  WriteFileAtomically(dir / "flight.json", Dump(flight));
  WriteFileAtomically(dir / "parameters.json", Dump(params));
  WriteFileAtomically(dir / "run.yaml",
                      "# effective configuration of this run (defaults included)\n# input: " +
                          r.source + "\n" + effective_config_yaml);
}

}  // namespace divelab::kinematics
