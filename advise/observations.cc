#include "advise/observations.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include "core/error.h"
#include "core/numeric.h"

namespace divelab::advise {
namespace {

// The uncertainty of a metric of each kind, for the confidence: BlazePose's
// median error on real footage is ~4 cm, i.e. +-5-8 degrees on a 0.3-0.4 m
// segment (README, "Limits").
constexpr double kAngleSd = 6.0;      // deg
constexpr double kDistanceSd = 0.04;  // m
constexpr double kTimeSd = 0.01;      // s (a frame at 100 fps)
constexpr double kFractionSd = 0.05;  // of a phase
constexpr double kVelocitySd = 0.1;   // m/s

// Base confidence of a binding (measurement and threshold together), the
// table's H / M / L.
constexpr double kHigh = 0.95, kMedium = 0.85, kLow = 0.7;

double Wrap(double deg) {
  while (deg > 180) deg -= 360;
  while (deg <= -180) deg += 360;
  return deg;
}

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

// ---------------------------------------------------------------------------

namespace {

// One comparison of a metric with a threshold.
struct Test {
  bool value = false;
  double margin = 0;  // |metric - threshold| in the metric's standard deviations
  Evidence evidence;
};

Test Compare(bool greater, const std::string& metric, double value, double threshold, double sd,
             double time_s, long frame) {
  Test t;
  t.value = greater ? value > threshold : value < threshold;
  t.margin = std::abs(value - threshold) / sd;
  t.evidence.metric = metric;
  t.evidence.value = value;
  t.evidence.threshold = threshold;
  if (std::isfinite(time_s)) t.evidence.time_s = time_s;
  if (frame >= 0) t.evidence.frame = frame;
  return t;
}

// Three-valued combinations: the deciding comparison gives the evidence.
Test All(std::initializer_list<Test> tests) {
  Test weakest_true, strongest_false;
  bool any_false = false;
  weakest_true.margin = 1e9;
  strongest_false.margin = -1;
  for (const Test& t : tests) {
    if (!t.value) {
      any_false = true;
      if (t.margin > strongest_false.margin) strongest_false = t;
    } else if (t.margin < weakest_true.margin) {
      weakest_true = t;
    }
  }
  return any_false ? strongest_false : weakest_true;
}

Test Any(std::initializer_list<Test> tests) {
  Test strongest_true, weakest_false;
  bool any_true = false;
  strongest_true.margin = -1;
  weakest_false.margin = 1e9;
  for (const Test& t : tests) {
    if (t.value) {
      any_true = true;
      if (t.margin > strongest_true.margin) strongest_true = t;
    } else if (t.margin < weakest_false.margin) {
      weakest_false = t;
    }
  }
  return any_true ? strongest_true : weakest_false;
}

}  // namespace

class ObservationBuilder {
 public:
  ObservationBuilder(const ObservationOptions& o, const kinematics::Kinematics& k,
                     const DiverHistory* history)
      : o_(o), k_(k), history_(history) {
    n_ = static_cast<int>(k.time_s.size());
    for (size_t c = 0; c < k.angles.names.size(); ++c) column_[k.angles.names[c]] = c;
    near_ = k.near_right ? "_r" : "_l";
    const auto& ph = k.phases;
    takeoff_ = ph.takeoff.observed ? ph.takeoff.index : -1;
    max_depression_ = ph.max_depression.index;
    contact_start_ = ph.contact_start().index;
    if (ph.entry.index > 0 && k.entry.valid && !k.entry.predicted) {
      flight_end_ = ph.entry.index - 1;
    } else {
      flight_end_ = ph.flight_end.index;
    }
    hurdle_ = ph.approach == kinematics::Approach::kHurdle && ph.touchdown.observed &&
              ph.touchdown.index - ph.hurdle_start.index >= 4;
    if (hurdle_) {
      hurdle_apex_ = ph.hurdle_start.index;
      for (int i = ph.hurdle_start.index; i < ph.touchdown.index; ++i) {
        if (k.cg_y.y_m[static_cast<size_t>(i)] > k.cg_y.y_m[static_cast<size_t>(hurdle_apex_)])
          hurdle_apex_ = i;
      }
    }
    FindKickout();
  }

  VideoObservations Build() {
    Position();
    Takeoff();
    Board();
    Hurdle();
    Approach();
    Flight();
    Entry();
    History();
    return std::move(out_);
  }

 private:
  const ObservationOptions& o_;
  const kinematics::Kinematics& k_;
  const DiverHistory* history_;
  VideoObservations out_;
  std::map<std::string, size_t> column_;
  std::string near_;
  int n_ = 0;
  int takeoff_ = -1, max_depression_ = -1, contact_start_ = -1, flight_end_ = -1;
  bool hurdle_ = false;
  int hurdle_apex_ = -1;
  int kickout_onset_ = -1, kickout_end_ = -1;

  double thr(const std::string& key) const { return o_.at(key); }
  double t(int i) const { return k_.time_s[static_cast<size_t>(i)]; }
  long frame(int i) const { return k_.frame[static_cast<size_t>(i)]; }
  bool Seen(int i) const {
    return i >= 0 && i < n_ && (k_.pose_lost.empty() || !k_.pose_lost[static_cast<size_t>(i)]);
  }

  double Col(const std::string& name, int i) const {
    const auto it = column_.find(name);
    if (it == column_.end() || i < 0 || i >= n_) return kNaN;
    return k_.angles.values[it->second][static_cast<size_t>(i)];
  }
  // Both sides where both are known (the five-segment model merges them).
  double Both(const std::string& joint, int i) const {
    const double r = Col(joint + "_r_deg", i), l = Col(joint + "_l_deg", i);
    if (std::isfinite(r) && std::isfinite(l)) return 0.5 * (r + l);
    return std::isfinite(r) ? r : l;
  }
  double Hip(int i) const { return Both("hip", i); }
  double Knee(int i) const { return Both("knee", i); }
  double Ankle(int i) const { return Both("ankle", i); }
  double Elbow(int i) const { return Col("elbow" + near_ + "_deg", i); }
  double Shoulder(int i) const { return Col("shoulder" + near_ + "_deg", i); }
  double Lean(int i) const { return Col("trunk_lean_deg", i); }
  double Head(int i) const { return Col("head_deg", i); }
  // The upper arm's direction from vertical (0 = straight up, + ahead).
  double Alpha(int i) const { return Wrap(Lean(i) + 180.0 - Shoulder(i)); }
  // Shoulder flexion unwrapped past overhead (190 = 10 degrees beyond).
  double Phi(int i) const {
    const double s = Shoulder(i);
    return s < -90 ? s + 360 : s;
  }
  double Thigh(int i, const char* side) const {
    return Lean(i) - (180.0 - Col(std::string("hip") + side + "_deg", i));
  }
  double X(Landmark l, int i) const { return k_.landmark_x_m[Index(l)][static_cast<size_t>(i)]; }
  double Y(Landmark l, int i) const { return k_.landmark_y_m[Index(l)][static_cast<size_t>(i)]; }
  Landmark NearLandmark(Landmark r) const { return k_.near_right ? r : kinematics::Counterpart(r); }
  double Confidence(int i) const {
    if (i < 0 || i >= n_ || k_.cg_confidence.empty()) return 1.0;
    return std::clamp(k_.cg_confidence[static_cast<size_t>(i)], 0.0, 1.0);
  }
  double Confidence(int from, int to) const {
    double sum = 0;
    int m = 0;
    for (int i = std::max(0, from); i <= to && i < n_; ++i, ++m) sum += Confidence(i);
    return m > 0 ? sum / m : 0.0;
  }

  void Emit(const std::string& fact, const Test& test, double base, double data_confidence,
            const std::string& note = "") {
    if (!test.evidence.value || !std::isfinite(*test.evidence.value)) {
      Skip(fact, "the measurement is not available in this recording");
      return;
    }
    Observation obs;
    obs.fact = fact;
    obs.value = test.value ? Truth::kTrue : Truth::kFalse;
    const double margin = 0.5 + 0.5 * std::erf(test.margin / std::numbers::sqrt2);
    obs.confidence = std::clamp(base * margin * data_confidence, 0.0, 1.0);
    obs.evidence = test.evidence;
    obs.where = "video" + (note.empty() ? "" : " (" + note + ")");
    out_.observations_.push_back(std::move(obs));
  }
  void Skip(const std::string& fact, const std::string& why) { out_.not_measured_[fact] = why; }

