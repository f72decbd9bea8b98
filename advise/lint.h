// Static checks of a knowledge base (`divelab kb lint`).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "advise/knowledge_base.h"

namespace divelab::advise {

/// One problem found in the knowledge base.
struct LintFinding {
  std::string check;  // e.g. "undefined-fact", "never-fires"
  std::string message;
  SourceLocation where;
  std::string ToString() const;
};

/// Runs every check: duplicate ids; undefined facts, advice, glossary entries,
/// modules and faults; rules that can never fire (unsatisfiable, or never
/// tried from any goal); conclusions nothing concludes or nothing uses;
/// cycles; questions, advice and glossary entries never referenced; UPPER-CASE
/// terms used in a text but not defined, or not listed in a question's terms.
std::vector<LintFinding> Lint(const KnowledgeBase& kb);

/// Answers to questions (true/false) under which `rule`'s condition holds,
/// with every conclusion replaced by the rules that conclude it; nullopt when
/// no answers can make it hold. Only the questions that matter are set.
std::optional<std::map<std::string, bool>> FindAnswersThatFire(const KnowledgeBase& kb,
                                                               const Rule& rule);

}  // namespace divelab::advise
