// Observations of the entry: the body going into the water.
#include "advise/observation_builder.h"

namespace divelab::advise {

void ObservationBuilder::Entry() {
  static const std::vector<std::string> posture = {"entry_head_up_or_arched", "legs_bend_at_entry",
                                                   "head_tucked_at_entry",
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
    double nominal;
    if (k_.dive) {
      nominal = k_.dive->rotation_sign() * k_.dive->somersault_deg();
    } else {
      // The nearest rotation that enters the way this dive entered: head
      // first when a hand or the head reached the water first, feet first
      // when a foot or a leg did (a jump), either when the point is not known.
      using L = Landmark;
      const std::optional<L> p = LandmarkFromName(e.point);
      const auto is = [&](std::initializer_list<L> ls) {
        return p && std::find(ls.begin(), ls.end(), *p) != ls.end();
      };
      const bool head_first = is({L::kFingertipR, L::kFingertipL, L::kWristR, L::kWristL,
                                  L::kElbowR, L::kElbowL, L::kEarR, L::kShoulderR, L::kShoulderL});
      const bool feet_first =
          is({L::kToeR, L::kToeL, L::kAnkleR, L::kAnkleL, L::kKneeR, L::kKneeL, L::kHipR});
      const double halves = std::round(e.body_angle_deg / 180.0);
      int h = static_cast<int>(halves);
      if ((head_first || feet_first) && (std::abs(h) % 2 == 1) != head_first)
        h += e.body_angle_deg / 180.0 > halves ? 1 : -1;
      nominal = 180.0 * h;
    }
    const int sign = nominal >= 0 ? 1 : -1;
    // The attitude at the entry is known within one turn (-180..180): a
    // forward dive a little past head-down reads near -180, which is 7
    // degrees past 180, not 353 short of it. Whole turns are judged by
    // multiple_rotations.
    const double error =
        sign * std::remainder(e.body_angle_deg - nominal, 360.0);  // + past, - short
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
    Emit("hands_reach_back_at_entry",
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
        Emit("legs_bend_at_entry",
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
         Compare(true, "hip angle at water contact (deg)", Hip(at), thr("arches_on_entry.hip_deg"),
                 kAngleSd, e.time_s, frame(at)),
         kLow, c);
  }
}

}  // namespace divelab::advise
