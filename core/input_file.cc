#include "core/input_file.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/depthguard.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace divelab {
namespace {

Error Make(ErrorKind kind, std::string message, ErrorContext context, std::string hint) {
  return Error(std::move(message), std::move(context), std::move(hint), kind);
}

// yaml-cpp shares an aliased node rather than copying it, so parsing is
// linear, but every walk over the tree (this one, the config's key checks)
// visits an alias's nodes once per reference: nine anchors each repeating
// the one before nine times ("billion laughs") are 10^9 visits. No divelab
// input has more than a few thousand values.
constexpr long kMaxYamlValues = 200'000;
// The largest divelab YAML (the knowledge base's biggest file) is tens of
// kilobytes.
constexpr std::size_t kMaxYamlBytes = 8u << 20;

void ValidateYaml(const YAML::Node& node, int depth, const std::string& path,
                  const std::string& source, const YamlRules& rules, ErrorKind kind, long& values) {
  const int line = node.Mark().line + 1;
  if (++values > kMaxYamlValues) {
    throw Make(kind,
               fmt::format("the file holds more than {} values once its aliases (*name) are "
                           "expanded",
                           kMaxYamlValues),
               {.file = source, .line = line},
               "no divelab input is this large: write the values out instead of aliases that "
               "repeat each other");
  }
  if (depth > kMaxInputNesting) {
    throw Make(kind, fmt::format("nested deeper than {} levels", kMaxInputNesting),
               {.file = source, .line = line}, "no divelab input nests this deep: check the file");
  }
  if (node.IsSequence()) {
    int i = 0;
    for (const auto& item : node) {
      ValidateYaml(item, depth + 1, fmt::format("{}.{}", path, i++), source, rules, kind, values);
    }
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> seen;  // key -> line
  for (const auto& kv : node) {
    const int key_line = kv.first.Mark().line + 1;
    if (!kv.first.IsScalar() || kv.first.Scalar().empty()) {
      throw Make(kind,
                 kv.first.IsNull() ? "a key is null (~ or nothing before the colon)"
                                   : "a key is a list or a map, not a name",
                 {.file = source, .line = key_line}, "write each key as a plain name");
    }
    const std::string key = kv.first.Scalar();
    const std::string dotted = path.empty() ? key : path + "." + key;
    if (const auto [it, inserted] = seen.emplace(key, key_line); !inserted) {
      throw Make(kind, fmt::format("key '{}' is given twice (also at line {})", key, it->second),
                 {.file = source, .line = key_line, .key = dotted},
                 "keep one of them: a repeated key would silently override the other");
    }
    if (!rules.allow_dotted_keys && key.find('.') != std::string::npos) {
      throw Make(kind, fmt::format("key '{}' has a dot in it", key),
                 {.file = source, .line = key_line, .key = dotted},
                 fmt::format("nest it instead: '{}:' on one line, then '  {}:' indented under it",
                             key.substr(0, key.find('.')), key.substr(key.find('.') + 1)));
    }
    if (!rules.allow_null_values && kv.second.IsNull()) {
      throw Make(kind, fmt::format("key '{}' has no value (~ or nothing after the colon)", key),
                 {.file = source, .line = key_line, .key = dotted},
                 "give it a value, or delete the line to use the default");
    }
    ValidateYaml(kv.second, depth + 1, dotted, source, rules, kind, values);
  }
}

int LineOfByte(const std::string& text, std::size_t byte) {
  const std::size_t at = std::min(byte, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

}  // namespace

namespace {

void CheckIsRegularFile(const std::filesystem::path& path, std::string_view what,
                        std::string_view hint, ErrorKind kind) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (path.empty() || !std::filesystem::exists(status)) {
    throw Make(kind, fmt::format("{} not found", what), {.file = path.string()}, std::string(hint));
  }
  if (std::filesystem::is_directory(status)) {
    throw Make(kind, fmt::format("the {} is a folder, not a file", what), {.file = path.string()},
               std::string(hint));
  }
  if (!std::filesystem::is_regular_file(status)) {
    throw Make(kind, fmt::format("the {} is not a regular file (a device or a pipe)", what),
               {.file = path.string()}, std::string(hint));
  }
}

std::ifstream OpenOrThrow(const std::filesystem::path& path, std::string_view what,
                          ErrorKind kind) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Make(kind, fmt::format("the {} cannot be read: {}", what, std::strerror(errno)),
               {.file = path.string()}, "check its permissions");
  }
  return in;
}

}  // namespace

void RequireInputFile(const std::filesystem::path& path, std::string_view what,
                      std::string_view hint, ErrorKind kind) {
  CheckIsRegularFile(path, what, hint, kind);
  OpenOrThrow(path, what, kind);
  std::error_code ec;
  if (std::filesystem::file_size(path, ec) == 0 && !ec) {
    throw Make(kind, fmt::format("the {} is empty (0 bytes)", what), {.file = path.string()},
               std::string(hint));
  }
}

