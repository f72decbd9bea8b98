// Every rule of the shipped knowledge base fires in some consultation, and
// every module reaches its hypothesis. The answers are found by search: the
// engine is run headless, and each time it needs an answer it does not have,
// both answers are tried (the one that the satisfiability witness of the
// target rule prefers first). The answer set found holds only the questions
// the engine asked on the way, so it is minimal for that path.
#include <gtest/gtest.h>

#include <map>

#include "advise/lint.h"
#include "advise_test_support.h"

namespace divelab::advise {
namespace {

using testing_support::ShippedKnowledgeBase;

struct Search {
  const KnowledgeBase& kb;
  std::vector<FileFault> faults;
  std::map<std::string, bool> witness;     // answers that make the target hold
  std::map<std::string, bool> preference;  // otherwise: keep other rules quiet
  std::function<bool(const ConsultationResult&)> done;
  int runs = 0;
  int budget = 4000;

  ConsultationResult Run(const std::map<std::string, bool>& answers, bool unknown_ok = false) {
    std::vector<FileAnswer> list;
    for (const auto& [fact, value] : answers) {
      list.push_back({fact, value ? Truth::kTrue : Truth::kFalse, -1});
    }
    const auto file = AnswersFile::FromAnswers(list, faults);
    ++runs;
    ConsultOptions options;
    options.unknown_ok = unknown_ok;
    return Consult(kb, options, &file, nullptr, nullptr);
  }

  bool Find(std::map<std::string, bool>& answers) {
    if (runs >= budget) return false;
    const auto result = Run(answers);
    if (done(result)) return true;
    // The first question the engine needed and did not have (a missing
    // answer, or a control question that fell back to its default).
    std::string next;
    for (const auto& e : result.events) {
      if (e.kind == Event::Kind::kAnswer && answers.count(e.fact) == 0 &&
          (e.origin == AnswerOrigin::kMissing || e.origin == AnswerOrigin::kDefault)) {
        next = e.fact;
        break;
      }
    }
    if (next.empty()) return false;
    bool first = preference.count(next) ? preference[next] : false;
    if (witness.count(next)) first = witness[next];
    for (bool value : {first, !first}) {
      answers[next] = value;
      if (Find(answers)) return true;
      answers.erase(next);
    }
    return false;
  }
};

// A question that appears mostly negated in the rules (e.g. "the approach is
// smooth") is answered yes by default, otherwise no, so that unrelated rules
// stay quiet while the search heads for its target.
std::map<std::string, bool> QuietAnswers(const KnowledgeBase& kb) {
  std::map<std::string, int> balance;
  std::function<void(const Condition&, bool)> walk = [&](const Condition& c, bool negated) {
    if (c.kind == Condition::Kind::kFact) {
      balance[c.fact] += negated ? 1 : -1;
      return;
    }
    for (const auto& child : c.children) walk(child, negated != (c.kind == Condition::Kind::kNot));
  };
  for (const auto& r : kb.rules()) walk(r.condition, false);
  std::map<std::string, bool> quiet;
  for (const auto& [fact, b] : balance) quiet[fact] = b > 0;
  return quiet;
}

std::vector<FileFault> FaultsFor(const KnowledgeBase& kb, const std::string& module) {
  const Module* m = kb.FindModule(module);
  if (m == nullptr || m->fault.empty()) return {};
  return {{m->fault, -1}};
}

TEST(KnowledgeBaseCoverage, EveryRuleFiresInSomeConsultation) {
  const auto& kb = ShippedKnowledgeBase();
  const auto quiet = QuietAnswers(kb);
  int total_runs = 0;
  for (const auto& rule : kb.rules()) {
    const auto witness = FindAnswersThatFire(kb, rule);
    ASSERT_TRUE(witness) << "rule " << rule.id << " is unsatisfiable";
    Search search{kb, FaultsFor(kb, rule.module), *witness, quiet,
                  [&](const ConsultationResult& r) {
                    return std::any_of(r.events.begin(), r.events.end(), [&](const Event& e) {
                      return e.kind == Event::Kind::kConclusion && e.detail == rule.id;
                    });
                  }};
    std::map<std::string, bool> answers;
    EXPECT_TRUE(search.Find(answers))
        << "no consultation fires rule " << rule.id << " (" << rule.where.ToString() << ") within "
        << search.budget << " runs";
    total_runs += search.runs;
  }
  RecordProperty("consultations_run", total_runs);
}

TEST(KnowledgeBaseCoverage, EveryModuleReachesItsHypothesis) {
  const auto& kb = ShippedKnowledgeBase();
  const auto quiet = QuietAnswers(kb);
  for (const auto& m : kb.modules()) {
    for (const auto& goal : m.goals) {
      const auto rules = kb.RulesConcluding(goal);
      ASSERT_FALSE(rules.empty()) << goal;
      Search search{kb, FaultsFor(kb, m.id), *FindAnswersThatFire(kb, *rules.front()), quiet,
                    [&](const ConsultationResult& r) {
                      return r.status == ConsultationStatus::kConcluded &&
                             r.final_conclusion == goal;
                    }};
      std::map<std::string, bool> answers;
      ASSERT_TRUE(search.Find(answers)) << "module " << m.id << " never concludes " << goal;
      // Minimise: drop each answer (it becomes unknown) while the goal is
      // still concluded. Three-valued logic is monotone, so every answer left
      // is needed; check that independently.
      auto concludes = [&](const std::map<std::string, bool>& a) {
        const auto r = search.Run(a, /*unknown_ok=*/true);
        return r.status == ConsultationStatus::kConcluded && r.final_conclusion == goal;
      };
      ASSERT_TRUE(concludes(answers)) << goal;
      for (auto it = answers.begin(); it != answers.end();) {
        auto fewer = answers;
        fewer.erase(it->first);
        if (concludes(fewer)) {
          it = answers.erase(it);
        } else {
          ++it;
        }
      }
      ASSERT_TRUE(concludes(answers)) << goal;
      for (const auto& [fact, value] : answers) {
        auto fewer = answers;
        fewer.erase(fact);
        const Question* q = kb.FindQuestion(fact);
        // A control question left out takes its default.
        if (q != nullptr && q->control && q->default_yes == value) continue;
        EXPECT_FALSE(concludes(fewer)) << m.id << ": " << fact << " is not needed for " << goal;
      }
      std::string listed;
      for (const auto& [fact, value] : answers) listed += fact + (value ? "=yes " : "=no ");
      RecordProperty(goal, listed);
    }
  }
}

}  // namespace
}  // namespace divelab::advise
