#include "kinematics/recognition.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/body.h"

namespace divelab::kinematics {
namespace {

// Below this turn from upright (deg) the flight is a jump: no direction of
// rotation to tell.
constexpr double kJumpTurnDeg = 45.0;

struct TrunkTurn {
  bool valid = false;
  double from_upright_deg = 0;  // signed: + toward the water
  bool at_entry = false;
};

// The trunk's somersault angle from upright at the entry (or at the
// flight's last pose): the take-off attitude within one turn, plus what the
// unwrapped angle turned in the air.
TrunkTurn TurnFromUpright(const Kinematics& k) {
  TrunkTurn t;
  const auto& angle = k.rotation.somersault_deg;
  const auto& rate = k.rotation.somersault_rate_deg_per_s;
  const int n = static_cast<int>(std::min(angle.size(), k.time_s.size()));
  const auto& ph = k.phases;
  if (!ph.takeoff.observed || n == 0) return t;
  int first = -1;
  for (int i = std::max(0, ph.takeoff.index); i < n && first < 0; ++i)
    if (std::isfinite(angle[static_cast<size_t>(i)])) first = i;
  if (first < 0) return t;
  const bool entry = k.entry.valid && !k.entry.body_unknown;
  const double end_s = entry                    ? k.entry.time_s
                       : ph.flight_end.observed ? ph.flight_end.time_s
                                                : k.time_s.back();
  int last = -1;
  for (int i = first; i < n && k.time_s[static_cast<size_t>(i)] <= end_s + 1e-9; ++i)
    if (std::isfinite(angle[static_cast<size_t>(i)])) last = i;
  if (last < first) return t;
  const auto fu = static_cast<size_t>(first), lu = static_cast<size_t>(last);
  double end_deg = angle[lu];
  if (entry && rate.size() > lu && std::isfinite(rate[lu]))
    end_deg += rate[lu] * (end_s - k.time_s[lu]);  // carried on to the entry, as Entry's angle
  t.valid = true;
  t.at_entry = entry;
  t.from_upright_deg = std::remainder(angle[fu], 360.0) + (end_deg - angle[fu]);
  return t;
}

// Which way the toes point up to the take-off: the share of the frames
// (each side a vote) that agree with the majority.
std::pair<bool, double> FacesWater(const Kinematics& k) {
  const ToesEvidence toes =
      ToesFacing(k.landmark_x_m, 0, k.phases.takeoff.observed ? k.phases.takeoff.index + 1 : -1);
  const int plus = toes.plus, minus = toes.minus;
  if (plus + minus == 0) return {k.facing_sign > 0, 0.0};
  const bool water = plus >= minus;
  return {water, static_cast<double>(std::max(plus, minus)) / (plus + minus)};
}

// How far the held position lies inside its class's limits (deg; the
// limits of ClassifyAerial), mapped to 0.5 at the limit and 1 at 20 deg in.
double PositionConfidence(const AerialPosition& a) {
  double margin = 0;
  if (a.name == "tuck")
    margin = std::min(115 - a.knee_at_min_hip_deg, 110 - a.min_hip_deg);
  else if (a.name == "pike")
    margin = std::min(130 - a.min_hip_deg, a.knee_at_min_hip_deg - 140);
  else if (a.name == "straight")
    margin = std::min(a.min_hip_deg - 150, a.knee_at_min_hip_deg - 150);
  else
    return 0.0;
  return std::clamp(0.5 + margin / 40.0, 0.5, 1.0);
}

std::string Describe(int direction, int half_somersaults, const std::string& position) {
  if (half_somersaults == 0) return fmt::format("{} jump, {}", DirectionName(direction), position);
  DiveCode d;
  d.direction = std::clamp(direction, 1, 4);
  d.half_somersaults = half_somersaults;
  return d.Movement() + ", " + position;
}

}  // namespace

DiveRecognition RecogniseDive(const Kinematics& k, Facing facing) {
  DiveRecognition r;
  const TrunkTurn turn = TurnFromUpright(k);
  if (!turn.valid) return r;
  r.valid = true;
  r.at_entry = turn.at_entry;
  const double turned = std::abs(turn.from_upright_deg);
  r.somersaults_measured = turned / 360.0;
  r.half_somersaults = static_cast<int>(std::lround(turned / 180.0));
  // A quarter somersault off the nearest half is a coin toss between two.
  r.somersaults_confidence =
      std::clamp(1.0 - 2.0 * std::abs(turned / 180.0 - r.half_somersaults), 0.0, 1.0);
  if (!turn.at_entry) r.somersaults_confidence *= 0.5;  // the rest of the turn is not seen
  r.rotation_sign = turned < kJumpTurnDeg ? 0 : (turn.from_upright_deg > 0 ? 1 : -1);

  double facing_confidence = 1.0;
  if (facing == Facing::kAuto) {
    const auto [water, share] = FacesWater(k);
    r.faces_water = water;
    facing_confidence = share;
  } else {
    r.faces_water = facing == Facing::kPositiveX;
  }
  if (r.rotation_sign == 0) {
    r.direction = r.faces_water ? 1 : 2;
    r.direction_confidence = facing_confidence;
  } else {
    r.direction = r.faces_water ? (r.rotation_sign > 0 ? 1 : 3) : (r.rotation_sign > 0 ? 2 : 4);
    r.direction_confidence = std::min(facing_confidence, std::clamp(turned / 90.0, 0.0, 1.0));
  }
  r.position = k.aerial.name.empty() ? "unclear" : k.aerial.name;
  r.position_confidence = PositionConfidence(k.aerial);
  r.approach = ApproachName(k.phases.approach);
  r.description = Describe(r.direction, r.half_somersaults, r.position);
  if (k.dive) {
    if (r.direction_confidence >= kRecognitionFloor && r.rotation_sign != 0)
      r.direction_matches_code = r.direction == k.dive->direction;
    if (r.somersaults_confidence >= kRecognitionFloor)
      r.somersaults_matches_code = r.half_somersaults == k.dive->half_somersaults;
  }
  return r;
}

std::string RecognitionDisagreement(const DiveRecognition& r, const DiveCode& code) {
  if (r.direction_matches_code.value_or(true) && r.somersaults_matches_code.value_or(true))
    return {};
  return fmt::format(
      "the video shows a {} ({:.2f} somersaults from upright at take-off to the {}); the code {} "
      "says {}{}: check --dive (dive.code)",
      r.description, r.somersaults_measured, r.at_entry ? "entry" : "last pose in the air",
      code.code, code.Name(),
      code.half_twists > 0 ? " (its twists cannot be seen from the side)" : "");
}

}  // namespace divelab::kinematics