  // A straight flight (no pike or tuck held) has nothing to open out of: the
  // faults of the pike, the tuck and the kickout are answered no, with the
  // aerial position as the evidence.
  bool StraightFlight() const {
    return k_.aerial.name == "straight" && k_.aerial.samples > 0 && takeoff_ >= 0;
  }
  void NotInAStraightFlight(const std::string& fact) {
    Test test;
    test.value = false;
    test.margin = (k_.aerial.min_hip_deg - 150) / kAngleSd;
    test.evidence.metric = "smallest hip angle in the flight, straight position (deg)";
    test.evidence.value = k_.aerial.min_hip_deg;
    test.evidence.threshold = 150;
    Emit(fact, test, kMedium, Confidence(takeoff_ + 1, flight_end_), "no pike or tuck held");
  }

  // The value of f over [from, to] at its extreme (min or max), and where.
  template <typename F>
  std::pair<double, int> Extreme(int from, int to, bool max, F f) const {
    double best = kNaN;
    int at = -1;
    for (int i = std::max(0, from); i <= to && i < n_; ++i) {
      if (!Seen(i)) continue;
      const double v = f(i);
      if (!std::isfinite(v)) continue;
      if (!std::isfinite(best) || (max ? v > best : v < best)) {
        best = v;
        at = i;
      }
    }
    return {best, at};
  }
  int IndexAt(double time) const {
    int i = 0;
    while (i < n_ - 1 && t(i) < time - 1e-9) ++i;
    return i;
  }

  // ---- kickout ---------------------------------------------------------------

  void FindKickout() {
    if (takeoff_ < 0 || (k_.aerial.name != "pike" && k_.aerial.name != "tuck")) return;
    const int at = Extreme(takeoff_ + 1, flight_end_, false, [&](int i) { return Hip(i); }).second;
    if (at < 0) return;
    for (int i = at + 1; i <= flight_end_ && i < n_; ++i) {
      const double rate = (Hip(i) - Hip(i - 1)) / (t(i) - t(i - 1));
      if (Seen(i) && Seen(i - 1) && std::isfinite(rate) && rate > 200) {
        kickout_onset_ = i - 1;
        break;
      }
    }
    if (kickout_onset_ < 0) return;
    for (int i = kickout_onset_; i <= flight_end_ && i < n_; ++i) {
      if (Seen(i) && Hip(i) >= 170) {
        kickout_end_ = i;
        break;
      }
    }
  }

  // ---- the position ------------------------------------------------------------

  void Position() {
    if (k_.dive) {
      const DivePosition p = k_.dive->position;
      auto from_code = [&](const char* fact, bool value) {
        Observation obs;
        obs.fact = fact;
        obs.value = value ? Truth::kTrue : Truth::kFalse;
        obs.confidence = 1.0;
        obs.evidence.metric = "dive code " + k_.dive->code + " (" + k_.dive->Name() + ")";
        obs.where = "dive code";
        out_.observations_.push_back(std::move(obs));
      };
      from_code("layout_position", p == DivePosition::kStraight);
      from_code("pike_position", p == DivePosition::kPike);
      from_code("tuck_position", p == DivePosition::kTuck);
    }
    const auto& a = k_.aerial;
    if (a.samples == 0 || !std::isfinite(a.min_hip_deg)) {
      for (const char* f : {"layout_position", "pike_position", "tuck_position", "closed_pike",
                            "semi_closed_pike"}) {
        Skip(f, "no aerial position seen");
      }
      return;
    }
    const double c = Confidence(takeoff_ + 1, flight_end_);
    if (!k_.dive) {
      Emit("layout_position",
           All({Compare(true, "held hip angle (deg)", a.min_hip_deg, thr("layout_position.min_deg"),
                        kAngleSd, kNaN, -1),
                Compare(true, "held knee angle (deg)", a.knee_at_min_hip_deg,
                        thr("layout_position.min_deg"), kAngleSd, kNaN, -1)}),
           kHigh, c);
      Emit("pike_position",
           All({Compare(false, "held hip angle (deg)", a.min_hip_deg,
                        thr("pike_position.max_hip_deg"), kAngleSd, kNaN, -1),
                Compare(true, "knee angle at the held pike (deg)", a.knee_at_min_hip_deg,
                        thr("pike_position.min_knee_deg"), kAngleSd, kNaN, -1)}),
           kHigh, c);
      Emit("tuck_position",
           All({Compare(false, "held knee angle (deg)", a.knee_at_min_hip_deg,
                        thr("tuck_position.max_knee_deg"), kAngleSd, kNaN, -1),
                Compare(false, "held hip angle (deg)", a.min_hip_deg,
                        thr("tuck_position.max_hip_deg"), kAngleSd, kNaN, -1)}),
           kHigh, c);
    }
    // The pike's arms: the frame of the most bent hips.
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one in a lambda.
    const auto most_bent = Extreme(takeoff_ + 1, flight_end_, false, [&](int i) { return Hip(i); });
    const int at = most_bent.second;
    const Landmark wrist = NearLandmark(Landmark::kWristR), knee = NearLandmark(Landmark::kKneeR);
    const bool pike = k_.dive ? k_.dive->position == DivePosition::kPike : a.name == "pike";
    if (at < 0 || !pike) {
      for (const char* f : {"open_pike", "closed_pike", "semi_closed_pike"}) Skip(f, "not a pike");
      return;
    }
    {
      // Arms out to the sides leave the plane of the dive: their image is
      // short. Full length: the 90th percentile of the arm's image over the
      // recording.
      const Landmark shoulder = NearLandmark(Landmark::kShoulderR);
      const Landmark elbow = NearLandmark(Landmark::kElbowR);
      auto arm = [&](int i) {
        return std::hypot(X(elbow, i) - X(shoulder, i), Y(elbow, i) - Y(shoulder, i)) +
               std::hypot(X(wrist, i) - X(elbow, i), Y(wrist, i) - Y(elbow, i));
      };
      std::vector<double> lengths;
      for (int i = 0; i < n_; ++i)
        if (Seen(i) && std::isfinite(arm(i))) lengths.push_back(arm(i));
      if (lengths.size() >= 10) {
        std::sort(lengths.begin(), lengths.end());
        const double full = lengths[lengths.size() * 9 / 10];
        Emit("open_pike",
             Compare(false, "near arm's image length in the pike, share of its full length",
                     arm(at) / full, thr("open_pike.max_arm_length_fraction"), 0.1, t(at),
                     frame(at)),
             kLow, Confidence(at), "side-view proxy: arms out to the sides look short");
      }
    }
    const Landmark tip = NearLandmark(Landmark::kFingertipR),
                   ankle = NearLandmark(Landmark::kAnkleR);
    const double wrist_knee = std::hypot(X(wrist, at) - X(knee, at), Y(wrist, at) - Y(knee, at));
    // Distance from the fingertip to the lower leg, knee - ankle - toe.
    auto to_segment = [&](Landmark a, Landmark b) {
      const double ax = X(a, at), ay = Y(a, at), dx = X(b, at) - ax, dy = Y(b, at) - ay;
      const double px = X(tip, at) - ax, py = Y(tip, at) - ay;
      const double len2 = dx * dx + dy * dy;
      const double u = len2 > 0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
      return std::hypot(px - u * dx, py - u * dy);
    };
    const double tip_leg =
        std::min(to_segment(knee, ankle), to_segment(ankle, NearLandmark(Landmark::kToeR)));
    Emit("closed_pike",
         All({Compare(false, "wrist to knee in the pike (m)", wrist_knee,
                      thr("closed_pike.max_wrist_knee_m"), kDistanceSd, t(at), frame(at)),
              Compare(false, "elbow in the pike (deg)", Elbow(at), thr("closed_pike.max_elbow_deg"),
                      kAngleSd, t(at), frame(at))}),
         kMedium, Confidence(at));
    Emit("semi_closed_pike",
         All({Compare(false, "fingertip to the lower leg in the pike (m)", tip_leg,
                      thr("semi_closed_pike.max_fingertip_leg_m"), kDistanceSd, t(at), frame(at)),
              Compare(true, "elbow in the pike (deg)", Elbow(at),
                      thr("semi_closed_pike.min_elbow_deg"), kAngleSd, t(at), frame(at))}),
         kMedium, Confidence(at));
  }

