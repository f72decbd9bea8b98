#include "core/body.h"

namespace divelab {
namespace {

constexpr std::array<std::string_view, kLandmarkCount> kLandmarkNames = {
    "ear_r",   "shoulder_r", "elbow_r",     "wrist_r", "fingertip_r", "shoulder_l",
    "elbow_l", "wrist_l",    "fingertip_l", "hip_r",   "knee_r",      "ankle_r",
    "toe_r",   "knee_l",     "ankle_l",     "toe_l"};

constexpr std::array<std::string_view, kSegmentCount> kSegmentNames = {
    "head_neck", "trunk",   "upper_arm_r", "upper_arm_l", "forearm_r", "forearm_l", "hand_r",
    "hand_l",    "thigh_r", "thigh_l",     "shank_r",     "shank_l",   "foot_r",    "foot_l"};

constexpr std::array<std::string_view, kBodySegmentCount> kBodySegmentNames = {
    "arms", "head_and_torso", "upper_legs", "lower_legs", "feet"};

}  // namespace

std::string_view LandmarkName(Landmark l) { return kLandmarkNames[Index(l)]; }

std::optional<Landmark> LandmarkFromName(std::string_view name) {
  for (int i = 0; i < kLandmarkCount; ++i) {
    if (kLandmarkNames[i] == name) return static_cast<Landmark>(i);
  }
  return std::nullopt;
}

std::string_view SegmentName(Segment s) { return kSegmentNames[Index(s)]; }
std::string_view BodySegmentName(BodySegment s) { return kBodySegmentNames[Index(s)]; }

BodySegment BodySegmentOf(Segment s) {
  switch (s) {
    case Segment::kHeadNeck:
    case Segment::kTrunk:
      return BodySegment::kHeadAndTorso;
    case Segment::kUpperArmR:
    case Segment::kUpperArmL:
    case Segment::kForearmR:
    case Segment::kForearmL:
    case Segment::kHandR:
    case Segment::kHandL:
      return BodySegment::kArms;
    case Segment::kThighR:
    case Segment::kThighL:
      return BodySegment::kUpperLegs;
    case Segment::kShankR:
    case Segment::kShankL:
      return BodySegment::kLowerLegs;
    case Segment::kFootR:
    case Segment::kFootL:
      return BodySegment::kFeet;
  }
  return BodySegment::kHeadAndTorso;
}

SegmentEnds SegmentEndpoints(Segment s) {
  using L = Landmark;
  switch (s) {
    case Segment::kHeadNeck:
      return {L::kShoulderR, L::kEarR};
    case Segment::kTrunk:
      return {L::kHipR, L::kShoulderR};
    case Segment::kUpperArmR:
      return {L::kShoulderR, L::kElbowR};
    case Segment::kUpperArmL:
      return {L::kShoulderL, L::kElbowL};
    case Segment::kForearmR:
      return {L::kElbowR, L::kWristR};
    case Segment::kForearmL:
      return {L::kElbowL, L::kWristL};
    case Segment::kHandR:
      return {L::kWristR, L::kFingertipR};
    case Segment::kHandL:
      return {L::kWristL, L::kFingertipL};
    case Segment::kThighR:
      return {L::kHipR, L::kKneeR};
    case Segment::kThighL:
      return {L::kHipR, L::kKneeL};
    case Segment::kShankR:
      return {L::kKneeR, L::kAnkleR};
    case Segment::kShankL:
      return {L::kKneeL, L::kAnkleL};
    case Segment::kFootR:
      return {L::kAnkleR, L::kToeR};
    case Segment::kFootL:
      return {L::kAnkleL, L::kToeL};
  }
  return {L::kHipR, L::kHipR};
}

}  // namespace divelab
