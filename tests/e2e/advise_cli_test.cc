// `divelab advise` and `divelab kb` from the command line.
#include <nlohmann/json.hpp>

#include "cli_support.h"

namespace divelab::testing_support {
namespace {

using AdviseCli = CliTest;

TEST_F(AdviseCli, HeadlessAppendixJWritesTranscriptAndAdvice) {
  const auto r =
      RunDivelab("advise --answers " + src_ + "/examples/advise/appendix_j_answers.yaml --out " +
                 (dir_ / "out").string() + " < /dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("conclusion: Make every action of the dive even"), std::string::npos);
  const auto advice = nlohmann::json::parse(Slurp(dir_ / "out" / "advice.json"));
  EXPECT_EQ(advice["status"], "concluded");
  EXPECT_EQ(advice["final_conclusion"]["id"], "twist.symmetry");
  EXPECT_EQ(advice["modules"], nlohmann::json({"position", "far", "twist"}));
  const std::string transcript = Slurp(dir_ / "out" / "transcript.txt");
  EXPECT_NE(transcript.find("I deduce (rule F2): The hurdle needs work."), std::string::npos);
  EXPECT_NE(transcript.find("appendix_j_answers.yaml:11"), std::string::npos);  // tuck_position
  EXPECT_TRUE(std::filesystem::exists(dir_ / "out" / "run.yaml"));
}

TEST_F(AdviseCli, ScriptedInteractiveSessionMatchesTheAnswersFile) {
  std::ofstream(dir_ / "keys.txt")
      << "n\nn\ny\n3\nn\nn\nn\ny\ny\ny\ny\ny\n6\ny\ny\ny\ny\nn\nn\nn\n";
  const auto s = RunDivelab("advise --interactive --out " + (dir_ / "i").string() + " < " +
                            (dir_ / "keys.txt").string());
  ASSERT_EQ(s.exit_code, 0) << s.output;
  EXPECT_NE(s.output.find("Is this true?  The dive is done in the TUCK position"),
            std::string::npos);
  EXPECT_NE(s.output.find("I conclude (rule T7)"), std::string::npos);
  RunDivelab("advise --answers " + src_ + "/examples/advise/appendix_j_answers.yaml --out " +
             (dir_ / "h").string() + " < /dev/null");
  const auto a = nlohmann::json::parse(Slurp(dir_ / "i" / "advice.json"));
  const auto b = nlohmann::json::parse(Slurp(dir_ / "h" / "advice.json"));
  EXPECT_EQ(a["conclusions"], b["conclusions"]);
}

TEST_F(AdviseCli, MissingAnswersHeadlessFailListingTheFactsAndWriteNothing) {
  std::ofstream(dir_ / "a.yaml") << "answers:\n  layout_position: no\n  pike_position: no\n";
  const auto r = RunDivelab("advise --answers " + (dir_ / "a.yaml").string() + " --out " +
                            (dir_ / "out").string() + " < /dev/null");
  EXPECT_EQ(r.exit_code, 1) << r.output;  // the run finished without what it needed
  EXPECT_NE(r.output.find("tuck_position: The dive is done in the TUCK position"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--unknown-ok"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out"));
  // --unknown-ok finishes the run.
  const auto ok =
      RunDivelab("advise --unknown-ok --fault short --answers " + (dir_ / "a.yaml").string() +
                 " --out " + (dir_ / "out").string() + " < /dev/null");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

TEST_F(AdviseCli, BadInputIsAClearError) {
  std::ofstream(dir_ / "a.yaml") << "answers:\n  tuck_positon: yes\n";
  auto r = RunDivelab("advise --answers " + (dir_ / "a.yaml").string() + " --out " +
                      (dir_ / "out").string() + " < /dev/null");
  EXPECT_EQ(r.exit_code, kExitInput);
  EXPECT_NE(r.output.find("a.yaml:2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean `tuck_position`"), std::string::npos) << r.output;
  r = RunDivelab("advise --fault sideways --out " + (dir_ / "out").string() + " < /dev/null");
  EXPECT_EQ(r.exit_code, kExitConfig);
  EXPECT_NE(r.output.find("use one of: short, long, far, close, aesthetics, twist, exit"),
            std::string::npos)
      << r.output;
  std::ofstream(dir_ / "c.yaml") << "advise:\n  min_observation_confidence: 1.5\n";
  r = RunDivelab("advise --config " + (dir_ / "c.yaml").string() + " --out " +
                 (dir_ / "out").string() + " < /dev/null");
  EXPECT_EQ(r.exit_code, kExitConfig);
  EXPECT_NE(r.output.find("advise.min_observation_confidence"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("c.yaml:2"), std::string::npos) << r.output;
}

TEST_F(AdviseCli, KbLintPassesOnTheShippedKnowledgeBaseAndFailsOnABrokenOne) {
  auto r = RunDivelab("kb lint");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("0 problem(s)"), std::string::npos);
  std::filesystem::copy(src_ + "/advise/kb", dir_ / "kb");
  {
    std::string far = Slurp(dir_ / "kb" / "far.yaml");
    far.replace(far.find("rules:\n"), 7,
                "rules:\n  - id: F99\n    if: no_such_fact\n    then: far.hurdle_needs_work\n");
    std::ofstream(dir_ / "kb" / "far.yaml") << far;
  }
  r = RunDivelab("kb lint --kb " + (dir_ / "kb").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("[undefined-fact] rule F99 uses `no_such_fact`"), std::string::npos)
      << r.output;
  // advise refuses a knowledge base that does not lint.
  r = RunDivelab("advise --kb " + (dir_ / "kb").string() + " --out " + (dir_ / "o").string() +
                 " < /dev/null");
  EXPECT_EQ(r.exit_code, kExitConfig);
  EXPECT_NE(r.output.find("divelab kb lint"), std::string::npos) << r.output;
}

TEST_F(AdviseCli, KbShowPrintsAGlossaryEntry) {
  auto r = RunDivelab("kb show press leg");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("PRESS LEG: The take-off leg of the HURDLE"), std::string::npos);
  r = RunDivelab("kb show tuck");
  EXPECT_NE(r.output.find("[illustration: ideal_tuck]"), std::string::npos);
  r = RunDivelab("kb show backflip");
  EXPECT_EQ(r.exit_code, kExitInput);
  EXPECT_NE(r.output.find("no glossary entry for `backflip`"), std::string::npos);
}

}  // namespace
}  // namespace divelab::testing_support
