// Reading the files a user hands to divelab (configs, answers, landmark
// tables, calibration and observation files): one place that tells a missing
// file from a folder or an unreadable one, and parsers that refuse what YAML
// and JSON libraries silently accept (duplicate keys, keys that are not
// names, numbers out of range), so every such fault is a named input error.
#pragma once

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "core/error.h"

#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>

namespace divelab {

/// The whole file. Throws an error of `kind` unless `path` is a readable
/// regular file: "not found", "is a folder, not a file" or "cannot be read",
/// naming `what` ("answers file") and ending with `hint`.
std::string ReadInputFile(const std::filesystem::path& path, std::string_view what,
                          std::string_view hint, ErrorKind kind = ErrorKind::kInput);

/// Checks, without reading it, that `path` is a readable, non-empty regular
/// file (a video, which is streamed later): the same errors as ReadInputFile,
/// and "is empty (0 bytes)".
void RequireInputFile(const std::filesystem::path& path, std::string_view what,
                      std::string_view hint, ErrorKind kind = ErrorKind::kInput);

/// What a YAML document may contain beyond plain maps, lists and scalars.
struct YamlRules {
  /// Keys such as `athlete.body_mass_kg` (a config reads nested maps only).
  bool allow_dotted_keys = true;
  /// `key: ~` or `key:` with nothing after it.
  bool allow_null_values = true;
};

/// Deepest nesting of maps and lists accepted in a YAML or JSON input.
inline constexpr int kMaxInputNesting = 64;

/// Parses YAML text. Syntax errors carry their line; every map key must be a
/// plain, non-empty name given once; nesting is limited to kMaxInputNesting.
YAML::Node ParseYaml(const std::string& text, const std::string& source, const YamlRules& rules,
                     ErrorKind kind = ErrorKind::kInput);

/// ReadInputFile + ParseYaml.
YAML::Node LoadYaml(const std::filesystem::path& path, std::string_view what, std::string_view hint,
                    const YamlRules& rules, ErrorKind kind = ErrorKind::kInput);

/// Parses JSON text. Syntax errors carry their line; a key repeated in one
/// object, a number beyond the range of a double and nesting deeper than
/// kMaxInputNesting are errors.
nlohmann::json ParseJson(const std::string& text, const std::string& source,
                         ErrorKind kind = ErrorKind::kInput);

/// ReadInputFile + ParseJson.
nlohmann::json LoadJson(const std::filesystem::path& path, std::string_view what,
                        std::string_view hint, ErrorKind kind = ErrorKind::kInput);

/// Throws an input error for the first key of the JSON object `object` that
/// is not in `allowed`, naming the file, the JSON pointer of the object and
/// the keys allowed there (a misspelt key must not be ignored).
void CheckJsonKeys(const nlohmann::json& object, std::initializer_list<std::string_view> allowed,
                   const std::string& source, const std::string& pointer);

/// A YAML value as T (std::string: a single name or text; double: a
/// number). A list, a map or text where a number is due is an input error
/// naming `what`, the file and the value's line, never yaml-cpp's "bad
/// conversion".
template <typename T>
T YamlAs(const YAML::Node& node, std::string_view what, const std::string& file);
template <>
std::string YamlAs<std::string>(const YAML::Node& node, std::string_view what,
                                const std::string& file);
template <>
double YamlAs<double>(const YAML::Node& node, std::string_view what, const std::string& file);

}  // namespace divelab
