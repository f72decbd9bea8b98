#include "advise/answers.h"

#include "core/input_file.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/landmark_track.h"

namespace divelab::advise {

const char* TruthName(Truth t) {
  switch (t) {
    case Truth::kTrue:
      return "yes";
    case Truth::kFalse:
      return "no";
    case Truth::kUnknown:
      return "unknown";
  }
  return "unknown";
}

std::optional<Truth> ParseTruth(std::string value) {
  std::transform(value.begin(), value.end(), value.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (value == "yes" || value == "y" || value == "true") return Truth::kTrue;
  if (value == "no" || value == "n" || value == "false") return Truth::kFalse;
  if (value == "unknown" || value == "u") return Truth::kUnknown;
  return std::nullopt;
}

std::string Evidence::ToString() const {
  std::string s = metric.empty() ? "measurement" : metric;
  if (value) s += fmt::format(" = {:.4g}", *value);
  if (threshold) s += fmt::format(" (threshold {:.4g})", *threshold);
  if (time_s) s += fmt::format(" at t = {:.3f} s", *time_s);
  if (frame) s += fmt::format(", frame {}", *frame);
  return s;
}

std::string ClosestId(std::string_view id, const std::vector<std::string>& candidates) {
  // Levenshtein distance; the knowledge base has a few hundred ids at most.
  std::string best;
  std::size_t best_distance = std::string::npos;
  for (const auto& c : candidates) {
    std::vector<std::size_t> prev(c.size() + 1), cur(c.size() + 1);
    for (std::size_t j = 0; j <= c.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= id.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= c.size(); ++j) {
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (id[i - 1] != c[j - 1])});
      }
      std::swap(prev, cur);
    }
    if (prev[c.size()] < best_distance) {
      best_distance = prev[c.size()];
      best = c;
    }
  }
  return best;
}

namespace {

std::vector<std::string> QuestionIds(const KnowledgeBase& kb) {
  std::vector<std::string> ids;
  for (const auto& q : kb.questions()) ids.push_back(q.id);
  return ids;
}

// The error for a fact id that is not a question of the knowledge base.
Error UnknownFactError(const KnowledgeBase& kb, const std::string& fact, ErrorContext where) {
  if (kb.FindConclusion(fact) != nullptr) {
    return Error(fmt::format("`{}` is a conclusion of the knowledge base; only questions can be "
                             "answered",
                             fact),
                 std::move(where), "remove it: the rules establish it from the answers");
  }
  return Error(fmt::format("unknown fact `{}`", fact), std::move(where),
               fmt::format("did you mean `{}`? `divelab kb lint` lists the knowledge base",
                           ClosestId(fact, QuestionIds(kb))));
}

}  // namespace

AnswersFile AnswersFile::Load(const std::filesystem::path& path, const KnowledgeBase& kb) {
  AnswersFile file;
  file.path_ = path.string();
  const YAML::Node root =
      LoadYaml(path, "answers file", "check the --answers path", {.allow_null_values = false});
  auto line_of = [](const YAML::Node& n) { return n.Mark().line + 1; };
  if (root.IsNull()) return file;
  if (!root.IsMap()) {
    throw Error("an answers file is a map with `answers:` and optionally `faults:`",
                {.file = file.path_, .line = line_of(root)});
  }
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key != "answers" && key != "faults") {
      throw Error(fmt::format("unknown key `{}`", key),
                  {.file = file.path_, .line = line_of(kv.first)},
                  "an answers file has only `answers:` and `faults:`");
    }
  }
  if (const YAML::Node faults = root["faults"]) {
    if (!faults.IsSequence()) {
      throw Error("`faults` must be a list, e.g. [far, twist]",
                  {.file = file.path_, .line = line_of(faults)});
    }
    for (const auto& f : faults) {
      const std::string fault = f.IsScalar() ? f.as<std::string>() : std::string();
      if (kb.FindModuleByFault(fault) == nullptr) {
        std::string valid;
        for (const auto& o : kb.menu_options()) valid += (valid.empty() ? "" : ", ") + o;
        throw Error(fmt::format("unknown fault `{}`", fault),
                    {.file = file.path_, .line = line_of(f)}, "use one of: " + valid);
      }
      file.faults_.push_back({fault, line_of(f)});
    }
  }
  if (const YAML::Node answers = root["answers"]) {
    if (!answers.IsMap()) {
      throw Error("`answers` must map fact ids to yes, no or unknown",
                  {.file = file.path_, .line = line_of(answers)});
    }
    for (const auto& kv : answers) {
      const std::string fact = kv.first.as<std::string>();
      const int line = line_of(kv.first);
      if (kb.FindQuestion(fact) == nullptr) {
        throw UnknownFactError(kb, fact, {.file = file.path_, .line = line});
      }
      const auto value =
          kv.second.IsScalar() ? ParseTruth(kv.second.as<std::string>()) : std::optional<Truth>();
      if (!value) {
        throw Error(fmt::format("invalid answer for `{}`", fact),
                    {.file = file.path_, .line = line_of(kv.second)}, "answer yes, no or unknown");
      }
      file.answers_.push_back({fact, *value, line});
    }
  }
  return file;
}

