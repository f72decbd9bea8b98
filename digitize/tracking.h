// Landmarks over time: one consistent left/right assignment, short gaps
// filled (and flagged), long gaps left as gaps with a warning naming them.
#pragma once

#include <string>
#include <vector>

#include "core/config.h"
#include "core/landmark_track.h"

namespace divelab::digitize {

/// Options of the clean-up over time (config section `digitize.tracking`).
struct TrackingOptions {
  double max_gap_s = 0.1;   // longer gaps stay gaps
  bool fix_swaps = true;    // exchange left and right limbs where that is far more continuous
  double swap_ratio = 0.5;  // swap when the swapped cost is below this fraction of the kept one
  void Check() const;
};
TrackingOptions ReadTrackingOptions(const ConfigSection& root);

/// What the clean-up did.
struct TrackingReport {
  std::vector<long> swapped_frames;  // frames whose left and right limbs were exchanged
  long filled_samples = 0;
  std::vector<std::string> warnings;  // long gaps, with landmark and frames
};

/// Fixes left/right swaps (whole limbs, by continuity with the previous frame)
/// and fills gaps up to max_gap_s by cubic Hermite interpolation (flagged in
/// track.filled). Pixel columns, when present, are fixed and filled alike.
TrackingReport CleanTrack(LandmarkTrack& track, const TrackingOptions& options);

}  // namespace divelab::digitize
