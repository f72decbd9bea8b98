// The thesis's sample consultation (appendix J), replayed key for key: a
// forward tuck dive that enters far from the board and twists at entry.
#include <gtest/gtest.h>

#include "advise/render.h"
#include "advise_test_support.h"

namespace divelab::advise {
namespace {

using testing_support::AskedFacts;
using testing_support::Conclusions;
using testing_support::RunScripted;
using testing_support::ShippedKnowledgeBase;

// The coach's keys in appendix J, in order (the 1989 program's first
// question, "trace?", is our --trace flag, off by default).
const char* kAppendixJKeys =
    "n\nn\ny\n"        // layout, pike, tuck
    "3\n"              // fault 3: entry far from the board
    "n\nn\nn\ny\ny\n"  // approach questions
    "y\ny\n"           // hurdle questions
    "y\n"              // look at another facet: yes
    "6\n"              // fault 6: twist at entry
    "y\ny\ny\n"        // take-off questions
    "y\n"              // aerial
    "n\nn\n"           // entry preparation and kickout
    "n\n";             // continue: no

TEST(AppendixJ, AsksTheSameQuestionsInTheSameOrder) {
  std::string shown;
  const auto r = RunScripted(ShippedKnowledgeBase(), kAppendixJKeys, &shown);
  const std::vector<std::string> expected = {
      "layout_position",        "pike_position",           "tuck_position",
      "approach_leans_forward", "approach_shoulders_drop", "approach_head_drops",
      "approach_smooth",        "hurdle_lands_near_tip",   "press_leg_extends",
      "hurdle_knee_low",        "more_after_far",          "takeoff_aligned",
      "hurdle_lands_centre",    "arm_swing_symmetric",     "aerial_symmetric",
      "entry_alignment",        "kickout_legs_together",   "more_after_twist"};
  EXPECT_EQ(AskedFacts(r), expected);
  EXPECT_EQ(r.modules, (std::vector<std::string>{"position", "far", "twist"}));
}

TEST(AppendixJ, ReachesTheSameConclusions) {
  std::string shown;
  const auto r = RunScripted(ShippedKnowledgeBase(), kAppendixJKeys, &shown);
  EXPECT_EQ(r.status, ConsultationStatus::kConcluded);
  EXPECT_EQ(Conclusions(r),
            (std::vector<std::string>{"position.forward_tuck", "far.hurdle_needs_work",
                                      "far.choose_another", "twist.kickout_needs_work",
                                      "twist.symmetry"}));
  EXPECT_EQ(r.final_conclusion, "twist.symmetry");
  // The hurdle conclusion shows the hurdle definition and its illustration.
  const auto hurdle = std::find_if(r.events.begin(), r.events.end(), [](const Event& e) {
    return e.kind == Event::Kind::kConclusion && e.fact == "far.hurdle_needs_work";
  });
  ASSERT_NE(hurdle, r.events.end());
  EXPECT_EQ(hurdle->detail, "F2");
  EXPECT_NE(std::find(hurdle->show.begin(), hurdle->show.end(), "hurdle"), hurdle->show.end());
  const auto at = shown.find("I deduce (rule F2): The hurdle needs work.");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NE(shown.find("HURDLE: The one-footed jump", at), std::string::npos);
  EXPECT_NE(shown.find("ideal_hurdle]", at), std::string::npos);
  // Every answer came from the terminal.
  for (const auto& e : r.events) {
    if (e.kind == Event::Kind::kAnswer) {
      EXPECT_EQ(e.origin, AnswerOrigin::kTerminal) << e.fact;
    }
  }
}

TEST(AppendixJ, TheSameSessionFromAnAnswersFileGivesTheSameResult) {
  std::string shown;
  const auto interactive = RunScripted(ShippedKnowledgeBase(), kAppendixJKeys, &shown);
  std::vector<FileAnswer> answers;
  for (const auto& e : interactive.events) {
    if (e.kind == Event::Kind::kAnswer) answers.push_back({e.fact, e.value, -1});
  }
  const auto file = AnswersFile::FromAnswers(answers, {{"far", -1}, {"twist", -1}});
  const auto headless = Consult(ShippedKnowledgeBase(), {}, &file, nullptr, nullptr);
  EXPECT_EQ(AskedFacts(headless), AskedFacts(interactive));
  EXPECT_EQ(Conclusions(headless), Conclusions(interactive));
  EXPECT_EQ(AdviceJson(ShippedKnowledgeBase(), headless)["conclusions"],
            AdviceJson(ShippedKnowledgeBase(), interactive)["conclusions"]);
}

}  // namespace
}  // namespace divelab::advise
