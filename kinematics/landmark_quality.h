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
  /// Where the pose was lost and the silhouette measured: the seen frames
  /// this close (s) either side of a lost run relate its centroid to the CG.
  double silhouette_window_s = 0.3;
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
  /// time, beyond what the motion itself allows (below), is an outlier.
  double max_jump_m = 0.25;
  /// The fastest a landmark's velocity changes in a dive: the fingertips,
  /// when the arms swinging at 15 rad/s at 0.75 m (ω²r ≈ 170 m/s²) are
  /// stopped at take-off within 0.03 s (≈ 375 m/s² along the path), or a
  /// toe whipped round in the kick-out. Under a constant acceleration a, the
  /// median of the four neighbours (±1, ±2 frames) lies up to 1.25·a·Δt² off
  /// the sample: 0.05 m at 100 frames/s, 0.8 m at 25. That and max_jump_m
  /// (the pose model's error) add in quadrature, so that a broadcast frame
  /// rate does not cut a fast arm and a high-speed one is judged as before.
  double max_landmark_acceleration_m_per_s2 = 400;
  /// A frame with fewer trusted landmarks than this is a lost frame.
  int min_landmarks_for_pose = 8;
  /// Before take-off (under the body model): a leg whose ankle is less than
  /// this fraction of the leg's length below the hip is misread (0: no check).
  double min_leg_drop_fraction = 0.35;
  /// In flight (under the body model): a frame whose trunk attitude or hip
  /// angle departs by more than this from its neighbours' is misread (deg; 0:
  /// no check).
  double max_flight_pose_jump_deg = 30;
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

/// Frames in which a leg was set aside as misread.
struct LegMisreads {
  std::vector<uint8_t> frame;  // per sample: 1 where either leg was set aside
  long frames = 0, samples = 0;
};

/// Before take-off a diver is upright: the ankles hang below the hips, by at
/// least a shank's length even at the top of a hurdle's knee lift. A pose
/// model that reads a leg pointing up there has misread it (BlazePose takes
/// the arms raised in a hurdle or a press for the legs, with confidences
/// near 1), and such a leg would lift the CG by tens of centimetres and make
/// the hurdle's fall and the contact's accelerations wrong. In the samples
/// up to `last_upright_index`, a side whose ankle or toe is less than
/// `min_drop_fraction` of the leg's length (hip to knee to ankle, the 70th
/// percentile of the clip's) below the hip has its knee, ankle and toe set
/// aside (weight 0). `hip_y_m` is the hip's height per sample, smoothed (a
/// hip sample removed as an outlier must not hide the leg of its frame).
/// Nothing is set aside when min_drop_fraction is 0 or the clip has too few
/// legs seen to know their length.
LegMisreads SetAsideLegsAboveTheHips(double min_drop_fraction, int last_upright_index,
                                     const std::vector<double>& hip_y_m,
                                     PreparedLandmarks& prepared);

/// In flight a body turns and bends smoothly: from frame to frame its trunk
/// attitude and its hip angle move on at nearly the rate they had (the
/// midpoint of two neighbours, k - j and k + j, predicts frame k to within
/// the angular acceleration times the step squared). A pose model that reads
/// an upside-down diver as standing (BlazePose folds the legs onto the trunk,
/// or turns the trunk by half a turn, with confidences near 1) breaks that.
/// From `first_index` on, a frame is inconsistent when, for each pair of
/// neighbours j = 1, 2 it has, the trunk or the hip (near side) departs from
/// the pair's midpoint by more than `max_jump_deg` (with no pair around it,
/// at the clip's ends or beside a gap: from the line through the two frames
/// on either side); a frame whose trunk or hip cannot be read, or with
/// nothing to compare, counts as inconsistent too. (A misread of exactly
/// half a turn on every other frame agrees with the frames two away and
/// passes; the pose model's misreads are not that regular.) A
/// frame is set aside (lost, all weights 0) when it is inconsistent itself,
/// or when it lies in a run of at least 11 frames each of which has more
/// than 40 % of the 11 frames around it inconsistent or in a gap of at most
/// 3 frames without a pose (longer gaps do not count either way): there the
/// pose model has lost the body's shape even where one frame happens to
/// agree with the next. Nothing is set aside when
/// max_jump_deg is 0.
struct FlightMisreads {
  std::vector<uint8_t> frame;  // per sample: 1 where set aside here
  long frames = 0;
};
FlightMisreads SetAsideInconsistentFlightFrames(double max_jump_deg, int first_index,
                                                PreparedLandmarks& prepared);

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
