// A dry-land countermovement jump rendered in a gym (configs/synth/
// dry_land_jump.yaml, drawn as a person, a walker passing behind) and
// analysed as a coach would: BlazePose, dive.surface: floor, once with the
// tags in the plane of the jump and once with no calibration at all but the
// athlete's stature.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/e2e/cli_support.h"

namespace divelab {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using testing_support::RunDivelab;

const fs::path kScene = fs::path(DIVELAB_TEST_SCENES) / "human_dry_land_jump";

Json Load(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("missing " + p.string());
  return Json::parse(in);
}

double Number(const Json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

struct ScaleCase {
  const char* name;
  bool tags;
};

class DryLandJump : public ::testing::TestWithParam<ScaleCase> {};

// Take-off and landing within a frame (100 fps), the rise from the parabola
// within 2 cm of the truth and within 2 of its sds, the flight time's rise
// (g T^2 / 8, the truth's jump lands in its take-off posture) within 2 cm
// of the truth and of the parabola's; no board, no water, no springboard
// advice (said why), the floor simulation reproducing the jump.
TEST_P(DryLandJump, TheEventsAndTheRiseTwoWaysFromTheVideo) {
  const ScaleCase c = GetParam();
  const Json truth = Load(kScene / "truth.json");
  const fs::path out = kScene / (std::string("analysis-floor-") + c.name);
  const fs::path config = kScene / (std::string("analyze-floor-") + c.name + ".yaml");
  {
    std::ofstream cfg(config);
    if (c.tags) cfg << std::ifstream(kScene / "calibration.yaml").rdbuf();
    cfg << "\ndive:\n  surface: floor\nathlete:\n  body_mass_kg: 62\n";
    if (!c.tags) cfg << "  height_m: 1.68\ncalibration:\n  scale: stature\n";
  }
  const auto r =
      RunDivelab("analyze " + (kScene / "video.mp4").string() + " --config " + config.string() +
                 " --no-report --out " + out.string() + " < /dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Json s = Load(out / "summary.json");
  const double frame = 0.01;
  const Json& ev = s["events"];
  EXPECT_NEAR(ev["takeoff"]["time_s"].get<double>(), truth["events_s"]["takeoff"].get<double>(),
              frame);
  ASSERT_TRUE(ev["landing"]["observed"].get<bool>());
  EXPECT_NEAR(ev["landing"]["time_s"].get<double>(), truth["events_s"]["landing"].get<double>(),
              frame);

  const double rise_true = truth["rise_m"].get<double>();
  const double vy = Number(s, "takeoff_vy_m_per_s"), vy_sd = Number(s, "takeoff_vy_m_per_s_sd");
  const double rise = Number(s, "apex_height_m") - Number(s, "takeoff_y_m");
  const double rise_sd = std::abs(vy) * vy_sd / 9.81;
  EXPECT_NEAR(rise, rise_true, 0.02);
  EXPECT_NEAR(rise, rise_true, 2 * rise_sd);
  const double by_time = Number(s, "flight_time_rise_m");
  EXPECT_NEAR(by_time, rise_true, 0.02);
  EXPECT_NEAR(by_time, rise, 0.02);
  EXPECT_NEAR(Number(s, "flight_time_s"), truth["flight_time_s"].get<double>(),
              std::max(frame, 2 * Number(s, "flight_time_s_sd")));
  EXPECT_NEAR(Number(s, "landing_cg_offset_m"),
              truth["landing_cg_y_m"].get<double>() - truth["takeoff_cg_y_m"].get<double>(),
              2 * Number(s, "landing_cg_offset_m_sd"));

  EXPECT_EQ(s["dive"]["surface"], "floor");
  EXPECT_EQ(s["dive"]["approach"], "standing");
  EXPECT_FALSE(s.contains("board_depression_m"));
  EXPECT_FALSE(s.contains("entry_distance_m"));
  EXPECT_EQ(s["board_key"], "floor");
  EXPECT_EQ(s["stages"]["advise"]["status"], "skipped");
  EXPECT_NE(s["stages"]["advise"]["detail"].get<std::string>().find("dry-land"), std::string::npos);
  EXPECT_EQ(s["scale"]["source"], c.tags ? "tags" : "stature");
  if (!c.tags) {
    EXPECT_EQ(s["scale"]["board_tip"], "the floor under the standing toes");
  }
  ASSERT_TRUE(s.contains("simulation"));
  EXPECT_TRUE(s["simulation"]["check"]["reproduces"].get<bool>())
      << s["simulation"]["check"]["sentence"];
  // The re-timing on the floor is offered as exploratory, in those words.
  if (s.contains("optimisation") && s["optimisation"].contains("advice")) {
    EXPECT_EQ(s["optimisation"]["advice"].get<std::string>().rfind("Exploratory", 0), 0u);
  }
  // What the coach reads at the terminal: the rise two ways, no board.
  EXPECT_NE(r.output.find("CG rise from the flight time"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Board depression"), std::string::npos) << r.output;
}

INSTANTIATE_TEST_SUITE_P(Scales, DryLandJump,
                         ::testing::Values(ScaleCase{"tags", true}, ScaleCase{"stature", false}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace divelab
