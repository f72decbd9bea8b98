// The observation builder: the video's kinematics turned into answered
// questions, phase by phase. Internal to advise/ (observations.cc and its
// observations_<phase>.cc files); VideoObservations::Measure is its only user.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "advise/observations.h"
#include "core/numeric.h"

namespace divelab::advise {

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
  // The uncertainties, confidences and three-valued comparisons every phase uses.

  // The uncertainty of a metric of each kind, for the confidence: BlazePose's
  // median error on real footage is ~4 cm, i.e. +-5-8 degrees on a 0.3-0.4 m
  // segment (README, "Limits").
  static constexpr double kAngleSd = 6.0;      // deg
  static constexpr double kDistanceSd = 0.04;  // m
  static constexpr double kTimeSd = 0.01;      // s (a frame at 100 fps)
  static constexpr double kFractionSd = 0.05;  // of a phase
  static constexpr double kVelocitySd = 0.1;   // m/s

  // Base confidence of a binding (measurement and threshold together), the
  // table's H / M / L.
  static constexpr double kHigh = 0.95, kMedium = 0.85, kLow = 0.7;

  static double Wrap(double deg) {
    while (deg > 180) deg -= 360;
    while (deg <= -180) deg += 360;
    return deg;
  }

  // One comparison of a metric with a threshold.
  struct Test {
    bool value = false;
    double margin = 0;  // |metric - threshold| in the metric's standard deviations
    Evidence evidence;
  };

  static Test Compare(bool greater, const std::string& metric, double value, double threshold,
                      double sd, double time_s, long frame) {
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
  static Test All(std::initializer_list<Test> tests) {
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

  static Test Any(std::initializer_list<Test> tests) {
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

  void FindKickout();

  void Position();

  void Takeoff();

  void Board();

  void Hurdle();

  void Approach();

  void History();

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

  void Flight();

  void Kickout();

  void Stretch(int end, bool after_kickout);

  // Feet-first entries (jumps): the arms on the way down.
  // A feet-first entry: from the dive code, else from what reached the water
  // first (a toe or an ankle, seen going in).
  bool FeetFirst() const {
    if (k_.dive) return !k_.dive->head_first();
    const auto& e = k_.entry;
    return e.valid && !e.predicted && StraightFlight() &&
           (e.point.rfind("toe", 0) == 0 || e.point.rfind("ankle", 0) == 0);
  }

  void Jump();

  void Entry();
};

}  // namespace divelab::advise
