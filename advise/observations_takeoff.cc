// Observations of the take-off: the arms, the trunk and the legs as the diver leaves the board.
#include "advise/observation_builder.h"

namespace divelab::advise {

void ObservationBuilder::Takeoff() {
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
    Emit(
        "throws_with_straight_arms",
        Compare(true, "smallest elbow angle in the throw (deg)", throw_elbow,
                thr("throws_with_straight_arms.elbow_deg"), kAngleSd, t(throw_at), frame(throw_at)),
        kMedium, Confidence(IndexAt(tt - 0.1), IndexAt(tt + 0.15)));
  Emit(
      "takeoff_arms_behind_head",
      Any({Compare(true, "shoulder flexion at take-off (deg)", mean3([&](int i) { return Phi(i); }),
                   thr("takeoff_arms_behind_head.phi_deg"), kAngleSd, tt, tf),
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
       All({Compare(true, "hip angle at take-off (deg)", hip, thr("takeoff_full_extension.hip_deg"),
                    kAngleSd, tt, tf),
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
    const int sign =
        k_.dive ? k_.dive->rotation_sign() : (k_.rotation.mean_flight_rate_deg_per_s >= 0 ? 1 : -1);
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
           Compare(false, "start of the pike or tuck before the arms reach overhead (s)", -1.0, 0.0,
                   kTimeSd, t(bend), frame(bend)),
           kMedium, Confidence(bend));
    } else if (StraightFlight()) {
      NotInAStraightFlight("aerial_before_reach");
    } else {
      Skip("aerial_before_reach", "no pike or tuck after the take-off");
    }
  }
}

}  // namespace divelab::advise
