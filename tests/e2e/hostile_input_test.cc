// The hostile user's probe (issue "Hardening"): each family of bad input the
// probe found reaching "internal error", a crash, a hang or a silent exit 0
// now gives a named input or config error. One case per family and input
// kind; each must exit with the kind's code, name the cause, and never say
// "internal error".
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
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

// The example's landmarks (read with the project's CSV reader), each row
// changed by `edit(table, row, cells)`.
std::string LandmarksWith(
    const std::function<void(const CsvTable&, size_t, std::vector<std::string>&)>& edit) {
  const CsvTable table = ReadCsv(Landmarks());
  auto line = [](const std::vector<std::string>& cells) {
    std::string text;
    for (size_t i = 0; i < cells.size(); ++i) text += (i ? "," : "") + cells[i];
    return text + "\n";
  };
  std::string out = line(table.header);
  for (size_t row = 0; row < table.rows.size(); ++row) {
    std::vector<std::string> cells = table.rows[row];
    edit(table, row, cells);
    out += line(cells);
  }
  return out;
}

// Every position scaled (metres -> millimetres) or one cell of row 3 replaced.
std::string EditedLandmarks(double scale, const std::string& cell = "") {
  return LandmarksWith([&](const CsvTable& table, size_t row, std::vector<std::string>& cells) {
    for (size_t i = 0; i < cells.size(); ++i) {
      if (scale != 1 && !cells[i].empty() && table.header[i].ends_with("_m")) {
        cells[i] = std::to_string(std::stod(cells[i]) * scale);
      }
    }
    if (!cell.empty() && row == 3) cells[*table.Column("ear_r_x_m")] = cell;
  });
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

// A movement-pattern file (as `divelab kinematics` writes one) of a rigid
// diver at 100 fps: hurdle to 0.4 s, the board contact to 0.85 s, then the
// flight; `edit(row, cells)` changes a row (cells: frame, time, phase, the
// four patterns), `arms_kg` is the arms' mass in the masses line.
std::string Patterns(const std::function<void(int, std::vector<std::string>&)>& edit = {},
                     const std::string& arms_kg = "7.0") {
  std::string text = "# segment masses used (kg): arms=" + arms_kg +
                     " head_and_torso=40.46 upper_legs=14.0 lower_legs=6.51 feet=2.03\n"
                     "frame,time_s,phase,arm_swing_m_per_s2,hip_m_per_s2,knee_m_per_s2,"
                     "ankle_m_per_s2\n";
  for (int k = 0; k <= 120; ++k) {
    const double t = k * 0.01;
    std::vector<std::string> cells = {std::to_string(k),
                                      std::to_string(t),
                                      t < 0.4 - 1e-9     ? "hurdle"
                                      : t <= 0.85 + 1e-9 ? "contact"
                                                         : "flight",
                                      "0",
                                      "0",
                                      "0",
                                      "0"};
    if (edit) edit(k, cells);
    for (size_t i = 0; i < cells.size(); ++i) text += (i ? "," : "") + cells[i];
    text += "\n";
  }
  return text;
}
const char* const kPatternState =
    "performance:\n  touchdown_y_m: [1.3, 1.1, 0.7, 0.3, 0.05]\n"
    "  touchdown_vy_m_per_s: [-3.5, -3.5, -3.5, -3.5, -3.5]\n";

// The example's landmarks with each row's y negated, or x and y exchanged.
std::string TurnedLandmarks(bool swap_axes) {
  return LandmarksWith([&](const CsvTable& table, size_t, std::vector<std::string>& cells) {
    for (size_t i = 0; i < cells.size(); ++i) {
      const std::string& h = table.header[i];
      if (!h.ends_with("_x_m") || cells[i].empty()) continue;
      const size_t j = *table.Column(h.substr(0, h.size() - 4) + "_y_m");
      if (swap_axes) {
        std::swap(cells[i], cells[j]);
      } else if (!cells[j].empty()) {
        cells[j] = cells[j][0] == '-' ? cells[j].substr(1) : "-" + cells[j];
      }
    }
  });
}

// A billion laughs: nine anchors, each nine references to the one before.
std::string BillionLaughs() {
  std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 9; ++i) {
    const std::string p = "*a" + std::to_string(i - 1);
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) text += (k ? ", " : "") + p;
    text += "]\n";
  }
  return text;
}

const std::string kIdentity = " --mapping " DIVELAB_SOURCE_DIR "/configs/mappings/identity.yaml";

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

