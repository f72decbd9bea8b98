#include "kinematics/phases.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/numeric.h"

namespace divelab::kinematics {

const char* ApproachName(Approach approach) {
  switch (approach) {
    case Approach::kAuto:
      return "auto";
    case Approach::kHurdle:
      return "hurdle";
    case Approach::kStanding:
      return "standing";
  }
  return "auto";
}

const char* SurfaceName(Surface surface) {
  return surface == Surface::kFloor ? "floor" : "springboard";
}

void PhaseOptions::Check() const {
  if (!(toe_height_on_board_m >= 0 && toe_height_on_board_m < 0.1)) {
    throw Error(fmt::format("must be in [0, 0.1) m, got {}", toe_height_on_board_m),
                {.key = "phases.toe_height_on_board_m"});
  }
  if (!(takeoff_acceleration_tolerance_m_per_s2 > 0 &&
        takeoff_acceleration_tolerance_m_per_s2 <= 20)) {
    throw Error(
        fmt::format("must be in (0, 20] m/s^2, got {}", takeoff_acceleration_tolerance_m_per_s2),
        {.key = "phases.takeoff_acceleration_tolerance_m_per_s2"});
  }
  if (!(toe_contact_height_m > 0 && toe_contact_height_m < 0.3)) {
    throw Error(fmt::format("must be in (0, 0.3) m, got {}", toe_contact_height_m),
                {.key = "phases.toe_contact_height_m"});
  }
  if (min_contact_frames < 2 || min_contact_frames > 1000) {
    throw Error(fmt::format("must be in [2, 1000], got {}", min_contact_frames),
                {.key = "phases.min_contact_frames"});
  }
  if (!(min_board_depression_m > 0 && min_board_depression_m <= 0.5)) {
    throw Error(fmt::format("must be in (0, 0.5] m, got {}", min_board_depression_m),
                {.key = "phases.min_board_depression_m"});
  }
  if (!(board_rest_tolerance_m > 0 && board_rest_tolerance_m < min_board_depression_m)) {
    throw Error(fmt::format("must be in (0, phases.min_board_depression_m) m, got {}",
                            board_rest_tolerance_m),
                {.key = "phases.board_rest_tolerance_m"});
  }
  if (!(board_takeoff_lift_m == -1.0 ||
        (board_takeoff_lift_m >= 0 && board_takeoff_lift_m <= 0.1))) {
    throw Error(
        fmt::format("must be -1 (from the board) or in [0, 0.1] m, got {}", board_takeoff_lift_m),
        {.key = "phases.board_takeoff_lift_m"});
  }
  if (!(max_toe_beyond_tip_m >= 0 && max_toe_beyond_tip_m <= 2)) {
    throw Error(fmt::format("must be in [0, 2] m, got {}", max_toe_beyond_tip_m),
                {.key = "phases.max_toe_beyond_tip_m"});
  }
  if (!(max_board_depression_m > toe_contact_height_m && max_board_depression_m <= 2)) {
    throw Error(fmt::format("must be in (phases.toe_contact_height_m, 2] m, got {}",
                            max_board_depression_m),
                {.key = "phases.max_board_depression_m"});
  }
}

namespace {

class Detector {
 public:
  Detector(const PhaseOptions& o, const PhaseInputs& in)
      : o_(o), in_(in), n_(static_cast<int>(in.time_s.size())) {}

  DivePhases Run() {
    if (static_cast<int>(in_.frame.size()) != n_ || static_cast<int>(in_.toe_y_m.size()) != n_) {
      throw InternalError("DetectPhases: inputs of different lengths");
    }
    const bool cg = static_cast<int>(in_.cg_ay_m_per_s2.size()) == n_;
    if (o_.surface == Surface::kFloor) {
      p_.method = cg ? "floor+cg" : "floor";
      FromToes(cg);
    } else if (BoardUsable()) {
      p_.method = cg ? "board+cg" : "board";
      FromBoard(cg);
    } else {
      p_.method = cg ? "toes+cg" : "toes";
      FromToes(cg);
    }
    return std::move(p_);
  }

 private:
  const PhaseOptions& o_;
  const PhaseInputs& in_;
  const int n_;
  DivePhases p_;

  double t(int k) const { return in_.time_s[static_cast<size_t>(k)]; }
  double Lift() const { return std::max(0.0, o_.board_takeoff_lift_m); }

