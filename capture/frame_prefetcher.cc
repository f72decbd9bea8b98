#include "capture/frame_prefetcher.h"

#include <algorithm>

namespace divelab::capture {

FramePrefetcher::FramePrefetcher(VideoSource& source, std::size_t capacity)
    : source_(source), capacity_(std::max<std::size_t>(capacity, 1)), reader_([this] { Read(); }) {}

FramePrefetcher::~FramePrefetcher() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  reader_.join();
}

void FramePrefetcher::Read() {
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return stopping_ || queue_.size() < capacity_; });
      if (stopping_) return;
    }
    std::optional<VideoFrame> frame;
    std::exception_ptr error;
    try {
      frame = source_.Next();  // outside the lock: this is the slow part
    } catch (...) {
      error = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      if (error) {
        error_ = error;
      } else if (frame) {
        queue_.push_back(std::move(*frame));
      }
      ended_ = error != nullptr || !frame;
    }
    changed_.notify_all();
    if (error || !frame) return;
  }
}

std::optional<VideoFrame> FramePrefetcher::Next() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return !queue_.empty() || ended_; });
  if (queue_.empty()) {
    if (error_) std::rethrow_exception(error_);
    return std::nullopt;
  }
  VideoFrame frame = std::move(queue_.front());
  queue_.pop_front();
  ++handed_out_;
  lock.unlock();
  changed_.notify_all();
  return frame;
}

}  // namespace divelab::capture
