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

/// The recognition from a kinematics result (fresh, or read back from its
/// files). `facing` is athlete.facing: when set, it is taken as told.
DiveRecognition RecogniseDive(const Kinematics& k, Facing facing);

/// The sentence that says where the video and the code disagree ("the video
/// shows ... ; the code 205B says ..."); empty when they do not.
std::string RecognitionDisagreement(const DiveRecognition& r, const DiveCode& code);

}  // namespace divelab::kinematics
