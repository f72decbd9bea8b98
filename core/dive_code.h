// FINA dive numbers for springboard dives: what a code such as 105B, 205B or
// 5337D says about the take-off, the rotation and the position.
//
//   groups 1-4: three digits G F S and a letter
//     G  1 forward, 2 back, 3 reverse, 4 inward (the direction of take-off and rotation)
//     F  1 for a flying dive (a straight position held before the somersaults), else 0
//     S  half somersaults, 1-9
//   group 5 (twisting): four digits 5 G S T and a letter; T = half twists
//   letter: A straight, B pike, C tuck, D free (D only for twisting dives)
// Group 6 (armstand) exists only on the platform.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace divelab {

/// The aerial position a dive code names.
enum class DivePosition { kStraight, kPike, kTuck, kFree };

/// "straight", "pike", "tuck", "free".
const char* DivePositionName(DivePosition position);

/// A parsed dive number.
struct DiveCode {
  std::string code;          // normalised: digits and an upper-case letter, e.g. "105B"
  int group = 1;             // 1-5 as written
  int direction = 1;         // 1 forward, 2 back, 3 reverse, 4 inward (twisting dives too)
  bool flying = false;       // F = 1
  int half_somersaults = 1;  // S
  int half_twists = 0;       // T (group 5)
  DivePosition position = DivePosition::kStraight;

  /// Forward and reverse dives face the water; back and inward face the board.
  bool faces_water() const { return direction == 1 || direction == 3; }
  /// Back and inward dives start from a standing press on the board's end
  /// (no approach, no hurdle). Forward and reverse dives usually have a hurdle,
  /// but may be done standing; the code does not say which.
  bool standing_takeoff() const { return direction == 2 || direction == 4; }
  /// An odd number of half somersaults enters head first.
  bool head_first() const { return half_somersaults % 2 == 1; }
  /// +1: the top of the body turns toward the water (forward and back dives,
  /// clockwise in the plane with x toward the water); -1: toward the board
  /// (reverse and inward dives).
  int rotation_sign() const { return direction == 1 || direction == 2 ? 1 : -1; }
  /// Total somersault rotation the dive calls for, degrees.
  double somersault_deg() const { return 180.0 * half_somersaults; }
  /// The dive's name in words, e.g. "forward 2½ somersaults, pike".
  std::string Name() const;
  /// The name without the position: "forward 2½ somersaults".
  std::string Movement() const;
};

/// FINA's direction in words: 1 "forward", 2 "back", 3 "reverse", 4
/// "inward"; "" for anything else.
const char* DirectionName(int direction);

/// What a video shows of a dive, in FINA's terms (kinematics::RecogniseDive
/// makes it; summary.json's dive.recognised holds it). Confidences are 0..1.
struct DiveRecognition {
  bool valid = false;  // a take-off and a flight with the trunk's angle
  /// FINA's direction: 1 forward, 2 back, 3 reverse, 4 inward; 0 unknown.
  int direction = 0;
  bool faces_water = true;  // at take-off, from where the toes point on the board
  /// +1 the top of the body turns toward the water, -1 toward the board, 0
  /// too little turn to tell (a jump). Not in summary.json (the direction
  /// says it).
  int rotation_sign = 0;
  double direction_confidence = 0;
  /// The trunk's somersault angle from upright at take-off to the entry,
  /// in somersaults (turns of 360 degrees), and the nearest half.
  double somersaults_measured = 0;
  int half_somersaults = 0;
  double somersaults_confidence = 0;
  /// The angle was read at the entry (else at the flight's last pose).
  bool at_entry = false;
  std::string position;  // straight, pike, tuck or unclear
  double position_confidence = 0;
  std::string approach;  // hurdle or standing
  /// The recognised dive in words, e.g. "forward dive, pike".
  std::string description;
  /// With a dive code: each part the video tells with a confidence of at
  /// least kRecognitionFloor, against the code (nullopt: not compared).
  std::optional<bool> direction_matches_code, somersaults_matches_code;
};

/// Parts recognised with less confidence than this are reported but not
/// compared with the dive code.
inline constexpr double kRecognitionFloor = 0.5;

/// Parses a dive number (case and surrounding spaces ignored). Throws
/// divelab::Error (config, key `key`) naming what is wrong for anything else:
/// an unknown group, an armstand dive, a letter the group does not allow, ...
DiveCode ParseDiveCode(std::string_view text, const std::string& key = "dive.code");

}  // namespace divelab
