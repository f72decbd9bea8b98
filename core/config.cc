#include "core/config.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "core/error.h"
#include "core/input_file.h"

namespace divelab {
namespace {

std::string Join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

std::string ScalarText(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  return "nothing";
}

}  // namespace

namespace {

// A config is read through nested sections: a dotted key would never be read,
// and `key: ~` would silently mean "the default".
constexpr YamlRules kConfigRules{.allow_dotted_keys = false, .allow_null_values = false};

YAML::Node CheckedRoot(YAML::Node root, const std::string& source) {
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) {
    throw ConfigError("a config file must be a YAML map of sections", {.file = source},
                      "see configs/default.yaml");
  }
  return root;
}

}  // namespace

std::unique_ptr<Config> Config::Load(const std::filesystem::path& path) {
  YAML::Node root = LoadYaml(path, "config file",
                             "give an existing YAML file with --config (see configs/default.yaml)",
                             kConfigRules, ErrorKind::kConfig);
  return std::unique_ptr<Config>(
      new Config(CheckedRoot(std::move(root), path.string()), path.string()));
}

std::unique_ptr<Config> Config::Empty() {
  return std::unique_ptr<Config>(new Config(YAML::Node(YAML::NodeType::Map), "(defaults)"));
}

std::unique_ptr<Config> Config::FromString(const std::string& text,
                                           const std::string& source_name) {
  YAML::Node root = ParseYaml(text, source_name, kConfigRules, ErrorKind::kConfig);
  return std::unique_ptr<Config>(
      new Config(CheckedRoot(std::move(root), source_name), source_name));
}

ConfigSection Config::Root() { return ConfigSection(this, root_, ""); }

void Config::Record(const std::string& dotted_key, const YAML::Node& value) {
  read_keys_.insert(dotted_key);
  // Rebuild the nested map of the effective configuration.
  YAML::Node node = effective_;
  std::vector<std::string> parts;
  std::stringstream ss(dotted_key);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!node[parts[i]]) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
    node.reset(node[parts[i]]);
  }
  node[parts.back()] = value;
}

void Config::Set(const std::string& dotted_key, const std::string& value_yaml,
                 const std::string& origin) {
  std::vector<std::string> parts;
  std::stringstream ss(dotted_key);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  if (parts.empty() || std::any_of(parts.begin(), parts.end(), [](const std::string& p) {
        return p.empty() || p.find_first_of(" \t:=") != std::string::npos;
      })) {
    throw ConfigError(fmt::format("'{}' is not a config key", dotted_key),
                      {.file = origin, .key = dotted_key},
                      "keys are dotted paths such as dive.code (see configs/default.yaml)");
  }
  YAML::Node value = ParseYaml(value_yaml, origin, kConfigRules, ErrorKind::kConfig);
  if (value.IsNull() || value.IsMap()) {
    throw ConfigError(fmt::format("'{}' is not a value for {}", value_yaml, dotted_key),
                      {.file = origin, .key = dotted_key}, "give a number, a word or a [list]");
  }
  YAML::Node node = root_;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node child = node[parts[i]];
    if (child.IsDefined() && !child.IsNull() && !child.IsMap()) {
      throw ConfigError(
          fmt::format("{} is a value in {}, not a section", Join("", parts[i]), source_name_),
          {.file = origin, .key = dotted_key}, "see configs/default.yaml");
    }
    if (!child.IsDefined() || child.IsNull()) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
    node.reset(node[parts[i]]);
  }
  node[parts.back()] = value;
  overrides_[dotted_key] = origin;
}

const std::string* Config::OverrideOrigin(const std::string& dotted_key) const {
  const auto it = overrides_.find(dotted_key);
  return it == overrides_.end() ? nullptr : &it->second;
}

void Config::Fail(const std::string& dotted_key, const YAML::Node& at,
                  const std::string& message) const {
  if (const std::string* origin = OverrideOrigin(dotted_key)) {
    throw ConfigError(message, {.file = *origin, .key = dotted_key},
                      "see configs/default.yaml for the keys, their units and ranges");
  }
  throw ConfigError(message, {.file = source_name_, .line = at.Mark().line + 1, .key = dotted_key},
                    "see configs/default.yaml for the keys, their units and ranges");
}