  // ---- take-off ----------------------------------------------------------------

  void Takeoff() {
    static const std::vector<std::string> facts = {
        "arms_bend_in_swing",        "arms_short_of_vertical_at_reach",
        "throws_with_straight_arms", "takeoff_arms_behind_head",
        "takeoff_back_arched",       "takeoff_head_back",
        "takeoff_full_extension",    "takeoff_knees_bent",
        "reach_arms_ahead",          "pike_early",
        "takeoff_lean_forward",      "throw_late",
        "aerial_before_reach"};
    if (takeoff_ < 2 || !Seen(takeoff_)) {
      for (const auto& f : facts) Skip(f, "the take-off is not in the recording");
      return;
    }
    const int to = takeoff_;
    const double tt = k_.phases.takeoff.time_s;
    const long tf = frame(to);
    const double c = Confidence(to - 2, to);
    auto mean3 = [&](auto f) {
      double s = 0;
      int m = 0;
      for (int i = to - 2; i <= to; ++i)
        if (std::isfinite(f(i))) s += f(i), ++m;
      return m > 0 ? s / m : kNaN;
    };
    auto max3 = [&](auto f) {
      double best = kNaN;
      for (int i = to - 2; i <= to; ++i)
        if (std::isfinite(f(i)) && !(f(i) <= best)) best = f(i);
      return best;
    };
    // The final arm swing: from the top of the hurdle (or 0.3 s before the
    // contact) to take-off.
    const int swing_from = hurdle_ ? hurdle_apex_ : IndexAt(k_.phases.contact_start().time_s - 0.3);
    const auto [elbow_min, elbow_at] =
        Extreme(swing_from, to, false, [&](int i) { return Elbow(i); });
    if (elbow_at >= 0)
      Emit("arms_bend_in_swing",
           Compare(false, "smallest elbow angle in the arm swing (deg)", elbow_min,
                   thr("arms_bend_in_swing.elbow_deg"), kAngleSd, t(elbow_at), frame(elbow_at)),
           kMedium, Confidence(swing_from, to));
    const double alpha = mean3([&](int i) { return Alpha(i); });
    Emit("arms_short_of_vertical_at_reach",
         Compare(true, "upper arm ahead of vertical at take-off (deg)", alpha,
                 thr("arms_short_of_vertical_at_reach.alpha_deg"), kAngleSd, tt, tf),
         kMedium, c);
    Emit("reach_arms_ahead",
         Compare(true, "upper arm ahead of vertical at take-off (deg)", alpha,
                 thr("reach_arms_ahead.alpha_deg"), kAngleSd, tt, tf),
         kMedium, c);
    const auto [throw_elbow, throw_at] =
        Extreme(IndexAt(tt - 0.10), IndexAt(tt + 0.15), false, [&](int i) { return Elbow(i); });
    if (throw_at >= 0)
      Emit("throws_with_straight_arms",
           Compare(true, "smallest elbow angle in the throw (deg)", throw_elbow,
                   thr("throws_with_straight_arms.elbow_deg"), kAngleSd, t(throw_at),
                   frame(throw_at)),
           kMedium, Confidence(IndexAt(tt - 0.1), IndexAt(tt + 0.15)));
    Emit("takeoff_arms_behind_head",
         Any({Compare(true, "shoulder flexion at take-off (deg)",
                      mean3([&](int i) { return Phi(i); }), thr("takeoff_arms_behind_head.phi_deg"),
                      kAngleSd, tt, tf),
              Compare(false, "upper arm ahead of vertical at take-off (deg)", alpha,
                      thr("takeoff_arms_behind_head.alpha_deg"), kAngleSd, tt, tf)}),
         kMedium, c);
    const double hip = max3([&](int i) { return Hip(i); });
    const double knee = max3([&](int i) { return Knee(i); });
    const double ankle = max3([&](int i) { return Ankle(i); });
    Emit("takeoff_back_arched",
         Compare(true, "hip angle at take-off (deg)", hip, thr("takeoff_back_arched.hip_deg"),
                 kAngleSd, tt, tf),
         kLow, c);
    Emit("takeoff_head_back",
         Compare(false, "head angle at take-off (deg)", mean3([&](int i) { return Head(i); }),
                 thr("takeoff_head_back.head_deg"), kAngleSd, tt, tf),
         kLow, c, "relative to a neutral head; no standing baseline");
    Emit("takeoff_full_extension",
         All({Compare(true, "hip angle at take-off (deg)", hip,
                      thr("takeoff_full_extension.hip_deg"), kAngleSd, tt, tf),
              Compare(true, "knee angle at take-off (deg)", knee,
                      thr("takeoff_full_extension.knee_deg"), kAngleSd, tt, tf),
              Compare(true, "ankle angle at take-off (deg)", ankle,
                      thr("takeoff_full_extension.ankle_deg"), kAngleSd, tt, tf)}),
         kMedium, c);
    Emit("takeoff_knees_bent",
         Compare(false, "knee angle at take-off (deg)", knee, thr("takeoff_knees_bent.knee_deg"),
                 kAngleSd, tt, tf),
         kMedium, c);
    Emit("pike_early",
         Compare(false, "hip angle at take-off (deg)", Hip(to), thr("pike_early.hip_deg"), kAngleSd,
                 tt, tf),
         kMedium, Confidence(to));
    // Whole-body lean: toes to CG from vertical, positive toward the way the
    // diver faces.
    {
      const double tx = 0.5 * (X(Landmark::kToeR, to) + X(Landmark::kToeL, to));
      const double ty = 0.5 * (Y(Landmark::kToeR, to) + Y(Landmark::kToeL, to));
      const double lean = std::atan2(k_.facing_sign * (k_.cg_x_m[static_cast<size_t>(to)] - tx),
                                     k_.cg_y.y_m[static_cast<size_t>(to)] - ty) *
                          180.0 / std::numbers::pi;
      Emit("takeoff_lean_forward",
           Compare(true, "whole-body lean at take-off, toes to CG (deg)", lean,
                   thr("takeoff_lean_forward.lean_deg"), kAngleSd, tt, tf),
           kMedium, c);
      Emit("takeoff_lean_back",
           Compare(false, "whole-body lean at take-off, toes to CG (deg)", lean,
                   thr("takeoff_lean_back.lean_deg"), kAngleSd, tt, tf),
           kMedium, c);
    }
    // The throw: the trunk's rotation in the dive's direction speeding up past
    // the threshold, after the lowest point of the board.
    if (!k_.rotation.somersault_rate_deg_per_s.empty() && max_depression_ >= 0) {
      const int sign = k_.dive ? k_.dive->rotation_sign()
                               : (k_.rotation.mean_flight_rate_deg_per_s >= 0 ? 1 : -1);
      int onset = -1;
      for (int i = max_depression_; i < std::min(n_, to + 30); ++i) {
        const double rate = k_.rotation.somersault_rate_deg_per_s[static_cast<size_t>(i)];
        if (std::isfinite(rate) && sign * rate > thr("throw_late.rate_deg_per_s")) {
          onset = i;
          break;
        }
      }
      if (onset >= 0) {
        Emit("throw_late",
             Compare(true, "start of the throw after take-off (s)", t(onset) - tt, 0.0, kTimeSd,
                     t(onset), frame(onset)),
             kMedium, Confidence(onset));
      } else {
        Skip("throw_late", "no throw (the trunk never turns fast in the dive's direction)");
      }
    }
    // Into the aerial position before the arms reach overhead.
    {
      int bend = -1, reach = -1;
      for (int i = max_depression_ >= 0 ? max_depression_ : to; i <= flight_end_ && i < n_; ++i) {
        if (!Seen(i)) continue;
        if (reach < 0 && Phi(i) >= thr("aerial_before_reach.phi_deg")) reach = i;
        if (bend < 0 && i > to && Hip(i) < thr("aerial_before_reach.hip_deg")) bend = i;
      }
      if (bend >= 0 && reach >= 0) {
        Emit("aerial_before_reach",
             Compare(false, "start of the pike or tuck minus the arms overhead (s)",
                     t(bend) - t(reach), 0.0, kTimeSd, t(bend), frame(bend)),
             kMedium, Confidence(std::min(bend, reach), std::max(bend, reach)));
      } else if (bend >= 0 && reach < 0) {
        Emit("aerial_before_reach",
             Compare(false, "start of the pike or tuck before the arms reach overhead (s)", -1.0,
                     0.0, kTimeSd, t(bend), frame(bend)),
             kMedium, Confidence(bend));
      } else if (StraightFlight()) {
        NotInAStraightFlight("aerial_before_reach");
      } else {
        Skip("aerial_before_reach", "no pike or tuck after the take-off");
      }
    }
  }

