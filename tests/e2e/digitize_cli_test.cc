// `divelab import` and `divelab digitize` from the command line.
#include <algorithm>
#include <opencv2/videoio.hpp>

#include "cli_support.h"

namespace divelab::testing_support {
namespace {

using DigitizeCli = CliTest;

TEST_F(DigitizeCli, ImportsOurCsvAndCleansIt) {
  const auto r =
      RunDivelab("import " + src_ + "/examples/forward_jump/landmarks.csv --format csv --out " +
                 (dir_ / "i").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = Slurp(dir_ / "i" / "landmarks.csv");
  EXPECT_NE(csv.find("toe_l_filled"), std::string::npos);
  // The cleaned file is a valid input of the kinematics stage.
  const auto k = RunDivelab("kinematics " + (dir_ / "i" / "landmarks.csv").string() + " --out " +
                            (dir_ / "k").string());
  EXPECT_EQ(k.exit_code, 0) << k.output;
}

TEST_F(DigitizeCli, ImportErrorsNameWhatIsMissing) {
  std::ofstream(dir_ / "dlc.csv")
      << "scorer,s,s,s\nbodyparts,nose,nose,nose\ncoords,x,y,likelihood\n0,1,2,0.9\n";
  auto r = RunDivelab("import " + (dir_ / "dlc.csv").string() + " --format dlc --out " +
                      (dir_ / "o").string());
  EXPECT_EQ(r.exit_code, kExitConfig);
  EXPECT_NE(r.output.find("--mapping is needed"), std::string::npos) << r.output;
  r = RunDivelab("import " + (dir_ / "dlc.csv").string() + " --format dlc --mapping " + src_ +
                 "/configs/mappings/halpe26.yaml --out " + (dir_ / "o").string());
  EXPECT_EQ(r.exit_code, kExitInput);
  EXPECT_NE(r.output.find("import.frame_rate_hz"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "o"));
}

TEST_F(DigitizeCli, MarkerVideoToLandmarksAndOverlay) {
  std::ofstream(dir_ / "scene.yaml") << R"(motion: {flight_s: 0.4, flight_position: layout}
camera: {sample_rate_hz: 25}
scene:
  width: 960
  height: 540
  focal_px: 1100
  aim_x_m: 0.0
  aim_y_m: 1.0
  markers: true
  tags: {pole_x_m: 1.8, ids: [0, 1, 2, 3], heights_m: [-0.5, 0.2, 0.9, 1.6], size_m: 0.3,
         extra: [[5, 0.3, -3.4, 0.6]], board_tag_size_m: 0.2}
)";
  ASSERT_EQ(RunDivelab("synth --config " + (dir_ / "scene.yaml").string() + " --out " +
                       (dir_ / "s").string())
                .exit_code,
            0);
  std::ofstream(dir_ / "s" / "calibration.yaml", std::ios::app)
      << "digitize:\n  backend: markers\n";
  auto r =
      RunDivelab("digitize " + (dir_ / "s" / "video.mp4").string() + " --config " +
                 (dir_ / "s" / "calibration.yaml").string() + " --out " + (dir_ / "d").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = Slurp(dir_ / "d" / "landmarks.csv");
  EXPECT_NE(csv.find("hip_r_x_px"), std::string::npos);
  EXPECT_NE(csv.find("hip_r_filled"), std::string::npos);
  cv::VideoCapture overlay((dir_ / "d" / "overlay.mp4").string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(overlay.isOpened());
  EXPECT_EQ(static_cast<int>(overlay.get(cv::CAP_PROP_FRAME_COUNT)),
            static_cast<int>(cv::VideoCapture((dir_ / "s" / "video.mp4").string(), cv::CAP_FFMPEG)
                                 .get(cv::CAP_PROP_FRAME_COUNT)));
}

// The markerless backend through the CLI, on real footage without tags.
TEST(DigitizeCliBlazePose, RealVideoGivesPixelLandmarksAndOverlay) {
  const auto dir = std::filesystem::temp_directory_path() / "divelab_digitize_blazepose";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "bp.yaml") << "digitize:\n  backend: blazepose\n  pose:\n    model: lite\n";
  const std::string video =
      std::string(DIVELAB_SOURCE_DIR) + "/tests/data/pose2sim_balancing/videos/cam04.mp4";
  auto r = RunDivelab("digitize " + video + " --pixels-only --config " +
                      (dir / "bp.yaml").string() + " --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = Slurp(dir / "out" / "landmarks.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 1 + 100);  // comment, header, 100 frames
  EXPECT_NE(csv.find("toe_l_x_px"), std::string::npos);
  cv::VideoCapture overlay((dir / "out" / "overlay.mp4").string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(overlay.isOpened());
  EXPECT_EQ(static_cast<int>(overlay.get(cv::CAP_PROP_FRAME_COUNT)), 100);

  // A missing model: the message says what to run; nothing is written.
  std::ofstream(dir / "missing.yaml")
      << "digitize:\n  backend: blazepose\n  pose:\n    model_dir: " << (dir / "nowhere").string()
      << "\n";
  r = RunDivelab("digitize " + video + " --pixels-only --config " +
                 (dir / "missing.yaml").string() + " --out " + (dir / "missing").string());
  EXPECT_EQ(r.exit_code, kExitModel);
  EXPECT_NE(r.output.find("run scripts/setup"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "missing" / "landmarks.csv"));
}

}  // namespace
}  // namespace divelab::testing_support
