#include "core/config.h"
#include "advise/options.h"
#include "capture/calibration.h"
#include "capture/video_source.h"
#include "digitize/import.h"
#include "digitize/markers.h"
#include "digitize/tracking.h"

#include <gtest/gtest.h>

#include <functional>

#include "advise/options.h"
#include "capture/calibration.h"
#include "capture/video_source.h"
#include "core/error.h"
#include "digitize/import.h"
#include "digitize/markers.h"
#include "digitize/pose.h"
#include "digitize/tracking.h"
#include "kinematics/kinematics.h"
#include "pipeline/options.h"
#include "simulate/options.h"
#include "simulate/performance.h"

namespace divelab {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    auto config = Config::FromString(yaml, "c.yaml");
    ReadOptions(*config, kinematics::ReadKinematicsOptions);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsNeedNoFile) {
  auto config = Config::Empty();
  const auto o = kinematics::ReadKinematicsOptions(config->Root());
  EXPECT_EQ(o.athlete.body_mass_kg, 70.0);
  config->CheckNoUnknownKeys();
  // The effective configuration lists every key with its default.
  const std::string yaml = config->EffectiveYaml();
  EXPECT_NE(yaml.find("body_mass_kg: 70"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("criterion: gcv"), std::string::npos) << yaml;
}

TEST(Config, UnknownKeyIsNamedWithItsLine) {
  const std::string msg = ErrorOf("athlete:\n  body_mass_kg: 60\n  bodymass: 3\n");
  EXPECT_NE(msg.find("c.yaml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("athlete.bodymass"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown"), std::string::npos) << msg;
}

TEST(Config, UnknownSectionIsNamed) {
  const std::string msg = ErrorOf("athlete:\n  body_mass_kg: 60\nsmoothin:\n  method: spline\n");
  EXPECT_NE(msg.find("c.yaml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("smoothin"), std::string::npos) << msg;
}

TEST(Config, WrongTypeIsNamedWithValueAndLine) {
  const std::string msg = ErrorOf("flight:\n  min_frames: many\n");
  EXPECT_NE(msg.find("c.yaml:2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("flight.min_frames"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'many'"), std::string::npos) << msg;
}

TEST(Config, NegativeMassIsOutOfRange) {
  const std::string msg = ErrorOf("\nathlete:\n  body_mass_kg: -70\n");
  EXPECT_NE(msg.find("c.yaml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("athlete.body_mass_kg"), std::string::npos) << msg;
  EXPECT_NE(msg.find("-70"), std::string::npos) << msg;
}

TEST(Config, BadEnumListsTheChoices) {
  const std::string msg = ErrorOf("smoothing:\n  spline:\n    criterion: gvc\n");
  EXPECT_NE(msg.find("c.yaml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("gcv, known_variance, fixed"), std::string::npos) << msg;
}

TEST(Config, YamlSyntaxErrorHasALine) {
  const std::string msg = ErrorOf("athlete:\n  body_mass_kg: [1, 2\n");
  EXPECT_NE(msg.find("c.yaml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("YAML"), std::string::npos) << msg;
}

TEST(Config, TheShippedDefaultFileIsComplete) {
  // configs/default.yaml documents every key: reading it must use all of its
  // keys, and it must set every key the stage reads.
  const std::string dir = std::string(DIVELAB_SOURCE_DIR);
  auto read_all = [&](Config& c) {
    ReadOptions(
        c, [&](const ConfigSection& root) { return pipeline::ReadPipelineOptions(root, dir); });
  };
  auto file = Config::Load(dir + "/configs/default.yaml");
  read_all(*file);
  auto empty = Config::Empty();
  read_all(*empty);
  EXPECT_EQ(file->EffectiveYaml(), empty->EffectiveYaml());
  // ... and every key a reader asks for is written out in it, documented.
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& node,
                                                                        const std::string& prefix) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = (prefix.empty() ? "" : prefix + ".") + it->first.as<std::string>();
      if (it->second.IsMap()) {
        walk(it->second, key);
      } else {
        EXPECT_GT(file->LineOf(key), 0) << key << " is read but not in configs/default.yaml";
      }
    }
  };
  walk(YAML::Load(empty->EffectiveYaml()), "");
}

// A key set over the file (a manifest's column, --set) is read and checked
// like the file's own; its errors name where it was set, not a line of the file.
TEST(Config, KeysSetOverTheFileAreCheckedAndNamedByOrigin) {
  auto config = Config::FromString("athlete:\n  body_mass_kg: 60\n", "c.yaml");
  config->Set("athlete.body_mass_kg", "72.5", "session.csv line 4");
  config->Set("dive.code", "\"105B\"", "session.csv line 4");
  const auto o = ReadOptions(*config, kinematics::ReadKinematicsOptions);
  EXPECT_EQ(o.athlete.body_mass_kg, 72.5);
  ASSERT_TRUE(o.dive.has_value());
  EXPECT_EQ(o.dive->code, "105B");
  auto bad = Config::FromString("athlete:\n  body_mass_kg: 60\n", "c.yaml");
  bad->Set("athlete.body_mass_kg", "900", "--set athlete.body_mass_kg=900");
  try {
    ReadOptions(*bad, kinematics::ReadKinematicsOptions);
    FAIL() << "900 kg was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, "--set athlete.body_mass_kg=900") << e.what();
    EXPECT_LT(e.context().line, 1) << e.what();
  }
  auto unknown = Config::Empty();
  unknown->Set("athlete.bodymass", "3", "--set athlete.bodymass=3");
  try {
    ReadOptions(*unknown, kinematics::ReadKinematicsOptions);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, "--set athlete.bodymass=3") << e.what();
  }
  EXPECT_THROW(Config::Empty()->Set("athlete", "{a: 1}", "--set"), Error);
  EXPECT_THROW(Config::Empty()->Set("athlete..name", "x", "--set"), Error);
  EXPECT_THROW(Config::FromString("athlete: 3\n", "c.yaml")->Set("athlete.name", "x", "--set"),
               Error);
}

// `--set` (analyze and batch alike): KEY=VALUE, the value may hold '=' and
// be empty; no '=' or no key is a config error that says what to write.
TEST(Config, SetOptionsAreKeyEqualsValue) {
  const ConfigOverride o = ParseSetOption("athlete.name=A=B");
  EXPECT_EQ(o.key, "athlete.name");
  EXPECT_EQ(o.value_yaml, "A=B");
  EXPECT_EQ(o.origin, "--set athlete.name=A=B");
  EXPECT_EQ(ParseSetOption("notes=").value_yaml, "");
  for (const std::string bad : {"dive.code", "=105B", ""}) {
    try {
      ParseSetOption(bad);
      ADD_FAILURE() << "'" << bad << "' was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kConfig);
      EXPECT_EQ(e.context().key, "--set");
      EXPECT_NE(e.hint().find("--set dive.code=105B"), std::string::npos) << e.hint();
    }
  }
}

}  // namespace
}  // namespace divelab
