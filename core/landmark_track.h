// The landmark track: 16 sagittal landmarks per frame, in metres in the plane
// of the dive (x toward the water, y up, origin at the board tip at rest).
//
// CSV format (one header row, '#' comment lines allowed):
//   frame            optional; frame index in the video (default: row number)
//   time_s           required; seconds from the first video frame, strictly increasing
//   <landmark>_x_m   required for each of the 16 landmarks (names in core/body.h)
//   <landmark>_y_m   required
//   <landmark>_conf  optional; confidence in [0, 1] (default 1)
//   <landmark>_x_px, <landmark>_y_px, <landmark>_filled   optional, carried by digitize; ignored
//   board_tip_y_m    optional; the tracked board tip (m), enables board-based phases
//                    and the board parameter estimate
//   board_tip_x_m    optional; its horizontal position (m)
//   silhouette_x_m, silhouette_y_m   optional; the centroid of the diver's
//                    silhouette (m) where digitize measured it (frames the pose
//                    missed, and the seen frames beside them that relate it to the CG)
//   pose             optional; per frame "seen", "predicted" or "lost": whether the
//                    digitiser found the person in this frame (lost frames carry no
//                    landmarks and are not gaps of any one landmark)
// An empty cell is a missing sample. Anything else that is not a number is an error.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/body.h"

namespace divelab {

/// Whether the digitiser found the person in a frame.
enum class PoseStatus : uint8_t {
  kSeen,       // measured in this frame
  kPredicted,  // the position comes from a prediction (tracking), not a measurement
  kLost,       // no person in this frame (the whole pose is missing)
};
const char* PoseStatusName(PoseStatus status);

struct LandmarkTrack {
  std::string source;
  std::vector<double> time_s;
  std::vector<long> frame;
  /// [landmark][sample]; NaN where the sample is missing.
  std::array<std::vector<double>, kLandmarkCount> x_m, y_m, confidence;
  /// Empty when the board tip is not tracked; NaN where a sample is missing.
  std::vector<double> board_tip_y_m;
  /// The tip's horizontal position; empty when not tracked.
  std::vector<double> board_tip_x_m;
  /// Per frame; empty when the producer does not say (every frame seen).
  std::vector<PoseStatus> pose;
  /// The diver's silhouette centroid (m), from background subtraction
  /// (digitize/silhouette.h); empty when not measured, NaN in a frame it
  /// was not. The kinematics stage relates it to the CG in the seen frames
  /// and uses it, with its larger sd, where the pose was lost.
  std::vector<double> silhouette_x_m, silhouette_y_m;
  bool has_silhouette() const { return !silhouette_x_m.empty(); }
  /// Image positions (px), when known (written, not read: the kinematics
  /// stage works in metres). Empty vectors when unknown.
  std::array<std::vector<double>, kLandmarkCount> x_px, y_px;
  /// 1 where a sample was filled (interpolated over a gap) rather than seen;
  /// empty when the producer does not say.
  std::array<std::vector<uint8_t>, kLandmarkCount> filled;

  size_t size() const { return time_s.size(); }
  bool has_board() const { return !board_tip_y_m.empty(); }
  /// No pose in frame k: lost, or predicted without any position (a
  /// markerless track searched along its path there without finding it).
  bool lost(size_t k) const;
};

/// Reads and validates a landmark CSV; throws divelab::Error naming file, line
/// and column for: a missing column, an unknown landmark or column, a value that
/// is not a number (NaN included), time not increasing, too few frames.
LandmarkTrack ReadLandmarkCsv(const std::filesystem::path& path);
LandmarkTrack ParseLandmarkCsv(const std::string& text, const std::string& source);

/// What is wrong with one sample of a track: its row (sample index), the
/// column, what is wrong and what to do.
struct TrackFault {
  size_t row = 0;
  std::string column;
  std::string message;
  std::string hint;
};

/// Plausible ranges of a track in the plane of a dive: positions within
/// kMaxPlaneDistanceM of the board tip (a 10 m platform, the pool and the
/// camera's field of view fit well inside; millimetres do not), image
/// positions within kMaxImageCoordinatePx, times within kMaxTimeS of the
/// recording's start.
inline constexpr double kMaxPlaneDistanceM = 100;
inline constexpr double kMaxImageCoordinatePx = 100000;
inline constexpr double kMaxTimeS = 86400;
inline constexpr long kMaxFrame = 1000000000;
/// A camera's frame interval: 50 us (20 kHz) to 0.5 s (2 frames a second).
/// A median step between samples outside these is times in another unit
/// (milliseconds read as seconds step by 10 "s" at 100 fps).
inline constexpr double kShortestFrameIntervalS = 5e-5, kLongestFrameIntervalS = 0.5;

/// The median step between successive distinct times (NaN for fewer than two).
double MedianFrameInterval(const std::vector<double>& time_s);

/// `value` as a frame number: whole and in 0..kMaxFrame, else nullopt (a
/// blank, fractional or huge cell must never reach a cast to long).
std::optional<long> AsFrameNumber(double value);

/// The first sample that breaks the track's invariants (times finite and
/// increasing, frames whole, increasing and in range, positions and the
/// board tip within the plausible ranges above, the median step a frame
/// interval), or nullopt.
std::optional<TrackFault> FindTrackFault(const LandmarkTrack& track);

/// Throws an input error for FindTrackFault's fault, naming track.source and
/// the frame.
void CheckTrack(const LandmarkTrack& track);

/// Minimum number of frames the kinematics stage accepts.
inline constexpr size_t kMinimumFrames = 10;

/// The CSV text of a track (the format above; px columns when the track has them).
std::string LandmarkCsvText(const LandmarkTrack& track);

/// Frame numbers as text, consecutive ones as ranges: {3,4,5,9} -> "3-5, 9".
std::string FrameRanges(const std::vector<long>& frames);

}  // namespace divelab
