// `divelab synth` with a scene and `divelab calibrate` from the command line.
#include <nlohmann/json.hpp>

#include "cli_support.h"

namespace divelab::testing_support {
namespace {

using CaptureCli = CliTest;

const char* kScene = R"(motion: {flight_s: 0.5, flight_position: tuck, entry: head, kickout_s: 0.3,
         takeoff_angular_momentum_kg_m2_per_s: 22}
camera: {sample_rate_hz: 25}
scene:
  width: 960
  height: 540
  focal_px: 1100
  aim_x_m: 0.0
  aim_y_m: 1.0
  tags: {pole_x_m: 1.8, ids: [0, 1, 2, 3], heights_m: [-0.5, 0.2, 0.9, 1.6], size_m: 0.3,
         extra: [[5, 0.3, -3.4, 0.6]], board_tag_size_m: 0.2}
)";

TEST_F(CaptureCli, SynthRendersAVideoThatCalibrateMeasures) {
  std::ofstream(dir_ / "scene.yaml") << kScene;
  auto r = RunDivelab("synth --config " + (dir_ / "scene.yaml").string() + " --out " +
                      (dir_ / "s").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"video.mp4", "landmarks.csv", "segments.csv", "truth.json",
                        "calibration.yaml", "run.yaml"}) {
    EXPECT_TRUE(std::filesystem::exists(dir_ / "s" / f)) << f;
  }
  EXPECT_NE(Slurp(dir_ / "s" / "landmarks.csv").find("toe_l_x_px"), std::string::npos);
  // The same config gives the same scene run to run: the ground truth, and
  // the picture byte for byte when the codec is deterministic (MJPG; libx264
  // as driven by OpenCV may vary its bitstream with the machine's load).
  std::ofstream(dir_ / "mjpg.yaml") << kScene << "  codec: mjpg\n";
  for (const char* out : {"m1", "m2"}) {
    r = RunDivelab("synth --config " + (dir_ / "mjpg.yaml").string() + " --out " +
                   (dir_ / out).string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  EXPECT_EQ(Slurp(dir_ / "m1" / "video.avi"), Slurp(dir_ / "m2" / "video.avi"));
  EXPECT_EQ(Slurp(dir_ / "m1" / "segments.csv"), Slurp(dir_ / "m2" / "segments.csv"));
  EXPECT_EQ(Slurp(dir_ / "s" / "segments.csv"), Slurp(dir_ / "m1" / "segments.csv"));

  r = RunDivelab("calibrate " + (dir_ / "s" / "video.mp4").string() + " --config " +
                 (dir_ / "s" / "calibration.yaml").string() + " --out " + (dir_ / "c").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto cal = nlohmann::json::parse(Slurp(dir_ / "c" / "calibration.json"));
  const auto truth = nlohmann::json::parse(Slurp(dir_ / "s" / "truth.json"));
  const double scale = cal["scale_m_per_px"],
               true_scale = truth["camera"]["scale_m_per_px_at_centre"];
  EXPECT_NEAR(scale / true_scale - 1, 0.0, 0.003);
  EXPECT_LT(cal["rms_reprojection_error_px"].get<double>(), 0.5);
  EXPECT_EQ(cal["tags"].size(), 5u);
  EXPECT_GT(cal["board_tip"]["track"].size(), 10u);
}

TEST_F(CaptureCli, AWrongTagSizeIsAWarningAndAMissingVideoAnError) {
  std::ofstream(dir_ / "scene.yaml") << kScene;
  ASSERT_EQ(RunDivelab("synth --config " + (dir_ / "scene.yaml").string() + " --out " +
                       (dir_ / "s").string())
                .exit_code,
            0);
  std::string cfg = Slurp(dir_ / "s" / "calibration.yaml");
  cfg.replace(cfg.find("{id: 2, size_m: 0.3"), 19, "{id: 2, size_m: 0.2");
  std::ofstream(dir_ / "wrong.yaml") << cfg;
  auto r = RunDivelab("calibrate " + (dir_ / "s" / "video.mp4").string() + " --config " +
                      (dir_ / "wrong.yaml").string() + " --out " + (dir_ / "c").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tag 2 is inconsistent with the configured geometry"), std::string::npos)
      << r.output;
  r = RunDivelab("calibrate " + (dir_ / "nope.mp4").string() + " --config " +
                 (dir_ / "wrong.yaml").string() + " --out " + (dir_ / "c2").string());
  EXPECT_EQ(r.exit_code, kExitInput);
  EXPECT_NE(r.output.find("video file not found"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "c2"));
}

}  // namespace
}  // namespace divelab::testing_support
