#include "core/file_lock.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "core/error.h"

namespace divelab {

FileLock::FileLock(const std::filesystem::path& path, bool wait, const std::string& busy_message,
                   const std::string& busy_hint) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw ResourceError(std::string("cannot create the lock file: ") + std::strerror(errno),
                        {.file = path.string()}, "check that the folder is writable");
  }
  int rc = 0;
  do {
    rc = ::flock(fd_, LOCK_EX | (wait ? 0 : LOCK_NB));
  } while (rc != 0 && errno == EINTR && wait);
  if (rc != 0) {
    const bool busy = errno == EWOULDBLOCK;
    const std::string reason = std::strerror(errno);
    ::close(fd_);
    if (busy) throw ResourceError(busy_message, {.file = path.string()}, busy_hint);
    throw ResourceError("cannot lock the file: " + reason, {.file = path.string()},
                        "a file system without locks (some network mounts) cannot hold it");
  }
}

FileLock::~FileLock() { ::close(fd_); }

}  // namespace divelab
