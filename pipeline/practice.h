// A whole practice from one recording: a fast scan that finds each dive in a
// long video from a static camera (someone on the board, off it into the
// air, into the water) and tells it from what is not one (a balk, people on
// the deck, someone climbing out), and the time window of the recording each
// dive is analysed from.
//
// The scan looks at a few frames a second, small and grey, against a
// background model (OpenCV's MOG2), and measures each moving blob in the
// plane of the dive through the calibration: its feet and its top in metres
// from the board's tip. That is what makes "on the board" different from
// "walking on the deck behind it", which the picture alone cannot tell.
#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/video/background_segm.hpp>

#include "capture/calibration.h"
#include "capture/live_recording.h"
#include "capture/video_source.h"
#include "core/config.h"

namespace divelab::pipeline {

/// Options of the scan and of the clips (config section `practice`).
struct PracticeOptions {
  /// Frames looked at per second (practice.scan.rate_hz) and their width
  /// (practice.scan.width_px): enough to see a flight of half a second.
  double scan_rate_hz = 15;
  int scan_width_px = 320;
  /// The smallest height above the board (m) of someone standing or pressing
  /// on it (practice.scan.min_person_height_m): above it a walker behind a
  /// 1 m board shows only head and shoulders.
  double min_person_height_m = 1.1;
  /// The longest time from leaving the board to the water (s;
  /// practice.scan.max_flight_s): a 3 m flight lasts about 1.4 s.
  double max_flight_s = 2.5;
  /// Shortest time on the board before a take-off (s; practice.scan.min_on_board_s).
  double min_on_board_s = 0.2;
  /// A dry-land practice (dive.surface: floor): the longest time a jump's
  /// feet are off the floor (s; practice.scan.max_jump_flight_s). A rise of
  /// 1 m takes 0.9 s; longer above the floor is someone behind the plane
  /// of the jump, or standing on a box.
  double max_jump_flight_s = 1.2;
  /// The clip analysed: from this long before the take-off to this long
  /// after the entry (practice.clip.before_takeoff_s, after_entry_s).
  double before_takeoff_s = 2.0;
  double after_entry_s = 1.0;
  /// A live source's recording (practice.live.*).
  capture::LiveRecordingOptions live;
  /// The board's top at rest above the water (m; board.height_above_water_m,
  /// read with the kinematics' options; NaN: not given).
  double board_height_above_water_m = std::numeric_limits<double>::quiet_NaN();
  /// Jumps from the floor (dive.surface: floor, read with the kinematics'
  /// options): the scan looks for feet leaving the floor at y = 0 and coming
  /// back to it, not for a board and water.
  bool floor = false;
  void Check() const;  // error keys: practice.*
  /// The scan of a springboard practice needs the water:
  /// board.height_above_water_m given (nothing on the floor).
  void CheckBoardHeight() const;
};

/// Reads section `practice` (the board's height is the kinematics').
PracticeOptions ReadPracticeOptions(const ConfigSection& root);

/// One dive found: when it left the board and entered the water, and the
/// clip to analyse (recording seconds, on the video's clock). A dry-land
/// jump's `entry_s` is its landing (the flight's end either way), written
/// as `landing_s`.
struct FoundDive {
  double on_board_s = 0, takeoff_s = 0, entry_s = 0;
  double clip_start_s = 0, clip_end_s = 0;
  bool dry_land = false;
};

/// Something that moved but was not a dive, and why.
struct RejectedActivity {
  double start_s = 0, end_s = 0;
  std::string what;  // "balk", "climb_out", "deck", "water"
  std::string why;
};

/// What the scan found.
struct PracticeScan {
  std::vector<FoundDive> dives;
  std::vector<RejectedActivity> rejected;
  double duration_s = 0;
  long frames_looked_at = 0;
};

/// What one looked-at frame showed: the scan's evidence, kept so that a
/// live practice restarted goes on from it without looking again. On the
/// floor, "the board" is the floor: on_board is someone standing on it
/// (feet at y = 0), in_air their feet above it, on_deck someone whose feet
/// are below it (nearer the camera than the plane of the jump).
struct ScanSample {
  double time_s = 0;
  bool on_board = false;  // someone standing or pressing on the board
  double on_board_x_m = 0;
  bool in_air = false;    // someone above the board's level, in front of or over its end
  bool in_water = false;  // something at the water line in front of the board
  bool on_deck = false;   // someone on the deck (their feet at the water's level, off the board)
  double in_air_x_m = 0;  // where (along the plane) the one in the air is
};

/// The scan, fed the recording one piece after another (a live recording's
/// segments) or whole. The background model carries over from one piece to
/// the next; one small frame is in memory at a time.
class PracticeScanner {
 public:
  /// Throws ConfigError for a moving camera or options out of range.
  PracticeScanner(const capture::CalibrationResult& calibration, PracticeOptions options);

  /// Looks at `video`, a piece of the recording whose first frame is at
  /// `offset_s` on the recording's clock.
  void Scan(const std::filesystem::path& video, const capture::VideoOptions& video_options,
            double offset_s = 0);

  /// What was looked at so far, and the same given back (a restart): the
  /// background is then learnt afresh from the next piece.
  nlohmann::ordered_json SamplesJson() const;
  void RestoreSamples(const nlohmann::ordered_json& json);
  double duration_s() const { return duration_s_; }

  /// The dives and the rest from everything looked at so far. With
  /// `still_recording`, what may still become a dive is left out: a dive is
  /// given only once its clip lies inside what was looked at, and nothing in
  /// the last seconds is rejected yet.
  PracticeScan Result(bool still_recording = false) const;

 private:
  PracticeScan FloorResult(bool still_recording) const;
  // The result before any dive: the recording's length and its warnings.
  PracticeScan Started() const;
  capture::CalibrationResult calibration_;
  PracticeOptions options_;
  cv::Ptr<cv::BackgroundSubtractorMOG2> background_;
  long model_samples_ = 0;  // frames the background has learnt from
  cv::Size model_size_;
  std::vector<ScanSample> samples_;
  std::vector<std::string> warnings_;
  double duration_s_ = 0;
  long frames_looked_at_ = 0;
};

/// Scans `video` (static camera, calibrated by `calibration`) whole.
PracticeScan ScanPractice(const std::filesystem::path& video,
                          const capture::VideoOptions& video_options,
                          const capture::CalibrationResult& calibration,
                          const PracticeOptions& options);

/// One dive found as JSON (its times as they are).
nlohmann::ordered_json FoundDiveJson(const FoundDive& dive);

/// The same read back (throws nlohmann::json's exception where it is not).
FoundDive FoundDiveFromJson(const nlohmann::ordered_json& json);

/// The scan as JSON (session.json's `practice` section).
nlohmann::ordered_json PracticeScanJson(const PracticeScan& scan);

}  // namespace divelab::pipeline
