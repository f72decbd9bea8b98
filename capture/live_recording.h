// A live source (a V4L2 camera, a network stream: RTSP, HTTP, UDP MPEG-TS)
// recorded to disk as it arrives, by FFmpeg in a process of its own, in
// short MPEG-TS segments: a segment once closed is a complete file that the
// scan and the clips read while the recording goes on, and a stop, a crash
// or a full disk loses at most the segment being written (MPEG-TS has no
// index to finish: even that one stays readable up to its last packet).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace divelab::capture {

/// How a live source is recorded (config section `practice.live`).
struct LiveRecordingOptions {
  /// The segments' length (s; practice.live.segment_s): a dive is seen
  /// this much after its end at the latest. A stream copied as it comes is
  /// cut at its key frames only, so its segments are at least a GOP long.
  double segment_s = 2.0;
  /// No new data for this long (s; practice.live.stall_s) and the source is
  /// taken as gone (a camera unplugged, a stream stopped).
  double stall_s = 10.0;
  void Check() const;  // error keys: practice.live.*
};

/// One closed segment of a recording, its times on the recording's clock
/// (as FFmpeg's segment list gives them).
struct RecordedSegment {
  std::filesystem::path path;
  double start_s = 0, end_s = 0;
};

/// The closed segments in `dir` (its segment list), in order. A segment
/// still open when its recorder died is given too when `with_unlisted`,
/// from the last listed end, its end unknown (NaN).
std::vector<RecordedSegment> ReadRecordedSegments(const std::filesystem::path& dir,
                                                  bool with_unlisted = false);

/// Places segments on the recording's clock by their own timestamps: each
/// starts where its first frame is, against the first segment's first
/// frame, and ends where the next starts. FFmpeg's segment list counts from
/// the first packet's decoding time, which a B-frame delay puts before the
/// first frame (two frames for x264's defaults), and the scan and the clips
/// go by the frames. Each segment is probed once (ffprobe).
class SegmentClock {
 public:
  /// `listed` as ReadRecordedSegments gives them; throws ResourceError when
  /// a segment's timestamps cannot be read.
  std::vector<RecordedSegment> Place(std::vector<RecordedSegment> listed);

 private:
  std::map<std::string, double> first_frame_s_;  // by file name
};

/// Whether `source` names a live source rather than a file: a URL
/// (scheme://...) or a device (/dev/...).
bool IsLiveSource(const std::string& source);

/// FFmpeg recording `source` into `dir` (part-NNNNN.ts, segments.csv,
/// recorder.log). The process ends with the recorder; if divelab dies
/// first, FFmpeg is told to stop (it closes its segment).
class LiveRecorder {
 public:
  /// Starts FFmpeg. Throws ResourceError when it cannot be started.
  LiveRecorder(std::string source, std::filesystem::path dir, LiveRecordingOptions options);
  ~LiveRecorder();
  LiveRecorder(const LiveRecorder&) = delete;
  LiveRecorder& operator=(const LiveRecorder&) = delete;

  /// Whether FFmpeg still records. Stops it when no data came for stall_s.
  bool Running();
  /// Asks FFmpeg to stop (it closes the open segment) and waits for it.
  void Stop();
  /// FFmpeg's process, and its end when another wait reaped it (a batch
  /// waiting for any of its children).
  pid_t pid() const { return pid_; }
  void Reaped(int wait_status);

  /// Why the recording ended ("" while it runs).
  const std::string& end_reason() const { return end_reason_; }
  /// Whether it ended by a failure (FFmpeg's error, a signal it was killed
  /// by, a write that failed), not by the source's end, a stall or Stop().
  bool failed() const { return failed_; }
  /// The last lines FFmpeg wrote to its log.
  std::string LogTail() const;
  const std::filesystem::path& dir() const { return dir_; }

 private:
  void Ended(int wait_status);
  std::string source_;
  std::filesystem::path dir_;
  LiveRecordingOptions options_;
  pid_t pid_ = -1;
  bool stopping_ = false, failed_ = false;
  std::string end_reason_;
  std::uintmax_t last_bytes_ = 0;
  std::chrono::steady_clock::time_point last_progress_;
};

}  // namespace divelab::capture
