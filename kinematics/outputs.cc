// The kinematics stage's files: written by WriteKinematicsOutputs, read back
// by ReadKinematicsOutputs (a resumed analysis, `divelab simulate DIR`).
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/dive_summary.h"
#include "core/error.h"
#include "core/input_file.h"
#include "core/numeric.h"
#include "core/run_yaml.h"
#include "kinematics/kinematics.h"

namespace divelab::kinematics {
namespace {

using Json = nlohmann::ordered_json;

// JSON has no NaN: an unknown number is written as null.
Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// flight.json's `jump`: one list of its numbers for the writer and the reader.
constexpr std::array<std::pair<const char*, double FloorJump::*>, 12> kJumpFields = {{
    {"takeoff_sd_s", &FloorJump::takeoff_sd_s},
    {"landing_sd_s", &FloorJump::landing_sd_s},
    {"flight_time_s", &FloorJump::flight_time_s},
    {"flight_time_sd_s", &FloorJump::flight_time_sd_s},
    {"rise_m", &FloorJump::rise_m},
    {"rise_sd_m", &FloorJump::rise_sd_m},
    {"flight_time_rise_m", &FloorJump::flight_time_rise_m},
    {"flight_time_rise_sd_m", &FloorJump::flight_time_rise_sd_m},
    {"landing_offset_m", &FloorJump::landing_offset_m},
    {"landing_offset_sd_m", &FloorJump::landing_offset_sd_m},
    {"corrected_flight_time_rise_m", &FloorJump::corrected_flight_time_rise_m},
    {"corrected_flight_time_rise_sd_m", &FloorJump::corrected_flight_time_rise_sd_m},
}};

Json EventJson(const Event& e) {
  return Json{{"time_s", Number(e.time_s)}, {"frame", e.frame}, {"observed", e.observed}};
}

std::string Dump(const Json& j) { return j.dump(2) + "\n"; }

const char* const kSegmentRateSuffix = "_rate_deg_per_s";

}  // namespace

void WriteKinematicsOutputs(const std::filesystem::path& dir, const Kinematics& r,
                            const std::string& effective_config_yaml) {
  const size_t n = r.time_s.size();
  // kinematics.csv
  std::vector<std::string> header = {"frame", "time_s", "phase", "pose"};
  for (int b = 0; b < kBodySegmentCount; ++b) {
    const std::string s(BodySegmentName(static_cast<BodySegment>(b)));
    header.push_back(s + "_y_m");
    header.push_back(s + "_vy_m_per_s");
    header.push_back(s + "_ay_m_per_s2");
  }
  for (const char* c :
       {"cg_x_m", "cg_y_m", "cg_vx_m_per_s", "cg_vy_m_per_s", "cg_ax_m_per_s2", "cg_ay_m_per_s2",
        "cg_confidence", "toe_y_m", "toe_vy_m_per_s", "toe_ay_m_per_s2"}) {
    header.push_back(c);
  }
  for (const auto& a : r.angles.names) header.push_back(a);
  for (int p = 0; p < kMovementPatternCount; ++p) {
    header.push_back(std::string(MovementPatternName(static_cast<MovementPattern>(p))) +
                     "_rel_ay_m_per_s2");
  }
  const bool rotation = r.rotation.somersault_deg.size() == n;
  if (rotation) {
    for (const char* c :
         {"somersault_deg", "somersault_rate_deg_per_s", "angular_momentum_kg_m2_per_s"}) {
      header.push_back(c);
    }
  }
  const bool board = !r.board_tip_y_m.empty();
  if (board) header.push_back("board_tip_y_m");
  CsvWriter kin(header);
  for (size_t k = 0; k < n; ++k) {
    std::vector<std::string> c = {std::to_string(r.frame[k]), FormatNumber(r.time_s[k]),
                                  PhaseAt(r.phases, static_cast<int>(k)),
                                  !r.cg_from_silhouette.empty() && r.cg_from_silhouette[k]
                                      ? "silhouette"
                                  : !r.pose_lost.empty() && r.pose_lost[k] ? "lost"
                                                                           : "seen"};
    for (int b = 0; b < kBodySegmentCount; ++b) {
      c.push_back(FormatNumber(r.segments[b].y_m[k]));
      c.push_back(FormatNumber(r.segments[b].vy_m_per_s[k]));
      c.push_back(FormatNumber(r.segments[b].ay_m_per_s2[k]));
    }
    for (double v :
         {r.cg_x_m[k], r.cg_y.y_m[k], r.cg_vx_m_per_s[k], r.cg_y.vy_m_per_s[k], r.cg_ax_m_per_s2[k],
          r.cg_y.ay_m_per_s2[k], r.cg_confidence.empty() ? 1.0 : r.cg_confidence[k], r.toe_y.y_m[k],
          r.toe_y.vy_m_per_s[k], r.toe_y.ay_m_per_s2[k]}) {
      c.push_back(FormatNumber(v));
    }
    for (const auto& a : r.angles.values) c.push_back(FormatNumber(a[k]));
    for (const auto& p : r.movement_patterns) c.push_back(FormatNumber(p[k]));
    if (rotation) {
      c.push_back(FormatNumber(r.rotation.somersault_deg[k]));
      c.push_back(FormatNumber(r.rotation.somersault_rate_deg_per_s[k]));
      c.push_back(FormatNumber(r.rotation.angular_momentum_kg_m2_per_s[k]));
    }
    if (board) c.push_back(FormatNumber(r.board_tip_y_m[k]));
    kin.AddCells(c);
  }

  // landmarks_smoothed.csv: the smoothed positions every later stage measures on.
  std::vector<std::string> lm_header = {"frame", "time_s"};
  for (int l = 0; l < kLandmarkCount; ++l) {
    const std::string base(LandmarkName(static_cast<Landmark>(l)));
    lm_header.push_back(base + "_x_m");
    lm_header.push_back(base + "_y_m");
  }
  CsvWriter lm(lm_header);
  const bool smoothed = r.landmark_x_m[0].size() == n;
  for (size_t k = 0; smoothed && k < n; ++k) {
    std::vector<double> row = {static_cast<double>(r.frame[k]), r.time_s[k]};
    for (int l = 0; l < kLandmarkCount; ++l) {
      row.push_back(r.landmark_x_m[l][k]);
      row.push_back(r.landmark_y_m[l][k]);
    }
    lm.AddRow(row);
  }

  // rotation.csv: every segment's angular velocity.
  std::vector<std::string> rot_header = {"frame", "time_s"};
  for (int s = 0; s < kSegmentCount; ++s)
    rot_header.push_back(std::string(SegmentName(static_cast<Segment>(s))) + kSegmentRateSuffix);
  rot_header.push_back("inertia_about_cg_kg_m2");
  CsvWriter rot(rot_header);
  for (size_t k = 0; rotation && k < n; ++k) {
    std::vector<double> row = {static_cast<double>(r.frame[k]), r.time_s[k]};
    for (int s = 0; s < kSegmentCount; ++s) row.push_back(r.rotation.segment_rate_deg_per_s[s][k]);
    row.push_back(r.rotation.inertia_kg_m2[k]);
    rot.AddRow(row);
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
  // movement_patterns_jackknife.csv: the body model's jackknife refits' patterns.
  std::string jk_text;
  if (!r.movement_pattern_jackknife.empty()) {
    std::vector<std::string> header = {"frame", "time_s"};
    for (size_t g = 0; g < r.movement_pattern_jackknife.size(); ++g)
      for (int p = 0; p < kMovementPatternCount; ++p)
        header.push_back(fmt::format("{}_g{}_m_per_s2",
                                     MovementPatternName(static_cast<MovementPattern>(p)), g + 1));
    CsvWriter jk(header);
    for (size_t k = 0; k < n; ++k) {
      std::vector<std::string> c = {std::to_string(r.frame[k]), FormatNumber(r.time_s[k])};
      for (const auto& patterns : r.movement_pattern_jackknife)
        for (const auto& p : patterns) c.push_back(FormatNumber(p[k]));
      jk.AddCells(c);
    }
    jk_text =
        "# the movement patterns of the body model refitted without each group of blocks "
        "(smoothing.model.jackknife_groups)\n" +
        jk.text();
  }
  std::string mp_text = "# relative accelerations between adjacent segments (thesis appendix F)\n";
  mp_text += "# segment masses used (kg):";
  for (int b = 0; b < kBodySegmentCount; ++b) {
    mp_text += fmt::format(" {}={:.4f}", BodySegmentName(static_cast<BodySegment>(b)),
                           r.masses_used_kg[b]);
  }
  mp_text += "\n" + mp.text();

  const DivePhases& ph = r.phases;
  const Event& start = ph.contact_start();
  Json events{{"method", ph.method},
              {"approach", ApproachName(ph.approach)},
              {"hurdle_start", EventJson(ph.hurdle_start)},
              {"touchdown", EventJson(ph.touchdown)},
              {"press_start", EventJson(ph.press_start)},
              {"max_depression", EventJson(ph.max_depression)},
              {"takeoff", EventJson(ph.takeoff)},
              {"flight_end", EventJson(ph.flight_end)},
              {"entry", EventJson(ph.entry)},
              {"entry_predicted", ph.entry_predicted},
              {"landing", EventJson(ph.landing)},
              {"hurdle_flight_s", ph.approach == Approach::kHurdle
                                      ? Number(ph.touchdown.time_s - ph.hurdle_start.time_s)
                                      : Json(nullptr)},
              {"board_contact_s", ph.takeoff.time_s - start.time_s},
              {"depression_s", ph.max_depression.time_s - start.time_s},
              {"recoil_s", ph.takeoff.time_s - ph.max_depression.time_s},
              {"warnings", r.warnings}};
  if (r.dive) {
    events["dive"] = {{"code", r.dive->code}, {"name", r.dive->Name()}};
  }

  const FlightFit& f = r.flight;
  Json flight{
      {"valid", f.valid},
      {"takeoff_time_s", f.takeoff_time_s},
      {"samples", f.samples},
      {"candidate_samples", f.candidate_samples},
      {"skipped_samples", f.skipped_samples},
      {"rejected_samples", f.rejected_samples},
      {"first_frame", f.first_index >= 0 && f.first_index < (int)n ? r.frame[f.first_index] : -1},
      {"last_frame", f.last_index >= 0 && f.last_index < (int)n ? r.frame[f.last_index] : -1},
      {"gravity_m_per_s2", kGravity_m_per_s2},
      {"fit",
       {{"takeoff_y_m", f.y0_m},
        {"takeoff_y_m_sd", f.y0_sd_m},
        {"takeoff_vy_m_per_s", f.vy0_m_per_s},
        {"takeoff_vy_m_per_s_sd", f.vy0_sd_m_per_s},
        {"takeoff_x_m", f.x0_m},
        {"takeoff_x_m_sd", f.x0_sd_m},
        {"takeoff_vx_m_per_s", f.vx0_m_per_s},
        {"takeoff_vx_m_per_s_sd", f.vx0_sd_m_per_s},
        {"apex_height_m", f.apex_height_m},
        {"apex_height_m_sd", f.apex_height_sd_m},
        {"apex_time_s", f.apex_time_s},
        {"rms_residual_m", f.rms_residual_m},
        {"residual_correlation_inflation", f.correlation_inflation},
        {"fitted_gravity_m_per_s2", f.fitted_gravity_m_per_s2},
        {"fitted_gravity_m_per_s2_sd", f.fitted_gravity_sd_m_per_s2}}},
      {"criterion",
       {{"description", "h = v^2 / 2g + y of the smoothed CG at take-off (thesis eq. 2.5.1)"},
        {"takeoff_y_m", f.criterion_y_m},
        {"takeoff_vy_m_per_s", f.criterion_vy_m_per_s},
        {"height_m", f.criterion_height_m}}},
      {"criterion_minus_apex_m", f.difference_m},
      {"hurdle",
       {{"valid", r.hurdle.valid},
        {"samples", r.hurdle.samples},
        {"touchdown_y_m", r.hurdle.y0_m},
        {"touchdown_vy_m_per_s", r.hurdle.vy0_m_per_s},
        {"touchdown_vy_m_per_s_sd", r.hurdle.vy0_sd_m_per_s},
        {"touchdown_vx_m_per_s", r.hurdle.vx0_m_per_s},
        {"residual_correlation_inflation", r.hurdle.correlation_inflation},
        {"apex_height_m", r.hurdle.apex_height_m},
        {"apex_height_m_sd", r.hurdle.apex_height_sd_m}}},
      {"aerial_position",
       {{"name", r.aerial.name},
        {"min_hip_deg", Number(r.aerial.min_hip_deg)},
        {"knee_at_min_hip_deg", Number(r.aerial.knee_at_min_hip_deg)},
        {"min_knee_deg", Number(r.aerial.min_knee_deg)},
        {"samples", r.aerial.samples}}},
      {"entry",
       {{"valid", r.entry.valid},
        {"predicted", r.entry.predicted},
        {"time_s", Number(r.entry.valid ? r.entry.time_s : kNaN)},
        {"distance_m", Number(r.entry.valid ? r.entry.distance_m : kNaN)},
        {"distance_sd_m", Number(r.entry.valid ? r.entry.distance_sd_m : kNaN)},
        {"point", r.entry.point},
        {"water_y_m", Number(r.entry.valid ? r.entry.water_y_m : kNaN)},
        {"body_angle_deg", Number(r.entry.valid ? r.entry.body_angle_deg : kNaN)},
        {"cg_vx_m_per_s", Number(r.entry.valid ? r.entry.cg_vx_m_per_s : kNaN)},
        {"cg_vy_m_per_s", Number(r.entry.valid ? r.entry.cg_vy_m_per_s : kNaN)}}}};
  if (r.jump.valid) {
    Json jump = Json::object();
    for (const auto& [key, field] : kJumpFields) jump[key] = r.jump.*field;
    jump["agree"] = r.jump.agree;
    flight["jump"] = jump;
  }

  const RotationResult& ro = r.rotation;
  Json rotation_json{
      {"convention",
       "clockwise positive in the plane with x toward the water: the top of the body turning "
       "toward the water (forward and back somersaults) is positive"},
      {"inertia_model", ro.inertia_model},
      {"flight_samples", ro.flight_samples},
      {"takeoff_angular_momentum_kg_m2_per_s", ro.takeoff_kg_m2_per_s},
      {"flight_angular_momentum_mean_kg_m2_per_s", ro.flight_mean_kg_m2_per_s},
      {"flight_angular_momentum_sd_kg_m2_per_s", ro.flight_sd_kg_m2_per_s},
      {"flight_angular_momentum_spread", ro.flight_spread},
      {"flight_angular_momentum_max_deviation", ro.flight_max_deviation},
      {"angular_momentum_kg_m2_per_s", ro.flight_median_kg_m2_per_s},
      {"angular_momentum_kg_m2_per_s_sd", JsonNumber(ro.median_sd_kg_m2_per_s)},
      {"flight_angular_momentum_robust_sd_kg_m2_per_s", ro.flight_robust_sd_kg_m2_per_s},
      {"flight_angular_momentum_robust_spread", ro.flight_robust_spread},
      {"flight_rotation_deg", ro.flight_rotation_deg},
      {"mean_flight_rate_deg_per_s", ro.mean_flight_rate_deg_per_s},
      {"proportion_inertia_ratio", JsonNumber(ro.proportion_inertia_ratio)}};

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
  Json substituted = Json::object(), outliers = Json::object();
  for (int l = 0; l < kLandmarkCount; ++l) {
    const std::string name(LandmarkName(static_cast<Landmark>(l)));
    if (r.substituted_samples[l] > 0) substituted[name] = r.substituted_samples[l];
    if (r.outlier_samples[l] > 0) outliers[name] = r.outlier_samples[l];
  }
  Json params{
      {"anthropometric_table", r.anthropometric_table},
      {"facing", r.facing_sign > 0 ? "positive_x" : "negative_x"},
      {"near_side", r.near_right ? "right" : "left"},
      {"landmarks",
       {{"lost_frames", r.lost_frames},
        {"silhouette_frames", r.silhouette_frames},
        {"silhouette_cg_sd_m", r.silhouette_cg_sd_m},
        {"silhouette_pose_cg_sd_m", r.silhouette_pose_sd_m},
        {"misread_leg_frames", r.misread_leg_frames},
        {"misread_flight_frames", r.misread_flight_frames},
        {"substituted_samples", substituted},
        {"outlier_samples", outliers}}},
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
        {"rms_force_residual_n", r.board.rms_force_residual_n},
        {"stiffness_sd_n_per_m", JsonNumber(r.board.stiffness_sd_n_per_m)},
        {"configured_stiffness_n_per_m", r.board.configured_stiffness_n_per_m},
        {"differs_from_configured", r.board.differs_from_configured},
        {"mismatch", r.board.mismatch}}}};

