// Observations of the board work: the press, the depression and the timing with the board.
#include "advise/observation_builder.h"

namespace divelab::advise {

void ObservationBuilder::Board() {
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

}  // namespace divelab::advise
