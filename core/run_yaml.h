// run.yaml: the effective configuration written beside every result, so any
// result can be reproduced. One wording, written by one function.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace divelab {

/// The text of run.yaml: a header comment (naming the input when there is
/// one), then the effective configuration with every default.
std::string RunYamlText(std::string_view effective_config_yaml, std::string_view input = {});

/// Writes `dir`/run.yaml atomically.
void WriteRunYaml(const std::filesystem::path& dir, std::string_view effective_config_yaml,
                  std::string_view input = {});

}  // namespace divelab
