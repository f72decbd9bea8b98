#include "kinematics/options.h"

#include <fmt/format.h>

#include "core/error.h"

namespace divelab::kinematics {
namespace {

// A calendar date as YYYY-MM-DD (month 1..12, day 1..31): what a coach's
// spreadsheet and ISO 8601 agree on.
bool IsIsoDate(const std::string& s) {
  if (s.size() != 10 || s[4] != '-' || s[7] != '-') return false;
  for (size_t i : {0, 1, 2, 3, 5, 6, 8, 9})
    if (s[i] < '0' || s[i] > '9') return false;
  const int month = std::stoi(s.substr(5, 2)), day = std::stoi(s.substr(8, 2));
  return month >= 1 && month <= 12 && day >= 1 && day <= 31;
}

}  // namespace

void AthleteOptions::Check() const {
  if (!(body_mass_kg >= 15 && body_mass_kg <= 200)) {
    throw Error(fmt::format("must be between 15 and 200 kg, got {}", body_mass_kg),
                {.key = "athlete.body_mass_kg"});
  }
  if (!(height_m == 0 || (height_m >= 1.0 && height_m <= 2.5))) {
    throw Error(fmt::format("must be 0 (unknown) or between 1.0 and 2.5 m, got {}", height_m),
                {.key = "athlete.height_m"});
  }
}

void EntryOptions::Check() const {
  if (!std::isnan(board_height_above_water_m) &&
      !(board_height_above_water_m >= 0.2 && board_height_above_water_m <= 10.5)) {
    throw Error(fmt::format("must be in [0.2, 10.5] m (springboards are 1 or 3 m; platforms up "
                            "to 10 m), got {}",
                            board_height_above_water_m),
                {.key = "board.height_above_water_m"});
  }
}

void KinematicsOptions::Check() const {
  athlete.Check();
  anthropometrics.Check();
  input.Check();
  smoothing.Check();
  body_model.Check();
  phases.Check();
  flight.Check();
  estimation.Check();
  rotation.Check();
  entry.Check();
}

KinematicsOptions ReadKinematicsOptions(const ConfigSection& root) {
  KinematicsOptions o;
  const ConfigSection athlete = root.Section("athlete");
  o.athlete.name = athlete.GetString("name", "");
  if (o.athlete.name.size() > 200 || o.athlete.name.find_first_of("\n\r") != std::string::npos)
    throw ConfigError("must be one line of at most 200 characters", {.key = athlete.Path("name")});
  o.athlete.body_mass_kg = athlete.GetDouble("body_mass_kg", o.athlete.body_mass_kg);
  o.athlete.height_m = athlete.GetDouble("height_m", o.athlete.height_m);
  o.athlete.sex =
      athlete.GetEnum("sex", o.athlete.sex, {{Sex::kMale, "male"}, {Sex::kFemale, "female"}});
  o.athlete.facing = athlete.GetEnum("facing", o.athlete.facing,
                                     {{Facing::kAuto, "auto"},
                                      {Facing::kPositiveX, "positive_x"},
                                      {Facing::kNegativeX, "negative_x"}});

  const ConfigSection anthro = root.Section("anthropometrics");
  o.anthropometrics.table = anthro.GetEnum(
      "table", o.anthropometrics.table,
      {{AnthropometricTable::kDempster, "dempster"}, {AnthropometricTable::kDeLeva, "de_leva"}});
  o.anthropometrics.hand_knuckle_fraction =
      anthro.GetDouble("hand_knuckle_fraction", o.anthropometrics.hand_knuckle_fraction);

  const ConfigSection input = root.Section("input");
  o.input.min_confidence = input.GetDouble("min_confidence", o.input.min_confidence);
  o.input.max_gap_s = input.GetDouble("max_gap_s", o.input.max_gap_s);
  o.input.silhouette_window_s = input.GetDouble("silhouette_window_s", o.input.silhouette_window_s);
  o.input.near_side = input.GetEnum(
      "near_side", o.input.near_side,
      {{NearSide::kAuto, "auto"}, {NearSide::kRight, "right"}, {NearSide::kLeft, "left"}});
  o.input.far_side =
      input.GetEnum("far_side", o.input.far_side,
                    {{FarSidePolicy::kSubstitute, "substitute"}, {FarSidePolicy::kError, "error"}});
  o.input.reject_outliers = input.GetBool("reject_outliers", o.input.reject_outliers);
  o.input.max_segment_stretch = input.GetDouble("max_segment_stretch", o.input.max_segment_stretch);
  o.input.min_segment_fraction =
      input.GetDouble("min_segment_fraction", o.input.min_segment_fraction);
  o.input.max_jump_m = input.GetDouble("max_jump_m", o.input.max_jump_m);
  o.input.max_landmark_acceleration_m_per_s2 = input.GetDouble(
      "max_landmark_acceleration_m_per_s2", o.input.max_landmark_acceleration_m_per_s2);
  o.input.min_leg_drop_fraction =
      input.GetDouble("min_leg_drop_fraction", o.input.min_leg_drop_fraction);
  o.input.max_flight_pose_jump_deg =
      input.GetDouble("max_flight_pose_jump_deg", o.input.max_flight_pose_jump_deg);
  o.input.min_landmarks_for_pose =
      input.GetInt("min_landmarks_for_pose", o.input.min_landmarks_for_pose);

  const ConfigSection smoothing = root.Section("smoothing");
  o.landmark_smoothing = smoothing.GetEnum("method", o.landmark_smoothing,
                                           {{LandmarkSmoothing::kAuto, "auto"},
                                            {LandmarkSmoothing::kModel, "model"},
                                            {LandmarkSmoothing::kSpline, "spline"},
                                            {LandmarkSmoothing::kButterworth, "butterworth"}});
  o.smoothing.method = o.landmark_smoothing == LandmarkSmoothing::kButterworth
                           ? SmoothingMethod::kButterworth
                           : SmoothingMethod::kSpline;
  {
    const ConfigSection m = smoothing.Section("model");
    BodyModelOptions& b = o.body_model;
    b.loss_scale_m = m.GetDouble("loss_scale_m", b.loss_scale_m);
    b.cutoff_candidates_hz = m.GetDoubleList("cutoff_candidates_hz", b.cutoff_candidates_hz);
    b.cv_block_frames = m.GetInt("cv_block_frames", b.cv_block_frames);
    b.cv_folds = m.GetInt("cv_folds", b.cv_folds);
    b.jackknife_groups = m.GetInt("jackknife_groups", b.jackknife_groups);
    b.length_prior_sd_fraction =
        m.GetDouble("length_prior_sd_fraction", b.length_prior_sd_fraction);
    b.hip_min_deg = m.GetDouble("hip_min_deg", b.hip_min_deg);
    b.hip_max_deg = m.GetDouble("hip_max_deg", b.hip_max_deg);
    b.knee_min_deg = m.GetDouble("knee_min_deg", b.knee_min_deg);
    b.knee_max_deg = m.GetDouble("knee_max_deg", b.knee_max_deg);
    b.ankle_min_deg = m.GetDouble("ankle_min_deg", b.ankle_min_deg);
    b.ankle_max_deg = m.GetDouble("ankle_max_deg", b.ankle_max_deg);
    b.elbow_min_deg = m.GetDouble("elbow_min_deg", b.elbow_min_deg);
    b.elbow_max_deg = m.GetDouble("elbow_max_deg", b.elbow_max_deg);
    b.joint_range_sd_deg = m.GetDouble("joint_range_sd_deg", b.joint_range_sd_deg);
    b.side_difference_sd_deg = m.GetDouble("side_difference_sd_deg", b.side_difference_sd_deg);
    b.flight_acceleration_sd_m_per_s2 =
        m.GetDouble("flight_acceleration_sd_m_per_s2", b.flight_acceleration_sd_m_per_s2);
    b.contact_toe_sd_m = m.GetDouble("contact_toe_sd_m", b.contact_toe_sd_m);
    b.contact_force_sd_m_per_s2 =
        m.GetDouble("contact_force_sd_m_per_s2", b.contact_force_sd_m_per_s2);
    b.contact_board_sd_fraction =
        m.GetDouble("contact_board_sd_fraction", b.contact_board_sd_fraction);
    b.flight_angular_momentum_rate_sd =
        m.GetDouble("flight_angular_momentum_rate_sd", b.flight_angular_momentum_rate_sd);
    b.cg_systematic_sd_m = m.GetDouble("cg_systematic_sd_m", b.cg_systematic_sd_m);
    b.max_iterations = m.GetInt("max_iterations", b.max_iterations);
    b.threads = m.GetInt("threads", b.threads);
  }
  const ConfigSection spline = smoothing.Section("spline");
  o.smoothing.spline.criterion =
      spline.GetEnum("criterion", o.smoothing.spline.criterion,
                     {{SplineCriterion::kGcv, "gcv"},
                      {SplineCriterion::kKnownVariance, "known_variance"},
                      {SplineCriterion::kFixed, "fixed"}});
  o.smoothing.spline.noise_sd_m = spline.GetDouble("noise_sd_m", o.smoothing.spline.noise_sd_m);
  o.smoothing.spline.fixed_cutoff_hz =
      spline.GetDouble("fixed_cutoff_hz", o.smoothing.spline.fixed_cutoff_hz);
  o.smoothing.spline.lambda_s5 = spline.GetDouble("lambda_s5", o.smoothing.spline.lambda_s5);
  o.smoothing.spline.min_cutoff_fraction =
      spline.GetDouble("min_cutoff_fraction", o.smoothing.spline.min_cutoff_fraction);
  o.smoothing.spline.max_cutoff_fraction =
      spline.GetDouble("max_cutoff_fraction", o.smoothing.spline.max_cutoff_fraction);
  const ConfigSection bw = smoothing.Section("butterworth");
  o.smoothing.butterworth.residual_analysis = bw.GetEnum(
      "cutoff", o.smoothing.butterworth.residual_analysis, {{true, "residual"}, {false, "fixed"}});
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
  o.phases.min_board_depression_m =
      phases.GetDouble("min_board_depression_m", o.phases.min_board_depression_m);
  o.phases.board_rest_tolerance_m =
      phases.GetDouble("board_rest_tolerance_m", o.phases.board_rest_tolerance_m);
  o.phases.board_takeoff_lift_m =
      phases.GetDouble("board_takeoff_lift_m", o.phases.board_takeoff_lift_m);
  o.phases.max_toe_beyond_tip_m =
      phases.GetDouble("max_toe_beyond_tip_m", o.phases.max_toe_beyond_tip_m);
  o.phases.max_board_depression_m =
      phases.GetDouble("max_board_depression_m", o.phases.max_board_depression_m);
  o.phases.approach = phases.GetEnum("approach", o.phases.approach,
                                     {{Approach::kAuto, "auto"},
                                      {Approach::kHurdle, "hurdle"},
                                      {Approach::kStanding, "standing"}});

  const ConfigSection flight = root.Section("flight");
  o.flight.min_frames = flight.GetInt("min_frames", o.flight.min_frames);
  o.flight.skip_frames = flight.GetInt("skip_frames", o.flight.skip_frames);
  o.flight.min_cg_confidence = flight.GetDouble("min_cg_confidence", o.flight.min_cg_confidence);
  o.flight.robust_cutoff_sd = flight.GetDouble("robust_cutoff_sd", o.flight.robust_cutoff_sd);
  o.flight.pin_takeoff = flight.GetBool("pin_takeoff", o.flight.pin_takeoff);
  o.flight.max_entry_prediction_s =
      flight.GetDouble("max_entry_prediction_s", o.flight.max_entry_prediction_s);
  o.flight.cg_systematic_sd_m = flight.GetDouble("cg_systematic_sd_m", o.flight.cg_systematic_sd_m);

  const ConfigSection est = root.Section("estimation");
  o.estimation.segment_masses = est.GetBool("segment_masses", o.estimation.segment_masses);
  o.estimation.mass_bound_fraction =
      est.GetDouble("mass_bound_fraction", o.estimation.mass_bound_fraction);
  o.estimation.use_horizontal = est.GetBool("use_horizontal", o.estimation.use_horizontal);
  o.estimation.apply_segment_masses =
      est.GetBool("apply_segment_masses", o.estimation.apply_segment_masses);
  o.estimation.board = est.GetBool("board", o.estimation.board);
  o.estimation.board_edge_frames = est.GetInt("board_edge_frames", o.estimation.board_edge_frames);
  o.estimation.board_mismatch_fraction =
      est.GetDouble("board_mismatch_fraction", o.estimation.board_mismatch_fraction);

  o.rotation.inertia =
      root.Section("rotation")
          .GetEnum("inertia", o.rotation.inertia,
                   {{InertiaModel::kTable, "table"}, {InertiaModel::kRods, "rods"}});
  o.rotation.inertia_sd_fraction =
      root.Section("rotation").GetDouble("inertia_sd_fraction", o.rotation.inertia_sd_fraction);
  // The board section belongs to the simulator; the kinematics needs only the
  // height above the water (one key, one reader: the pipeline's).
  const ConfigSection board = root.Section("board");
  const double height = board.GetDouble("height_above_water_m", 0.0);
  o.entry.board_height_above_water_m = height == 0.0 ? kNaN : height;
  const ConfigSection dive = root.Section("dive");
  const std::string code = dive.GetString("code", "");
  if (!code.empty()) o.dive = ParseDiveCode(code, dive.Path("code"));
  o.phases.surface =
      dive.GetEnum("surface", o.phases.surface,
                   {{Surface::kSpringboard, "springboard"}, {Surface::kFloor, "floor"}});
  // A floor has no water under it: the flight ends in the landing.
  if (o.phases.surface == Surface::kFloor) o.entry.board_height_above_water_m = kNaN;
  o.dive_date = dive.GetString("date", "");
  if (!o.dive_date.empty() && !IsIsoDate(o.dive_date))
    throw ConfigError("must be a date as YYYY-MM-DD, got '" + o.dive_date + "'",
                      {.key = dive.Path("date")});
  o.Check();
  return o;
}

}  // namespace divelab::kinematics
