// The coaching knowledge base: questions, conclusions, rules, advice and the
// glossary, read from advise/kb/*.yaml. The files are data written by coaches;
// this header only gives them a shape. Semantics (which facts exist, what
// can fire) is checked by Lint() in lint.h.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace divelab::advise {

/// Where something was written: file and 1-based line.
struct SourceLocation {
  std::string file;
  int line = -1;
  std::string ToString() const;
};

/// A condition tree over facts: a fact, its negation, all of, or any of.
struct Condition {
  enum class Kind { kFact, kNot, kAll, kAny };
  Kind kind = Kind::kFact;
  std::string fact;                 // kFact only
  std::vector<Condition> children;  // kNot: one; kAll/kAny: one or more
  SourceLocation where;
};

/// A fact the user (or the video) can be asked about.
struct Question {
  std::string id;
  std::string module;
  std::string text;
  std::vector<std::string> terms;  // glossary ids the text uses
  // A control question steers the consultation ("look at another fault?")
  // instead of describing the dive; without an answer it takes `default_yes`.
  bool control = false;
  bool default_yes = false;
  bool visit_scoped = false;  // forgotten each time its module is entered
  std::string measurable;     // what the video could measure to answer it
  std::string note;
  SourceLocation where;
};

/// What happens when a conclusion is established.
enum class ConclusionAction { kNone, kChooseFault };

/// A fact established by rules: intermediate, or a module's final hypothesis.
struct Conclusion {
  std::string id;
  std::string module;
  std::string text;
  bool hypothesis = false;
  ConclusionAction action = ConclusionAction::kNone;
  std::vector<std::string> advice;  // shown whenever it is established
  std::vector<std::string> show;    // glossary ids shown with it
  std::string suggests;             // a fault the coach may look at next
  SourceLocation where;
};

/// IF condition THEN conclusion, with the advice shown when it fires.
struct Rule {
  std::string id;
  std::string module;
  std::string label;
  Condition condition;
  std::string concludes;
  std::vector<std::string> also_false;  // facts the conclusion settles as false
  std::vector<std::string> advice;
  std::vector<std::string> show;
  std::string note;   // how an ambiguous 1989 condition was read
  std::string added;  // non-empty when the rule is not in the 1989 listing
  SourceLocation where;
};

struct Advice {
  std::string id;
  std::string module;
  std::string text;
  std::vector<std::string> show;
  SourceLocation where;
};

struct GlossaryEntry {
  std::string id;
  std::string term;  // as written in UPPER CASE in the texts
  std::vector<std::string> aliases;
  std::string text;
  std::string illustration;  // id of the ideal-position drawing, may be empty
  std::vector<std::string> see;
  SourceLocation where;
};

/// One module: the goals (hypotheses) it pursues, in order.
struct Module {
  std::string id;
  std::string title;
  std::string fault;       // key on the fault menu; empty for the start module
  std::string menu_label;  // text on the fault menu
  std::vector<std::string> goals;
  SourceLocation where;
};

/// An id defined twice (reported by Lint).
struct Duplicate {
  std::string kind;
  std::string id;
  SourceLocation first;
  SourceLocation second;
};

/// The whole knowledge base, in file order.
class KnowledgeBase {
 public:
  /// Reads `dir`/kb.yaml and the files it lists. Throws divelab::Error (with
  /// file, line and the rule or entry id) on anything malformed.
  static KnowledgeBase Load(const std::filesystem::path& dir);

  const std::vector<Module>& modules() const { return modules_; }
  const std::vector<Question>& questions() const { return questions_; }
  const std::vector<Conclusion>& conclusions() const { return conclusions_; }
  const std::vector<Rule>& rules() const { return rules_; }
  const std::vector<Advice>& advice() const { return advice_; }
  const std::vector<GlossaryEntry>& glossary() const { return glossary_; }
  const std::vector<Duplicate>& duplicates() const { return duplicates_; }
  const std::string& start_module() const { return start_module_; }
  const std::string& menu_prompt() const { return menu_prompt_; }
  /// Fault keys on the menu, in order.
  const std::vector<std::string>& menu_options() const { return menu_options_; }
  const SourceLocation& index_location() const { return index_location_; }

  const Question* FindQuestion(std::string_view id) const;
  const Conclusion* FindConclusion(std::string_view id) const;
  const Advice* FindAdvice(std::string_view id) const;
  const Module* FindModule(std::string_view id) const;
  const Module* FindModuleByFault(std::string_view fault) const;
  const GlossaryEntry* FindGlossaryEntry(std::string_view id) const;
  /// The rules concluding `fact`, in the order they are tried.
  std::vector<const Rule*> RulesConcluding(std::string_view fact) const;
  /// The question or conclusion text of a fact, or empty.
  std::string FactText(std::string_view id) const;
  bool IsFact(std::string_view id) const;

  /// A glossary entry by id, term or alias, ignoring case and treating spaces,
  /// underscores and hyphens alike ("hurdle knee", "HURDLE_KNEE", "Take-off").
  const GlossaryEntry* LookupTerm(std::string_view word) const;

 private:
  std::vector<Module> modules_;
  std::vector<Question> questions_;
  std::vector<Conclusion> conclusions_;
  std::vector<Rule> rules_;
  std::vector<Advice> advice_;
  std::vector<GlossaryEntry> glossary_;
  std::vector<Duplicate> duplicates_;
  std::string start_module_;
  std::string menu_prompt_;
  std::vector<std::string> menu_options_;
  SourceLocation index_location_;
  // id -> index; the first definition wins, later ones go to duplicates_.
  std::map<std::string, std::size_t, std::less<>> question_index_, conclusion_index_, advice_index_,
      module_index_, glossary_index_, rule_index_;
  std::map<std::string, std::vector<std::size_t>, std::less<>> rules_by_conclusion_;
  std::map<std::string, std::size_t, std::less<>> term_index_;  // normalised term -> glossary

  friend class KnowledgeBaseLoader;
};

/// The UPPER-CASE phrases of `text` (runs of capitalised words of two or more
/// letters), e.g. "the ARM SWING and the HURDLE" -> {"ARM SWING", "HURDLE"}.
std::vector<std::string> UpperCasePhrases(std::string_view text);

/// Normalises a term for lookup: lower case, spaces/hyphens/underscores -> '_'.
std::string NormaliseTerm(std::string_view word);

}  // namespace divelab::advise
