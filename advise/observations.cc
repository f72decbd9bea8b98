#include "advise/observations.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include "advise/observation_builder.h"
#include "core/error.h"
#include "core/numeric.h"

namespace divelab::advise {
namespace {

// The threshold table. Keys are <fact>.<name>; "estimate" marks a coaching
// estimate to be tuned on labelled dives.
std::vector<ThresholdSpec> MakeThresholds() {
  return {
      {"layout_position.min_deg", 160, 120, 180, "deg", "FINA straight position; 160 estimate",
       "hip and knee both at least this through the aerial position"},
      {"pike_position.max_hip_deg", 110, 60, 150, "deg", "FINA pike; estimate",
       "hip angle of the held position below this"},
      {"pike_position.min_knee_deg", 155, 120, 180, "deg", "FINA pike (legs straight); estimate",
       "knee angle at the held pike at least this"},
      {"tuck_position.max_knee_deg", 90, 40, 140, "deg", "FINA tuck; estimate",
       "knee angle of the held position below this"},
      {"tuck_position.max_hip_deg", 90, 40, 140, "deg", "FINA tuck; estimate",
       "hip angle of the held position below this"},
      {"open_pike.max_arm_length_fraction", 0.5, 0.2, 0.9, "fraction",
       "thesis OPEN PIKE (arms out to the sides); side-view proxy, estimate",
       "near arm's image shorter than this share of its full length in the pike (out of the "
       "plane)"},
      {"closed_pike.max_wrist_knee_m", 0.15, 0.03, 0.5, "m", "thesis CLOSED PIKE; estimate",
       "near wrist within this of the knee in the pike"},
      {"closed_pike.max_elbow_deg", 150, 90, 180, "deg", "thesis CLOSED PIKE; estimate",
       "and the elbow bent below this"},
      {"semi_closed_pike.max_fingertip_leg_m", 0.15, 0.03, 0.5, "m",
       "thesis SEMI-CLOSED PIKE; estimate",
       "near fingertip within this of the lower leg (knee-ankle-toe)"},
      {"semi_closed_pike.min_elbow_deg", 160, 120, 180, "deg", "thesis SEMI-CLOSED PIKE; estimate",
       "and the elbow straight, at least this"},
      {"arms_bend_in_swing.elbow_deg", 155, 100, 180, "deg",
       "thesis ARM SWING (elbows locked); estimate",
       "smallest elbow angle of the final arm swing below this"},
      {"arms_short_of_vertical_at_reach.alpha_deg", 20, 0, 60, "deg",
       "thesis REACH (arms above the head, slightly forward); estimate",
       "upper arm more than this ahead of vertical at take-off"},
      {"throws_with_straight_arms.elbow_deg", 155, 100, 180, "deg", "thesis S7/S8; estimate",
       "elbow at least this through the throw (take-off -0.1 s to +0.15 s)"},
      {"takeoff_arms_behind_head.phi_deg", 195, 180, 240, "deg", "thesis S1; estimate",
       "shoulder flexion past overhead beyond this at take-off"},
      {"takeoff_arms_behind_head.alpha_deg", -10, -45, 0, "deg", "thesis S1; estimate",
       "or the upper arm behind vertical by more than this"},
      {"takeoff_back_arched.hip_deg", 190, 180, 220, "deg", "estimate",
       "hip (trunk-thigh) angle beyond this at take-off"},
      {"takeoff_head_back.head_deg", -20, -60, 0, "deg", "estimate; REACH head neutral",
       "head tipped back more than this at take-off"},
      {"takeoff_full_extension.hip_deg", 170, 140, 190, "deg",
       "thesis REACH; Sanders & Wilson 1988; estimate",
       "hip at least this in the last contact frames"},
      {"takeoff_full_extension.knee_deg", 170, 140, 185, "deg", "thesis REACH; estimate",
       "knee at least this"},
      {"takeoff_full_extension.ankle_deg", 130, 100, 170, "deg", "thesis REACH; estimate",
       "ankle at least this (pointed)"},
      {"max_depression_back_lean.lean_deg", -10, -30, 0, "deg",
       "thesis S1: more than about 10 degrees behind vertical",
       "trunk leaning back more than this at maximum depression"},
      {"max_depression_back_lean.hip_deg", 190, 180, 220, "deg", "estimate",
       "or the hip arched beyond this"},
      {"max_depression_forward_lean.lean_deg", 10, 0, 30, "deg",
       "thesis S2/F2/F4: more than about 10 degrees ahead of vertical",
       "trunk leaning forward more than this at maximum depression"},
      {"max_depression_forward_lean.hip_deg", 150, 100, 175, "deg", "estimate",
       "or the hips bent below this"},
      {"lacks_flight_height.min_takeoff_vy_m_per_s", 4.0, 2.0, 7.0, "m/s",
       "estimate; used when no athlete is named", "take-off vertical velocity below this"},
      {"multiple_rotations.deg", 450, 360, 720, "deg", "estimate (more than one somersault)",
       "somersault rotation from take-off to entry above this"},
      {"hurdle_leg_drives_back.thigh_deg", 90, 60, 120, "deg", "thesis S3",
       "hurdle thigh raised at least this from hanging (horizontal = 90) at the hurdle's top"},
      {"hurdle_leg_drives_back.lean_deg", -5, -30, 10, "deg", "thesis S3; estimate",
       "with the trunk leaning back more than this"},
      {"hurdle_leg_kicks_out.knee_deg", 150, 120, 180, "deg", "thesis S3; estimate",
       "hurdle leg straight beyond this in the descent"},
      {"hurdle_leg_kicks_out.ankle_ahead_m", 0.25, 0.1, 0.6, "m", "thesis S3; estimate",
       "with its ankle this far ahead of the hip"},
      {"hurdle_lands_near_tip.max_distance_m", 0.10, 0.03, 0.3, "m",
       "thesis S5/F1: within about 10 cm of the end", "toes this close to the tip at touchdown"},
      {"rotations_incomplete.deg", 15, 5, 45, "deg",
       "thesis: 20 degrees off vertical costs points; 15 estimate",
       "the body short of the dive's rotation at the entry by more than this"},
      {"throw_late.rate_deg_per_s", 200, 50, 600, "deg/s", "estimate",
       "the throw starts when the trunk turns faster than this; late if after take-off"},
      {"takeoff_knees_bent.knee_deg", 165, 140, 180, "deg", "thesis F3/S7; estimate",
       "knee below this in the last contact frames"},
      {"aerial_loose.pike_hip_deg", 70, 30, 120, "deg", "FINA (as compact as possible); estimate",
       "a pike's held hip angle above this"},
      {"aerial_loose.tuck_knee_deg", 60, 30, 120, "deg", "FINA; estimate",
       "a tuck's held knee angle above this"},
      {"aerial_loose.tuck_hip_deg", 70, 30, 120, "deg", "FINA; estimate",
       "or its hip angle above this"},
      {"head_back_in_flight.head_deg", -20, -60, 0, "deg", "estimate",
       "head tipped back beyond this for 50 ms between take-off and the kickout"},
      {"extended_after_kickout.hip_deg", 170, 140, 190, "deg", "FINA entry; estimate",
       "hip at least this from the end of the kickout to the entry"},
      {"extended_after_kickout.knee_deg", 170, 140, 185, "deg", "FINA entry; estimate",
       "knee at least this"},
      {"extended_after_kickout.ankle_deg", 140, 100, 170, "deg", "FINA (toes pointed); estimate",
       "ankle at least this"},
      {"entry_head_up_or_arched.head_deg", -15, -60, 0, "deg", "FINA head-first entry; estimate",
       "head tipped back beyond this at water contact"},
      {"entry_head_up_or_arched.hip_deg", 190, 180, 220, "deg", "estimate",
       "or the hip arched beyond this"},
      {"stretch_arms_reach_forward.deg", 25, 5, 60, "deg", "estimate",
       "arms more than this out of line with the trunk after the kickout"},
      {"entry_far_forward.distance_m", 0.75, 0.4, 1.5, "m",
       "thesis FAR: more than 30 in (75 cm) from the free end",
       "entry farther than this from the tip"},
      {"kickout_early.deg", 15, 5, 45, "deg", "thesis 20-degree criterion; estimate",
       "after a kickout, the entry short of vertical by more than this"},
      {"stretch_too_quick.min_duration_s", 0.10, 0.03, 0.3, "s", "estimate",
       "the kickout (hip from 110 to 170 degrees) faster than this"},
      {"head_back_after_kickout.head_deg", -20, -60, 0, "deg", "estimate",
       "head tipped back beyond this after the kickout"},
      {"arches_before_entry.hip_deg", 190, 180, 220, "deg", "estimate",
       "hip beyond this in the last 0.2 s before the water"},
      {"arms_stay_in_reach.phi_deg", 150, 120, 180, "deg", "thesis JUMP ENTRY; estimate",
       "a jump's arms stay above this (shoulder flexion) from take-off to the entry"},
      {"arms_behind_vertical_entry.alpha_deg", -10, -45, 0, "deg", "estimate",
       "a jump's arms behind vertical by more than this in the last 0.3 s"},
      {"arches_on_entry.hip_deg", 190, 180, 220, "deg", "estimate",
       "a jump's hip beyond this at water contact"},
      {"takeoff_lean_back.lean_deg", 0, -20, 10, "deg", "thesis CLOSE (a backward lean); estimate",
       "whole body (toes to CG) leaning back beyond this at take-off (negative: behind vertical)"},
      {"takeoff_lean_forward.lean_deg", 10, 0, 30, "deg",
       "thesis FAR (5-10 degrees forward); Sanders & Wilson 1988",
       "whole body (toes to CG) leaning forward more than this at take-off"},
      {"head_buried_in_kickout.head_deg", 30, 10, 60, "deg", "estimate",
       "head flexed beyond this during the kickout"},
      {"aerial_before_reach.hip_deg", 160, 130, 175, "deg", "thesis L5; estimate",
       "the pike or tuck begins (hip below this) before the arms reach overhead"},
      {"aerial_before_reach.phi_deg", 160, 130, 180, "deg", "thesis L5; estimate",
       "arms overhead = shoulder flexion at least this"},
      {"pike_early.hip_deg", 160, 120, 180, "deg", "thesis L5; Sanders & Wilson 1988",
       "hip below this at take-off"},
      {"over_rotates.deg", 15, 5, 45, "deg", "thesis 20-degree criterion; estimate",
       "the body past the dive's rotation at the entry by more than this"},
      {"extended_before_entry.hip_deg", 170, 140, 190, "deg", "FINA entry; estimate",
       "hip at least this in the last 0.2 s before the water"},
      {"extended_before_entry.knee_deg", 170, 140, 185, "deg", "FINA entry; estimate",
       "knee at least this"},
      {"extended_before_entry.ankle_deg", 140, 100, 170, "deg", "FINA entry; estimate",
       "ankle at least this"},
      {"arms_forward_after_kickout.deg", 20, 5, 60, "deg", "FINA head-first entry; estimate",
       "arms more than this out of line with the trunk after the kickout"},
      {"legs_bend_at_entry.knee_deg", 160, 130, 180, "deg", "FINA; estimate",
       "knee below this when the hips reach the water"},
      {"head_tucked_at_entry.head_deg", 20, 5, 60, "deg", "estimate",
       "head flexed beyond this at water contact"},
      {"kickout_late.deg", 180, 90, 270, "deg", "thesis L7 (past vertical before opening)",
       "somersault angle at the kickout's start beyond this"},
      {"kickout_overextends.hip_deg", 190, 180, 220, "deg", "thesis L7; estimate",
       "hip beyond this after the kickout ..."},
      {"kickout_overextends.knee_deg", 160, 130, 180, "deg", "thesis L7; estimate",
       "... then the knees bending below this within 0.2 s"},
      {"lower_back_arches_after_kickout.hip_deg", 190, 180, 220, "deg", "estimate",
       "hip beyond this after the kickout"},
      {"lower_back_arches_near_entry.hip_deg", 190, 180, 220, "deg", "estimate",
       "hip beyond this in the last 0.2 s before the water"},
      {"head_forward_after_kickout.head_deg", 20, 5, 60, "deg",
       "FINA feet-first entries: head erect; estimate",
       "head bent forward beyond this after the kickout (or from the apex of a straight flight)"},
      {"head_thrown_down_in_extension.rate_deg_per_s", 300, 100, 1000, "deg/s", "estimate",
       "the head bending forward faster than this during the opening for the entry"},
      {"jump_arms_ahead_at_entry.phi_deg", 20, 5, 60, "deg",
       "FINA feet-first entries: arms at the sides; estimate",
       "a jump's arms raised forward more than this (shoulder flexion) at water contact"},
      {"entry_shoulders_not_extended.phi_deg", 170, 140, 180, "deg", "estimate",
       "a head-first entry's arms short of this (shoulder flexion) at water contact"},
      {"hands_reach_back_at_entry.behind_m", 0.10, 0.02, 0.4, "m", "thesis L7; estimate",
       "fingertip this far behind the shoulder (toward the board) at water contact"},
      {"hands_reach_back_at_entry.hip_deg", 165, 130, 180, "deg", "thesis L7; estimate",
       "with the hips bent below this"},
      {"hurdle_piked.lean_deg", 15, 0, 40, "deg", "estimate",
       "trunk leaning forward beyond this at the hurdle's top"},
      {"hurdle_piked.hip_deg", 160, 120, 180, "deg", "estimate", "or the press-leg hip below this"},
      {"hurdle_knee_low.thigh_deg", 80, 40, 110, "deg", "thesis F2 (thigh to waist height)",
       "hurdle thigh never raised this far (horizontal = 90)"},
      {"hurdle_arms_short_of_vertical.alpha_deg", 20, 0, 60, "deg", "thesis F2; estimate",
       "arms never within this of vertical in the hurdle"},
      {"reach_arms_ahead.alpha_deg", 20, 0, 60, "deg", "thesis F3; estimate",
       "upper arm more than this ahead of vertical at take-off"},
      {"push_late.fraction", 0.75, 0.3, 1.0, "fraction", "thesis C3 and chapter 2; estimate",
       "the legs' deepest bend comes after this share of the depression"},
      {"feet_leave_early.board_m", -0.05, -0.3, 0.0, "m", "thesis CLOSE; estimate",
       "board tip still below this at take-off ..."},
      {"feet_leave_early.knee_deg", 165, 140, 180, "deg", "thesis CLOSE; estimate",
       "... with the knees bent below this"},
      {"slow_rotation.deg", 15, 5, 45, "deg", "estimate",
       "the rotation too slow: the entry short by more than this"},
      {"tuck_deviates.knee_deg", 50, 20, 100, "deg", "thesis TUCK; estimate",
       "a tuck's held knee angle above this"},
      {"tuck_deviates.hip_deg", 50, 20, 100, "deg", "thesis TUCK; estimate",
       "or its hip angle above this"},
      {"pike_deviates.knee_deg", 170, 140, 180, "deg", "thesis PIKE; estimate",
       "a pike's knees bent below this"},
      {"pike_deviates.hip_deg", 60, 20, 110, "deg", "thesis PIKE; estimate",
       "or its hip angle above this"},
      {"feet_flat_in_air.ankle_deg", 130, 100, 170, "deg", "FINA (toes pointed); estimate",
       "ankle below this in the aerial position"},
      {"entry_too_close.distance_m", 0.25, 0.05, 0.6, "m",
       "thesis CLOSE: within 10 in (25 cm) of the end", "entry nearer than this to the tip"},
      {"moves_forward_at_entry.vx_m_per_s", 1.0, 0.3, 3.0, "m/s", "thesis A10; estimate",
       "the CG moving toward the water faster than this at the entry"},
      {"approach_leans_back.lean_deg", -5, -30, 0, "deg", "estimate",
       "trunk leaning back more than this over the approach"},
      {"approach_leans_forward.lean_deg", 10, 0, 30, "deg", "estimate",
       "trunk leaning forward more than this over the approach"},
      {"press_leg_extends.knee_deg", 170, 140, 185, "deg", "thesis HURDLE; estimate",
       "press leg's knee at least this at the press-off"},
  };
}

}  // namespace

const std::vector<ThresholdSpec>& ObservationThresholds() {
  static const std::vector<ThresholdSpec> specs = MakeThresholds();
  return specs;
}

ObservationOptions::ObservationOptions() {
  for (const auto& s : ObservationThresholds()) thresholds[s.key] = s.value;
}

double ObservationOptions::at(const std::string& key) const {
  const auto it = thresholds.find(key);
  if (it == thresholds.end()) throw InternalError("no observation threshold " + key);
  return it->second;
}

void ObservationOptions::Check() const {
  for (const auto& s : ObservationThresholds()) {
    const double v = at(s.key);
    if (!(v >= s.min && v <= s.max)) {
      throw Error(fmt::format("must be in [{}, {}] {}, got {}", s.min, s.max, s.unit, v),
                  {.key = "advise.observations." + s.key});
    }
  }
}

ObservationOptions ReadObservationOptions(const ConfigSection& root) {
  ObservationOptions o;
  const ConfigSection section = root.Section("advise").Section("observations");
  for (const auto& s : ObservationThresholds()) {
    const auto dot = s.key.find('.');
    o.thresholds[s.key] =
        section.Section(s.key.substr(0, dot)).GetDouble(s.key.substr(dot + 1), s.value);
  }
  o.Check();
  return o;
}

VideoObservations VideoObservations::Measure(const ObservationOptions& options,
                                             const kinematics::Kinematics& k,
                                             const DiverHistory* history) {
  // The options are checked where they are read (ReadObservationOptions):
  // a threshold outside its plausible range is a config mistake, not a
  // measurement one, and tests move thresholds past the measured values.
  return ObservationBuilder(options, k, history).Build();
}

const std::vector<std::string>& VideoObservations::MetricsBehind(std::string_view fact) {
  // The bindings that compare a headline number with a threshold (the rest
  // read angles and landmark positions at an event).
  static const std::map<std::string, std::vector<std::string>, std::less<>> kBehind = {
      {"lacks_flight_height", {"takeoff_vy_m_per_s", "apex_height_m", "takeoff_y_m"}},
      {"hurdle_height_usual", {"touchdown_vy_m_per_s", "hurdle_apex_height_m"}},
      {"entry_far_forward", {"entry_distance_m"}},
      {"entry_too_close", {"entry_distance_m"}},
      {"moves_forward_at_entry", {"takeoff_vx_m_per_s"}},
      {"rotations_incomplete", {"entry_body_angle_deg", "angular_momentum_kg_m2_per_s"}},
      {"over_rotates", {"entry_body_angle_deg", "angular_momentum_kg_m2_per_s"}},
      {"slow_rotation", {"entry_body_angle_deg", "angular_momentum_kg_m2_per_s"}},
      {"multiple_rotations", {"entry_body_angle_deg", "somersault_rate_deg_per_s"}},
      {"feet_leave_early", {"board_depression_m", "contact_time_s"}},
      {"push_late", {"board_depression_m", "contact_time_s"}},
  };
  static const std::vector<std::string> kNone;
  const auto it = kBehind.find(fact);
  return it == kBehind.end() ? kNone : it->second;
}

void VideoObservations::WithholdResting(const std::vector<std::string>& withheld_metrics) {
  std::vector<Observation> kept;
  for (auto& o : observations_) {
    std::string held;
    for (const auto& m : MetricsBehind(o.fact)) {
      if (std::find(withheld_metrics.begin(), withheld_metrics.end(), m) != withheld_metrics.end())
        held = m;
    }
    if (held.empty()) {
      kept.push_back(std::move(o));
    } else {
      not_measured_[o.fact] = "rests on " + held + ", withheld (outside what a diver can make)";
    }
  }
  observations_ = std::move(kept);
}

std::optional<Observation> VideoObservations::Find(std::string_view fact) const {
  for (const auto& o : observations_) {
    if (o.fact == fact) return o;
  }
  return std::nullopt;
}

const std::vector<std::string>& VideoObservations::BoundFacts() {
  static const std::vector<std::string> facts = [] {
    std::vector<std::string> f;
    for (const auto& s : ObservationThresholds()) {
      const std::string fact = s.key.substr(0, s.key.find('.'));
      if (std::find(f.begin(), f.end(), fact) == f.end()) f.push_back(fact);
    }
    for (const char* extra : {"is_dive", "hurdle_height_usual"}) f.push_back(extra);
    return f;
  }();
  return facts;
}

nlohmann::json VideoObservations::ToJson() const {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& o : observations_) {
    nlohmann::ordered_json evidence{{"metric", o.evidence.metric}};
    if (o.evidence.value) evidence["value"] = *o.evidence.value;
    if (o.evidence.threshold) evidence["threshold"] = *o.evidence.threshold;
    if (o.evidence.time_s) evidence["time_s"] = *o.evidence.time_s;
    if (o.evidence.frame) evidence["frame"] = *o.evidence.frame;
    list.push_back({{"fact", o.fact},
                    {"value", TruthName(o.value)},
                    {"confidence", o.confidence},
                    {"source", o.where},
                    {"evidence", evidence}});
  }
  nlohmann::ordered_json missing = nlohmann::ordered_json::object();
  for (const auto& [fact, why] : not_measured_) missing[fact] = why;
  return nlohmann::ordered_json{{"observations", list}, {"not_measured", missing}};
}

}  // namespace divelab::advise
