// Output files are written whole or not at all: to a temporary file beside the
// target, then renamed over it, so a failed run never leaves half a result.
#pragma once

#include <filesystem>
#include <string_view>

namespace divelab {

/// Writes `content` to `path` atomically (temporary file + rename).
/// Throws divelab::Error naming the path when the file cannot be written.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

/// A temporary name beside `target` that no other process or writer uses
/// (its process id and a counter), keeping the extension a writer such as
/// FFmpeg chooses the container by: for files written in pieces, then renamed.
std::filesystem::path TemporarySibling(const std::filesystem::path& target);

/// Renames a finished temporary file over `target`; throws divelab::Error
/// (resource) naming the target when it cannot, and removes the temporary.
void MoveIntoPlace(const std::filesystem::path& temporary, const std::filesystem::path& target);

/// Creates `dir` (and parents) when missing; throws divelab::Error otherwise.
void EnsureDirectory(const std::filesystem::path& dir);

}  // namespace divelab