  // ---- the board -----------------------------------------------------------------

  void Board() {
    if (max_depression_ < 0 || !Seen(max_depression_)) {
      for (const char* f : {"max_depression_back_lean", "max_depression_forward_lean", "push_late",
                            "feet_leave_early"})
        Skip(f, "the board contact is not in the recording");
      return;
    }
    const int md = max_depression_;
    const double tm = k_.phases.max_depression.time_s;
    const double c = Confidence(md);
    Emit("max_depression_back_lean",
         Any({Compare(false, "trunk lean at maximum depression (deg)", Lean(md),
                      thr("max_depression_back_lean.lean_deg"), kAngleSd, tm, frame(md)),
              Compare(true, "hip angle at maximum depression (deg)", Hip(md),
                      thr("max_depression_back_lean.hip_deg"), kAngleSd, tm, frame(md))}),
         kHigh, c);
    Emit("max_depression_forward_lean",
         Any({Compare(true, "trunk lean at maximum depression (deg)", Lean(md),
                      thr("max_depression_forward_lean.lean_deg"), kAngleSd, tm, frame(md)),
              Compare(false, "hip angle at maximum depression (deg)", Hip(md),
                      thr("max_depression_forward_lean.hip_deg"), kAngleSd, tm, frame(md))}),
         kHigh, c);
    const int start = contact_start_;
    if (k_.phases.contact_start().observed && md > start) {
      const auto [knee, at] =
          Extreme(start, takeoff_ >= 0 ? takeoff_ : md, false, [&](int i) { return Knee(i); });
      if (at >= 0) {
        const double fraction =
            (t(at) - k_.phases.contact_start().time_s) / (tm - k_.phases.contact_start().time_s);
        Emit("push_late",
             Compare(true, "deepest knee bend as a share of the depression", fraction,
                     thr("push_late.fraction"), kFractionSd, t(at), frame(at)),
             kMedium, Confidence(start, md));
      }
    } else {
      Skip("push_late", "the start of the contact is not in the recording");
    }
    if (takeoff_ >= 0 && !k_.board_tip_y_m.empty()) {
      const double board =
          kinematics::InterpolateAt(k_.time_s, k_.board_tip_y_m, k_.phases.takeoff.time_s);
      Emit("feet_leave_early",
           All({Compare(false, "board tip at take-off (m)", board, thr("feet_leave_early.board_m"),
                        0.01, k_.phases.takeoff.time_s, frame(takeoff_)),
                Compare(false, "knee angle at take-off (deg)", Knee(takeoff_),
                        thr("feet_leave_early.knee_deg"), kAngleSd, k_.phases.takeoff.time_s,
                        frame(takeoff_))}),
           kMedium, Confidence(takeoff_));
    } else {
      Skip("feet_leave_early", "the board tip is not tracked");
    }
  }

  // ---- the hurdle ------------------------------------------------------------------

  void Hurdle() {
    static const std::vector<std::string> facts = {
        "hurdle_leg_drives_back", "hurdle_leg_kicks_out", "hurdle_lands_near_tip",
        "hurdle_piked",           "hurdle_knee_low",      "hurdle_arms_short_of_vertical"};
    if (!hurdle_ || !Seen(hurdle_apex_)) {
      for (const auto& f : facts) {
        Skip(f, k_.phases.approach == kinematics::Approach::kStanding
                    ? "a standing take-off has no hurdle"
                    : "the hurdle flight is not in the recording");
      }
      return;
    }
    const int apex = hurdle_apex_, td = k_.phases.touchdown.index;
    const double c = Confidence(k_.phases.hurdle_start.index, td);
    // The hurdle knee is the higher thigh at the top.
    const double thigh_r = Thigh(apex, "_r"), thigh_l = Thigh(apex, "_l");
    const bool right_up = !(thigh_l > thigh_r);
    const double thigh = right_up ? thigh_r : thigh_l;
    Emit("hurdle_leg_drives_back",
         All({Compare(true, "hurdle thigh raised at the top of the hurdle (deg)", thigh,
                      thr("hurdle_leg_drives_back.thigh_deg"), kAngleSd, t(apex), frame(apex)),
              Compare(false, "trunk lean at the top of the hurdle (deg)", Lean(apex),
                      thr("hurdle_leg_drives_back.lean_deg"), kAngleSd, t(apex), frame(apex))}),
         kMedium, Confidence(apex));
    {
      const Landmark ankle = right_up ? Landmark::kAnkleR : Landmark::kAnkleL;
      const char* side = right_up ? "knee_r_deg" : "knee_l_deg";
      // The most kicked-out moment of the descent: the ankle farthest ahead of the hip.
      const auto [ahead, at] = Extreme(apex, td - 1, true, [&](int i) {
        return k_.facing_sign * (X(ankle, i) - X(Landmark::kHipR, i));
      });
      if (at >= 0) {
        Emit("hurdle_leg_kicks_out",
             All({Compare(true, "hurdle-leg ankle ahead of the hip in the descent (m)", ahead,
                          thr("hurdle_leg_kicks_out.ankle_ahead_m"), kDistanceSd, t(at), frame(at)),
                  Compare(true, "hurdle-leg knee angle then (deg)", Col(side, at),
                          thr("hurdle_leg_kicks_out.knee_deg"), kAngleSd, t(at), frame(at))}),
             kLow, Confidence(at));
      }
    }
    {
      const double toe_x = 0.5 * (X(Landmark::kToeR, td) + X(Landmark::kToeL, td));
      Emit("hurdle_lands_near_tip",
           Compare(false, "toes from the tip at touchdown (m)", std::abs(toe_x),
                   thr("hurdle_lands_near_tip.max_distance_m"), kDistanceSd,
                   k_.phases.touchdown.time_s, frame(td)),
           kMedium, Confidence(td), "one dive: 'every time' needs the session");
    }
    {
      // The press leg is the lower one at the top of the hurdle.
      const double press_hip = Col(right_up ? "hip_l_deg" : "hip_r_deg", apex);
      Emit("hurdle_piked",
           Any({Compare(true, "trunk lean at the top of the hurdle (deg)", Lean(apex),
                        thr("hurdle_piked.lean_deg"), kAngleSd, t(apex), frame(apex)),
                Compare(false, "press-leg hip angle at the top of the hurdle (deg)", press_hip,
                        thr("hurdle_piked.hip_deg"), kAngleSd, t(apex), frame(apex))}),
           kMedium, Confidence(apex));
    }
    const int from = k_.phases.hurdle_start.index;
    const auto [thigh_max, thigh_at] = Extreme(
        from, td - 1, true, [&](int i) { return std::max(Thigh(i, "_r"), Thigh(i, "_l")); });
    if (thigh_at >= 0)
      Emit("hurdle_knee_low",
           Compare(false, "highest hurdle-thigh elevation (deg)", thigh_max,
                   thr("hurdle_knee_low.thigh_deg"), kAngleSd, t(thigh_at), frame(thigh_at)),
           kMedium, c);
    const auto [alpha_min, alpha_at] =
        Extreme(from, td - 1, false, [&](int i) { return std::abs(Alpha(i)); });
    if (alpha_at >= 0)
      Emit("hurdle_arms_short_of_vertical",
           Compare(true, "arms' closest approach to vertical in the hurdle (deg)", alpha_min,
                   thr("hurdle_arms_short_of_vertical.alpha_deg"), kAngleSd, t(alpha_at),
                   frame(alpha_at)),
           kMedium, c);
  }

  // ---- the approach ------------------------------------------------------------------

