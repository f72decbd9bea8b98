// The dive recognised from the video, in FINA's terms: which way the diver
// faced and turned (groups 1-4), how many half somersaults, the position in
// the air and the take-off, each with a confidence, and how that compares
// with the dive code the coach gave.
//
// From the side a twist cannot be seen (it turns about the body's long axis,
// out of the picture's plane): a twisting dive's group and somersaults are
// recognised, its twists are not.
#pragma once

#include <optional>
#include <string>

#include "core/dive_code.h"
#include "kinematics/kinematics.h"

namespace divelab::kinematics {

/// What the video shows of the dive. Confidences are 0..1.
struct DiveRecognition {
  bool valid = false;  // a take-off and a flight with the trunk's angle
  /// FINA's direction: 1 forward, 2 back, 3 reverse, 4 inward; 0 unknown.
  int direction = 0;
  bool faces_water = true;  // at take-off, from where the toes point on the board
  /// +1 the top of the body turns toward the water, -1 toward the board, 0
  /// too little turn to tell (a jump).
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
  /// The recognised dive in words, e.g. "forward ½ somersault, pike".
  std::string description;
  /// With a dive code: each part the video tells with a confidence of at
  /// least kRecognitionFloor, against the code (nullopt: not compared).
  std::optional<bool> direction_matches_code, somersaults_matches_code;
};

/// Parts recognised with less confidence than this are reported but not
/// compared with the dive code.
inline constexpr double kRecognitionFloor = 0.5;

/// The recognition from a kinematics result (fresh, or read back from its
/// files). `facing` is athlete.facing: when set, it is taken as told.
DiveRecognition RecogniseDive(const Kinematics& k, Facing facing);

/// The sentence that says where the video and the code disagree ("the video
/// shows ... ; the code 205B says ..."); empty when they do not.
std::string RecognitionDisagreement(const DiveRecognition& r, const DiveCode& code);

}  // namespace divelab::kinematics
