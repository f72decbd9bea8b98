// End-to-end: the divelab binary on synthetic landmark files, as a user runs it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/e2e/cli_support.h"

namespace {

namespace fs = std::filesystem;
using divelab::testing_support::RunDivelab;
using divelab::testing_support::Slurp;
using Result = divelab::testing_support::CliResult;

using KinematicsCli = divelab::testing_support::CliTest;

TEST_F(KinematicsCli, HelpAndUsage) {
  EXPECT_EQ(RunDivelab("--help").exit_code, 0);
  const Result k = RunDivelab("kinematics --help");
  EXPECT_EQ(k.exit_code, 0);
  EXPECT_NE(k.output.find("--config"), std::string::npos);
  EXPECT_EQ(RunDivelab("synth --help").exit_code, 0);
  EXPECT_EQ(RunDivelab("").exit_code, 2);                     // no subcommand
  EXPECT_EQ(RunDivelab("kinematics some.csv").exit_code, 2);  // --out missing
  EXPECT_EQ(RunDivelab("frobnicate").exit_code, 2);
}

// The README: the default file works with every subcommand, synth included
// (its analysis keys are known there, not used).
TEST_F(KinematicsCli, SynthTakesTheDefaultConfigFile) {
  const Result s = RunDivelab("synth --config " + src_ + "/configs/default.yaml --out " +
                              (dir_ / "synth_default").string());
  EXPECT_EQ(s.exit_code, 0) << s.output;
  EXPECT_TRUE(fs::exists(dir_ / "synth_default" / "landmarks.csv"));
  // A misspelt key is still an error naming it.
  std::ofstream(dir_ / "bad.yaml") << "athlete:\n  nmae: X\n";
  const Result bad = RunDivelab("synth --config " + (dir_ / "bad.yaml").string() + " --out " +
                                (dir_ / "synth_bad").string());
  EXPECT_EQ(bad.exit_code, divelab::testing_support::kExitConfig) << bad.output;
  EXPECT_NE(bad.output.find("athlete.nmae"), std::string::npos) << bad.output;
}

TEST_F(KinematicsCli, SynthThenKinematicsWritesEveryOutput) {
  const Result s = RunDivelab("synth --config " + src_ + "/configs/synth/forward_jump.yaml --out " +
                              (dir_ / "synth").string());
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const Result k =
      RunDivelab("kinematics " + (dir_ / "synth" / "landmarks.csv").string() + " --config " + src_ +
                 "/configs/default.yaml --out " + (dir_ / "kin").string());
  ASSERT_EQ(k.exit_code, 0) << k.output;
  for (const char* f : {"kinematics.csv", "movement_patterns.csv", "events.json", "flight.json",
                        "parameters.json", "run.yaml"}) {
    EXPECT_TRUE(fs::exists(dir_ / "kin" / f)) << f;
  }
  const auto truth = nlohmann::json::parse(Slurp(dir_ / "synth" / "truth.json"));
  const auto events = nlohmann::json::parse(Slurp(dir_ / "kin" / "events.json"));
  EXPECT_NEAR(events["touchdown"]["time_s"].get<double>(),
              truth["events_s"]["touchdown"].get<double>(), 0.011);
  EXPECT_NEAR(events["takeoff"]["time_s"].get<double>(), truth["events_s"]["takeoff"].get<double>(),
              0.011);
  const auto flight = nlohmann::json::parse(Slurp(dir_ / "kin" / "flight.json"));
  EXPECT_NEAR(flight["fit"]["apex_height_m"].get<double>(), truth["apex_height_m"].get<double>(),
              0.01);
  // Units are in the column names.
  const std::string csv = Slurp(dir_ / "kin" / "kinematics.csv");
  EXPECT_EQ(csv.rfind("frame,time_s,phase,pose,arms_y_m,arms_vy_m_per_s,arms_ay_m_per_s2", 0), 0u);
  // The same input and config give the same numbers.
  const Result again =
      RunDivelab("kinematics " + (dir_ / "synth" / "landmarks.csv").string() + " --config " + src_ +
                 "/configs/default.yaml --out " + (dir_ / "kin2").string());
  ASSERT_EQ(again.exit_code, 0);
  EXPECT_EQ(csv, Slurp(dir_ / "kin2" / "kinematics.csv"));
}

TEST_F(KinematicsCli, BundledExampleIsReproducibleFromItsGenerator) {
  const Result s = RunDivelab("synth --config " + src_ + "/configs/synth/forward_jump.yaml --out " +
                              (dir_ / "synth").string());
  ASSERT_EQ(s.exit_code, 0) << s.output;
  EXPECT_EQ(Slurp(dir_ / "synth" / "landmarks.csv"),
            Slurp(src_ + "/examples/forward_jump/landmarks.csv"));
}

TEST_F(KinematicsCli, BadConfigKeyExitsOneNamingTheLine) {
  std::ofstream(dir_ / "c.yaml") << "athlete:\n  body_mas_kg: 70\n";
  const Result r =
      RunDivelab("kinematics " + src_ + "/examples/forward_jump/landmarks.csv --config " +
                 (dir_ / "c.yaml").string() + " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.exit_code, divelab::testing_support::kExitConfig);
  EXPECT_NE(r.output.find("c.yaml:2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("athlete.body_mas_kg"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(KinematicsCli, FailedRunWritesNothing) {
  // A landmark missing for 0.3 s cannot be bridged: an error, and no outputs.
  std::string csv = Slurp(src_ + "/examples/forward_jump/landmarks.csv");
  std::stringstream in(csv), out;
  std::string line;
  int row = -1;
  while (std::getline(in, line)) {
    if (line[0] == '#') {
      out << line << "\n";
      continue;
    }
    if (row >= 20 && row < 50) {  // blank knee_r x,y (columns 32, 33)
      std::vector<std::string> f;
      std::stringstream ls(line);
      for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
      f[32] = f[33] = "";
      line.clear();
      for (size_t i = 0; i < f.size(); ++i) line += (i ? "," : "") + f[i];
    }
    out << line << "\n";
    ++row;
  }
  std::ofstream(dir_ / "gap.csv") << out.str();
  const Result r =
      RunDivelab("kinematics " + (dir_ / "gap.csv").string() + " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.exit_code, divelab::testing_support::kExitInput) << r.output;
  EXPECT_NE(r.output.find("knee_r"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frames 20 to 49"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(KinematicsCli, MissingInputFileExitsOne) {
  const Result r = RunDivelab("kinematics " + (dir_ / "nope.csv").string() + " --out " +
                              (dir_ / "out").string());
  EXPECT_EQ(r.exit_code, divelab::testing_support::kExitInput);
  EXPECT_NE(r.output.find("nope.csv"), std::string::npos) << r.output;
}

}  // namespace

namespace {

// Every file of a folder, by name, with its content.
std::map<std::string, std::string> FolderContents(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir)) files[e.path().filename()] = Slurp(e.path());
  return files;
}

// Runs divelab with `args` and kills it with SIGKILL after `delay_us`.
void RunAndKill(const std::vector<std::string>& args, long delay_us) {
  std::vector<char*> argv;
  std::string binary = DIVELAB_BINARY;
  argv.push_back(binary.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::usleep(static_cast<useconds_t>(delay_us));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
}

}  // namespace

TEST_F(KinematicsCli, AKilledRunLeavesTheEarlierFolderOrTheNewOneNeverAMix) {
  // Two runs that differ in every output (another body mass), into one folder.
  const std::string landmarks = src_ + "/examples/forward_jump/landmarks.csv";
  std::ofstream(dir_ / "heavier.yaml") << "athlete:\n  body_mass_kg: 80\n";
  const std::vector<std::string> old_run = {"kinematics", landmarks, "--out",
                                            (dir_ / "out").string()};
  std::vector<std::string> new_run = old_run;
  new_run.insert(new_run.end(), {"--config", (dir_ / "heavier.yaml").string()});
  auto join = [](const std::vector<std::string>& a) {
    std::string s;
    for (const auto& x : a) s += " " + x;
    return s;
  };
  ASSERT_EQ(RunDivelab(join(new_run)).exit_code, 0);
  const auto after = FolderContents(dir_ / "out");
  ASSERT_EQ(RunDivelab(join(old_run)).exit_code, 0);
  const auto before = FolderContents(dir_ / "out");
  ASSERT_NE(before, after);
  // Kills spread over a run (about 0.3 s here, slower under the sanitizers).
  int old_seen = 0, new_seen = 0;
  for (int k = 0; k < 24; ++k) {
    RunAndKill(new_run, 25000L * k);
    const auto now = FolderContents(dir_ / "out");
    if (now == before) {
      ++old_seen;
    } else if (now == after) {
      ++new_seen;
      ASSERT_EQ(RunDivelab(join(old_run)).exit_code, 0);  // back to the earlier run
    } else {
      ADD_FAILURE() << "killed after " << 25 * k << " ms: the folder mixes the two runs";
    }
  }
  EXPECT_GT(old_seen, 0);
  // The killed runs' temporary folders are gone once a run completes after them.
  ASSERT_EQ(RunDivelab(join(old_run)).exit_code, 0);
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_FALSE(e.path().filename().string().starts_with(".out.tmp-")) << e.path();
  }
  RecordProperty("old", old_seen);
  RecordProperty("new", new_seen);
}