  Event Make(int k, bool observed) const {
    Event e;
    e.index = k;
    e.frame = in_.frame[static_cast<size_t>(k)];
    e.time_s = t(k);
    e.observed = observed;
    return e;
  }
  // The event at `time`, indexed by the first sample at or after it.
  Event MakeAt(double time, bool observed) const {
    int k = 0;
    while (k < n_ - 1 && t(k) < time - 1e-12) ++k;
    Event e = Make(k, observed);
    e.time_s = time;
    return e;
  }
  // Where v crosses `level` between samples a and b (linear).
  double Crossing(const std::vector<double>& v, int a, int b, double level) const {
    const double va = v[static_cast<size_t>(a)] - level, vb = v[static_cast<size_t>(b)] - level;
    if (va == vb) return t(b);
    const double u = std::clamp(va / (va - vb), 0.0, 1.0);
    return t(a) + u * (t(b) - t(a));
  }

  bool BoardUsable() const {
    if (static_cast<int>(in_.board_y_m.size()) != n_) return false;
    double lowest = 0;
    for (double y : in_.board_y_m)
      if (std::isfinite(y)) lowest = std::min(lowest, y);
    return lowest < -o_.min_board_depression_m;
  }

  // Maximum depression refined by a parabola through the lowest sample and its neighbours.
  void SetMaxDepression(const std::vector<double>& depth, int lowest, int from, int to) {
    p_.max_depression = Make(lowest, lowest > from && lowest < to);
    if (lowest > 0 && lowest < n_ - 1) {
      const double y0 = depth[static_cast<size_t>(lowest - 1)];
      const double y1 = depth[static_cast<size_t>(lowest)];
      const double y2 = depth[static_cast<size_t>(lowest + 1)];
      const double denom = y0 - 2 * y1 + y2;
      if (std::isfinite(denom) && denom > 0) {
        const double u = std::clamp(0.5 * (y0 - y2) / denom, -0.5, 0.5);
        const double dt = u >= 0 ? t(lowest + 1) - t(lowest) : t(lowest) - t(lowest - 1);
        p_.max_depression.time_s = t(lowest) + u * dt;
      }
    }
  }

  // The time the contact force reaches zero, seen as the CG acceleration
  // coming down to the free-fall value measured just after `after` (which
  // absorbs a bias of the anthropometric table); NaN when the recoil shows no
  // clear excess acceleration.
  double CgTakeoff(int lowest, int after) const {
    const auto& a = in_.cg_ay_m_per_s2;
    if (after >= n_ - 1) return std::nan("");
    const int w0 = after + 1, w1 = std::min(n_ - 1, after + 10);
    // The free fall's level and spread over the first frames in the air, by
    // the median and the median absolute deviation: a pose model's misread
    // leg in one of them (a decimetre in a frame) would widen a standard
    // deviation enough to walk the take-off back into the press.
    std::vector<double> air;
    for (int k = w0; k <= w1; ++k) {
      if (std::isfinite(a[static_cast<size_t>(k)])) air.push_back(a[static_cast<size_t>(k)]);
    }
    if (air.size() < 3) return std::nan("");
    const double mean = Median(air);
    for (double& v : air) v = std::abs(v - mean);
    const double spread = 1.4826 * Median(air);
    const double tol = std::max(o_.takeoff_acceleration_tolerance_m_per_s2, 3.0 * spread);
    int k = after;
    while (k > lowest && std::isfinite(a[static_cast<size_t>(k)]) &&
           a[static_cast<size_t>(k)] - mean <= tol) {
      --k;
    }
    if (!(k < after && k > lowest) || !std::isfinite(a[static_cast<size_t>(k)])) {
      return std::nan("");
    }
    const double e0 = a[static_cast<size_t>(k)] - mean, e1 = a[static_cast<size_t>(k + 1)] - mean;
    const double u = e0 > e1 ? std::clamp(e0 / (e0 - e1), 0.0, 1.0) : 1.0;
    return t(k) + u * (t(k + 1) - t(k));
  }

  double FrameStep() const { return n_ > 1 ? (t(n_ - 1) - t(0)) / (n_ - 1) : 0.01; }

  // ---- board ---------------------------------------------------------------

