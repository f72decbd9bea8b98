#include "advise/knowledge_base.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <set>

#include "core/error.h"
#include "core/input_file.h"

namespace divelab::advise {

std::string SourceLocation::ToString() const {
  if (line > 0) return fmt::format("{}:{}", file, line);
  return file;
}

std::string NormaliseTerm(std::string_view word) {
  std::string out;
  for (char c : word) {
    if (c == ' ' || c == '-' || c == '_') {
      if (!out.empty() && out.back() != '_') out += '_';
    } else {
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

std::vector<std::string> UpperCasePhrases(std::string_view text) {
  // A word is upper case when it has at least two letters and no lower-case
  // letter; hyphens and slashes stay inside a word (TAKE-OFF, KICKOUT/EXTENSION).
  std::vector<std::string> phrases;
  std::string current;
  std::size_t i = 0;
  auto flush = [&] {
    if (!current.empty()) phrases.push_back(current);
    current.clear();
  };
  while (i < text.size()) {
    if (!std::isalpha(static_cast<unsigned char>(text[i]))) {
      // Only a single space joins two upper-case words into one phrase.
      if (text[i] != ' ') flush();
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && (std::isalpha(static_cast<unsigned char>(text[j])) ||
                               ((text[j] == '-' || text[j] == '/') && j + 1 < text.size() &&
                                std::isalpha(static_cast<unsigned char>(text[j + 1]))))) {
      ++j;
    }
    const std::string_view word = text.substr(i, j - i);
    int letters = 0;
    bool lower = false;
    for (char c : word) {
      if (std::isalpha(static_cast<unsigned char>(c))) ++letters;
      if (std::islower(static_cast<unsigned char>(c))) lower = true;
    }
    if (letters >= 2 && !lower) {
      if (!current.empty()) current += ' ';
      current += word;
    } else {
      flush();
    }
    i = j;
  }
  flush();
  return phrases;
}

// Reads the YAML files into a KnowledgeBase, checking the shape of every entry
// (required fields, types, known keys) so a typo fails at load with its line.
class KnowledgeBaseLoader {
 public:
  explicit KnowledgeBaseLoader(KnowledgeBase& kb) : kb_(kb) {}

  void LoadIndex(const std::filesystem::path& dir) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
      throw Error(std::filesystem::exists(dir, ec)
                      ? "the knowledge base is a folder with kb.yaml in it, not a file"
                      : "knowledge base folder not found",
                  {.file = dir.string()},
                  "give the folder that holds kb.yaml (the shipped one is advise/knowledge_base)");
    }
    const auto index_path = dir / "kb.yaml";
    const YAML::Node index = Parse(index_path);
    file_ = index_path.string();
    kb_.index_location_ = {file_, 1};
    CheckKeys(index, {"files", "start", "menu"}, "kb.yaml");
    kb_.start_module_ = RequiredString(index, "start", "kb.yaml");
    const YAML::Node menu = Required(index, "menu", "kb.yaml");
    CheckKeys(menu, {"prompt", "options"}, "menu");
    kb_.menu_prompt_ = RequiredString(menu, "prompt", "menu");
    kb_.menu_options_ = StringList(menu, "options", "menu");
    const YAML::Node files = Required(index, "files", "kb.yaml");
    if (!files.IsSequence()) Fail(files, "`files` must be a list of file names", "kb.yaml");
    std::vector<std::string> names;
    for (const auto& f : files) names.push_back(Scalar(f, "files"));
    for (const auto& name : names) LoadFile(dir / name);
  }

 private:
  KnowledgeBase& kb_;
  std::string file_;
  std::string module_;

  static YAML::Node Parse(const std::filesystem::path& path) {
    return LoadYaml(
        path, "knowledge base file",
        "check the files listed in kb.yaml, or pass --kb with the knowledge base folder", {});
  }

  SourceLocation Where(const YAML::Node& node) const { return {file_, node.Mark().line + 1}; }

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& message,
                         const std::string& entry) const {
    throw Error(fmt::format("{} (in {})", message, entry),
                {.file = file_, .line = node.Mark().line + 1},
                "see the format described at the top of advise/kb/kb.yaml and README.md");
  }

  void CheckKeys(const YAML::Node& map, std::initializer_list<const char*> allowed,
                 const std::string& entry) const {
    if (!map.IsMap()) Fail(map, "expected a map of keys", entry);
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        Fail(kv.first, fmt::format("unknown key `{}`; allowed: {}", key, list), entry);
      }
    }
  }

  YAML::Node Required(const YAML::Node& map, const char* key, const std::string& entry) const {
    const YAML::Node node = map[key];
    if (!node) Fail(map, fmt::format("missing `{}`", key), entry);
    return node;
  }

  std::string Scalar(const YAML::Node& node, const std::string& entry) const {
    if (!node.IsScalar()) Fail(node, "expected a single value", entry);
    return node.as<std::string>();
  }

  std::string RequiredString(const YAML::Node& map, const char* key,
                             const std::string& entry) const {
    const std::string s = Scalar(Required(map, key, entry), entry);
    if (s.empty()) Fail(map[key], fmt::format("`{}` is empty", key), entry);
    return Trim(s);
  }

  std::string OptionalString(const YAML::Node& map, const char* key,
                             const std::string& entry) const {
    const YAML::Node node = map[key];
    return node ? Trim(Scalar(node, entry)) : std::string();
  }

  bool OptionalBool(const YAML::Node& map, const char* key, const std::string& entry) const {
    const YAML::Node node = map[key];
    if (!node) return false;
    const std::string s = Scalar(node, entry);
    if (s == "true" || s == "yes") return true;
    if (s == "false" || s == "no") return false;
    Fail(node, fmt::format("`{}` must be true or false, not `{}`", key, s), entry);
  }

  std::vector<std::string> StringList(const YAML::Node& map, const char* key,
                                      const std::string& entry) const {
    std::vector<std::string> out;
    const YAML::Node node = map[key];
    if (!node) return out;
    if (!node.IsSequence()) Fail(node, fmt::format("`{}` must be a list", key), entry);
    for (const auto& item : node) out.push_back(Scalar(item, entry));
    return out;
  }

  static std::string Trim(std::string s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    std::size_t i = 0;
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    return s.substr(i);
  }

  template <typename T>
  void Add(std::vector<T>& list, std::map<std::string, std::size_t, std::less<>>& index,
           const char* kind, T item) {
    const auto found = index.find(item.id);
    if (found != index.end()) {
      kb_.duplicates_.push_back({kind, item.id, list[found->second].where, item.where});
      return;
    }
    index.emplace(item.id, list.size());
    list.push_back(std::move(item));
  }

  void LoadFile(const std::filesystem::path& path) {
    const YAML::Node root = Parse(path);
    file_ = path.string();
    module_.clear();
    const std::string entry = path.filename().string();
    CheckKeys(root, {"module", "questions", "conclusions", "rules", "advice", "terms"}, entry);
    if (root["module"]) LoadModule(root["module"]);
    for (const char* section : {"questions", "conclusions", "rules", "advice", "terms"}) {
      const YAML::Node list = root[section];
      if (!list) continue;
      if (!list.IsSequence()) Fail(list, fmt::format("`{}` must be a list", section), entry);
      for (const auto& item : list) {
        const std::string s = section;
        if (s == "questions") LoadQuestion(item);
        if (s == "conclusions") LoadConclusion(item);
        if (s == "rules") LoadRule(item);
        if (s == "advice") LoadAdvice(item);
        if (s == "terms") LoadTerm(item);
      }
    }
  }

  void LoadModule(const YAML::Node& node) {
    CheckKeys(node, {"id", "title", "fault", "menu_label", "goals"}, "module");
    Module m;
    m.id = RequiredString(node, "id", "module");
    const std::string entry = "module " + m.id;
    m.title = RequiredString(node, "title", entry);
    m.fault = OptionalString(node, "fault", entry);
    m.menu_label = OptionalString(node, "menu_label", entry);
    if (!m.fault.empty() && m.menu_label.empty())
      Fail(node, "a fault module needs a menu_label", entry);
    m.goals = StringList(node, "goals", entry);
    if (m.goals.empty()) Fail(node, "a module needs at least one goal", entry);
    m.where = Where(node);
    module_ = m.id;
    Add(kb_.modules_, kb_.module_index_, "module", std::move(m));
  }

  std::string EntryId(const YAML::Node& node, const char* kind) const {
    if (!node.IsMap()) Fail(node, fmt::format("each {} must be a map with an id", kind), kind);
    return RequiredString(node, "id", kind);
  }

  void LoadQuestion(const YAML::Node& node) {
    Question q;
    q.id = EntryId(node, "question");
    const std::string entry = "question " + q.id;
    CheckKeys(node, {"id", "text", "terms", "control", "default", "scope", "measurable", "note"},
              entry);
    q.module = module_;
    q.text = RequiredString(node, "text", entry);
    q.terms = StringList(node, "terms", entry);
    q.control = OptionalBool(node, "control", entry);
    if (node["default"]) {
      if (!q.control) Fail(node["default"], "only a control question has a default", entry);
      q.default_yes = OptionalBool(node, "default", entry);
    }
    const std::string scope = OptionalString(node, "scope", entry);
    if (!scope.empty() && scope != "visit" && scope != "consultation") {
      Fail(node["scope"], "`scope` must be `visit` or `consultation`", entry);
    }
    q.visit_scoped = scope == "visit";
    q.measurable = OptionalString(node, "measurable", entry);
    q.note = OptionalString(node, "note", entry);
    q.where = Where(node);
    Add(kb_.questions_, kb_.question_index_, "question", std::move(q));
  }

  void LoadConclusion(const YAML::Node& node) {
    Conclusion c;
    c.id = EntryId(node, "conclusion");
    const std::string entry = "conclusion " + c.id;
    CheckKeys(node, {"id", "text", "kind", "action", "advice", "show", "suggests"}, entry);
    c.module = module_;
    c.text = RequiredString(node, "text", entry);
    const std::string kind = OptionalString(node, "kind", entry);
    if (!kind.empty() && kind != "hypothesis" && kind != "intermediate") {
      Fail(node["kind"], "`kind` must be `intermediate` or `hypothesis`", entry);
    }
    c.hypothesis = kind == "hypothesis";
    const std::string action = OptionalString(node, "action", entry);
    if (action == "choose_fault") {
      c.action = ConclusionAction::kChooseFault;
    } else if (!action.empty()) {
      Fail(node["action"], "`action` must be `choose_fault`", entry);
    }
    c.advice = StringList(node, "advice", entry);
    c.show = StringList(node, "show", entry);
    c.suggests = OptionalString(node, "suggests", entry);
    c.where = Where(node);
    Add(kb_.conclusions_, kb_.conclusion_index_, "conclusion", std::move(c));
  }

  Condition ReadCondition(const YAML::Node& node, const std::string& entry) const {
    Condition c;
    c.where = Where(node);
    if (node.IsScalar()) {
      c.kind = Condition::Kind::kFact;
      c.fact = node.as<std::string>();
      if (c.fact.empty()) Fail(node, "empty fact name in condition", entry);
      return c;
    }
    if (!node.IsMap() || node.size() != 1) {
      Fail(node, "a condition is a fact id or a map with one of `all`, `any`, `not`", entry);
    }
    const auto kv = *node.begin();
    const std::string op = kv.first.as<std::string>();
    if (op == "not") {
      c.kind = Condition::Kind::kNot;
      c.children.push_back(ReadCondition(kv.second, entry));
      return c;
    }
    if (op != "all" && op != "any") {
      Fail(node, fmt::format("unknown condition operator `{}`; use all, any or not", op), entry);
    }
    c.kind = op == "all" ? Condition::Kind::kAll : Condition::Kind::kAny;
    if (!kv.second.IsSequence() || kv.second.size() == 0) {
      Fail(kv.second, fmt::format("`{}` needs a non-empty list of conditions", op), entry);
    }
    for (const auto& child : kv.second) c.children.push_back(ReadCondition(child, entry));
    return c;
  }

  void LoadRule(const YAML::Node& node) {
    Rule r;
    r.id = EntryId(node, "rule");
    const std::string entry = "rule " + r.id;
    CheckKeys(node, {"id", "label", "if", "then", "also_false", "advice", "show", "note", "added"},
              entry);
    if (module_.empty()) Fail(node, "rules must be in a module file", entry);
    r.module = module_;
    r.label = OptionalString(node, "label", entry);
    r.condition = ReadCondition(Required(node, "if", entry), entry);
    r.concludes = RequiredString(node, "then", entry);
    r.also_false = StringList(node, "also_false", entry);
    r.advice = StringList(node, "advice", entry);
    r.show = StringList(node, "show", entry);
    r.note = OptionalString(node, "note", entry);
    r.added = OptionalString(node, "added", entry);
    r.where = Where(node);
    const std::string concludes = r.concludes;
    const std::size_t before = kb_.rules_.size();
    Add(kb_.rules_, kb_.rule_index_, "rule", std::move(r));
    if (kb_.rules_.size() > before) kb_.rules_by_conclusion_[concludes].push_back(before);
  }

  void LoadAdvice(const YAML::Node& node) {
    Advice a;
    a.id = EntryId(node, "advice");
    const std::string entry = "advice " + a.id;
    CheckKeys(node, {"id", "text", "show"}, entry);
    a.module = module_;
    a.text = RequiredString(node, "text", entry);
    a.show = StringList(node, "show", entry);
    a.where = Where(node);
    Add(kb_.advice_, kb_.advice_index_, "advice", std::move(a));
  }

  void LoadTerm(const YAML::Node& node) {
    GlossaryEntry g;
    g.id = EntryId(node, "glossary term");
    const std::string entry = "glossary term " + g.id;
    CheckKeys(node, {"id", "term", "aliases", "text", "illustration", "see"}, entry);
    g.term = RequiredString(node, "term", entry);
    g.aliases = StringList(node, "aliases", entry);
    g.text = RequiredString(node, "text", entry);
    g.illustration = OptionalString(node, "illustration", entry);
    g.see = StringList(node, "see", entry);
    g.where = Where(node);
    const std::size_t index = kb_.glossary_.size();
    std::vector<std::string> keys = {g.id, g.term};
    keys.insert(keys.end(), g.aliases.begin(), g.aliases.end());
    Add(kb_.glossary_, kb_.glossary_index_, "glossary term", std::move(g));
    if (kb_.glossary_.size() == index) return;
    for (const auto& k : keys) kb_.term_index_.emplace(NormaliseTerm(k), index);
  }
};