  if (r.body_model.fitted()) {
    const BodyModelFit& f = r.body_model;
    Json cv = Json::array();
    for (const auto& [cutoff, score] : f.cv_scores) {
      cv.push_back({{"cutoff_hz", cutoff}, {"held_out_loss_m2", JsonNumber(score)}});
    }
    static constexpr std::array<const char*, 8> kLengthNames = {
        "head", "trunk", "upper_arm", "forearm", "hand", "thigh", "shank", "foot"};
    Json lengths = Json::object();
    for (size_t i = 0; i < kLengthNames.size(); ++i)
      lengths[kLengthNames[i]] = f.segment_length_m[i];
    params["body_model"] = {
        {"converged", f.converged},    {"message", f.message},
        {"iterations", f.iterations},  {"cutoff_hz", f.cutoff_hz},
        {"cross_validation", cv},      {"rms_residual_m", JsonNumber(f.rms_residual_m)},
        {"segment_length_m", lengths}, {"shoulder_reading_rise_m", f.shoulder_reading_rise_m}};
    if (f.held_contact_force) {
      params["body_model"]["contact_board"] = {{"stiffness_n_per_m", f.board_stiffness_n_per_m},
                                               {"effective_mass_kg", f.board_effective_mass_kg}};
    }
    const ProportionCheck& pc = r.proportions;
    Json departure = Json::object();
    for (int s = 0; s < kSegmentCount; ++s)
      if (std::isfinite(pc.departure[static_cast<size_t>(s)]))
        departure[std::string(SegmentName(static_cast<Segment>(s)))] =
            pc.departure[static_cast<size_t>(s)];
    params["proportions"] = {{"stature_m", JsonNumber(pc.stature_m)},
                             {"departure_from_average", departure},
                             {"inertia_ratio", JsonNumber(pc.inertia_ratio)}};
  }