  void FromBoard(bool cg) {
    const auto& b = in_.board_y_m;
    const double tol = o_.board_rest_tolerance_m;
    int lowest = -1;
    for (int k = 0; k < n_; ++k) {
      if (std::isfinite(b[static_cast<size_t>(k)]) &&
          (lowest < 0 || b[static_cast<size_t>(k)] < b[static_cast<size_t>(lowest)])) {
        lowest = k;
      }
    }
    // The loaded run that holds the lowest point; an unloaded sample before it
    // means the diver landed from the air (a hurdle).
    int first_loaded = lowest;
    while (first_loaded > 0 && !(b[static_cast<size_t>(first_loaded - 1)] >= -tol)) --first_loaded;
    const bool unloaded_before = first_loaded > 0;
    p_.approach = o_.approach != Approach::kAuto ? o_.approach
                  : unloaded_before              ? Approach::kHurdle
                                                 : Approach::kStanding;

    // Take-off: the tip rises through its rest level (plus the lift).
    int after = -1;
    for (int k = lowest + 1; k < n_; ++k) {
      if (std::isfinite(b[static_cast<size_t>(k)]) && b[static_cast<size_t>(k)] >= Lift()) {
        after = k;
        break;
      }
    }
    if (after < 0) {
      p_.takeoff = Make(n_ - 1, false);
      p_.warnings.push_back("the recording ends before the take-off");
    } else {
      double time = Crossing(b, after - 1, after, Lift());
      if (cg) {
        // A point contact cannot leave a board still below its rest level (it
        // pushes the feet up), so the departure lies between the tip's rest
        // crossing and the lift crossing. The lift rests on the board's
        // effective mass, known only roughly: where the CG's return to free
        // fall falls inside that window it places the departure better. An
        // earlier CG time is the smoothing rounding the kink, not a departure.
        int k0 = after;
        while (k0 > lowest + 1 && std::isfinite(b[static_cast<size_t>(k0 - 1)]) &&
               b[static_cast<size_t>(k0 - 1)] >= -tol) {
          --k0;
        }
        const double t_rest = Crossing(b, k0 - 1, k0, -tol);
        const double t_cg = CgTakeoff(lowest, after);
        if (std::isfinite(t_cg) && std::isfinite(t_rest) && t_cg >= t_rest && t_cg < time) {
          time = t_cg;
        }
      }
      p_.takeoff = MakeAt(time, true);
      // The take-off sample is the last one on the board.
      if (p_.takeoff.index > 0 && t(p_.takeoff.index) > time + 1e-12) {
        p_.takeoff = Make(p_.takeoff.index - 1, true);
        p_.takeoff.time_s = time;
      }
    }

    if (p_.approach == Approach::kHurdle) {
      if (!unloaded_before) {
        p_.touchdown = Make(0, false);
        p_.warnings.push_back("the recording starts with the feet on the board");
      } else {
        p_.touchdown = MakeAt(BoardTouchdown(first_loaded), true);
      }
      p_.press_start = p_.touchdown;
      // The hurdle flight: back to where the board was last loaded before it
      // (the press-off of the hurdle), else the start of the recording.
      int hs = first_loaded - 1;
      while (hs > 0 && b[static_cast<size_t>(hs - 1)] >= -tol) --hs;
      p_.hurdle_start = Make(hs, hs > 0);
      if (hs > 0) p_.hurdle_start.time_s = Crossing(b, hs - 1, hs, -tol);
      if (hs == 0 && unloaded_before)
        p_.warnings.push_back("the hurdle flight starts before the first frame");
    } else {
      // The final press starts at the last top of the board before its lowest point.
      int start = lowest;
      while (start > 0 && std::isfinite(b[static_cast<size_t>(start - 1)]) &&
             b[static_cast<size_t>(start - 1)] >= b[static_cast<size_t>(start)]) {
        --start;
      }
      p_.press_start = Make(start, start > 0);
      p_.touchdown = Make(0, false);
      p_.hurdle_start = Make(0, false);
    }
    SetMaxDepression(b, lowest, p_.contact_start().index, p_.takeoff.index);
    p_.flight_end = Make(n_ - 1, false);
    if (after >= 0) FindLanding(p_.takeoff.index);
  }

