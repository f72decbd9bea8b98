// End-to-end: board, simulate, optimise and experiment from the command line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/e2e/cli_support.h"

namespace {

namespace fs = std::filesystem;
using divelab::testing_support::RunDivelab;
using divelab::testing_support::Slurp;
using Result = divelab::testing_support::CliResult;

class SimulateCli : public divelab::testing_support::CliTest {
 protected:
  std::string Example() const { return src_ + "/examples/forward_jump/landmarks.csv"; }
};

TEST_F(SimulateCli, BoardPrintsTableE2AtTheDefaultFulcrum) {
  const Result r = RunDivelab("board --config " + src_ + "/configs/default.yaml --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j["points"].size(), 4u);
  EXPECT_NEAR(j["points"][0]["stiffness_n_per_m"].get<double>(), 7850, 1);
  EXPECT_NEAR(j["points"][0]["effective_mass_kg"].get<double>(), 8.77, 0.05);
  EXPECT_NEAR(j["points"][3]["period_s"].get<double>(), 0.22, 0.002);
  std::ofstream(dir_ / "fe.yaml") << "board:\n  model: fe\n  fulcrum: back\n  file: " << src_
                                  << "/configs/boards/duraflex_model_a.yaml\n";
  const Result fe = RunDivelab("board --config " + (dir_ / "fe.yaml").string() + " --at 0.2");
  ASSERT_EQ(fe.exit_code, 0) << fe.output;
  EXPECT_NE(fe.output.find("fe model"), std::string::npos);
}

TEST_F(SimulateCli, SimulateFromALandmarkFileAndFromAKinematicsFolder) {
  const Result k = RunDivelab("kinematics " + Example() + " --out " + (dir_ / "kin").string());
  ASSERT_EQ(k.exit_code, 0) << k.output;
  const Result a =
      RunDivelab("simulate " + (dir_ / "kin").string() + " --out " + (dir_ / "sim").string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const Result b = RunDivelab("simulate " + Example() + " --out " + (dir_ / "sim2").string());
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const auto ja = nlohmann::json::parse(Slurp(dir_ / "sim" / "takeoff.json"));
  const auto jb = nlohmann::json::parse(Slurp(dir_ / "sim2" / "takeoff.json"));
  // The folder carries the kinematics to 9 digits: the same take-off.
  EXPECT_NEAR(ja["takeoff_cg_vy_m_per_s"].get<double>(), jb["takeoff_cg_vy_m_per_s"].get<double>(),
              1e-4);
  EXPECT_NEAR(ja["takeoff_s"].get<double>(), ja["observed_takeoff_s"].get<double>(), 0.03);
  const std::string csv = Slurp(dir_ / "sim" / "simulation.csv");
  EXPECT_EQ(csv.rfind("time_s,phase,arms_y_m,arms_vy_m_per_s,arms_ay_m_per_s2", 0), 0u);
}

TEST_F(SimulateCli, SimulateFromABareMovementPatternFile) {
  const Result k = RunDivelab("kinematics " + Example() + " --out " + (dir_ / "kin").string());
  ASSERT_EQ(k.exit_code, 0) << k.output;
  const fs::path patterns = dir_ / "kin" / "movement_patterns.csv";
  // Without the touchdown state: a clear error naming what to set.
  const Result bad =
      RunDivelab("simulate " + patterns.string() + " --out " + (dir_ / "x").string());
  EXPECT_EQ(bad.exit_code, divelab::testing_support::kExitInput);
  EXPECT_NE(bad.output.find("performance.touchdown_y_m"), std::string::npos) << bad.output;
  // The touchdown state as the kinematics saw it (touchdown at frame 40, t = 0.40 s).
  std::vector<std::string> lines;
  std::istringstream csv(Slurp(dir_ / "kin" / "kinematics.csv"));
  for (std::string l; std::getline(csv, l);) lines.push_back(l);
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream ls(l);
    for (std::string c; std::getline(ls, c, ',');) out.push_back(c);
    return out;
  };
  const auto names = split(lines[0]), cells = split(lines[1 + 40]);
  auto cell = [&](const std::string& n) {
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == n) return cells[i];
    }
    return std::string("?");
  };
  std::string y = "[", v = "[";
  for (const char* s : {"arms", "head_and_torso", "upper_legs", "lower_legs", "feet"}) {
    y += (y.size() > 1 ? ", " : "") + cell(std::string(s) + "_y_m");
    v += (v.size() > 1 ? ", " : "") + cell(std::string(s) + "_vy_m_per_s");
  }
  std::ofstream(dir_ / "p.yaml") << "performance:\n  touchdown_y_m: " << y
                                 << "]\n  touchdown_vy_m_per_s: " << v << "]\n";
  const Result r = RunDivelab("simulate " + patterns.string() + " --config " +
                              (dir_ / "p.yaml").string() + " --out " + (dir_ / "sim").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Result f = RunDivelab("simulate " + (dir_ / "kin").string() + " --out " +
                              (dir_ / "sim_folder").string());
  ASSERT_EQ(f.exit_code, 0) << f.output;
  const auto a = nlohmann::json::parse(Slurp(dir_ / "sim" / "takeoff.json"));
  const auto b = nlohmann::json::parse(Slurp(dir_ / "sim_folder" / "takeoff.json"));
  // The pattern file has no feet-over-toes motion (the thesis's model): the
  // take-off speed is lower by a few percent than with the folder's toes.
  EXPECT_NEAR(a["takeoff_cg_vy_m_per_s"].get<double>() / b["takeoff_cg_vy_m_per_s"].get<double>(),
              0.95, 0.06);
}

TEST_F(SimulateCli, OptimiseWritesTheTableAndTheJointOptimum) {
  std::ofstream(dir_ / "o.yaml") << "optimise:\n  shift_range_s: 0.02\n  threads: 2\n";
  const Result r = RunDivelab("optimise " + Example() + " --config " + (dir_ / "o.yaml").string() +
                              " --out " + (dir_ / "opt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("arm_swing"), std::string::npos);
  EXPECT_NE(r.output.find("joint optimum"), std::string::npos);
  const auto j = nlohmann::json::parse(Slurp(dir_ / "opt" / "optimisation.json"));
  EXPECT_EQ(j["grid_simulations"].get<long>(), 5 * 5 * 5 * 5);
  EXPECT_GE(j["refined"]["height_ratio"].get<double>(), 1.0);
  EXPECT_TRUE(fs::exists(dir_ / "opt" / "shifts.csv"));
}

// `optimize` is spelt as `analyze` is; `optimise` is the same subcommand.
TEST_F(SimulateCli, OptimizeAndOptimiseAreOneSubcommand) {
  std::ofstream(dir_ / "o.yaml") << "optimise:\n  shift_range_s: 0.01\n  threads: 1\n";
  const Result r = RunDivelab("optimize " + Example() + " --config " + (dir_ / "o.yaml").string() +
                              " --out " + (dir_ / "opt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(Slurp(dir_ / "opt" / "optimisation.json"));
  EXPECT_EQ(j["grid_simulations"].get<long>(), 3 * 3 * 3 * 3);
  const Result help = RunDivelab("--help");
  EXPECT_NE(help.output.find("optimize"), std::string::npos) << help.output;
  const Result typo = RunDivelab("optimze " + Example() + " --out " + (dir_ / "x").string());
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.output.find("did you mean 'optimize'"), std::string::npos) << typo.output;
}

TEST_F(SimulateCli, ExperimentSweepsTheFulcrum) {
  const Result r =
      RunDivelab("experiment " + src_ + "/configs/experiments/fulcrum_sweep.yaml --out " +
                 (dir_ / "exp").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = Slurp(dir_ / "exp" / "experiment.csv");
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("board.fulcrum,board_stiffness_n_per_m", 0), 0u);
  std::vector<double> k, h;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string f;
    std::vector<std::string> fields;
    while (std::getline(ls, f, ',')) fields.push_back(f);
    k.push_back(std::stod(fields[1]));
    h.push_back(std::stod(fields[9]));
  }
  ASSERT_EQ(k.size(), 5u);
  for (size_t i = 1; i < k.size(); ++i) {
    EXPECT_LT(k[i], k[i - 1]);  // fulcrum back: a softer board ...
    EXPECT_GT(h[i], h[i - 1]);  // ... which this diver rides higher
  }
}

TEST_F(SimulateCli, NonPhysicalBoardIsAnErrorNamingTheKey) {
  std::ofstream(dir_ / "bad.yaml") << "board:\n  model: lumped\n  stiffness_n_per_m: -7000\n";
  const Result r = RunDivelab("simulate " + Example() + " --config " +
                              (dir_ / "bad.yaml").string() + " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.exit_code, divelab::testing_support::kExitConfig);
  EXPECT_NE(r.output.find("board.stiffness_n_per_m"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad.yaml:3"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(SimulateCli, BoardFileWithMissingFieldsIsNamed) {
  std::ofstream(dir_ / "board.yaml")
      << "name: home board\nlength_m: 4.8\nfulcrum_settings_m: {centered: 2.9}\n";
  std::ofstream(dir_ / "c.yaml") << "board:\n  file: " << (dir_ / "board.yaml").string() << "\n";
  const Result r = RunDivelab("board --config " + (dir_ / "c.yaml").string());
  EXPECT_EQ(r.exit_code, divelab::testing_support::kExitConfig);
  EXPECT_NE(r.output.find("measurements.static"), std::string::npos) << r.output;
}

TEST_F(SimulateCli, AShiftRangeBeyondTheDataIsNarrowedAndSaysSo) {
  std::ofstream(dir_ / "o.yaml") << "optimise:\n  shift_range_s: 0.45\n  exhaustive: false\n";
  const Result r = RunDivelab("optimise " + Example() + " --config " + (dir_ / "o.yaml").string() +
                              " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("narrowed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("optimise.shift_range_s"), std::string::npos) << r.output;
}

}  // namespace
