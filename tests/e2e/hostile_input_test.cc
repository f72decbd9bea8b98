// The hostile user's probe (issue "Hardening"): each family of bad input the
// probe found reaching "internal error", a crash, a hang or a silent exit 0
// now gives a named input or config error. One case per family and input
// kind; each must exit with the kind's code, name the cause, and never say
// "internal error".
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "cli_support.h"
#include "core/body.h"
#include "core/csv.h"

namespace divelab::testing_support {
namespace {

struct Probe {
  const char* name;
  std::vector<std::pair<const char*, std::string>> files;  // written into the test folder
  std::string args;                                        // {dir} = the test folder
  int exit_code;
  const char* message;  // a part of the error the user must see
};

std::string Landmarks() {
  return std::string(DIVELAB_SOURCE_DIR) + "/examples/forward_jump/landmarks.csv";
}

// The example's landmarks (read with the project's CSV reader) with every
// position scaled (metres -> millimetres) or one cell of row 3 replaced.
std::string EditedLandmarks(double scale, const std::string& cell = "") {
  const CsvTable table = ReadCsv(Landmarks());
  auto line = [](const std::vector<std::string>& cells) {
    std::string text;
    for (size_t i = 0; i < cells.size(); ++i) text += (i ? "," : "") + cells[i];
    return text + "\n";
  };
  std::string out = line(table.header);
  for (size_t row = 0; row < table.rows.size(); ++row) {
    std::vector<std::string> cells = table.rows[row];
    for (size_t i = 0; i < cells.size(); ++i) {
      if (scale != 1 && !cells[i].empty() && table.header[i].ends_with("_m")) {
        cells[i] = std::to_string(std::stod(cells[i]) * scale);
      }
    }
    if (!cell.empty() && row == 3) cells[*table.Column("ear_r_x_m")] = cell;
    out += line(cells);
  }
  return out;
}

// A Kinovea export of all 16 landmarks (in `unit`) at the given times.
std::string Kinovea(const std::string& unit, const std::vector<double>& times) {
  std::string text = "Time (s)";
  for (int l = 0; l < kLandmarkCount; ++l) {
    const std::string n(LandmarkName(static_cast<Landmark>(l)));
    text += "," + n + "/X (" + unit + ")," + n + "/Y (" + unit + ")";
  }
  text += "\n";
  for (double t : times) {
    text += std::to_string(t);
    for (int l = 0; l < kLandmarkCount; ++l) text += ",0.5,1.0";
    text += "\n";
  }
  return text;
}

void PrintTo(const Probe& p, std::ostream* os) { *os << p.name; }

class HostileInput : public CliTest, public ::testing::WithParamInterface<Probe> {};

TEST_P(HostileInput, IsANamedErrorNeverAnInternalOne) {
  const Probe& p = GetParam();
  for (const auto& [name, content] : p.files) {
    if (content == "<dir>") {
      std::filesystem::create_directories(dir_ / name);
    } else {
      std::ofstream(dir_ / name, std::ios::binary) << content;
    }
  }
  std::string args = p.args;
  for (size_t at; (at = args.find("{dir}")) != std::string::npos;)
    args.replace(at, 5, dir_.string());
  for (size_t at; (at = args.find("{lm}")) != std::string::npos;) args.replace(at, 4, Landmarks());
  const auto r = RunDivelab(args);
  EXPECT_EQ(r.exit_code, p.exit_code) << r.output;
  EXPECT_NE(r.output.find(p.message), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
}

const std::string kOut = " -o {dir}/out";

INSTANTIATE_TEST_SUITE_P(
    Families, HostileInput,
    ::testing::Values(
        // A folder where a file belongs.
        Probe{"AnswersFolder",
              {{"answers", "<dir>"}},
              "advise --fault short --answers {dir}/answers" + kOut,
              kExitInput,
              "is a folder, not a file"},
        Probe{"ConfigFolder",
              {{"c", "<dir>"}},
              "kinematics {lm} -c {dir}/c" + kOut,
              kExitConfig,
              "is a folder, not a file"},
        Probe{"ImportFolder",
              {{"in", "<dir>"}},
              "import {dir}/in --format csv" + kOut,
              kExitInput,
              "is a folder, not a file"},
        // YAML that yaml-cpp accepts but divelab would misread.
        Probe{"ComplexKey",
              {{"c.yaml", "? [a, b]\n: 1\n"}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "not a name"},
        Probe{"DuplicateKey",
              {{"c.yaml", "athlete:\n  body_mass_kg: 60\n  body_mass_kg: 90\n"}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "given twice"},
        Probe{"DuplicateSection",
              {{"c.yaml", "athlete: {sex: male}\nathlete: {sex: female}\n"}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "given twice"},
        Probe{"DottedKey",
              {{"c.yaml", "athlete.body_mass_kg: 200\n"}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "has a dot"},
        Probe{"TildeValue",
              {{"c.yaml", "athlete:\n  body_mass_kg: ~\n"}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "has no value"},
        Probe{"MapForScalar",
              {{"c.yaml", "athlete:\n  body_mass_kg: {a: 1}\n"}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "expected a number"},
        Probe{"DeepNesting",
              {{"c.yaml", std::string(10000, '[') + std::string(10000, ']')}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "nested deeper"},
        Probe{"NanInAList",
              {{"c.yaml", "performance:\n  masses_kg: [1, .nan, 3, 4, 5]\n"}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "finite number"},
        Probe{"AnswersDuplicate",
              {{"a.yaml", "answers:\n  pike_early: yes\n  pike_early: no\n"}},
              "advise --fault short --answers {dir}/a.yaml" + kOut,
              kExitInput,
              "given twice"},
        // JSON.
        Probe{"MisspeltJsonKey",
              {{"o.json",
                R"({"observations": [{"fact": "pike_early", "value": true, "confidnce": 0.2}]})"}},
              "advise --fault short --observations {dir}/o.json --unknown-ok" + kOut,
              kExitInput,
              "unknown key \"confidnce\""},
        Probe{
            "JsonNumberOutOfRange",
            {{"o.json",
              R"({"observations": [{"fact": "pike_early", "value": true, "confidence": 1e400}]})"}},
            "advise --fault short --observations {dir}/o.json --unknown-ok" + kOut,
            kExitInput,
            "out of range"},
        Probe{"JsonDuplicateKey",
              {{"o.json", R"({"observations": [], "observations": []})"}},
              "advise --fault short --observations {dir}/o.json --unknown-ok" + kOut,
              kExitInput,
              "given twice"},
        // Options handed to C libraries or bounding the work.
        Probe{"QuadDecimate",
              {{"c.yaml", "calibration:\n  detector:\n    quad_decimate: 400\n"}},
              "calibrate {dir}/none.mp4 -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "quad_decimate"},
        Probe{"BeamSubdivisions",
              {{"c.yaml", "board:\n  model: fe\n  beam:\n    subdivisions: 200\n"}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "finite elements"},
        Probe{"OutputStep",
              {{"c.yaml", "simulate:\n  output_step_s: 1.0e-9\n"}},
              "simulate {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "simulate.output_step_s"},
        Probe{"OptimiseStep",
              {{"c.yaml", "optimise:\n  step_s: 1.0e-7\n"}},
              "optimise {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "optimise.step_s"},
        Probe{"SynthFlight",
              {{"c.yaml", "motion:\n  flight_s: 1.0e6\n"}},
              "synth -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "motion.flight_s"},
        Probe{"SynthSampleRate",
              {{"c.yaml", "camera:\n  sample_rate_hz: 1.0e7\n"}},
              "synth -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "camera.sample_rate_hz"},
        // Nonsense that used to pass with exit 0.
        Probe{"Millimetres",
              {{"mm.csv", EditedLandmarks(1000)}},
              "kinematics {dir}/mm.csv" + kOut,
              kExitInput,
              "not metres?"},
        Probe{"HugeCell",
              {{"big.csv", EditedLandmarks(1, "1e308")}},
              "kinematics {dir}/big.csv" + kOut,
              kExitInput,
              "not metres?"},
        Probe{"KinoveaFurlongs",
              {{"k.csv", Kinovea("furlong", {0, 0.01})}},
              "import {dir}/k.csv --format kinovea --mapping " DIVELAB_SOURCE_DIR
              "/configs/mappings/identity.yaml" +
                  kOut,
              kExitInput,
              "unknown unit `furlong`"},
        Probe{"KinoveaTimeBackwards",
              {{"k.csv", Kinovea("m", {0.02, 0.01, 0.03})}},
              "import {dir}/k.csv --format kinovea --mapping " DIVELAB_SOURCE_DIR
              "/configs/mappings/identity.yaml" +
                  kOut,
              kExitInput,
              "backwards"},
        Probe{"TouchdownUpward",
              {{"c.yaml", "performance:\n  touchdown_vy_m_per_s: [3, 3, 3, 3, 3]\n"}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "touchdown_vy_m_per_s"},
        Probe{"FeetHigh",
              {{"c.yaml", "performance:\n  feet_height_m: 1.0e6\n"}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "feet_height_m"},
        // A CR-only file is read, not reported empty.
        Probe{"CrOnlyLines",
              {{"cr.csv", "time_s,hip_r_x_m\r0,1\r"}},
              "kinematics {dir}/cr.csv" + kOut,
              kExitInput,
              "missing column"},
        // Subcommand typos.
        Probe{"Typo", {}, "analyse x.mp4", 2, "did you mean 'analyze'?"},
        Probe{"TypoHelp", {}, "analyse --help", 2, "did you mean 'analyze'?"}),
    [](const ::testing::TestParamInfo<Probe>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace divelab::testing_support
