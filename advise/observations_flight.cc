// Observations of the kickout, the position held in the air and the flight (the pike, the tuck, the
// stretch, the jump).
#include "advise/observation_builder.h"

namespace divelab::advise {

void ObservationBuilder::FindKickout() {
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

void ObservationBuilder::Position() {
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
    for (const char* f :
         {"layout_position", "pike_position", "tuck_position", "closed_pike", "semi_closed_pike"}) {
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
  // The three forms, measured at that frame; a pike takes one of them.
  struct Form {
    const char* fact;
    Test test;
    double base;
    std::string note;
  };
  std::vector<Form> forms;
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
      forms.push_back(
          {"open_pike",
           Compare(false, "near arm's image length in the pike, share of its full length",
                   arm(at) / full, thr("open_pike.max_arm_length_fraction"), 0.1, t(at), frame(at)),
           kLow, "side-view proxy: arms out to the sides look short"});
    }
  }
  const Landmark tip = NearLandmark(Landmark::kFingertipR), ankle = NearLandmark(Landmark::kAnkleR);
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
  forms.push_back({"closed_pike",
                   All({Compare(false, "wrist to knee in the pike (m)", wrist_knee,
                                thr("closed_pike.max_wrist_knee_m"), kDistanceSd, t(at), frame(at)),
                        Compare(false, "elbow in the pike (deg)", Elbow(at),
                                thr("closed_pike.max_elbow_deg"), kAngleSd, t(at), frame(at))}),
                   kMedium, ""});
  forms.push_back(
      {"semi_closed_pike",
       All({Compare(false, "fingertip to the lower leg in the pike (m)", tip_leg,
                    thr("semi_closed_pike.max_fingertip_leg_m"), kDistanceSd, t(at), frame(at)),
            Compare(true, "elbow in the pike (deg)", Elbow(at),
                    thr("semi_closed_pike.min_elbow_deg"), kAngleSd, t(at), frame(at))}),
       kMedium, ""});
  // Measured as none of them, the pike is the one it came nearest (the
  // smallest margin past its thresholds), as sure as it is nearer than the
  // next: the forms divide the pikes among them, and a pike read as none
  // would leave the dive outside the knowledge base.
  std::vector<Form*> measured;
  for (Form& f : forms)
    if (f.test.evidence.value && std::isfinite(*f.test.evidence.value)) measured.push_back(&f);
  const bool none = !measured.empty() && std::none_of(measured.begin(), measured.end(),
                                                      [](const Form* f) { return f->test.value; });
  if (none) {
    std::sort(measured.begin(), measured.end(),
              [](const Form* a, const Form* b) { return a->test.margin < b->test.margin; });
    Form& nearest = *measured.front();
    nearest.test.value = true;
    nearest.test.margin =
        measured.size() > 1 ? measured[1]->test.margin - nearest.test.margin : 0.0;
    nearest.note = "the nearest of the pike's three forms; measured as none of them";
  }
  for (const Form& f : forms) Emit(f.fact, f.test, f.base, Confidence(at), f.note);
}

void ObservationBuilder::Flight() {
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
    const auto [hip_max, hip_at] = Extreme(from, flight_end_, true, [&](int i) { return Hip(i); });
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
                   thr("lower_back_arches_near_entry.hip_deg"), kAngleSd, t(hip_at), frame(hip_at)),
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

void ObservationBuilder::Kickout() {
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
void ObservationBuilder::Stretch(int end, bool after_kickout) {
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

void ObservationBuilder::Jump() {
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

}  // namespace divelab::advise