  // Everything is computed before anything is written.
  EnsureDirectory(dir);
  WriteFileAtomically(dir / "kinematics.csv", kin.text());
  WriteFileAtomically(dir / "landmarks_smoothed.csv", lm.text());
  WriteFileAtomically(dir / "rotation.csv", rot.text());
  WriteFileAtomically(dir / "movement_patterns.csv", mp_text);
  if (!jk_text.empty()) {
    WriteFileAtomically(dir / "movement_patterns_jackknife.csv", jk_text);
  } else {
    std::filesystem::remove(dir / "movement_patterns_jackknife.csv");
  }
  WriteFileAtomically(dir / "events.json", Dump(events));
  WriteFileAtomically(dir / "flight.json", Dump(flight));
  WriteFileAtomically(dir / "rotation.json", Dump(rotation_json));
  WriteFileAtomically(dir / "parameters.json", Dump(params));
  WriteRunYaml(dir, effective_config_yaml, r.source);
}

namespace {

class Reader {
 public:
  explicit Reader(const std::filesystem::path& dir) : dir_(dir) {}

  Json ReadJson(const char* name) {
    const auto path = dir_ / name;
    return LoadJson(path, "kinematics output file",
                    "give the output folder of `divelab kinematics` (or re-run that stage)");
  }

