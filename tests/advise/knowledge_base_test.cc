// Loading and linting knowledge bases, and reading answers and observations.
#include <gtest/gtest.h>

#include "advise/answers.h"
#include "advise/lint.h"
#include "advise_test_support.h"
#include "core/error.h"

namespace divelab::advise {
namespace {

using testing_support::ShippedKnowledgeBase;
using testing_support::TempDir;

TEST(ShippedKnowledgeBase, LintsClean) {
  const auto findings = Lint(ShippedKnowledgeBase());
  for (const auto& f : findings) ADD_FAILURE() << f.ToString();
  EXPECT_EQ(ShippedKnowledgeBase().modules().size(), 8u);
  EXPECT_EQ(ShippedKnowledgeBase().menu_options().size(), 7u);
}

TEST(ShippedKnowledgeBase, DefinesEveryTermOfThe1989Dictionary) {
  for (const char* term : {"approach",
                           "arm swing",
                           "hurdle",
                           "hurdle knee",
                           "press leg",
                           "hurdle leg",
                           "reach",
                           "stretch",
                           "dive entry",
                           "flat hand entry",
                           "layout",
                           "pike",
                           "open pike",
                           "closed pike",
                           "semi-closed pike",
                           "tuck",
                           "kickout",
                           "extension",
                           "pike save",
                           "diving posture",
                           "diving attention",
                           "jump entry",
                           "flat feet",
                           "far",
                           "close",
                           "long",
                           "short",
                           "aesthetics",
                           "twist",
                           "take-off",
                           "rip entry",
                           "dive",
                           "jump"}) {
    EXPECT_NE(ShippedKnowledgeBase().LookupTerm(term), nullptr) << term;
  }
  // The ideal-position illustrations the 1989 program drew.
  for (const char* id : {"approach", "arm_swing", "hurdle", "reach", "layout", "pike", "tuck",
                         "stretch", "open_pike", "closed_pike", "semi_closed_pike"}) {
    EXPECT_FALSE(ShippedKnowledgeBase().FindGlossaryEntry(id)->illustration.empty()) << id;
  }
}

TEST(ShippedKnowledgeBase, MarksWhatWasAddedToTheCutModules) {
  // CLOSE stops after C1, TWIST after T3's heading, AESTHETICS in part.
  for (const char* id :
       {"C2", "C3", "C4", "C5", "C6", "C7", "T4", "T5", "T6", "T7", "A1", "A2", "A3", "A7.iia"}) {
    const auto& rules = ShippedKnowledgeBase().rules();
    const auto it =
        std::find_if(rules.begin(), rules.end(), [&](const Rule& r) { return r.id == id; });
    ASSERT_NE(it, rules.end()) << id;
    EXPECT_FALSE(it->added.empty()) << id;
  }
}

TEST(UpperCasePhrases, FindsMultiWordAndHyphenatedTerms) {
  EXPECT_EQ(UpperCasePhrases("The PRESS LEG straightens to start the HURDLE."),
            (std::vector<std::string>{"PRESS LEG", "HURDLE"}));
  EXPECT_EQ(UpperCasePhrases("At TAKE-OFF, the SEMI-CLOSED PIKE; A b"),
            (std::vector<std::string>{"TAKE-OFF", "SEMI-CLOSED PIKE"}));
}

// A minimal knowledge base to break in different ways.
struct MiniKb {
  TempDir dir;
  explicit MiniKb(const std::string& module_yaml, const std::string& glossary = "terms: []\n") {
    dir.Write("kb.yaml",
              "files: [glossary.yaml, m.yaml]\nstart: m\nmenu:\n  prompt: Which?\n  options: []\n");
    dir.Write("glossary.yaml", glossary);
    dir.Write("m.yaml", module_yaml);
  }
  KnowledgeBase Load() const { return KnowledgeBase::Load(dir.path()); }
};

const char* kGoodModule = R"(module:
  id: m
  title: Mini
  goals: [m.goal]
questions:
  - id: a
    text: A holds.
  - id: b
    text: B holds.
conclusions:
  - id: m.goal
    kind: hypothesis
    text: The goal.
rules:
  - id: R1
    if: {any: [a, {not: b}]}
    then: m.goal
)";

std::vector<std::string> Checks(const KnowledgeBase& kb) {
  std::vector<std::string> checks;
  for (const auto& f : Lint(kb)) checks.push_back(f.check);
  return checks;
}

TEST(KnowledgeBaseLoad, AMalformedRuleIsAnErrorWithFileLineAndRuleId) {
  std::string bad = kGoodModule;
  bad.replace(bad.find("    then: m.goal\n"), 17, "");
  MiniKb kb(bad);
  try {
    kb.Load();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing `then`"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rule R1"), std::string::npos) << e.what();
    EXPECT_NE(e.context().file.find("m.yaml"), std::string::npos);
    EXPECT_EQ(e.context().line, 15);
  }
}