  void Approach() {
    const auto& ph = k_.phases;
    // The approach is in view when the hurdle's press-off is, with 0.3 s of
    // walking before it.
    const bool seen = hurdle_ && ph.hurdle_start.observed && ph.hurdle_start.time_s - t(0) >= 0.3;
    if (!seen) {
      for (const char* f : {"approach_leans_back", "approach_leans_forward", "press_leg_extends"})
        Skip(f, "the approach is not in the recording");
      return;
    }
    const int end = ph.hurdle_start.index;
    double sum = 0;
    int m = 0;
    for (int i = 0; i < end; ++i) {
      if (Seen(i) && std::isfinite(Lean(i))) sum += Lean(i), ++m;
    }
    if (m == 0) return;
    const double lean = sum / m;
    const double c = Confidence(0, end);
    Emit("approach_leans_back",
         Compare(false, "mean trunk lean over the approach (deg)", lean,
                 thr("approach_leans_back.lean_deg"), kAngleSd, t(0), frame(0)),
         kMedium, c);
    Emit("approach_leans_forward",
         Compare(true, "mean trunk lean over the approach (deg)", lean,
                 thr("approach_leans_forward.lean_deg"), kAngleSd, t(0), frame(0)),
         kMedium, c);
    const int press = std::max(0, end - 1);
    const double knee = std::max(Col("knee_r_deg", press), Col("knee_l_deg", press));
    Emit("press_leg_extends",
         Compare(true, "press-leg knee at the press-off (deg)", knee,
                 thr("press_leg_extends.knee_deg"), kAngleSd, t(press), frame(press)),
         kMedium, Confidence(press));
  }

  // ---- the diver's own history --------------------------------------------------------

  // "Usual" is the diver's own: the median (robust to one bad dive) of the
  // flight rise, and the mean and spread of the hurdle drop, over the earlier
  // dives of the same dive on the same board (Sanders & Wilson 1988: height
  // depends on the dive, so like is compared with like).
  void History() {
    if (history_ == nullptr) return;
    const auto& h = *history_;
    const std::string whose = fmt::format(
        "{}'s earlier {} on {}", h.athlete,
        h.dive_code.empty() ? "dives of unknown code" : "dives of " + h.dive_code, h.board);
    auto finite = [](const std::vector<double>& v) {
      std::vector<double> out;
      for (double x : v)
        if (std::isfinite(x)) out.push_back(x);
      return out;
    };
    const std::vector<double> rises = finite(h.flight_rise_m);
    const std::vector<double> drops = finite(h.hurdle_drop_m);
    if (out_.not_measured_.count("lacks_flight_height") == 0 && takeoff_ >= 0 && k_.flight.valid) {
      if (static_cast<int>(rises.size()) < h.min_dives) {
        Skip("lacks_flight_height",
             fmt::format("{} of {} known; {} needed to say what is usual (history.min_dives)",
                         rises.size(), whose, h.min_dives));
      } else {
        const auto& f = k_.flight;
        const double rise = f.apex_height_m - f.y0_m;
        const double usual = Median(rises);
        const double threshold = h.flight_fraction_of_usual * usual;
        // The rise's sd: the apex's and the take-off height's, independent fits of one parabola
        // (an upper bound), and at least 1 cm.
        const double sd = std::max(0.01, std::hypot(f.apex_height_sd_m, f.y0_sd_m));
        Emit("lacks_flight_height",
             Compare(false, "CG rise from take-off to the apex (m)", rise, threshold, sd,
                     f.apex_time_s, -1),
             kHigh, Confidence(takeoff_ + 1, flight_end_),
             fmt::format("against {}: median rise {:.3f} m over {} dives ({}), threshold {:.0f}%",
                         whose, usual, rises.size(), Join(rises, 3),
                         100 * h.flight_fraction_of_usual));
      }
    }
    if (!hurdle_ || !k_.hurdle.valid) {
      Skip("hurdle_height_usual", k_.phases.approach == kinematics::Approach::kStanding
                                      ? "a standing take-off has no hurdle"
                                      : "the hurdle flight is not in the recording");
    } else if (static_cast<int>(drops.size()) < h.min_dives) {
      Skip("hurdle_height_usual",
           fmt::format("{} hurdles of {} known; {} needed to say what is usual (history.min_dives)",
                       drops.size(), whose, h.min_dives));
    } else {
      const double vy = k_.hurdle.vy0_m_per_s;
      const double drop = vy * vy / (2 * kinematics::kGravity_m_per_s2);
      double mean = 0;
      for (double d : drops) mean += d;
      mean /= static_cast<double>(drops.size());
      double var = 0;
      for (double d : drops) var += (d - mean) * (d - mean);
      const double spread = drops.size() > 1 ? std::sqrt(var / (drops.size() - 1.0)) : 0.0;
      const double threshold = mean - std::max(spread, h.hurdle_tolerance_m);
      // dh = v dv / g from the touchdown velocity's sd.
      const double sd =
          std::max(0.005, std::abs(vy) * k_.hurdle.vy0_sd_m_per_s / kinematics::kGravity_m_per_s2);
      Emit("hurdle_height_usual",
           Compare(true, "hurdle drop to touchdown, v^2/2g (m)", drop, threshold, sd,
                   t(k_.phases.touchdown.index), frame(k_.phases.touchdown.index)),
           kHigh, Confidence(k_.phases.touchdown.index),
           fmt::format("against {}: mean drop {:.3f} m, sd {:.3f} m over {} hurdles ({})", whose,
                       mean, spread, drops.size(), Join(drops, 3)));
    }
  }

  static double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }
  static std::string Join(const std::vector<double>& v, int digits) {
    std::string out;
    for (double x : v) out += fmt::format("{}{:.{}f}", out.empty() ? "" : ", ", x, digits);
    return out;
  }

  // ---- the flight ---------------------------------------------------------------------

