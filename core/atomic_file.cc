#include "core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "core/error.h"

namespace divelab {

std::filesystem::path TemporarySibling(const std::filesystem::path& target) {
  static std::atomic<long> counter{0};
  return target.parent_path() /
         ("." + target.stem().string() + ".tmp-" + std::to_string(static_cast<long>(::getpid())) +
          "-" + std::to_string(counter++) + target.extension().string());
}

void MoveIntoPlace(const std::filesystem::path& temporary, const std::filesystem::path& target) {
  std::error_code ec;
  std::filesystem::rename(temporary, target, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw ResourceError("cannot move the finished file into place: " + ec.message(),
                        {.file = target.string()},
                        "check that the output folder is writable and not being removed");
  }
}

void WriteFileAtomically(const std::filesystem::path& path, std::string_view content) {
  const std::filesystem::path tmp =
      path.string() + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    throw ResourceError(std::string("cannot create output file: ") + std::strerror(errno),
                        {.file = path.string()},
                        "check that the output folder exists and is writable");
  }
  const size_t written = std::fwrite(content.data(), 1, content.size(), f);
  const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (written != content.size() || !flushed || !closed) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw ResourceError("could not write the whole file (disk full?)", {.file = path.string()},
                        "free some space or choose another --out folder");
  }
  MoveIntoPlace(tmp, path);
}

void EnsureDirectory(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::is_directory(dir, ec)) return;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw ResourceError("cannot create the output folder: " + ec.message(), {.file = dir.string()},
                        "choose a writable --out folder");
  }
}

}  // namespace divelab
