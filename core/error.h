// divelab::Error: the one exception type of the project. It carries where the
// problem came from (file, line, config key, frame) and what the user can do.
#pragma once

#include <stdexcept>
#include <string>

namespace divelab {

/// Where an error was found. Empty fields / negative numbers mean "unknown".
struct ErrorContext {
  std::string file;
  int line = -1;
  std::string key;  // config key or CSV column
  long frame = -1;
};

/// An error for the user: a message, its context and a hint on what to do.
/// Thrown inside the library, caught once in app/ and printed as one line.
class Error : public std::runtime_error {
 public:
  explicit Error(std::string message, ErrorContext context = {}, std::string hint = {});

  const std::string& message() const { return message_; }
  const ErrorContext& context() const { return context_; }
  const std::string& hint() const { return hint_; }

  // Builders used where the context becomes known higher up the call chain.
  Error& WithFile(std::string file);
  Error& WithLine(int line);
  Error& WithKey(std::string key);
  Error& WithFrame(long frame);
  Error& WithHint(std::string hint);

  const char* what() const noexcept override { return full_.c_str(); }

 private:
  void Rebuild();

  std::string message_;
  ErrorContext context_;
  std::string hint_;
  std::string full_;
};

}  // namespace divelab