  void Flight() {
    if (takeoff_ < 0 || !k_.flight.valid) {
      for (const char* f : {"lacks_flight_height",
                            "multiple_rotations",
                            "aerial_loose",
                            "head_back_in_flight",
                            "extended_after_kickout",
                            "stretch_too_quick",
                            "head_back_after_kickout",
                            "arches_before_entry",
                            "head_buried_in_kickout",
                            "extended_before_entry",
                            "arms_forward_after_kickout",
                            "kickout_late",
                            "kickout_overextends",
                            "lower_back_arches_after_kickout",
                            "stretch_arms_reach_forward",
                            "tuck_deviates",
                            "pike_deviates",
                            "feet_flat_in_air",
                            "is_dive",
                            "arms_stay_in_reach",
                            "arms_behind_vertical_entry"})
        Skip(f, "no flight fit");
      return;
    }
    const auto& f = k_.flight;
    const double fc = Confidence(takeoff_ + 1, flight_end_);
    if (history_ == nullptr) {
      Emit("lacks_flight_height",
           Compare(false, "take-off vertical velocity (m/s)", f.vy0_m_per_s,
                   thr("lacks_flight_height.min_takeoff_vy_m_per_s"),
                   std::max(kVelocitySd, f.vy0_sd_m_per_s), f.takeoff_time_s, frame(takeoff_)),
           kMedium, 1.0, "against a fixed threshold: no athlete named, so no history");
    }
    // Rotation: the dive code says how much; else the video to the entry.
    if (k_.dive) {
      Observation obs;
      obs.fact = "multiple_rotations";
      obs.value =
          k_.dive->somersault_deg() > thr("multiple_rotations.deg") ? Truth::kTrue : Truth::kFalse;
      obs.confidence = 1.0;
      obs.evidence.metric = "somersaults of dive " + k_.dive->code + " (deg)";
      obs.evidence.value = k_.dive->somersault_deg();
      obs.evidence.threshold = thr("multiple_rotations.deg");
      obs.where = "dive code";
      out_.observations_.push_back(obs);
    } else if (k_.entry.valid) {
      Emit("multiple_rotations",
           Compare(true, "somersault rotation from take-off to entry (deg)",
                   std::abs(k_.entry.body_angle_deg), thr("multiple_rotations.deg"), 20.0,
                   k_.entry.time_s, -1),
           kHigh, k_.entry.predicted ? 0.8 : 1.0);
    } else {
      Skip("multiple_rotations", "neither the dive code nor the entry is known");
    }
    // Head below the feet at the end of the flight: a dive, not a jump.
    if (k_.dive) {
      Observation obs;
      obs.fact = "is_dive";
      obs.value = k_.dive->head_first() ? Truth::kTrue : Truth::kFalse;
      obs.confidence = 1.0;
      obs.evidence.metric =
          "entry of dive " + k_.dive->code + " (head first for odd half somersaults)";
      obs.where = "dive code";
      out_.observations_.push_back(obs);
    } else {
      int last = -1;
      for (int i = flight_end_; i > takeoff_; --i) {
        if (Seen(i) && std::isfinite(Y(Landmark::kEarR, i))) {
          last = i;
          break;
        }
      }
      if (last >= 0) {
        const double feet = 0.5 * (Y(Landmark::kToeR, last) + Y(Landmark::kToeL, last));
        Emit("is_dive",
             Compare(true, "feet above the head at the last flight frame (m)",
                     feet - Y(Landmark::kEarR, last), 0.0, kDistanceSd, t(last), frame(last)),
             kHigh, Confidence(last));
      }
    }
    const auto& a = k_.aerial;
    const bool pike = a.name == "pike", tuck = a.name == "tuck";
    if (pike) {
      Emit("aerial_loose",
           Compare(true, "held hip angle of the pike (deg)", a.min_hip_deg,
                   thr("aerial_loose.pike_hip_deg"), kAngleSd, kNaN, -1),
           kMedium, fc);
      Emit("pike_deviates",
           Any({Compare(false, "knee angle in the pike (deg)", a.knee_at_min_hip_deg,
                        thr("pike_deviates.knee_deg"), kAngleSd, kNaN, -1),
                Compare(true, "held hip angle of the pike (deg)", a.min_hip_deg,
                        thr("pike_deviates.hip_deg"), kAngleSd, kNaN, -1)}),
           kMedium, fc);
      Skip("tuck_deviates", "not a tuck");
    } else if (tuck) {
      Emit("aerial_loose",
           Any({Compare(true, "held knee angle of the tuck (deg)", a.knee_at_min_hip_deg,
                        thr("aerial_loose.tuck_knee_deg"), kAngleSd, kNaN, -1),
                Compare(true, "held hip angle of the tuck (deg)", a.min_hip_deg,
                        thr("aerial_loose.tuck_hip_deg"), kAngleSd, kNaN, -1)}),
           kMedium, fc);
      Emit("tuck_deviates",
           Any({Compare(true, "held knee angle of the tuck (deg)", a.knee_at_min_hip_deg,
                        thr("tuck_deviates.knee_deg"), kAngleSd, kNaN, -1),
                Compare(true, "held hip angle of the tuck (deg)", a.min_hip_deg,
                        thr("tuck_deviates.hip_deg"), kAngleSd, kNaN, -1)}),
           kMedium, fc);
      Skip("pike_deviates", "not a pike");
    } else if (StraightFlight()) {
      for (const char* fct : {"aerial_loose", "tuck_deviates", "pike_deviates"})
        NotInAStraightFlight(fct);
    } else {
      for (const char* fct : {"aerial_loose", "tuck_deviates", "pike_deviates"})
        Skip(fct, "no pike or tuck in the air");
    }
    // Feet pointed through the aerial position.
    {
      const int from = IndexAt(f.takeoff_time_s + 0.1);
      const auto [ankle, at] = Extreme(from, flight_end_, false, [&](int i) { return Ankle(i); });
      // The 10th-percentile ankle angle (one misread frame does not decide).
      std::vector<double> ankles;
      for (int i = from; i <= flight_end_ && i < n_; ++i)
        if (Seen(i) && std::isfinite(Ankle(i))) ankles.push_back(Ankle(i));
      if (!ankles.empty()) {
        std::sort(ankles.begin(), ankles.end());
        Emit("feet_flat_in_air",
             Compare(false, "ankle angle in the air, 10th percentile (deg)",
                     ankles[ankles.size() / 10], thr("feet_flat_in_air.ankle_deg"), kAngleSd,
                     at >= 0 ? t(at) : kNaN, at >= 0 ? frame(at) : -1),
             kLow, fc);
      }
    }
    // Head tipped back in the air before the kickout, for 50 ms.
    {
      const int to = kickout_onset_ >= 0 ? kickout_onset_ : flight_end_;
      const int need = std::max(2, static_cast<int>(std::ceil(0.05 / (t(1) - t(0)))));
      double worst = kNaN;
      int worst_at = -1;
      for (int i = takeoff_ + 1; i + need - 1 <= to && i < n_; ++i) {
        double held = -1e9;  // the least tipped-back over the window
        bool ok = true;
        for (int j = i; j < i + need; ++j) {
          ok = ok && Seen(j) && std::isfinite(Head(j));
          if (ok) held = std::max(held, Head(j));
        }
        if (ok && (!std::isfinite(worst) || held < worst)) worst = held, worst_at = i;
      }
      if (worst_at >= 0)
        Emit("head_back_in_flight",
             Compare(false, "head angle held for 50 ms in the air (deg)", worst,
                     thr("head_back_in_flight.head_deg"), kAngleSd, t(worst_at), frame(worst_at)),
             kLow, fc);
    }
    // The last 0.2 s before the water (or the flight end).
    {
      const double end_t = k_.entry.valid ? k_.entry.time_s : t(flight_end_);
      const int from = IndexAt(end_t - 0.2);
      const auto [hip_max, hip_at] =
          Extreme(from, flight_end_, true, [&](int i) { return Hip(i); });
      if (hip_at >= 0) {
        const double c = Confidence(from, flight_end_);
        Emit("arches_before_entry",
             Compare(true, "largest hip angle in the last 0.2 s (deg)", hip_max,
                     thr("arches_before_entry.hip_deg"), kAngleSd, t(hip_at), frame(hip_at)),
             kLow, c);
        // LONG asks the same of the lower back (a lumped hip angle in the
        // side view), with its own threshold.
        Emit("lower_back_arches_near_entry",
             Compare(true, "largest hip angle in the last 0.2 s (deg)", hip_max,
                     thr("lower_back_arches_near_entry.hip_deg"), kAngleSd, t(hip_at),
                     frame(hip_at)),
             kLow, c);
        const auto [hip_min, hmin_at] =
            Extreme(from, flight_end_, false, [&](int i) { return Hip(i); });
        const auto [knee_min, kmin_at] =
            Extreme(from, flight_end_, false, [&](int i) { return Knee(i); });
        const auto [ankle_min, amin_at] =
            Extreme(from, flight_end_, false, [&](int i) { return Ankle(i); });
        if (hmin_at >= 0 && kmin_at >= 0 && amin_at >= 0)
          Emit("extended_before_entry",
               All({Compare(true, "smallest hip angle in the last 0.2 s (deg)", hip_min,
                            thr("extended_before_entry.hip_deg"), kAngleSd, t(hmin_at),
                            frame(hmin_at)),
                    Compare(true, "smallest knee angle in the last 0.2 s (deg)", knee_min,
                            thr("extended_before_entry.knee_deg"), kAngleSd, t(kmin_at),
                            frame(kmin_at)),
                    Compare(true, "smallest ankle angle in the last 0.2 s (deg)", ankle_min,
                            thr("extended_before_entry.ankle_deg"), kAngleSd, t(amin_at),
                            frame(amin_at))}),
               kMedium, c);
      }
    }
    Kickout();
    Jump();
  }

