#include "advise/lint.h"

#include <fmt/format.h>

#include <algorithm>
#include <functional>
#include <set>

namespace divelab::advise {

std::string LintFinding::ToString() const {
  return fmt::format("{}: [{}] {}", where.ToString(), check, message);
}

namespace {

enum class Tri { kFalse, kTrue, kOpen };

Tri NotTri(Tri t) {
  if (t == Tri::kOpen) return t;
  return t == Tri::kTrue ? Tri::kFalse : Tri::kTrue;
}

// Evaluates a condition under a partial assignment of questions, expanding
// conclusions into their rules (a conclusion holds iff one of its rules does).
// kOpen: the assignment does not decide it yet.
class PartialEvaluator {
 public:
  explicit PartialEvaluator(const KnowledgeBase& kb) : kb_(kb) {}

  Tri Condition(const advise::Condition& c, const std::map<std::string, bool>& a,
                std::set<std::string>& active) const {
    switch (c.kind) {
      case Condition::Kind::kFact:
        return Fact(c.fact, a, active);
      case Condition::Kind::kNot:
        return NotTri(Condition(c.children.front(), a, active));
      case Condition::Kind::kAll:
      case Condition::Kind::kAny: {
        const bool all = c.kind == Condition::Kind::kAll;
        bool open = false;
        for (const auto& child : c.children) {
          const Tri t = Condition(child, a, active);
          if (t == (all ? Tri::kFalse : Tri::kTrue)) return t;
          open |= t == Tri::kOpen;
        }
        if (open) return Tri::kOpen;
        return all ? Tri::kTrue : Tri::kFalse;
      }
    }
    return Tri::kOpen;
  }

  Tri Fact(const std::string& fact, const std::map<std::string, bool>& a,
           std::set<std::string>& active) const {
    if (kb_.FindQuestion(fact) != nullptr) {
      const auto it = a.find(fact);
      return it == a.end() ? Tri::kOpen : (it->second ? Tri::kTrue : Tri::kFalse);
    }
    if (kb_.FindConclusion(fact) == nullptr) return Tri::kFalse;
    if (!active.insert(fact).second) return Tri::kFalse;  // a cycle proves nothing
    bool open = false;
    Tri result = Tri::kFalse;
    for (const Rule* r : kb_.RulesConcluding(fact)) {
      const Tri t = Condition(r->condition, a, active);
      if (t == Tri::kTrue) {
        result = Tri::kTrue;
        break;
      }
      open |= t == Tri::kOpen;
    }
    active.erase(fact);
    if (result == Tri::kTrue) return result;
    return open ? Tri::kOpen : Tri::kFalse;
  }

  // The first unassigned question the condition depends on, in reading order.
  std::optional<std::string> FirstOpen(const advise::Condition& c,
                                       const std::map<std::string, bool>& a,
                                       std::set<std::string>& active) const {
    if (c.kind == Condition::Kind::kFact) {
      if (kb_.FindQuestion(c.fact) != nullptr) {
        return a.count(c.fact) ? std::nullopt : std::optional<std::string>(c.fact);
      }
      if (kb_.FindConclusion(c.fact) == nullptr || !active.insert(c.fact).second) return {};
      std::optional<std::string> found;
      for (const Rule* r : kb_.RulesConcluding(c.fact)) {
        if (Condition(r->condition, a, active) != Tri::kOpen) continue;
        found = FirstOpen(r->condition, a, active);
        if (found) break;
      }
      active.erase(c.fact);
      return found;
    }
    for (const auto& child : c.children) {
      if (Condition(child, a, active) != Tri::kOpen) continue;
      if (auto found = FirstOpen(child, a, active)) return found;
    }
    return {};
  }