  // Touchdown: a quadratic through the first three loaded samples (as measured;
  // more would reach into the depression, whose jerk the quadratic cannot follow),
  // followed back to the unloaded level.
  double BoardTouchdown(int first_loaded) const {
    const auto& raw =
        static_cast<int>(in_.board_raw_y_m.size()) == n_ ? in_.board_raw_y_m : in_.board_y_m;
    const double tol = o_.board_rest_tolerance_m;
    double rest = 0;
    int m = 0;
    for (int k = first_loaded - 1; k >= 0 && k >= first_loaded - 10; --k) {
      const double y = raw[static_cast<size_t>(k)];
      if (std::isfinite(y) && std::abs(y) <= tol) rest += y, ++m;
    }
    rest = m > 0 ? rest / m : 0.0;
    std::vector<int> use;
    for (int k = first_loaded; k < n_ && use.size() < 3; ++k) {
      if (std::isfinite(raw[static_cast<size_t>(k)])) use.push_back(k);
    }
    const double fallback = Crossing(in_.board_y_m, first_loaded - 1, first_loaded, rest - tol);
    if (use.size() < 3) return fallback;
    const double t0 = t(first_loaded);
    Eigen::MatrixXd a(static_cast<Eigen::Index>(use.size()), 3);
    Eigen::VectorXd y(static_cast<Eigen::Index>(use.size()));
    for (size_t i = 0; i < use.size(); ++i) {
      const double tau = t(use[i]) - t0;
      a(static_cast<Eigen::Index>(i), 0) = 1;
      a(static_cast<Eigen::Index>(i), 1) = tau;
      a(static_cast<Eigen::Index>(i), 2) = tau * tau;
      y(static_cast<Eigen::Index>(i)) = raw[static_cast<size_t>(use[i])] - rest;
    }
    const Eigen::Vector3d c = a.colPivHouseholderQr().solve(y);
    // The root of c0 + c1 tau + c2 tau^2 = 0 just before the first loaded sample.
    const double lo = t(first_loaded - 1) - t0 - 1e-9;
    double root = std::nan("");
    if (std::abs(c(2)) < 1e-12) {
      if (c(1) != 0) root = -c(0) / c(1);
    } else {
      const double disc = c(1) * c(1) - 4 * c(2) * c(0);
      if (disc >= 0) {
        const double s = std::sqrt(disc);
        for (double r : {(-c(1) - s) / (2 * c(2)), (-c(1) + s) / (2 * c(2))}) {
          if (r >= lo && r <= 1e-9 && (!std::isfinite(root) || r > root)) root = r;
        }
      }
    }
    if (!std::isfinite(root) || root < lo || root > 1e-9) return fallback;
    return t0 + root;
  }

  // A jump series: the toes come down onto the board again after the flight
  // and load it (the tip goes down as at the touchdown). Toes passing the
  // board's level beyond its end are a diver going into the water close to it.
  void FindLanding(int takeoff) {
    const double h = o_.toe_contact_height_m;
    const auto& b = in_.board_y_m;
    bool airborne = false;
    for (int k = takeoff + 1; k < n_; ++k) {
      const double gap = Gap(k);
      if (!std::isfinite(gap)) continue;
      if (gap > 3 * h) airborne = true;
      const bool on_board = static_cast<int>(in_.toe_x_m.size()) != n_ ||
                            !std::isfinite(in_.toe_x_m[static_cast<size_t>(k)]) ||
                            in_.toe_x_m[static_cast<size_t>(k)] <= 0.05;
      if (!(airborne && gap <= h && gap >= -o_.max_board_depression_m && on_board)) continue;
      for (int j = k; j < std::min(n_, k + 10); ++j) {
        if (std::isfinite(b[static_cast<size_t>(j)]) &&
            b[static_cast<size_t>(j)] < -o_.min_board_depression_m) {
          p_.flight_end = Make(k - 1, true);
          return;
        }
      }
    }
  }

  // ---- toes ----------------------------------------------------------------