  void Kickout() {
    static const std::vector<std::string> facts = {
        "extended_after_kickout",       "stretch_too_quick",
        "head_back_after_kickout",      "head_buried_in_kickout",
        "arms_forward_after_kickout",   "kickout_late",
        "kickout_overextends",          "lower_back_arches_after_kickout",
        "stretch_arms_reach_forward",   "head_forward_after_kickout",
        "head_thrown_down_in_extension"};
    int on = kickout_onset_;
    int end = kickout_end_;
    if (on < 0 && StraightFlight()) {
      // No kickout: its faults cannot happen, and the stretch for the entry
      // is the way down from the apex.
      for (const char* f :
           {"kickout_late", "head_buried_in_kickout", "stretch_too_quick", "kickout_overextends"})
        NotInAStraightFlight(f);
      const int apex = IndexAt(k_.flight.apex_time_s);
      if (!k_.flight.valid || apex <= takeoff_ || apex >= flight_end_) {
        for (const char* f :
             {"extended_after_kickout", "head_back_after_kickout", "arms_forward_after_kickout",
              "stretch_arms_reach_forward", "lower_back_arches_after_kickout",
              "head_forward_after_kickout", "head_thrown_down_in_extension"})
          Skip(f, "no kickout, and the apex of the flight is not in view");
        return;
      }
      Stretch(apex, /*after_kickout=*/false);
      return;
    }
    if (on < 0) {
      for (const auto& f : facts) Skip(f, "no kickout seen (no pike or tuck opening in view)");
      return;
    }
    if (!k_.rotation.somersault_deg.empty()) {
      const double angle = std::abs(k_.rotation.somersault_deg[static_cast<size_t>(on)]);
      Emit("kickout_late",
           Compare(true, "somersault angle at the start of the kickout (deg)", angle,
                   thr("kickout_late.deg"), kAngleSd, t(on), frame(on)),
           kMedium, Confidence(on));
    }
    const auto [head_max, head_at] =
        Extreme(on, end >= 0 ? end : flight_end_, true, [&](int i) { return Head(i); });
    if (head_at >= 0)
      Emit("head_buried_in_kickout",
           Compare(true, "largest head flexion in the kickout (deg)", head_max,
                   thr("head_buried_in_kickout.head_deg"), kAngleSd, t(head_at), frame(head_at)),
           kLow, Confidence(on, end >= 0 ? end : flight_end_));
    if (end < 0) {
      for (const auto& f : facts)
        if (f != "kickout_late" && f != "head_buried_in_kickout")
          Skip(f, "the kickout does not reach a straight body in view");
      return;
    }
    Emit("stretch_too_quick",
         Compare(false, "kickout duration (s)", t(end) - t(on),
                 thr("stretch_too_quick.min_duration_s"), kTimeSd, t(on), frame(on)),
         kLow, Confidence(on, end));
    Stretch(end, /*after_kickout=*/true);
  }

  // The body from `end` (the end of the kickout, or the apex of a straight
  // flight) to the entry: fully extended, the head, the arms and the back.
  void Stretch(int end, bool after_kickout) {
    const int last = flight_end_;
    const std::string when = after_kickout ? "after the kickout" : "from the apex to the entry";
    const std::string note = after_kickout ? "" : "no kickout: from the apex";
    const double c = Confidence(end, last);
    const auto [hip_min, hmin] = Extreme(end, last, false, [&](int i) { return Hip(i); });
    const auto [knee_min, kmin] = Extreme(end, last, false, [&](int i) { return Knee(i); });
    const auto [ankle_min, amin] = Extreme(end, last, false, [&](int i) { return Ankle(i); });
    if (hmin >= 0 && kmin >= 0 && amin >= 0)
      Emit("extended_after_kickout",
           All({Compare(true, "smallest hip angle " + when + " (deg)", hip_min,
                        thr("extended_after_kickout.hip_deg"), kAngleSd, t(hmin), frame(hmin)),
                Compare(true, "smallest knee angle " + when + " (deg)", knee_min,
                        thr("extended_after_kickout.knee_deg"), kAngleSd, t(kmin), frame(kmin)),
                Compare(true, "smallest ankle angle " + when + " (deg)", ankle_min,
                        thr("extended_after_kickout.ankle_deg"), kAngleSd, t(amin), frame(amin))}),
           kMedium, c, note);
    const auto [head_fwd, head_fwd_at] = Extreme(end, last, true, [&](int i) { return Head(i); });
    if (head_fwd_at >= 0)
      Emit("head_forward_after_kickout",
           Compare(true, "largest head flexion " + when + " (deg)", head_fwd,
                   thr("head_forward_after_kickout.head_deg"), kAngleSd, t(head_fwd_at),
                   frame(head_fwd_at)),
           kLow, c, note);
    {
      // The fastest forward nod of the head over the opening (the kickout and
      // the stretch after it, or the way down of a straight flight).
      const int from = kickout_onset_ >= 0 ? kickout_onset_ : end;
      double rate_max = kNaN;
      int rate_at = -1;
      for (int i = from + 1; i <= last && i < n_; ++i) {
        if (!Seen(i) || !Seen(i - 1)) continue;
        const double r = (Head(i) - Head(i - 1)) / (t(i) - t(i - 1));
        if (std::isfinite(r) && (!std::isfinite(rate_max) || r > rate_max)) {
          rate_max = r;
          rate_at = i;
        }
      }
      if (rate_at >= 0)
        Emit("head_thrown_down_in_extension",
             Compare(true, "fastest forward nod of the head in the opening (deg/s)", rate_max,
                     thr("head_thrown_down_in_extension.rate_deg_per_s"), 100.0, t(rate_at),
                     frame(rate_at)),
             kLow, c, note);
    }
    const auto [head_min, head_min_at] = Extreme(end, last, false, [&](int i) { return Head(i); });
    if (head_min_at >= 0)
      Emit("head_back_after_kickout",
           Compare(false, "head angle " + when + " (deg)", head_min,
                   thr("head_back_after_kickout.head_deg"), kAngleSd, t(head_min_at),
                   frame(head_min_at)),
           kLow, c, note);
    const auto [arm_off, arm_at] = Extreme(end, last, true, [&](int i) { return 180.0 - Phi(i); });
    if (arm_at >= 0) {
      Emit("arms_forward_after_kickout",
           Compare(true, "arms out of line with the trunk " + when + " (deg)", arm_off,
                   thr("arms_forward_after_kickout.deg"), kAngleSd, t(arm_at), frame(arm_at)),
           kMedium, c, note);
      Emit("stretch_arms_reach_forward",
           Compare(true, "arms out of line with the trunk on the way to the stretch (deg)", arm_off,
                   thr("stretch_arms_reach_forward.deg"), kAngleSd, t(arm_at), frame(arm_at)),
           kLow, c, note);
    }
    const auto [hip_max, hmax] = Extreme(end, last, true, [&](int i) { return Hip(i); });
    if (hmax >= 0) {
      Emit("lower_back_arches_after_kickout",
           Compare(true, "largest hip angle " + when + " (deg)", hip_max,
                   thr("lower_back_arches_after_kickout.hip_deg"), kAngleSd, t(hmax), frame(hmax)),
           kLow, c, note);
      if (!after_kickout) return;
      const auto [knee_after, ka] =
          Extreme(hmax, IndexAt(t(hmax) + 0.2), false, [&](int i) { return Knee(i); });
      Emit("kickout_overextends",
           All({Compare(true, "largest hip angle " + when + " (deg)", hip_max,
                        thr("kickout_overextends.hip_deg"), kAngleSd, t(hmax), frame(hmax)),
                Compare(false, "smallest knee angle within 0.2 s after it (deg)",
                        ka >= 0 ? knee_after : kNaN, thr("kickout_overextends.knee_deg"), kAngleSd,
                        ka >= 0 ? t(ka) : kNaN, ka >= 0 ? frame(ka) : -1)}),
           kLow, c, note);
    }
  }

  // Feet-first entries (jumps): the arms on the way down.
  // A feet-first entry: from the dive code, else from what reached the water
  // first (a toe or an ankle, seen going in).
  bool FeetFirst() const {
    if (k_.dive) return !k_.dive->head_first();
    const auto& e = k_.entry;
    return e.valid && !e.predicted && StraightFlight() &&
           (e.point.rfind("toe", 0) == 0 || e.point.rfind("ankle", 0) == 0);
  }

  void Jump() {
    if (!FeetFirst()) {
      for (const char* f : {"arms_stay_in_reach", "arms_behind_vertical_entry", "arches_on_entry",
                            "jump_arms_ahead_at_entry"})
        Skip(f, k_.dive ? "a head-first dive" : "a jump only; the dive code is not known");
      return;
    }
    const int last = flight_end_;
    const auto [phi_min, at] = Extreme(takeoff_ + 1, last, false, [&](int i) { return Phi(i); });
    if (at >= 0)
      Emit("arms_stay_in_reach",
           Compare(true, "smallest shoulder flexion from take-off to entry (deg)", phi_min,
                   thr("arms_stay_in_reach.phi_deg"), kAngleSd, t(at), frame(at)),
           kMedium, Confidence(takeoff_ + 1, last));
    const double end_t = k_.entry.valid ? k_.entry.time_s : t(last);
    const int from = IndexAt(end_t - 0.3);
    const auto [alpha_min, aat] = Extreme(from, last, false, [&](int i) { return Alpha(i); });
    if (aat >= 0)
      Emit("arms_behind_vertical_entry",
           Compare(false, "upper arm direction in the last 0.3 s (deg)", alpha_min,
                   thr("arms_behind_vertical_entry.alpha_deg"), kAngleSd, t(aat), frame(aat)),
           kMedium, Confidence(from, last));
    if (k_.entry.valid && !k_.entry.predicted) {
      const int at = std::max(0, k_.phases.entry.index - 1);
      if (Seen(at))
        Emit("jump_arms_ahead_at_entry",
             Compare(true, "shoulder flexion at water contact (deg)", Phi(at),
                     thr("jump_arms_ahead_at_entry.phi_deg"), kAngleSd, k_.entry.time_s, frame(at)),
             kMedium, Confidence(at));
      else
        Skip("jump_arms_ahead_at_entry", "the diver is not seen at water contact");
    } else {
      Skip("jump_arms_ahead_at_entry", "the body is not seen going into the water");
    }
  }