TEST(KnowledgeBaseLoad, UnknownOperatorsKeysAndBrokenYamlAreErrors) {
  auto error_of = [](const std::string& yaml) -> std::string {
    MiniKb kb(yaml);
    try {
      kb.Load();
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  std::string op = kGoodModule;
  op.replace(op.find("{any:"), 5, "{either:");
  EXPECT_NE(error_of(op).find("unknown condition operator `either`"), std::string::npos);
  std::string key = kGoodModule;
  key.replace(key.find("    then: m.goal"), 16, "    than: m.goal");
  EXPECT_NE(error_of(key).find("unknown key `than`"), std::string::npos);
  EXPECT_NE(error_of("module: [unclosed\n").find("YAML syntax error"), std::string::npos);
  std::string empty_any = kGoodModule;
  empty_any.replace(empty_any.find("{any: [a, {not: b}]}"), 20, "{any: []}");
  EXPECT_NE(error_of(empty_any).find("non-empty list"), std::string::npos);
}

TEST(KnowledgeBaseLint, TheMiniKnowledgeBaseIsClean) {
  MiniKb kb(kGoodModule);
  EXPECT_TRUE(Checks(kb.Load()).empty());
}

TEST(KnowledgeBaseLint, FindsUndefinedFactsAndUnusedQuestions) {
  std::string s = kGoodModule;
  s.replace(s.find("{not: b}"), 8, "{not: c}");
  const auto checks = Checks(MiniKb(s).Load());
  EXPECT_NE(std::find(checks.begin(), checks.end(), "undefined-fact"), checks.end());
  EXPECT_NE(std::find(checks.begin(), checks.end(), "unused-question"), checks.end());  // b
}

TEST(KnowledgeBaseLint, FindsRulesThatCanNeverFire) {
  std::string s = kGoodModule;
  s.replace(s.find("{any: [a, {not: b}]}"), 20, "{all: [a, {not: a}, b]}");
  const auto findings = Lint(MiniKb(s).Load());
  ASSERT_EQ(findings.size(), 1u);
  EXPECT_EQ(findings[0].check, "never-fires");
  EXPECT_NE(findings[0].message.find("rule R1"), std::string::npos);
}

TEST(KnowledgeBaseLint, FindsContradictionsThroughIntermediateConclusions) {
  // m.mid holds exactly when a does; "a and not m.mid" is impossible.
  const std::string s = R"(module: {id: m, title: Mini, goals: [m.goal]}
questions:
  - {id: a, text: A holds.}
conclusions:
  - {id: m.mid, text: Middle.}
  - {id: m.goal, kind: hypothesis, text: The goal.}
rules:
  - {id: R1, if: a, then: m.mid}
  - {id: R2, if: {all: [a, {not: m.mid}]}, then: m.goal}
)";
  const auto findings = Lint(MiniKb(s).Load());
  ASSERT_EQ(findings.size(), 1u) << findings[0].ToString();
  EXPECT_EQ(findings[0].check, "never-fires");
}

TEST(KnowledgeBaseLint, FindsCyclesDuplicatesAndUnconcludedConclusions) {
  const std::string s = R"(module: {id: m, title: Mini, goals: [m.goal]}
questions:
  - {id: a, text: A holds.}
  - {id: a, text: A again.}
conclusions:
  - {id: m.x, text: X.}
  - {id: m.y, text: Y.}
  - {id: m.orphan, text: Nothing concludes this.}
  - {id: m.goal, kind: hypothesis, text: The goal.}
rules:
  - {id: R1, if: {any: [a, m.y]}, then: m.x}
  - {id: R2, if: m.x, then: m.y}
  - {id: R3, if: {any: [m.x, m.orphan]}, then: m.goal}
)";
  const auto checks = Checks(MiniKb(s).Load());
  for (const char* c : {"cycle", "duplicate-id", "never-concluded"}) {
    EXPECT_NE(std::find(checks.begin(), checks.end(), c), checks.end()) << c;
  }
}

TEST(KnowledgeBaseLint, FindsUnusedAdviceAndGlossaryAndUndefinedTerms) {
  std::string s = kGoodModule;
  s.replace(s.find("text: A holds."), 14, "text: A HURDLE holds.");
  s += "advice:\n  - {id: spare, text: Never shown.}\n";
  const auto checks =
      Checks(MiniKb(s, "terms:\n  - {id: reach, term: REACH, text: Arms up.}\n").Load());
  for (const char* c : {"undefined-term", "unused-advice", "unused-glossary"}) {
    EXPECT_NE(std::find(checks.begin(), checks.end(), c), checks.end()) << c;
  }
}

