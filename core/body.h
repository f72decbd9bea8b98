// The shared body vocabulary: the 16 sagittal landmarks, the 14 anatomical
// segments built from them, and the 5 segments of the diver-springboard model.
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace divelab {

/// The 16 landmarks digitised in the plane of the dive, in file order
/// (the order of the thesis's digitising sequence).
enum class Landmark {
  kEarR,
  kShoulderR,
  kElbowR,
  kWristR,
  kFingertipR,
  kShoulderL,
  kElbowL,
  kWristL,
  kFingertipL,
  kHipR,
  kKneeR,
  kAnkleR,
  kToeR,
  kKneeL,
  kAnkleL,
  kToeL,
};
inline constexpr int kLandmarkCount = 16;

/// The 14 anatomical segments.
enum class Segment {
  kHeadNeck,
  kTrunk,
  kUpperArmR,
  kUpperArmL,
  kForearmR,
  kForearmL,
  kHandR,
  kHandL,
  kThighR,
  kThighL,
  kShankR,
  kShankL,
  kFootR,
  kFootL,
};
inline constexpr int kSegmentCount = 14;

/// The five segments of the diver model (thesis Fig. 2-19), top to bottom.
enum class BodySegment { kArms, kHeadAndTorso, kUpperLegs, kLowerLegs, kFeet };
inline constexpr int kBodySegmentCount = 5;

std::string_view LandmarkName(Landmark l);
std::optional<Landmark> LandmarkFromName(std::string_view name);
std::string_view SegmentName(Segment s);
std::string_view BodySegmentName(BodySegment s);

/// The landmarks at a segment's two ends, proximal first (the head ends at the
/// ear, the trunk at the right shoulder: in the sagittal plane both shoulders coincide).
struct SegmentEnds {
  Landmark proximal;
  Landmark distal;
};
SegmentEnds SegmentEndpoints(Segment s);

/// Which of the five model segments an anatomical segment belongs to.
BodySegment BodySegmentOf(Segment s);

inline constexpr int Index(Landmark l) { return static_cast<int>(l); }
inline constexpr int Index(Segment s) { return static_cast<int>(s); }
inline constexpr int Index(BodySegment s) { return static_cast<int>(s); }

}  // namespace divelab
