// divelab::Error: the one exception type of the project. It carries where the
// problem came from (file, line, config key, frame) and what the user can do.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace divelab {

/// Where an error was found. Empty fields / negative numbers mean "unknown".
struct ErrorContext {
  std::string file;
  int line = -1;
  std::string key;  // config key or CSV column
  long frame = -1;
};

/// What kind of fault an error reports, so that a program (a batch, a script)
/// can tell "fix this input and skip it" from "stop": each kind has its own
/// exit code (ExitCode below, documented in the README).
enum class ErrorKind {
  kInput,     // a video, landmark file, answers file, ... that cannot be used
  kConfig,    // a config key or command-line option out of range or unknown
  kModel,     // a model file (pose model) missing or corrupt: run scripts/setup
  kResource,  // the machine: an output that cannot be written, a full disk
  kInternal,  // a bug in divelab
};

/// "input", "config", "model", "resource", "internal".
const char* ErrorKindName(ErrorKind kind);

/// The process exit code for an error of `kind`: input 3, config 4, model 5,
/// resource 6, internal 70 (0 is success, 1 a partial failure such as a batch
/// with failed videos, 2 a command-line usage error).
int ExitCode(ErrorKind kind);

/// An error for the user: a message, its context and a hint on what to do.
/// Thrown inside the library, caught once in app/ and printed as one line.
class Error : public std::runtime_error {
 public:
  explicit Error(std::string message, ErrorContext context = {}, std::string hint = {},
                 ErrorKind kind = ErrorKind::kInput);

  const std::string& message() const { return message_; }
  const ErrorContext& context() const { return context_; }
  const std::string& hint() const { return hint_; }
  ErrorKind kind() const { return kind_; }

  // Builders used where the context becomes known higher up the call chain.
  Error& WithFile(std::string file);
  Error& WithLine(int line);
  Error& WithKey(std::string key);
  Error& WithFrame(long frame);
  Error& WithHint(std::string hint);
  Error& WithKind(ErrorKind kind);

  const char* what() const noexcept override { return full_.c_str(); }

 private:
  void Rebuild();

  std::string message_;
  ErrorContext context_;
  std::string hint_;
  ErrorKind kind_ = ErrorKind::kInput;
  std::string full_;
};

/// Shorthands for the kinds other than input.
inline Error ConfigError(std::string message, ErrorContext context = {}, std::string hint = {}) {
  return Error(std::move(message), std::move(context), std::move(hint), ErrorKind::kConfig);
}
inline Error ModelError(std::string message, ErrorContext context = {}, std::string hint = {}) {
  return Error(std::move(message), std::move(context), std::move(hint), ErrorKind::kModel);
}
inline Error ResourceError(std::string message, ErrorContext context = {}, std::string hint = {}) {
  return Error(std::move(message), std::move(context), std::move(hint), ErrorKind::kResource);
}
inline Error InternalError(std::string message, ErrorContext context = {}) {
  return Error(std::move(message), std::move(context), {}, ErrorKind::kInternal);
}

/// Throws an Error for config key `key` unless lo <= value <= hi (NaN fails
/// too): "must be in [lo, hi] <unit>, got <value>". For the options' Check().
void RequireRange(double value, double lo, double hi, std::string_view key,
                  std::string_view unit = "");

}  // namespace divelab
