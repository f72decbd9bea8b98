#include "core/error.h"

#include <fmt/format.h>

namespace divelab {

Error::Error(std::string message, ErrorContext context, std::string hint)
    : std::runtime_error(message),
      message_(std::move(message)),
      context_(std::move(context)),
      hint_(std::move(hint)) {
  Rebuild();
}

Error& Error::WithFile(std::string file) {
  context_.file = std::move(file);
  Rebuild();
  return *this;
}
Error& Error::WithLine(int line) {
  context_.line = line;
  Rebuild();
  return *this;
}
Error& Error::WithKey(std::string key) {
  context_.key = std::move(key);
  Rebuild();
  return *this;
}
Error& Error::WithFrame(long frame) {
  context_.frame = frame;
  Rebuild();
  return *this;
}
Error& Error::WithHint(std::string hint) {
  hint_ = std::move(hint);
  Rebuild();
  return *this;
}

void Error::Rebuild() {
  std::string where;
  if (!context_.file.empty()) {
    where = context_.file;
    if (context_.line >= 0) where += fmt::format(":{}", context_.line);
    where += ": ";
  }
  if (!context_.key.empty()) where += context_.key + ": ";
  full_ = where + message_;
  if (context_.frame >= 0) full_ += fmt::format(" (frame {})", context_.frame);
  if (!hint_.empty()) full_ += " — " + hint_;
}

}  // namespace divelab
