// Streaming video input with true timestamps.
//
// Frames are decoded one at a time through OpenCV's FFmpeg backend; memory
// does not grow with the length of the video. Each frame carries its
// presentation timestamp from the container (not index / fps), so variable
// frame intervals survive.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <limits>
#include <optional>
#include <string>

#include "core/config.h"

namespace divelab::capture {

/// Options of the video input (config section `video`).
struct VideoOptions {
  /// Override of the container's frame rate (Hz, 0 = trust the container).
  /// High-speed footage is often stored with a wrong nominal rate; the
  /// timestamps are then rescaled by container_rate / frame_rate_hz.
  double frame_rate_hz = 0.0;
  /// Trimming, by time (s, on the corrected clock) and by frame index.
  double start_s = 0.0;
  double end_s = std::numeric_limits<double>::infinity();
  long start_frame = 0;
  long end_frame = -1;  // -1: to the end
  void Check() const;   // error keys: video.*
};

/// Reads section `video`.
VideoOptions ReadVideoOptions(const ConfigSection& root);

/// One decoded frame.
struct VideoFrame {
  cv::Mat image;      // BGR, 8 bit
  long index = 0;     // index in the file (0-based, counting trimmed frames)
  double time_s = 0;  // presentation time, corrected by frame_rate_hz
};

/// What the container says about the video.
struct VideoInfo {
  std::string path;
  int width = 0, height = 0;
  double container_rate_hz = 0;
  double rate_hz = 0;              // the rate used (override or container)
  long container_frame_count = 0;  // as stored; may be wrong for broken files
  std::string codec;               // FourCC
};

/// A video file, read frame by frame.
class VideoSource {
 public:
  /// Opens `path`; throws divelab::Error when the file is missing or is not a
  /// video OpenCV can decode.
  VideoSource(const std::filesystem::path& path, const VideoOptions& options);

  const VideoInfo& info() const { return info_; }

  /// The next frame inside the trimming range, or nullopt at the end. A
  /// stream that ends early (truncated or corrupt) ends here with a warning
  /// in `warning()`; frames read before stay valid. Timestamps that go
  /// backwards are an error naming the frame.
  /// `with_image = false` skips the colour conversion and copy (the image
  /// stays empty), for passes that need only some frames' pictures.
  std::optional<VideoFrame> Next(bool with_image = true);

  /// Frames returned so far.
  long frames_read() const { return returned_; }
  /// Empty, or why the stream ended before the container's frame count.
  const std::string& warning() const { return warning_; }

 private:
  cv::VideoCapture capture_;
  VideoOptions options_;
  VideoInfo info_;
  long next_index_ = 0;
  long returned_ = 0;
  double last_time_s_ = -std::numeric_limits<double>::infinity();
  double last_pts_s_ = 0;  // container clock, before the rate override
  bool ended_ = false;
  std::string warning_;
};

/// Checks that presentation times increase; throws divelab::Error naming the
/// frame otherwise. Shared by VideoSource and the tests.
void CheckTimestampOrder(const std::string& path, long frame, double previous_s, double time_s);

}  // namespace divelab::capture
