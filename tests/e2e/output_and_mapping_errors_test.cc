// Ordinary mistakes that reached an internal error (exit 70): an empty or
// wrong --out on any subcommand, a mapping value of the wrong type; and
// temporary files that two writers into one folder would have shared.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "core/atomic_file.h"
#include "tests/e2e/cli_support.h"

namespace divelab {
namespace {

namespace fs = std::filesystem;
using testing_support::RunDivelab;

std::string Example() {
  return std::string(DIVELAB_SOURCE_DIR) + "/examples/forward_jump/landmarks.csv";
}

class OutputAndMappingErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("divelab_out_errors_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Every subcommand that writes a folder: the same usage error, on one line,
// naming --out, before anything runs.
TEST_F(OutputAndMappingErrors, AnEmptyOrFileOutIsAUsageErrorOnEverySubcommand) {
  std::ofstream(dir_ / "a_file") << "x\n";
  const std::string lm = Example();
  for (const std::string& command : std::vector<std::string>{
           "kinematics " + lm, "simulate " + lm, "optimize " + lm, "advise --unknown-ok",
           "import " + lm + " --format csv", "synth", "calibrate " + lm, "digitize " + lm,
           "analyze " + lm, "experiment " + lm, "batch " + dir_.string()}) {
    for (const std::string& out : {std::string("''"), (dir_ / "a_file").string()}) {
      const auto r = RunDivelab(command + " --out " + out + " < /dev/null");
      EXPECT_EQ(r.exit_code, 2) << command << " --out " << out << ": " << r.output;
      EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
      EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
      EXPECT_EQ(testing_support::CountOccurrences(r.output, "\n"), 1u) << r.output;
    }
  }
  EXPECT_EQ(fs::file_size(dir_ / "a_file"), 2u) << "the file given as --out was written";
}

TEST_F(OutputAndMappingErrors, AMappingValueOfTheWrongTypeNamesItsLine) {
  const std::string mapping = std::string(DIVELAB_SOURCE_DIR) + "/configs/mappings/body25.yaml";
  std::ifstream in(mapping);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string good = "{along: [RElbow, RWrist, 1.74]}";
  ASSERT_NE(text.find(good), std::string::npos);
  int line = 1;
  for (size_t i = 0; i < text.find(good); ++i) line += text[i] == '\n';
  for (const auto& [bad, expected] : std::vector<std::pair<std::string, std::string>>{
           {"{along: [RElbow, RWrist, \"half\"]}", "must be a number, not 'half'"},
           {"{along: [[RElbow], RWrist, 1.74]}", "must be a single name, not a list"},
           {"{mean: [RElbow, {a: 1}]}", "must be a single name, not a map"}}) {
    std::string t = text;
    t.replace(t.find(good), good.size(), bad);
    std::ofstream(dir_ / "m.yaml") << t;
    const auto r = RunDivelab("import " + Example() + " --format trc --mapping " +
                              (dir_ / "m.yaml").string() + " --out " + (dir_ / "o").string());
    EXPECT_EQ(r.exit_code, testing_support::kExitInput) << bad << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("m.yaml"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(std::to_string(line)), std::string::npos) << line << ": " << r.output;
  }
}

// A contact point that is not a distance names --at, not the stiffness it
// would have made (NaN passed every range check written as a < lo || a > hi).
TEST_F(OutputAndMappingErrors, ABoardPointThatIsNotADistanceNamesAt) {
  for (const char* at : {"nan", "-1", "inf"}) {
    const auto r = RunDivelab(std::string("board --at ") + at);
    EXPECT_EQ(r.exit_code, testing_support::kExitConfig) << at << ": " << r.output;
    EXPECT_NE(r.output.find("--at"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("stiffness"), std::string::npos) << r.output;
  }
}

TEST(TemporarySibling, TwoWritersNeverShareATemporaryAndTheExtensionStays) {
  const fs::path target = "/some/folder/video.mp4";
  std::set<fs::path> seen;
  for (int i = 0; i < 100; ++i) {
    const fs::path t = TemporarySibling(target);
    EXPECT_EQ(t.parent_path(), target.parent_path());
    EXPECT_EQ(t.extension(), ".mp4") << "FFmpeg chooses the container by it";
    EXPECT_NE(t.filename().string().find(std::to_string(::getpid())), std::string::npos);
    EXPECT_TRUE(seen.insert(t).second) << t;
  }
}

}  // namespace
}  // namespace divelab
