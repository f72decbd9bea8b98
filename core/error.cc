#include "core/error.h"

#include <fmt/format.h>

namespace divelab {

void RequireRange(double value, double lo, double hi, std::string_view key, std::string_view unit) {
  if (value >= lo && value <= hi) return;
  throw Error(
      fmt::format("must be in [{}, {}]{}{}, got {}", lo, hi, unit.empty() ? "" : " ", unit, value),
      {.key = std::string(key)}, "see configs/default.yaml for its meaning and range");
}

const char* ErrorKindName(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kInput:
      return "input";
    case ErrorKind::kConfig:
      return "config";
    case ErrorKind::kModel:
      return "model";
    case ErrorKind::kResource:
      return "resource";
    case ErrorKind::kInternal:
      return "internal";
  }
  return "internal";
}

int ExitCode(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kInput:
      return 3;
    case ErrorKind::kConfig:
      return 4;
    case ErrorKind::kModel:
      return 5;
    case ErrorKind::kResource:
      return 6;
    case ErrorKind::kInternal:
      return 70;
  }
  return 70;
}

Error::Error(std::string message, ErrorContext context, std::string hint, ErrorKind kind)
    : std::runtime_error(message),
      message_(std::move(message)),
      context_(std::move(context)),
      hint_(std::move(hint)),
      kind_(kind) {
  Rebuild();
}

Error& Error::WithKind(ErrorKind kind) {
  kind_ = kind;
  return *this;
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