  double Gap(int k) const {
    const bool board =
        o_.surface != Surface::kFloor && static_cast<int>(in_.board_y_m.size()) == n_;
    const double board_y = board && std::isfinite(in_.board_y_m[static_cast<size_t>(k)])
                               ? in_.board_y_m[static_cast<size_t>(k)]
                               : 0.0;
    return in_.toe_y_m[static_cast<size_t>(k)] - board_y - o_.toe_height_on_board_m;
  }
  bool OverBoard(int k) const {
    if (o_.surface == Surface::kFloor) return true;  // the floor has no end
    if (o_.max_toe_beyond_tip_m <= 0 || static_cast<int>(in_.toe_x_m.size()) != n_) return true;
    const double x = in_.toe_x_m[static_cast<size_t>(k)];
    return !std::isfinite(x) || x <= o_.max_toe_beyond_tip_m;
  }
  bool OnBoard(int k) const {
    const double g = Gap(k);
    return std::isfinite(g) && g <= o_.toe_contact_height_m && g >= -o_.max_board_depression_m &&
           OverBoard(k);
  }
  // Toes below the board's reach for a moment between samples on the
  // board: the bottom of a deep press read a few centimetres low (a pose
  // model at 25 fps in a small picture reads it low for four frames), not a
  // diver in the water, who does not come back up onto the board. A moment
  // is at most a quarter of a second from the last sample on the board to
  // the next (about half a press), or two samples where the times are not
  // known.
  bool DeeperForAMoment(int k) const {
    const auto deeper = [&](int j) {
      const double g = Gap(j);
      return std::isfinite(g) && g < -o_.max_board_depression_m && OverBoard(j);
    };
    if (!deeper(k)) return false;
    int first = k, after = k + 1;
    while (first > 0 && deeper(first - 1)) --first;
    while (after < n_ && deeper(after)) ++after;
    if (first == 0 || after >= n_ || !OnBoard(first - 1) || !OnBoard(after)) return false;
    constexpr double kMoment_s = 0.25;
    if (static_cast<int>(in_.time_s.size()) == n_) {
      return in_.time_s[static_cast<size_t>(after)] - in_.time_s[static_cast<size_t>(first - 1)] <=
             kMoment_s + 1e-9;
    }
    return after - first <= 2;
  }