void Config::CheckNoUnknownKeys() const {
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& node,
                                                                        const std::string& prefix) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = Join(prefix, it->first.as<std::string>());
      // A section counts as known when any key below it was read or it was read itself.
      if (it->second.IsMap() && !read_keys_.contains(key)) {
        bool any_below = false;
        for (const auto& k : read_keys_) {
          if (k.starts_with(key + ".")) any_below = true;
        }
        if (!any_below) {
          throw ConfigError("unknown config section",
                            {.file = source_name_, .line = it->first.Mark().line + 1, .key = key},
                            "check the spelling against configs/default.yaml");
        }
        walk(it->second, key);
      } else if (it->second.IsSequence() && read_keys_.contains(key)) {
        // Lists of maps: their items' keys are checked too. (A copy: `it->second`
        // belongs to a temporary proxy that would die before the loop body.)
        const YAML::Node items = it->second;
        int i = 0;
        for (const auto& item : items) {
          if (item.IsMap()) walk(item, fmt::format("{}.{}", key, i));
          ++i;
        }
      } else if (!read_keys_.contains(key)) {
        if (const std::string* origin = OverrideOrigin(key)) {
          throw ConfigError("unknown config key", {.file = *origin, .key = key},
                            "check the spelling against configs/default.yaml");
        }
        throw ConfigError("unknown config key",
                          {.file = source_name_, .line = it->first.Mark().line + 1, .key = key},
                          "check the spelling against configs/default.yaml");
      }
    }
  };
  walk(root_, "");
}

int Config::LineOf(const std::string& dotted_key) const {
  if (OverrideOrigin(dotted_key) != nullptr) return -1;
  YAML::Node node = root_;
  std::stringstream ss(dotted_key);
  int line = -1;
  for (std::string part; std::getline(ss, part, '.');) {
    if (!node.IsMap() || !node[part]) return line;
    node.reset(node[part]);
    line = node.Mark().line + 1;
  }
  return line;
}

std::string Config::EffectiveYaml() const {
  YAML::Emitter out;
  out << effective_;
  return std::string(out.c_str()) + "\n";
}

ConfigSection ConfigSection::Section(const std::string& key) const {
  const auto child = Lookup(key);
  if (child && !child->IsMap()) {
    config_->Fail(Path(key), *child, "expected a map of keys, got " + ScalarText(*child));
  }
  return ConfigSection(config_, child ? *child : YAML::Node(YAML::NodeType::Map), Path(key));
}

std::string ConfigSection::Path(const std::string& key) const { return Join(prefix_, key); }

void ConfigSection::Record(const std::string& key, const YAML::Node& value) const {
  if (record_values_) {
    config_->Record(key, value);
  } else {
    config_->MarkRead(key);
  }
}