// Hardening II: a unit that disagrees with the values or is not given, a
// column or marker given twice, a file cut off mid-row, unknown mapping
// keys, physics turned over, numbers no diver makes, hostile YAML.
INSTANTIATE_TEST_SUITE_P(
    FamiliesII, HostileInput,
    ::testing::Values(
        Probe{"KinoveaMillisecondsUnderSeconds",
              {{"k.csv", Kinovea("m", {0, 10, 20, 30})}},
              "import {dir}/k.csv --format kinovea" + kIdentity + kOut,
              kExitInput,
              "are they in milliseconds?"},
        Probe{"KinoveaWithoutUnits",
              {{"k.csv",
                [] {
                  std::string k = Kinovea("m", {0, 0.01, 0.02});
                  for (size_t at; (at = k.find(" (m)")) != std::string::npos;) k.erase(at, 4);
                  return k;
                }()}},
              "import {dir}/k.csv --format kinovea" + kIdentity + kOut,
              kExitInput,
              "import.units"},
        Probe{"KinoveaTrajectoryTwice",
              {{"k.csv",
                [] {
                  std::string k = Kinovea("m", {0, 0.01, 0.02});
                  k.replace(k.find("toe_l/Y"), 7, "toe_r/Y");
                  return k;
                }()}},
              "import {dir}/k.csv --format kinovea" + kIdentity + kOut,
              kExitInput,
              "given twice"},
        Probe{"TrcMarkerTwice",
              {{"x.trc",
                "PathFileType\t4\t(X/Y/"
                "Z)\tx.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
                "100\t100\t1\t2\tm\nFrame#\tTime\tHip\t\t\tHip\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
                "1\t0\t1\t1\t1\t2\t2\t2\n"}},
              "import {dir}/x.trc --format trc" + kIdentity + kOut,
              kExitInput,
              "marker `Hip` is named twice"},
        Probe{"TrcCutMidRow",
              {{"x.trc",
                "PathFileType\t4\t(X/Y/"
                "Z)\tx.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
                "100\t100\t2\t2\tm\nFrame#\tTime\tHip\t\t\tKnee\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
                "1\t0\t1\t1\t1\t2\t2\t2\n2\t0.01\t1\t1\t1\t2\t2"}},
              "import {dir}/x.trc --format trc" + kIdentity + kOut,
              kExitInput,
              "cut off"},
        Probe{"MillisecondsAsSeconds",
              {{"lm.csv",
                LandmarksWith([](const CsvTable& table, size_t, std::vector<std::string>& cells) {
                  const size_t time = *table.Column("time_s");
                  cells[time] = std::to_string(std::stod(cells[time]) * 1000);
                })}},
              "kinematics {dir}/lm.csv" + kOut,
              kExitInput,
              "are they in milliseconds?"},
        Probe{"LandmarkColumnTwice",
              {{"lm.csv", "time_s,ear_r_x_m,ear_r_x_m\n0,1,1\n"}},
              "kinematics {dir}/lm.csv" + kOut,
              kExitInput,
              "column 'ear_r_x_m' is given twice"},
        Probe{"MappingUnknownKey",
              {{"m.yaml", "scale: 2\nlandmarks:\n  ear_r: REar\n"}},
              "import {lm} --format kinovea --mapping {dir}/m.yaml" + kOut,
              kExitInput,
              "unknown key `scale`"},
        Probe{"YPointingDown",
              {{"lm.csv", TurnedLandmarks(false)}},
              "kinematics {dir}/lm.csv" + kOut,
              kExitInput,
              "upside down"},
        Probe{"XAndYExchanged",
              {{"lm.csv", TurnedLandmarks(true)}},
              "kinematics {dir}/lm.csv" + kOut,
              kExitInput,
              "lies on the board"},
        Probe{"CutoffAboveNyquist",
              {{"c.yaml",
                "smoothing:\n  method: spline\n  spline:\n    criterion: fixed\n"
                "    fixed_cutoff_hz: 1.0e12\n"}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "smoothing.spline.fixed_cutoff_hz"},
        Probe{"BillionLaughs",
              {{"c.yaml", BillionLaughs()}},
              "kinematics {lm} -c {dir}/c.yaml" + kOut,
              kExitConfig,
              "aliases"},
        Probe{"OneContactRow",
              {{"p.csv", Patterns([](int k, std::vector<std::string>& c) {
                  if (c[2] == "contact" && k > 40) c[2] = "flight";
                })},
               {"c.yaml", kPatternState}},
              "simulate {dir}/p.csv -c {dir}/c.yaml" + kOut,
              kExitInput,
              "the board contact lasts 0.000 s"},
        Probe{"PatternSpike",
              {{"p.csv", Patterns([](int k, std::vector<std::string>& c) {
                  if (k == 50) c[4] = "1e6";
                })},
               {"c.yaml", kPatternState}},
              "simulate {dir}/p.csv -c {dir}/c.yaml" + kOut,
              kExitInput,
              "no body part accelerates beyond 1000 m/s^2"},
        Probe{"ArmsOfNoMass",
              {{"p.csv", Patterns({}, "1e-300")}, {"c.yaml", kPatternState}},
              "simulate {dir}/p.csv -c {dir}/c.yaml" + kOut,
              kExitInput,
              "arms weigh 1e-300 kg"}),
    [](const ::testing::TestParamInfo<Probe>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace divelab::testing_support
