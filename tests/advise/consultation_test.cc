// The coach's operations at a question, the answer sources and their order,
// headless behaviour, and determinism.
#include <gtest/gtest.h>

#include <algorithm>

#include "advise/render.h"
#include "advise_test_support.h"
#include "core/error.h"

namespace divelab::advise {
namespace {

using testing_support::AskedFacts;
using testing_support::Conclusions;
using testing_support::RunScripted;
using testing_support::ShippedKnowledgeBase;
using testing_support::TempDir;

// Tuck dive, fault 3 (far): the first FAR question comes next.
const std::string kToFar = "n\nn\ny\n3\n";

const Event* FindAnswer(const ConsultationResult& r, const std::string& fact) {
  for (const auto& e : r.events) {
    if (e.kind == Event::Kind::kAnswer && e.fact == fact) return &e;
  }
  return nullptr;
}

TEST(ConsultationOperations, WhyShowsTheRuleTheKnownPartsAndWhatRemains) {
  std::string shown;
  const auto r = RunScripted(ShippedKnowledgeBase(), kToFar + "n\nw\nq\n", &shown);
  EXPECT_EQ(r.status, ConsultationStatus::kQuit);
  // The second FAR question (shoulders) is asked by rule F1 for F7's goal.
  const auto why = shown.find("I am trying rule F1 (approach) of module far");
  ASSERT_NE(why, std::string::npos) << shown;
  EXPECT_NE(shown.find("[no] The diver leans forward during the APPROACH.", why),
            std::string::npos);
  EXPECT_NE(shown.find("[<- asking now] During the APPROACH the diver's shoulders drop", why),
            std::string::npos);
  EXPECT_NE(shown.find("[not yet known] The diver drops the head forward", why), std::string::npos);
  EXPECT_NE(shown.find("That is needed by rule F7", why), std::string::npos);
  EXPECT_NE(shown.find("The goal of module far is", why), std::string::npos);
  // The explanation is part of the transcript.
  EXPECT_NE(RenderTranscript(ShippedKnowledgeBase(), r).find("(you asked: why)"),
            std::string::npos);
}

TEST(ConsultationOperations, HowGivesTheProofOfAnEstablishedFact) {
  std::string shown;
  // Through the hurdle conclusion, then `h` at "another facet?" for it.
  RunScripted(ShippedKnowledgeBase(), kToFar + "n\nn\nn\ny\ny\ny\ny\nh\nfar.hurdle_needs_work\nq\n",
              &shown);
  const auto how = shown.find("\"The hurdle needs work.\" is yes, by rule F2 (hurdle) because:");
  ASSERT_NE(how, std::string::npos) << shown;
  EXPECT_NE(shown.find("[yes] The knee drive into the HURDLE is weak", how), std::string::npos);
  // A question's "how" names its source.
  RunScripted(ShippedKnowledgeBase(), kToFar + "h\ntuck_position\nq\n", &shown);
  EXPECT_NE(shown.find("is yes: terminal (answered at the terminal)"), std::string::npos) << shown;
}

TEST(ConsultationOperations, TraceShowsEachRuleTriedAndCanBeTurnedOff) {
  std::string shown;
  const auto r = RunScripted(ShippedKnowledgeBase(), "t\nn\nn\ny\n3\nt\nn\nq\n", &shown);
  const auto on = shown.find("Trace is on.");
  const auto off = shown.find("Trace is off.");
  ASSERT_NE(on, std::string::npos);
  ASSERT_NE(off, std::string::npos);
  const std::string traced = shown.substr(on, off - on);
  EXPECT_NE(traced.find("[trace] trying rule B2 (pike)"), std::string::npos);
  EXPECT_NE(traced.find("[trace] rule B1 does not fire (its condition is false)"),
            std::string::npos);
  EXPECT_NE(traced.find("[trace] rule B3 fires"), std::string::npos);
  EXPECT_EQ(shown.substr(off).find("[trace]"), std::string::npos);
  // --trace starts with it on.
  ConsultOptions options;
  options.trace = true;
  RunScripted(ShippedKnowledgeBase(), "q\n", &shown, options);
  EXPECT_NE(shown.find("[trace] trying rule B4"), std::string::npos);
  (void)r;
}

TEST(ConsultationOperations, DefinitionsLookUpTheUpperCaseTerms) {
  std::string shown;
  // At "The PRESS LEG straightens to start the HURDLE": Enter shows both terms.
  RunScripted(ShippedKnowledgeBase(),
              kToFar + "n\nn\nn\ny\ny\nd\n\nd\nhurdle knee\nd\nbackflip\nq\n", &shown);
  EXPECT_NE(shown.find("Terms in this question: PRESS LEG, HURDLE"), std::string::npos) << shown;
  EXPECT_NE(shown.find("PRESS LEG: The take-off leg of the HURDLE"), std::string::npos);
  EXPECT_NE(shown.find("[illustration: ideal_hurdle]"), std::string::npos);
  EXPECT_NE(shown.find("HURDLE KNEE: The leg lifted in the HURDLE"), std::string::npos);
  EXPECT_NE(shown.find("No definition of `backflip`"), std::string::npos);
}

TEST(ConsultationOperations, ChangingAnAnswerReRunsFromTheEditedAnswers) {
  std::string shown;
  // Answer tuck = yes, choose far, then change answer 3 (tuck) to no: the
  // position is then outside the knowledge base and the consultation ends.
  const auto r = RunScripted(ShippedKnowledgeBase(), kToFar + "n\nx\n3\nn\n", &shown);
  ASSERT_EQ(r.changes.size(), 1u);
  EXPECT_EQ(r.changes[0], "tuck_position: yes -> no");
  EXPECT_EQ(r.status, ConsultationStatus::kConcluded);
  EXPECT_EQ(r.final_conclusion, "position.out_of_scope");
  // The re-run reused the earlier answers without asking again.
  EXPECT_EQ(AskedFacts(r),
            (std::vector<std::string>{"layout_position", "pike_position", "tuck_position"}));
  EXPECT_EQ(FindAnswer(r, "layout_position")->origin, AnswerOrigin::kGiven);
  EXPECT_NE(shown.find("Going through the consultation again"), std::string::npos);
  // Deterministic: the same keys give the same consultation.
  const auto again = RunScripted(ShippedKnowledgeBase(), kToFar + "n\nx\n3\nn\n", nullptr);
  EXPECT_EQ(AdviceJson(ShippedKnowledgeBase(), again), AdviceJson(ShippedKnowledgeBase(), r));
}

TEST(ConsultationOperations, ChangingTheFaultChoiceRunsTheOtherModule) {
  std::string shown;
  const auto r = RunScripted(ShippedKnowledgeBase(), kToFar + "x\n4\nclose\nq\n", &shown);
  EXPECT_EQ(r.changes.size(), 1u);
  EXPECT_EQ(r.modules, (std::vector<std::string>{"position", "close"}));
}

TEST(ConsultationOperations, QuitStopsAndKeepsWhatWasAnswered) {
  const auto r = RunScripted(ShippedKnowledgeBase(), "n\nq\n", nullptr);
  EXPECT_EQ(r.status, ConsultationStatus::kQuit);
  EXPECT_EQ(AskedFacts(r), (std::vector<std::string>{"layout_position"}));
  EXPECT_EQ(AdviceJson(ShippedKnowledgeBase(), r)["status"], "quit");
  // End of input is a quit too, never a hang.
  EXPECT_EQ(RunScripted(ShippedKnowledgeBase(), "n\n", nullptr).status, ConsultationStatus::kQuit);
}

TEST(ConsultationOperations, UnknownAnswersFollowThreeValuedLogic) {
  // Far module: "leans forward" unknown, "shoulders drop" yes: ANY is true.
  std::string shown;
  auto r = RunScripted(ShippedKnowledgeBase(), kToFar + "u\ny\nn\n", &shown);
  EXPECT_EQ(FindAnswer(r, "approach_leans_forward")->value, Truth::kUnknown);
  EXPECT_EQ(Conclusions(r)[1], "far.approach_needs_work");
  EXPECT_EQ(r.final_conclusion, "far.more_vertical_takeoff");
  // Everything unknown: nothing can be concluded, and the note says why.
  std::string all_unknown = kToFar;
  for (int i = 0; i < 40; ++i) all_unknown += "u\n";
  r = RunScripted(ShippedKnowledgeBase(), all_unknown, &shown);
  EXPECT_EQ(r.status, ConsultationStatus::kNoConclusion);
  EXPECT_NE(shown.find("unknown answers blocked it"), std::string::npos);
}

TEST(ConsultationOperations, TheMenuKeepsItsNumbersAndRefusesAnalysedFaults) {
  std::string shown;
  // far, then another facet: choosing 3 (far) again is refused.
  RunScripted(ShippedKnowledgeBase(), kToFar + "n\nn\nn\ny\ny\ny\ny\ny\n3\nq\n", &shown);
  EXPECT_NE(shown.find("3. The entry is FAR from the board.  (already analysed)"),
            std::string::npos);
  EXPECT_NE(shown.find("That fault was already analysed"), std::string::npos);
}

TEST(ConsultationOperations, ExitAsksForConfirmationEachTime) {
  std::string shown;
  // 7 = exit; "no" returns to the menu; 7 again asks again; yes ends.
  const auto r = RunScripted(ShippedKnowledgeBase(), "n\nn\ny\n7\nn\n7\ny\n", &shown);
  EXPECT_EQ(r.final_conclusion, "exit.ended");
  EXPECT_EQ(r.modules, (std::vector<std::string>{"position", "exit", "exit"}));
  int asked = 0;
  for (const auto& e : r.events)
    asked += e.kind == Event::Kind::kAnswer && e.fact == "confirm_exit";
  EXPECT_EQ(asked, 2);
}

// ---- answer sources ---------------------------------------------------------

class StaticObservations : public ObservationSource {
 public:
  explicit StaticObservations(std::vector<Observation> list) : list_(std::move(list)) {}
  std::optional<Observation> Find(std::string_view fact) const override {
    for (const auto& o : list_) {
      if (o.fact == fact) return o;
    }
    return std::nullopt;
  }