TEST(KnowledgeBaseLint, FindsTermsMissingFromAQuestionsList) {
  std::string s = kGoodModule;
  s.replace(s.find("text: A holds."), 14, "text: A REACH holds.");
  const auto checks =
      Checks(MiniKb(s, "terms:\n  - {id: reach, term: REACH, text: Arms up.}\n").Load());
  EXPECT_EQ(checks, (std::vector<std::string>{"term-not-listed"}));
}

// ---- answers and observations files ----------------------------------------

TEST(AnswersFileLoad, ReadsAnswersAndFaultsWithTheirLines) {
  TempDir dir;
  const auto path = dir.Write("a.yaml",
                              "faults: [far, twist]\nanswers:\n  tuck_position: yes\n  "
                              "approach_smooth: No\n  hurdle_knee_low: unknown\n");
  const auto file = AnswersFile::Load(path, ShippedKnowledgeBase());
  ASSERT_EQ(file.faults().size(), 2u);
  EXPECT_EQ(file.faults()[1].fault, "twist");
  EXPECT_EQ(file.Find("tuck_position")->value, Truth::kTrue);
  EXPECT_EQ(file.Find("approach_smooth")->value, Truth::kFalse);
  EXPECT_EQ(file.Find("hurdle_knee_low")->value, Truth::kUnknown);
  EXPECT_EQ(file.Find("approach_smooth")->line, 4);
}

std::string LoadError(const std::string& text) {
  TempDir dir;
  const auto path = dir.Write("a.yaml", text);
  try {
    AnswersFile::Load(path, ShippedKnowledgeBase());
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(AnswersFileLoad, UnknownFactsInvalidValuesAndConclusionsAreErrors) {
  const std::string unknown = LoadError("answers:\n  tuck_positon: yes\n");
  EXPECT_NE(unknown.find("unknown fact `tuck_positon`"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("a.yaml:2"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("did you mean `tuck_position`"), std::string::npos) << unknown;
  const std::string value = LoadError("answers:\n  tuck_position: perhaps\n");
  EXPECT_NE(value.find("invalid answer for `tuck_position`"), std::string::npos) << value;
  const std::string conclusion = LoadError("answers:\n  far.hurdle_needs_work: yes\n");
  EXPECT_NE(conclusion.find("is a conclusion"), std::string::npos) << conclusion;
  const std::string fault = LoadError("faults: [sideways]\n");
  EXPECT_NE(fault.find("unknown fault `sideways`"), std::string::npos) << fault;
  const std::string key = LoadError("answer:\n  tuck_position: yes\n");
  EXPECT_NE(key.find("unknown key `answer`"), std::string::npos) << key;
}

TEST(ObservationsLoad, ReadsValuesConfidenceAndEvidence) {
  TempDir dir;
  const auto path = dir.Write("o.json", R"({"observations": [
    {"fact": "max_depression_back_lean", "value": true, "confidence": 0.8,
     "evidence": {"metric": "trunk_lean_deg", "value": -12.5, "threshold": -10, "time_s": 0.61, "frame": 61}},
    {"fact": "lacks_flight_height", "value": "no"}]})");
  const auto obs = JsonObservations::Load(path, ShippedKnowledgeBase());
  const auto o = obs.Find("max_depression_back_lean");
  ASSERT_TRUE(o);
  EXPECT_EQ(o->value, Truth::kTrue);
  EXPECT_DOUBLE_EQ(o->confidence, 0.8);
  EXPECT_EQ(*o->evidence.frame, 61);
  EXPECT_EQ(obs.Find("lacks_flight_height")->value, Truth::kFalse);
  EXPECT_DOUBLE_EQ(obs.Find("lacks_flight_height")->confidence, 1.0);
}

TEST(ObservationsLoad, BadEntriesAreErrorsNamingTheEntry) {
  auto error_of = [](const std::string& text) -> std::string {
    TempDir dir;
    const auto path = dir.Write("o.json", text);
    try {
      JsonObservations::Load(path, ShippedKnowledgeBase());
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(
      error_of(R"({"observations": [{"fact": "nope", "value": true}]})").find("observations[0]"),
      std::string::npos);
  EXPECT_NE(error_of(R"({"observations": [{"fact": "tuck_position", "value": 3}]})")
                .find("invalid value"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"observations": [{"fact": "tuck_position", "value": true, "confidence": 2}]})")
          .find("outside [0, 1]"),
      std::string::npos);
  const std::string syntax = error_of("{\n\"observations\": [\n{\"fact\": }\n]}");
  EXPECT_NE(syntax.find("JSON syntax error"), std::string::npos) << syntax;
  EXPECT_NE(syntax.find("o.json:3"), std::string::npos) << syntax;
}

}  // namespace
}  // namespace divelab::advise