AnswersFile AnswersFile::FromAnswers(std::vector<FileAnswer> answers, std::vector<FileFault> faults,
                                     std::string name) {
  AnswersFile file;
  file.path_ = std::move(name);
  file.answers_ = std::move(answers);
  file.faults_ = std::move(faults);
  return file;
}

const FileAnswer* AnswersFile::Find(std::string_view fact) const {
  for (const auto& a : answers_) {
    if (a.fact == fact) return &a;
  }
  return nullptr;
}

JsonObservations JsonObservations::Load(const std::filesystem::path& path,
                                        const KnowledgeBase& kb) {
  const std::string name = path.string();
  const nlohmann::json root = LoadJson(path, "observations file", "check --observations");
  if (!root.is_object() || !root.contains("observations") || !root["observations"].is_array()) {
    throw Error("an observations file is {\"observations\": [ ... ]}", {.file = name});
  }
  CheckJsonKeys(root, {"observations", "not_measured", "source"}, name, "");
  JsonObservations result;
  std::size_t index = 0;
  for (const auto& item : root["observations"]) {
    const std::string where = fmt::format("{}, observations[{}]", name, index++);
    auto fail = [&](const std::string& message, const std::string& hint) -> Error {
      return Error(message, {.file = where}, hint);
    };
    if (!item.is_object() || !item.contains("fact") || !item["fact"].is_string()) {
      throw fail("an observation needs a string `fact`", "see README.md, advise");
    }
    const std::string pointer = fmt::format("/observations/{}", index - 1);
    CheckJsonKeys(item, {"fact", "value", "confidence", "evidence", "source"}, name, pointer);
    Observation o;
    o.fact = item["fact"].get<std::string>();
    o.where = where;
    if (kb.FindQuestion(o.fact) == nullptr) {
      throw UnknownFactError(kb, o.fact, {.file = where});
    }
    std::optional<Truth> value;
    if (item.contains("value")) {
      if (item["value"].is_boolean())
        value = item["value"].get<bool>() ? Truth::kTrue : Truth::kFalse;
      if (item["value"].is_string()) value = ParseTruth(item["value"].get<std::string>());
    }
    if (!value)
      throw fail(fmt::format("invalid value for `{}`", o.fact), "use true/false or yes/no/unknown");
    o.value = *value;
    if (item.contains("confidence")) {
      if (!item["confidence"].is_number()) throw fail("`confidence` must be a number", "0 to 1");
      o.confidence = item["confidence"].get<double>();
      if (!(o.confidence >= 0.0 && o.confidence <= 1.0)) {
        throw fail(fmt::format("confidence {} outside [0, 1]", o.confidence), "0 to 1");
      }
    }
    if (item.contains("evidence")) {
      const auto& e = item["evidence"];
      if (!e.is_object()) throw fail("`evidence` must be an object", "see README.md, advise");
      CheckJsonKeys(e, {"metric", "value", "threshold", "time_s", "frame"}, name,
                    pointer + "/evidence");
      auto number = [&](const char* key) -> std::optional<double> {
        if (!e.contains(key)) return std::nullopt;
        if (!e[key].is_number()) throw fail(fmt::format("evidence `{}` must be a number", key), "");
        return e[key].get<double>();
      };
      if (e.contains("metric")) {
        if (!e["metric"].is_string()) throw fail("evidence `metric` must be a string", "");
        o.evidence.metric = e["metric"].get<std::string>();
      }
      o.evidence.value = number("value");
      o.evidence.threshold = number("threshold");
      o.evidence.time_s = number("time_s");
      if (const auto frame = number("frame")) {
        o.evidence.frame = AsFrameNumber(*frame);
        if (!o.evidence.frame) {
          throw fail(fmt::format("evidence `frame` {} is not a frame number", *frame),
                     "a whole number from 0");
        }
      }
    }
    for (const auto& earlier : result.observations_) {
      if (earlier.fact == o.fact) {
        throw fail(fmt::format("`{}` is observed twice (also {})", o.fact, earlier.where),
                   "keep one observation per fact");
      }
    }
    result.observations_.push_back(std::move(o));
  }
  return result;
}

std::optional<Observation> JsonObservations::Find(std::string_view fact) const {
  for (const auto& o : observations_) {
    if (o.fact == fact) return o;
  }
  return std::nullopt;
}

}  // namespace divelab::advise
