// Content hashes for the run manifests: a stage folder records the SHA-256 of
// its inputs and of its files, so that a resumed run can tell a finished,
// untouched result from a stale, foreign or half-written one.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace divelab {

/// SHA-256 of a file's bytes as 64 lower-case hex digits; streamed, so a
/// video of any size costs constant memory. Throws divelab::Error (input)
/// naming the file when it cannot be read.
std::string Sha256OfFile(const std::filesystem::path& path);

/// SHA-256 of bytes in memory.
std::string Sha256OfText(std::string_view bytes);

}  // namespace divelab