std::string ReadInputFile(const std::filesystem::path& path, std::string_view what,
                          std::string_view hint, ErrorKind kind) {
  CheckIsRegularFile(path, what, hint, kind);
  std::ifstream in = OpenOrThrow(path, what, kind);
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    throw Make(kind, fmt::format("reading the {} failed", what), {.file = path.string()},
               std::string(hint));
  }
  return ss.str();
}

YAML::Node ParseYaml(const std::string& text, const std::string& source, const YamlRules& rules,
                     ErrorKind kind) {
  if (text.size() > kMaxYamlBytes) {
    throw Make(kind,
               fmt::format("the file is {} MB; divelab's YAML inputs are far below {} MB",
                           text.size() >> 20, kMaxYamlBytes >> 20),
               {.file = source}, "check that this is the file you meant");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw Make(kind, fmt::format("nested deeper than {} levels", kMaxInputNesting),
               {.file = source, .line = e.mark.line + 1},
               "no divelab input nests this deep: check the file");
  } catch (const YAML::Exception& e) {
    throw Make(kind, "YAML syntax error: " + e.msg, {.file = source, .line = e.mark.line + 1},
               "fix the YAML at that line");
  }
  long values = 0;
  ValidateYaml(root, 0, "", source, rules, kind, values);
  return root;
}

YAML::Node LoadYaml(const std::filesystem::path& path, std::string_view what, std::string_view hint,
                    const YamlRules& rules, ErrorKind kind) {
  return ParseYaml(ReadInputFile(path, what, hint, kind), path.string(), rules, kind);
}

nlohmann::json ParseJson(const std::string& text, const std::string& source, ErrorKind kind) {
  // nlohmann-json keeps the last of two equal keys and has no depth limit of
  // its own; its parser callback sees every key and nesting level, so both
  // are checked while parsing.
  std::vector<std::vector<std::string>> keys;  // per open object
  const auto check = [&](int depth, nlohmann::json::parse_event_t event,
                         nlohmann::json& parsed) -> bool {
    using Event = nlohmann::json::parse_event_t;
    if (depth > kMaxInputNesting) {
      throw Make(kind, fmt::format("nested deeper than {} levels", kMaxInputNesting),
                 {.file = source}, "no divelab input nests this deep: check the file");
    }
    if (event == Event::object_start) keys.emplace_back();
    if (event == Event::object_end && !keys.empty()) keys.pop_back();
    if (event == Event::key && !keys.empty()) {
      const std::string key = parsed.get<std::string>();
      auto& open = keys.back();
      if (std::find(open.begin(), open.end(), key) != open.end()) {
        throw Make(kind, fmt::format("key \"{}\" is given twice in one object", key),
                   {.file = source, .key = key},
                   "keep one of them: a repeated key would silently override the other");
      }
      open.push_back(key);
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, check);
  } catch (const nlohmann::json::parse_error& e) {
    throw Make(kind, fmt::format("JSON syntax error: {}", e.what()),
               {.file = source, .line = LineOfByte(text, e.byte)}, "fix the JSON at that line");
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond a double ("1e400").
    throw Make(kind, fmt::format("a number is out of range: {}", e.what()), {.file = source},
               "numbers must fit a double (about +-1.8e308)");
  } catch (const nlohmann::json::exception& e) {
    throw Make(kind, fmt::format("JSON error: {}", e.what()), {.file = source},
               "fix the JSON file");
  }
}

nlohmann::json LoadJson(const std::filesystem::path& path, std::string_view what,
                        std::string_view hint, ErrorKind kind) {
  return ParseJson(ReadInputFile(path, what, hint, kind), path.string(), kind);
}

void CheckJsonKeys(const nlohmann::json& object, std::initializer_list<std::string_view> allowed,
                   const std::string& source, const std::string& pointer) {
  if (!object.is_object()) return;
  for (const auto& [key, value] : object.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    throw Error(fmt::format("unknown key \"{}\" at {}", key, pointer.empty() ? "/" : pointer),
                {.file = source, .key = key},
                fmt::format("the keys allowed there are: {}", fmt::join(allowed, ", ")));
  }
}

namespace {

[[noreturn]] void WrongYamlType(const YAML::Node& node, std::string_view what,
                                std::string_view expected, const std::string& file) {
  const std::string shape = node.IsSequence() ? "a list"
                            : node.IsMap()    ? "a map"
                            : node.IsNull()   ? "nothing"
                                              : "'" + node.Scalar() + "'";
  throw Error(fmt::format("{} must be {}, not {}", what, expected, shape),
              {.file = file, .line = node.Mark().line >= 0 ? node.Mark().line + 1 : 0});
}

}  // namespace

template <>
std::string YamlAs<std::string>(const YAML::Node& node, std::string_view what,
                                const std::string& file) {
  if (!node.IsScalar()) WrongYamlType(node, what, "a single name", file);
  return node.Scalar();
}

template <>
double YamlAs<double>(const YAML::Node& node, std::string_view what, const std::string& file) {
  if (!node.IsScalar()) WrongYamlType(node, what, "a number", file);
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    WrongYamlType(node, what, "a number", file);
  }
}

}  // namespace divelab