  void FromToes(bool cg) {
    const double h = o_.toe_contact_height_m;
    std::vector<double> gap(static_cast<size_t>(n_));
    for (int k = 0; k < n_; ++k) gap[static_cast<size_t>(k)] = Gap(k);
    // Board contact = the longest run of frames with the toes on the board;
    // on the floor, the run before the longest time in the air (standing
    // after the landing is no take-off).
    int best_start = -1, best_len = 0;
    if (o_.surface == Surface::kFloor) {
      FloorContact(&best_start, &best_len);
    } else {
      for (int k = 0; k < n_;) {
        if (OnBoard(k)) {
          int j = k;
          while (j < n_ && (OnBoard(j) || DeeperForAMoment(j))) ++j;
          if (j - k > best_len) {
            best_len = j - k;
            best_start = k;
          }
          k = j;
        } else {
          ++k;
        }
      }
    }
    if (best_len < o_.min_contact_frames && o_.surface == Surface::kFloor) {
      throw Error(fmt::format("no jump found: the toes are never off the floor after {} frames "
                              "on it (within {} m of y = 0)",
                              o_.min_contact_frames, h),
                  {.key = "phases.toe_contact_height_m"},
                  "check that y is in metres with the origin on the floor (y up), that the "
                  "recording holds a take-off, or that dive.surface is right");
    }
    if (o_.surface == Surface::kFloor) WarnOfAFloorThatGives(gap, best_start, best_len);
    if (best_len < o_.min_contact_frames) {
      throw Error(fmt::format("no board contact found: the toes are never within {} m of the "
                              "board surface for {} frames",
                              h, o_.min_contact_frames),
                  {.key = "phases.toe_contact_height_m"},
                  "check that y is in metres with the origin at the board tip (y up), or raise "
                  "phases.toe_contact_height_m");
    }
    const int td = best_start;
    int to = best_start + best_len - 1;
    const int gap_end = to;

    // Maximum depression: lowest toe during contact; on the floor, where
    // the toes stay put, the bottom of the CG's dip.
    const bool floor = o_.surface == Surface::kFloor;
    const auto& depth =
        floor && static_cast<int>(in_.cg_y_m.size()) == n_ ? in_.cg_y_m : in_.toe_y_m;
    int lowest = td;
    for (int k = td; k <= to; ++k) {
      if (depth[static_cast<size_t>(k)] < depth[static_cast<size_t>(lowest)]) lowest = k;
    }

    // Standing or hurdle: the contact run starting with the recording and a CG
    // at rest at the start means the diver was standing.
    Approach approach = o_.approach;
    if (approach == Approach::kAuto && floor) approach = Approach::kStanding;
    if (approach == Approach::kAuto) {
      approach = Approach::kHurdle;
      if (td == 0 && static_cast<int>(in_.cg_vy_m_per_s.size()) == n_) {
        double speed = 0;
        const int m = std::min(lowest, 10);
        for (int k = 0; k < std::max(m, 1); ++k)
          speed = std::max(speed, std::abs(in_.cg_vy_m_per_s[static_cast<size_t>(k)]));
        if (m >= 3 && speed < 0.3) approach = Approach::kStanding;
      }
    }
    p_.approach = approach;

    p_.takeoff = Make(to, to < n_ - 1);
    // The toes ride the board's tip up to the lift where a board of its
    // effective mass can no longer follow a diver in free fall (FromBoard's
    // departure); a floor does not move.
    if (to < n_ - 1) p_.takeoff.time_s = Crossing(gap, to, to + 1, floor ? 0.0 : Lift());
    if (cg && gap_end < n_ - 1) {
      const double time = CgTakeoff(lowest, gap_end);
      // As on a tracked board (FromBoard): the toes ride the board, and a
      // point contact cannot leave it below its rest level, so the CG's
      // return to free fall counts between the toes' rise through that level
      // and their leaving it. Earlier is the smoothing rounding the kink, or
      // a noisy CG's acceleration taken for free fall back into the press
      // (a back dive's take-off 0.18 s early, at 100 fps without a board
      // track; a 25 fps pike's a frame early).
      const double tol = o_.board_rest_tolerance_m;
      int k0 = gap_end;
      while (k0 > lowest + 1 && std::isfinite(gap[static_cast<size_t>(k0 - 1)]) &&
             gap[static_cast<size_t>(k0 - 1)] >= -tol) {
        --k0;
      }
      const double t_rest = k0 > lowest + 1 ? Crossing(gap, k0 - 1, k0, -tol) : t(lowest);
      if (std::isfinite(time) && std::isfinite(t_rest) && time >= t_rest &&
          time < p_.takeoff.time_s) {
        p_.takeoff = MakeAt(time, true);
        if (p_.takeoff.index > 0 && t(p_.takeoff.index) > time + 1e-12) {
          p_.takeoff = Make(p_.takeoff.index - 1, true);
          p_.takeoff.time_s = time;
        }
        to = p_.takeoff.index;
      }
    }
    if (gap_end == n_ - 1) p_.warnings.push_back("the recording ends before the take-off");

    if (approach == Approach::kStanding) {
      const auto& y = static_cast<int>(in_.cg_y_m.size()) == n_ ? in_.cg_y_m : in_.toe_y_m;
      int low_cg = td;
      for (int k = td; k <= lowest; ++k)
        if (y[static_cast<size_t>(k)] < y[static_cast<size_t>(low_cg)]) low_cg = k;
      int start = low_cg;
      while (start > td && y[static_cast<size_t>(start - 1)] >= y[static_cast<size_t>(start)]) {
        --start;
      }
      p_.press_start = Make(start, start > 0);
      p_.touchdown = Make(td, false);
      p_.hurdle_start = Make(td, false);
    } else {
      p_.touchdown = Make(td, td > 0);
      if (td > 1 && gap[static_cast<size_t>(td - 1)] > gap[static_cast<size_t>(td - 2)] - 1e-12) {
        p_.touchdown.time_s = Crossing(gap, td - 1, td, 0.0);
      } else if (td > 1) {
        // Extrapolate the toes' approach (the last two airborne samples) to the
        // on-board height: the impact time, even when noise put the sample just
        // before impact into the contact run.
        const double v = (gap[static_cast<size_t>(td - 1)] - gap[static_cast<size_t>(td - 2)]) /
                         (t(td - 1) - t(td - 2));
        const double time = std::clamp(t(td - 1) - gap[static_cast<size_t>(td - 1)] / v, t(td - 1),
                                       t(std::min(n_ - 1, td + 1)));
        p_.touchdown = MakeAt(time, true);
      }
      if (td == 0) p_.warnings.push_back("the recording starts with the feet on the board");
      p_.press_start = p_.touchdown;
      // Hurdle flight: the airborne run just before touchdown.
      int hs = td;
      while (hs > 0 && gap[static_cast<size_t>(hs - 1)] > h) --hs;
      if (hs == td) {
        p_.hurdle_start = Make(td, false);
      } else {
        p_.hurdle_start = Make(hs, hs > 0);
        if (hs > 0) p_.hurdle_start.time_s = Crossing(gap, hs - 1, hs, h);
        if (hs == 0) p_.warnings.push_back("the hurdle flight starts before the first frame");
      }
    }
    SetMaxDepression(depth, lowest, p_.contact_start().index, to);
    p_.flight_end = Make(n_ - 1, false);
    p_.landing = Make(n_ - 1, false);
    for (int k = gap_end + 1; k < n_; ++k) {
      if (OnBoard(k)) {  // landed on the board again (a jump series), or on the floor
        p_.flight_end = Make(k - 1, true);
        if (o_.surface == Surface::kFloor) p_.landing = Landing(gap, k);
        break;
      }
    }
    if (o_.surface == Surface::kFloor && !p_.landing.observed)
      p_.warnings.push_back("the recording ends before the landing");
  }