 private:
  std::vector<Observation> list_;
};

Observation Observed(const std::string& fact, Truth value, double confidence) {
  Observation o;
  o.fact = fact;
  o.value = value;
  o.confidence = confidence;
  o.evidence = {"trunk_lean_at_max_depression_deg", 14.2, 10.0, 0.52, 52};
  o.where = "test";
  return o;
}

TEST(AnswerSources, ObservationsAnswerWhatTheAnswersFileDoesNot) {
  const auto file = AnswersFile::FromAnswers({{"tuck_position", Truth::kTrue, 3}}, {{"far", 1}});
  const StaticObservations video({Observed("layout_position", Truth::kFalse, 0.9),
                                  Observed("pike_position", Truth::kFalse, 0.9)});
  ConsultOptions options;
  options.unknown_ok = true;
  const auto r = Consult(ShippedKnowledgeBase(), options, &file, &video, nullptr);
  EXPECT_EQ(FindAnswer(r, "layout_position")->origin, AnswerOrigin::kObservation);
  EXPECT_EQ(FindAnswer(r, "tuck_position")->origin, AnswerOrigin::kAnswersFile);
  EXPECT_EQ(FindAnswer(r, "approach_leans_forward")->origin, AnswerOrigin::kUnknownOk);
  const auto json = AdviceJson(ShippedKnowledgeBase(), r);
  const auto& first = json["facts"][0];
  EXPECT_EQ(first["id"], "layout_position");
  EXPECT_EQ(first["source"], "observation");
  EXPECT_EQ(first["evidence"]["frame"], 52);
  EXPECT_DOUBLE_EQ(first["evidence"]["threshold"].get<double>(), 10.0);
}

TEST(AnswerSources, TheAnswersFileWinsOverAConflictingObservationAndTheConflictIsReported) {
  const auto file = AnswersFile::FromAnswers({{"layout_position", Truth::kFalse, 7},
                                              {"pike_position", Truth::kFalse, 8},
                                              {"tuck_position", Truth::kTrue, 9}},
                                             {{"far", 2}}, "a.yaml");
  const StaticObservations video({Observed("layout_position", Truth::kTrue, 0.95)});
  ConsultOptions options;
  options.unknown_ok = true;
  const auto r = Consult(ShippedKnowledgeBase(), options, &file, &video, nullptr);
  EXPECT_EQ(FindAnswer(r, "layout_position")->value, Truth::kFalse);
  const auto json = AdviceJson(ShippedKnowledgeBase(), r);
  ASSERT_EQ(json["conflicts"].size(), 1u);
  EXPECT_EQ(json["conflicts"][0]["fact"], "layout_position");
  EXPECT_EQ(json["conflicts"][0]["used"], "no");
  EXPECT_EQ(json["conflicts"][0]["observed"], "yes");
  EXPECT_NE(RenderTranscript(ShippedKnowledgeBase(), r).find("CONFLICT on layout_position"),
            std::string::npos);
}

TEST(AnswersSources, AnswersGivenAtTheTerminalComeFirstAndLowConfidenceObservationsAreAsked) {
  std::string shown;
  const StaticObservations video({Observed("layout_position", Truth::kTrue, 0.2)});
  const auto r = RunScripted(ShippedKnowledgeBase(), "n\nq\n", &shown, {}, nullptr, &video);
  EXPECT_EQ(FindAnswer(r, "layout_position")->origin, AnswerOrigin::kTerminal);
  EXPECT_NE(shown.find("below advise.min_observation_confidence"), std::string::npos);
  // With the threshold lowered the observation answers, and x can override it.
  ConsultOptions low;
  low.min_observation_confidence = 0.1;
  const auto r2 =
      RunScripted(ShippedKnowledgeBase(), "x\n1\nn\nn\nq\n", &shown, low, nullptr, &video);
  EXPECT_EQ(FindAnswer(r2, "layout_position")->origin, AnswerOrigin::kGiven);
  EXPECT_EQ(FindAnswer(r2, "layout_position")->value, Truth::kFalse);
}

TEST(Headless, MissingAnswersStopTheRunAndAreListed) {
  const auto file = AnswersFile::FromAnswers({{"layout_position", Truth::kFalse, 1}}, {});
  const auto r = Consult(ShippedKnowledgeBase(), {}, &file, nullptr, nullptr);
  EXPECT_EQ(r.status, ConsultationStatus::kNeedsAnswers);
  // Unknown does not short-circuit ALL, so the pike forms are needed too.
  EXPECT_EQ(r.missing, (std::vector<std::string>{"pike_position", "open_pike", "closed_pike",
                                                 "semi_closed_pike", "tuck_position"}));
  // With --unknown-ok they are unknown and the run finishes.
  ConsultOptions options;
  options.unknown_ok = true;
  const auto ok = Consult(ShippedKnowledgeBase(), options, &file, nullptr, nullptr);
  EXPECT_EQ(ok.status, ConsultationStatus::kNoConclusion);
  EXPECT_TRUE(ok.missing.empty());
}

TEST(Headless, AnUnknownPositionDoesNotBlockTheFaultModules) {
  // The position left unknown (a pike the video could not tell open from
  // closed): the fault the video suggests is still analysed.
  const auto file = AnswersFile::FromAnswers({{"layout_position", Truth::kFalse, 1}}, {});
  ConsultOptions options;
  options.unknown_ok = true;
  options.automatic_faults = {{"far", "the entry is far from the board"}};
  const auto r = Consult(ShippedKnowledgeBase(), options, &file, nullptr, nullptr);
  ASSERT_GE(r.modules.size(), 2u);
  EXPECT_EQ(r.modules.front(), ShippedKnowledgeBase().start_module());
  EXPECT_EQ(r.modules[1], "far");
  bool noted = false;
  for (const auto& e : r.events) {
    noted = noted || (e.kind == Event::Kind::kNote &&
                      e.detail.find("fault modules go on") != std::string::npos);
  }
  EXPECT_TRUE(noted);
  // Without a fault to analyse it ends as before, with nothing missing.
  options.automatic_faults.clear();
  const auto none = Consult(ShippedKnowledgeBase(), options, &file, nullptr, nullptr);
  EXPECT_EQ(none.status, ConsultationStatus::kNoConclusion);
  EXPECT_TRUE(none.missing.empty());
}

TEST(Headless, AMissingFaultChoiceIsListed) {
  const auto file = AnswersFile::FromAnswers({{"tuck_position", Truth::kTrue, 1}}, {});
  ConsultOptions options;
  options.unknown_ok = false;
  const auto r = Consult(ShippedKnowledgeBase(), options, &file, nullptr, nullptr);
  EXPECT_EQ(r.status, ConsultationStatus::kNeedsAnswers);
  ASSERT_FALSE(r.missing.empty());
  EXPECT_NE(r.missing.back().find("fault choice 1"), std::string::npos);
  // --fault gives the first choice.
  options.first_fault = "close";
  options.unknown_ok = true;
  const auto with_fault = Consult(ShippedKnowledgeBase(), options, &file, nullptr, nullptr);
  EXPECT_EQ(with_fault.modules.back(), "close");
}

TEST(Headless, AnAlreadyAnalysedFaultInTheAnswersFileIsAnError) {
  const auto file = AnswersFile::FromAnswers(
      {{"tuck_position", Truth::kTrue, 1}, {"more_after_far", Truth::kTrue, 2}},
      {{"far", 5}, {"far", 6}}, "a.yaml");
  ConsultOptions options;
  options.unknown_ok = true;
  try {
    Consult(ShippedKnowledgeBase(), options, &file, nullptr, nullptr);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("already analysed"), std::string::npos) << e.what();
    EXPECT_EQ(e.context().line, 6);
  }
}

TEST(Headless, TheQuestionsThatWouldDecideAnOpenConsultationAreThoseWhoseAnswerChangesIt) {
  // A tuck with the far fault and nothing else answered: no conclusion.
  const std::vector<FileAnswer> given = {{"tuck_position", Truth::kTrue, 1}};
  const auto file = AnswersFile::FromAnswers(given, {{"far", 2}});
  ConsultOptions options;
  options.unknown_ok = true;
  const auto& kb = ShippedKnowledgeBase();
  const auto r = Consult(kb, options, &file, nullptr, nullptr);
  ASSERT_TRUE(r.final_conclusion.empty());
  const auto deciding = DecidingQuestions(kb, options, &file, nullptr, r);
  ASSERT_FALSE(deciding.empty());
  // Checked another way than it is found: each open question answered in
  // the answers file instead of assumed as an observation.
  std::vector<std::string> open;
  for (const auto& e : r.events)
    if (e.kind == Event::Kind::kAnswer && e.origin == AnswerOrigin::kUnknownOk &&
        std::find(open.begin(), open.end(), e.fact) == open.end())
      open.push_back(e.fact);
  size_t next = 0;
  for (const auto& fact : open) {
    auto concludes = [&](Truth value) {
      auto answers = given;
      answers.push_back({fact, value, 3});
      const auto with = AnswersFile::FromAnswers(answers, {{"far", 2}});
      return Consult(kb, options, &with, nullptr, nullptr).final_conclusion;
    };
    const std::string yes = concludes(Truth::kTrue), no = concludes(Truth::kFalse);
    if (yes.empty() && no.empty()) continue;
    // Deciding, and listed in the order asked.
    ASSERT_LT(next, deciding.size()) << fact;
    EXPECT_EQ(deciding[next].fact, fact);
    EXPECT_EQ(deciding[next].if_yes, yes) << fact;
    EXPECT_EQ(deciding[next].if_no, no) << fact;
    ++next;
  }
  EXPECT_EQ(next, deciding.size());
  // What the video half-saw comes first: an observation of the last deciding
  // question, too unsure to be used, moves it to the front with its answer.
  ASSERT_GE(deciding.size(), 2u);
  const std::string late = deciding.back().fact;
  const StaticObservations unsure({Observed(late, Truth::kTrue, 0.3)});
  const auto with_video = Consult(kb, options, &file, &unsure, nullptr);
  EXPECT_EQ(with_video.final_conclusion, r.final_conclusion);
  const auto ranked = DecidingQuestions(kb, options, &file, &unsure, with_video);
  ASSERT_EQ(ranked.size(), deciding.size());
  EXPECT_EQ(ranked.front().fact, late);
  EXPECT_EQ(ranked.front().video_leans, Truth::kTrue);
  EXPECT_DOUBLE_EQ(ranked.front().video_confidence, 0.3);
  EXPECT_EQ(ranked[1].fact, deciding.front().fact);
  EXPECT_NE(AdviceJson(kb, r).dump().find("\"deciding\""), std::string::npos);
}

TEST(Determinism, TheSameAnswersGiveTheSameConsultation) {
  const auto file = AnswersFile::FromAnswers({{"pike_position", Truth::kTrue, 1},
                                              {"layout_position", Truth::kFalse, 2},
                                              {"semi_closed_pike", Truth::kTrue, 3},
                                              {"slow_rotation", Truth::kTrue, 4}},
                                             {{"aesthetics", 1}});
  ConsultOptions options;
  options.unknown_ok = true;
  const auto a = Consult(ShippedKnowledgeBase(), options, &file, nullptr, nullptr);
  const auto b = Consult(ShippedKnowledgeBase(), options, &file, nullptr, nullptr);
  EXPECT_EQ(AdviceJson(ShippedKnowledgeBase(), a).dump(),
            AdviceJson(ShippedKnowledgeBase(), b).dump());
  EXPECT_EQ(RenderTranscript(ShippedKnowledgeBase(), a),
            RenderTranscript(ShippedKnowledgeBase(), b));
  EXPECT_EQ(a.final_conclusion, "aesthetics.fundamentals");
}

TEST(AdviceJsonOutput, HoldsConclusionsAdviceFactsAndProofs) {
  const auto file = AnswersFile::FromAnswers({{"layout_position", Truth::kFalse, 1},
                                              {"pike_position", Truth::kFalse, 2},
                                              {"tuck_position", Truth::kTrue, 3},
                                              {"approach_leans_forward", Truth::kTrue, 4}},
                                             {{"far", 1}});
  const auto r = Consult(ShippedKnowledgeBase(), {}, &file, nullptr, nullptr);
  const auto j = AdviceJson(ShippedKnowledgeBase(), r);
  EXPECT_EQ(j["status"], "concluded");
  EXPECT_EQ(j["final_conclusion"]["id"], "far.more_vertical_takeoff");
  // far.approach_needs_work by F1, shown with the approach definition.
  const auto& c = j["conclusions"][1];
  EXPECT_EQ(c["id"], "far.approach_needs_work");
  EXPECT_EQ(c["rule"], "F1");
  EXPECT_EQ(c["definitions"][0]["term"], "APPROACH");
  EXPECT_EQ(c["definitions"][0]["illustration"], "ideal_approach");
  // The final conclusion's proof goes down to the answer.
  const auto& proof = j["proofs"]["far.more_vertical_takeoff"];
  EXPECT_EQ(proof["rule"], "F7");
  const auto dump = proof.dump();
  EXPECT_NE(dump.find("\"rule\":\"F1\""), std::string::npos);
  EXPECT_NE(dump.find("\"fact\":\"approach_leans_forward\",\"value\":\"yes\""), std::string::npos)
      << dump;
  EXPECT_EQ(j["facts"].size(), r.facts.size());
}

}  // namespace
}  // namespace divelab::advise
