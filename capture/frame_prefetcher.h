// A video read ahead on a thread of its own, so that decoding overlaps the
// work done on the frames before (bench/pose_bench: decoding is about a tenth
// of the markerless backend's time per frame, and the cores wait for it when
// it runs between frames).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "capture/video_source.h"

namespace divelab::capture {

/// Reads `source` ahead on a thread, up to `capacity` frames (a bounded
/// queue: the video is streamed, never held whole). Frames come out in order;
/// an error the reader meets (timestamps going backwards) is thrown by the
/// Next() that reaches it. The source must outlive the prefetcher and is not
/// to be used directly meanwhile.
class FramePrefetcher {
 public:
  FramePrefetcher(VideoSource& source, std::size_t capacity);
  /// Stops the reader (it finishes the frame it is decoding) and joins it.
  ~FramePrefetcher();
  FramePrefetcher(const FramePrefetcher&) = delete;
  FramePrefetcher& operator=(const FramePrefetcher&) = delete;

  /// The next frame, or nullopt at the end of the source.
  std::optional<VideoFrame> Next();
  /// Frames handed out so far.
  long frames_read() const { return handed_out_; }

 private:
  void Read();

  VideoSource& source_;
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<VideoFrame> queue_;
  bool ended_ = false, stopping_ = false;
  std::exception_ptr error_;
  long handed_out_ = 0;
  std::thread reader_;  // last: started once everything above exists
};

}  // namespace divelab::capture
