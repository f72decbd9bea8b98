// `divelab import` and `divelab digitize` from the command line.
#include <opencv2/videoio.hpp>

#include "cli_support.h"

namespace divelab::testing {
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
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--mapping is needed"), std::string::npos) << r.output;
  r = RunDivelab("import " + (dir_ / "dlc.csv").string() + " --format dlc --mapping " + src_ +
                 "/configs/mappings/halpe26.yaml --out " + (dir_ / "o").string());
  EXPECT_EQ(r.exit_code, 1);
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
  // The BlazePose backend is not built yet: a clear error.
  std::ofstream(dir_ / "bp.yaml") << Slurp(dir_ / "s" / "calibration.yaml")
                                  << "digitize:\n  backend: blazepose\n";
  r = RunDivelab("digitize " + (dir_ / "s" / "video.mp4").string() + " --config " +
                 (dir_ / "bp.yaml").string() + " --out " + (dir_ / "b").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("BlazePose backend is not built yet"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace divelab::testing
