// An exclusive lock on a file (flock): the kernel releases it when the process
// dies, so a killed run never leaves anything locked. For the writers that
// must take turns (one batch per folder, the athlete store's read-modify-write).
#pragma once

#include <filesystem>
#include <string>

namespace divelab {

class FileLock {
 public:
  /// Locks `path` (created when absent). `wait`: until it is free; otherwise
  /// a resource error `busy_message` (with `busy_hint`) when another process
  /// holds it. A lock file that cannot be created is a resource error naming it.
  FileLock(const std::filesystem::path& path, bool wait, const std::string& busy_message = {},
           const std::string& busy_hint = {});
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace divelab
