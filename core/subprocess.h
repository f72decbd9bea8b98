// Running another program (FFmpeg, ffprobe) without a shell: the paths in
// its arguments are the user's, and a shell would read them as commands.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace divelab {

/// Runs `argv` (argv[0] looked up on PATH) in `working_dir` (empty: here)
/// and waits for it, a signal meanwhile included. Its standard output goes
/// to `standard_output` when given (else it is inherited). Returns its exit
/// status, or -1 when it could not be started or was killed by a signal.
int RunProgram(const std::vector<std::string>& argv, const std::filesystem::path& working_dir = {},
               std::string* standard_output = nullptr);

}  // namespace divelab