KnowledgeBase KnowledgeBase::Load(const std::filesystem::path& dir) {
  KnowledgeBase kb;
  KnowledgeBaseLoader(kb).LoadIndex(dir);
  return kb;
}

namespace {
template <typename T>
const T* Find(const std::vector<T>& list,
              const std::map<std::string, std::size_t, std::less<>>& index, std::string_view id) {
  const auto it = index.find(id);
  return it == index.end() ? nullptr : &list[it->second];
}
}  // namespace

const Question* KnowledgeBase::FindQuestion(std::string_view id) const {
  return Find(questions_, question_index_, id);
}
const Conclusion* KnowledgeBase::FindConclusion(std::string_view id) const {
  return Find(conclusions_, conclusion_index_, id);
}
const Advice* KnowledgeBase::FindAdvice(std::string_view id) const {
  return Find(advice_, advice_index_, id);
}
const Module* KnowledgeBase::FindModule(std::string_view id) const {
  return Find(modules_, module_index_, id);
}
const GlossaryEntry* KnowledgeBase::FindGlossaryEntry(std::string_view id) const {
  return Find(glossary_, glossary_index_, id);
}
const Module* KnowledgeBase::FindModuleByFault(std::string_view fault) const {
  for (const auto& m : modules_) {
    if (m.fault == fault) return &m;
  }
  return nullptr;
}

std::vector<const Rule*> KnowledgeBase::RulesConcluding(std::string_view fact) const {
  std::vector<const Rule*> out;
  const auto it = rules_by_conclusion_.find(fact);
  if (it == rules_by_conclusion_.end()) return out;
  for (std::size_t i : it->second) out.push_back(&rules_[i]);
  return out;
}

std::string KnowledgeBase::FactText(std::string_view id) const {
  if (const auto* q = FindQuestion(id)) return q->text;
  if (const auto* c = FindConclusion(id)) return c->text;
  return {};
}

bool KnowledgeBase::IsFact(std::string_view id) const {
  return FindQuestion(id) != nullptr || FindConclusion(id) != nullptr;
}

const GlossaryEntry* KnowledgeBase::LookupTerm(std::string_view word) const {
  const auto it = term_index_.find(NormaliseTerm(word));
  return it == term_index_.end() ? nullptr : &glossary_[it->second];
}

}  // namespace divelab::advise
