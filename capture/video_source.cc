#include "capture/video_source.h"

#include <fmt/format.h>

#include <cmath>

#include "core/error.h"

namespace divelab::capture {

void VideoOptions::Check() const {
  // 0: the container's rate; the fastest sports cameras film 10,000 frames a second.
  RequireRange(frame_rate_hz, 0, 10000, "video.frame_rate_hz", "Hz");
  if (!(start_s >= 0)) throw Error("must be >= 0", {.key = "video.start_s"});
  if (!(end_s > start_s)) throw Error("must be after video.start_s", {.key = "video.end_s"});
  if (start_frame < 0) throw Error("must be >= 0", {.key = "video.start_frame"});
  if (end_frame != -1 && end_frame <= start_frame) {
    throw Error("must be -1 (to the end) or after video.start_frame", {.key = "video.end_frame"});
  }
}

VideoOptions ReadVideoOptions(const ConfigSection& root) {
  const ConfigSection s = root.Section("video");
  VideoOptions o;
  o.frame_rate_hz = s.GetDouble("frame_rate_hz", o.frame_rate_hz);
  o.start_s = s.GetDouble("start_s", o.start_s);
  const double end = s.GetDouble("end_s", 0.0);
  o.end_s = end > 0 ? end : std::numeric_limits<double>::infinity();
  o.start_frame = s.GetInt("start_frame", 0);
  o.end_frame = s.GetInt("end_frame", -1);
  o.Check();
  return o;
}

void CheckTimestampOrder(const std::string& path, long frame, double previous_s, double time_s) {
  if (time_s > previous_s) return;
  throw Error(fmt::format("timestamps go backwards: frame {} is at {:.6f} s, the frame before at "
                          "{:.6f} s",
                          frame, time_s, previous_s),
              {.file = path, .frame = frame},
              "re-mux the file with fresh timestamps, e.g. ffmpeg -fflags +genpts -i IN -c copy "
              "OUT.mkv, or set video.frame_rate_hz to use evenly spaced times");
}

VideoSource::VideoSource(const std::filesystem::path& path, const VideoOptions& options)
    : options_(options) {
  options_.Check();
  info_.path = path.string();
  if (!std::filesystem::exists(path)) {
    throw Error("video file not found", {.file = info_.path}, "check the path");
  }
  if (!capture_.open(info_.path, cv::CAP_FFMPEG)) {
    throw Error("cannot open the file as a video", {.file = info_.path},
                "is it a video? OpenCV's FFmpeg backend reads MP4, MKV, AVI, MOV; check it with "
                "`ffprobe`");
  }
  info_.width = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH));
  info_.height = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT));
  info_.container_rate_hz = capture_.get(cv::CAP_PROP_FPS);
  info_.container_frame_count = static_cast<long>(capture_.get(cv::CAP_PROP_FRAME_COUNT));
  const int fourcc = static_cast<int>(capture_.get(cv::CAP_PROP_FOURCC));
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
    info_.codec += (c >= 32 && c < 127) ? c : '?';
  }
  if (info_.width <= 0 || info_.height <= 0) {
    throw Error("the file has no video stream", {.file = info_.path}, "check it with `ffprobe`");
  }
  if (info_.container_frame_count == 1) {
    // FFmpeg opens a PNG or JPEG (whatever its name) as a one-frame stream.
    throw Error(fmt::format("the file holds a single picture ({}), not a video", info_.codec),
                {.file = info_.path}, "give the recorded video of the dive");
  }
  info_.rate_hz = options_.frame_rate_hz > 0 ? options_.frame_rate_hz : info_.container_rate_hz;
}

std::optional<VideoFrame> VideoSource::Next(bool with_image) {
  while (!ended_) {
    VideoFrame frame;
    const bool ok =
        with_image ? capture_.read(frame.image) && !frame.image.empty() : capture_.grab();
    if (!ok) {
      ended_ = true;
      if (next_index_ == 0) {
        throw Error("the video contains no frames", {.file = info_.path},
                    "the file may be empty or damaged; check it with `ffprobe`");
      }
      if (info_.container_frame_count > 0 && next_index_ < info_.container_frame_count - 1) {
        warning_ = fmt::format(
            "the stream ended after {} of the {} frames the container announces (truncated or "
            "corrupt); the last good frame is {} at {:.3f} s; the frames read are kept",
            next_index_, info_.container_frame_count, next_index_ - 1, last_time_s_);
      }
      break;
    }
    frame.index = next_index_++;
    double pts_s = capture_.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
    const double nominal_step_s = info_.container_rate_hz > 0 ? 1.0 / info_.container_rate_hz : 1.0;
    if (!std::isfinite(pts_s) || (pts_s <= 0 && frame.index > 0)) {
      // No timestamp: OpenCV reports 0 for the frames a decoder with B-frames
      // flushes at the end of the stream, and some containers have none.
      // Step on from the previous frame at the nominal rate.
      pts_s = frame.index == 0 ? 0.0 : last_pts_s_ + nominal_step_s;
    }
    last_pts_s_ = pts_s;
    if (options_.frame_rate_hz > 0 && info_.container_rate_hz > 0) {
      pts_s *= info_.container_rate_hz / options_.frame_rate_hz;
    }
    frame.time_s = pts_s;
    CheckTimestampOrder(info_.path, frame.index, last_time_s_, frame.time_s);
    last_time_s_ = frame.time_s;
    // Times compare with a nanosecond of slack: 35 / 50 is not exactly 0.7.
    constexpr double kSlack_s = 1e-9;
    if (frame.index < options_.start_frame || frame.time_s < options_.start_s - kSlack_s) continue;
    if ((options_.end_frame >= 0 && frame.index >= options_.end_frame) ||
        frame.time_s > options_.end_s + kSlack_s) {
      ended_ = true;
      break;
    }
    ++returned_;
    return frame;
  }
  return std::nullopt;
}

}  // namespace divelab::capture