double ConfigSection::ListNumber(Config& config, const std::string& key, const YAML::Node& item) {
  double value = 0;
  try {
    if (!item.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
    value = item.as<double>();
  } catch (const YAML::Exception&) {
    config.Fail(key, item, fmt::format("expected a number, got '{}'", ScalarText(item)));
  }
  if (!std::isfinite(value)) {
    config.Fail(key, item, fmt::format("expected a finite number, got '{}'", item.Scalar()));
  }
  return value;
}

std::vector<std::vector<double>> ConfigSection::GetRows(const std::string& key, int width) const {
  std::vector<std::vector<double>> rows;
  const auto found = Lookup(key);
  if (!found) return rows;
  if (!found->IsSequence()) config_->Fail(Path(key), *found, "expected a list of rows");
  for (const auto& row : *found) {
    if (!row.IsSequence() || static_cast<int>(row.size()) != width) {
      config_->Fail(Path(key), row, fmt::format("each row needs {} numbers", width));
    }
    std::vector<double> r;
    for (const auto& v : row) {
      r.push_back(ListNumber(*config_, Path(key), v));
    }
    rows.push_back(r);
  }
  Record(Path(key), *found);
  return rows;
}

std::vector<ConfigSection> ConfigSection::GetMaps(const std::string& key) const {
  std::vector<ConfigSection> items;
  const auto found = Lookup(key);
  if (!found) return items;
  if (!found->IsSequence()) config_->Fail(Path(key), *found, "expected a list of maps");
  int i = 0;
  for (const auto& item : *found) {
    if (!item.IsMap()) config_->Fail(Path(key), item, "each item must be a map of keys");
    items.push_back(ConfigSection(config_, item, fmt::format("{}.{}", Path(key), i++), false));
  }
  Record(Path(key), *found);
  return items;
}

std::optional<YAML::Node> ConfigSection::Lookup(const std::string& key) const {
  if (!node_.IsMap()) return std::nullopt;
  // operator[] on a const node does not insert.
  const YAML::Node& const_node = node_;
  YAML::Node child = const_node[key];
  if (!child.IsDefined() || child.IsNull()) return std::nullopt;
  return child;
}

bool ConfigSection::Has(const std::string& key) const { return Lookup(key).has_value(); }

double ConfigSection::GetDouble(const std::string& key, double default_value) const {
  const auto found = Lookup(key);
  const YAML::Node n = found.value_or(YAML::Node());
  double value = default_value;
  if (found) {
    if (!n.IsScalar()) config_->Fail(Path(key), n, "expected a number, got " + ScalarText(n));
    try {
      value = n.as<double>();
    } catch (const YAML::Exception&) {
      config_->Fail(Path(key), n, fmt::format("expected a number, got '{}'", n.Scalar()));
    }
    if (!std::isfinite(value)) {
      config_->Fail(Path(key), n, fmt::format("expected a finite number, got '{}'", n.Scalar()));
    }
  }
  Record(Path(key), YAML::Node(value));
  return value;
}

template <typename T>
T ConfigSection::GetScalar(const std::string& key, T default_value, const char* expected) const {
  const auto found = Lookup(key);
  T value = default_value;
  if (found) {
    try {
      if (!found->IsScalar()) throw YAML::Exception(YAML::Mark(), "");
      value = found->as<T>();
    } catch (const YAML::Exception&) {
      config_->Fail(Path(key), *found,
                    fmt::format("expected {}, got '{}'", expected, ScalarText(*found)));
    }
  }
  Record(Path(key), YAML::Node(value));
  return value;
}

int ConfigSection::GetInt(const std::string& key, int default_value) const {
  return GetScalar<int>(key, default_value, "a whole number");
}

bool ConfigSection::GetBool(const std::string& key, bool default_value) const {
  return GetScalar<bool>(key, default_value, "true or false");
}

std::string ConfigSection::GetString(const std::string& key,
                                     const std::string& default_value) const {
  const auto found = Lookup(key);
  const YAML::Node n = found.value_or(YAML::Node());
  std::string value = default_value;
  if (found) {
    if (!n.IsScalar()) config_->Fail(Path(key), n, "expected text, got " + ScalarText(n));
    value = n.Scalar();
  }
  Record(Path(key), YAML::Node(value));
  return value;
}

std::string ConfigSection::GetEnum(const std::string& key, const std::string& default_value,
                                   const std::vector<std::string>& allowed) const {
  const std::string value = GetString(key, default_value);
  for (const auto& a : allowed) {
    if (a == value) return value;
  }
  config_->Fail(Path(key), Lookup(key).value_or(YAML::Node()),
                fmt::format("'{}' is not one of: {}", value, fmt::join(allowed, ", ")));
}

void ConfigSection::ThrowNoDefaultName(const std::string& key) const {
  throw InternalError(fmt::format("{}: the default is not in the table of names", Path(key)));
}

std::vector<double> ConfigSection::GetDoubleList(const std::string& key,
                                                 const std::vector<double>& default_value) const {
  const auto found = Lookup(key);
  const YAML::Node n = found.value_or(YAML::Node());
  std::vector<double> value = default_value;
  if (found) {
    if (!n.IsSequence()) config_->Fail(Path(key), n, "expected a list of numbers");
    value.clear();
    for (const auto& item : n) {
      value.push_back(ListNumber(*config_, Path(key), item));
    }
  }
  YAML::Node seq(YAML::NodeType::Sequence);
  for (double v : value) seq.push_back(v);
  seq.SetStyle(YAML::EmitterStyle::Flow);
  Record(Path(key), seq);
  return value;
}

void RethrowWithConfigLocation(const Error& error, const Config& config) {
  Error e = error;
  // Whatever an options reader or Check() rejects is a fault of the config
  // (a model, resource or internal error keeps its kind).
  if (e.kind() == ErrorKind::kInput) e.WithKind(ErrorKind::kConfig);
  if (!error.context().key.empty() && error.context().file.empty()) {
    e.WithFile(config.KeySource(error.context().key));
    const int line = config.LineOf(error.context().key);
    if (line > 0) e.WithLine(line);
  }
  throw e;
}

ConfigOverride ParseSetOption(const std::string& key_equals_value) {
  const auto eq = key_equals_value.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(fmt::format("--set {}: expected KEY=VALUE", key_equals_value),
                      {.key = "--set"}, "e.g. --set dive.code=105B (keys: configs/default.yaml)");
  return {key_equals_value.substr(0, eq), key_equals_value.substr(eq + 1),
          "--set " + key_equals_value};
}

}  // namespace divelab