 private:
  const KnowledgeBase& kb_;
};

bool Search(const PartialEvaluator& eval, const Condition& goal, std::map<std::string, bool>& a) {
  std::set<std::string> active;
  const Tri t = eval.Condition(goal, a, active);
  if (t == Tri::kTrue) return true;
  if (t == Tri::kFalse) return false;
  const auto next = eval.FirstOpen(goal, a, active);
  if (!next) return false;
  for (bool value : {true, false}) {
    a[*next] = value;
    if (Search(eval, goal, a)) return true;
    a.erase(*next);
  }
  return false;
}

void CollectFacts(const Condition& c, std::vector<std::string>& out) {
  if (c.kind == Condition::Kind::kFact) {
    out.push_back(c.fact);
    return;
  }
  for (const auto& child : c.children) CollectFacts(child, out);
}

}  // namespace

std::optional<std::map<std::string, bool>> FindAnswersThatFire(const KnowledgeBase& kb,
                                                               const Rule& rule) {
  PartialEvaluator eval(kb);
  std::map<std::string, bool> answers;
  if (!Search(eval, rule.condition, answers)) return std::nullopt;
  return answers;
}

std::vector<LintFinding> Lint(const KnowledgeBase& kb) {
  std::vector<LintFinding> findings;
  auto add = [&](const char* check, std::string message, const SourceLocation& where) {
    findings.push_back({check, std::move(message), where});
  };

  for (const auto& d : kb.duplicates()) {
    add("duplicate-id",
        fmt::format("{} `{}` is defined twice (first at {})", d.kind, d.id, d.first.ToString()),
        d.second);
  }

  // References.
  std::set<std::string> used_facts, used_advice, used_glossary;
  auto check_glossary = [&](const std::string& id, const std::string& owner,
                            const SourceLocation& where) {
    used_glossary.insert(id);
    if (kb.FindGlossaryEntry(id) == nullptr) {
      add("undefined-glossary",
          fmt::format("{} refers to glossary entry `{}`, which is not defined", owner, id), where);
    }
  };
  auto check_advice = [&](const std::string& id, const std::string& owner,
                          const SourceLocation& where) {
    used_advice.insert(id);
    if (kb.FindAdvice(id) == nullptr) {
      add("undefined-advice",
          fmt::format("{} refers to advice `{}`, which is not defined", owner, id), where);
    }
  };
  for (const auto& r : kb.rules()) {
    const std::string owner = "rule " + r.id;
    std::vector<std::string> facts;
    CollectFacts(r.condition, facts);
    for (const auto& f : facts) {
      used_facts.insert(f);
      if (!kb.IsFact(f)) {
        add("undefined-fact",
            fmt::format("{} uses `{}`, which is neither a question nor a conclusion", owner, f),
            r.where);
      }
    }
    if (kb.FindConclusion(r.concludes) == nullptr) {
      add("undefined-fact",
          fmt::format("{} concludes `{}`, which is not a declared conclusion{}", owner, r.concludes,
                      kb.FindQuestion(r.concludes) ? " (it is a question)" : ""),
          r.where);
    }
    for (const auto& f : r.also_false) {
      used_facts.insert(f);
      if (kb.FindQuestion(f) == nullptr) {
        add("undefined-fact",
            fmt::format("{} settles `{}` (also_false), which is not a question", owner, f),
            r.where);
      }
    }
    for (const auto& a : r.advice) check_advice(a, owner, r.where);
    for (const auto& g : r.show) check_glossary(g, owner, r.where);
  }
  for (const auto& c : kb.conclusions()) {
    for (const auto& a : c.advice) check_advice(a, "conclusion " + c.id, c.where);
    for (const auto& g : c.show) check_glossary(g, "conclusion " + c.id, c.where);
    if (!c.suggests.empty() && kb.FindModuleByFault(c.suggests) == nullptr) {
      add("undefined-fault",
          fmt::format("conclusion {} suggests fault `{}`, which no module has", c.id, c.suggests),
          c.where);
    }
  }
  for (const auto& a : kb.advice()) {
    for (const auto& g : a.show) check_glossary(g, "advice " + a.id, a.where);
  }
  for (const auto& q : kb.questions()) {
    for (const auto& g : q.terms) check_glossary(g, "question " + q.id, q.where);
  }
  for (const auto& g : kb.glossary()) {
    for (const auto& s : g.see) check_glossary(s, "glossary entry " + g.id, g.where);
  }
  std::set<std::string> goals;
  for (const auto& m : kb.modules()) {
    for (const auto& goal : m.goals) {
      goals.insert(goal);
      const Conclusion* c = kb.FindConclusion(goal);
      if (c == nullptr) {
        add("undefined-fact",
            fmt::format("module {} has goal `{}`, which is not a conclusion", m.id, goal), m.where);
      } else if (!c->hypothesis) {
        add("goal-not-hypothesis",
            fmt::format("module {} has goal `{}`, which is not marked `kind: hypothesis`", m.id,
                        goal),
            c->where);
      }
    }
    if (!m.fault.empty() && std::find(kb.menu_options().begin(), kb.menu_options().end(),
                                      m.fault) == kb.menu_options().end()) {
      add("unreachable-module",
          fmt::format("module {} (fault `{}`) is not on the menu", m.id, m.fault), m.where);
    }
  }
  if (kb.FindModule(kb.start_module()) == nullptr) {
    add("undefined-module", fmt::format("start module `{}` is not defined", kb.start_module()),
        kb.index_location());
  }
  for (const auto& o : kb.menu_options()) {
    if (kb.FindModuleByFault(o) == nullptr) {
      add("undefined-fault", fmt::format("menu option `{}` has no module with that fault", o),
          kb.index_location());
    }
  }

  // Conclusions: concluded by something, used by something.
  for (const auto& c : kb.conclusions()) {
    if (kb.RulesConcluding(c.id).empty()) {
      add("never-concluded", fmt::format("no rule concludes `{}`", c.id), c.where);
    }
    if (used_facts.count(c.id) == 0 && goals.count(c.id) == 0) {
      add("unused-conclusion", fmt::format("`{}` is concluded but no rule or goal uses it", c.id),
          c.where);
    }
    if (c.hypothesis && goals.count(c.id) == 0) {
      add("unused-conclusion", fmt::format("hypothesis `{}` is not a goal of any module", c.id),
          c.where);
    }
  }
  for (const auto& q : kb.questions()) {
    if (used_facts.count(q.id) == 0) {
      add("unused-question", fmt::format("question `{}` is used by no rule", q.id), q.where);
    }
  }
  for (const auto& a : kb.advice()) {
    if (used_advice.count(a.id) == 0) {
      add("unused-advice", fmt::format("advice `{}` is attached to no rule or conclusion", a.id),
          a.where);
    }
  }

  // Cycles: a conclusion whose rules depend, through other conclusions, on itself.
  std::map<std::string, int> colour;  // 0 new, 1 in progress, 2 done
  std::vector<std::string> path;
  std::set<std::string> reported;
  std::function<void(const std::string&)> visit = [&](const std::string& fact) {
    if (kb.FindConclusion(fact) == nullptr) return;
    if (colour[fact] == 2) return;
    if (colour[fact] == 1) {
      const auto start = std::find(path.begin(), path.end(), fact);
      std::string cycle;
      for (auto it = start; it != path.end(); ++it) cycle += *it + " -> ";
      if (reported.insert(fact).second) {
        add("cycle", fmt::format("conclusions depend on themselves: {}{}", cycle, fact),
            kb.FindConclusion(fact)->where);
      }
      return;
    }
    colour[fact] = 1;
    path.push_back(fact);
    for (const Rule* r : kb.RulesConcluding(fact)) {
      std::vector<std::string> facts;
      CollectFacts(r->condition, facts);
      for (const auto& f : facts) visit(f);
    }
    path.pop_back();
    colour[fact] = 2;
  };
  for (const auto& c : kb.conclusions()) visit(c.id);

  // Rules that can never fire: not reachable from any module goal, or no
  // answers make the condition hold.
  std::set<std::string> reachable;
  std::function<void(const std::string&)> reach = [&](const std::string& fact) {
    if (!reachable.insert(fact).second) return;
    for (const Rule* r : kb.RulesConcluding(fact)) {
      std::vector<std::string> facts;
      CollectFacts(r->condition, facts);
      for (const auto& f : facts) reach(f);
    }
  };
  for (const auto& g : goals) reach(g);
  if (reported.empty()) {  // the satisfiability search assumes no cycles
    for (const auto& r : kb.rules()) {
      if (reachable.count(r.concludes) == 0) {
        add("never-fires",
            fmt::format("rule {} is never tried: no module goal needs `{}`", r.id, r.concludes),
            r.where);
      } else if (!FindAnswersThatFire(kb, r)) {
        add("never-fires",
            fmt::format("rule {} can never fire: no answers make its condition true", r.id),
            r.where);
      }
    }
  }

  // Terms in the texts.
  auto check_text = [&](const std::string& text, const std::string& owner,
                        const SourceLocation& where, const std::vector<std::string>* listed) {
    for (const auto& phrase : UpperCasePhrases(text)) {
      const GlossaryEntry* g = kb.LookupTerm(phrase);
      if (g == nullptr) {
        add("undefined-term",
            fmt::format("{} writes `{}` in upper case, but the glossary does not define it", owner,
                        phrase),
            where);
        continue;
      }
      used_glossary.insert(g->id);
      if (listed != nullptr && std::find(listed->begin(), listed->end(), g->id) == listed->end()) {
        add("term-not-listed",
            fmt::format("{} uses {} but does not list `{}` in its terms", owner, phrase, g->id),
            where);
      }
    }
  };
  for (const auto& q : kb.questions()) check_text(q.text, "question " + q.id, q.where, &q.terms);
  for (const auto& c : kb.conclusions()) check_text(c.text, "conclusion " + c.id, c.where, nullptr);
  for (const auto& a : kb.advice()) check_text(a.text, "advice " + a.id, a.where, nullptr);
  for (const auto& g : kb.glossary())
    check_text(g.text, "glossary entry " + g.id, g.where, nullptr);
  for (const auto& m : kb.modules()) check_text(m.menu_label, "module " + m.id, m.where, nullptr);
  for (const auto& g : kb.glossary()) {
    if (used_glossary.count(g.id) == 0) {
      add("unused-glossary", fmt::format("glossary entry `{}` is referenced nowhere", g.id),
          g.where);
    }
  }
  return findings;
}

}  // namespace divelab::advise
