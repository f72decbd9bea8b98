// Shared by the libFuzzer harnesses: the parsers take files, so each input
// is written to one temporary file per process (the fuzzer runs inputs one
// after another in a process).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"

namespace divelab::fuzz {

/// Writes the input to this process's temporary file `name` and returns its path.
inline std::filesystem::path AsFile(const std::uint8_t* data, std::size_t size,
                                    const std::string& name) {
  static const std::filesystem::path dir = [] {
    auto d =
        std::filesystem::temp_directory_path() / ("divelab_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const auto path = dir / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Runs `parse`: a divelab::Error is the parser's answer to bad input; an
/// internal error, any other exception or a crash is a finding.
template <typename Parse>
void Expect(Parse parse) {
  try {
    parse();
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::kInternal) throw;
  }
}

}  // namespace divelab::fuzz
