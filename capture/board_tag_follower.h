// Follows a board tag through a partial occlusion.
//
// A tag on the board's side is hidden in part exactly when it matters most:
// at the bottom of the press the diver's heels drop past the board's surface
// and cover a corner of it, and libapriltag decodes no tag with a corner
// missing. The tag has not changed: it has moved with the board and turned a
// few degrees as the board bent. So its last decoded appearance is matched
// (normalised cross-correlation, over the whole tag and over each half, so
// that a covered half loses nothing) in a window around where it was, over
// small turns, and the match gives its corners.
#pragma once

#include <opencv2/core.hpp>

#include <optional>

#include "capture/apriltag.h"

namespace divelab::capture {

/// Options of the follower (config section calibration.board_follow).
struct BoardTagFollowOptions {
  bool enabled = true;
  /// A match counts when its correlation is at least this (0..1).
  double min_correlation = 0.9;
  /// The appearance is that of the last decoded frame, at most this many
  /// frames before.
  int max_frames = 40;
  /// Turns tried either way (deg) and their step: the board's tip turns
  /// some 2 deg per 0.1 m of depression.
  double max_turn_deg = 8.0, turn_step_deg = 2.0;
  void Check() const;  // keys: calibration.board_follow.*
};

/// One board tag's follower: told each frame where the tag was decoded,
/// asked where it is in a frame where it was not.
class BoardTagFollower {
 public:
  explicit BoardTagFollower(const BoardTagFollowOptions& options) : o_(options) {}

  /// The tag was decoded in this frame (grey or BGR image).
  void Decoded(const cv::Mat& image, long frame, const TagDetection& tag);

  /// Where the tag is in this frame, by its last decoded appearance; nothing
  /// when it is too long ago, or nothing correlates well enough. The result's
  /// decision_margin is the correlation, its hamming -1 (not decoded).
  std::optional<TagDetection> Find(const cv::Mat& image, long frame);

 private:
  BoardTagFollowOptions o_;
  cv::Mat reference_;             // grey patch around the tag when last decoded
  cv::Point2d reference_centre_;  // the tag's centre in reference_ (px)
  TagDetection last_;
  long last_frame_ = -1;
  double half_side_px_ = 0;    // half the template's side
  cv::Point2d search_centre_;  // where it was last found
};

}  // namespace divelab::capture
