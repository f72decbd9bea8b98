// The landmark track lives in core/ (digitize produces it, kinematics reads
// it); these names keep the kinematics stage's spelling.
#pragma once

#include "core/landmark_track.h"

namespace divelab::kinematics {
using divelab::kMinimumFrames;
using divelab::LandmarkCsvText;
using divelab::LandmarkTrack;
using divelab::ParseLandmarkCsv;
using divelab::ReadLandmarkCsv;
}  // namespace divelab::kinematics
