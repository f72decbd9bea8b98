// Output files are written whole or not at all: to a temporary file beside the
// target, then renamed over it, so a failed run never leaves half a result.
#pragma once

#include <filesystem>
#include <string_view>

namespace divelab {

/// Writes `content` to `path` atomically (temporary file + rename).
/// Throws divelab::Error naming the path when the file cannot be written.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

/// Creates `dir` (and parents) when missing; throws divelab::Error otherwise.
void EnsureDirectory(const std::filesystem::path& dir);

}  // namespace divelab
