// Running another program (FFmpeg, ffprobe) without a shell: the paths in
// its arguments are the user's, and a shell would read them as commands.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace divelab {

/// How a program is run.
struct ProgramOptions {
  std::filesystem::path working_dir;  // empty: here
  /// Its standard output, when given (else inherited).
  std::string* standard_output = nullptr;
  /// Its output and errors go nowhere (a chatty program whose exit status
  /// says enough).
  bool quiet = false;
};

/// Runs `argv` (argv[0] looked up on PATH) and waits for it, a signal
/// meanwhile included. Returns its exit status, 128 + the signal that
/// killed it, or -1 when it could not be started.
int RunProgram(const std::vector<std::string>& argv, const ProgramOptions& options = {});

}  // namespace divelab
