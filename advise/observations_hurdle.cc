// Observations of the hurdle and the approach.
#include "advise/observation_builder.h"

namespace divelab::advise {

void ObservationBuilder::Hurdle() {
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
  const auto [thigh_max, thigh_at] =
      Extreme(from, td - 1, true, [&](int i) { return std::max(Thigh(i, "_r"), Thigh(i, "_l")); });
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

void ObservationBuilder::Approach() {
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

}  // namespace divelab::advise
