// Reading YAML configuration into Options structs.
//
// A Config is one loaded file. Stages read their options through a
// ConfigSection (a map inside the file), giving each key its default. Every
// key read is recorded, with its effective value, so that
//   * keys nobody asked for are reported as unknown (with their line), and
//   * the effective configuration (defaults included) can be written as run.yaml.
#pragma once

#include <yaml-cpp/yaml.h>

#include "core/error.h"

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace divelab {

class Config;

/// A view on one YAML map of a Config, addressed by a dotted key prefix.
class ConfigSection {
 public:
  /// The nested map `key`; an absent key gives an empty section.
  ConfigSection Section(const std::string& key) const;

  double GetDouble(const std::string& key, double default_value) const;
  int GetInt(const std::string& key, int default_value) const;
  bool GetBool(const std::string& key, bool default_value) const;
  std::string GetString(const std::string& key, const std::string& default_value) const;
  /// A string that must be one of `allowed`.
  std::string GetEnum(const std::string& key, const std::string& default_value,
                      const std::vector<std::string>& allowed) const;
  /// An enum (or a two-way bool) read by name through its table of names;
  /// the default is the struct's own, so it is written nowhere else. An
  /// unknown name is an error that lists the table.
  template <typename E>
  E GetEnum(const std::string& key, E default_value,
            std::initializer_list<std::pair<E, const char*>> names) const {
    std::vector<std::string> allowed;
    std::string default_name;
    for (const auto& [value, name] : names) {
      allowed.push_back(name);
      if (value == default_value && default_name.empty()) default_name = name;
    }
    if (default_name.empty()) ThrowNoDefaultName(key);
    const std::string chosen = GetEnum(key, default_name, allowed);
    for (const auto& [value, name] : names)
      if (chosen == name) return value;
    return default_value;
  }
  std::vector<double> GetDoubleList(const std::string& key,
                                    const std::vector<double>& default_value) const;
  /// A list of rows of `width` numbers, e.g. [[0.0, 0.2, 41e-8, 54e-4], ...].
  std::vector<std::vector<double>> GetRows(const std::string& key, int width) const;
  /// A list of maps; each item is a section (keys "key.0.x", ...) whose
  /// unknown keys are reported like any other.
  std::vector<ConfigSection> GetMaps(const std::string& key) const;
  bool Has(const std::string& key) const;

  /// The full dotted key of `key` inside this section, e.g. "smoothing.spline.criterion".
  std::string Path(const std::string& key) const;

 private:
  [[noreturn]] void ThrowNoDefaultName(const std::string& key) const;
  // A scalar converted by yaml-cpp; `expected` names the type in the message.
  template <typename T>
  T GetScalar(const std::string& key, T default_value, const char* expected) const;
  // One number of a list, finite.
  static double ListNumber(Config& config, const std::string& key, const YAML::Node& item);
  friend class Config;
  ConfigSection(Config* config, YAML::Node node, std::string prefix, bool record_values = true)
      : config_(config),
        node_(std::move(node)),
        prefix_(std::move(prefix)),
        record_values_(record_values) {}
  void Record(const std::string& key, const YAML::Node& value) const;
  /// The value of `key`, or nullopt when absent or null.
  std::optional<YAML::Node> Lookup(const std::string& key) const;

  Config* config_;
  YAML::Node node_;
  std::string prefix_;
  // Items of a list record that their keys were read, but the effective
  // configuration keeps the list as written.
  bool record_values_ = true;
};

/// One key set over a config file's (see Config::Set).
struct ConfigOverride {
  std::string key, value_yaml, origin;
};

/// A `--set KEY=VALUE` option as an override; throws a config error naming
/// the option where there is no key or no '='.
ConfigOverride ParseSetOption(const std::string& key_equals_value);

/// One configuration file (or an empty one), with the bookkeeping of what was read.
class Config {
 public:
  /// Loads `path`; throws divelab::Error on a missing file or a YAML syntax error.
  static std::unique_ptr<Config> Load(const std::filesystem::path& path);
  /// An empty configuration: every key takes its default.
  static std::unique_ptr<Config> Empty();
  /// Parses YAML text; `source_name` is used in error messages.
  static std::unique_ptr<Config> FromString(const std::string& text,
                                            const std::string& source_name);

  ConfigSection Root();

  /// Sets one dotted key (e.g. "dive.code") to a YAML value, over the file's
  /// own: a batch manifest's columns and `analyze --set` go through the same
  /// readers and checks as the file. `origin` ("--set", "session.csv line 4")
  /// takes the place of the file and line in errors about the key.
  void Set(const std::string& dotted_key, const std::string& value_yaml, const std::string& origin);

  /// Throws divelab::Error for the first key in the file that no stage read.
  void CheckNoUnknownKeys() const;
  /// The 1-based line of a dotted key in the file, or -1.
  int LineOf(const std::string& dotted_key) const;
  const std::string& source_name() const { return source_name_; }
  /// Where `dotted_key` was given: its Set() origin, else the file.
  const std::string& KeySource(const std::string& dotted_key) const {
    const std::string* origin = OverrideOrigin(dotted_key);
    return origin != nullptr ? *origin : source_name_;
  }

  /// The effective configuration: every key read, with its value or default.
  std::string EffectiveYaml() const;

 private:
  friend class ConfigSection;
  Config(YAML::Node root, std::string source_name)
      : root_(std::move(root)), source_name_(std::move(source_name)) {}
  void Record(const std::string& dotted_key, const YAML::Node& value);
  void MarkRead(const std::string& dotted_key) { read_keys_.insert(dotted_key); }
  [[noreturn]] void Fail(const std::string& dotted_key, const YAML::Node& at,
                         const std::string& message) const;

  // Where a key set with Set() came from, instead of a line of the file.
  const std::string* OverrideOrigin(const std::string& dotted_key) const;

  YAML::Node root_;
  std::string source_name_;
  std::map<std::string, std::string> overrides_;
  std::set<std::string> read_keys_;
  YAML::Node effective_ = YAML::Node(YAML::NodeType::Map);
};

/// Adds the file name and line of `error.context().key` to a validation error
/// thrown by an Options::Check(), then rethrows it.
[[noreturn]] void RethrowWithConfigLocation(const class Error& error, const Config& config);

/// Reads a stage's options with `read(config.Root())`: validation errors get
/// the file and line of their key, and keys no reader asked for are errors.
template <typename Read>
auto ReadOptions(Config& config, Read read) -> decltype(read(config.Root())) {
  try {
    auto options = read(config.Root());
    config.CheckNoUnknownKeys();
    return options;
  } catch (const Error& e) {
    RethrowWithConfigLocation(e, config);
  }
}

}  // namespace divelab