  // A floor does not give: toes well below it for several frames on it (a
  // springboard's press analysed as a floor, or a floor that is not y = 0)
  // make every number of the jump suspect, though they still come out.
  // 0.15 m is three times the worst toe noise seen on a rendered jump.
  void WarnOfAFloorThatGives(const std::vector<double>& gap, int start, int length) {
    constexpr double kGive_m = 0.15;
    int below = 0, lowest = start;
    for (int k = start; k < start + length; ++k) {
      const double g = gap[static_cast<size_t>(k)];
      if (g < -kGive_m) ++below;
      if (g < gap[static_cast<size_t>(lowest)]) lowest = k;
    }
    if (below < 3) return;
    p_.warnings.push_back(fmt::format(
        "the toes go {:.2f} m below the floor while on it (at {:.2f} s), which a floor does not "
        "do: a springboard (set dive.surface: springboard), or the floor is not at y = 0 (check "
        "the calibration's origin)",
        -gap[static_cast<size_t>(lowest)], t(lowest)));
  }

  // The floor: the longest run off the floor (toes above the contact
  // height) that follows min_contact_frames on it; the contact is the run
  // on the floor before it. A step or a walk keeps one foot down (the lower
  // toe stays on the floor), so it is no time in the air.
  void FloorContact(int* start, int* length) const {
    int best_air = 0;
    for (int k = 0; k < n_;) {
      if (!OnBoard(k)) {
        ++k;
        continue;
      }
      int j = k;
      while (j < n_ && OnBoard(j)) ++j;  // [k, j) on the floor
      int air = j;
      while (air < n_ && !OnBoard(air)) ++air;  // [j, air) in the air
      if (j - k >= o_.min_contact_frames && air - j > best_air && j < n_) {
        best_air = air - j;
        *start = k;
        *length = j - k;
      }
      k = j;
    }
  }

  // Where the toes come back down to their height on the floor after the
  // flight, `first` being the first sample within the contact height: their
  // last approach carried on to that height, from samples at least
  // kApproachGap_s before the impact at a high frame rate (the smoother
  // rounds the impact's corner over a few hundredths of a second, so a
  // crossing of the smoothed toes, or their last samples' slope, lands late
  // or early).
  static constexpr double kApproachGap_s = 0.008;
  Event Landing(const std::vector<double>& gap, int first) const {
    const int step = std::max(1, static_cast<int>(std::lround(kApproachGap_s / FrameStep())));
    const int b = first - 1 - (step > 1 ? step : 0), a = b - step;
    if (a < 0) return Make(first, true);
    const double gb = gap[static_cast<size_t>(b)], ga = gap[static_cast<size_t>(a)];
    const double v = (gb - ga) / (t(b) - t(a));
    if (!(v < 0) || !std::isfinite(gb)) return Make(first, true);
    const double time =
        std::clamp(t(b) - gb / v, t(first - 1), t(std::min(n_ - 1, first + 1 + step)));
    return MakeAt(time, true);
  }
};

}  // namespace

DivePhases DetectPhases(const PhaseOptions& options, const PhaseInputs& inputs) {
  options.Check();
  if (inputs.time_s.size() < 3) throw Error("too few samples to find the dive phases");
  return Detector(options, inputs).Run();
}

std::string PhaseAt(const DivePhases& p, int k) {
  // A predicted entry after the recording has index -1.
  const bool entered = p.entry.index >= 0;
  if (p.approach == Approach::kStanding) {
    if (k < p.press_start.index) return "standing";
  } else {
    if (k < p.hurdle_start.index) return "before";
    if (k < p.touchdown.index) return "hurdle";
  }
  if (k <= p.takeoff.index) return "contact";
  if (entered && k >= p.entry.index) return "after";
  if (k <= p.flight_end.index) return "flight";
  return p.landing.observed ? "landing" : "after";
}

}  // namespace divelab::kinematics
