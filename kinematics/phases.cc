#include "kinematics/phases.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace divelab::kinematics {

void PhaseOptions::Check() const {
  if (!(toe_height_on_board_m >= 0 && toe_height_on_board_m < 0.1)) {
    throw Error(fmt::format("must be in [0, 0.1) m, got {}", toe_height_on_board_m),
                {.key = "phases.toe_height_on_board_m"});
  }
  if (!(takeoff_acceleration_tolerance_m_per_s2 > 0)) {
    throw Error(fmt::format("must be > 0, got {}", takeoff_acceleration_tolerance_m_per_s2),
                {.key = "phases.takeoff_acceleration_tolerance_m_per_s2"});
  }
  if (!(toe_contact_height_m > 0 && toe_contact_height_m < 0.3)) {
    throw Error(fmt::format("must be in (0, 0.3) m, got {}", toe_contact_height_m),
                {.key = "phases.toe_contact_height_m"});
  }
  if (min_contact_frames < 2) {
    throw Error(fmt::format("must be >= 2, got {}", min_contact_frames),
                {.key = "phases.min_contact_frames"});
  }
}

DivePhases DetectPhases(const PhaseOptions& options, const std::vector<double>& t,
                        const std::vector<long>& frame, const std::vector<double>& toe_y,
                        const std::vector<double>& board_y, const std::vector<double>& cg_ay) {
  options.Check();
  const int n = static_cast<int>(t.size());
  DivePhases phases;
  const bool board = !board_y.empty();
  const bool cg = !cg_ay.empty();
  phases.method = std::string(board ? "board" : "toes") + (cg ? "+cg" : "");
  // Height of the lower toe above its on-board height (the tip at rest is y = 0).
  std::vector<double> gap(n);
  for (int k = 0; k < n; ++k) {
    gap[k] = toe_y[k] - (board ? board_y[k] : 0.0) - options.toe_height_on_board_m;
  }
  const double h = options.toe_contact_height_m;

  // Board contact = the longest run of frames with the toes on the board.
  int best_start = -1, best_len = 0;
  for (int k = 0; k < n;) {
    if (gap[k] <= h) {
      int j = k;
      while (j < n && gap[j] <= h) ++j;
      if (j - k > best_len) {
        best_len = j - k;
        best_start = k;
      }
      k = j;
    } else {
      ++k;
    }
  }
  if (best_len < options.min_contact_frames) {
    throw Error(fmt::format("no board contact found: the toes are never within {} m of the "
                            "board surface for {} frames",
                            h, options.min_contact_frames),
                {.file = "", .key = "phases.toe_contact_height_m"},
                "check that y is in metres with the origin at the board tip (y up), or raise "
                "phases.toe_contact_height_m");
  }
  const int td = best_start;
  int to = best_start + best_len - 1;

  auto make = [&](int k, bool observed) {
    Event e;
    e.index = k;
    e.frame = frame[k];
    e.time_s = t[k];
    e.observed = observed;
    return e;
  };
  // Time between samples a and b where the toe is at its on-board height.
  auto crossing = [&](int a, int b) {
    const double ga = gap[a], gb = gap[b];
    if (ga == gb) return t[b];
    const double u = std::clamp(ga / (ga - gb), 0.0, 1.0);
    return t[a] + u * (t[b] - t[a]);
  };

  phases.touchdown = make(td, td > 0);
  if (td > 1 && gap[td - 1] > gap[td - 2] - 1e-12) {
    phases.touchdown.time_s = crossing(td - 1, td);
  } else if (td > 1) {
    // Extrapolate the toes' approach (the last two airborne samples) to the
    // on-board height: the impact time, even when noise put the sample just
    // before impact into the contact run.
    const double v = (gap[td - 1] - gap[td - 2]) / (t[td - 1] - t[td - 2]);
    const double time =
        std::clamp(t[td - 1] - gap[td - 1] / v, t[td - 1], t[std::min(n - 1, td + 1)]);
    phases.touchdown.time_s = time;
    int k = td - 1;
    while (k < n - 1 && t[k] < time - 1e-12) ++k;
    phases.touchdown.index = k;
    phases.touchdown.frame = frame[k];
  }

  // Maximum depression: lowest board tip (or lowest toe) during contact,
  // refined by a parabola through the lowest sample and its neighbours.
  const std::vector<double>& depth = board ? board_y : toe_y;
  int lowest = td;
  for (int k = td; k <= to; ++k) {
    if (depth[k] < depth[lowest]) lowest = k;
  }

  // Take-off: the earliest of three signs that the board no longer carries the diver.
  const int gap_end = to;
  phases.takeoff = make(to, to < n - 1);
  if (to < n - 1) phases.takeoff.time_s = crossing(to, to + 1);
  auto take_earlier = [&](int k, double time) {
    if (time < phases.takeoff.time_s) {
      to = k;
      phases.takeoff = make(k, true);
      phases.takeoff.time_s = time;
    }
  };
  if (board && to < n - 1) {
    // (1) The toes rise through the board's rest level: a board can only push
    // the diver up to its equilibrium (the thesis's second criterion); past it
    // the tip may still rise with the feet, so the toe-board gap opens late.
    for (int k = lowest + 1; k <= gap_end; ++k) {
      const double above_rest = toe_y[k] - options.toe_height_on_board_m;
      if (above_rest > h) {
        const double a = toe_y[k - 1] - options.toe_height_on_board_m;
        const double u = a == above_rest ? 1.0 : std::clamp(a / (a - above_rest), 0.0, 1.0);
        const double time = t[k - 1] + u * (t[k] - t[k - 1]);
        take_earlier(t[k] <= time ? k : k - 1, time);
        break;
      }
    }
  }
  if (cg && gap_end < n - 1) {
    // (2) The contact force reaches zero (the first criterion): the CG
    // acceleration comes down to the free-fall value measured just after the
    // toes are clear (which absorbs a bias from the anthropometric table).
    const int w0 = gap_end + 1, w1 = std::min(n - 1, gap_end + 10);
    double mean = 0, sq = 0;
    for (int k = w0; k <= w1; ++k) mean += cg_ay[k] / (w1 - w0 + 1);
    for (int k = w0; k <= w1; ++k) sq += (cg_ay[k] - mean) * (cg_ay[k] - mean) / (w1 - w0 + 1);
    const double tol =
        std::max(options.takeoff_acceleration_tolerance_m_per_s2, 3.0 * std::sqrt(sq));
    int k = gap_end;
    while (k > lowest && cg_ay[k] - mean <= tol) --k;
    if (k < gap_end && k > lowest) {
      // Zero of the excess acceleration between k and k + 1 (linear).
      const double e0 = cg_ay[k] - mean, e1 = cg_ay[k + 1] - mean;
      const double u = e0 > e1 ? std::clamp(e0 / (e0 - e1), 0.0, 1.0) : 1.0;
      const double time = t[k] + u * (t[k + 1] - t[k]);
      take_earlier(u < 1.0 ? k : k + 1, time);
    }
  }
  if (td == 0) phases.warnings.push_back("the recording starts with the feet on the board");
  if (gap_end == n - 1) phases.warnings.push_back("the recording ends before the take-off");
  phases.max_depression = make(lowest, lowest > td && lowest < to);
  if (lowest > 0 && lowest < n - 1) {
    const double y0 = depth[lowest - 1], y1 = depth[lowest], y2 = depth[lowest + 1];
    const double denom = y0 - 2 * y1 + y2;
    if (denom > 0) {
      const double u = std::clamp(0.5 * (y0 - y2) / denom, -0.5, 0.5);
      const double dt = u >= 0 ? t[lowest + 1] - t[lowest] : t[lowest] - t[lowest - 1];
      phases.max_depression.time_s = t[lowest] + u * dt;
    }
  }

  // Hurdle flight: the airborne run just before touchdown.
  int hs = td;
  while (hs > 0 && gap[hs - 1] > h) --hs;
  if (hs == td) {
    phases.hurdle_start = make(td, false);
  } else {
    phases.hurdle_start = make(hs, hs > 0);
    if (hs > 0) phases.hurdle_start.time_s = crossing(hs - 1, hs);
    if (hs == 0) phases.warnings.push_back("the hurdle flight starts before the first frame");
  }
  phases.flight_end = make(n - 1, false);
  for (int k = gap_end + 1; k < n; ++k) {
    if (gap[k] <= h) {  // landed on the board again (a jump series) or data ends
      phases.flight_end = make(k - 1, true);
      break;
    }
  }
  return phases;
}

std::string PhaseAt(const DivePhases& p, int k) {
  if (k < p.hurdle_start.index) return "before";
  if (k < p.touchdown.index) return "hurdle";
  if (k <= p.takeoff.index) return "contact";
  if (k <= p.flight_end.index) return "flight";
  return "after";
}

}  // namespace divelab::kinematics