  // ---- the entry ------------------------------------------------------------------------

  void Entry() {
    static const std::vector<std::string> posture = {
        "entry_head_up_or_arched", "legs_bend_at_entry", "head_tucked_at_entry",
        "hands_reach_back_at_entry", "arches_on_entry"};
    static const std::vector<std::string> rotation = {"rotations_incomplete", "over_rotates",
                                                      "kickout_early", "slow_rotation"};
    const auto& e = k_.entry;
    if (!e.valid) {
      for (const char* f : {"entry_far_forward", "entry_too_close", "moves_forward_at_entry"})
        Skip(f, "the entry is not known (board.height_above_water_m not set, or no flight)");
      for (const auto& f : posture) Skip(f, "the entry is not known");
      for (const auto& f : rotation) Skip(f, "the entry is not known");
      return;
    }
    const double ec = e.predicted ? 0.8 : 1.0;
    const std::string note = e.predicted ? "the entry is predicted from the flight" : "";
    Emit("entry_far_forward",
         Compare(true, "entry distance from the tip (m)", e.distance_m,
                 thr("entry_far_forward.distance_m"), kDistanceSd, e.time_s, -1),
         kHigh, ec, note);
    Emit("entry_too_close",
         Compare(false, "entry distance from the tip (m)", e.distance_m,
                 thr("entry_too_close.distance_m"), kDistanceSd, e.time_s, -1),
         kHigh, ec, note);
    Emit("moves_forward_at_entry",
         Compare(true, "CG horizontal velocity at the entry (m/s)", e.cg_vx_m_per_s,
                 thr("moves_forward_at_entry.vx_m_per_s"), kVelocitySd, e.time_s, -1),
         kMedium, ec, note);
    // The rotation at the entry against what the dive calls for.
    {
      const bool head_first = k_.dive ? k_.dive->head_first() : true;
      double nominal;
      if (k_.dive) {
        nominal = k_.dive->rotation_sign() * k_.dive->somersault_deg();
      } else {
        // The nearest rotation that enters the way this dive enters.
        const double halves = std::round(e.body_angle_deg / 180.0);
        int h = static_cast<int>(halves);
        if ((std::abs(h) % 2 == 1) != head_first) h += e.body_angle_deg / 180.0 > halves ? 1 : -1;
        nominal = 180.0 * h;
      }
      const int sign = nominal >= 0 ? 1 : -1;
      const double error = sign * (e.body_angle_deg - nominal);  // + past, - short
      const double c = ec * (k_.dive ? 1.0 : 0.85);
      Emit("rotations_incomplete",
           Compare(false, "rotation at the entry past the dive's (deg)", error,
                   -thr("rotations_incomplete.deg"), 8.0, e.time_s, -1),
           kMedium, c, note);
      Emit("over_rotates",
           Compare(true, "rotation at the entry past the dive's (deg)", error,
                   thr("over_rotates.deg"), 8.0, e.time_s, -1),
           kMedium, c, note);
      Emit("slow_rotation",
           Compare(false, "rotation at the entry past the dive's (deg)", error,
                   -thr("slow_rotation.deg"), 8.0, e.time_s, -1),
           kMedium, c, note);
      if (kickout_onset_ >= 0) {
        Emit("kickout_early",
             Compare(false, "rotation at the entry past the dive's, after a kickout (deg)", error,
                     -thr("kickout_early.deg"), 8.0, e.time_s, -1),
             kLow, c, note);
      } else if (StraightFlight()) {
        NotInAStraightFlight("kickout_early");
      } else {
        Skip("kickout_early", "no kickout seen");
      }
    }
    if (e.predicted) {
      for (const auto& f : posture) Skip(f, "the body is not seen going into the water");
      return;
    }
    const int at = std::max(0, k_.phases.entry.index - 1);
    const double c = Confidence(at);
    Emit("entry_head_up_or_arched",
         Any({Compare(false, "head angle at water contact (deg)", Head(at),
                      thr("entry_head_up_or_arched.head_deg"), kAngleSd, e.time_s, frame(at)),
              Compare(true, "hip angle at water contact (deg)", Hip(at),
                      thr("entry_head_up_or_arched.hip_deg"), kAngleSd, e.time_s, frame(at))}),
         kLow, c);
    Emit("head_tucked_at_entry",
         Compare(true, "head angle at water contact (deg)", Head(at),
                 thr("head_tucked_at_entry.head_deg"), kAngleSd, e.time_s, frame(at)),
         kLow, c);
    {
      const Landmark tip = NearLandmark(Landmark::kFingertipR);
      const Landmark shoulder = NearLandmark(Landmark::kShoulderR);
      const double behind = -(X(tip, at) - X(shoulder, at));  // toward the board is -x
      Emit(
          "hands_reach_back_at_entry",
          All({Compare(true, "fingertip behind the shoulder at water contact (m)", behind,
                       thr("hands_reach_back_at_entry.behind_m"), kDistanceSd, e.time_s, frame(at)),
               Compare(false, "hip angle at water contact (deg)", Hip(at),
                       thr("hands_reach_back_at_entry.hip_deg"), kAngleSd, e.time_s, frame(at))}),
          kLow, c);
    }
    {
      // When the hips reach the water (seen going in).
      int hip_at = -1;
      for (int i = at; i <= k_.phases.flight_end.index && i < n_ && Seen(i); ++i) {
        if (Y(Landmark::kHipR, i) <= e.water_y_m) {
          hip_at = i;
          break;
        }
      }
      if (hip_at >= 0) {
        Emit("legs_bend_at_entry",
             Compare(false, "knee angle when the hips reach the water (deg)", Knee(hip_at),
                     thr("legs_bend_at_entry.knee_deg"), kAngleSd, t(hip_at), frame(hip_at)),
             kLow, Confidence(hip_at));
      } else {
        // The hips go in unseen (the splash hides them): the last frame seen
        // with the hips within 0.3 m of the water stands for that moment.
        int last_seen = -1;
        for (int i = at; i <= k_.phases.flight_end.index && i < n_; ++i)
          if (Seen(i) && std::isfinite(Y(Landmark::kHipR, i))) last_seen = i;
        if (last_seen >= 0 && Y(Landmark::kHipR, last_seen) - e.water_y_m < 0.3) {
          Emit(
              "legs_bend_at_entry",
              Compare(false, "knee angle as the hips near the water (deg)", Knee(last_seen),
                      thr("legs_bend_at_entry.knee_deg"), kAngleSd, t(last_seen), frame(last_seen)),
              kLow, Confidence(last_seen), "the last frame before the hips go in");
        } else {
          Skip("legs_bend_at_entry", "the hips are not seen reaching the water");
        }
      }
    }
    if (!FeetFirst()) {
      Emit("entry_shoulders_not_extended",
           Compare(false, "shoulder flexion at water contact (deg)", Phi(at),
                   thr("entry_shoulders_not_extended.phi_deg"), kAngleSd, e.time_s, frame(at)),
           kLow, c, "the shoulder's elevation itself is not a landmark");
    } else {
      Skip("entry_shoulders_not_extended", "a feet-first entry");
    }
    if (FeetFirst()) {
      Emit("arches_on_entry",
           Compare(true, "hip angle at water contact (deg)", Hip(at),
                   thr("arches_on_entry.hip_deg"), kAngleSd, e.time_s, frame(at)),
           kLow, c);
    }
  }
};

VideoObservations VideoObservations::Measure(const ObservationOptions& options,
                                             const kinematics::Kinematics& k,
                                             const DiverHistory* history) {
  // The options are checked where they are read (ReadObservationOptions):
  // a threshold outside its plausible range is a config mistake, not a
  // measurement one, and tests move thresholds past the measured values.
  return ObservationBuilder(options, k, history).Build();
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
