// Which landmark samples the kinematics can trust, and what stands in for the
// ones it cannot.
//
// A markerless track of a dive has three kinds of holes: samples below the
// confidence threshold, samples that are plainly wrong (a pose model that put
// a leg where the arms are: the segment is twice its length, or the point
// jumps away from its neighbours in time), and frames where the person was not
// found at all (lost in a tight somersault, under the water). And a side view
// hides the far-side limbs for long stretches. This step sorts it out before
// any smoothing:
//  * outliers are removed by segment-length consistency (a limb's image can
//    shrink when it leaves the plane, but never grow) and by continuity in time;
//  * a frame with too few trusted landmarks is a lost frame: it carries no
//    landmarks and is not a gap of any one landmark;
//  * a far-side landmark missing for longer than input.max_gap_s is taken from
//    its near-side counterpart (in the sagittal plane both project near the
//    same point; the five-segment model merges left and right anyway), counted
//    and flagged; shorter gaps are bridged by the smoothing spline;
//  * a near-side landmark (or one without a counterpart: ear, hip) missing for
//    longer than input.max_gap_s in frames where the person was seen is an
//    error naming it, for landmarks digitised by hand or imported; a pose
//    model's track (one that says per frame whether the person was seen) may
//    lose a landmark in a tight position: the counterpart stands in where it
//    was seen, and frames with neither count as frames without a pose.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/body.h"
#include "core/landmark_track.h"

namespace divelab::kinematics {

enum class NearSide { kAuto, kRight, kLeft };
enum class FarSidePolicy { kSubstitute, kError };

struct InputOptions {
  /// Samples below this confidence are treated as missing.
  double min_confidence = 0.2;
  /// Longest run of missing samples of one landmark that may be bridged (s).
  double max_gap_s = 0.10;
  /// Which body side faces the camera: right (our *_r landmarks), left, or
  /// auto (the side the digitiser was more confident about).
  NearSide near_side = NearSide::kRight;
  /// A far-side landmark missing longer than max_gap_s: substitute (take the
  /// near side's) or error.
  FarSidePolicy far_side = FarSidePolicy::kSubstitute;
  /// Remove samples that contradict the body's segment lengths or their
  /// neighbours in time.
  bool reject_outliers = true;
  /// A segment longer than (1 + this) x its median length in the recording
  /// marks an outlier (a projection can shorten a limb, never lengthen it).
  double max_segment_stretch = 0.35;
  /// A segment shorter than this fraction of its median marks an outlier too.
  double min_segment_fraction = 0.3;
  /// A sample farther than this (m) from the median of its four neighbours in
  /// time is an outlier.
  double max_jump_m = 0.25;
  /// A frame with fewer trusted landmarks than this is a lost frame.
  int min_landmarks_for_pose = 8;
  void Check() const;  // key: input.*
};

/// The landmarks as the kinematics uses them.
struct PreparedLandmarks {
  /// Positions (m); NaN where missing. Substituted samples hold the counterpart's.
  std::array<std::vector<double>, kLandmarkCount> x_m, y_m;
  /// Smoothing weights (0 = missing): the sample's confidence.
  std::array<std::vector<double>, kLandmarkCount> weight;
  /// 1 where the sample was taken from the other side's landmark.
  std::array<std::vector<uint8_t>, kLandmarkCount> substituted;
  /// Per frame: the person was not seen (too few trusted landmarks, or the
  /// digitiser said so).
  std::vector<uint8_t> lost;
  bool near_right = true;
  /// Counts for the outputs: per landmark, samples substituted and outliers removed.
  std::array<long, kLandmarkCount> substituted_samples{}, outlier_samples{};
  long lost_frames = 0;
  std::vector<std::string> warnings;
};

/// The landmark on the other side of the body (shoulder_r <-> shoulder_l, ...);
/// the landmark itself for ear_r and hip_r, which have none.
Landmark Counterpart(Landmark l);
/// Whether `l` is on the far side for the given near side.
bool IsFarSide(Landmark l, bool near_right);

/// Sorts out the track's samples (see the file comment). Throws
/// divelab::Error naming the landmark and frames for a near-side landmark
/// missing too long.
PreparedLandmarks PrepareLandmarks(const InputOptions& options, const LandmarkTrack& track);

}  // namespace divelab::kinematics