  std::vector<double> Column(const CsvTable& table, const std::string& name, bool allow_empty) {
    const auto c = table.Column(name);
    if (!c) {
      throw Error(fmt::format("missing column '{}'", name),
                  {.file = table.source, .line = table.header_line},
                  "re-run the kinematics stage to regenerate the folder");
    }
    std::vector<double> v;
    v.reserve(table.rows.size());
    for (size_t r = 0; r < table.rows.size(); ++r) {
      const auto x = ParseCsvNumber(table, r, *c);
      if (!x && !allow_empty) {
        throw Error("empty cell",
                    {.file = table.source, .line = table.line_numbers[r], .key = name});
      }
      v.push_back(x.value_or(kNaN));
    }
    return v;
  }

 private:
  std::filesystem::path dir_;
};

double Num(const Json& j) { return j.is_null() ? kNaN : j.get<double>(); }

Event ReadEvent(const Json& j) {
  Event e;
  e.time_s = Num(j.at("time_s"));
  e.frame = j.at("frame").get<long>();
  e.observed = j.at("observed").get<bool>();
  return e;
}

}  // namespace

Kinematics ReadKinematicsOutputs(const std::filesystem::path& dir) {
  Reader reader(dir);
  const CsvTable kin = ReadCsv(dir / "kinematics.csv");
  const CsvTable lm = ReadCsv(dir / "landmarks_smoothed.csv");
  const Json events = reader.ReadJson("events.json");
  const Json flight = reader.ReadJson("flight.json");
  const Json rotation = reader.ReadJson("rotation.json");
  const Json params = reader.ReadJson("parameters.json");
  Kinematics k;
  k.source = dir.string();
  k.time_s = reader.Column(kin, "time_s", false);
  const size_t n = k.time_s.size();
  for (double f : reader.Column(kin, "frame", false)) k.frame.push_back(static_cast<long>(f));
  if (lm.rows.size() != n) {
    throw Error(fmt::format("{} rows, but kinematics.csv has {}", lm.rows.size(), n),
                {.file = lm.source}, "re-run the kinematics stage");
  }
  for (int l = 0; l < kLandmarkCount; ++l) {
    const std::string base(LandmarkName(static_cast<Landmark>(l)));
    k.landmark_x_m[l] = reader.Column(lm, base + "_x_m", true);
    k.landmark_y_m[l] = reader.Column(lm, base + "_y_m", true);
  }
  for (int b = 0; b < kBodySegmentCount; ++b) {
    const std::string s(BodySegmentName(static_cast<BodySegment>(b)));
    k.segments[b].y_m = reader.Column(kin, s + "_y_m", true);
    k.segments[b].vy_m_per_s = reader.Column(kin, s + "_vy_m_per_s", true);
    k.segments[b].ay_m_per_s2 = reader.Column(kin, s + "_ay_m_per_s2", true);
  }
  k.cg_x_m = reader.Column(kin, "cg_x_m", true);
  k.cg_y.y_m = reader.Column(kin, "cg_y_m", true);
  k.cg_vx_m_per_s = reader.Column(kin, "cg_vx_m_per_s", true);
  k.cg_y.vy_m_per_s = reader.Column(kin, "cg_vy_m_per_s", true);
  k.cg_ax_m_per_s2 = reader.Column(kin, "cg_ax_m_per_s2", true);
  k.cg_y.ay_m_per_s2 = reader.Column(kin, "cg_ay_m_per_s2", true);
  k.cg_confidence = reader.Column(kin, "cg_confidence", true);
  k.toe_y.y_m = reader.Column(kin, "toe_y_m", true);
  k.toe_y.vy_m_per_s = reader.Column(kin, "toe_vy_m_per_s", true);
  k.toe_y.ay_m_per_s2 = reader.Column(kin, "toe_ay_m_per_s2", true);
  const auto pose_col = kin.Column("pose");
  if (pose_col) {
    for (size_t r = 0; r < n; ++r) {
      const std::string& pose = kin.rows[r][*pose_col];
      k.pose_lost.push_back(pose == "lost" || pose == "silhouette");
      k.cg_from_silhouette.push_back(pose == "silhouette");
    }
  } else {
    k.pose_lost.assign(n, 0);
    k.cg_from_silhouette.assign(n, 0);
  }
  // The angle columns: every header of the form *_deg that is not a rotation column.
  for (size_t c = 0; c < kin.header.size(); ++c) {
    const std::string& h = kin.header[c];
    if (h.ends_with("_deg") && h != "somersault_deg") {
      k.angles.names.push_back(h);
      k.angles.values.push_back(reader.Column(kin, h, true));
    }
  }
  for (int p = 0; p < kMovementPatternCount; ++p) {
    k.movement_patterns[p] = reader.Column(
        kin, std::string(MovementPatternName(static_cast<MovementPattern>(p))) + "_rel_ay_m_per_s2",
        true);
  }
  if (std::filesystem::exists(dir / "movement_patterns_jackknife.csv")) {
    const CsvTable jk = ReadCsv(dir / "movement_patterns_jackknife.csv");
    for (int g = 1; jk.Column(fmt::format("arm_swing_g{}_m_per_s2", g)); ++g) {
      auto& patterns = k.movement_pattern_jackknife.emplace_back();
      for (int p = 0; p < kMovementPatternCount; ++p)
        patterns[p] = reader.Column(
            jk,
            fmt::format("{}_g{}_m_per_s2", MovementPatternName(static_cast<MovementPattern>(p)), g),
            true);
    }
  }
  if (kin.Column("somersault_deg")) {
    k.rotation.somersault_deg = reader.Column(kin, "somersault_deg", true);
    k.rotation.somersault_rate_deg_per_s = reader.Column(kin, "somersault_rate_deg_per_s", true);
    k.rotation.angular_momentum_kg_m2_per_s =
        reader.Column(kin, "angular_momentum_kg_m2_per_s", true);
  }
  if (kin.Column("board_tip_y_m")) k.board_tip_y_m = reader.Column(kin, "board_tip_y_m", true);
  const auto phase_col = kin.Column("phase");
  try {
    DivePhases& ph = k.phases;
    ph.method = events.at("method").get<std::string>();
    const std::string approach = events.at("approach").get<std::string>();
    ph.approach = approach == "standing" ? Approach::kStanding : Approach::kHurdle;
    auto event = [&](const char* name) {
      Event e = ReadEvent(events.at(name));
      // The sample index: the frame's row.
      e.index = -1;
      for (size_t r = 0; r < n; ++r) {
        if (k.frame[r] == e.frame) {
          e.index = static_cast<int>(r);
          break;
        }
      }
      return e;
    };
    ph.hurdle_start = event("hurdle_start");
    ph.touchdown = event("touchdown");
    ph.press_start = event("press_start");
    ph.max_depression = event("max_depression");
    ph.takeoff = event("takeoff");
    ph.flight_end = event("flight_end");
    ph.entry = event("entry");
    ph.entry_predicted = events.at("entry_predicted").get<bool>();
    if (events.contains("landing")) ph.landing = event("landing");
    for (const auto& w : events.at("warnings")) k.warnings.push_back(w.get<std::string>());
    if (events.contains("dive"))
      k.dive = ParseDiveCode(events.at("dive").at("code").get<std::string>());
    (void)phase_col;

    FlightFit& f = k.flight;
    f.valid = flight.at("valid").get<bool>();
    f.takeoff_time_s = flight.at("takeoff_time_s").get<double>();
    f.samples = flight.at("samples").get<int>();
    f.candidate_samples = flight.at("candidate_samples").get<int>();
    f.skipped_samples = flight.at("skipped_samples").get<int>();
    f.rejected_samples = flight.at("rejected_samples").get<int>();
    const Json& fit = flight.at("fit");
    f.y0_m = fit.at("takeoff_y_m").get<double>();
    f.y0_sd_m = fit.at("takeoff_y_m_sd").get<double>();
    f.vy0_m_per_s = fit.at("takeoff_vy_m_per_s").get<double>();
    f.vy0_sd_m_per_s = fit.at("takeoff_vy_m_per_s_sd").get<double>();
    f.x0_m = fit.at("takeoff_x_m").get<double>();
    f.x0_sd_m = fit.at("takeoff_x_m_sd").get<double>();
    f.vx0_m_per_s = fit.at("takeoff_vx_m_per_s").get<double>();
    f.vx0_sd_m_per_s = fit.at("takeoff_vx_m_per_s_sd").get<double>();
    f.apex_height_m = fit.at("apex_height_m").get<double>();
    f.apex_height_sd_m = fit.at("apex_height_m_sd").get<double>();
    f.apex_time_s = fit.at("apex_time_s").get<double>();
    f.rms_residual_m = fit.at("rms_residual_m").get<double>();
    f.correlation_inflation = fit.value("residual_correlation_inflation", 1.0);
    f.fitted_gravity_m_per_s2 = fit.at("fitted_gravity_m_per_s2").get<double>();
    f.fitted_gravity_sd_m_per_s2 = fit.at("fitted_gravity_m_per_s2_sd").get<double>();
    const Json& crit = flight.at("criterion");
    f.criterion_y_m = crit.at("takeoff_y_m").get<double>();
    f.criterion_vy_m_per_s = crit.at("takeoff_vy_m_per_s").get<double>();
    f.criterion_height_m = crit.at("height_m").get<double>();
    f.difference_m = flight.at("criterion_minus_apex_m").get<double>();
    const Json& hurdle = flight.at("hurdle");
    k.hurdle.valid = hurdle.at("valid").get<bool>();
    k.hurdle.samples = hurdle.at("samples").get<int>();
    k.hurdle.y0_m = hurdle.at("touchdown_y_m").get<double>();
    k.hurdle.vy0_m_per_s = hurdle.at("touchdown_vy_m_per_s").get<double>();
    k.hurdle.vy0_sd_m_per_s = hurdle.at("touchdown_vy_m_per_s_sd").get<double>();
    k.hurdle.vx0_m_per_s = hurdle.at("touchdown_vx_m_per_s").get<double>();
    k.hurdle.correlation_inflation = hurdle.value("residual_correlation_inflation", 1.0);
    k.hurdle.apex_height_m = hurdle.at("apex_height_m").get<double>();
    k.hurdle.apex_height_sd_m = hurdle.at("apex_height_m_sd").get<double>();
    k.hurdle.takeoff_time_s = k.phases.touchdown.time_s;
    const Json& aerial = flight.at("aerial_position");
    k.aerial.name = aerial.at("name").get<std::string>();
    k.aerial.min_hip_deg = Num(aerial.at("min_hip_deg"));
    k.aerial.knee_at_min_hip_deg = Num(aerial.at("knee_at_min_hip_deg"));
    k.aerial.min_knee_deg = Num(aerial.at("min_knee_deg"));
    k.aerial.samples = aerial.at("samples").get<int>();
    const Json& entry = flight.at("entry");
    k.entry.valid = entry.at("valid").get<bool>();
    k.entry.predicted = entry.at("predicted").get<bool>();
    k.entry.time_s = Num(entry.at("time_s"));
    k.entry.distance_m = Num(entry.at("distance_m"));
    k.entry.distance_sd_m = Num(entry.at("distance_sd_m"));
    k.entry.point = entry.at("point").get<std::string>();
    k.entry.water_y_m = Num(entry.at("water_y_m"));
    k.entry.body_angle_deg = Num(entry.at("body_angle_deg"));
    k.entry.body_unknown = k.entry.predicted && !std::isfinite(k.entry.distance_m);
    k.entry.cg_vx_m_per_s = Num(entry.at("cg_vx_m_per_s"));
    k.entry.cg_vy_m_per_s = Num(entry.at("cg_vy_m_per_s"));
    if (flight.contains("jump")) {
      const Json& jj = flight.at("jump");
      FloorJump& j = k.jump;
      j.valid = true;
      for (const auto& [key, field] : kJumpFields) j.*field = Num(jj.at(key));
      j.agree = jj.at("agree").get<bool>();
    }

    RotationResult& ro = k.rotation;
    ro.inertia_model = rotation.at("inertia_model").get<std::string>();
    ro.flight_samples = rotation.at("flight_samples").get<int>();
    ro.takeoff_kg_m2_per_s = rotation.at("takeoff_angular_momentum_kg_m2_per_s").get<double>();
    ro.flight_mean_kg_m2_per_s =
        rotation.at("flight_angular_momentum_mean_kg_m2_per_s").get<double>();
    ro.flight_sd_kg_m2_per_s = rotation.at("flight_angular_momentum_sd_kg_m2_per_s").get<double>();
    ro.flight_spread = rotation.at("flight_angular_momentum_spread").get<double>();
    ro.flight_max_deviation = rotation.at("flight_angular_momentum_max_deviation").get<double>();
    ro.flight_median_kg_m2_per_s = rotation.at("angular_momentum_kg_m2_per_s").get<double>();
    const auto& sd = rotation.at("angular_momentum_kg_m2_per_s_sd");
    ro.median_sd_kg_m2_per_s = sd.is_null() ? kNaN : sd.get<double>();
    ro.flight_robust_sd_kg_m2_per_s =
        rotation.at("flight_angular_momentum_robust_sd_kg_m2_per_s").get<double>();
    ro.flight_robust_spread = rotation.at("flight_angular_momentum_robust_spread").get<double>();
    ro.flight_rotation_deg = rotation.at("flight_rotation_deg").get<double>();
    ro.mean_flight_rate_deg_per_s = rotation.at("mean_flight_rate_deg_per_s").get<double>();
    if (rotation.contains("proportion_inertia_ratio"))
      ro.proportion_inertia_ratio = Num(rotation.at("proportion_inertia_ratio"));

    k.anthropometric_table = params.at("anthropometric_table").get<std::string>();
    k.facing_sign = params.at("facing").get<std::string>() == "positive_x" ? 1 : -1;
    k.near_right = params.at("near_side").get<std::string>() == "right";
    k.lost_frames = params.at("landmarks").at("lost_frames").get<long>();
    k.misread_leg_frames = params.at("landmarks").value("misread_leg_frames", 0L);
    if (params.at("landmarks").contains("silhouette_frames")) {
      k.silhouette_frames = params.at("landmarks").at("silhouette_frames").get<std::vector<long>>();
      k.silhouette_cg_sd_m = params.at("landmarks").value("silhouette_cg_sd_m", 0.0);
      k.silhouette_pose_sd_m = params.at("landmarks").value("silhouette_pose_cg_sd_m", 0.0);
    }
    k.misread_flight_frames = params.at("landmarks").value("misread_flight_frames", 0L);
    for (int l = 0; l < kLandmarkCount; ++l) {
      const std::string name(LandmarkName(static_cast<Landmark>(l)));
      const Json& s = params.at("landmarks").at("substituted_samples");
      const Json& o = params.at("landmarks").at("outlier_samples");
      if (s.contains(name)) k.substituted_samples[l] = s.at(name).get<long>();
      if (o.contains(name)) k.outlier_samples[l] = o.at(name).get<long>();
    }
    for (int b = 0; b < kBodySegmentCount; ++b) {
      const std::string s(BodySegmentName(static_cast<BodySegment>(b)));
      k.masses_used_kg[b] = params.at("segment_masses").at(s).at("used_kg").get<double>();
    }
    const Json& cut = params.at("smoothing_cutoff_hz");
    k.cutoff_min_hz = cut.at("min").get<double>();
    k.cutoff_median_hz = cut.at("median").get<double>();
    k.cutoff_max_hz = cut.at("max").get<double>();
    const Json& be = params.at("board_estimate");
    k.board.valid = be.at("valid").get<bool>();
    k.board.message = be.at("message").get<std::string>();
    k.board.stiffness_n_per_m = be.at("stiffness_n_per_m").get<double>();
    k.board.effective_mass_kg = be.at("effective_mass_kg").get<double>();
    if (be.contains("stiffness_sd_n_per_m") && be.at("stiffness_sd_n_per_m").is_number())
      k.board.stiffness_sd_n_per_m = be.at("stiffness_sd_n_per_m").get<double>();
    k.board.configured_stiffness_n_per_m = be.value("configured_stiffness_n_per_m", 0.0);
    k.board.differs_from_configured = be.value("differs_from_configured", false);
    k.board.mismatch = be.value("mismatch", std::string());
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("a kinematics file lacks a field or has the wrong type: ") + e.what(),
                {.file = dir.string()}, "re-run the kinematics stage to regenerate the folder");
  }
  return k;
}

}  // namespace divelab::kinematics
